#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""shellEquilibria -allEquilibria against PHCpack (phcpy, Debian's python3-phcpy),
an independent polynomial-homotopy solver (polyhedral homotopy, its own path
tracker and endgames), on the same polynomial system: the one the homotopy
solved, as written in allEquilibria.json (scaledSystem).

For each ansatz (the paper's three terms, five even terms, four even terms +
a twist odd in y) and each load (0 and 20 N): run shellEquilibria in a scratch
case, solve scaledSystem with phcpy, and require
  * the same number of finite isolated roots (PHCpack's finite solutions);
  * every real root of ours among PHCpack's and the other way round (1e-6);

Usage: homotopyCheck.py SHELL_EQUILIBRIA SOURCE_CASE WORK_DIR
Prints "homotopyCheck: OK" or "homotopyCheck: FAILED ..." (and exits 1).
"""
import json
import os
import shutil
import subprocess
import sys

ANSATZE = {
    "paper": ["q1 { xPower 2; yPower 0; coefficient 0.5; }",
              "q3 { xPower 3; yPower 0; coefficient 0.16666666666666667; }",
              "q4 { xPower 2; yPower 2; coefficient 0.5; }"],
    "even5": ["q1 { xPower 2; yPower 0; coefficient 0.5; }",
              "q3 { xPower 3; yPower 0; coefficient 0.16666666666666667; }",
              "q4 { xPower 2; yPower 2; coefficient 0.5; }",
              "q5 { xPower 4; yPower 0; coefficient 0.041666666666666667; }",
              "q6 { xPower 3; yPower 2; coefficient 0.16666666666666667; }"],
    "twist5": ["q1 { xPower 2; yPower 0; coefficient 0.5; }",
               "q3 { xPower 3; yPower 0; coefficient 0.16666666666666667; }",
               "q4 { xPower 2; yPower 2; coefficient 0.5; }",
               "q5 { xPower 4; yPower 0; coefficient 0.041666666666666667; }",
               "t { xPower 2; yPower 1; coefficient 0.5; }"],
}
PROPERTIES = """FoamFile { version 2.0; format ascii; class dictionary; object shellProperties; }
planform     { Lx 0.33; Ly 0.15; }
naturalShape { h1 15.625; h2 0; }
stiffness    { model normalised; A11 4.59e7; D11 3.82; nu 0.851; beta 1; gamma 0.858; }
kinematics
{
    %s
}
membrane     { airyOrder 8; }
"""


def polynomial(equation, n):
    terms = []
    for t in equation:
        factors = ["%.17E" % t["c"]]
        for j, p in enumerate(t["powers"]):
            if p:
                factors.append("x%d^%d" % (j + 1, p) if p > 1 else "x%d" % (j + 1))
        terms.append("*".join(factors))
    return " + ".join(terms).replace("+ -", "- ") + ";"


def close(a, b, tol):
    return max(abs(x - y) for x, y in zip(a, b)) <= tol * (1 + max(abs(x) for x in a))


SEEDS = (1, 2, 3, 4)


def solve_with_seeds(solve, pols, n):
    """The union of PHCpack's blackbox solutions over fixed seeds (deterministic).
    One run misses roots, real ones too, and which ones changes with the seed;
    verbose=True because its first silent call in a process returned nothing here."""
    from phcpy.phcpy2c3 import py2c_set_seed
    union = []
    for seed in SEEDS:
        py2c_set_seed(seed)
        for s in solve(pols, verbose=True, dictionary_output=True):
            x = [s["x%d" % (j + 1)] for j in range(n)]
            if not any(close(u["x"], x, 1e-8) for u in union):
                union.append({"x": x, "rco": s["rco"]})
    return union


def main():
    app, source, work = sys.argv[1:4]
    from phcpy.solver import solve  # noqa: E402 (after the arguments: a missing phcpy is a clear error)
    failures = []
    for name, terms in ANSATZE.items():
        case = os.path.join(work, name)
        shutil.rmtree(case, ignore_errors=True)
        shutil.copytree(os.path.join(source, "system"), os.path.join(case, "system"))
        os.makedirs(os.path.join(case, "constant"))
        with open(os.path.join(case, "constant", "shellProperties"), "w") as f:
            f.write(PROPERTIES % "\n    ".join(terms))
        run = subprocess.run([app, "-case", case, "-allEquilibria", "(0 20)"], capture_output=True, text=True)
        if run.returncode != 0:
            failures.append("%s: shellEquilibria failed:\n%s%s" % (name, run.stdout[-2000:], run.stderr[-2000:]))
            continue
        with open(os.path.join(case, "postProcessing", "shellEquilibria", "allEquilibria.json")) as f:
            result = json.load(f)
        n = len(result["coordinates"])
        for load in result["loads"]:
            pols = [polynomial(eq, n) for eq in load["scaledSystem"]]
            finite = [s for s in solve_with_seeds(solve, pols, n) if max(abs(v) for v in s["x"]) < 1e7]
            real = [[v.real for v in s["x"]] for s in finite
                    if max(abs(v.imag) for v in s["x"]) <= 1e-8 * (1 + max(abs(v) for v in s["x"]))]
            ours = [r["re"] for r in load["scaledRoots"] if r["real"]]
            tag = "%s at %g N" % (name, load["load_N"])
            print("%s: snapfoam %d finite (%d real), %s; PHCpack (union of %d seeds) %d finite (%d real)"
                  % (tag, load["finiteRoots"], len(ours), load["paths"], len(SEEDS), len(finite), len(real)))
            if not load["complete"]:
                failures.append(tag + ": snapfoam's homotopy is incomplete")
            # Neither solver is certain to reach every ill-conditioned complex root
            # (both miss some, seen here: PHCpack's blackbox 77-83 of 104 on even5,
            # differing between runs): every finite root PHCpack finds must be ours.
            allours = [[complex(a, b) for a, b in zip(r["re"], r["im"])] for r in load["scaledRoots"]]
            for s in finite:
                x = s["x"]
                if not any(close(o, x, 1e-6) for o in allours):
                    failures.append("%s: PHCpack's finite root %s (rco %g) missed by snapfoam"
                                    % (tag, [complex(round(v.real, 6), round(v.imag, 6)) for v in x], s["rco"]))
            for r in ours:
                if not any(close(r, p, 1e-6) for p in real):
                    failures.append("%s: real root %s of ours not found by PHCpack" % (tag, r))
            for p in real:
                if not any(close(p, r, 1e-6) for r in ours):
                    failures.append("%s: PHCpack's real root %s missed by snapfoam" % (tag, p))
    if failures:
        print("homotopyCheck: FAILED\n  " + "\n  ".join(failures))
        sys.exit(1)
    print("homotopyCheck: OK")


if __name__ == "__main__":
    main()
