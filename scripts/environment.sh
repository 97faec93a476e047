# snapfoam: environment shared by ./Allwmake, ./Allrun, ./Alltest and .ci/run.
# SPDX-License-Identifier: GPL-3.0-or-later
#
# Source it (". scripts/environment.sh"); it only sets variables.

# The repository root, whatever the caller's working directory.
SNAPFOAM_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export SNAPFOAM_ROOT

# Debian's OpenFOAM v1912. The flags in cmake/FindOpenFOAM.cmake (OPENFOAM=1912, label
# size, precision) are those of this exact package build, so the version is pinned.
SNAPFOAM_OPENFOAM_PACKAGE=openfoam
SNAPFOAM_OPENFOAM_UPSTREAM_VERSION=1912.200626
# Headers are not packaged: the matching Debian source is unpacked here (git-ignored).
SNAPFOAM_DEPS_DIR="$SNAPFOAM_ROOT/.deps"
SNAPFOAM_OPENFOAM_SOURCE_DIR="$SNAPFOAM_DEPS_DIR/openfoam-$SNAPFOAM_OPENFOAM_UPSTREAM_VERSION"
SNAPFOAM_BUILD_DIR="${SNAPFOAM_BUILD_DIR:-$SNAPFOAM_ROOT/build}"
export SNAPFOAM_BUILD_DIR

# Debian packages a build and a run need (a fresh machine has none of them).
SNAPFOAM_DEBIAN_PACKAGES=(
    openfoam libeigen3-dev libnlopt-cxx-dev libcgal-dev libgtest-dev libgmock-dev
    cmake ninja-build g++ python3-matplotlib python3-numpy dpkg-dev
    nlohmann-json3-dev
)

# Debian's OpenFOAM needs only this to find its etc/ files (controlDict defaults etc.);
# its etc/bashrc cannot be sourced usefully (no bin/ tools are packaged).
export WM_PROJECT_DIR=/usr/share/openfoam

# Every OpenFOAM binary links Open MPI, even serial ones, and Open MPI refuses to start
# as root unless told twice. CI and the sessions run as root.
if [ "$(id -u)" -eq 0 ]; then
    export OMPI_ALLOW_RUN_AS_ROOT=1
    export OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
fi

# Both cores of the machine, unless the caller says otherwise.
SNAPFOAM_JOBS="${SNAPFOAM_JOBS:-$(nproc 2>/dev/null || echo 2)}"
export SNAPFOAM_JOBS

# Debian's python3 has the matplotlib/numpy Allwmake installs; a python3 earlier on PATH
# (pyenv, venv) may not. Plot scripts run with this interpreter.
SNAPFOAM_PYTHON="${SNAPFOAM_PYTHON:-/usr/bin/python3}"
export SNAPFOAM_PYTHON
