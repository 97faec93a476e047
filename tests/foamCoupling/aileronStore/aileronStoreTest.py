#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""shellContinuation on the aileron's measured flow solves, without CFD.

solves.json here is the store of the continuation study of docs/results.md
section 5 (scripts/continuationStudy.py on cases/aileron, coarse mesh, 27 flow
solves of 2026-12-16). On a copy of cases/aileron with this store the tool
must: find the diagram complete (it asks for no solve: the store covers every
branch up to Umax, and a change of the study that needs new solves fails
here, saying which); trace one branch from the unloaded state to Umax, stable
(no eigenvalue of K with a non-positive real part) and fold-free; pass every
verification (coupled residual of the direct solves below verifyTolerance);
find the opened tip-load states not held by the flow (misalignment above
0.3 at the best velocity); answer -probe at a stored state; and run the
thickness sweep in seconds. The velocity loop's consistent states
(docs/results.md section 2) are not re-run here.

Usage: aileronStoreTest.py --work DIR --apps DIR --lib DIR
"""
import argparse
import csv
import json
import os
import shutil
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
CASE = os.path.join(HERE, "..", "..", "..", "cases", "aileron")


class Failure(Exception):
    pass


def check(ok, what):
    if not ok:
        raise Failure(what)


def run(args, cwd, env):
    p = subprocess.run(args, cwd=cwd, env=env, capture_output=True, text=True)
    check(p.returncode == 0, f"{' '.join(args)} failed ({p.returncode}):\n{p.stdout[-2000:]}{p.stderr[-2000:]}")
    return p.stdout


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--work", required=True)
    ap.add_argument("--apps", required=True)
    ap.add_argument("--lib", required=True)
    a = ap.parse_args()
    case = os.path.join(os.path.abspath(a.work), "aileron")
    shutil.rmtree(case, ignore_errors=True)
    os.makedirs(os.path.join(case, "postProcessing", "aeroStore"))
    for d in ("system", "constant"):
        shutil.copytree(os.path.join(CASE, d), os.path.join(case, d))
    shutil.copy2(os.path.join(HERE, "solves.json"), os.path.join(case, "postProcessing", "aeroStore"))
    env = dict(os.environ, PWD=case, LD_LIBRARY_PATH=a.lib + ":" + os.environ.get("LD_LIBRARY_PATH", ""))
    tool = os.path.join(a.apps, "shellContinuation")

    # The stored solves are of cases/aileron's flow set-up as it is now: the mesh key of
    # the case (computed by the driver's code from the case's files) is the samples'. A
    # change of the case that changes a flow result fails here, and the store must be
    # made again (./Allrun.continuation with SNAPFOAM_STUDY_ARGS=--fresh).
    sys.path.insert(0, os.path.join(HERE, "..", "..", "..", "scripts"))
    from snapfoamloop import aerostore
    key = aerostore.mesh_key(CASE, "coarse")
    with open(os.path.join(HERE, "solves.json")) as f:
        keys = {smp["meshKey"] for smp in json.load(f)["samples"]}
    check(keys == {key}, f"the stored solves' mesh keys {sorted(keys)} are not cases/aileron's {key}: the case "
                         "changed what a flow solve gives since they were made")

    t0 = time.time()
    run([tool, "-case", case, "-meshKey", key], case, env)
    out = os.path.join(case, "postProcessing", "continuation")
    with open(os.path.join(out, "folds.json")) as f:
        folds = json.load(f)
    with open(os.path.join(out, "requests.json")) as f:
        requests = json.load(f)
    check(requests["complete"] and not requests["requests"],
          f"the stored solves no longer complete the diagram; the tool asks for {requests['requests'][:3]}")
    check(folds["flowSolves"] == 27, f"{folds['flowSolves']} solves read, the store has 27")
    check(folds["folds"] == [] and folds["snapThrough_m_s"] is None and folds["bistableInterval_m_s"] is None,
          f"folds found: {folds['folds']}")
    check(len(folds["branches"]) == 1, f"{len(folds['branches'])} branches")
    with open(os.path.join(CASE, "system", "continuation")) as f:
        umax = float(next(l.split()[1].rstrip(";") for l in f if l.startswith("Umax")))
    check(folds["branches"][0]["U_range"][1] >= umax - 1e-6, f"branch ends at {folds['branches'][0]['U_range']}")
    with open(os.path.join(out, "branches.csv")) as f:
        rows = list(csv.DictReader(f))
    check(all(r["stable"] == "1" and float(r["smallestRealPart"]) > 0 for r in rows), "an unstable point")
    check(len(folds["verifications"]) == 3 and all(v["passed"] for v in folds["verifications"]),
          f"verifications: {folds['verifications']}")
    opened = [s for s in folds["solves"] if s["kind"] == "explore"]
    check(len(opened) == 6, f"{len(opened)} explore solves")
    check(all(s["misalignment"] > 0.3 for s in opened), f"an explored shape the flow holds: {opened}")
    check(abs(folds["scalingDifference"] - 0.00254) < 1e-4, f"U^2 scaling {folds['scalingDifference']}")
    study_wall = time.time() - t0

    # -probe at the 31.8 m/s verification solve's shape: the model's residual there is small
    s = next(x for x in json.load(open(os.path.join(HERE, "solves.json")))["samples"] if x["id"] == "s0026")
    text = run([tool, "-case", case, "-probe", "(" + " ".join(repr(v) for v in s["q"]) + ")", "-probeU",
                repr(s["U"])], case, env)
    residual = float(text.split("(scaled)")[1].split()[0])
    check(residual < 0.05, f"-probe residual {residual} at a verified state")

    t1 = time.time()
    run([tool, "-case", case, "-thicknessFactors", "(0.9 0.95 1 1.05 1.1)"], case, env)
    sweep_wall = time.time() - t1
    with open(os.path.join(out, "thicknessSweep.json")) as f:
        sweep = json.load(f)
    check([e["thicknessFactor"] for e in sweep] == [0.9, 0.95, 1, 1.05, 1.1], "sweep factors")
    check(all(e["snapThrough_m_s"] is None for e in sweep), f"a fold in the sweep: {sweep}")
    check(next(e for e in sweep if e["thicknessFactor"] == 1)["covered"], "the nominal shell not covered")
    print(f"aileronStoreTest: passed (study {study_wall:.1f} s, thickness sweep of 5 {sweep_wall:.1f} s; "
          f"covered: {[e['thicknessFactor'] for e in sweep if e['covered']]})")


if __name__ == "__main__":
    try:
        main()
    except Failure as e:
        print(f"aileronStoreTest: FAILED: {e}", file=sys.stderr)
        sys.exit(1)
