#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""bench/wallTreatment.py's reading and statistics of y+ on the shell, on a
fabricated ascii case of three shell faces whose areas and values are known
here: a 1 x 1 square (y+ 5) and a 2 x 1 rectangle (y+ 50) on `shell`, a
triangle of area 0.5 (y+ 500, 'value uniform') on `shell_slave`, and an
`inlet` face in between that must not be read. The area-weighted mean
(101.43) is not the face average (185), the bands' area fractions are
1/3.5, 0, 2/3.5, 0.5/3.5; the friction y+ follows from |tau_w| and k. The
faces file is read both as a faceList and as a faceCompactList; a binary
file and a missing patch are refused by name. Usage: wallTreatmentTest.py --work DIR"""
import argparse
import math
import os
import shutil
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "bench"))
import wallTreatment as wt  # noqa: E402

HEADER = "FoamFile\n{{\n    version 2.0;\n    format {fmt};\n    class {cls};\n    object {obj};\n}}\n"
POINTS = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0),          # square, z = 0
          (0, 0, 1), (2, 0, 1), (2, 0, 2), (0, 0, 2),          # 2 x 1 rectangle in y = 0
          (5, 5, 5), (6, 5, 5), (5, 6, 5)]                     # triangle, area 0.5
FACES = [[8, 9, 10], [0, 1, 2, 3], [4, 5, 6, 7], [10, 9, 8]]   # inlet, shell x2, shell_slave
NU = 1.5e-5
K_UNIT = 1.0 / math.sqrt(wt.CMU)   # C_mu^1/4 sqrt(k) = 1: the wall distance is y+ nu


def write(path, cls, obj, body, fmt="ascii"):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as f:
        f.write(HEADER.format(fmt=fmt, cls=cls, obj=obj) + "// a comment (a b c)\n" + body)


def field(cls, obj, shell, slave):
    return (f"dimensions [0 0 0 0 0 0 0];\ninternalField uniform 0;\nboundaryField\n{{\n"
            f"    inlet {{ type calculated; value uniform 0; }}\n"
            f"    shell\n    {{\n        type calculated;\n        value {shell};\n    }}\n"
            f"    shell_slave {{ type calculated; value {slave}; }}\n}}\n")


def make_case(root, compact):
    shutil.rmtree(root, ignore_errors=True)
    mesh = os.path.join(root, "constant", "polyMesh")
    write(os.path.join(mesh, "points"), "vectorField", "points",
          f"{len(POINTS)}\n(\n" + "".join(f"({x} {y} {z})\n" for x, y, z in POINTS) + ")\n")
    if compact:
        offsets, labels = [0], []
        for f in FACES:
            labels += f
            offsets.append(len(labels))
        write(os.path.join(mesh, "faces"), "faceCompactList", "faces",
              f"{len(offsets)}\n(\n" + "\n".join(map(str, offsets)) + "\n)\n\n"
              f"{len(labels)}\n(\n" + "\n".join(map(str, labels)) + "\n)\n")
    else:
        write(os.path.join(mesh, "faces"), "faceList", "faces",
              f"{len(FACES)}\n(\n" + "".join(f"{len(f)}({' '.join(map(str, f))})\n" for f in FACES) + ")\n")
    write(os.path.join(mesh, "boundary"), "polyBoundaryMesh", "boundary",
          "3\n(\n    inlet { type patch; nFaces 1; startFace 0; }\n"
          "    shell { type wall; inGroups 1(wall); nFaces 2; startFace 1; }\n"
          "    shell_slave { type wall; nFaces 1; startFace 3; }\n)\n")
    write(os.path.join(root, "constant", "transportProperties"), "dictionary", "transportProperties",
          f"transportModel Newtonian;\nnu [0 2 -1 0 0 0 0] {NU};\n")
    t = os.path.join(root, "123")
    write(os.path.join(t, "yPlus"), "volScalarField", "yPlus",
          field("volScalarField", "yPlus", "nonuniform List<scalar> 2(5 50)", "uniform 500"))
    write(os.path.join(t, "k"), "volScalarField", "k",
          field("volScalarField", "k", f"nonuniform List<scalar> 2{{{K_UNIT!r}}}", f"uniform {K_UNIT!r}"))
    write(os.path.join(t, "wallShearStress"), "volVectorField", "wallShearStress",
          field("volVectorField", "wallShearStress",
                "nonuniform List<vector>\n2\n(\n(0 3 4)\n(0 0 -1)\n)\n", "uniform (4 0 0)"))
    return root, t


def close(a, b, rel=1e-6):
    return abs(a - b) <= rel * max(abs(b), 1e-300)


def check(rows):
    errors = []
    if [r["patch"] for r in rows] != ["shell", "shell", "shell_slave"]:
        errors.append(f"faces read: {[r['patch'] for r in rows]}")
        return errors
    for r, area in zip(rows, (1.0, 2.0, 0.5)):
        if not close(r["area"], area):
            errors.append(f"{r['patch']} face {r['face']}: area {r['area']} against {area}")
    s = wt.statistics(rows)
    expect = {"area_m2": 3.5, "min": 5.0, "max": 500.0, "mean": (5 + 100 + 250) / 3.5,
              "frac_below11": 1 / 3.5, "frac_11to30": 0.0, "frac_30to300": 2 / 3.5, "frac_above300": 0.5 / 3.5,
              "frac_belowYPlusLam": 1 / 3.5}
    for key, v in expect.items():
        if not close(s[key], v):
            errors.append(f"{key}: {s[key]} against {v}")
    # friction y+ = y+ sqrt(|tau|) (C_mu^1/4 sqrt(k) = 1): 5 sqrt(5), 50, 500 sqrt(4)
    for r, v in zip(rows, (5 * math.sqrt(5), 50.0, 1000.0)):
        if not close(r["yPlusTau"], v):
            errors.append(f"{r['patch']} face {r['face']}: friction y+ {r['yPlusTau']} against {v}")
    if not close(wt.YPLUS_LAM, 11.5301, 1e-4):
        errors.append(f"yPlusLam {wt.YPLUS_LAM} against 11.5301 (kappa 0.41, E 9.8)")
    h = wt.histogram(rows)["areaFraction"]
    if not close(sum(h), 1.0):
        errors.append(f"histogram sums to {sum(h)}")
    return errors


def refused(fn, words):
    try:
        fn()
    except wt.FoamReadError as e:
        return all(w in str(e) for w in words)
    return False


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--work", required=True)
    a = ap.parse_args()
    errors = []
    for compact in (False, True):
        root, t = make_case(os.path.join(os.path.abspath(a.work), "compact" if compact else "faceList"), compact)
        rows = wt.shell_faces(root, t)
        errors += [("faceCompactList: " if compact else "faceList: ") + e for e in check(rows)]
        path = os.path.join(root, "shellFaces.csv")
        wt.write_faces(path, rows)
        errors += ["read back from shellFaces.csv: " + e for e in check(wt.read_faces_csv(path))]
    # refusals: a binary mesh file, a patch that is not there
    write(os.path.join(root, "constant", "polyMesh", "points"), "vectorField", "points", "11\n(...)\n", fmt="binary")
    if not refused(lambda: wt.shell_faces(root, t), ("points", "binary")):
        errors.append("a binary points file was not refused by name")
    root, t = make_case(os.path.join(os.path.abspath(a.work), "noSlave"), False)
    if not refused(lambda: wt.shell_faces(root, t, ("shell", "shell_master")), ("shell_master",)):
        errors.append("a missing patch was not refused by name")
    if errors:
        print("wallTreatmentTest: FAILED:\n  " + "\n  ".join(errors))
        return 1
    print("wallTreatmentTest: passed (areas, area-weighted mean, bands, friction y+, both face formats, refusals)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
