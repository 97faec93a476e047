#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""apps/shellScaleFields on a block mesh of tests/foamCoupling/loopCase, and
the driver's use of it (scripts/snapfoamloop/foamrun.py FlowSolver._scale_start).

The expected factors are those of dimensional analysis at a fixed length,
written here, not read from the tool: a velocity ratio r = 15/10 multiplies
U by r, kinematic p and k by r^2, epsilon by r^3, nut by r, and leaves a
length (cellDisplacement) alone; the inlet's uniformFixedValue entry, the
case's own, is left as it was. A nonuniform U checks cell by cell. A field
with a temperature dimension, a velocity of 0, 'nan' and a missing -to are
refused with the name of what is wrong. The driver scales a start mapped
from another velocity, and neither one from the same velocity nor one with
the scaling switched off.
Usage: scaleFieldsTest.py --work DIR --apps DIR --lib DIR"""
import argparse
import os
import re
import shutil
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(HERE, "..", "..", "scripts"))
from velocityLoopTest import tool_environment  # noqa: E402
from snapfoamloop import foamrun  # noqa: E402

CELLS_HEADER = "FoamFile {{ version 2.0; format ascii; class {cls}; location \"0\"; object {name}; }}\n"


def fail(msg):
    print(f"scaleFieldsTest: FAILED: {msg}")
    sys.exit(1)


def run(args, case, env, ok=True):
    p = subprocess.run(args, cwd=case, env=dict(env, PWD=case), capture_output=True, text=True)
    if ok and p.returncode != 0:
        fail(f"{' '.join(args)} exited {p.returncode}:\n{p.stdout[-2000:]}{p.stderr[-2000:]}")
    return p


def write_field(case, name, cls, dims, internal, inlet="type zeroGradient;"):
    with open(os.path.join(case, "0", name), "w") as f:
        f.write(CELLS_HEADER.format(cls=cls, name=name))
        f.write(f"dimensions {dims};\ninternalField {internal};\n")
        f.write("boundaryField\n{\n")
        f.write(f"    inlet {{ {inlet} }}\n")
        f.write("    outlet { type zeroGradient; }\n    symmetryPlane { type symmetryPlane; }\n")
        f.write("    sides { type zeroGradient; }\n    \"shell.*\" { type zeroGradient; }\n}\n")


def internal(case, name):
    """The internal values of a field written in ascii: a list of floats or of tuples."""
    text = open(os.path.join(case, "0", name)).read()
    m = re.search(r"internalField\s+uniform\s+([^;]+);", text)
    if m:
        return [parse(m.group(1))]
    m = re.search(r"internalField\s+nonuniform\s+List<\w+>\s*\d+\s*\((.*?)\)\s*;", text, re.S)
    if not m:
        fail(f"cannot read the internal field of {name}:\n{text[:600]}")
    body = m.group(1)
    if "(" in body:
        return [parse(t) for t in re.findall(r"\([^()]*\)", body)]
    return [float(t) for t in body.split()]


def parse(token):
    token = token.strip()
    if token.startswith("("):
        return tuple(float(t) for t in token.strip("()").split())
    return float(token)


def close(a, b, what):
    fa = a if isinstance(a, tuple) else (a,)
    fb = b if isinstance(b, tuple) else (b,)
    if len(fa) != len(fb) or any(abs(x - y) > 1e-9 * max(1.0, abs(y)) for x, y in zip(fa, fb)):
        fail(f"{what}: {a}, expected {b}")


def make_case(root, env):
    case = os.path.join(root, "scaleFields")
    shutil.rmtree(case, ignore_errors=True)
    for d in ("system", "constant", "0.orig"):
        shutil.copytree(os.path.join(HERE, "loopCase", d), os.path.join(case, d))
    control = os.path.join(case, "system", "controlDict")
    text = open(control).read()
    open(control, "w").write(re.sub(r"^writeFormat\s+\w+;", "writeFormat     ascii;", text, flags=re.M))
    run(["blockMesh"], case, env)
    return case


def write_start(case, n_cells):
    shutil.rmtree(os.path.join(case, "0"), ignore_errors=True)
    os.makedirs(os.path.join(case, "0"))
    U = " ".join(f"({i + 1} 0 {0.5 * i})" for i in range(n_cells))
    write_field(case, "U", "volVectorField", "[0 1 -1 0 0 0 0]", f"nonuniform List<vector> {n_cells} ({U})",
                inlet="type uniformFixedValue; uniformValue constant (15 0 0); value uniform (15 0 0);")
    write_field(case, "p", "volScalarField", "[0 2 -2 0 0 0 0]", "uniform 3")
    write_field(case, "k", "volScalarField", "[0 2 -2 0 0 0 0]", "uniform 1.5")
    write_field(case, "epsilon", "volScalarField", "[0 2 -3 0 0 0 0]", "uniform 2")
    write_field(case, "nut", "volScalarField", "[0 2 -1 0 0 0 0]", "uniform 0.1")
    write_field(case, "cellDisplacement", "volVectorField", "[0 1 0 0 0 0 0]", "uniform (0.01 0 0.02)")


def cells(case, env):
    out = run(["checkMesh", "-constant"], case, env).stdout
    m = re.search(r"^\s*cells:\s+(\d+)", out, re.M)
    if not m:
        fail("checkMesh printed no cell count")
    return int(m.group(1))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--work", required=True)
    ap.add_argument("--apps", required=True)
    ap.add_argument("--lib", required=True)
    a = ap.parse_args()
    env = tool_environment(a.lib)
    tool = os.path.join(os.path.abspath(a.apps), "shellScaleFields")
    os.makedirs(a.work, exist_ok=True)
    case = make_case(os.path.abspath(a.work), env)
    n = cells(case, env)

    # 1. the factors of dimensional analysis, r = 1.5
    write_start(case, n)
    run([tool, "-from", "10", "-to", "15"], case, env)
    r = 1.5
    U = internal(case, "U")
    if len(U) != n:
        fail(f"U has {len(U)} values after scaling, the mesh {n} cells")
    for i, u in enumerate(U):
        close(u, ((i + 1) * r, 0.0, 0.5 * i * r), f"U of cell {i}")
    for name, base, power in (("p", 3, 2), ("k", 1.5, 2), ("epsilon", 2, 3), ("nut", 0.1, 1)):
        close(internal(case, name)[0], base * r ** power, name)
    close(internal(case, "cellDisplacement")[0], (0.01, 0.0, 0.02), "cellDisplacement (a length)")
    if not re.search(r"uniformValue\s+constant\s+\(15 0 0\);\s*value\s+uniform\s+\(15 0 0\);",
                     open(os.path.join(case, "0", "U")).read()):
        fail("the inlet's uniformFixedValue entry was changed: it is the case's, for the new velocity")
    print(f"scaleFieldsTest: {n} cells, factors r, r^2, r^3 and 1 as dimensional analysis gives")

    # 2. refusals, each naming the problem
    write_field(case, "T", "volScalarField", "[0 0 0 1 0 0 0]", "uniform 300")
    p = run([tool, "-from", "10", "-to", "15"], case, env, ok=False)
    if p.returncode == 0 or "field T" not in p.stdout + p.stderr:
        fail(f"a temperature field was not refused by name (exit {p.returncode}):\n{p.stdout[-800:]}")
    os.remove(os.path.join(case, "0", "T"))
    for args, needle in ((["-from", "0", "-to", "15"], "must both be > 0"),
                         (["-from", "nan", "-to", "15"], "from"),
                         (["-from", "10"], "-to")):
        p = run([tool] + args, case, env, ok=False)
        if p.returncode == 0 or needle not in p.stdout + p.stderr:
            fail(f"shellScaleFields {' '.join(args)}: exit {p.returncode}, no '{needle}' in:\n{p.stdout[-800:]}")
    print("scaleFieldsTest: a temperature field, a zero velocity, nan and a missing -to refused by name")

    # 3. the driver: a start from another velocity is scaled, from the same one not
    previous = os.path.join(os.path.abspath(a.work), "scaleFieldsPrevious")
    shutil.rmtree(previous, ignore_errors=True)
    shutil.copytree(os.path.join(case, "system"), os.path.join(previous, "system"))
    solver = foamrun.FlowSolver(case, os.path.abspath(a.apps), 1, "coarse", log=lambda m: None)
    solver.conditions.write(previous, 10.0)
    solver.conditions.write(case, 10.0)
    write_start(case, n)
    if solver._scale_start(case, previous) is not None or internal(case, "p")[0] != 3:
        fail("a start from the same velocity was scaled")
    solver.conditions.write(case, 20.0)
    solver.scale_start = False
    if solver._scale_start(case, previous) is not None or internal(case, "p")[0] != 3:
        fail("the start was scaled with the scaling switched off")
    solver.scale_start = True
    note = solver._scale_start(case, previous)
    if not note or "10 to 20" not in note:
        fail(f"the driver's note for a scaled start: {note!r}")
    close(internal(case, "p")[0], 3 * 4.0, "p scaled by the driver from 10 to 20 m/s")
    print(f"scaleFieldsTest: driver: '{note}'; the same velocity and scaling off left alone")
    print("scaleFieldsTest: passed")


if __name__ == "__main__":
    main()
