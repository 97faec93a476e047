#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""The whole velocity loop with each coupling scheme, side by side (issue 9's
and issue 11's whole-loop comparison).

Usage: bench/wholeLoop.py [CASE] --out DIR [--apps DIR] [--np N]
           [--schemes fixedPoint,movingMesh] [--umax U]

For each scheme a copy of CASE (default cases/aileron) in DIR/<scheme>/case
with only `scheme` changed in system/velocityLoop (and, with --umax, Umax and
the fine ranges clipped to it: a shorter loop for a quick check), the loop
run by scripts/velocityLoop.py (it resumes: a second run costs nothing), then
bench/compareLoops.py on the first two: per velocity drag, lift, meshes,
flow iterations, wall time; totals, the wall-time ratio and the largest drag
difference (DIR/compareLoops.{csv,json,png})."""
import argparse
import os
import re
import shutil
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.join(HERE, "..")


def _set(text, key, value, path):
    new, n = re.subn(rf"^{key}(\s+)[^;]*;", rf"{key}\g<1>{value};", text, count=1, flags=re.M)
    if n != 1:
        raise SystemExit(f"wholeLoop: {path} has no entry '{key}'")
    return new


def prepare(case, folder, scheme, umax):
    """The scheme's copy of the case (made once: a later run resumes its loop)."""
    dest = os.path.join(folder, "case")
    if os.path.isdir(dest):
        return dest
    tmp = dest + ".tmp"
    shutil.rmtree(tmp, ignore_errors=True)
    os.makedirs(tmp)
    for d in ("system", "constant", "0.orig"):
        shutil.copytree(os.path.join(case, d), os.path.join(tmp, d))
    path = os.path.join(tmp, "system", "velocityLoop")
    with open(path) as f:
        text = f.read()
    text = _set(text, "scheme", scheme, path)
    if umax is not None:
        text = _set(text, "Umax", f"{umax:g}", path)
        for key in ("fineUp", "fineDown"):
            text = _set(text, key, "(0 0)", path)
    with open(path, "w") as f:
        f.write(text)
    os.replace(tmp, dest)
    return dest


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("case", nargs="?", default=os.path.join(ROOT, "cases", "aileron"))
    ap.add_argument("--out", required=True)
    ap.add_argument("--apps", default=os.path.join(ROOT, "build", "apps"))
    ap.add_argument("--np", type=int, help="processes per solve (default: the case's)")
    ap.add_argument("--schemes", default="fixedPoint,movingMesh")
    ap.add_argument("--umax", type=float, help="a shorter loop: Umax clipped to this, no fine ranges")
    a = ap.parse_args(argv)
    schemes = a.schemes.split(",")
    if len(schemes) < 2:
        raise SystemExit("wholeLoop: two schemes at least, to compare")
    out = os.path.abspath(a.out)
    loops = []
    for scheme in schemes:
        folder = os.path.join(out, scheme)
        case = prepare(os.path.abspath(a.case), folder, scheme, a.umax)
        cmd = [sys.executable, os.path.join(ROOT, "scripts", "velocityLoop.py"), case, "--apps", a.apps]
        if a.np:
            cmd += ["--np", str(a.np)]
        print(f"wholeLoop: {scheme}: {' '.join(cmd)}", flush=True)
        with open(os.path.join(folder, "loop.log"), "a") as log:
            code = subprocess.run(cmd, stdout=log, stderr=subprocess.STDOUT).returncode
        if code != 0:
            print(f"wholeLoop: the {scheme} loop failed (exit {code}; {folder}/loop.log)", file=sys.stderr)
            return 1
        loops.append(os.path.join(case, "postProcessing", "loop"))
    return subprocess.run([sys.executable, os.path.join(HERE, "compareLoops.py"), loops[0], loops[1],
                           "--out", out]).returncode


if __name__ == "__main__":
    sys.exit(main())
