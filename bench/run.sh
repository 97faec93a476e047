#!/bin/bash
# SPDX-License-Identifier: GPL-3.0-or-later
# The shell-model benchmark: C++ and the plain numpy reference, side by side
# in one run on the same coefficients. Usage: bench/run.sh [BUILD_DIR [OUT_DIR]]
# The C++ results (json) stay in OUT_DIR (default bench/results/shellCore, git-ignored).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-$root/build}"
out="${2:-$root/bench/results/shellCore}"
mkdir -p "$out"
echo "== C++ ($build/bench/benchShellModel) =="
"$build/bench/benchShellModel" "$out"
echo
echo "== side by side with numpy ($(/usr/bin/python3 -c 'import numpy; print("numpy", numpy.__version__)')) =="
/usr/bin/python3 "$root/bench/numpyReference.py" "$out"
echo
echo "== generalised forces (face mapping) =="
"$build/bench/benchGeneralisedForces" || true
echo
echo "results: $out"
