#!/bin/bash
# snapfoam test: the unloaded shell (shellSurface -unloaded; mirrorY yes in
# constant/shellProperties surface {} writes the half y >= 0) meshed as a baffle by
# blockMesh + snappyHexMesh in a small box; checkMesh must report "Mesh OK" and both baffle
# patches (shell, shell_slave) must exist in constant/polyMesh/boundary, be walls and have
# faces.
# SPDX-License-Identifier: GPL-3.0-or-later
#
#   run.sh <shellSurface executable> <source case> <work directory>
set -euo pipefail
shellSurface="$1"
source_case="$2"
work="$3"

fail() { echo "snappyShell: FAILED: $*" >&2; exit 1; }

rm -rf "$work"
mkdir -p "$(dirname "$work")"
cp -r "$source_case" "$work"
cd "$work"
export PWD="$work"   # OpenFOAM warns when PWD differs from the working directory

# run <name> <command...>: output to log.<name>
run() {
    local name="$1" log="log.$1"
    shift
    echo "snappyShell: $*"
    if ! "$@" > "$log" 2>&1; then
        tail -30 "$log" >&2
        fail "$name ended with an error (see $work/$log)"
    fi
    if grep -q "FOAM FATAL" "$log"; then
        tail -30 "$log" >&2
        fail "$name reported a fatal error"
    fi
}

run shellSurface "$shellSurface" -unloaded
[ -s constant/triSurface/shell.stl ] || fail "no constant/triSurface/shell.stl"
[ -s constant/triSurface/shell.vtp ] || fail "no constant/triSurface/shell.vtp"
grep -q "^solid shell" constant/triSurface/shell.stl || fail "the STL solid is not named shell"
run blockMesh blockMesh
run snappyHexMesh snappyHexMesh -overwrite
run checkMesh checkMesh
grep -q "^Mesh OK" log.checkMesh || { grep -i "fail\|\*\*\*" log.checkMesh >&2 || true; \
    fail "checkMesh does not report 'Mesh OK'"; }

cells=$(awk '/^ *cells:/{print $2; exit}' log.checkMesh)
echo "snappyShell: cells: $cells"
[ -n "$cells" ] && [ "$cells" -gt 1000 ] || fail "too few cells ($cells)"

# Patch name -> type, nFaces, from the boundary file
boundary=constant/polyMesh/boundary
[ -f "$boundary" ] || fail "no $boundary"
for patch in shell shell_slave; do
    read -r type n < <(awk -v p="$patch" '
        $1 == p { inside = 1; next }
        inside && $1 == "type" { gsub(";", "", $2); type = $2 }
        inside && $1 == "nFaces" { gsub(";", "", $2); n = $2 }
        inside && $1 == "}" { print type, n; exit }' "$boundary") || true
    [ -n "${n:-}" ] || fail "patch '$patch' not in $boundary"
    echo "snappyShell: patch $patch: type $type, $n faces"
    [ "$type" = wall ] || fail "patch '$patch' is of type '$type', not wall"
    [ "$n" -gt 0 ] || fail "patch '$patch' has no faces"
    eval "faces_$patch=$n"
done
# Two sides of one sheet: the same number of faces
[ "$faces_shell" -eq "$faces_shell_slave" ] \
    || fail "shell ($faces_shell) and shell_slave ($faces_shell_slave) differ"
echo "snappyShell: OK"
