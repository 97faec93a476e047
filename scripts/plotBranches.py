#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Plot the tip-load equilibria written by shellEquilibria.

Usage: plotBranches.py DIR   (DIR holds branches.csv, thresholds.json,
largeRotationBranch.csv; writes DIR/branches.png)

Left: tip deflection w(Lx, 0) against the shallow tip dead load, every
branch, stable solid and unstable dashed, folds F1 and F2 marked.
Right: the same force applied at the tip of the large-rotation surface.
"""
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def segments(rows, key_x, key_y):
    """Split rows into runs of equal stability (for solid/dashed lines)."""
    out, current, stable = [], [], None
    for r in rows:
        s = r["stable"] == "1"
        if stable is not None and s != stable and current:
            out.append((stable, current))
            current = [current[-1]]  # keep the line continuous across the change
        current.append((float(r[key_x]), float(r[key_y])))
        stable = s
    if current:
        out.append((stable, current))
    return out


def main(directory):
    rows = read_csv(os.path.join(directory, "branches.csv"))
    with open(os.path.join(directory, "thresholds.json")) as f:
        thresholds = json.load(f)
    large = read_csv(os.path.join(directory, "largeRotationBranch.csv"))
    follower_path = os.path.join(directory, "largeRotationFollowerBranch.csv")
    follower = read_csv(follower_path) if os.path.isfile(follower_path) else []

    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(12, 4.8))
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    branches = sorted({int(r["branch"]) for r in rows})
    for b in branches:
        pts = [r for r in rows if int(r["branch"]) == b]
        colour = colours[b % len(colours)]
        first = True
        for stable, seg in segments(pts, "F_N", "tipDeflection_m"):
            xs, ys = zip(*seg)
            ax.plot(xs, [1e3 * y for y in ys], "-" if stable else "--", color=colour, lw=2 if stable else 1.2,
                    label=f"branch {b}" if first else None)
            first = False
    sh = thresholds["shallowDeadLoad"]
    for key, name, marker in (("snapThroughFold", "F2", "v"), ("snapBackFold", "F1", "^")):
        fold = sh.get(key)
        if fold:
            F = fold["load"]
            ax.axvline(F, color="0.5", ls=":", lw=1)
            # Tip deflection at the fold: that of the branch point nearest the fold's q
            # (any kinematics: branches.csv has one column per coordinate).
            q = fold["q"]
            nearest = min(rows, key=lambda r: sum(((float(r[k]) - v) / (abs(v) + 1.0)) ** 2
                                                  for k, v in q.items() if k in r))
            w = float(nearest["tipDeflection_m"])
            ax.plot([F], [1e3 * w], marker, color="k", ms=9)
            ax.annotate(f"{name} = {F:.2f} N", (F, 1e3 * w), textcoords="offset points", xytext=(6, 6))
    ax.set_xlabel("tip dead load F (N), shallow description")
    ax.set_ylabel("tip deflection w(Lx, 0) (mm)")
    ax.set_title("Equilibria under a tip load: stable solid, unstable dashed")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper right")

    for rows_, colour, label in ((large, colours[0], "dead load along -z"),
                                 (follower, colours[3], "follower load along -n")):
        first = True
        for stable, seg in segments(rows_, "F_N", "tipHeight_m"):
            xs, ys = zip(*seg)
            ax2.plot(xs, [1e3 * y for y in ys], "-" if stable else "--", color=colour, lw=2 if stable else 1.2,
                     label=label if first else None)
            first = False
    counts = []
    for key, colour in (("largeRotationDeadLoad", colours[0]), ("largeRotationFollowerLoad", colours[3])):
        lr = thresholds.get(key, {})
        counts.append(len(lr.get("folds", [])))
        for fold in lr.get("folds", []):
            ax2.axvline(fold["load"], color=colour, ls=":", lw=1)
    ax2.set_xlabel("tip force F (N) at S(Lx, 0), large-rotation surface")
    ax2.set_ylabel("tip height S_z(Lx, 0) (mm)")
    ax2.set_title(f"Large rotation: dead load {counts[0]} fold(s), follower {counts[1]} fold(s)")
    ax2.legend(loc="upper right")
    ax2.grid(True, alpha=0.3)

    fig.tight_layout()
    out = os.path.join(directory, "branches.png")
    fig.savefig(out, dpi=130)
    print(f"plotBranches.py: wrote {out}")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
