#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Two velocity loops of the same case with different coupling schemes, side by side.

Usage: bench/compareLoops.py LOOP_A LOOP_B --out DIR

LOOP_A and LOOP_B are the loop output folders (postProcessing/loop of a case,
each with loop.csv and loop.json written by scripts/velocityLoop.py) of the same
schedule. Per velocity: drag, lift, flow solves (meshes), flow iterations,
wall time and converged for each; then the totals, the wall-time ratio and the
largest drag difference (relative to the larger of the two drags at that
velocity, where both converged). Writes DIR/compareLoops.csv,
DIR/compareLoops.json and DIR/compareLoops.png."""
import argparse
import csv
import json
import os


def read(folder):
    with open(os.path.join(folder, "loop.csv")) as f:
        rows = list(csv.DictReader(f))
    with open(os.path.join(folder, "loop.json")) as f:
        summary = json.load(f)
    return rows, summary


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("a")
    ap.add_argument("b")
    ap.add_argument("--out", required=True)
    a = ap.parse_args(argv)
    (ra, sa), (rb, sb) = read(a.a), read(a.b)
    na, nb = ra[0]["scheme"], rb[0]["scheme"]
    if [(r["U_m_s"], r["direction"]) for r in ra] != [(r["U_m_s"], r["direction"]) for r in rb]:
        raise SystemExit("the two loops do not have the same schedule")
    os.makedirs(a.out, exist_ok=True)
    rows, worst = [], None
    for x, y in zip(ra, rb):
        U = float(x["U_m_s"])
        row = {"U_m_s": U, "direction": x["direction"]}
        for tag, r in ((na, x), (nb, y)):
            row.update({f"{tag}_drag_N": float(r["drag_N"]), f"{tag}_lift_N": float(r["lift_N"]),
                        f"{tag}_flowSolves": int(r["flowSolves"]), f"{tag}_iterations": int(r["solverIterations"]),
                        f"{tag}_wall_s": float(r["wall_s"]), f"{tag}_converged": int(r["converged"]),
                        f"{tag}_branch": int(r["branch"])})
        da, db = float(x["drag_N"]), float(y["drag_N"])
        if U > 0 and int(x["converged"]) and int(y["converged"]):
            rel = abs(da - db) / max(abs(da), abs(db))
            row["dragDifference"] = rel
            if worst is None or rel > worst[0]:
                worst = (rel, U, x["direction"])
        rows.append(row)
    with open(os.path.join(a.out, "compareLoops.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()) + (["dragDifference"] if "dragDifference" not in
                                                                   rows[0] else []))
        w.writeheader()
        w.writerows(rows)
    total = {}
    for tag in (na, nb):
        total[tag] = {"wall_s": round(sum(r[f"{tag}_wall_s"] for r in rows), 1),
                      "flowSolves": sum(r[f"{tag}_flowSolves"] for r in rows),
                      "iterations": sum(r[f"{tag}_iterations"] for r in rows),
                      "notConverged": sum(1 for r in rows if r["U_m_s"] > 0 and not r[f"{tag}_converged"])}
    summary = {"schemes": [na, nb], "totals": total,
               "wallRatio": round(total[na]["wall_s"] / total[nb]["wall_s"], 2),
               "largestDragDifference": None if worst is None else
               {"relative": worst[0], "U": worst[1], "direction": worst[2]},
               "snapThrough": {na: sa.get("snapThroughVelocity"), nb: sb.get("snapThroughVelocity")},
               "snapBack": {na: sa.get("snapBackVelocity"), nb: sb.get("snapBackVelocity")}}
    with open(os.path.join(a.out, "compareLoops.json"), "w") as f:
        json.dump(summary, f, indent=2)
    print(json.dumps(summary, indent=2))

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 2, figsize=(13, 4.8))
    for tag, style in ((na, "o-"), (nb, "s--")):
        for direction, colour in (("up", "tab:red"), ("down", "tab:blue")):
            rr = [r for r in rows if r["direction"] == direction]
            axes[0].plot([r["U_m_s"] for r in rr], [r[f"{tag}_drag_N"] for r in rr], style, color=colour,
                         label=f"{tag}, {direction}", alpha=0.8)
        axes[1].plot(range(len(rows)), [r[f"{tag}_wall_s"] for r in rows], style,
                     label=f"{tag}: {total[tag]['wall_s'] / 60:.1f} min, {total[tag]['flowSolves']} meshes")
    axes[0].set_xlabel("U (m/s)")
    axes[0].set_ylabel("drag (N)")
    axes[1].set_xlabel("step of the loop (0 -> 35 -> 0 m/s)")
    axes[1].set_ylabel("wall time of the step (s)")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    d = summary["largestDragDifference"]
    fig.suptitle(f"Velocity loop, {na} against {nb}: wall time ratio {summary['wallRatio']}, largest drag "
                 f"difference {100 * d['relative']:.1f}% at {d['U']:g} m/s {d['direction']}" if d else
                 f"Velocity loop, {na} against {nb}")
    fig.tight_layout()
    fig.savefig(os.path.join(a.out, "compareLoops.png"), dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    main()
