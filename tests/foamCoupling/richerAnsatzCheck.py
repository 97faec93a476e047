#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""shellEquilibria's thresholds for a richer ansatz (no univariate elimination:
the tip-load path by continuation, F1 where the branch landed on at F2 ends)
checked by another method, the homotopy's every equilibrium at fixed loads:

  * complete degree 5 (6 terms): F2 and F1 from the continuation; 0.3 N below
    F2 the homotopy finds two stable equilibria and 0.3 N above it one, and the
    same across F1 (the stable count drops by one below F1); the unloaded
    states it reports are the homotopy's stable ones at F = 0;
  * complete degree 6 (9 terms): the path turns through a short stable
    stretch near 10.6 N that does not exist at F2; the opened branch the shell
    lands on survives to a negative load, so F1 < 0 and the shell is not
    monostable unloaded (a first-minimum-after-F2 rule said F1 = +10.6 N);
  * complete degree 5 in Legendre coordinates (x^2 P_n(2x/Lx - 1) P_m(2y/Ly),
    the same functions): the same F1, F2 (1e-6 of F2) and unloaded count.

Usage: richerAnsatzCheck.py SHELL_EQUILIBRIA WORK_DIR
Prints "richerAnsatzCheck: OK" or "richerAnsatzCheck: FAILED ..." (exit 1).
"""
import json
import os
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts"))
import ansatzStudy  # noqa: E402


def shell_equilibria(app, case, extra):
    out = subprocess.run([app, "-case", case, "-noPlot"] + extra, capture_output=True, text=True)
    if out.returncode != 0:
        raise RuntimeError("shellEquilibria %s failed:\n%s%s" % (extra, out.stdout[-2000:], out.stderr[-2000:]))
    return out.stdout


def stable_counts(app, case, loads):
    shell_equilibria(app, case, ["-allEquilibria", "(%s)" % " ".join("%.9g" % F for F in loads)])
    with open(os.path.join(case, "postProcessing", "shellEquilibria", "allEquilibria.json")) as f:
        result = json.load(f)
    return [sum(1 for e in l["equilibria"] if e["stable"]) for l in result["loads"]]


def main():
    app, work = sys.argv[1:3]
    failures = []
    thresholds = {}
    for degree in (5, 6):
        case = os.path.join(work, "degree%d" % degree)
        ansatzStudy.write_case(case, ansatzStudy.ansatz(degree), 8)
        shell_equilibria(app, case, [])
        with open(os.path.join(case, "postProcessing", "shellEquilibria", "thresholds.json")) as f:
            thresholds[degree] = json.load(f)
        t = thresholds[degree]
        print("degree %d: F2 %s N, F1 %s N, %d stable unloaded, monostable %s"
              % (degree, t["F2"], t["F1"], t["unloadedStableEquilibria"], t["monostableUnloaded"]))

    # The same functions in Legendre coordinates (xLegendre, yLegendre: x^2
    # P_n(2x/Lx - 1) P_m(2y/Ly)): the same thresholds and unloaded states,
    # through the dictionary, the energy build and the continuation.
    case = os.path.join(work, "degree5legendre")
    ansatzStudy.write_case(case, ansatzStudy.ansatz(5, basis="legendre"), 8)
    shell_equilibria(app, case, [])
    with open(os.path.join(case, "postProcessing", "shellEquilibria", "thresholds.json")) as f:
        legendre = json.load(f)
    print("degree 5 in Legendre coordinates: F2 %s N, F1 %s N, %d stable unloaded"
          % (legendre["F2"], legendre["F1"], legendre["unloadedStableEquilibria"]))
    for key in ("F2", "F1"):
        a, b = thresholds[5][key], legendre[key]
        if a is None or b is None or abs(a - b) > 1e-6 * abs(thresholds[5]["F2"]):
            failures.append("degree 5: %s = %s N in monomial and %s N in Legendre coordinates" % (key, a, b))
    if legendre["unloadedStableEquilibria"] != thresholds[5]["unloadedStableEquilibria"]:
        failures.append("degree 5: %s stable unloaded states in Legendre coordinates, %s in monomials"
                        % (legendre["unloadedStableEquilibria"], thresholds[5]["unloadedStableEquilibria"]))

    t = thresholds[5]
    case = os.path.join(work, "degree5")
    # 0.3 N: within 0.1 N of this F1 the homotopy loses the opened root (168 of 169
    # finite roots, the accounting complete: docs/model.md section 6, a known limit)
    eps = 0.3
    counts = stable_counts(app, case, [t["F2"] - eps, t["F2"] + eps, t["F1"] + eps, t["F1"] - eps, 0.0])
    print("degree 5, stable equilibria by homotopy at F2 -/+ %g, F1 +/- %g, 0: %s" % (eps, eps, counts))
    if counts[0] != counts[1] + 1:
        failures.append("degree 5: the stable count does not drop by one across F2 = %s N: %s" % (t["F2"], counts[:2]))
    if counts[2] != counts[3] + 1:
        failures.append("degree 5: the stable count does not drop by one across F1 = %s N: %s" % (t["F1"], counts[2:4]))
    if counts[4] != t["unloadedStableEquilibria"]:
        failures.append("degree 5: %d stable unloaded states reported, the homotopy finds %d"
                        % (t["unloadedStableEquilibria"], counts[4]))

    t = thresholds[6]
    if not (t["F1"] is not None and t["F1"] < 0):
        failures.append("degree 6: F1 = %s N, expected below zero (the opened branch landed on at F2 = %s N "
                        "survives unloading)" % (t["F1"], t["F2"]))
    if not t.get("landingBranchesAtF2"):
        failures.append("degree 6: no landing branch at F2 reported")
    if t["monostableUnloaded"] is not False or t["unloadedStableEquilibria"] < 2:
        failures.append("degree 6: monostableUnloaded %s with %s stable unloaded states; the traced path "
                        "crosses F = 0 on the opened branch" % (t["monostableUnloaded"], t["unloadedStableEquilibria"]))
    if failures:
        print("richerAnsatzCheck: FAILED\n  " + "\n  ".join(failures))
        sys.exit(1)
    print("richerAnsatzCheck: OK")


if __name__ == "__main__":
    try:
        main()
    except RuntimeError as e:
        print("richerAnsatzCheck: FAILED\n  %s" % e)
        sys.exit(1)
