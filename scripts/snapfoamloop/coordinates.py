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


def tip_rotation(case, q):
    """The centreline's rotation at the tip, w_x(Lx, 0) (rad, shallow) of state q,
    every term included (the support's phi x turns it by phi; the clamp's qc and
    qs terms, y^2/2 and x y^2/2, have no slope on the centreline): how curled a
    state is."""
    from . import kinematics
    names = coordinate_names(case)
    terms, Lx, Ly = kinematics.read(os.path.join(case, "constant", "shellProperties"), names)
    return float(kinematics.w_derivative(terms, q, 1, 0, Lx, 0.0, Lx, Ly))
