#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Density of the shell's STL triangulation (constant/shellProperties
surface { nx ny }) and the face mapping, at one velocity and a fixed shape.

Usage: bench/surfaceDensity.py CASE --out DIR [--apps DIR] [--np 2] [--U 25]
           [--grids 40x15,80x30,160x60] [--iterations 400]
           [--reuse STOPPINGRULE_JSON] [--analyse]

Per grid: the consistent upward-branch shape q(U) of the moving-mesh loop
record, the surface written at nx x ny (snappyHexMesh's surface refinement
unchanged), one plain flow solve through the loop's FlowSolver path (fresh
coarse mesh, uniform start, np 2) run to exactly --iterations SIMPLE
iterations (shellForces stopOnConvergence no), so every grid is compared at
the same iteration count; the case's own window rule (30 iterations, 2e-3,
cap 400) is replayed on each history too. The default grid's solve is the
stopping-rule study's solve at that U when --reuse names its json (the same
surface, mesh, start and solver: its first --iterations iterations are this
run), else it is run. Per grid: cells, baffle faces, unmapped faces
(outsidePlanform, farFromSurface) and the largest face distance from the
surface (shellForces result.json / .dat), drag, lift, F_q, snappyHexMesh
time, solver clock to the end and to the window stop; the error of each
quantity against the finest grid. DIR/surfaceDensity.json (resumable),
.csv, .png."""
import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import flowKnobs as fk  # noqa: E402


def grid_of(s):
    nx, ny = (int(v) for v in s.lower().split("x"))
    return nx, ny


def record_of(h, res_data, iterations, extra):
    n = min(iterations, len(h["iteration"]))
    i = n - 1
    iw = fk.window_stop(h, 30, 2e-3, 40)
    iw = min(iw, 399) if iw is not None else min(399, i)
    trunc = {k: (v[:n] if isinstance(v, list) else v) for k, v in h.items()}
    out = {"iterationsCompared": h["iteration"][i], "values": fk.values_at(h, i),
           "solverClockToEnd_s": h["clock"][i], "solverCPUToEnd_s": h["cpu"][i],
           "windowStopIteration": h["iteration"][iw], "valuesAtWindowStop": fk.values_at(h, iw),
           "solverClockToWindowStop_s": h["clock"][iw],
           "faces": h["faces"][i] if h.get("faces") else None,
           "outsidePlanform": h["outsidePlanform"][i] if h.get("outsidePlanform") else None,
           "farFromSurface": h["farFromSurface"][i] if h.get("farFromSurface") else None,
           "maxDistance": h["maxDistance"][i] if h.get("maxDistance") else None,
           "history": trunc}
    mp = (res_data or {}).get("mapping") or {}
    out["resultMapping"] = {k: v for k, v in mp.items() if not isinstance(v, list)}
    out["timing"] = (res_data or {}).get("timing")
    out.update(extra)
    return out


def main(argv=None):
    ap = fk.study_parser(__doc__)
    ap.add_argument("--U", type=float, default=25.0)
    ap.add_argument("--grids", default="40x15,80x30,160x60")
    ap.add_argument("--iterations", type=int, default=400)
    ap.add_argument("--reuse")
    ap.add_argument("--analyse", action="store_true")
    a = ap.parse_args(argv)
    case, out_dir, apps, path, results = fk.open_study(a, "surfaceDensity")
    q = fk.states()[a.U]
    if not a.analyse:
        for g in a.grids.split(","):
            nx, ny = grid_of(g)
            key = f"{nx}x{ny}"
            if any(r["grid"] == key and r["U"] == a.U and r["iterationsCompared"] >= a.iterations
                   for r in results["runs"]):
                fk.log_print(f"{key}: done, skipped")
                continue
            if (nx, ny) == (80, 30) and a.reuse and os.path.isfile(a.reuse):
                src = fk.load_json(a.reuse, {"runs": []})
                run = next((r for r in src["runs"] if r["U"] == a.U and r["np"] == a.np), None)
                if run and len(run["history"]["iteration"]) >= a.iterations:
                    if not run["history"].get("maxDistance"):
                        # an older record without the column: from that solve's kept .dat
                        import glob
                        dats = glob.glob(os.path.join(os.path.dirname(os.path.abspath(a.reuse)), "work",
                                                      f"U{a.U:g}", "postProcessing", "shellForces", "*",
                                                      "shellForces*.dat"))
                        if dats:
                            run["history"]["maxDistance"] = fk.read_dat(dats[0]).get("maxDistance")
                    rec = record_of(run["history"], {"mapping": {"outsidePlanform": run.get("outsidePlanform"),
                                                                 "farFromSurface": run.get("farFromSurface")}},
                                    a.iterations,
                                    {"grid": key, "nx": nx, "ny": ny, "U": a.U, "q": q, "np": a.np,
                                     "cells": run.get("cells"), "snappyHexMesh_s": run.get("snappyHexMesh_s"),
                                     "source": f"stoppingRule solve at {a.U:g} m/s ({a.reuse}), "
                                               f"first {a.iterations} iterations",
                                     "date": run.get("date")})
                    results["runs"] = [r for r in results["runs"] if r["grid"] != key] + [rec]
                    fk.save_json(path, results)
                    fk.log_print(f"{key}: from the stopping-rule solve")
                    continue
            solver = fk.StudySolver(case, apps, a.np, "coarse", end_time=a.iterations,
                                    shell_forces={"stopOnConvergence": "no"}, surface={"nx": nx, "ny": ny},
                                    require_converged=False)
            folder = os.path.join(out_dir, "work", f"{key}-U{a.U:g}")
            fk.log_print(f"{key}: {a.U:g} m/s, q = {q}, {a.iterations} iterations ({folder})")
            t0 = time.time()
            res = solver.solve(folder, q, a.U)
            wall = time.time() - t0
            h = fk.history(res.directory)
            rec = record_of(h, res.data, a.iterations,
                            {"grid": key, "nx": nx, "ny": ny, "U": a.U, "q": q, "np": a.np, "wall_s": round(wall, 1),
                             "cells": res.data.get("cells"), "attempt": res.data.get("attempt"),
                             **fk.stage_seconds(res.directory), "source": "run here",
                             "date": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())})
            results["runs"] = [r for r in results["runs"] if r["grid"] != key] + [rec]
            fk.save_json(path, results)
            fk.prune_fields(res.directory)
            fk.log_print(f"{key}: {wall:.0f} s, {rec['cells']} cells, drag {rec['values']['drag']:.5g} N, "
                         f"unmapped {rec['outsidePlanform']}/{rec['farFromSurface']}")
    analyse(results, out_dir, case, a.U)


def analyse(results, out_dir, case, U):
    import csv
    runs = sorted((r for r in results["runs"] if r["U"] == U), key=lambda r: r["nx"] * r["ny"])
    if not runs:
        return
    finest = runs[-1]
    names = list(finest["values"].keys())
    rows = []
    for r in runs:
        row = {"grid": r["grid"], "cells": r["cells"], "baffleFaces": r.get("faces"),
               "outsidePlanform": r.get("outsidePlanform"), "farFromSurface": r.get("farFromSurface"),
               "maxDistance_m": r.get("maxDistance"),
               "iterations": r["iterationsCompared"]}
        for c in names:
            row[c] = r["values"][c]
        for c in names:
            row[f"err_{c}_pct_vs_{finest['grid']}"] = round(100 * (r["values"][c] - finest["values"][c]) /
                                                            abs(finest["values"][c]), 4)
        row["windowStopIteration"] = r["windowStopIteration"]
        for c in names:
            row[f"errAtWindowStop_{c}_pct_vs_{finest['grid']}"] = round(
                100 * (r["valuesAtWindowStop"][c] - finest["valuesAtWindowStop"][c]) /
                abs(finest["valuesAtWindowStop"][c]), 4)
        row["snappyHexMesh_s"] = r.get("snappyHexMesh_s")
        row["solverClockToEnd_s"] = r["solverClockToEnd_s"]
        row["solverClockToWindowStop_s"] = r["solverClockToWindowStop_s"]
        row["fullMapping_s"] = (r.get("timing") or {}).get("fullMappingSeconds")
        row["source"] = r.get("source")
        rows.append(row)
    with open(os.path.join(out_dir, "surfaceDensity.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)
    fk.save_json(os.path.join(out_dir, "surfaceDensity-summary.json"), {"U": U, "finest": finest["grid"], "rows": rows})
    for row in rows:
        print("  ".join(f"{k}={v}" for k, v in row.items()))
    plot(rows, runs, names, finest, os.path.join(out_dir, "surfaceDensity.png"), case, U)


def plot(rows, runs, names, finest, path, case, U):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    plt.rcParams.update({"font.size": 11})
    fig, axes = plt.subplots(1, 2, figsize=(14, 5.5))
    ax = axes[0]
    cost = [r.get("snappyHexMesh_s") or 0 for r in rows]   # the grid's own cost; the solver clock is the same work
    for c, m in zip(names, "osv^D"):
        err = [max(abs(r[f"err_{c}_pct_vs_{finest['grid']}"]), 1e-4) for r in rows[:-1]]
        ax.semilogy(cost[:-1], err, marker=m, label=c)
        for x, y, r in zip(cost[:-1], err, rows[:-1]):
            ax.annotate(r["grid"], (x, y), fontsize=8, xytext=(3, 3), textcoords="offset points")
    ax.set_xlabel("cost that depends on the grid: snappyHexMesh time (s, shared machine)")
    ax.set_ylabel(f"|error| against the {finest['grid']} grid (%)")
    ax.set_title("Error against cost (the same 300 solver iterations on each grid)")
    ax.grid(alpha=0.3, which="both")
    ax.legend()
    ax = axes[1]
    ntri = [r["nx"] * r["ny"] for r in runs]
    for c, m in zip(names, "osv^D"):
        ax.semilogx(ntri, [r["values"][c] / finest["values"][c] for r in runs], marker=m, label=c)
    ax.set_xlabel("surface grid cells nx x ny (whole span)")
    ax.set_ylabel(f"value / value on the {finest['grid']} grid")
    ax.set_title(f"Forces at {runs[0]['iterationsCompared']} iterations; unmapped faces (outside/far): " +
                 ", ".join(f"{r['grid']} {r.get('outsidePlanform'):g}/{r.get('farFromSurface'):g}" for r in runs),
                 fontsize=9)
    ax.grid(alpha=0.3, which="both")
    ax.legend()
    fig.suptitle(f"STL triangulation density: {os.path.basename(case)}, coarse, simpleFoam kEpsilon, {U:g} m/s, "
                 f"fixed consistent shape (loop-movingMesh), uniform start, np 2")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    main()
