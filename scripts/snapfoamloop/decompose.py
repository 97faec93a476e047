# SPDX-License-Identifier: GPL-3.0-or-later
"""system/decomposeParDict for N processes, written whole (not edited).

Debian's OpenFOAM v1912 packages scotch, metis and kahip as dummy stubs
(only `simple` and `hierarchical` work there), so the decomposition is `hierarchical` with n = (N 1 1): N slabs along x, the
direction of the flow and the longest side of both cases' domains.

Usage (cases/aileron/Allrun.flow and the ctest use it):
    python3 scripts/snapfoamloop/decompose.py CASE/system/decomposeParDict N
"""
import os
import sys

TEMPLATE = """\
/*--------------------------------*- C++ -*----------------------------------*\\
  snapfoam: written by scripts/snapfoamloop/decompose.py for {np} process{es}
\\*---------------------------------------------------------------------------*/
FoamFile
{{
    version     2.0;
    format      ascii;
    class       dictionary;
    location    "system";
    object      decomposeParDict;
}}
// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

// scotch/metis/kahip are dummy stubs in Debian's package: hierarchical only.
numberOfSubdomains {np};
method          hierarchical;
coeffs
{{
    n           ({np} 1 1);
    order       xyz;
}}

// ************************************************************************* //
"""


def text(np_):
    if isinstance(np_, bool) or not isinstance(np_, int) or np_ < 1:
        raise ValueError(f"number of processes {np_!r} must be an integer >= 1")
    return TEMPLATE.format(np=np_, es="" if np_ == 1 else "es")


def write(path, np_):
    content = text(np_)
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        f.write(content)
    os.replace(tmp, path)


def main(argv):
    if len(argv) != 3:
        sys.exit("usage: decompose.py PATH/decomposeParDict N")
    try:
        n = int(argv[2])
        write(argv[1], n)
    except ValueError:
        sys.exit(f"decompose.py: number of processes '{argv[2]}' must be an integer >= 1")
    except OSError as e:
        sys.exit(f"decompose.py: cannot write {argv[1]}: {e.strerror}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
