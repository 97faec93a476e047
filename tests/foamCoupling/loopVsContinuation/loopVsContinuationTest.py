#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""scripts/compareLoopContinuation.py (a velocity loop against the
continuation of the same case) on small inputs, no tools, no CFD.

synthetic  a made-up S-shaped diagram (coordinates named p0_0 and phi, the
           Legendre and support spelling the earlier q<digits> filter dropped)
           with a snap-through fold at 3 m/s and a snap-back fold at 1 m/s,
           and two loops built on it whose answers are known by construction:
           clean     follows the lower stretch to 2.5 m/s, lands on the upper
                     one at 3 m/s and back on the lower one at 0.5 m/s: no
                     oscillation, both landings the continuation's, both folds
                     inside the loop's brackets; the frozen-load limit (the
                     barrier made 0 from 2.5 m/s on) between 2.4 and 2.6 m/s
           oscillating  the same with the upper stretch visited at 1.5 m/s on
                     the way up (a return to the lower one at 2 m/s), a step
                     at 3 m/s whose fixed point crossed three times, a step
                     at 1 m/s whose shapes turn twice along the lower stretch,
                     and a state ahead of the branch at 2 m/s and behind it
                     at 2.5 m/s (a reversal at 2.5 m/s): each must be reported
           reference brackets: a fold 0.6 m/s off is outside the 0.5 m/s
           acceptance, one 0.2 m/s off inside it and inside a 0.25 m/s bar,
           not inside a 0.1 m/s bar. Refusals (exit 2, the file named): a
           branches.csv without coordinate columns, a loop of other
           coordinates.
recorded   the committed records of snapCase (this folder: lagged/ is the
           lagged loop 0 -> 3.5 -> 0 m/s in steps of 0.125 m/s, continuation/
           the continuation study of the same case; docs/results/
           loopVsContinuation-snapCase.md says how they were made): the
           outputs are written; the loop's brackets are loop.json's; each
           landing is on the stretch of the continuation's fold's landing
           state (checked here by the sign of the largest coordinate, q4 > 0
           opened, < 0 curled, from the csv); the snap-through fold is the
           folds.json one; the steps reported as moving back along their branch
           are those where loop.csv's q1 turns against its trend (q1 falls
           along both stable stretches); no alternation between branches (the
           loop's branch column changes twice). Prints the comparison.
Usage: loopVsContinuationTest.py <synthetic|recorded> --work DIR"""
import argparse
import csv
import json
import os
import shutil
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
TOOL = os.path.join(HERE, "..", "..", "..", "scripts", "compareLoopContinuation.py")
PYTHON = "/usr/bin/python3"


class Failure(Exception):
    pass


def check(cond, msg):
    if not cond:
        raise Failure(msg)


def run(*args):
    p = subprocess.run([PYTHON, TOOL, *args], capture_output=True, text=True, timeout=120)
    return p.returncode, p.stdout + p.stderr


# -- the synthetic diagram: s in [0, 1], U piecewise linear in s ------------------------
def U_of(s):
    if s <= 0.4:
        return 7.5 * s                  # 0 -> 3 m/s, stable
    if s <= 0.6:
        return 3.0 - 10.0 * (s - 0.4)   # 3 -> 1 m/s, unstable
    return 1.0 + 7.5 * (s - 0.6)        # 1 -> 4 m/s, stable


def q_of(s):
    return [10.0 - 10.0 * s, 100.0 * s]     # p0_0, phi


def s_on(stretch, U):
    """The s of the stable stretch ('lower' or 'upper') at velocity U."""
    return U / 7.5 if stretch == "lower" else 0.6 + (U - 1.0) / 7.5


def write_diagram(folder, with_coordinates=True):
    os.makedirs(folder, exist_ok=True)
    names = ["p0_0", "phi"] if with_coordinates else []
    with open(os.path.join(folder, "branches.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["branch", "point", "lambda", "U", *names, "drag", "lift", "stable", "frozenLoadBarrier_J"])
        for k in range(101):
            s = k / 100
            U = U_of(s)
            stable = int(s <= 0.4 or s >= 0.6)
            barrier = "" if not stable else (0.0 if s <= 0.4 and U >= 2.5 else 1e-3)
            w.writerow([0, k, 0.5 * 1.2 * U * U, U, *(q_of(s) if names else []), 0.01 * U * U * (1 - s), -0.001 * U,
                        stable, barrier])
    folds = {"folds": [
        {"kind": "snapThrough", "U": 3.0, "q": q_of(0.4), "landing": q_of(s_on("upper", 3.0)),
         "errorBar_m_s": {"total": 0.1}},
        {"kind": "snapBack", "U": 1.0, "q": q_of(0.6), "landing": q_of(s_on("lower", 1.0)),
         "errorBar_m_s": {"total": 0.25}}],
        "flowSolves": 7, "bistableInterval_m_s": [1.0, 3.0]}
    with open(os.path.join(folder, "folds.json"), "w") as f:
        json.dump(folds, f)


def write_loop(folder, oscillating, names=("p0_0", "phi")):
    """(step, U, direction, s of the state) per step and solves.csv's shapes."""
    os.makedirs(folder, exist_ok=True)
    up = [0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0]
    down = [3.5, 3.0, 2.5, 2.0, 1.5, 1.0, 0.5, 0.0]
    steps = []
    for U in up:
        s = s_on("upper" if U >= 3.0 else "lower", U)
        if oscillating and U == 1.5:
            s = s_on("upper", U)        # visits the upper stretch, back on the lower one at 2 m/s
        if oscillating and U == 2.0:
            s = s_on("lower", 2.4)      # ahead of the branch ...
        if oscillating and U == 2.5:
            s = s_on("lower", 2.1)      # ... then behind it: moved back while U rose
        steps.append((U, "up", s))
    for U in down:
        steps.append((U, "down", s_on("upper" if U >= 1.0 else "lower", U)))
    snaps = [{"step": up.index(3.0), "U": 3.0, "direction": "up", "branch": 1, "snapPass": 0},
             {"step": len(up) + down.index(0.5), "U": 0.5, "direction": "down", "branch": 0, "snapPass": 0}]
    with open(os.path.join(folder, "loop.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["step", "U_m_s", "direction", "scheme", *names, "drag_N", "lift_N", "branch", "snapped",
                    "converged", "flowSolves"])
        for k, (U, d, s) in enumerate(steps):
            branch = int(s >= 0.6)
            w.writerow([k, U, d, "lagged", *q_of(s), 0.01 * U * U * (1 - s), -0.001 * U, branch,
                        int(k in (sn["step"] for sn in snaps)), 1, 1])
    with open(os.path.join(folder, "solves.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["step", "U_m_s", "scheme", "tag", "pass", *[f"shape_{n}" for n in names]])
        for k, (U, d, s) in enumerate(steps):
            prev = steps[k - 1][2] if k else 0.0
            shapes = [prev]
            if oscillating and U == 1.0 and d == "up":
                # one step's fixed point over- and undershooting along the lower stretch: two turns
                shapes += [s_on("lower", 1.3), s_on("lower", 0.8)]
            if k == snaps[0]["step"]:
                # the snapping step: lower -> upper (clean); lower -> upper -> lower -> upper (oscillating)
                shapes += [s_on("upper", U)] + ([s_on("lower", 2.9), s_on("upper", U)] if oscillating else [])
            for j, x in enumerate(shapes):
                w.writerow([k, U, "lagged", f"step{k:03d}.{j}", j, *q_of(x)])
    with open(os.path.join(folder, "loop.json"), "w") as f:
        json.dump({"scheme": "lagged", "snaps": snaps, "snapThroughBracket": [2.5, 3.0],
                   "snapBackBracket": [1.0, 0.5], "flowSolves": len(steps)}, f)


def snap(summary, kind):
    found = [s for s in summary["snaps"] if s["kind"] == kind]
    check(len(found) == 1, f"{len(found)} {kind} entries in the comparison, expected 1")
    return found[0]


def do_synthetic(work):
    cont = os.path.join(work, "continuation")
    write_diagram(cont)
    for name, oscillating in (("clean", False), ("oscillating", True)):
        loop = os.path.join(work, name)
        write_loop(loop, oscillating)
        out = os.path.join(work, f"{name}-compare")
        rc, text = run(loop, cont, "--out", out, "--reference", "snapThrough=3.6,3.8",
                       "--reference", "snapBack=1.2,1.3")
        check(rc == 0, f"{name}: exit {rc}:\n{text[-2000:]}")
        for ext in (".json", ".csv", ".png"):
            check(os.path.getsize(out + ext) > 0, f"{name}: no {out + ext}")
        with open(out + ".json") as f:
            summary = json.load(f)
        check(summary["coordinates"] == ["p0_0", "phi"], f"{name}: coordinates {summary['coordinates']}, "
                                                          "expected p0_0 and phi (between U and drag)")
        osc = summary["oscillation"]
        st, sb = snap(summary, "snapThrough"), snap(summary, "snapBack")
        check(st["foldToLoopBracket_m_s"] == 0 and st["withinAcceptance"] and st["withinErrorBar"],
              f"{name}: the fold at 3.0 m/s is inside the bracket 2.5-3.0: {st}")
        check(sb["foldToLoopBracket_m_s"] == 0, f"{name}: the fold at 1.0 m/s is inside the bracket 1.0-0.5: {sb}")
        check(st["sameLanding"] and sb["sameLanding"], f"{name}: landings not the continuation's: {st}, {sb}")
        lim = st["frozenLoadLimit_m_s"]
        check(lim is not None and 2.4 <= min(lim) and max(lim) <= 2.6,
              f"{name}: frozen-load limit {lim}, the barrier is 0 from 2.5 m/s on")
        check(sb["frozenLoadLimit_m_s"] is None, f"{name}: the upper stretch's barrier stays positive: {sb}")
        # reference brackets: 0.6 m/s off (outside 0.5, outside the 0.1 bar); 0.2 off (inside 0.5 and the 0.25 bar)
        check(abs(st["foldToReference_m_s"] - 0.6) < 1e-9 and not st["foldWithinAcceptanceOfReference"]
              and not st["foldWithinErrorBarOfReference"], f"{name}: snap-through against 3.6-3.8: {st}")
        check(abs(sb["foldToReference_m_s"] - 0.2) < 1e-9 and sb["foldWithinAcceptanceOfReference"]
              and sb["foldWithinErrorBarOfReference"], f"{name}: snap-back against 1.2-1.3: {sb}")
        if not oscillating:
            check(not osc["oscillates"] and not osc["aboutBranch"], f"clean: oscillation reported: {osc}")
        else:
            check(osc["oscillates"], f"oscillating: no oscillation reported: {osc}")
            check([e["U_m_s"] for e in osc["betweenSteps"]] == [2.0, 3.0],
                  f"oscillating: returns to a stretch left at 2.0 (lower) and 3.0 m/s (upper), reported {osc['betweenSteps']}")
            check([e["U_m_s"] for e in osc["withinSteps"]] == [3.0],
                  f"oscillating: the step at 3.0 m/s crossed three times, reported {osc['withinSteps']}")
            check([e["U_m_s"] for e in osc["aboutBranch"] if not e.get("withinStep")] == [2.5],
                  f"oscillating: the state moved back along the branch at 2.5 m/s, reported {osc['aboutBranch']}")
            check([(e["U_m_s"], e["turns"]) for e in osc["aboutBranch"] if e.get("withinStep")] == [(1.0, 2)],
                  f"oscillating: the step at 1.0 m/s turned twice along its branch, reported {osc['aboutBranch']}")
        print(f"synthetic {name}: as constructed")
    # refusals, naming the file
    bare = os.path.join(work, "bare")
    write_diagram(bare, with_coordinates=False)
    rc, text = run(os.path.join(work, "clean"), bare)
    check(rc == 2 and "branches.csv" in text and "no coordinate columns" in text,
          f"a branches.csv without coordinates: exit {rc}, {text[-500:]}")
    other = os.path.join(work, "other")
    write_loop(other, False, names=("q1", "q4"))
    rc, text = run(other, cont)
    check(rc == 2 and "loop.csv" in text and "not the same kinematics" in text,
          f"a loop of other coordinates: exit {rc}, {text[-500:]}")
    print("synthetic refusals: named")


def do_recorded(work):
    loop, cont = os.path.join(HERE, "lagged"), os.path.join(HERE, "continuation")
    out = os.path.join(work, "recorded")
    rc, text = run(loop, cont, "--out", out)
    check(rc == 0, f"exit {rc}:\n{text[-2000:]}")
    print(text[-3000:])
    with open(out + ".json") as f:
        summary = json.load(f)
    with open(os.path.join(loop, "loop.json")) as f:
        rec = json.load(f)
    with open(os.path.join(cont, "folds.json")) as f:
        folds = json.load(f)
    with open(os.path.join(loop, "loop.csv"), newline="") as f:
        rows = {int(r["step"]): r for r in csv.DictReader(f)}
    for kind in ("snapThrough", "snapBack"):
        s = snap(summary, kind)
        check(s["loopBracket_m_s"] == rec[f"{kind}Bracket"], f"{kind}: bracket {s['loopBracket_m_s']}, "
                                                              f"loop.json {rec[kind + 'Bracket']}")
        fold = [f for f in folds["folds"] if f["kind"] == kind]
        check(s["fold_m_s"] in [f["U"] for f in fold], f"{kind}: fold {s['fold_m_s']} not in folds.json")
        landing = next(f for f in fold if f["U"] == s["fold_m_s"])["landing"]
        step = next(sn["step"] for sn in rec["snaps"] if sn["direction"] == ("up" if kind == "snapThrough" else "down"))
        same = (float(rows[step]["q4"]) > 0) == (landing[-1] > 0)
        check(s["sameLanding"] == same, f"{kind}: sameLanding {s['sameLanding']}, but the loop's q4 "
                                        f"{rows[step]['q4']} and the landing's {landing[-1]} say {same}")
    # Oscillation about a branch, found here from loop.csv alone: q1 falls monotonically along
    # both stable stretches of this diagram (28.7 -> 4.1 curled, 1.5 -> 0.2 opened), so within a
    # sweep on one loop branch a q1 moving against the sweep's trend by more than 2% of its
    # range is the state stepping back along its branch.
    steps = [rows[k] for k in sorted(rows)]
    span = max(float(r["q1"]) for r in steps) - min(float(r["q1"]) for r in steps)
    expected = []
    for a, b, c in zip(steps, steps[1:], steps[2:]):
        if not (a["direction"] == b["direction"] == c["direction"] and a["branch"] == b["branch"] == c["branch"]):
            continue
        d1, d2 = float(b["q1"]) - float(a["q1"]), float(c["q1"]) - float(b["q1"])
        if d1 * d2 < 0 and abs(d2) > 0.02 * span:
            expected.append(int(c["step"]))
    got = [e["step"] for e in summary["oscillation"]["aboutBranch"] if not e.get("withinStep")]
    check(expected and got == expected, f"steps moving back along their branch: the tool {got}, loop.csv's q1 {expected}")
    changes = sum(a["branch"] != b["branch"] for a, b in zip(steps, steps[1:]))
    check(changes == 2, f"loop.csv's branch changes {changes} times: this check expects the two snaps only")
    check(not summary["oscillation"]["betweenSteps"] and not summary["oscillation"]["withinSteps"],
          f"alternation between branches reported: {summary['oscillation']}; loop.csv's branch changes twice")
    for ext in (".csv", ".png"):
        check(os.path.getsize(out + ext) > 0, f"no {out + ext}")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("check", choices=("synthetic", "recorded"))
    ap.add_argument("--work", required=True)
    a = ap.parse_args()
    work = os.path.join(os.path.abspath(a.work), a.check)
    if os.path.isdir(work):
        shutil.rmtree(work)
    os.makedirs(work)
    try:
        (do_synthetic if a.check == "synthetic" else do_recorded)(work)
    except Failure as e:
        print(f"loopVsContinuationTest {a.check}: FAILED: {e}")
        return 1
    print(f"loopVsContinuationTest {a.check}: passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
