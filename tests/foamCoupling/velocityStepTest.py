#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""The velocity step as a knob of the error budget (scripts/snapfoamloop/
errorbudget.py, scripts/chooseSettings.py), no tools:

- the number of velocities of cases/aileron's schedule at each candidate step
  equals a count written here from its entries (step h up to fineUp, h/2
  inside it, and the same way down through fineDown);
- the bracket model against the velocity-schedule study: how far the
  reference's snap brackets lie outside another schedule's is computed here
  from docs/benchmarks/velocitySchedule.csv and must be the model's; each
  uniform schedule's midpoint error there is within half its step plus that;
- a uniform candidate's predicted snap-velocity error is half the
  generalised-force error times Umax plus half its largest step plus that
  distance, so a smaller step lowers it by exactly the half step it saves;
- for a snap budget the case's uniform step cannot reach, the chooser's
  choice fits and no candidate, any step, is cheaper by more than the keep
  margin (a brute-force search here); with the case's other knobs the uniform
  steps that fit are those the formula above allows;
- a table whose bracket misses the reference by 0.3 m/s raises every snap
  bar by 0.3 m/s (the table is read, not assumed);
- --write of a choice with another step puts step and fineStep into
  system/velocityLoop, and the driver's reader gives the schedule counted here.

Usage: velocityStepTest.py --work DIR"""
import argparse
import csv
import json
import os
import re
import shutil
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.join(HERE, "..", "..")
sys.path.insert(0, os.path.join(ROOT, "scripts"))
from snapfoamloop import errorbudget  # noqa: E402
from snapfoamloop.config import LoopConfig  # noqa: E402


class Failure(Exception):
    pass


def check(ok, what):
    if not ok:
        raise Failure(what)


def number(text, key):
    m = re.search(rf"^{key}\s+([0-9.eE+-]+)\s*;", text, re.M)
    check(m, f"system/velocityLoop: no {key}")
    return float(m.group(1))


def pair(text, key):
    m = re.search(rf"^{key}\s+\(\s*([0-9.eE+-]+)\s+([0-9.eE+-]+)\s*\)", text, re.M)
    check(m, f"system/velocityLoop: no {key}")
    return float(m.group(1)), float(m.group(2))


def count(Umax, step, fine, fine_up, fine_down):
    """Velocities of the loop, where every range is a whole number of steps."""
    up = fine_up[0] / step + (fine_up[1] - fine_up[0]) / fine + (Umax - fine_up[1]) / step
    down = (Umax - fine_down[1]) / step + (fine_down[1] - fine_down[0]) / fine + fine_down[0] / step
    for n in (up, down):
        check(abs(n - round(n)) < 1e-9, f"the count written here needs whole steps: {n}")
    return round(up) + round(down)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--work", required=True)
    a = ap.parse_args()
    work = os.path.abspath(a.work)
    try:
        case = os.path.join(work, "aileron")
        shutil.rmtree(case, ignore_errors=True)
        os.makedirs(case)
        for d in ("system", "constant", "0.orig"):
            shutil.copytree(os.path.join(ROOT, "cases", "aileron", d), os.path.join(case, d))
        path = os.path.join(case, "system", "velocityLoop")
        text = open(path).read()
        text = re.sub(r"^schedule\s[^;]*;", "schedule uniform;", text, flags=re.M)
        text = re.sub(r"^(snapResolution|foldGuidance)\s[^;]*;[^\n]*\n", "", text, flags=re.M)
        open(path, "w").write(text)
        Umax, step, fine = number(text, "Umax"), number(text, "step"), number(text, "fineStep")
        fine_up, fine_down = pair(text, "fineUp"), pair(text, "fineDown")
        base = errorbudget.case_settings(case)
        t = errorbudget.Tables()

        # 1. velocities per candidate step
        for f in errorbudget.STEP_SCALES:
            s = dict(base, step=step * f, fineStep=fine * f)
            want = count(Umax, step * f, fine * f, fine_up, fine_down)
            got = errorbudget.velocity_count(s)
            check(got == want, f"step {step * f:g}: {got} velocities, counted here {want}")
        print(f"velocities at steps {[step * f for f in errorbudget.STEP_SCALES]}: "
              f"{[count(Umax, step * f, fine * f, fine_up, fine_down) for f in errorbudget.STEP_SCALES]}")

        # 2. the bracket model against the study's brackets
        with open(os.path.join(ROOT, "docs", "benchmarks", "velocitySchedule.csv")) as fh:
            rows = list(csv.DictReader(fh))
        with open(os.path.join(ROOT, "docs", "benchmarks", "velocitySchedule.json")) as fh:
            ref_name = json.load(fh)["reference"]
        ref = next(r for r in rows if r["variant"] == ref_name)

        def br(r, kind):
            lo, hi = (float(r[f"{kind}Low"]), float(r[f"{kind}High"]))
            return min(lo, hi), max(lo, hi)
        miss = 0.0
        for r in rows:
            for kind in ("snapThrough", "snapBack"):
                (lo, hi), (rlo, rhi) = br(r, kind), br(ref, kind)
                miss = max(miss, lo - rlo, rhi - hi)
        check(abs(t.bracket_miss - miss) < 1e-12, f"bracket miss {t.bracket_miss}, computed here {miss}")
        for r in rows:
            if r["variant"].startswith("uniform-"):
                h = float(r["variant"].split("-")[1])
                for kind in ("snapThrough", "snapBack"):
                    e = float(r[f"{kind}ErrorOfMid"])
                    check(e <= h / 2 + miss + 1e-12, f"{r['variant']} {kind}: midpoint error {e} > {h / 2} + {miss}")
        print(f"brackets: the reference's lies at most {miss:.4g} m/s outside another's; every uniform midpoint "
              "within half its step of the reference")

        # 3. the snap bar of a uniform candidate against its step
        cands = [c for c in errorbudget.candidates(t, base) if c["schedule"] == "uniform"
                 and c["meshLevel"] == base["meshLevel"] and c["scheme"] == base["scheme"]
                 and c["fixedPointTolerance"] == base["fixedPointTolerance"] and c["window"] == base["window"]
                 and c["tolerance"] == base["tolerance"] and c["airyOrder"] == base["airyOrder"]]
        steps = sorted({c["step"] for c in cands})
        check(len(steps) == len(errorbudget.STEP_SCALES) and max(steps) == step,
              f"candidate steps {steps}: not the case's {step:g} and smaller ones")
        F = None
        for c in cands:
            p = errorbudget.predict(t, c)
            F = p["errors"]["generalisedForces"]
            want = 0.5 * F * Umax + 0.5 * max(c["step"], c["fineStep"]) + miss
            check(abs(p["errors"]["snapVelocity"] - want) < 1e-9,
                  f"step {c['step']:g}: snap bar {p['errors']['snapVelocity']}, expected {want}")

        # 4. a snap budget the case's uniform step cannot reach
        budget = dict(drag=1.0, lift=1.0, generalisedForces=1.0, thresholds=1e-4,
                      snapVelocity=round(0.5 * F * Umax + miss + 0.5 * (0.6 * step), 3))
        chosen, pred, unmet = errorbudget.choose(t, budget, base)
        check(not unmet and all(pred["errors"][k] <= v for k, v in budget.items()),
              f"budget {budget}: unmet {unmet}, {pred}")
        allp = [(c, errorbudget.predict(t, c)) for c in errorbudget.candidates(t, base)]
        fits = [(c, p) for c, p in allp if all(p["errors"][k] is not None and p["errors"][k] <= v
                                               for k, v in budget.items())]
        cheapest = min(p["wall_s"] for _, p in fits)
        check(pred["wall_s"] <= cheapest * (1 + errorbudget.KEEP_MARGIN) + 1e-9,
              f"chosen {pred['wall_s']:.0f} s, a fitting candidate takes {cheapest:.0f} s")
        # the uniform candidates with the case's other knobs (a finer level has a smaller force error)
        uniform_fits = [c for c in cands if errorbudget.predict(t, c)["errors"]["snapVelocity"]
                        <= budget["snapVelocity"]]
        largest = max(h for h in steps if 0.5 * h + 0.5 * F * Umax + miss <= budget["snapVelocity"])
        check(uniform_fits and max(c["step"] for c in uniform_fits) == largest,
              f"uniform schedules that fit: steps {sorted({c['step'] for c in uniform_fits})}, expected up to "
              f"{largest:g}")
        check(base["step"] not in {c["step"] for c in uniform_fits}, "the case's own step fits: not a test")
        print(f"budget snapVelocity {budget['snapVelocity']} m/s: chosen {chosen['schedule']} step "
              f"{chosen['step']:g} ({pred['wall_s'] / 60:.1f} min); uniform needs step <= {largest:g}")

        # 5. the table is read: a bracket 0.3 m/s off the reference raises the bars by 0.3 m/s
        bench = os.path.join(work, "benchmarks")
        shutil.rmtree(bench, ignore_errors=True)
        shutil.copytree(os.path.join(ROOT, "docs", "benchmarks"), bench)
        vs_path = os.path.join(bench, "velocitySchedule.json")
        vs = json.load(open(vs_path))
        row = next(r for r in vs["rows"] if r["variant"] == "uniform-1")
        lo, hi = sorted(row["snapThroughBracket"])
        rlo, _ = sorted(next(r for r in vs["rows"] if r["variant"] == vs["reference"])["snapThroughBracket"])
        row["snapThroughBracket"] = [rlo + 0.3, hi + 0.3]
        json.dump(vs, open(vs_path, "w"))
        saved = errorbudget.BENCH
        errorbudget.BENCH = bench
        try:
            t2 = errorbudget.Tables()
        finally:
            errorbudget.BENCH = saved
        check(abs(t2.bracket_miss - max(miss, 0.3)) < 1e-9, f"a bracket 0.3 m/s off: miss {t2.bracket_miss}")
        d = errorbudget.predict(t2, chosen)["errors"]["snapVelocity"] - pred["errors"]["snapVelocity"]
        check(abs(d - (max(miss, 0.3) - miss)) < 1e-9, f"a bracket 0.3 m/s off raised the snap bar by {d}")

        # 6. --write of another step
        pick = dict(base, step=_half(step), fineStep=_half(fine))
        errorbudget.apply(case, pick)
        cfg = LoopConfig(case)
        check(cfg.step == _half(step) and cfg.fineStep == _half(fine),
              f"after apply: step {cfg.step}, fineStep {cfg.fineStep}")
        want = count(Umax, _half(step), _half(fine), fine_up, fine_down)
        check(len(cfg.schedule()) == want, f"the written schedule has {len(cfg.schedule())} velocities, not {want}")
        now = errorbudget.case_settings(case)
        check(errorbudget.changes(now, pick) == 0, "after apply the case's settings differ from the written ones")
    except Failure as e:
        print(f"velocityStepTest: FAILED: {e}")
        return 1
    print("velocityStepTest: passed")
    return 0


def _half(v):
    return v / 2


if __name__ == "__main__":
    sys.exit(main())
