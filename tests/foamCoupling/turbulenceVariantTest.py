#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""bench/turbulenceModel.py's kOmegaSST variant of cases/aileron, read back by
OpenFOAM (foamDictionary -expand), not by the script that wrote it: the model
is kOmegaSST, the inlet omega is epsilon / (0.09 k) of the same inlet k and
epsilon (computed here from the intensity and length scale of
system/flowConditions), 0.orig/omega has the wall function on the shell, and
fvSolution solves omega. A case without the expected entries is refused by
name. Usage: turbulenceVariantTest.py --work DIR"""
import argparse
import os
import re
import shutil
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.join(HERE, "..", "..")
sys.path.insert(0, os.path.join(ROOT, "bench"))
import turbulenceModel  # noqa: E402


def expand(case, rel):
    p = subprocess.run(["foamDictionary", "-case", case, "-expand", os.path.join(case, rel)],
                       capture_output=True, text=True, timeout=60)
    if p.returncode != 0:
        raise SystemExit(f"foamDictionary -expand {rel} failed:\n{p.stdout}{p.stderr}")
    return p.stdout


def number(text, key):
    m = re.search(rf"^\s*{key}\s+([-+0-9.eE]+)\s*;", text, re.M)
    if not m:
        raise SystemExit(f"no numeric {key} in:\n{text}")
    return float(m.group(1))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--work", required=True)
    a = ap.parse_args()
    case = os.path.join(os.path.abspath(a.work), "kOmegaSST")
    turbulenceModel.make_variant(os.path.join(ROOT, "cases", "aileron"), case)
    fc = expand(case, "system/flowConditions")
    U, I, L = number(fc, "Uinf"), number(fc, "intensity"), number(fc, "LyRef")
    k = 1.5 * (I * U) ** 2
    eps = (2.0 / 3.0 * k) ** 1.5 / L
    omega = number(fc, "omegaInlet")
    ok = abs(omega - eps / (0.09 * k)) <= 1e-5 * omega   # foamDictionary prints 6 digits
    ok &= re.search(r"RASModel\s+kOmegaSST\s*;", expand(case, "constant/turbulenceProperties")) is not None
    om = expand(case, "0.orig/omega")
    ok &= "omegaWallFunction" in om and re.search(r"dimensions\s+\[\s*0 0 -1 0 0 0 0\s*\]", om) is not None
    ok &= "(U|k|epsilon|omega)" in open(os.path.join(case, "system", "fvSolution")).read()
    if not ok:
        print(f"turbulenceVariantTest: FAILED: omegaInlet {omega} against {eps / (0.09 * k)}, or an entry missing")
        return 1
    # a case that is not as the study expects: refused, naming the file
    broken = os.path.join(os.path.abspath(a.work), "broken")
    shutil.rmtree(broken, ignore_errors=True)
    shutil.rmtree(broken + ".src", ignore_errors=True)   # a second run finds the first one's copy
    shutil.copytree(case, broken + ".src")
    with open(os.path.join(broken + ".src", "constant", "turbulenceProperties"), "w") as f:
        f.write("FoamFile { version 2.0; format ascii; class dictionary; object turbulenceProperties; }\n"
                "simulationType laminar;\n")
    try:
        turbulenceModel.make_variant(broken + ".src", broken)
        print("turbulenceVariantTest: FAILED: a laminar case was turned into a variant")
        return 1
    except turbulenceModel.VariantError as e:
        if "turbulenceProperties" not in str(e):
            print(f"turbulenceVariantTest: FAILED: the refusal does not name the file: {e}")
            return 1
    print(f"turbulenceVariantTest: passed (omegaInlet {omega:.6g} 1/s at {U:g} m/s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
