#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""The moving-mesh coupled solver (apps/shellSimpleFoam and the movingMesh
scheme of the velocity loop, scripts/snapfoamloop/movingmesh.py) on
tests/foamCoupling/snapCase (14k cells, laminar; a soft shell whose tip
moves by several millimetres between 0 and 0.5 m/s), with the coupling
tolerance tightened to TOLERANCE so that several updates and motions happen.

Usage: movingMeshTest.py <check> --work DIR --apps BUILD/apps --lib BUILD/src/foamCoupling

Checks:
  agree     at 0.5 m/s from the unloaded state, the coupled state of the moving
            mesh equals the fixed point's (a fresh mesh per shape) within
            the fixed point's own tolerance and noise: scaled states within
            2 x the coupling tolerance (each is within it of the equilibrium
            under its own forces), drag within DRAG_AGREEMENT; the mesh moved (at least one
            accepted motion) and the moved mesh of the last solve passes the
            checkMesh utility ("Mesh OK")
  parallel  the same coupled solve with -np 2 (decomposePar, mpirun,
            reconstructPar) ends in the state of the serial one within the
            coupling tolerance, drag within PARALLEL_AGREEMENT, and its moved
            mesh passes checkMesh
  remesh    a start state far from the mesh's shape: the solver ends with
            "remesh" (exit status 0, not a crash), names that state, leaves
            the mesh as it was (checkMesh OK, points unchanged); the driver
            then meshes that state afresh, maps the fields and converges
  inputs    bad settings (an unknown accelerator, a zero interval, a missing
            entry, a mesh without a displacement motion solver, a sheet whose
            pointDisplacement is not fixedValue): an error naming each
  quality   the mesh-quality rule: a fresh snappyHexMesh mesh meets its own
            meshQualityControls (no face beyond them) and passes checkMesh; a
            motion that keeps every cell valid and the non-orthogonality below
            maxNonOrtho (what was accepted before the rule) but takes a face
            beyond another of those limits is rejected: the solver ends
            "remesh" at that state, the mesh as it was
  capped    the loop driver with maxCouplings 1 and a tolerance no solve
            reaches: every velocity is recorded not converged (loop.csv and
            loop.json: converged 0/false, the solver's end, the residual of
            its update and the spread of drag and forces over it) and the
            loop goes on to its end (exit status 0)
            (the solver's record also carries its divergence factor, which
            must be the fixed point's coupling.DIVERGENCE_FACTOR: one rule)
  manyCoordinates  six Legendre coordinates (x^2 P_n(2x/Lx-1) P_m(2y/Ly),
            n + m <= 3, m even): the coupled solve at 0.5 m/s converges with
            the forces settled by the scaled test (ForceSettling), which
            shellForces now applies itself: its window variation at the last
            update, recomputed here from shellForces.dat's last `window` lines
            and the coordinate scale of its result.json, is max(drag
            (max-min)/|mean|, scaled force diameter / scaled mean norm), below
            the tolerance, and the solver's own ForceSettling over the same
            window gives the same force part (one test for both); premise:
            the per-force test shellForces had before, recomputed on the same
            lines, is still above the tolerance there (a small force varying
            by much of itself; with that test the solve waited for it,
            measured: 7 updates instead of 5)
  diverged  the driver's reaction to a diverging coupled solve, on stand-in
            solver runs (no OpenFOAM; the solver's own end "diverged" is
            tested on an expansive coupling in tests/shell/CouplingStop-
            RulesTest.cpp): an end "diverged", and residuals that grow past
            the rule across remeshes (each run below it on its own), are a
            CouplingError naming the velocity and the residuals, which the
            loop stops on; residuals below the rule, or growing after a snap,
            are not. Then the loop driver over 0.5 and 1 m/s with a stand-in
            solver that runs the real one and, at 1 m/s only, rewrites its
            record to a diverged end (growing residuals): the loop stops
            (exit status 1) naming 1 m/s and the residuals, and keeps the
            0.5 m/s step in progress.json and loop.csv
"""
import argparse
import csv
import json
import math
import os
import re
import shutil
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(HERE, "..", "..", "scripts"))
from velocityLoopTest import tool_environment  # noqa: E402

import velocityLoop  # noqa: E402
from snapfoamloop import coordinates, coupling, foamrun, movingmesh  # noqa: E402
from snapfoamloop.config import LoopConfig  # noqa: E402

TEMPLATE = os.path.join(HERE, "snapCase")
U_TEST = 0.5
TOLERANCE = 0.01            # scaled |G(q) - q| (the case's own: 0.05)
DRAG_AGREEMENT = 0.01       # relative (measured: 0.06%; fresh meshes of nearby shapes differ by ~0.1% here)
PARALLEL_AGREEMENT = 0.01   # relative: the same meshes, another decomposition of the linear solves


class Failure(Exception):
    pass


def check(condition, message):
    if not condition:
        raise Failure(message)


def scaled(a, b, scale):
    return math.sqrt(sum(((x - y) / s) ** 2 for x, y, s in zip(a, b, scale)))


class Setup:
    def __init__(self, args, name, np_=1, scheme="movingMesh", kinematics=None):
        self.case = os.path.join(os.path.abspath(args.work), name)
        if os.path.isdir(self.case):
            shutil.rmtree(self.case)
        shutil.copytree(TEMPLATE, self.case)
        if kinematics:
            path = os.path.join(self.case, "constant", "shellProperties")
            with open(path) as f:
                text = f.read()
            new, n = re.subn(r"^kinematics\s*\{.*?^\}", kinematics, text, flags=re.M | re.S)
            check(n == 1, f"{path}: no kinematics block")
            with open(path, "w") as f:
                f.write(new)
        path = os.path.join(self.case, "system", "velocityLoop")
        with open(path) as f:
            text = f.read()
        new, n = re.subn(r"^fixedPointTolerance\s+[^;]*;", f"fixedPointTolerance {TOLERANCE};", text, flags=re.M)
        check(n == 1, f"{path}: no fixedPointTolerance entry")
        with open(path, "w") as f:
            f.write(new)
        os.environ.update(tool_environment(args.lib))
        self.apps = os.path.abspath(args.apps)
        self.cfg = LoopConfig(self.case)
        self.cfg.scheme, self.cfg.np = scheme, np_
        self.work = os.path.join(self.case, "loopWork")
        os.makedirs(self.work)
        self.ctx = velocityLoop.Context(self.case, self.work, self.apps, self.cfg, print)
        self.scheme = coupling.SCHEMES[scheme](self.ctx, self.cfg)
        n = len(coordinates.coordinate_names(self.case))
        self.q0 = self.ctx.shell([0.0] * n, [0.0] * n)["q"]

    def advance(self, U, q):
        return self.scheme.advance(U, q, "step")


def check_mesh(folder):
    """The checkMesh utility on the latest time of a solve folder."""
    p = subprocess.run(["checkMesh", "-latestTime"], cwd=folder, stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT, text=True, env=dict(os.environ, PWD=folder))
    check(p.returncode == 0 and "Mesh OK" in p.stdout,
          f"checkMesh -latestTime in {folder} does not say 'Mesh OK':\n" + p.stdout[-2000:])


def snappy_limit(case, key):
    """A meshQualityControls entry of the case's snappyHexMeshDict (with the
    meshQualityDict it includes), from foamDictionary -expand."""
    p = subprocess.run(["foamDictionary", "-expand", os.path.join(case, "system", "snappyHexMeshDict")],
                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    block = re.search(r"\nmeshQualityControls\s*\{(.*?)\n\}", p.stdout, re.S)
    m = block and re.search(rf"\n\s*{key}\s+([-+0-9.eE]+)\s*;", block.group(1))
    check(p.returncode == 0 and m, f"foamDictionary: no meshQualityControls {key}:\n{p.stdout[-800:]}")
    return float(m.group(1))


def accepted_motions(result_runs):
    return [m for r in result_runs for m in r["record"].get("motions", []) if m.get("ok")]


def do_agree(args):
    fp = Setup(args, "agree.fixedPoint", scheme="fixedPoint")
    a = fp.advance(U_TEST, fp.q0)
    check(a.converged, f"the fixed point did not converge at {U_TEST} m/s ({a.end}, residual {a.residual})")
    mm = Setup(args, "agree.movingMesh")
    result = mm.ctx.coupled_flow(mm.q0, U_TEST, "step")
    check(result.converged, f"the moving mesh did not converge at {U_TEST} m/s ({result.end}, "
                            f"residual {result.residual})")
    scale = mm.ctx.scale
    tol = mm.cfg.tolerance
    d = scaled(result.q, a.q, scale)
    print(f"agree: fixed point q {a.q} drag {a.flow.drag:.6g} N ({len(a.solves)} solves); moving mesh q "
          f"{result.q} drag {result.flow.drag:.6g} N ({len(result.runs)} solves, {len(result.updates)} updates); "
          f"scaled distance {d:.3g} (bound {2 * tol:.3g}), drag difference "
          f"{(result.flow.drag - a.flow.drag) / a.flow.drag:+.3%}")
    # Each state is within the tolerance of the equilibrium under its own forces
    check(d <= 2 * tol, f"the states differ by {d:.3g} scaled (bound 2 x tolerance {tol})")
    check(abs(result.flow.drag - a.flow.drag) <= DRAG_AGREEMENT * abs(a.flow.drag),
          f"drag {result.flow.drag} N (moving mesh) against {a.flow.drag} N (fixed point): more than "
          f"{DRAG_AGREEMENT:.0%} apart")
    moved = accepted_motions(result.runs)
    check(moved and max(m["maxDisplacement"] for m in moved) > 0,
          "no accepted motion of the mesh: the check would not test the moving mesh")
    check_mesh(result.runs[-1]["folder"])


def do_parallel(args):
    serial = Setup(args, "parallel.np1")
    r1 = serial.ctx.coupled_flow(serial.q0, U_TEST, "step")
    par = Setup(args, "parallel.np2", np_=2)
    r2 = par.ctx.coupled_flow(par.q0, U_TEST, "step")
    check(r1.converged and r2.converged, f"not converged: serial {r1.end}, np 2 {r2.end}")
    check(r2.record.get("processors") == 2, f"the np 2 solve ran on {r2.record.get('processors')} processors")
    d = scaled(r1.q, r2.q, serial.ctx.scale)
    print(f"parallel: serial q {r1.q} drag {r1.flow.drag:.6g} N; np 2 q {r2.q} drag {r2.flow.drag:.6g} N; "
          f"scaled distance {d:.3g}")
    check(d <= serial.cfg.tolerance, f"serial and np 2 states differ by {d:.3g} scaled "
                                     f"(tolerance {serial.cfg.tolerance})")
    check(abs(r1.flow.drag - r2.flow.drag) <= PARALLEL_AGREEMENT * abs(r1.flow.drag),
          f"drag: serial {r1.flow.drag} N, np 2 {r2.flow.drag} N")
    check(accepted_motions(r2.runs), "the np 2 solve never moved its mesh")
    check_mesh(r2.runs[-1]["folder"])


def mesh_for(s, folder, q_mesh, q_start):
    """A solve folder with a fresh mesh of q_mesh and the start state q_start."""
    s.ctx.moving._prepare(folder, q_mesh, U_TEST, False)
    s.ctx.moving._mesh(folder)
    movingmesh.write_mesh_state(folder, q_mesh)
    foamrun.write_state(folder, q_start)


def run_solver(s, folder, what=""):
    """shellSimpleFoam in folder, which must exit 0; its coupling record."""
    p = subprocess.run([os.path.join(s.apps, "shellSimpleFoam")], cwd=folder, stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT, text=True, env=dict(os.environ, PWD=folder))
    check(p.returncode == 0, f"shellSimpleFoam exit status {p.returncode}{what}:\n" + p.stdout[-3000:])
    with open(os.path.join(folder, movingmesh.COUPLING_JSON)) as f:
        return json.load(f)


def do_remesh(args):
    s = Setup(args, "remesh")
    solver = s.ctx.moving
    folder = os.path.join(s.work, "far")
    # A mesh of the unloaded shape, a start state whose tip is far from it
    far = [v * 0.5 for v in s.q0]
    mesh_for(s, folder, s.q0, far)
    shutil.copy2(os.path.join(folder, "constant", "polyMesh", "points"), os.path.join(folder, "points.before"))
    rec = run_solver(s, folder, " (a crash, not a remesh)")
    check(rec["end"] == "remesh", f"end '{rec['end']}', not 'remesh'")
    check(rec["motions"] and not rec["motions"][0]["ok"], f"the first motion was not rejected: {rec['motions']}")
    check(scaled(rec["remeshState"], far, s.ctx.scale) < 1e-12, f"remeshState {rec['remeshState']} is not {far}")
    check(scaled(rec["q"], s.q0, s.ctx.scale) < 1e-12, f"the mesh's state {rec['q']} is not the unloaded one")
    t = movingmesh.latest_time(folder)
    moved = os.path.join(folder, t, "polyMesh", "points") if t else None
    if moved and os.path.isfile(moved):
        with open(moved, "rb") as f1, open(os.path.join(folder, "points.before"), "rb") as f2:
            a, b = f1.read(), f2.read()
        check(a[a.index(b"}"):] == b[b.index(b"}"):], "the points written differ from the reference mesh's")
    check_mesh(folder)
    print(f"remesh: the solver asked for a remesh at {rec['remeshState']} (motion of "
          f"{rec['motions'][0]['maxDisplacement']:.3g} m rejected)")
    # The driver: remesh at that state, map, converge
    result = solver.solve_coupled(os.path.join(s.work, "driven"), far, U_TEST, folder, rec)
    ends = [r["record"]["end"] for r in result.runs]
    meshes = [r["mesh"] for r in result.runs]
    print(f"remesh: driver runs {list(zip(meshes, ends))}")
    check(result.runs[0]["record"]["end"] == "remesh" and result.runs[1]["mesh"] == "fresh",
          f"the driver did not remesh after the rejected motion: {list(zip(meshes, ends))}")
    check(result.converged, f"not converged after the remesh: {ends}")


# firstCouplingWarmStart of the warmStart check: distinct from snapCase's
# firstCoupling (20), so that the record shows which one the solver took
WARM_FIRST = 7


def do_warm_start(args):
    """The first update comes after firstCoupling iterations from a uniform
    start flow and after firstCouplingWarmStart from a start flow that is a
    solution: the first velocity (a fresh mesh, 0.orig's uniform fields)
    against the next (the previous velocity's mesh and its fields, rescaled),
    each told by the solver's record and checked on its first update."""
    s = Setup(args, "warmStart")
    path = os.path.join(s.case, "system", "shellCoupling")
    with open(path) as f:
        text = f.read()
    m = re.search(r"^firstCoupling\s+(\d+)\s*;", text, re.M)
    check(m and "firstCouplingWarmStart" not in text, f"{path}: firstCoupling, and no firstCouplingWarmStart yet")
    first = int(m.group(1))
    check(first != WARM_FIRST, f"firstCoupling {first} must differ from the warm start's {WARM_FIRST}")
    with open(path, "w") as f:
        f.write(text + f"\nfirstCouplingWarmStart {WARM_FIRST};\n")
    cold = s.ctx.coupled_flow(s.q0, U_TEST, "cold")
    warm = s.ctx.coupled_flow(cold.q, 1.2 * U_TEST, "warm")
    for what, result, start, after in (("first velocity", cold, "uniform", first),
                                       ("next velocity", warm, "solution", WARM_FIRST)):
        run = result.runs[0]
        rec = run["record"]
        settings = rec.get("settings", {})
        print(f"warmStart: {what}: {run['mesh']} mesh, start flow {settings.get('startFlow')}, first update "
              f"after {settings.get('firstUpdateAfter')} iterations, at iteration "
              f"{rec['updates'][0]['iteration'] if rec.get('updates') else None}")
        check(settings.get("startFlow") == start, f"{what}: start flow {settings.get('startFlow')}, not {start}")
        check(settings.get("firstUpdateAfter") == after,
              f"{what}: first update after {settings.get('firstUpdateAfter')} iterations, not {after}")
        check(rec.get("updates") and rec["updates"][0]["iteration"] == after,
              f"{what}: the first update came at iteration {rec['updates'][0]['iteration'] if rec.get('updates') else None}, "
              f"not {after}")
        check(result.converged, f"{what}: not converged ({result.end})")
    check(warm.runs[0]["mesh"] == "reused", f"the next velocity did not move the previous mesh: {warm.runs[0]['mesh']}")


# (what is broken, file, regex, replacement, what the error must say)
BAD_INPUTS = [
    ("accelerator typo", "system/velocityLoop", r"^accelerator\s+\w+;", "accelerator aitkn;",
     r"accelerator.*'aitkn' is not one of constant, aitken, IQN-ILS"),
    ("zero coupling interval", "system/shellCoupling", r"^couplingInterval\s+\w+;", "couplingInterval 0;",
     r"couplingInterval.*'0' is not positive"),
    ("missing maxIterations", "system/shellCoupling", r"^maxIterations\s+\w+;", "",
     r"maxIterations"),
    ("warm-start first update at the cap", "system/shellCoupling", r"^maxIterations\s+\w+;",
     "maxIterations 50;\nfirstCouplingWarmStart 50;",
     r"firstCouplingWarmStart' 50 .* is not below 'maxIterations' 50"),
    ("no displacement motion solver", "constant/dynamicMeshDict", r"^dynamicFvMesh\s+\w+;",
     "dynamicFvMesh staticFvMesh;", r"does not move with a displacement motion solver"),
    ("sheet not fixedValue", "0/pointDisplacement", r'^\s*"shell\.\*".*$',
     '    "shell.*" { type slip; }', r"pointDisplacement on the sheet's patch shell.* is slip, not fixedValue"),
]


def do_inputs(args):
    """Each bad input of the solver is an error that names it (exit status not 0)."""
    s = Setup(args, "inputs")
    solver = s.ctx.moving
    base = os.path.join(s.work, "base")
    solver._prepare(base, s.q0, U_TEST, False)
    solver._mesh(base)
    movingmesh.write_mesh_state(base, s.q0)
    for what, rel, pattern, replacement, expect in BAD_INPUTS:
        folder = os.path.join(s.work, "bad")
        if os.path.isdir(folder):
            shutil.rmtree(folder)
        shutil.copytree(base, folder, symlinks=True)
        path = os.path.join(folder, rel)
        with open(path) as f:
            text = f.read()
        new, n = re.subn(pattern, replacement, text, flags=re.M)
        check(n == 1, f"{what}: {pattern!r} matched {n} times in {path}")
        with open(path, "w") as f:
            f.write(new)
        p = subprocess.run([os.path.join(s.apps, "shellSimpleFoam")], cwd=folder, stdout=subprocess.PIPE,
                           stderr=subprocess.STDOUT, text=True, env=dict(os.environ, PWD=folder))
        check(p.returncode != 0, f"{what}: shellSimpleFoam ended with status 0:\n{p.stdout[-1500:]}")
        check(re.search(expect, p.stdout, re.S), f"{what}: the error does not say /{expect}/:\n{p.stdout[-1500:]}")
        print(f"inputs: {what}: refused, naming it")


# A start state this fraction of the unloaded one: its motion (a tip
# displacement of about 6 mm on 1.25 mm cells) keeps the cells valid and the
# non-orthogonality near 62 degrees, but takes a face beyond the case's
# limits (found by trying 0.99, 0.97, 0.95, 0.93: 0.99 moves within every
# limit, 0.97 only makes a face-decomposition tet negative, which the rule
# does not count, 0.93 is past maxNonOrtho); the test checks each of these
# premises on the record rather than trusting them.
QUALITY_START = 0.95
# The motion that only makes tets negative: accepted, and checkMesh
# -allGeometry (which checks tets, unlike the rule) says so on the moved mesh
TET_ONLY_START = 0.97


def do_quality(args):
    s = Setup(args, "quality")
    folder = os.path.join(s.work, "quality")
    start = [v * QUALITY_START for v in s.q0]
    mesh_for(s, folder, s.q0, start)
    check_mesh(folder)   # the fresh mesh (time 0 only): checkMesh's verdict
    rec = run_solver(s, folder)
    check(rec.get("referenceWrongFaces") == 0,
          f"the fresh mesh has {rec.get('referenceWrongFaces')} faces beyond its own meshQualityControls")
    m = rec["motions"][0]
    non_ortho = snappy_limit(s.case, "maxNonOrtho")
    print(f"quality: the first motion (tip {m['maxDisplacement']:.3g} m): valid {m['valid']}, non-orthogonality "
          f"{m['maxNonOrtho']:.1f} (maxNonOrtho {non_ortho:g}), checkMesh {'OK' if m['meshOk'] else 'fails'}, "
          f"{m['newWrongFaces']} faces newly beyond the limits; end {rec['end']}")
    check(m["valid"] and m["maxNonOrtho"] <= non_ortho,
          "premise: the motion is one the non-orthogonality rule accepted (valid cells, below maxNonOrtho)")
    check(m["newWrongFaces"] > 0, "premise: the motion takes no face beyond the limits")
    check(not m["ok"] and rec["end"] == "remesh",
          f"a motion beyond snappyHexMesh's limits was accepted (ok {m['ok']}, end {rec['end']})")
    check(scaled(rec["remeshState"], start, s.ctx.scale) < 1e-12, f"remeshState {rec['remeshState']}")
    check(m.get("restoredOk") is True, "the mesh moved back does not pass the rule")
    check(rec["settings"]["divergenceFactor"] == coupling.DIVERGENCE_FACTOR,
          f"the solver's divergence factor {rec['settings']['divergenceFactor']} is not the fixed point's "
          f"{coupling.DIVERGENCE_FACTOR}")

    # The face-decomposition tets are left out of the rule (shellMeshMotion.C,
    # motionQuality): a motion that only makes some negative is accepted
    tets = os.path.join(s.work, "qualityTets")
    mesh_for(s, tets, s.q0, [v * TET_ONLY_START for v in s.q0])
    # Every update consistent (the largest tolerance allowed, 10), so none moves the mesh:
    # the mesh written at the end is the one the start motion made
    loop_dict = os.path.join(tets, "system", "velocityLoop")
    text, n = re.subn(r"^fixedPointTolerance\s+[^;]+;", "fixedPointTolerance 10;", open(loop_dict).read(),
                      flags=re.M)
    check(n == 1, f"no fixedPointTolerance entry in {loop_dict}")
    open(loop_dict, "w").write(text)
    rec = run_solver(s, tets)
    check(len(rec["motions"]) == 1 and rec["motions"][0]["ok"] and rec["end"] == "converged",
          f"the tet-only motion was not accepted: {[(m['why'], m['ok'], m['newWrongFaces']) for m in rec['motions']]}, "
          f"end {rec['end']}")
    p = subprocess.run(["checkMesh", "-allGeometry", "-latestTime"], cwd=tets, stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT, text=True, env=dict(os.environ, PWD=tets))
    check("Error in face tets" in p.stdout,
          "premise: the accepted moved mesh has no negative face-decomposition tet (checkMesh -allGeometry)\n"
          + p.stdout[-1500:])
    print(f"quality: a motion to {TET_ONLY_START} x the unloaded state makes face tets negative (checkMesh "
          f"-allGeometry) and is accepted: the tet quality is not part of the rule")


LEGENDRE6 = "kinematics\n{\n" + "".join(
    f"    p{n}{m} {{ xPower 2; yPower 0; coefficient 0.5; xLegendre {n}; yLegendre {m}; }}\n"
    for n, m in ((0, 0), (1, 0), (2, 0), (0, 2), (3, 0), (1, 2))) + "}"


RECOMPUTED = 1e-4   # relative: the variations recomputed from shellForces.dat's 8-digit lines


def shell_forces_window(folder, iteration, window):
    """shellForces' result.json and its .dat lines (drag, [F...]) of the `window`
    iterations ending at `iteration`."""
    base = os.path.join(folder, "postProcessing", "shellForces")
    with open(os.path.join(base, "result.json")) as f:
        result = json.load(f)
    n = len(result["generalisedForces"])
    rows = {}
    for start in os.listdir(base):
        dat = os.path.join(base, start, "shellForces.dat")
        if os.path.isfile(dat):
            with open(dat) as f:
                for line in f:
                    if line.strip() and not line.startswith("#"):
                        v = line.split()
                        rows[int(v[0])] = (float(v[1]), [float(x) for x in v[4:4 + n]])
    wanted = list(range(iteration - window + 1, iteration + 1))
    check(all(i in rows for i in wanted), f"{folder}: shellForces.dat misses iterations of {wanted}")
    return result, [rows[i] for i in wanted]


def variations(lines, scale):
    """ForceSettling's drag and scaled-force variations, and the per-force
    variation shellForces used before (each force on its own, floored at 1e-3
    of the largest mean)."""
    drags = [d for d, _ in lines]
    drag = (max(drags) - min(drags)) / abs(sum(drags) / len(drags))
    scaled = [[f * s for f, s in zip(F, scale)] for _, F in lines]
    mean = [sum(c) / len(scaled) for c in zip(*scaled)]
    force = max(math.dist(u, v) for u in scaled for v in scaled) / math.sqrt(sum(x * x for x in mean))
    raw_mean = [sum(c) / len(lines) for c in zip(*(F for _, F in lines))]
    floor = 1e-3 * max(abs(x) for x in raw_mean)
    per_force = max((max(c) - min(c)) / max(abs(m), floor)
                    for c, m in zip(zip(*(F for _, F in lines)), raw_mean))
    return drag, force, per_force


def do_many_coordinates(args):
    s = Setup(args, "manyCoordinates", kinematics=LEGENDRE6)
    check(len(s.q0) == 6, f"{len(s.q0)} coordinates, not 6")
    result = s.ctx.coupled_flow(s.q0, U_TEST, "step")
    with open(os.path.join(s.case, "system", "controlDict")) as f:
        text = f.read()
    m = re.search(r"shellForces\s*\{[^}]*?\n\s*tolerance\s+([0-9.eE+-]+)\s*;", text, re.S)
    w = re.search(r"shellForces\s*\{[^}]*?\n\s*window\s+([0-9]+)\s*;", text, re.S)
    check(m is not None and w is not None, "system/controlDict: no shellForces tolerance or window")
    tolerance, window = float(m.group(1)), int(w.group(1))
    last = result.updates[-1]
    iterations = sum(r["record"].get("flowIterations", 0) for r in result.runs)
    forces, lines = shell_forces_window(result.runs[-1]["folder"], last["iteration"], window)
    scale = [x["value"] for x in forces["coordinateScale"]]
    drag, force, per_force = variations(lines, scale)
    print(f"manyCoordinates: {result.end} after {len(result.updates)} updates, {iterations} iterations over "
          f"{len(result.runs)} runs; last update: residual {last['residual']:.3g}, settled by "
          f"{last.get('settledBy')!r}, shellForces' variation {last['windowVariation']:.6g} (recomputed: drag "
          f"{drag:.6g}, scaled forces {force:.6g}), the solver's scaled {last['scaledForceVariation']:.6g}, "
          f"the per-force test before {per_force:.3g} (tolerance {tolerance:g}, window {window})")
    check(result.converged, f"not converged with 6 coordinates: {result.end}, residual {result.residual}")
    check(last.get("settled") and last["windowVariation"] < tolerance,
          f"settled {last.get('settled')} by {last.get('settledBy')!r}, shellForces' variation "
          f"{last['windowVariation']}: the forces did not settle by shellForces' own test")
    check(abs(last["windowVariation"] - max(drag, force)) <= RECOMPUTED * max(drag, force),
          f"shellForces' variation {last['windowVariation']} is not max(drag {drag}, scaled forces {force})")
    check(abs(last["scaledForceVariation"] - force) <= RECOMPUTED * force,
          f"the solver's ForceSettling {last['scaledForceVariation']} differs from the recomputed {force}")
    check(per_force > tolerance, f"premise: the per-force test would have settled too ({per_force:.3g})")


def loop_case(args, name, edits):
    """A copy of snapCase for the loop driver, movingMesh, with edits (file, regex, replacement)."""
    case = os.path.join(os.path.abspath(args.work), name)
    if os.path.isdir(case):
        shutil.rmtree(case)
    shutil.copytree(TEMPLATE, case)
    for rel, pattern, replacement in [("system/velocityLoop", r"^scheme\s+\w+;", "scheme movingMesh;")] + edits:
        path = os.path.join(case, rel)
        with open(path) as f:
            text = f.read()
        new, n = re.subn(pattern, replacement, text, flags=re.M)
        check(n == 1, f"{path}: {pattern!r} matched {n} times")
        with open(path, "w") as f:
            f.write(new)
    return case


def run_loop(args, case):
    env = dict(os.environ, **tool_environment(args.lib))
    env["PWD"] = case
    p = subprocess.run(["/usr/bin/python3", os.path.join(HERE, "..", "..", "scripts", "velocityLoop.py"), case,
                        "--apps", os.path.abspath(args.apps)], cwd=case, env=env, stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT, text=True, timeout=1200)
    with open(os.path.join(case, "loop.log"), "w") as f:
        f.write(p.stdout)
    check("Traceback" not in p.stdout, "the driver printed a traceback:\n" + p.stdout[-3000:])
    return p.returncode, p.stdout


def do_capped(args):
    case = loop_case(args, "capped", [
        ("system/velocityLoop", r"^Umax\s+[^;]*;", "Umax 0.5;"),
        ("system/velocityLoop", r"^fixedPointTolerance\s+[^;]*;", "fixedPointTolerance 1e-9;"),
        ("system/shellCoupling", r"^maxCouplings\s+\w+;", "maxCouplings 1;")])
    status, out = run_loop(args, case)
    check(status == 0, f"the loop with capped solves exited {status}:\n" + out[-3000:])
    loop_dir = os.path.join(case, "postProcessing", "loop")
    with open(os.path.join(loop_dir, "loop.json")) as f:
        summary = json.load(f)
    with open(os.path.join(loop_dir, "loop.csv")) as f:
        rows = list(csv.DictReader(f))
    flowed = [r for r in rows if float(r["U_m_s"]) > 0]
    check([float(r["U_m_s"]) for r in rows] == [0.5, 0.0], f"loop.csv velocities {[r['U_m_s'] for r in rows]}")
    r = flowed[0]
    folder = os.path.join(case, "loopWork", "step000")
    with open(os.path.join(folder, movingmesh.COUPLING_JSON)) as f:
        rec = json.load(f)
    check(rec["end"] == "capped" and len(rec["updates"]) == 1, f"the solver ended {rec['end']} after "
                                                               f"{len(rec['updates'])} updates")
    u = rec["updates"][0]
    check(r["converged"] == "0" and r["consistent"] == "0", f"loop.csv: converged {r['converged']}")
    check(r["fixedPointEnd"] == "capped", f"loop.csv end {r['fixedPointEnd']}")
    check(float(r["residual"]) == u["residual"], f"loop.csv residual {r['residual']}, the update's {u['residual']}")
    check(float(r["drag_min_N"]) == u["drag"] == float(r["drag_max_N"]),
          f"loop.csv drag spread {r['drag_min_N']}..{r['drag_max_N']}, the one update's drag {u['drag']}")
    names = [k[2:-4] for k in r if k.startswith("F_") and k.endswith("_min")]
    for j, name in enumerate(names):
        check(float(r[f"F_{name}_min"]) == u["forces"][j] == float(r[f"F_{name}_max"]),
              f"loop.csv F_{name} spread against the update's force {u['forces'][j]}")
    bad = summary["notConverged"]
    check(summary["converged"] is False and [b["U"] for b in bad] == [0.5] and bad[0]["residual"] == u["residual"]
          and bad[0]["spread"]["drag"] == [u["drag"], u["drag"]],
          f"loop.json converged {summary['converged']}, notConverged {bad}")
    check("not converged" in out and "the loop goes on" in out, "the driver's output does not say so")
    print(f"capped: U 0.5 m/s recorded not converged (residual {u['residual']:.3g}, drag {u['drag']:.6g} N); "
          f"the loop went on to {rows[-1]['U_m_s']} m/s")


def do_diverged(args):
    solver = movingmesh.MovingMeshSolver(TEMPLATE, os.path.abspath(args.apps), 1, "coarse", 8, log=print)

    def runs(*records):
        """solve_coupled over stand-in runs: (end, [(residual, snapped), ...]) each."""
        queue = list(records)

        def one(folder, q, U, previous, previous_record, fresh):
            end, updates = queue.pop(0)
            rec = {"end": end, "updates": [{"residual": r, "snapped": sn} for r, sn in updates],
                   "residual": updates[-1][0], "q": q, "remeshState": q, "flowIterations": 10}
            return {"folder": folder, "mesh": "fresh", "record": rec, "flow": None, "wall": 0.0, "attempt": 1}
        solver._one = one
        return solver.solve_coupled(os.path.join(os.path.abspath(args.work), "diverged"), [1.0, 2.0], 2.5)

    def refused(what, *records):
        try:
            runs(*records)
        except coupling.CouplingError as e:
            msg = str(e)
            check("U = 2.5 m/s" in msg and "diverged" in msg, f"{what}: the error does not name it: {msg}")
            residuals = [r for _, ups in records for r, _ in ups]
            check(f"{residuals[-1]:.3g}" in msg and f"{residuals[0]:.3g}" in msg,
                  f"{what}: the error does not give the residuals: {msg}")
            print(f"diverged: {what}: refused: {msg}")
            return
        raise Failure(f"{what}: not refused")

    refused("the solver's end", ("diverged", [(0.3, False), (1.2, False), (4.0, False)]))
    # each run alone is below the rule (its first residual is large); together they grow 20-fold
    refused("across remeshes", ("remesh", [(0.2, False), (0.9, False)]), ("remesh", [(1.5, False)]),
            ("capped", [(4.0, False)]))
    ok = runs(("remesh", [(0.2, False)]), ("capped", [(1.5, False)]))
    check(not ok.converged and ok.end == "capped", f"below the rule (1.5 < 10 x 0.2): end {ok.end}")
    ok = runs(("remesh", [(0.2, True)]), ("capped", [(4.0, False)]))
    check(ok.end == "capped", f"growth after a snap: end {ok.end}")
    check(ok.remeshes == 1, f"remeshes {ok.remeshes}")
    print("diverged: below the rule, and after a snap: recorded, not refused")

    # The whole loop: a stand-in shellSimpleFoam beside the real tools
    case = loop_case(args, "divergedLoop", [("system/velocityLoop", r"^Umax\s+[^;]*;", "Umax 1;")])
    apps = os.path.join(case, "apps")
    os.makedirs(apps)
    real = os.path.abspath(args.apps)
    for name in os.listdir(real):
        if name != "shellSimpleFoam" and os.path.isfile(os.path.join(real, name)):
            os.symlink(os.path.join(real, name), os.path.join(apps, name))
    stand_in = os.path.join(apps, "shellSimpleFoam")
    with open(stand_in, "w") as f:
        f.write(f"""#!/usr/bin/python3
import json, os, subprocess, sys
status = subprocess.call([{os.path.join(real, "shellSimpleFoam")!r}] + sys.argv[1:])
if os.path.basename(os.getcwd()).startswith("step001"):
    path = os.path.join("postProcessing", "shellCoupling", "coupling.json")
    with open(path) as f:
        rec = json.load(f)
    rec["end"] = "diverged"
    rec["updates"] = [dict(rec["updates"][0], residual=r, snapped=False) for r in (0.25, 0.8, 2.6)]
    with open(path, "w") as f:
        json.dump(rec, f)
sys.exit(status)
""")
    os.chmod(stand_in, 0o755)
    env = dict(os.environ, **tool_environment(args.lib))
    env["PWD"] = case
    p = subprocess.run(["/usr/bin/python3", os.path.join(HERE, "..", "..", "scripts", "velocityLoop.py"), case,
                        "--apps", apps], cwd=case, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                       text=True, timeout=1200)
    with open(os.path.join(case, "loop.log"), "w") as f:
        f.write(p.stdout)
    tail = p.stdout[-2500:]
    check("Traceback" not in p.stdout, "the driver printed a traceback:\n" + tail)
    check(p.returncode == 1, f"the loop on a diverging solve exited {p.returncode}:\n{tail}")
    check(re.search(r"U = 1\.0 m/s diverged.*0\.25, 0\.8, 2\.6", p.stdout), f"the error does not name it:\n{tail}")
    loop_dir = os.path.join(case, "postProcessing", "loop")
    with open(os.path.join(loop_dir, "progress.json")) as f:
        steps = json.load(f)["steps"]
    with open(os.path.join(loop_dir, "loop.csv")) as f:
        rows = list(csv.DictReader(f))
    check([s["U"] for s in steps] == [0.5] and steps[0]["converged"], f"kept steps {[s['U'] for s in steps]}")
    check([float(r["U_m_s"]) for r in rows] == [0.5], f"loop.csv rows {[r['U_m_s'] for r in rows]}")
    print("diverged: the loop stopped at 1 m/s naming the residuals; the 0.5 m/s step kept")


CHECKS = {"warmStart": do_warm_start, "agree": do_agree, "parallel": do_parallel, "remesh": do_remesh, "inputs": do_inputs,
          "quality": do_quality, "capped": do_capped, "diverged": do_diverged,
          "manyCoordinates": do_many_coordinates}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("check", choices=sorted(CHECKS))
    ap.add_argument("--work", required=True)
    ap.add_argument("--apps", required=True)
    ap.add_argument("--lib", required=True)
    args = ap.parse_args()
    try:
        CHECKS[args.check](args)
    except (Failure, foamrun.StageError, coupling.CouplingError) as e:
        print(f"FAILED: {e}", flush=True)
        return 1
    print(f"movingMesh.{args.check}: passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
