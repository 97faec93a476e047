#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""How well one consistent state is reproduced, against the coupling
tolerance (issue 11, for the error budget of scripts/chooseSettings.py).

At each velocity, two moving-mesh coupled solves of the same consistent state
from two histories: start A, the loop record's consistent state at U; start
B, its state at U - 5 m/s (a different shape, so a different mesh and path).
Both on a fresh coarse mesh with a uniform flow start (bench/meshStudy.py's
solve, as its variants), for each fixedPointTolerance. The reproducibility of
a quantity is |A - B| / |mean|: what a second run of the same state may
differ by, the error bar of the coupling (the mesh error is not in it).

Usage: bench/couplingTolerance.py [CASE] --out DIR [--apps DIR] [--np 1]
           [--tolerances 0.05,0.001] [--velocities 15,25,35] [--levels coarse] [--analyse]
Results: DIR/couplingTolerance.{json,csv}; the solves in DIR/meshStudy/."""
import argparse
import csv
import itertools
import json
import os
import re
import shutil
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import meshStudy  # noqa: E402

ROOT = os.path.join(HERE, "..")
RECORD = meshStudy.DEFAULT_RECORD
QUANTITIES = ("drag", "lift", "F_q1")


def shifted_record(out, shift=5.0):
    """The record with each upward state replaced by the one shift m/s below."""
    with open(RECORD) as f:
        rows = list(csv.DictReader(f))
    up = {float(r["U_m_s"]): r for r in rows if r["direction"] == "up"}
    names = [k for k in rows[0] if re.fullmatch(r"q\d+", k)]
    for r in rows:
        src = up.get(float(r["U_m_s"]) - shift) if r["direction"] == "up" else None
        if src:
            for k in names:
                r[k] = src[k]
    path = os.path.join(out, f"record-shifted-{shift:g}.csv")
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    return path


def case_copy(case, out, tol):
    folder = os.path.join(out, f"case-tol{tol:g}")
    if not os.path.isdir(folder):
        tmp = folder + ".tmp"
        shutil.rmtree(tmp, ignore_errors=True)
        shutil.copytree(case, tmp, ignore=shutil.ignore_patterns("postProcessing", "loopWork", "continuationWork"))
        path = os.path.join(tmp, "system", "velocityLoop")
        with open(path) as f:
            text = f.read()
        text, n = re.subn(r"^fixedPointTolerance\s[^;]*;", f"fixedPointTolerance {tol:g};", text, flags=re.M)
        assert n == 1, "no fixedPointTolerance in system/velocityLoop"
        with open(path, "w") as f:
            f.write(text)
        os.replace(tmp, folder)
    return folder


def analyse(out, tolerances, velocities, levels=("coarse",)):
    with open(os.path.join(out, "meshStudy", "meshStudy.json")) as f:
        solves = json.load(f)["solves"]
    by = {(s["level"], s["variant"], s["U"]): s for s in solves}
    rows = []
    for level, tol, U in itertools.product(levels, tolerances, velocities):
        A, B = by.get((level, f"tol{tol:g}-A", U)), by.get((level, f"tol{tol:g}-B", U))
        failed = [s for s in (A, B) if s and s.get("error")]
        row = {"scheme": meshStudy.SCHEME, "level": level, "tolerance": tol, "U": U,
               "finished": bool(A and B) and not failed}
        if failed:   # a failed solve has no forces: reported with its error, not compared
            row["error"] = "; ".join(f"{s['variant']}: {s['error'].splitlines()[-1][:300]}" for s in failed)
        if row["finished"]:
            row["converged"] = bool(A["converged"] and B["converged"])
            for q in QUANTITIES:
                a, b = meshStudy_value(A, q), meshStudy_value(B, q)
                row[f"{q}_A"], row[f"{q}_B"] = a, b
                row[f"{q}_repro"] = abs(a - b) / abs(0.5 * (a + b))
            row["iterations_A"], row["iterations_B"] = A["flowIterations"], B["flowIterations"]
            row["cpu_A_s"], row["cpu_B_s"] = A.get("solverCPU_s"), B.get("solverCPU_s")
            row["residual_A"], row["residual_B"] = A["residual"], B["residual"]
        rows.append(row)
    summary = {}
    for level, tol in ((lv, t) for lv in levels for t in tolerances):
        done = [r for r in rows if r["level"] == level and r["tolerance"] == tol and r["finished"]]
        if done:
            # coarse keeps its plain key (the error model reads "0.05"); other levels "level:tol"
            summary[f"{tol:g}" if level == "coarse" else f"{level}:{tol:g}"] = {
                "velocities": [r["U"] for r in done],
                "allConverged": all(r["converged"] for r in done),
                **{f"{q}_reproMax": max(r[f"{q}_repro"] for r in done) for q in QUANTITIES},
                "meanIterations": sum(r["iterations_A"] + r["iterations_B"] for r in done) / (2 * len(done))}
    with open(os.path.join(out, "couplingTolerance.json"), "w") as f:
        json.dump({"rows": rows, "summary": summary, "method": __doc__.split("Usage")[0].strip()}, f, indent=1)
    if rows:
        keys = sorted({k for r in rows for k in r}, key=lambda k: (k not in ("scheme", "level", "tolerance", "U", "finished"), k))
        with open(os.path.join(out, "couplingTolerance.csv"), "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=keys)
            w.writeheader()
            w.writerows(rows)
    print("| level | tolerance | U (m/s) | drag A / B (N) | drag | lift | F_q1 | iterations A / B | residual A / B |")
    print("|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        if not r["finished"]:
            print(f"| {r['level']} | {r['tolerance']:g} | {r['U']:g} | {'FAILED: ' + r['error'] if r.get('error') else 'not finished'} | | | | | |")
            continue
        print(f"| {r['level']} | {r['tolerance']:g} | {r['U']:g} | {r['drag_A']:.4g} / {r['drag_B']:.4g} | "
              f"{100 * r['drag_repro']:.2f}% | {100 * r['lift_repro']:.2f}% | {100 * r['F_q1_repro']:.2f}% | "
              f"{r['iterations_A']} / {r['iterations_B']} | {r['residual_A']:.2g} / {r['residual_B']:.2g} |")
    for tol, s in summary.items():
        print(f"tolerance {tol}: largest reproducibility drag {100 * s['drag_reproMax']:.2f}%, lift "
              f"{100 * s['lift_reproMax']:.2f}%, F_q1 {100 * s['F_q1_reproMax']:.2f}% over {s['velocities']} m/s; "
              f"{s['meanIterations']:.0f} flow iterations per solve")
    return rows


def meshStudy_value(solve, q):
    if q.startswith("F_q"):
        return solve["F_q"][int(q[3:]) - 1]
    return solve[q]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("case", nargs="?", default=os.path.join(ROOT, "cases", "aileron"))
    ap.add_argument("--out", required=True)
    ap.add_argument("--apps", default=os.path.join(ROOT, "build", "apps"))
    ap.add_argument("--np", type=int, default=1)
    ap.add_argument("--tolerances", default="0.05,0.001")
    ap.add_argument("--velocities", default="15,25,35")
    ap.add_argument("--levels", default="coarse", help="mesh levels (analysed: every level given)")
    ap.add_argument("--analyse", action="store_true")
    a = ap.parse_args()
    out = os.path.abspath(a.out)
    os.makedirs(out, exist_ok=True)
    tolerances = [float(t) for t in a.tolerances.split(",")]
    velocities = [float(u) for u in a.velocities.split(",")]
    levels = a.levels.split(",")
    if not a.analyse:
        shifted = shifted_record(out)
        runs = ",".join(f"{lv}:{u:g}" for lv in levels for u in velocities)
        for tol in tolerances:
            folder = case_copy(os.path.abspath(a.case), out, tol)
            for start, record in (("A", RECORD), ("B", shifted)):
                meshStudy.main([folder, "--out", os.path.join(out, "meshStudy"), "--apps", os.path.abspath(a.apps),
                                "--np", str(a.np), "--runs", runs, "--variant", f"tol{tol:g}-{start}",
                                "--record", record])
    rows = analyse(out, tolerances, velocities, levels)
    return 1 if any(r.get("error") for r in rows) else 0   # a failed solve fails the study (bench/all.py)


if __name__ == "__main__":
    sys.exit(main())
