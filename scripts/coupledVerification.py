#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""The continuation's stable states checked by the coupled solver (issue 9:
the steady FSI solver verifies the diagram).

Usage: coupledVerification.py [CASE] --velocities U1,U2,... [--apps DIR] [--np N]
           [--tolerance T] [--drag-tolerance D] [--fresh]

The diagram (CASE/postProcessing/continuation/branches.csv, shellContinuation)
predicts the equilibria from a model of c(q) fitted to fixed-shape solves.
Here each stable state it has at a velocity U (linear interpolation between
the two points of a stable stretch that bracket U; every stretch, so both
states of a bistable interval) is the start of one coupled solve at U by the
loop's movingMesh scheme (apps/shellSimpleFoam: the flow and the shell
converged together, the mesh moving with the shell), which ends at the
coupled equilibrium near the start. The two must agree:

    scaled distance |q_coupled - q_predicted| (the coupling's own norm,
    coordinates over their scales) <= tolerance (default 2 x the case's
    fixedPointTolerance: the coupled solve's own tolerance plus a
    prediction error of the same size), and
    |drag_coupled / drag_predicted - 1| <= drag tolerance (default 0.05:
    twice the 2.4% reproducibility of one consistent state, docs/benchmarks.md)

A coupled solve that does not converge, or that snaps to the other branch,
is a disagreement (named as such). Results in
CASE/postProcessing/continuation/coupledVerification.{json,csv}, each point
saved when it is done (a killed run resumes; --fresh starts over); the work
folders in CASE/continuationWork/coupled/. Exit 0 when every point agrees,
1 when one does not or a solve failed, 2 on bad input."""
import argparse
import csv
import json
import math
import os
import shutil
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import velocityLoop  # noqa: E402  (Context, foam_path, fmt: one definition)
from snapfoamloop import coupling, foamdict, foamrun  # noqa: E402
from snapfoamloop.config import LoopConfig  # noqa: E402

REPRODUCIBILITY_DRAG = 0.024   # docs/benchmarks.md, "How well a consistent state is reproduced"


class InputError(RuntimeError):
    pass


def stable_states(rows, names, U):
    """[(branch, q, drag, lift)] of every stable stretch of branches.csv that
    brackets U (interpolated linearly between its two points)."""
    out = []
    by_branch = {}
    for r in rows:
        by_branch.setdefault(r["branch"], []).append(r)
    for b, pts in by_branch.items():
        pts.sort(key=lambda r: int(r["point"]))
        stretch, taken = 0, set()
        for a, c in zip(pts, pts[1:]):
            if a["stable"] != "1" or c["stable"] != "1":
                stretch += 1    # an unstable point ends a stable stretch
                continue
            ua, uc = float(a["U"]), float(c["U"])
            if stretch in taken or ua == uc or not (min(ua, uc) <= U <= max(ua, uc)):
                continue
            t = (U - ua) / (uc - ua)

            def mix(key):
                return float(a[key]) + t * (float(c[key]) - float(a[key]))
            out.append((int(b), [mix(n) for n in names], mix("drag"), mix("lift")))
            taken.add(stretch)   # one state per stretch (between folds it crosses U once)
    return out


def read_branches(case):
    path = os.path.join(case, "postProcessing", "continuation", "branches.csv")
    if not os.path.isfile(path):
        raise InputError(f"no {path}: run the continuation first (scripts/continuationStudy.py)")
    with open(path) as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise InputError(f"{path} has no branch points")
    fixed = ("branch", "point", "lambda", "U")
    head = list(rows[0])
    names = head[len(fixed):head.index("drag")]
    return rows, names


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("case", nargs="?", default=".")
    ap.add_argument("--velocities", required=True, help="comma-separated, m/s")
    ap.add_argument("--apps", default=os.path.join(os.environ.get("SNAPFOAM_BUILD_DIR", "build"), "apps"))
    ap.add_argument("--np", type=int, help="processes per solve (default: the case's)")
    ap.add_argument("--tolerance", type=float, help="scaled distance (default 2 x fixedPointTolerance)")
    ap.add_argument("--drag-tolerance", type=float, default=2 * REPRODUCIBILITY_DRAG)
    ap.add_argument("--fresh", action="store_true")
    a = ap.parse_args(argv)
    case = os.path.abspath(a.case)
    try:
        velocities = [float(v) for v in a.velocities.split(",")]
        if not velocities or any(not math.isfinite(v) or v <= 0 for v in velocities):
            raise ValueError
    except ValueError:
        print(f"coupledVerification: --velocities {a.velocities!r}: positive numbers, comma-separated",
              file=sys.stderr)
        return 2
    try:
        rows, names = read_branches(case)
        cfg = LoopConfig(case)
    except (InputError, foamdict.DictError, OSError) as e:
        print(f"coupledVerification: {e}", file=sys.stderr)
        return 2
    cfg.scheme = "movingMesh"
    if a.np:
        cfg.np = a.np
    tolerance = a.tolerance if a.tolerance is not None else 2 * cfg.tolerance
    out_dir = os.path.join(case, "postProcessing", "continuation")
    record_path = os.path.join(out_dir, "coupledVerification.json")
    work_root = os.path.join(case, "continuationWork", "coupled")
    if a.fresh:
        shutil.rmtree(work_root, ignore_errors=True)
        if os.path.exists(record_path):
            os.remove(record_path)
    done = []
    if os.path.isfile(record_path):
        with open(record_path) as f:
            done = json.load(f).get("points", [])
    rule = (f"scaled distance <= {tolerance:g} and |drag_coupled / drag_predicted - 1| <= {a.drag_tolerance:g}, "
            "the coupled solve converged on the predicted state's branch")
    points = [(U, b, q, d, l) for U in velocities for (b, q, d, l) in stable_states(rows, names, U)]
    missing = [U for U in velocities if not any(p[0] == U for p in points)]
    print(f"coupledVerification: {len(points)} stable states of the diagram at {', '.join(f'{U:g}' for U in velocities)}"
          f" m/s ({rule})" + (f"; none at {missing} m/s" if missing else ""), flush=True)
    t_start = time.time()

    def save():
        os.makedirs(out_dir, exist_ok=True)
        tmp = record_path + ".tmp"
        with open(tmp, "w") as f:
            json.dump({"rule": rule, "tolerance": tolerance, "dragTolerance": a.drag_tolerance,
                       "coordinates": names, "scheme": "movingMesh", "points": done,
                       "missingVelocities": missing,
                       "allAgree": bool(done) and all(p["agrees"] for p in done)}, f, indent=1)
        os.replace(tmp, record_path)

    for k, (U, branch, q_pred, drag_pred, lift_pred) in enumerate(points):
        tag = f"U{U:g}-b{branch}-{sum(1 for p in points[:k] if p[0] == U and p[1] == branch)}"
        if any(p["tag"] == tag for p in done):
            print(f"coupledVerification: {tag}: done, kept")
            continue
        work = os.path.join(work_root, tag)
        shutil.rmtree(work, ignore_errors=True)
        os.makedirs(work)
        ctx = velocityLoop.Context(case, work, os.path.abspath(a.apps), cfg, print)
        scheme = coupling.SCHEMES["movingMesh"](ctx, cfg)
        t0 = time.time()
        try:
            out = scheme.advance(U, q_pred, "solve")
        except (foamrun.StageError, coupling.CouplingError) as e:
            done.append({"tag": tag, "U": U, "branch": branch, "qPredicted": q_pred, "agrees": False,
                         "why": f"the coupled solve failed: {e}"})
            save()
            print(f"coupledVerification: {tag}: FAILED: {e}", file=sys.stderr)
            continue
        dist = coupling.scaled_norm([x - y for x, y in zip(out.q, q_pred)], ctx.scale)
        drag_rel = out.flow.drag / drag_pred - 1 if drag_pred else float("nan")
        why = []
        if not out.converged:
            why.append(f"not converged ({out.coupled_end}, residual {out.residual})")
        if out.snapped:
            why.append("the coupled solve snapped to another branch")
        if not dist <= tolerance:
            why.append(f"scaled distance {dist:.3g} > {tolerance:g}")
        if not abs(drag_rel) <= a.drag_tolerance:
            why.append(f"drag differs by {100 * drag_rel:+.2g}%")
        done.append({"tag": tag, "U": U, "branch": branch, "qPredicted": q_pred, "qCoupled": list(out.q),
                     "scaledDistance": dist, "dragPredicted": drag_pred, "dragCoupled": out.flow.drag,
                     "dragRelDiff": drag_rel, "liftPredicted": lift_pred, "liftCoupled": out.flow.lift,
                     "converged": out.converged, "end": out.coupled_end, "residual": out.residual,
                     "snapped": out.snapped, "remeshes": out.remeshes, "wall_s": round(time.time() - t0, 1),
                     "agrees": not why, "why": "; ".join(why)})
        save()
        left = len(points) - k - 1
        mean = (time.time() - t_start) / (k + 1)
        print(f"coupledVerification: [{k + 1}/{len(points)}] {tag}: scaled distance {dist:.3g}, drag "
              f"{out.flow.drag:.4g} N against {drag_pred:.4g} N predicted ({100 * drag_rel:+.2g}%), "
              f"{'agrees' if not why else 'DISAGREES: ' + '; '.join(why)}; about {left * mean / 60:.1f} min left",
              flush=True)
        velocityLoop.prune(work, set())   # logs and records stay, meshes and fields go
    save()
    with open(os.path.join(out_dir, "coupledVerification.csv"), "w", newline="") as f:
        keys = ["tag", "U", "branch", "scaledDistance", "dragPredicted", "dragCoupled", "dragRelDiff",
                "liftPredicted", "liftCoupled", "converged", "end", "residual", "snapped", "remeshes", "wall_s",
                "agrees", "why"]
        w = csv.DictWriter(f, fieldnames=keys, extrasaction="ignore")
        w.writeheader()
        w.writerows(done)
    bad = [p["tag"] for p in done if not p["agrees"]]
    print(f"coupledVerification: {len(done) - len(bad)} of {len(done)} states agree"
          + (f"; NOT: {', '.join(bad)}" if bad else "") + f" ({record_path})")
    return 1 if bad or not done else 0


if __name__ == "__main__":
    sys.exit(main())
