#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""The velocity schedules of the loop driver (scripts/snapfoamloop/schedule.py)
on a scripted shell, no tools: a two-branch hysteresis that snaps through at
U_UP and back at U_DOWN (known here, not to the scheduler), with a frozen-
direction fold estimate that is biased (early, late, absent) as the real one is.

Checks:
- uniform: the actions are LoopConfig.schedule() in order, nothing bisected;
- adaptive: the loop ends at 0 m/s going down; each snap is accepted at a
  velocity whose bracket (previous accepted velocity, this) contains the true
  fold and is at most snapResolution wide; the accepted velocities are
  monotone in each direction; every probe snapped; the snapped state's
  branch is the other one; fewer solves than a uniform schedule at the
  bracket width snapResolution;
- resumable: the action taken at each point equals the one recomputed from
  the record as it stood then (a fresh process sees only the record);
- a predictor that says "fold just ahead" at every state still ends, with
  steps no shorter than snapResolution;
- the lagged scheme's lagSnaps entry: resolve by default, follow read, refused
  (naming it) with another scheme or another value.

Usage: scheduleTest.py --work DIR"""
import argparse
import copy
import os
import re
import shutil
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "scripts"))
from snapfoamloop import schedule  # noqa: E402
from snapfoamloop.config import LoopConfig  # noqa: E402
from snapfoamloop import foamdict  # noqa: E402

U_UP, U_DOWN = 2.83, 1.37  # m/s: where the scripted shell's branches end


class Failure(Exception):
    pass


def check(ok, what):
    if not ok:
        raise Failure(what)


def make_case(work, name, entries):
    case = os.path.join(work, name)
    shutil.rmtree(case, ignore_errors=True)
    shutil.copytree(os.path.join(HERE, "loopCase"), case)
    path = os.path.join(case, "system", "velocityLoop")
    with open(path) as f:
        text = f.read()
    for key, value in entries.items():
        text, n = re.subn(rf"^{key}\s[^;]*;", f"{key} {value};", text, flags=re.M)
        if n == 0:
            text += f"\n{key} {value};\n"
    with open(path, "w") as f:
        f.write(text)
    return LoopConfig(case)


def solve(branch, U, predictor):
    """The scripted shell from the accepted state on `branch` to U: (snapped,
    new branch, frozen fold above, frozen fold below)."""
    snapped = (branch == 0 and U >= U_UP) or (branch == 1 and U <= U_DOWN)
    b = 1 - branch if snapped else branch
    above, below = predictor(b, U)
    return snapped, b, above, below


def run_loop(cfg, predictor, limit=2000):
    steps, probes, actions = [], [], []
    branch = 0
    while True:
        a = schedule.next_action(cfg, steps, probes)
        # resumable: the same decision from a copy of the record (what a new process reads)
        again = schedule.next_action(cfg, copy.deepcopy(steps), copy.deepcopy(probes))
        check((a is None) == (again is None) and (a is None or (a.kind, a.U, a.direction, a.probe)
                                                   == (again.kind, again.U, again.direction, again.probe)),
              f"the decision is not a function of the record: {a} against {again}")
        if a is None:
            return steps, probes, actions
        actions.append(a)
        check(len(actions) < limit, f"no end after {limit} actions (last {a})")
        if a.kind == "promote":
            p = dict(probes[a.probe], step=len(steps))
            probes[a.probe]["promotedToStep"] = len(steps)
            steps.append(p)
            branch = p["branch"]
            continue
        snapped, b, above, below = solve(branch, a.U, predictor)
        entry = {"step": len(steps), "U": a.U, "direction": a.direction, "snapped": snapped, "branch": b,
                 "frozenFoldAbove": above, "frozenFoldBelow": below}
        if schedule.accept_or_probe(cfg, steps, snapped, a.U):
            steps.append(entry)
            branch = b
        else:
            check(snapped, f"a probe that did not snap at {a.U}")
            entry.update(probe=len(probes), afterStep=len(steps))
            probes.append(entry)


def snap_brackets(steps):
    out = {}
    for i, s in enumerate(steps):
        if s["snapped"]:
            prev = steps[i - 1]["U"] if i else 0.0
            out.setdefault(s["direction"], (prev, s["U"]))
    return out


def check_loop(cfg, steps, probes, what):
    check(steps and steps[-1]["U"] == 0.0 and steps[-1]["direction"] == "down",
          f"{what}: the loop does not end at 0 m/s going down ({steps[-1] if steps else None})")
    for d, sign in (("up", 1), ("down", -1)):
        us = [s["U"] for s in steps if s["direction"] == d]
        check(all(sign * (b - a) > 0 for a, b in zip(us, us[1:])), f"{what}: {d} velocities not monotone: {us}")
    br = snap_brackets(steps)
    for d, fold in (("up", U_UP), ("down", U_DOWN)):
        check(d in br, f"{what}: no snap going {d}")
        lo, hi = sorted(br[d])
        check(lo < fold <= hi + 1e-12 or lo <= fold < hi, f"{what}: {d} bracket {br[d]} misses the fold {fold}")
        if cfg.schedule_kind == "adaptive":
            check(hi - lo <= cfg.snapResolution * (1 + 1e-9),
                  f"{what}: {d} bracket {br[d]} wider than snapResolution {cfg.snapResolution}")
    check(all(p["snapped"] for p in probes), f"{what}: a probe that did not snap")
    branches = [s["branch"] for s in steps]
    check(branches.count(1) > 0 and branches[-1] == 0, f"{what}: branches {branches}")
    return br


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--work", required=True)
    a = ap.parse_args()
    os.makedirs(a.work, exist_ok=True)
    try:
        base = {"Umax": 4, "step": 1, "fineStep": 0.5, "fineUp": "(0 0)", "fineDown": "(0 0)"}
        uni = make_case(a.work, "uniform", dict(base, schedule="uniform"))
        steps, probes, actions = run_loop(uni, lambda b, U: (None, None))
        check([(x.U, x.direction) for x in actions] == uni.schedule() and not probes,
              f"uniform: actions {[(x.U, x.direction) for x in actions]} are not the schedule {uni.schedule()}")
        check_loop(uni, steps, probes, "uniform")
        print(f"uniform: {len(actions)} solves, snaps {snap_brackets(steps)}")

        fine = make_case(a.work, "uniformFine", dict(base, step=0.0625, fineStep=0.0625, schedule="uniform"))
        n_fine = len(fine.schedule())
        ada = make_case(a.work, "adaptive", dict(base, schedule="adaptive", snapResolution=0.0625, foldGuidance=0.5))
        bis = make_case(a.work, "bisection", dict(base, schedule="adaptive", snapResolution=0.0625, foldGuidance=0))
        predictors = {
            "none": lambda b, U: (None, None),
            "exact": lambda b, U: (U_UP if b == 0 else None, U_DOWN if b == 1 else None),
            "late": lambda b, U: (U_UP + 0.6 if b == 0 else None, U_DOWN - 0.5 if b == 1 else None),
            "early": lambda b, U: (U_UP - 0.4 if b == 0 else None, U_DOWN + 0.4 if b == 1 else None),
            "alwaysClose": lambda b, U: (U + 0.01, U - 0.01),
        }
        runs = [(n, p, ada) for n, p in predictors.items()] + [("bisectionOnly", predictors["alwaysClose"], bis)]
        for name, pred, ada in runs:
            steps, probes, actions = run_loop(ada, pred)
            br = check_loop(ada, steps, probes, f"adaptive/{name}")
            solves = sum(1 for x in actions if x.kind == "solve")
            check(solves < n_fine, f"adaptive/{name}: {solves} solves, not fewer than the uniform "
                                   f"{n_fine} at step snapResolution")
            ups = [s["U"] for s in steps]
            gaps = [abs(y - x) for x, y in zip([0.0] + ups, ups) if abs(y - x) > 0]
            check(min(gaps) >= ada.snapResolution * (1 - 1e-9) or name != "alwaysClose",
                  f"adaptive/{name}: a step of {min(gaps)} below snapResolution")
            if ada.foldGuidance == 0:
                check(solves == sum(1 for x in run_loop(ada, predictors["none"])[2] if x.kind == "solve"),
                      "foldGuidance 0 does not ignore the fold estimate")
            print(f"adaptive/{name}: {solves} solves ({len(probes)} probes) against {n_fine} uniform at "
                  f"{ada.snapResolution} m/s; snaps {br}")

        # the lagged scheme's snap handling (lagSnaps): optional, resolve by default, only for lagged
        check(make_case(a.work, "lagDefault", dict(base, scheme="lagged")).lagSnaps == "resolve",
              "scheme lagged without lagSnaps: not 'resolve'")
        check(make_case(a.work, "lagFollow", dict(base, scheme="lagged", lagSnaps="follow")).lagSnaps == "follow",
              "lagSnaps follow not read")
        for name, entries in (("lagOther", dict(base, scheme="fixedPoint", lagSnaps="follow")),
                              ("lagBad", dict(base, scheme="lagged", lagSnaps="ignore"))):
            try:
                make_case(a.work, name, entries)
            except foamdict.DictError as e:
                check("'lagSnaps'" in str(e), f"{name}: the error does not name lagSnaps: {e}")
                print(f"{name}: refused: {e}")
            else:
                raise Failure(f"{name}: {entries} accepted")
    except Failure as e:
        print(f"scheduleTest: FAILED: {e}")
        return 1
    print("scheduleTest: passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
