#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Settings of a case from an error budget (issue 11).

    chooseSettings.py [CASE]           what CASE/system/accuracy asks for, the cheapest
                                       measured settings that reach it, their predicted
                                       errors and wall time; and the case's present
                                       settings with their own error bars
    chooseSettings.py [CASE] --write   the same, and the chosen settings written into
                                       system/velocityLoop (with the velocity step:
                                       step, fineStep), system/controlDict
                                       (shellForces window, tolerance) and
                                       constant/shellProperties (airyOrder)

system/accuracy (every entry required; a large value means no requirement):

    drag               0.05;   // relative error of the consistent drag
    lift               0.25;   // relative error of the lift
    generalisedForces  0.10;   // relative error of the largest generalised force
    snapVelocity       2;      // m/s, the snap velocities of the loop
    thresholds         1e-4;   // relative error of the tip-load thresholds F1, F2

The error model and its sources: scripts/snapfoamloop/errorbudget.py and
docs/benchmarks.md, "Settings from an error budget". Exit 0 when the budget
is met, 3 when no measured setting reaches it (the closest one is printed and,
with --write, written), 2 on bad input."""
import argparse
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from snapfoamloop import errorbudget, foamdict  # noqa: E402
from snapfoamloop.record import atomic_write  # noqa: E402

UNITS = {"drag": "rel", "lift": "rel", "generalisedForces": "rel", "snapVelocity": "m/s", "thresholds": "rel"}


def fmt_error(k, v):
    if v is None:
        return "unknown (not measured)"
    return f"{v:.3g} m/s" if UNITS[k] == "m/s" else f"{100 * v:.3g}%"


def describe(s):
    sched = s["schedule"] + (f" (snapResolution {s['snapResolution']:g} m/s)" if s["schedule"] == "adaptive" else "")
    sched += f", step {s['step']:g} m/s (fineStep {s['fineStep']:g})"
    return (f"meshLevel {s['meshLevel']}, scheme {s['scheme']} at fixedPointTolerance {s['fixedPointTolerance']:g}, "
            f"stopping rule window {s['window']} tolerance {s['tolerance']:g}, airyOrder {s['airyOrder']}, "
            f"schedule {sched}")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("case", nargs="?", default=".")
    ap.add_argument("--write", action="store_true", help="write the chosen settings into the case")
    a = ap.parse_args()
    case = os.path.abspath(a.case)
    try:
        applies, differ = errorbudget.tables_apply(case)
        if not applies:
            # the tables say how well cases/aileron's set-up is solved, not another one's
            raise errorbudget.BudgetError(
                f"{case}: the measured tables (docs/benchmarks/) are of cases/aileron's flow set-up and shell "
                f"geometry, and this case differs in {differ}: no error bar can be predicted for it (measure its "
                "own tables with bench/all.py)")
        tables = errorbudget.Tables()
        now = errorbudget.case_settings(case)
        budget = errorbudget.read_accuracy(case)
    except (errorbudget.BudgetError, foamdict.DictError, OSError) as e:
        print(f"chooseSettings: {e}", file=sys.stderr)
        return 2
    present = errorbudget.predict(tables, now)
    print(f"chooseSettings: case {case}")
    print(f"  present settings: {describe(now)}")
    print("  their error bars (predicted from the measured tables): " + ", ".join(
        f"{k} {fmt_error(k, v)}" for k, v in present["errors"].items()))
    if present["wall_s"] is not None:
        print(f"  predicted wall time of the loop on this machine (2 cores, quiet): {present['wall_s'] / 60:.1f} min")
    model = errorbudget.model_errors(case)
    print("  not covered by these bars (errors of the model, not of its solution; measured where stated):")
    print(f"    shape model (kinematics): {model['shapeModel']['text']}")
    print(f"    turbulence model: {model['turbulenceModel']['text']}")
    print(f"    near-wall treatment: {model['nearWall']['text']}")
    print(f"    not measured: {'; '.join(model['notMeasured'])}")
    if budget is None:
        print(f"  no {os.path.join(case, 'system', 'accuracy')}: nothing to choose (see --help for its entries)")
        return 0
    chosen, pred, unmet = errorbudget.choose(tables, budget, now)
    print("  budget: " + ", ".join(f"{k} {fmt_error(k, v)}" for k, v in budget.items()))
    print(f"  chosen: {describe(chosen)}")
    for k in errorbudget.ACCURACY_KEYS:
        mark = "ok" if k not in unmet else "NOT MET"
        print(f"    {k:18s} predicted {fmt_error(k, pred['errors'][k]):>24s}   budget {fmt_error(k, budget[k]):>10s}   {mark}")
    print(f"  predicted wall time of the loop on this machine: {pred['wall_s'] / 60:.1f} min "
          f"({pred['wall_s'] / present['wall_s']:.2g} x the present settings')" if present["wall_s"] else "")
    if unmet:
        print(f"chooseSettings: WARNING: no measured setting reaches the budget for {', '.join(unmet)} on this "
              "machine; the closest is shown (a finer mesh level or a tolerance that was not measured would be "
              "needed: docs/benchmarks.md)")
    changed = [k for k in errorbudget.KNOBS if chosen.get(k) != now.get(k)]
    print("  changes: " + (", ".join(f"{k} {now.get(k)} -> {chosen.get(k)}" for k in changed) or "none"))
    record = {"budget": budget, "chosen": chosen, "predicted": pred, "unmet": unmet, "present": now,
              "presentPredicted": present, "modelErrors": model, "written": bool(a.write and changed)}
    if a.write and changed:
        errorbudget.apply(case, chosen)
        print("  written into system/velocityLoop, system/controlDict, constant/shellProperties")
    out = os.path.join(case, "postProcessing")
    os.makedirs(out, exist_ok=True)
    atomic_write(os.path.join(out, "accuracy.json"), json.dumps(record, indent=1))
    return 3 if unmet else 0


if __name__ == "__main__":
    sys.exit(main())
