#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""The turbulence model against the case's kEpsilon with wall functions, on
the same fixed shapes (issue 11: near-wall treatment and turbulence model).

Usage: bench/turbulenceModel.py [CASE] --out DIR [--apps DIR] [--np 1]
           [--velocities 15,25] [--iterations 1000] [--reference JSON] [--analyse]

1. A variant of CASE (default cases/aileron) in DIR/kOmegaSST/case, made by
   make_variant from the case's own files, every edit checked: RASModel
   kOmegaSST; 0.orig/omega from 0.orig/epsilon (omegaWallFunction on the
   shell, the inlet value kept through mapFields); omegaInlet =
   epsilonInlet / (0.09 kInlet) in system/flowConditions (#eval: the same inlet
   k and epsilon, so the same intensity and length scale); omega in the
   fvSchemes and fvSolution entries that name k and epsilon. Nothing else
   changes (mesh, stopping rule, surface).
2. bench/stoppingRule.py on the variant: one long solve per velocity at the
   consistent upward-branch shape q(U) of the moving-mesh loop record, every
   iteration recorded (DIR/kOmegaSST/stoppingRule.json).
3. The settled values (last iteration; their drift over the last 20% says
   whether the solve settled) against the reference kEpsilon study's at the
   same U (default docs/benchmarks/stoppingRule.json, the same shapes and
   iterations): DIR/turbulenceModel.{json,csv,png}.

Prism layers (the other near-wall alternative) are bench/wallTreatment.py's
layers variant (snappyHexMesh addLayers on the baffle; the case itself has
none: docs/benchmarks.md, "Near wall")."""
import argparse
import csv
import json
import os
import re
import shutil
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.join(HERE, "..")
QUANTITIES = ("drag", "lift", "F_q1", "F_q3", "F_q4")
CMU = 0.09   # kEpsilon's C_mu: omega = epsilon / (C_mu k) for the same turbulence


class VariantError(RuntimeError):
    pass


def _edit(path, pattern, repl, what, flags=0):
    with open(path) as f:
        text = f.read()
    new, n = re.subn(pattern, repl, text, flags=flags)
    if n == 0:
        raise VariantError(f"{path}: no {what} to change (the case's files are not as this study expects)")
    with open(path, "w") as f:
        f.write(new)


def make_variant(case, dest):
    """A kOmegaSST copy of `case` in `dest` (replaced); VariantError naming the
    file when an expected entry is missing."""
    if os.path.isdir(dest):
        shutil.rmtree(dest)
    os.makedirs(dest)
    for d in ("system", "constant", "0.orig"):
        shutil.copytree(os.path.join(case, d), os.path.join(dest, d))
    _edit(os.path.join(dest, "constant", "turbulenceProperties"), r"(RASModel\s+)kEpsilon\s*;",
          r"\g<1>kOmegaSST;   // bench/turbulenceModel.py variant", "RASModel kEpsilon")
    _edit(os.path.join(dest, "system", "flowConditions"), r"(\n\s*epsilonInlet\b[^\n]*\n)",
          r"\g<1>omegaInlet      #eval{ $epsilonInlet/(" + f"{CMU:g}" + r"*$kInlet) };   "
          r"// 1/s: the same k and epsilon (bench/turbulenceModel.py)\n", "epsilonInlet entry")
    schemes = os.path.join(dest, "system", "fvSchemes")
    _edit(schemes, r"(\n(\s*)grad\(k\)[^\n]*\n)", r"\g<1>\g<2>grad(omega)     cellLimited Gauss linear 1;\n",
          "grad(k) scheme")
    _edit(schemes, r"(\n(\s*)div\(phi,k\)[^\n]*\n)", r"\g<1>\g<2>div(phi,omega)  bounded Gauss limitedLinear 1;\n",
          "div(phi,k) scheme")
    for name in ("fvSolution", "fvSolution.safe"):
        path = os.path.join(dest, "system", name)
        if os.path.isfile(path):
            _edit(path, r"\(U\|k\|epsilon\)", "(U|k|epsilon|omega)", "solver entry \"(U|k|epsilon)\"")
            _edit(path, r"\(k\|epsilon\)", "(k|epsilon|omega)", "relaxation entry \"(k|epsilon)\"")
    with open(os.path.join(dest, "0.orig", "epsilon")) as f:
        text = f.read()
    omega = (text.replace("object      epsilon;", "object      omega;")
             .replace("[0 2 -3 0 0 0 0]", "[0 0 -1 0 0 0 0]")
             .replace("epsilonWallFunction", "omegaWallFunction").replace("$epsilonInlet", "$omegaInlet"))
    for needed in ("object      omega;", "[0 0 -1 0 0 0 0]", "omegaWallFunction", "$omegaInlet"):
        if needed not in omega:
            raise VariantError(f"{dest}/0.orig/epsilon: cannot make omega from it ({needed!r} missing)")
    with open(os.path.join(dest, "0.orig", "omega"), "w") as f:
        f.write(omega)
    return dest


def compare(study, reference):
    """Rows per (U, quantity): the variant's settled value, the reference's,
    the relative change, and both drifts."""
    rows = []
    for U in sorted(set(study["settled"]) & set(reference["settled"]), key=float):
        for q in QUANTITIES:
            a, b = study["settled"][U].get(q), reference["settled"][U].get(q)
            if a is None or b is None:
                continue
            rows.append({"U": float(U), "quantity": q, "kOmegaSST": a, "kEpsilon": b, "relChange": a / b - 1,
                         "driftKOmegaSST": study["driftLast20pct_rel"][U][q],
                         "driftKEpsilon": reference["driftLast20pct_rel"][U][q]})
    return rows


def write(out, rows, source):
    with open(os.path.join(out, "turbulenceModel.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    worst = {q: max((abs(r["relChange"]) for r in rows if r["quantity"] == q), default=None) for q in QUANTITIES}
    with open(os.path.join(out, "turbulenceModel.json"), "w") as f:
        json.dump({"rows": rows, "largestRelChange": worst, "reference": source,
                   "unsettledBelowDrift": 1e-3,
                   "method": __doc__.split("Usage")[0].strip()}, f, indent=1)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    velocities = sorted({r["U"] for r in rows})
    fig, ax = plt.subplots(figsize=(8, 4.5))
    width = 0.8 / len(velocities)
    for k, U in enumerate(velocities):
        vals = [next((100 * r["relChange"] for r in rows if r["U"] == U and r["quantity"] == q), 0.0)
                for q in QUANTITIES]
        unsettled = any(r["driftKOmegaSST"] > 1e-3 for r in rows if r["U"] == U)
        ax.bar([i + k * width for i in range(len(QUANTITIES))], vals, width,
               label=f"U = {U:g} m/s" + (" (kOmegaSST not settled: mean of an oscillation)" if unsettled else ""))
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_xticks([i + 0.4 - width / 2 for i in range(len(QUANTITIES))])
    ax.set_xticklabels(QUANTITIES, fontsize=11)
    ax.set_ylabel("kOmegaSST against kEpsilon (%)", fontsize=11)
    ax.set_title("Turbulence model on the same fixed shapes (coarse mesh, pressure forces)", fontsize=11)
    ax.legend(fontsize=10)
    ax.grid(axis="y", alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "turbulenceModel.png"), dpi=120)
    return worst


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("case", nargs="?", default=os.path.join(ROOT, "cases", "aileron"))
    ap.add_argument("--out", required=True)
    ap.add_argument("--apps", default=os.path.join(ROOT, "build", "apps"))
    ap.add_argument("--np", type=int, default=1)
    ap.add_argument("--velocities", default="15,25")
    ap.add_argument("--iterations", type=int, default=1000)
    ap.add_argument("--reference", default=os.path.join(ROOT, "docs", "benchmarks", "stoppingRule.json"),
                    help="the kEpsilon stopping-rule study on the same shapes (its settled values)")
    ap.add_argument("--analyse", action="store_true", help="no solves: compare the stored ones")
    ap.add_argument("--variant-only", action="store_true", help="make the variant case and stop")
    a = ap.parse_args(argv)
    out = os.path.abspath(a.out)
    study_dir = os.path.join(out, "kOmegaSST")
    variant = os.path.join(study_dir, "case")
    os.makedirs(study_dir, exist_ok=True)
    try:
        if not a.analyse:
            make_variant(os.path.abspath(a.case), variant)
            print(f"turbulenceModel: variant {variant}")
            if a.variant_only:
                return 0
            cmd = [sys.executable, os.path.join(HERE, "stoppingRule.py"), variant, "--out", study_dir,
                   "--apps", a.apps, "--np", str(a.np), "--velocities", a.velocities,
                   "--iterations", str(a.iterations)]
            code = subprocess.run(cmd).returncode
            if code != 0:
                print(f"turbulenceModel: the kOmegaSST solves failed (exit {code}): {' '.join(cmd)}", file=sys.stderr)
                return 1
        with open(os.path.join(study_dir, "stoppingRule-summary.json")) as f:
            study = json.load(f)
        with open(a.reference) as f:
            reference = json.load(f)
    except (VariantError, OSError, json.JSONDecodeError) as e:
        print(f"turbulenceModel: {e}", file=sys.stderr)
        return 2
    rows = compare(study, reference)
    if not rows:
        print("turbulenceModel: no velocity in both studies", file=sys.stderr)
        return 2
    worst = write(out, rows, os.path.relpath(a.reference, ROOT))
    print("| U (m/s) | quantity | kOmegaSST | kEpsilon | change | drift kOmegaSST |")
    print("|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['U']:g} | {r['quantity']} | {r['kOmegaSST']:.5g} | {r['kEpsilon']:.5g} | "
              f"{100 * r['relChange']:+.1f}% | {100 * r['driftKOmegaSST']:.2g}% |")
    print("largest change: " + ", ".join(f"{q} {100 * v:.1f}%" for q, v in worst.items() if v is not None))
    return 0


if __name__ == "__main__":
    sys.exit(main())
