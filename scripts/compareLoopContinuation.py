#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""The continuation's branch against a velocity loop's consistent states.

Usage: compareLoopContinuation.py LOOP_CSV BRANCHES_CSV [--branch ID] [--csv OUT]

For every converged step of the loop (loop.csv of scripts/velocityLoop.py),
the point of the continuation's branch (branches.csv of shellContinuation)
at the same velocity (linear interpolation along the branch, on the part of
it that passes that velocity first from U = 0, i.e. the branch the loop
follows), and the differences: q (each coordinate, and the scaled distance
is not computed here: only the printed coordinates), drag and lift (N, and %
of the loop's), with the model's sd. Any number of coordinates (read from
the headers). Prints a Markdown table; --csv also writes it as CSV.
"""
import argparse
import csv
import math
import sys


def read(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def coordinates(header):
    """The coordinate columns: between the fixed columns of each file."""
    return [h for h in header if h.startswith("q") and h[1:].isdigit()]


def first_pass(points, U):
    """The branch point at velocity U on the first stretch of the branch
    rising from U = 0 (None if the branch never gets there)."""
    for a, b in zip(points, points[1:]):
        ua, ub = float(a["U"]), float(b["U"])
        if ub < ua:
            return None  # the branch turned (a fold) before reaching U
        if ua <= U <= ub and ub > ua:
            t = (U - ua) / (ub - ua)
            return {k: float(a[k]) + t * (float(b[k]) - float(a[k])) for k in a
                    if k not in ("branch", "point") and a[k] != "" and b[k] != ""}
    return None


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("loop_csv")
    p.add_argument("branches_csv")
    p.add_argument("--branch", type=int, default=0)
    p.add_argument("--csv")
    a = p.parse_args(argv)
    loop = [r for r in read(a.loop_csv) if r.get("converged") == "1" and float(r["U_m_s"]) > 0]
    branch = [r for r in read(a.branches_csv) if int(r["branch"]) == a.branch]
    if not loop or not branch:
        print("nothing to compare (no converged loop step or no such branch)", file=sys.stderr)
        return 2
    names = coordinates(branch[0].keys())
    missing = [n for n in names if n not in loop[0]]
    if missing:
        print(f"the loop has no column {missing}: different kinematics", file=sys.stderr)
        return 2
    rows = []
    for r in loop:
        U = float(r["U_m_s"])
        b = first_pass(branch, U)
        if b is None:
            continue
        row = {"U_m_s": U, "direction": r["direction"]}
        for n in names:
            row[f"{n}_loop"] = float(r[n])
            row[f"{n}_continuation"] = b[n]
        for f in ("drag", "lift"):
            lv, cv = float(r[f"{f}_N"]), b[f]
            row[f"{f}_loop_N"] = lv
            row[f"{f}_continuation_N"] = cv
            row[f"{f}_sd_N"] = b[f"{f}Sd"]
            row[f"{f}_difference_pct"] = 100 * (cv - lv) / lv if lv else math.nan
        rows.append(row)
    head = ["U (m/s)", "dir"] + [f"{n} loop / cont." for n in names] + \
           ["drag loop (N)", "drag cont. (N) +- sd", "diff", "lift loop (N)", "lift cont. (N) +- sd", "diff"]
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    for r in rows:
        cells = [f"{r['U_m_s']:g}", r["direction"]]
        cells += [f"{r[n + '_loop']:.3f} / {r[n + '_continuation']:.3f}" for n in names]
        for f in ("drag", "lift"):
            cells += [f"{r[f + '_loop_N']:.2f}", f"{r[f + '_continuation_N']:.2f} +- {r[f + '_sd_N']:.2f}",
                      f"{r[f + '_difference_pct']:+.1f}%"]
        print("| " + " | ".join(cells) + " |")
    worst = max(abs(r["drag_difference_pct"]) for r in rows) if rows else math.nan
    print(f"\nlargest drag difference {worst:.1f}% over {len(rows)} loop states")
    if a.csv:
        with open(a.csv, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
            w.writeheader()
            w.writerows(rows)
    return 0


if __name__ == "__main__":
    sys.exit(main())
