#!/bin/bash
# SPDX-License-Identifier: GPL-3.0-or-later
# The sanitizer check of the reduced-shell library (docs/sanitizers.md):
# configures build-sanitize/ without OpenFOAM, with AddressSanitizer +
# UndefinedBehaviorSanitizer (any finding aborts) and warnings as errors,
# builds the shell library, its tests and its benchmarks, runs every shell
# test and one benchmark pass. Exit status 0 means clean.
# Usage: scripts/sanitizerCheck.sh [BUILD_DIR]   (default build-sanitize/)
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-$root/build-sanitize}"

cmake -S "$root" -B "$build" -G Ninja \
    -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DSNAPFOAM_WITH_OPENFOAM=OFF -DSNAPFOAM_SANITIZE=ON -DSNAPFOAM_WERROR=ON
cmake --build "$build" --target shellTests benchShellModel benchGeneralisedForces

# Any report is fatal (-fno-sanitize-recover=all at compile time; these make
# the runtime say where, and check leaks at exit too).
export ASAN_OPTIONS="abort_on_error=1:detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
"$build/tests/shellTests"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
# The growth table up to Legendre degree 8 (N = 16): degree 12 takes minutes under ASan.
SNAPFOAM_BENCH_MAX_DEGREE=8 "$build/bench/benchShellModel" "$out" > "$out/benchShellModel.log"
"$build/bench/benchGeneralisedForces" > "$out/benchGeneralisedForces.log"
echo "sanitizerCheck: shell tests and benchmarks clean under ASan + UBSan ($build)"
