#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""The steady solve's stopping rule: one long solve per velocity, every rule
replayed on its per-iteration record.

Usage: bench/stoppingRule.py CASE --out DIR [--apps DIR] [--np 2]
           [--velocities 15,25,35] [--iterations 1500] [--analyse]

Per U: the consistent upward-branch shape q(U) of the moving-mesh loop record
(docs/benchmarks/loops/loop-movingMesh.csv), fixed; one plain flow solve
through the loop's FlowSolver path (fresh coarse mesh, uniform start, np 2)
with endTime = --iterations and shellForces' stopOnConvergence no, so it
runs every iteration. shellForces writes drag, lift and F_q every iteration
(postProcessing/shellForces/0/shellForces.dat); the log gives the initial
residuals and the clock per iteration. Both are kept in DIR/stoppingRule.json
(a finished U is not run again).

Analysis (DIR/stoppingRule.csv, .png, summary in stoppingRule-summary.json):
the settled value of each quantity is its value at the last iteration, with
its drift (range over the last 20% of the iterations, relative). Each
candidate rule (shellForces' window rule at window 30/60 and tolerance 1e-2,
2e-3 = the case's, 1e-3, 1e-4, the case's iteration cap 400 included where
it applies; residual rules as fvSolution residualControl would apply them;
fixed iteration counts) stops at an iteration; there the error of drag, lift
and each F_q against settled is taken, relative to the settled value. The
cheapest rule whose largest error over the quantities and velocities is
below 0.5% (0.1%) is named."""
import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import flowKnobs as fk  # noqa: E402

CASE_RULE = {"window": 30, "tolerance": 2e-3, "minIterations": 40, "cap": 400}


def rules(n_its):
    out = []
    for w in (30, 60):
        for tol in (1e-2, 5e-3, 2e-3, 1e-3, 1e-4):
            name = f"window {w}, tol {tol:g}"
            out.append({"name": name, "kind": "window", "window": w, "tolerance": tol, "minIterations": 40,
                        "cap": None})
    out.append({"name": "case default: window 30, tol 0.002, cap 400", "kind": "window", "window": 30,
                "tolerance": 2e-3, "minIterations": 40, "cap": 400, "default": True})
    for lim in (1e-3, 5e-4, 1e-4):
        out.append({"name": f"residuals p U k eps < {lim:g}", "kind": "residual",
                    "limits": {"p": lim, "U": lim, "k": lim, "epsilon": lim}})
    for n in (100, 150, 200, 300, 400, 600, 800, 1000):
        if n < n_its:
            out.append({"name": f"fixed {n} iterations", "kind": "fixed", "iterations": n})
    return out


def stop_index(h, r):
    n = len(h["iteration"])
    if r["kind"] == "fixed":
        return min(r["iterations"], n) - 1, "fixed"
    if r["kind"] == "residual":
        i = fk.residual_stop(h, r["limits"])
        return (i, "residuals") if i is not None else (n - 1, "never (ran to the end)")
    i = fk.window_stop(h, r["window"], r["tolerance"], r["minIterations"])
    if r.get("cap") is not None and (i is None or i + 1 > r["cap"]):
        return min(r["cap"], n) - 1, "cap"
    return (i, "window") if i is not None else (n - 1, "never (ran to the end)")


def analyse(results, out_dir, case):
    import csv
    runs = sorted(results["runs"], key=lambda r: r["U"])
    if not runs:
        return
    names = None
    settled, drift = {}, {}
    for r in runs:
        h = r["history"]
        names = ["drag", "lift"] + fk.forces_names(h)
        n = len(h["iteration"])
        last = fk.values_at(h, n - 1)
        settled[r["U"]] = last
        tail = max(2, n // 5)
        drift[r["U"]] = {c: (max(h[c][-tail:]) - min(h[c][-tail:])) / abs(last[c]) for c in names}
    rows = []
    n_its = min(len(r["history"]["iteration"]) for r in runs)
    for rule in rules(n_its):
        row = {"rule": rule["name"]}
        worst, worst_name, its_all, clock_all = 0.0, "", [], []
        for r in runs:
            h, U = r["history"], r["U"]
            i, how = stop_index(h, rule)
            v = fk.values_at(h, i)
            err = {c: (v[c] - settled[U][c]) / abs(settled[U][c]) for c in names}
            e_max = max(abs(x) for x in err.values())
            c_max = max(err, key=lambda c: abs(err[c]))
            its = h["iteration"][i]
            row[f"U{U:g}_stop"] = its if how in ("window", "fixed", "residuals", "cap") else f"{its} ({how})"
            row[f"U{U:g}_how"] = how
            for c in names:
                row[f"U{U:g}_err_{c}_pct"] = round(100 * err[c], 4)
            row[f"U{U:g}_maxErr_pct"] = round(100 * e_max, 4)
            row[f"U{U:g}_clock_s"] = h["clock"][i]
            if e_max > worst:
                worst, worst_name = e_max, f"{c_max} at {U:g} m/s"
            its_all.append(its)
            clock_all.append(h["clock"][i] or 0)
        row["maxErr_pct"] = round(100 * worst, 4)
        row["maxErrWhere"] = worst_name
        row["maxIterations"] = max(its_all)
        row["sumIterations"] = sum(its_all)
        row["sumClock_s"] = sum(clock_all)
        row["reachedEverywhere"] = all(row[f"U{r['U']:g}_how"] != "never (ran to the end)" for r in runs)
        row["kind"] = rule["kind"]
        rows.append(row)
    fields = list(rows[0].keys())
    with open(os.path.join(out_dir, "stoppingRule.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields)
        w.writeheader()
        w.writerows(rows)

    def cheapest(limit, kinds=("window", "fixed", "residual")):
        ok = [r for r in rows if r["maxErr_pct"] < limit and r["reachedEverywhere"] and r["kind"] in kinds]
        return min(ok, key=lambda r: r["sumIterations"])["rule"] if ok else None
    summary = {"velocities": [r["U"] for r in runs], "iterations": n_its,
               "settled": {f"{U:g}": settled[U] for U in settled},
               "driftLast20pct_rel": {f"{U:g}": drift[U] for U in drift},
               "cheapestWithin0.5pct": cheapest(0.5), "cheapestWithin0.1pct": cheapest(0.1),
               "cheapestWindowWithin0.5pct": cheapest(0.5, ("window",)),
               "cheapestWindowWithin0.1pct": cheapest(0.1, ("window",)),
               "rules": rows,
               "runs": [{k: v for k, v in r.items() if k != "history"} for r in runs]}
    fk.save_json(os.path.join(out_dir, "stoppingRule-summary.json"), summary)
    print_table(rows, runs)
    print(f"settled drift (range over the last 20% of the iterations, relative): "
          + "; ".join(f"{U:g} m/s: " + ", ".join(f"{c} {100 * d:.3g}%" for c, d in drift[U].items())
                      for U in drift))
    print(f"cheapest within 0.5%: {summary['cheapestWithin0.5pct']}; within 0.1%: {summary['cheapestWithin0.1pct']}")
    plot(runs, rows, settled, os.path.join(out_dir, "stoppingRule.png"), case)


def print_table(rows, runs):
    Us = [r["U"] for r in runs]
    head = f"{'rule':46s}" + "".join(f" {'stop@' + format(U, 'g'):>10s} {'err%':>7s}" for U in Us) + \
        f" {'max err %':>10s}  where"
    print(head)
    for r in rows:
        line = f"{r['rule']:46s}"
        for U in Us:
            line += f" {str(r[f'U{U:g}_stop']).split(' ')[0]:>10s} {r[f'U{U:g}_maxErr_pct']:7.3f}"
        line += f" {r['maxErr_pct']:10.4f}  {r['maxErrWhere']}{'' if r['reachedEverywhere'] else ' (NOT REACHED somewhere)'}"
        print(line)


def short(name):
    return (name.replace("case default: window 30, tol 0.002, cap 400", "CASE RULE (w30 2e-3 cap 400)")
            .replace("window ", "w").replace(", tol ", " ").replace("residuals p U k eps < ", "res<")
            .replace("fixed ", "").replace(" iterations", " it"))


def plot(runs, rows, settled, path, case):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    plt.rcParams.update({"font.size": 11})
    fig, axs = plt.subplots(2, 2, figsize=(15, 10.5))
    panels = [axs[0, 0], axs[0, 1], axs[1, 0]]
    styles = {"drag": ("-", "tab:blue"), "lift": ("--", "tab:orange"), "F_q1": (":", "tab:green"),
              "F_q3": ("-.", "tab:red"), "F_q4": ((0, (1, 3)), "tab:purple")}
    for r, ax in zip(runs, panels):
        h, U = r["history"], r["U"]
        for c in ["drag", "lift"] + fk.forces_names(h):
            err = [max(abs(v - settled[U][c]) / abs(settled[U][c]), 1e-7) for v in h[c]]
            ls, col = styles.get(c, ("-", "k"))
            ax.semilogy(h["iteration"], err, linestyle=ls, color=col, lw=1.2, label=c)
        for rule in rows:
            if rule["rule"].startswith("case default"):
                ax.axvline(rule[f"U{U:g}_stop"] if isinstance(rule[f"U{U:g}_stop"], int) else 400, color="k",
                           lw=1, ls=":", label="case rule stops")
        for lim in (5e-3, 1e-3):
            ax.axhline(lim, color="gray", lw=0.8)
        ax.set_ylim(1e-6, 10)
        ax.set_xlabel("SIMPLE iteration")
        ax.set_ylabel("|value - settled| / |settled|")
        ax.set_title(f"{U:g} m/s: distance from the value at iteration {h['iteration'][-1]}")
        ax.legend(fontsize=8, ncol=2)
        ax.grid(alpha=0.3, which="both")
    for ax in panels[len(runs):]:
        ax.axis("off")
    ax = axs[1, 1]
    markers = {"window": "o", "fixed": "s", "residual": "^"}
    for r in rows:
        x = r["sumIterations"] / len(runs)
        y = max(r["maxErr_pct"], 1e-4)
        col = "tab:red" if "default" in r["rule"] else {"window": "tab:blue", "fixed": "tab:gray",
                                                         "residual": "tab:green"}[r["kind"]]
        ax.loglog(x, y, marker=markers[r["kind"]], linestyle="none", color=col,
                  markerfacecolor="none" if not r["reachedEverywhere"] else col, markersize=8)
        ax.annotate(short(r["rule"]), (x, y), fontsize=7, xytext=(4, 2), textcoords="offset points")
    for lim, lab in ((0.5, "0.5%"), (0.1, "0.1%")):
        ax.axhline(lim, color="k", lw=0.8, ls="--")
    for k, m in markers.items():
        ax.plot([], [], marker=m, ls="none", color="k", label=f"{k} rule")
    ax.plot([], [], marker="o", ls="none", color="tab:red", label="the case's rule")
    ax.plot([], [], marker="o", ls="none", color="k", markerfacecolor="none", label="not met: ran to the end")
    ax.set_xlabel("cost: mean SIMPLE iterations to the stop over the velocities")
    ax.set_ylabel("largest |error| of drag, lift, F_q over the velocities (% of settled)")
    ax.set_title("Error at the stop against cost, each rule (dashed: 0.5%, 0.1%)")
    ax.legend(fontsize=8, loc="lower left")
    ax.grid(alpha=0.3, which="both")
    Us = ", ".join(f"{r['U']:g}" for r in runs)
    fig.suptitle(f"Stopping rule of the steady solve: {os.path.basename(case)}, coarse, simpleFoam kEpsilon, "
                 f"fixed consistent shapes at {Us} m/s (loop-movingMesh), uniform start, np 2")
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)


def main(argv=None):
    ap = fk.study_parser(__doc__)
    ap.add_argument("--velocities", default="15,25,35")
    ap.add_argument("--iterations", type=int, default=1500)
    ap.add_argument("--analyse", action="store_true")
    a = ap.parse_args(argv)
    case, out_dir, apps, path, results = fk.open_study(a, "stoppingRule")
    if not a.analyse:
        qs = fk.states()
        for U in (float(u) for u in a.velocities.split(",")):
            if any(r["U"] == U and r["iterations"] == a.iterations for r in results["runs"]):
                fk.log_print(f"{U:g} m/s: done, skipped")
                continue
            q = qs[U]
            solver = fk.StudySolver(case, apps, a.np, "coarse", end_time=a.iterations,
                                    shell_forces={"stopOnConvergence": "no"}, require_converged=False)
            folder = os.path.join(out_dir, "work", f"U{U:g}")
            fk.log_print(f"{U:g} m/s: q = {q}, {a.iterations} iterations, np {a.np} ({folder})")
            t0 = time.time()
            res = solver.solve(folder, q, U)
            wall = time.time() - t0
            h = fk.history(res.directory)
            run = {"U": U, "q": q, "iterations": a.iterations, "np": a.np, "wall_s": round(wall, 1),
                   "cells": res.data.get("cells"), "attempt": res.data.get("attempt"),
                   "converged_flag_at_end": res.converged, "drag": res.drag, "lift": res.lift,
                   "F_q": res.forces, "outsidePlanform": res.outside_planform,
                   "farFromSurface": res.far_from_surface, "date": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
                   **fk.stage_seconds(res.directory), "history": h}
            results["runs"] = [r for r in results["runs"] if r["U"] != U] + [run]
            fk.save_json(path, results)
            fk.prune_fields(res.directory)
            fk.log_print(f"{U:g} m/s: {len(h['iteration'])} iterations in {wall:.0f} s, drag {res.drag:.5g} N, "
                         f"lift {res.lift:.5g} N, F {res.forces}")
    analyse(results, out_dir, case)


if __name__ == "__main__":
    main()
