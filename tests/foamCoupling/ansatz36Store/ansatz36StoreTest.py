#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""shellContinuation on the converged ansatz's measured flow solves, without CFD.

solves.json here is the store of the finished 36-coordinate study of
docs/results.md section 5 ("The converged ansatz, finished"; 48 coarse solves of
2026-12-17): cases/aileron with shellProperties here (the degree-12 Legendre
kinematics of scripts/ansatzStudy.py) and, in system/continuation, Umax 40,
maxSolves 70, shapeMetric surfaceSlope and fitWeights load. The shell-states
cache of that study is copied in (it depends on the shell model only; without
it the tool recomputes it in about 160 s). On that case the tool must: ask for
no solve and call the diagram complete; find one snap-through, at the end of
the curled unloaded state's branch, at 23.5-24.0 m/s with an error bar under
0.5 m/s, verified by a solve at the fold, landing on the opened unloaded
state's branch; no snap-back; a bistable interval from 0 to the fold; and the
staggered iteration's gain passing 1 once, alternating, within 0.1 m/s of the
fold, never on the opened branch. A change of the study that moves any of these
fails here.

Usage: ansatz36StoreTest.py --work DIR --apps DIR --lib DIR
"""
import csv
import gzip
import json
import os
import re
import shutil
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, ".."))
from storeReplay import arguments, check, main_frame, run, stored_mesh_key, tool_environment  # noqa: E402
CASE = os.path.join(HERE, "..", "..", "..", "cases", "aileron")
SETTINGS = {"Umax": "40", "maxSolves": "70", "shapeMetric": "surfaceSlope", "fitWeights": "load"}


def main():
    a = arguments()
    case = os.path.join(os.path.abspath(a.work), "ansatz36")
    shutil.rmtree(case, ignore_errors=True)
    for d in ("system", "constant", "0.orig"):
        shutil.copytree(os.path.join(CASE, d), os.path.join(case, d))
    shutil.copy2(os.path.join(HERE, "shellProperties"), os.path.join(case, "constant", "shellProperties"))
    path = os.path.join(case, "system", "continuation")
    with open(path) as f:
        text = f.read()
    for key, value in SETTINGS.items():
        text, n = re.subn(rf"^({key}\s+)[^;]*;", rf"\g<1>{value};", text, flags=re.M)
        check(n == 1, f"cases/aileron/system/continuation has no single entry {key}")
    with open(path, "w") as f:
        f.write(text)
    os.makedirs(os.path.join(case, "postProcessing", "aeroStore"))
    shutil.copy2(os.path.join(HERE, "solves.json"), os.path.join(case, "postProcessing", "aeroStore"))
    out = os.path.join(case, "postProcessing", "continuation")
    os.makedirs(out)
    for name in os.listdir(HERE):
        if name.startswith("shellStates-") and name.endswith(".json.gz"):
            with gzip.open(os.path.join(HERE, name)) as src, open(os.path.join(out, name[:-3]), "wb") as dst:
                shutil.copyfileobj(src, dst)

    # the key of this case (cases/aileron with this kinematics)
    key = stored_mesh_key(case, os.path.join(HERE, "solves.json"))
    with open(os.path.join(HERE, "solves.json")) as f:
        samples = json.load(f)["samples"]

    t0 = time.time()
    run([os.path.join(a.apps, "shellContinuation"), "-case", case, "-meshKey", key], case,
        tool_environment(case, a.lib))
    wall = time.time() - t0
    with open(os.path.join(out, "folds.json")) as f:
        folds = json.load(f)
    with open(os.path.join(out, "requests.json")) as f:
        requests = json.load(f)
    check(not requests["requests"] and requests["complete"] and folds["complete"],
          f"the stored solves no longer make a complete diagram: requests {requests['requests'][:2]}, "
          f"incomplete {folds['incomplete']}")
    check(folds["flowSolves"] == len(samples) == 48, f"{folds['flowSolves']} solves read, the store has 48")

    # The branches of the two unloaded states: the curled one (larger tip rotation) and the opened one
    with open(os.path.join(out, "branches.csv")) as f:
        rows = list(csv.DictReader(f))
    first = {}
    for r in rows:
        first.setdefault(int(r["branch"]), r)
    unloaded = [b for b, r in first.items() if float(r["U"]) == 0 and r["stable"] == "1"]
    check(len(unloaded) == 2, f"{len(unloaded)} stable branches start at U = 0 (expected the two unloaded states)")
    curled, opened = sorted(unloaded, key=lambda b: -float(first[b]["tipRotation_deg"]))

    snaps = [f for f in folds["folds"] if f["kind"] == "snapThrough"]
    check(len(snaps) == 1, f"snap-throughs: {[(f['branch'], f['U']) for f in snaps]}")
    s = snaps[0]
    check(s["branch"] == curled and 23.5 < s["U"] < 24.0 and s["errorBar_m_s"]["total"] < 0.5,
          f"snap-through {s['U']} +- {s['errorBar_m_s']} on branch {s['branch']} (curled {curled})")
    check(s["verified"] and s["residual"] < folds["verifyTolerance"], f"the fold is not verified: {s['residual']}")
    check(s["landingBranch"] == opened, f"lands on branch {s['landingBranch']}, the opened one is {opened}")
    check(folds["snapThrough_m_s"] == s["U"] and folds["snapBack_m_s"] is None,
          f"headline: snapThrough {folds['snapThrough_m_s']}, snapBack {folds['snapBack_m_s']}")
    bist = folds["bistableInterval_m_s"]
    check(bist is not None and bist[0] == 0 and abs(bist[1] - s["U"]) < 0.1, f"bistable interval {bist}")
    check(all(r["stable"] == "1" for r in rows if int(r["branch"]) == opened), "the opened branch loses stability")
    check(not folds["failedVerifications"] and all(v["passed"] for v in folds["verifications"]),
          f"verification: {folds['failedVerifications']}")

    from staggeredGainCheck import flip_points
    flips = flip_points([r for r in rows if int(r["branch"]) == curled])
    check(len(flips) == 1 and flips[0]["dominantSign"] < 0 and abs(flips[0]["U"] - s["U"]) < 0.1,
          f"the staggered iteration's flips on the curled branch: {flips} (expected one, alternating, at the fold)")
    check(not flip_points([r for r in rows if int(r["branch"]) == opened]), "the staggered iteration flips on the "
          "opened branch")
    print(f"ansatz36StoreTest: passed ({wall:.0f} s): snap-through {s['U']:.3f} +- {s['errorBar_m_s']['total']:.2f} "
          f"m/s (verified, residual {s['residual']:.4f}), no snap-back, bistable {bist[0]:g}-{bist[1]:.2f} m/s, "
          f"staggered flip at {flips[0]['U']:.3f} m/s")


if __name__ == "__main__":
    main_frame("ansatz36StoreTest", main)
