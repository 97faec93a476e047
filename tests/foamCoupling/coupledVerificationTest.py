#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""scripts/coupledVerification.py on the snap test case: the stable states of
its continuation diagram (tests/foamCoupling/snapCaseDiagram/branches.csv,
the diagram of the continuation.study test, 2026-12-16) checked by coupled
movingMesh solves (apps/shellSimpleFoam).

- At 1 m/s the diagram has one stable state, at 2 m/s two (the bistable
  interval, 1.70-2.96 m/s): counted here from the csv, the tool must solve as
  many; each coupled solve must converge near its prediction (the tool's rule)
  and the record must hold the numbers the verdict was made from.
- A diagram whose opened state is moved (q4 halved at every opened stable point)
  predicts a state that is not an equilibrium: the coupled solve ends elsewhere
  and the tool must say so (exit 1, the point named). So the check can fail.
Usage: coupledVerificationTest.py --work DIR --apps DIR --lib DIR"""
import argparse
import csv
import json
import os
import shutil
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
TOOL = os.path.join(HERE, "..", "..", "scripts", "coupledVerification.py")
sys.path.insert(0, HERE)
from velocityLoopTest import tool_environment  # noqa: E402


def fail(msg):
    print(f"coupledVerificationTest: FAILED: {msg}")
    sys.exit(1)


def case_copy(root, name, branches):
    case = os.path.join(root, name)
    shutil.rmtree(case, ignore_errors=True)
    for d in ("system", "constant", "0.orig"):
        shutil.copytree(os.path.join(HERE, "snapCase", d), os.path.join(case, d))
    out = os.path.join(case, "postProcessing", "continuation")
    os.makedirs(out)
    with open(os.path.join(out, "branches.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(branches[0]))
        w.writeheader()
        w.writerows(branches)
    return case


def stretches_at(rows, U):
    """Stable stretches of the diagram whose points bracket U (counted here)."""
    n, stretch, seen = 0, 0, set()
    rows = sorted(rows, key=lambda r: (int(r["branch"]), int(r["point"])))
    for a, c in zip(rows, rows[1:]):
        if a["branch"] != c["branch"] or a["stable"] != "1" or c["stable"] != "1":
            stretch += 1
            continue
        lo, hi = sorted((float(a["U"]), float(c["U"])))
        if lo <= U <= hi and stretch not in seen:
            seen.add(stretch)
            n += 1
    return n


def run(case, env, apps, velocities):
    p = subprocess.run(["/usr/bin/python3", TOOL, case, "--velocities", velocities, "--apps", apps],
                       env=dict(env, PWD=case), cwd=case, capture_output=True, text=True, timeout=1200)
    with open(os.path.join(case, "postProcessing", "continuation", "coupledVerification.json")) as f:
        return p.returncode, p.stdout + p.stderr, json.load(f)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--work", required=True)
    ap.add_argument("--apps", required=True)
    ap.add_argument("--lib", required=True)
    a = ap.parse_args()
    env = tool_environment(a.lib)
    with open(os.path.join(HERE, "snapCaseDiagram", "branches.csv")) as f:
        rows = list(csv.DictReader(f))
    root = os.path.abspath(a.work)
    expected = {1.0: stretches_at(rows, 1.0), 2.0: stretches_at(rows, 2.0)}
    if expected != {1.0: 1, 2.0: 2}:
        fail(f"the stored diagram does not have 1 and 2 stable states at 1 and 2 m/s: {expected}")

    code, out, rec = run(case_copy(root, "diagram", rows), env, a.apps, "1,2")
    pts = rec["points"]
    if code != 0 or not rec["allAgree"]:
        fail(f"exit {code}, the diagram's stable states do not all agree with the coupled solver:\n{out[-3000:]}")
    if sorted(p["U"] for p in pts) != [1.0, 2.0, 2.0]:
        fail(f"solved {[p['U'] for p in pts]}, expected one state at 1 m/s and two at 2 m/s")
    for p in pts:
        if not (p["converged"] and p["scaledDistance"] <= rec["tolerance"]
                and abs(p["dragCoupled"] / p["dragPredicted"] - 1 - p["dragRelDiff"]) < 1e-12
                and abs(p["dragRelDiff"]) <= rec["dragTolerance"]):
            fail(f"a point that agrees by the record's own numbers does not: {p}")
    opened = [p for p in pts if p["U"] == 2.0]
    if abs(opened[0]["dragCoupled"] - opened[1]["dragCoupled"]) < 0.5 * max(p["dragCoupled"] for p in opened):
        fail(f"the two states at 2 m/s are not two branches (drags {[p['dragCoupled'] for p in opened]})")

    # a diagram with a wrong opened state: disagreement, named
    names = [k for k in rows[0] if k.startswith("q")]
    moved = []
    for r in rows:
        r = dict(r)
        if r["stable"] == "1" and float(r[names[-1]]) > 0:   # the opened side (q4 > 0)
            r[names[-1]] = str(0.5 * float(r[names[-1]]))
        moved.append(r)
    code, out, rec = run(case_copy(root, "wrong", moved), env, a.apps, "2")
    bad = [p for p in rec["points"] if not p["agrees"]]
    if code != 1 or not bad or not all(p["tag"] in out for p in bad):
        fail(f"a moved opened state was not caught (exit {code}):\n{out[-3000:]}")
    print(f"coupledVerificationTest: passed (3 states agree; the moved state disagrees: {bad[0]['why']})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
