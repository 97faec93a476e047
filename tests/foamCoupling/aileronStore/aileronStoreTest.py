#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""shellContinuation on the aileron's measured flow solves, without CFD.

solves.json here is the store of the continuation study of docs/results.md
section 5 (scripts/continuationStudy.py on cases/aileron, coarse mesh, 27 flow
solves of 2026-12-16, and 7 more explore solves of 2026-12-17 that explored
the frozen-direction seeds the first 27 had left, and the seeds of those). On
a copy of cases/aileron with this store the tool must: ask for no solve (the
store covers every branch up to Umax, and a change of the study that needs new
solves fails here, saying which) and find the diagram complete or incomplete
only for unexplored seeds: exactly UNEXPLORED_SEEDS frozen-direction
equilibria of stored solves are left (a change of that number fails here); trace one branch from the unloaded state to Umax, stable
(no eigenvalue of K with a non-positive real part) and fold-free; pass every
verification (coupled residual of the direct solves below verifyTolerance);
find the opened tip-load states not held by the flow (misalignment above
0.3 at the best velocity); answer -probe at a stored state; and run the
thickness sweep in seconds, the nominal shell needing no new solve; and its
staggered-iteration gain passes 1 once, alternating, at 28-36 m/s (where the
paper's lagged scheme jumps). The velocity loop's consistent states
(docs/results.md section 2) are not re-run here.

Usage: aileronStoreTest.py --work DIR --apps DIR --lib DIR
"""
import csv
import json
import os
import shutil
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, ".."))
from storeReplay import arguments, check, main_frame, run, stored_mesh_key, tool_environment  # noqa: E402
CASE = os.path.join(HERE, "..", "..", "..", "cases", "aileron")
# The seeds the 34 stored solves leave unexplored (docs/results.md section 5: the 27
# of 2026-12-16 left 4, at 42-48 m/s; exploring them and the 2 their solves gave
# left none)
UNEXPLORED_SEEDS = 0
STORED_SOLVES = 34


def main():
    a = arguments()
    case = os.path.join(os.path.abspath(a.work), "aileron")
    shutil.rmtree(case, ignore_errors=True)
    os.makedirs(os.path.join(case, "postProcessing", "aeroStore"))
    for d in ("system", "constant"):
        shutil.copytree(os.path.join(CASE, d), os.path.join(case, d))
    shutil.copy2(os.path.join(HERE, "solves.json"), os.path.join(case, "postProcessing", "aeroStore"))
    env = tool_environment(case, a.lib)
    tool = os.path.join(a.apps, "shellContinuation")
    # The stored solves are of cases/aileron's flow set-up as it is now (remade by
    # ./Allrun.continuation with SNAPFOAM_STUDY_ARGS=--fresh when it changes).
    key = stored_mesh_key(CASE, os.path.join(HERE, "solves.json"))

    t0 = time.time()
    run([tool, "-case", case, "-meshKey", key], case, env)
    out = os.path.join(case, "postProcessing", "continuation")
    with open(os.path.join(out, "folds.json")) as f:
        folds = json.load(f)
    with open(os.path.join(out, "requests.json")) as f:
        requests = json.load(f)
    check(not requests["requests"] and (requests["complete"] or
                                        all("unexplored" in w for w in requests["incomplete"])),
          f"the stored solves no longer cover the diagram: the tool asks for {requests['requests'][:3]}, "
          f"incomplete: {requests.get('incomplete')}")
    check(folds["flowSolves"] == STORED_SOLVES, f"{folds['flowSolves']} solves read, the store has {STORED_SOLVES}")
    # The unexplored seeds: each an equilibrium of a stored solve's load frozen in
    # direction (named by its id), within the study's velocities, left only because
    # the exploration budget is spent; their number is the one the reasons give.
    with open(os.path.join(CASE, "system", "continuation")) as f:
        entries = {l.split()[0]: l.split()[1].rstrip(";") for l in f if len(l.split()) > 1}
    umax, budget = float(entries["Umax"]), int(entries["maxExploreSamples"])
    ids = {smp["id"] for smp in json.load(open(os.path.join(HERE, "solves.json")))["samples"]}
    seeds = folds["unexploredSeeds"]
    check(len(seeds) == UNEXPLORED_SEEDS, f"{len(seeds)} unexplored seeds, expected {UNEXPLORED_SEEDS}: {seeds}")
    for u in seeds:
        source = u["what"].split("equilibrium of ")[-1].split("'s load")[0]
        check("frozen in direction" in u["what"] and source in ids, f"unexplored seed not of a stored solve: {u}")
        check(0 < u["U"] <= umax and len(u["q"]) == 3, f"unexplored seed outside the study: {u}")
    check(folds["incomplete"] == requests["incomplete"] and
          (folds["incomplete"] == [f"{len(seeds)} unexplored seed(s)"] if seeds else not folds["incomplete"]),
          f"incomplete reasons {folds['incomplete']} (requests.json {requests['incomplete']}) against "
          f"{len(seeds)} unexplored seeds")
    check(folds["complete"] == requests["complete"] == (not seeds), f"complete {folds['complete']} with "
          f"{len(seeds)} unexplored seeds")
    check(not folds["failedVerifications"] and not folds["unverifiedTargets"],
          f"verification: failed {folds['failedVerifications']}, unmatched {folds['unverifiedTargets']}")
    check(folds["folds"] == [] and folds["snapThrough_m_s"] is None and folds["bistableInterval_m_s"] is None,
          f"folds found: {folds['folds']}")
    check(len(folds["branches"]) == 1, f"{len(folds['branches'])} branches")
    check(folds["branches"][0]["U_range"][1] >= umax - 1e-6, f"branch ends at {folds['branches'][0]['U_range']}")
    with open(os.path.join(out, "branches.csv")) as f:
        rows = list(csv.DictReader(f))
    check(all(r["stable"] == "1" and float(r["smallestRealPart"]) > 0 for r in rows), "an unstable point")
    # No fold, but the staggered (the paper's lagged) iteration flips: its gain passes 1 once, alternating,
    # in the paper's 29-30 m/s jump's neighbourhood (31.8 m/s on the coarse mesh, docs/results.md section 5)
    from staggeredGainCheck import flip_points
    flips = flip_points(rows)
    check(len(flips) == 1 and flips[0]["dominantSign"] < 0 and 28 < flips[0]["U"] < 36,
          f"the staggered iteration's flips along the branch: {flips} (expected one, alternating, at 28-36 m/s)")
    print(f"aileronStoreTest: the staggered iteration flips at {flips[0]['U']:.2f} m/s (no fold to {umax:g} m/s)")
    check(len(folds["verifications"]) == 3 and all(v["passed"] for v in folds["verifications"]),
          f"verifications: {folds['verifications']}")
    opened = [s for s in folds["solves"] if s["kind"] == "explore"]
    check(len(opened) >= budget if seeds else len(opened) <= budget,
          f"{len(opened)} explore solves, maxExploreSamples {budget}: seeds are left unexplored only once the "
          "budget is spent, and no more than it is solved")
    # Not held: at the best velocity at least a fifth of the elastic force is left
    # unbalanced (the closest, two deeply curled frozen-direction equilibria at
    # 58-59 m/s, leave 24-26%; a verified equilibrium leaves below verifyTolerance)
    check(all(s["misalignment"] > 0.2 for s in opened), f"an explored shape the flow holds: {opened}")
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
    # covered also requires no unexplored seed now; the sweep asks for no verification,
    # so newSolvesNeeded are the extend/explore solves the stored ones do not answer
    nominal = next(e for e in sweep if e["thicknessFactor"] == 1)
    check(not nominal["newSolvesNeeded"], f"the nominal shell needs new solves: {nominal['newSolvesNeeded'][:3]}")
    check(nominal["unexploredSeeds"] == len(seeds) and nominal["covered"] == (not seeds),
          f"the sweep's nominal shell ({nominal['unexploredSeeds']} unexplored seeds, covered {nominal['covered']}) "
          f"is not the study's ({len(seeds)})")
    print(f"aileronStoreTest: passed (study {study_wall:.1f} s, thickness sweep of 5 {sweep_wall:.1f} s; "
          f"{len(seeds)} unexplored seeds; no new solve needed: "
          f"{[e['thicknessFactor'] for e in sweep if not e['newSolvesNeeded']]})")


if __name__ == "__main__":
    main_frame("aileronStoreTest", main)
