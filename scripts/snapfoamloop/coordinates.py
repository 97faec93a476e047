# SPDX-License-Identifier: GPL-3.0-or-later
"""The names of the shell's coordinates, in the order of the C++ model
(snapfoam::shell::Kinematics::withRoot): the terms of constant/shellProperties
kinematics {}, then the root's coordinates the switches add: phi (support
{ rotationalStiffness }), qc (clamp { rootDisplacementStiffness }), qs (clamp
{ rootSlopeStiffness }). Every script that reads or writes q uses this, so a
case with a compliant support or an imperfect clamp has N + 1..3 columns."""
import os

from . import foamdict

ROOT_COORDINATES = (("support", "rotationalStiffness", "phi"),
                    ("clamp", "rootDisplacementStiffness", "qc"),
                    ("clamp", "rootSlopeStiffness", "qs"))


def coordinate_names(case):
    """[name, ...] of CASE/constant/shellProperties; DictError names what is wrong."""
    path = os.path.join(case, "constant", "shellProperties")
    d = foamdict.Entries(foamdict.read(path), path)
    names = list(d.sub("kinematics"))
    if not names:
        raise foamdict.DictError(f"{path}: sub-dictionary 'kinematics' is empty")
    for block, key, name in ROOT_COORDINATES:
        if d.has(block) and key in d.sub(block):
            names.append(name)
    return names
