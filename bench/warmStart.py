#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Warm start of one flow solve: uniform fields against the previous
velocity's solution mapped onto a fresh mesh (the fixedPoint scheme's start)
and against the previous velocity's mesh moved to the new shape with its
fields (the movingMesh scheme's start, apps/shellSimpleFoam).

Usage: bench/warmStart.py CASE --out DIR [--apps DIR] [--np 2]
           [--pairs 10:15,20:25,30:35] [--starts uniform,mapped,moved]
           [--reuse STOPPINGRULE_JSON] [--analyse]

Per pair U_prev:U, shapes q_prev = q(U_prev), q = q(U) (the consistent
upward branch of the moving-mesh loop record), both fixed:
- warm-up (untimed for the comparison): a plain flow solve at U_prev on
  q_prev (FlowSolver path: fresh coarse mesh, uniform start, the case's
  stopping rule), whose fields are the previous solution;
- uniform: the solve at U on q from uniform fields (FlowSolver, the case's
  rule). With --reuse naming the stopping-rule study's json, its long solve
  at U (the same mesh, start and solver) gives the iteration where the
  case's rule stops (the .dat's own converged flag) and the clock there,
  instead of a new solve;
- mapped: the same solve with the warm-up's solution mapped in (mapFields
  -consistent, as foamrun.FlowSolver.solve does for the fixed point);
- moved: apps/shellSimpleFoam on the warm-up's mesh and fields
  (movingmesh.MovingMeshSolver, as the movingMesh scheme starts a velocity),
  the first motion taking the mesh from q_prev to q; then no further shell
  update moves it (fixedPointTolerance set to 10, the largest shellSimpleFoam
  accepts, in the solve folder's velocityLoop: the consistent shape's scaled
  updates are far below it; firstCoupling 40, couplingInterval 1: every update is
  "consistent", so the run is a flow solve at the fixed shape q and ends
  when shellForces' window rule is met, the same rule as the others).
Measured: SIMPLE iterations to the stop, solver clock, wall time of the whole
step (meshing, mapping, decomposition included), drag, lift, F_q, and the
iteration at which the case's window rule is met replayed on each
per-iteration record (a check of the solvers' own stop).
DIR/warmStart.json (resumable: a finished (pair, start) is not run again),
.csv, .png."""
import os
import re
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import flowKnobs as fk  # noqa: E402
from snapfoamloop import movingmesh  # noqa: E402


class FrozenShellSolver(movingmesh.MovingMeshSolver):
    """shellSimpleFoam as a flow solve at a fixed shape after the first
    motion: every shell update is within the tolerance (10), so none
    moves the mesh, and the run ends when the forces have settled."""

    def __init__(self, *args, cap=600, **kw):
        super().__init__(*args, **kw)
        self.cap = cap

    def _prepare(self, case, q, U, safe):
        super()._prepare(case, q, U, safe)
        p = os.path.join(case, "system", "velocityLoop")
        with open(p) as f:
            t = f.read()
        t, n = re.subn(r"^(fixedPointTolerance\s+)[^;]*;", r"\g<1>10;", t, count=1, flags=re.M)
        assert n == 1, p
        with open(p, "w") as f:
            f.write(t)
        p = os.path.join(case, "system", "shellCoupling")
        with open(p) as f:
            t = f.read()
        for key, v in (("couplingInterval", 1), ("firstCoupling", 40), ("maxCouplings", 100000),
                       ("maxIterations", self.cap)):
            t, n = re.subn(rf"^({key}\s+)[^;]*;", rf"\g<1>{v};", t, count=1, flags=re.M)
            assert n == 1, (p, key)
        with open(p, "w") as f:
            f.write(t)


def case_rule_stop(h):
    """Index of the iteration where the case's rule stops: shellForces'
    own converged flag of the .dat (tolerance 2e-3 there), else the replay,
    capped at 400."""
    for i, c in enumerate(h["converged"]):
        if c and h["iteration"][i] >= 40:
            return min(i, 399)
    i = fk.window_stop(h, 30, 2e-3, 40)
    return min(i if i is not None else len(h["iteration"]) - 1, 399)


def entry(h, i):
    return {"iterations": h["iteration"][i], "solverClock_s": h["clock"][i], "solverCPU_s": h["cpu"][i],
            **fk.values_at(h, i)}


def main(argv=None):
    ap = fk.study_parser(__doc__)
    ap.add_argument("--pairs", default="10:15,20:25,30:35")
    ap.add_argument("--starts", default="uniform,mapped,moved")
    ap.add_argument("--reuse")
    ap.add_argument("--long", type=int, default=0,
                    help="also run the mapped start to exactly this many iterations (start 'mappedLong'): "
                         "the stop error of a warm start against its own settled value")
    ap.add_argument("--analyse", action="store_true")
    a = ap.parse_args(argv)
    case, out_dir, apps, path, results = fk.open_study(a, "warmStart")
    qs = fk.states()
    pairs = [tuple(float(v) for v in p.split(":")) for p in a.pairs.split(",")]
    starts = a.starts.split(",")

    def done(key, start):
        return any(r["pair"] == key and r["start"] == start for r in results["runs"])

    def store(rec):
        results["runs"] = [r for r in results["runs"] if not (r["pair"] == rec["pair"] and r["start"] == rec["start"])]
        results["runs"].append(rec)
        fk.save_json(path, results)

    if not a.analyse:
        reuse = fk.load_json(a.reuse, {"runs": []}) if a.reuse else {"runs": []}
        for U_prev, U in pairs:
            key = f"{U_prev:g}:{U:g}"
            q_prev, q = qs[U_prev], qs[U]
            base = {"pair": key, "U_prev": U_prev, "U": U, "q_prev": q_prev, "q": q, "np": a.np}
            work = os.path.join(out_dir, "work", key.replace(":", "-"))
            os.makedirs(work, exist_ok=True)
            if "uniform" in starts and not done(key, "uniform"):
                long = next((r for r in reuse["runs"] if r["U"] == U and r["np"] == a.np), None)
                if long:
                    h = long["history"]
                    i = case_rule_stop(h)
                    store(dict(base, start="uniform", **entry(h, i), end="window (replayed on the long solve)",
                               wall_s=None, snappyHexMesh_s=long.get("snappyHexMesh_s"), mapped=False,
                               source=f"stoppingRule long solve at {U:g} m/s ({a.reuse})", date=long.get("date")))
                    fk.log_print(f"{key} uniform: from the stopping-rule solve, {h['iteration'][i]} iterations")
                else:
                    solver = fk.StudySolver(case, apps, a.np, "coarse", require_converged=False)
                    folder = os.path.join(work, "uniform")
                    fk.log_print(f"{key} uniform: {U:g} m/s on q({U:g}) from uniform fields")
                    t0 = time.time()
                    res = solver.solve(folder, q, U)
                    wall = time.time() - t0
                    h = fk.history(folder)
                    i = len(h["iteration"]) - 1
                    store(dict(base, start="uniform", **entry(h, i), end="window" if res.converged else "cap",
                               replayedStop=h["iteration"][case_rule_stop(h)], wall_s=round(wall, 1),
                               mapped=False, **fk.stage_seconds(folder), source="run here",
                               date=time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())))
                    fk.prune_fields(folder)
                    fk.log_print(f"{key} uniform: {h['iteration'][i]} iterations, {wall:.0f} s")
            need_warm = any(s in starts and not done(key, s) for s in ("mapped", "moved"))
            warm = os.path.join(work, "warm")
            if need_warm:
                if not (os.path.isdir(warm) and movingmesh.latest_time(warm)
                        and os.path.isdir(os.path.join(warm, "constant", "polyMesh"))):
                    solver = fk.StudySolver(case, apps, a.np, "coarse", require_converged=False)
                    fk.log_print(f"{key} warm-up: {U_prev:g} m/s on q({U_prev:g}) from uniform fields")
                    t0 = time.time()
                    res = solver.solve(warm, q_prev, U_prev)
                    fk.log_print(f"{key} warm-up: {res.iterations} iterations, {time.time() - t0:.0f} s, "
                                 f"drag {res.drag:.5g} N")
            if "mapped" in starts and not done(key, "mapped"):
                solver = fk.StudySolver(case, apps, a.np, "coarse", require_converged=False)
                folder = os.path.join(work, "mapped")
                fk.log_print(f"{key} mapped: {U:g} m/s on q({U:g}), fields mapped from the warm-up")
                t0 = time.time()
                res = solver.solve(folder, q, U, previous=warm)
                wall = time.time() - t0
                h = fk.history(folder)
                i = len(h["iteration"]) - 1
                store(dict(base, start="mapped", **entry(h, i), end="window" if res.converged else "cap",
                           replayedStop=h["iteration"][case_rule_stop(h)], wall_s=round(wall, 1),
                           mapped=res.mapped, mapReason=res.map_reason, **fk.stage_seconds(folder),
                           source="run here", date=time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())))
                fk.prune_fields(folder)
                fk.log_print(f"{key} mapped: {h['iteration'][i]} iterations, {wall:.0f} s, mapped {res.mapped}")
            if a.long and not done(key, "mappedLong"):
                if not (os.path.isdir(warm) and movingmesh.latest_time(warm)):
                    solver = fk.StudySolver(case, apps, a.np, "coarse", require_converged=False)
                    fk.log_print(f"{key} warm-up (again, for mappedLong): {U_prev:g} m/s on q({U_prev:g})")
                    solver.solve(warm, q_prev, U_prev)
                solver = fk.StudySolver(case, apps, a.np, "coarse", end_time=a.long,
                                        shell_forces={"stopOnConvergence": "no"}, require_converged=False)
                folder = os.path.join(work, "mappedLong")
                fk.log_print(f"{key} mappedLong: {U:g} m/s on q({U:g}), mapped, {a.long} iterations")
                t0 = time.time()
                res = solver.solve(folder, q, U, previous=warm)
                h = fk.history(folder)
                n = len(h["iteration"])
                settled = fk.values_at(h, n - 1)
                stops = {}
                for w, tol in ((30, 5e-3), (30, 2e-3), (30, 1e-3), (30, 1e-4), (60, 2e-3), (60, 1e-3)):
                    i = fk.window_stop(h, w, tol, 40)
                    if i is None:
                        stops[f"window {w}, tol {tol:g}"] = None
                        continue
                    v = fk.values_at(h, i)
                    stops[f"window {w}, tol {tol:g}"] = {
                        "iterations": h["iteration"][i],
                        "maxErr_pct": max(abs(100 * (v[c] - settled[c]) / settled[c]) for c in v),
                        "dragErr_pct": 100 * (v["drag"] - settled["drag"]) / settled["drag"]}
                store(dict(base, start="mappedLong", **entry(h, n - 1), end=f"fixed {a.long}", settled=settled,
                           stops=stops, wall_s=round(time.time() - t0, 1), mapped=res.mapped, source="run here",
                           history=h, date=time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())))
                fk.prune_fields(folder)
                fk.log_print(f"{key} mappedLong: settled drag {settled['drag']:.5g} N; stops {stops}")
            if "moved" in starts and not done(key, "moved"):
                solver = FrozenShellSolver(case, apps, a.np, "coarse", 0, log=fk.log_print)
                folder = os.path.join(work, "moved")
                fk.log_print(f"{key} moved: {U:g} m/s, the warm-up's mesh moved to q({U:g}) with its fields")
                t0 = time.time()
                run = solver._one(folder, q, U, warm, {"q": q_prev}, False)
                wall = time.time() - t0
                rec = run["record"]
                motions = rec.get("motions", [])
                first = {k: motions[0].get(k) for k in ("ok", "maxDisplacement", "maxNonOrtho", "newWrongFaces",
                                                         "wrongFaces", "meshOk", "valid", "seconds")} if motions else None
                try:
                    h = fk.history(folder, "log.shellSimpleFoam")
                except RuntimeError:
                    h = None   # the first motion was rejected: no iteration was run
                if h and h["iteration"]:
                    i = len(h["iteration"]) - 1
                    vals = entry(h, i)
                    replayed = h["iteration"][min(fk.window_stop(h, 30, 2e-3, 40) or i, i)]
                else:
                    vals = {"iterations": 0, "solverClock_s": None, "solverCPU_s": None, "drag": None,
                            "lift": None}
                    replayed = None
                store(dict(base, start="moved", **vals, end=rec.get("end"), mesh=run["mesh"],
                           replayedStop=replayed, firstMotion=first,
                           wall_s=round(wall, 1), mapped=run["flow"].mapped, mapReason=run["flow"].map_reason,
                           source="run here", date=time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())))
                fk.prune_fields(folder)
                fk.log_print(f"{key} moved: {rec.get('end')} after {vals['iterations']} iterations, {wall:.0f} s, "
                             f"{run['mesh']} mesh, first motion {first}")
            if all(done(key, s) for s in starts) and os.path.isdir(warm):
                fk.prune_fields(warm)
    analyse(results, out_dir, case, pairs)


def analyse(results, out_dir, case, pairs):
    import csv
    rows = []
    for U_prev, U in pairs:
        key = f"{U_prev:g}:{U:g}"
        by = {r["start"]: r for r in results["runs"] if r["pair"] == key}
        uni = by.get("uniform")
        for start in ("uniform", "mapped", "moved"):
            r = by.get(start)
            if not r:
                continue
            row = {"pair": key, "start": start, "iterations": r["iterations"], "end": r["end"],
                   "replayedStop": r.get("replayedStop"), "solverClock_s": r["solverClock_s"],
                   "wall_s": r.get("wall_s"), "snappyHexMesh_s": r.get("snappyHexMesh_s"),
                   "drag": r["drag"], "lift": r["lift"]}
            for c in ("F_q1", "F_q3", "F_q4"):
                row[c] = r.get(c)
            if uni and start != "uniform" and r.get("drag") is not None:
                row["iterationRatio_vs_uniform"] = round(r["iterations"] / uni["iterations"], 3)
                row["clockRatio_vs_uniform"] = round(r["solverClock_s"] / uni["solverClock_s"], 3) \
                    if uni["solverClock_s"] else None
                row["dragDiff_vs_uniform_pct"] = round(100 * (r["drag"] - uni["drag"]) / abs(uni["drag"]), 3)
            if start == "moved":
                row["firstMotion"] = r.get("firstMotion")
            row["source"] = r.get("source")
            rows.append(row)
    if not rows:
        return
    fields = []
    for r in rows:
        fields += [k for k in r if k not in fields]
    with open(os.path.join(out_dir, "warmStart.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields)
        w.writeheader()
        w.writerows(rows)
    longs = [{k: r[k] for k in ("pair", "iterations", "settled", "stops", "end")}
             for r in results["runs"] if r["start"] == "mappedLong"]
    fk.save_json(os.path.join(out_dir, "warmStart-summary.json"), {"rows": rows, "mappedLong": longs})
    for r in longs:
        print(f"mappedLong {r['pair']} ({r['end']}): settled {r['settled']}")
        for name, st in r["stops"].items():
            print(f"   {name}: {st}")
    for r in rows:
        print("  ".join(f"{k}={v}" for k, v in r.items() if k != "source"))
    plot(rows, os.path.join(out_dir, "warmStart.png"), case, longs)


def plot(rows, path, case, longs=()):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    plt.rcParams.update({"font.size": 11})
    fig, axes = plt.subplots(1, 3, figsize=(20, 5.8))
    pairs = list(dict.fromkeys(r["pair"] for r in rows))
    colours = {"uniform": "tab:gray", "mapped": "tab:blue", "moved": "tab:orange"}
    labels = {"uniform": "uniform start", "mapped": "mapped (mapFields, fixedPoint's start)",
              "moved": "moved mesh (shellSimpleFoam, movingMesh's start)"}
    for k, start in enumerate(("uniform", "mapped", "moved")):
        xs, its, clk = [], [], []
        for j, p in enumerate(pairs):
            r = next((x for x in rows if x["pair"] == p and x["start"] == start), None)
            if r:
                xs.append(j + (k - 1) * 0.27)
                its.append(r["iterations"])
                clk.append(r["solverClock_s"] or 0)
        axes[0].bar(xs, its, width=0.26, color=colours[start], label=labels[start])
        axes[1].bar(xs, clk, width=0.26, color=colours[start], label=labels[start])
        ends = [next(x for x in rows if x["pair"] == p and x["start"] == start)["end"] for p in pairs
                if any(x["pair"] == p and x["start"] == start for x in rows)]
        for x, v, e in zip(xs, its, ends):
            axes[0].annotate(str(v) if e != "remesh" else "first motion\nrejected:\nremesh", (x, v), ha="center",
                             va="bottom", fontsize=8)
    ax = axes[2]
    for start, m in (("mapped", "s"), ("moved", "^")):
        for r in rows:
            if r["start"] == start and r.get("dragDiff_vs_uniform_pct") is not None:
                ax.semilogy(r["iterations"], max(abs(r["dragDiff_vs_uniform_pct"]), 1e-3), marker=m, ls="none",
                            color=colours[start], markersize=9)
                ax.annotate(r["pair"].replace(":", "->"), (r["iterations"], abs(r["dragDiff_vs_uniform_pct"])),
                            fontsize=8, xytext=(4, 2), textcoords="offset points")
        ax.plot([], [], marker=m, ls="none", color=colours[start],
                label=f"{start}, the case's rule: drag vs the uniform start's stop")
    for L in longs:
        pts = [(st["iterations"], abs(st["dragErr_pct"]), name) for name, st in L["stops"].items() if st]
        ax.semilogy([p[0] for p in pts], [max(p[1], 1e-3) for p in pts], "o--", color="tab:blue", alpha=0.7,
                    label=f"mapped {L['pair'].replace(':', '->')}: each rule vs its own iteration 400")
        for x, y, name in pts:
            ax.annotate(name.replace("window ", "w").replace(", tol ", " "), (x, y), fontsize=8, xytext=(4, -10),
                        textcoords="offset points")
    ax.axhline(0.1, color="k", lw=0.8, ls="--")
    ax.set_xlabel("SIMPLE iterations to the stop")
    ax.set_ylabel("|drag error| at the stop (%)")
    ax.set_title("Error against cost of the warm starts")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    for ax in axes[:2]:
        ax.set_xticks(range(len(pairs)))
        ax.set_xticklabels([p.replace(":", " -> ") + " m/s" for p in pairs])
        ax.grid(alpha=0.3, axis="y")
        ax.legend(fontsize=9)
        ax.set_ylim(0, 1.25 * ax.get_ylim()[1])
    axes[0].set_ylabel("SIMPLE iterations to the case's stop (window 30, 2e-3)")
    axes[1].set_ylabel("solver clock time to the stop (s, shared machine: noisy)")
    fig.suptitle(f"Warm start of one flow solve at a fixed shape: {os.path.basename(case)}, coarse, simpleFoam "
                 f"kEpsilon, np 2, shapes q(U) of loop-movingMesh")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    main()
