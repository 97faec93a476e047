#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Settings from an error budget (scripts/chooseSettings.py,
scripts/snapfoamloop/errorbudget.py), no tools:

- the tables read from docs/benchmarks/*.json give mesh errors no smaller
  than the 25 m/s errors docs/benchmarks.md states for the coarse, medium
  and fine levels (written there by hand from the same study);
- for several budgets the choice fits the budget by the model's own
  prediction, and no candidate that fits is cheaper by more than the keep
  margin (a brute-force search written here);
- tightening a budget never makes the chosen loop cheaper;
- a budget no measured setting reaches (lift to 1%) is reported: exit 3,
  WARNING naming the quantity;
- --write on a copy of cases/aileron: the case then has the chosen settings
  (read back), its dictionaries still load (LoopConfig), a second run changes
  nothing, and the flow solves' store key does not depend on system/accuracy;
- bad system/accuracy entries end in exit 2 naming the entry.

Usage: errorBudgetTest.py --work DIR"""
import argparse
import csv
import json
import os
import re
import shutil
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.join(HERE, "..", "..")
sys.path.insert(0, os.path.join(ROOT, "scripts"))
from snapfoamloop import aerostore, errorbudget  # noqa: E402
from snapfoamloop.config import LoopConfig  # noqa: E402

TOOL = os.path.join(ROOT, "scripts", "chooseSettings.py")


class Failure(Exception):
    pass


def check(ok, what):
    if not ok:
        raise Failure(what)


def write_accuracy(case, **b):
    with open(os.path.join(case, "system", "accuracy"), "w") as f:
        for k, v in b.items():
            f.write(f"{k} {v};\n")


def tool(case, *extra):
    p = subprocess.run([sys.executable, TOOL, case, *extra], capture_output=True, text=True)
    return p.returncode, p.stdout + p.stderr


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--work", required=True)
    a = ap.parse_args()
    try:
        t = errorbudget.Tables()
        with open(os.path.join(ROOT, "docs", "benchmarks.md")) as f:
            text = f.read()
        m = re.search(r"\| 25 \| drag \|[^\n]*coarse -([\d.]+)%, medium -([\d.]+)%, fine -([\d.]+)% \|", text)
        check(m, "docs/benchmarks.md has no 25 m/s drag row with the levels' errors")
        for level, stated in zip(("coarse", "medium", "fine"), m.groups()):
            got = 100 * t.mesh_errors[level]["drag"]
            # the model takes the largest error over the velocities (and the p = 2 extrapolation where
            # p is above the formal order): at least the 25 m/s error stated there, and not absurd
            check(float(stated) - 0.051 <= got < 20.0,
                  f"{level} drag error {got:.2f}% against docs/benchmarks.md's {stated}% at 25 m/s")
        print("tables: mesh errors " + ", ".join(f"{lv} {100 * t.mesh_errors[lv]['drag']:.2f}%" for lv in
                                                   ("coarse", "medium", "fine")) + " (drag)")

        case = os.path.join(a.work, "aileron")
        shutil.rmtree(case, ignore_errors=True)
        os.makedirs(case)
        for d in ("system", "constant", "0.orig"):
            shutil.copytree(os.path.join(ROOT, "cases", "aileron", d), os.path.join(case, d))
        if os.path.exists(os.path.join(case, "system", "accuracy")):
            os.remove(os.path.join(case, "system", "accuracy"))
        # start from settings the budgets below change (the fixed point, a uniform schedule)
        path = os.path.join(case, "system", "velocityLoop")
        with open(path) as f:
            text = f.read()
        text = re.sub(r"^scheme\s[^;]*;", "scheme fixedPoint;", text, flags=re.M)
        text = re.sub(r"^schedule\s[^;]*;", "schedule uniform;", text, flags=re.M)
        text = re.sub(r"^(snapResolution|foldGuidance)\s[^;]*;[^\n]*\n", "", text, flags=re.M)
        with open(path, "w") as f:
            f.write(text)
        LoopConfig(case)
        key_before = aerostore.mesh_key(case, "coarse")
        base = errorbudget.case_settings(case)

        # the default case: its own system/accuracy is met by its own settings, so the error bars it
        # states are those of the settings it runs with (new tables that move the choice fail here)
        default = os.path.join(a.work, "aileronDefault")
        shutil.rmtree(default, ignore_errors=True)
        os.makedirs(default)
        for d in ("system", "constant", "0.orig"):
            shutil.copytree(os.path.join(ROOT, "cases", "aileron", d), os.path.join(default, d))
        code, out = tool(default)
        check(code == 0 and "changes: none" in out,
              f"cases/aileron's settings are not the cheapest that meet its system/accuracy: exit {code}\n{out}")
        print("the default case meets its own budget with its own settings")

        # lift is the weakest quantity: the mesh study's lift at 15 m/s is still 9% from fine to xfine,
        # so no level reaches much below 25%
        budgets = [dict(drag=0.12, lift=0.35, generalisedForces=0.15, snapVelocity=2.5, thresholds=1e-4),
                   dict(drag=0.10, lift=0.35, generalisedForces=0.12, snapVelocity=2.5, thresholds=1e-4),
                   dict(drag=0.07, lift=0.30, generalisedForces=0.08, snapVelocity=1.5, thresholds=1e-4),
                   dict(drag=0.06, lift=0.25, generalisedForces=0.07, snapVelocity=1.25, thresholds=2e-5)]
        walls = []
        for b in budgets:
            s, p, unmet = errorbudget.choose(t, b, base)
            check(not unmet, f"budget {b}: unmet {unmet}")
            for k, v in b.items():
                check(p["errors"][k] is not None and p["errors"][k] <= v, f"budget {b}: {k} {p['errors'][k]} > {v}")
            predictions = [errorbudget.predict(t, c) for c in errorbudget.candidates(t, base)]
            fits = [x["wall_s"] for x in predictions
                    if all(x["errors"][k] is not None and x["errors"][k] <= v for k, v in b.items())]
            check(p["wall_s"] <= min(fits) * (1 + errorbudget.KEEP_MARGIN) + 1e-9,
                  f"budget {b}: chosen {p['wall_s']:.0f} s, a fitting candidate takes {min(fits):.0f} s")
            walls.append(p["wall_s"])
            print(f"budget {b}: {s['meshLevel']}, {s['scheme']} {s['fixedPointTolerance']:g}, {s['schedule']} "
                  f"{s.get('snapResolution')}, predicted {p['wall_s'] / 60:.1f} min")
        check(all(x <= y * (1 + errorbudget.KEEP_MARGIN) for x, y in zip(walls, walls[1:])),
              f"a tighter budget gave a cheaper loop: {walls}")

        write_accuracy(case, drag=0.05, lift=0.01, generalisedForces=0.10, snapVelocity=2, thresholds=1e-4)
        code, out = tool(case)
        check(code == 3 and "WARNING" in out and "lift" in out.split("WARNING")[1].split("\n")[0],
              f"an unreachable lift budget: exit {code}\n{out}")

        write_accuracy(case, **budgets[1])
        code, out = tool(case, "--write")
        check(code == 0 and "written into" in out, f"--write: exit {code}\n{out}")
        chosen, _, _ = errorbudget.choose(t, budgets[1], base)
        now = errorbudget.case_settings(case)
        for k in errorbudget.KNOBS:
            check(now.get(k) == chosen.get(k), f"after --write {k} = {now.get(k)}, chosen {chosen.get(k)}")
        LoopConfig(case)
        code, out = tool(case, "--write")
        check(code == 0 and "changes: none" in out, f"a second --write changed something:\n{out}")
        check(aerostore.mesh_key(case, "coarse") == key_before or now["window"] != base["window"]
              or now["tolerance"] != base["tolerance"], "system/accuracy or velocityLoop changed the store's mesh key")

        for bad, name in (("drag -1;", "drag"), ("dragg 0.1;", "dragg"), ("drag nan;", "drag")):
            with open(os.path.join(case, "system", "accuracy"), "w") as f:
                f.write(bad + "\nlift 0.2;\ngeneralisedForces 0.1;\nsnapVelocity 1;\nthresholds 1e-4;\n")
            code, out = tool(case)
            check(code == 2 and f"'{name}'" in out, f"bad accuracy {bad!r}: exit {code}\n{out}")

        # -- what the numerical bars do not cover --------------------------------
        # The shape model's truncation, computed here from the stored ansatz study
        # (not from the error model's code): the paper's three coordinates are its
        # degree-3 row, the reference its highest degree at the highest Airy order.
        with open(os.path.join(ROOT, "docs", "model", "ansatz-legendre.csv")) as f:
            rows = [r for r in csv.DictReader(f) if r["basis"] == "legendre" and r["F2_N"] and not r["error"]]
        ref = max(rows, key=lambda r: (int(r["degree"]), int(r["airyOrder"])))
        paper = max((r for r in rows if r["terms"] == "p0_0 p1_0 p0_2"), key=lambda r: int(r["airyOrder"]))
        expected = abs(float(paper["F2_N"]) / float(ref["F2_N"]) - 1)
        me = errorbudget.model_errors(case)
        got = me["shapeModel"]["error"]
        check(got is not None and abs(got - expected) <= 1e-12 * expected,
              f"shape-model error {got} of the paper's kinematics, expected {expected} from the ansatz study")
        check("24.5" in me["shapeModel"]["text"], "the paper's kinematics: the converged loop's snap is not named")
        # the same space in the Legendre basis, in another order: the same row
        props = os.path.join(case, "constant", "shellProperties")
        with open(props) as f:
            original = f.read()
        legendre = re.sub(r"^kinematics\b.*?\n\}", "kinematics\n{\n"
                          "    a { xPower 2; yPower 0; coefficient 0.5; xLegendre 0; yLegendre 2; }\n"
                          "    b { xPower 2; yPower 0; coefficient 0.5; }\n"
                          "    c { xPower 2; yPower 0; coefficient 0.5; xLegendre 1; }\n}",
                          original, count=1, flags=re.S | re.M)
        check(legendre != original, "shellProperties: no kinematics {} block to replace")
        with open(props, "w") as f:
            f.write(legendre)
        got = errorbudget.model_errors(case)["shapeModel"]["error"]
        check(got is not None and abs(got - expected) <= 1e-12 * expected,
              f"the paper's space in Legendre terms: shape-model error {got}, expected {expected}")
        # a space the study does not have (x^3 without x^2): unknown, and said
        with open(props, "w") as f:
            f.write(re.sub(r"^kinematics\b.*?\n\}", "kinematics\n{\n"
                           "    a { xPower 3; yPower 0; coefficient 0.5; }\n"
                           "    b { xPower 2; yPower 2; coefficient 0.5; }\n}", original, count=1, flags=re.S | re.M))
        sm = errorbudget.model_errors(case)["shapeModel"]
        check(sm["error"] is None and sm["text"].startswith("unknown"), f"an unstudied ansatz: {sm}")
        with open(props, "w") as f:
            f.write(original)
        tm = errorbudget.model_errors(case)["turbulenceModel"]
        with open(os.path.join(ROOT, "docs", "benchmarks", "stoppingRule.json")) as f:
            ke = json.load(f)["settled"]["25"]["drag"]
        with open(os.path.join(ROOT, "docs", "benchmarks", "turbulenceModel-kOmegaSST.json")) as f:
            sst = json.load(f)["settled"]["25"]["drag"]
        check(tm["errors"]["drag"] >= abs(sst / ke - 1) - 1e-12, f"turbulence-model drag error {tm['errors']}")
        # the near-wall treatment: prism layers against the case's mesh, the same coarse shapes
        nw = errorbudget.model_errors(case)["nearWall"]
        level = errorbudget.case_settings(case)["meshLevel"]  # the level --write chose above; layers were run on it
        with open(os.path.join(ROOT, "docs", "benchmarks", "wallTreatment.json")) as f:
            runs = [r for r in json.load(f)["runs"] if r["level"] == level and r.get("converged")]
        by = {(r["variant"], r["U"]): r["drag"] for r in runs}
        pairs = [(by[("layers", U)], by[("kEpsilon", U)]) for (v, U) in by if v == "layers" and ("kEpsilon", U) in by]
        check(pairs and nw["errors"] is not None and nw["level"] == level
              and abs(nw["errors"]["drag"] - max(abs(a / b - 1) for a, b in pairs)) <= 1e-12,
              f"near-wall drag error {nw} against the pairs {pairs}")
        os.remove(os.path.join(case, "system", "accuracy"))  # the last bad one above
        code, out = tool(case)
        check("not covered" in out and "kOmegaSST" in out and "F2" in out and "prism layers" in out,
              f"chooseSettings does not print what its bars do not cover:\n{out}")
        print(f"model errors: shape model {100 * expected:.3g}% in F2, turbulence model "
              f"{100 * tm['errors']['drag']:.2g}% in drag")

        # tables measured on another set-up say nothing about this one: refused
        other = os.path.join(a.work, "otherSetUp")
        shutil.rmtree(other, ignore_errors=True)
        shutil.copytree(case, other)
        with open(os.path.join(other, "system", "flowConditions"), "a") as f:
            f.write("\n// changed\n")
        code, out = tool(other)
        check(code == 2 and "system/flowConditions" in out, f"another flow set-up: exit {code}\n{out}")
    except Failure as e:
        print(f"errorBudgetTest: FAILED: {e}")
        return 1
    print("errorBudgetTest: passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
