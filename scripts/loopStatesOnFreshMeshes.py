#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""The states of a velocity loop, solved again at a fixed shape on a fresh mesh.

A consistent movingMesh loop computes its forces on a mesh that has moved with
the shell; the continuation's solves (scripts/continuationStudy.py) mesh every
shape afresh. Where the two disagree (a snap velocity, a drag), this says which
forces a state was judged with: for the chosen steps of a loop record
(loop.csv of scripts/velocityLoop.py) it runs one fixed-shape flow solve at the
step's shape and velocity on a fresh mesh of CASE and adds it to CASE's store
(kind "verify", reason naming the step). shellContinuation then reports each
solve's coupled residual |grad E - lambda c_CFD| / |lambda c_CFD| (folds.json
"solves"): whether the loop's state is an equilibrium under fresh-mesh forces.
It prints the fresh drag against the loop's.

Usage: loopStatesOnFreshMeshes.py LOOP_CSV CASE --steps 5 6 [--np 2] [--apps DIR]
(CASE: a case whose store may take the solves; its mesh key must be the loop's
flow set-up, which is checked only through the case's own files.)
"""
import argparse
import csv
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from snapfoamloop import aerostore, foamrun  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("loop_csv")
    ap.add_argument("case")
    ap.add_argument("--steps", type=int, nargs="+", required=True, help="step numbers of the loop record")
    ap.add_argument("--np", type=int, default=2)
    ap.add_argument("--mesh", default="coarse")
    ap.add_argument("--apps", default=os.path.join(os.environ.get("SNAPFOAM_BUILD_DIR", "build"), "apps"))
    a = ap.parse_args()
    case = os.path.abspath(a.case)
    with open(a.loop_csv) as f:
        rows = {int(r["step"]): r for r in csv.DictReader(f)}
    missing = [s for s in a.steps if s not in rows]
    if missing:
        sys.exit(f"loopStatesOnFreshMeshes: steps {missing} are not in {a.loop_csv}")
    header = list(next(iter(rows.values())).keys())
    names = header[header.index("scheme") + 1:header.index("drag_N")]
    store = aerostore.Store(case)
    store.load()
    key = aerostore.mesh_key(case, a.mesh)
    rho = aerostore.read_rho(case)
    solver = foamrun.FlowSolver(case, os.path.abspath(a.apps), a.np, a.mesh)
    work = os.path.join(case, "freshMeshChecks")
    for step in a.steps:
        r = rows[step]
        q, U = [float(r[n]) for n in names], float(r["U_m_s"])
        sid = store.next_id()
        result = solver.solve(os.path.join(work, sid), q, U)
        reason = f"loop step {step} ({r['direction']}, U = {U:g} m/s) of {os.path.abspath(a.loop_csv)} on a fresh mesh"
        store.add(aerostore.sample_from(result, sid, q, U, rho, key, "verify", reason))
        store.save()
        print(f"step {step} U {U:g} m/s: drag fresh mesh {result.drag:.4g} N, loop {float(r['drag_N']):.4g} N "
              f"({100 * (result.drag / float(r['drag_N']) - 1):+.1f}%); lift {result.lift:.4g} N, loop "
              f"{float(r['lift_N']):.4g} N; {result.iterations} iterations, converged {result.converged}; stored as {sid}",
              flush=True)


if __name__ == "__main__":
    main()
