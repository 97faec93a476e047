#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""The hard flow cases of issue 11 as tests, on cases/aileron's own flow set-up
(kEpsilon, wall functions, the inlet turbulence scaled with U, the paper's
shell) on a mesh level coarser than its coarse one, so that a solve takes
seconds. Each solve is the velocity loop's single-solve path
(foamrun.FlowSolver: fresh mesh, checkMesh, uniform start, the case's
stopping rule, one retry with the safe settings), and each must converge by
that rule on its first attempt with every shell face mapped.

  speeds  the unloaded shape, the curl past 120 degrees (its tip rotation is
          computed here from the kinematics: w_x(Lx, 0) = q1 Lx + q3 Lx^2 / 2
          for the case's w = q1 x^2 / 2 + q3 x^3 / 6 + q4 x^2 y^2 / 2), at 1, 20
          and 50 m/s. The right answer from an independent argument: the
          separation is fixed by the shell's sharp free edges and the pressure
          forces (all that shellForces integrates) of a body whose separation
          does not move are Reynolds-independent, so at a fixed shape drag,
          lift and the generalised forces go as U^2. Required: drag / U^2 and
          each F_q / U^2 within SPEED_TOLERANCE of the 20 m/s value, lift / U^2
          within SPEED_TOLERANCE of the drag's scale (the lift is small).
  flat    the flat shell (q = 0) aligned with the flow at 25 m/s. A flat
          sheet in the plane z = 0 has normals +-z, so the pressure has no
          x-component: the pressure drag is zero but for the facets of the
          snapped surface; the flow is mirror-symmetric about the sheet but for
          the mesh (the domain and the refinement boxes are not symmetric in
          z), so the lift is near zero. Required, as coefficients on
          rho U^2 / 2 Lx Ly: |C_D| < FLAT_DRAG and |C_L| < FLAT_LIFT (the curled
          shell has C_D about 1.3, a plate with the camber q1 = 0.5 1/m
          C_L about -0.17, docs/benchmarks.md). The forces of this shape are
          noise about zero, whose relative variation shellForces' window rule
          (range / |mean| of the drag and the generalised forces) never brings
          under its tolerance: the solve runs to the cap. So this check stops
          at FLAT_END_TIME iterations (the forces are settled to 1e-5 of
          rho U^2 / 2 Lx Ly by then) and requires the unsettled end to be
          recorded (result.json converged false, its window variation), which
          the loop's solve path turns into a "not converged" error.

Usage: flowHardCasesTest.py {speeds,flat} --work DIR --apps BUILD/apps [--lib BUILD/src/foamCoupling]"""
import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", ".."))
sys.path.insert(0, os.path.join(ROOT, "scripts"))
from snapfoamloop import foamrun  # noqa: E402

# Half the coarse level's resolution everywhere near the shell (about 1/6 of its
# cells): the point of these tests is convergence and scaling, not the mesh error.
LEVEL = "hardCases"
LEVEL_TEXT = """// flowHardCasesTest.py: coarser than coarse (tests only)
backgroundCells (30 6 20);
nearBoxLevel    2;
wakeBoxLevel    0;
surfaceLevel    (3 3);
"""
SPEED_TOLERANCE = 0.02    # 0.2-1.3% measured on the coarse level (docs/benchmarks.md)
FLAT_DRAG = 0.005
FLAT_LIFT = 0.02
FLAT_END_TIME = 150
RHO = 1.225               # shellForces' rhoInf in cases/aileron/system/controlDict (checked below)


def fail(msg):
    print(f"flowHardCasesTest: FAILED: {msg}")
    sys.exit(1)


def make_case(work):
    """A copy of cases/aileron with the test's mesh level and its unloaded state."""
    case = os.path.join(work, "aileron")
    shutil.rmtree(case, ignore_errors=True)
    src = os.path.join(ROOT, "cases", "aileron")
    # the inputs only: no results, time folders or meshes of earlier runs
    shutil.copytree(src, case, ignore=lambda d, names: [
        n for n in names if n in ("postProcessing", "polyMesh", "continuationWork")
        or n.startswith(("log.", "processor", "loop"))
        or re.fullmatch(r"[0-9.eE+-]+", n)])
    with open(os.path.join(case, "system", "meshLevels", LEVEL), "w") as f:
        f.write(LEVEL_TEXT)
    with open(os.path.join(case, "system", "controlDict")) as f:
        if not re.search(r"rhoInf\s+1\.225\s*;", f.read()):
            fail("cases/aileron/system/controlDict: shellForces rhoInf is not 1.225 (the test's RHO)")
    return case


def planform_and_kinematics(case):
    text = open(os.path.join(case, "constant", "shellProperties")).read()
    m = re.search(r"planform\s*\{\s*Lx\s+([0-9.eE+-]+);\s*Ly\s+([0-9.eE+-]+);", text)
    if not m:
        fail("constant/shellProperties: no planform { Lx; Ly; }")
    terms = re.findall(r"(q\d+)\s*\{\s*xPower\s+(\d+);\s*yPower\s+(\d+);\s*coefficient\s+([0-9.eE+-]+);", text)
    return float(m.group(1)), float(m.group(2)), [(n, int(a), int(b), float(c)) for n, a, b, c in terms]


def unloaded_state(case, apps):
    p = subprocess.run([os.path.join(apps, "shellEquilibria"), "-case", case, "-unloadedStates"],
                       capture_output=True, text=True, cwd=case, env=dict(os.environ, PWD=case), timeout=120)
    path = os.path.join(case, "postProcessing", "shellEquilibria", "unloadedStates.json")
    if p.returncode != 0 or not os.path.isfile(path):
        fail("shellEquilibria -unloadedStates failed:\n" + (p.stdout + p.stderr)[-2000:])
    states = json.load(open(path))["states"]
    return states


def tip_rotation(q, Lx, terms):
    """w_x at (Lx, 0): only the y^0 terms count there."""
    return sum(q[i] * c * a * Lx ** (a - 1) for i, (_, a, b, c) in enumerate(terms) if b == 0)


def solve(case, apps, folder, q, U):
    solver = foamrun.FlowSolver(case, apps, 1, LEVEL, log=lambda m: print(m, flush=True))
    t0 = time.time()
    try:
        r = solver.solve(folder, q, U)
    except foamrun.StageError as e:
        fail(f"{U:g} m/s, q = {q}: {e}")
    print(f"  {U:g} m/s: {r.iterations} iterations, attempt {r.data.get('attempt')}, {r.data.get('cells')} cells, "
          f"drag {r.drag:.6g} lift {r.lift:.6g} F_q {[f'{v:.6g}' for v in r.forces]}, {time.time() - t0:.1f} s",
          flush=True)
    if not r.converged or r.data.get("attempt") != 1:
        fail(f"{U:g} m/s: not converged by the case's rule on the first attempt "
             f"(converged {r.converged}, attempt {r.data.get('attempt')})")
    if r.outside_planform or r.far_from_surface:
        fail(f"{U:g} m/s: unmapped faces ({r.outside_planform} outside the planform, "
             f"{r.far_from_surface} far from the surface)")
    return r


def speeds(case, apps, work):
    Lx, Ly, terms = planform_and_kinematics(case)
    states = unloaded_state(case, apps)
    names = [t[0] for t in terms]
    q = max(([float(s[n]) for n in names] for s in states), key=lambda v: abs(tip_rotation(v, Lx, terms)))
    rot = abs(tip_rotation(q, Lx, terms)) * 180 / 3.141592653589793
    print(f"unloaded state q = {q}: tip rotation {rot:.1f} degrees")
    if rot <= 120:
        fail(f"the unloaded shape curls {rot:.1f} degrees, not past 120: not the hard case")
    res = {U: solve(case, apps, os.path.join(work, f"U{U:g}"), q, U) for U in (1.0, 20.0, 50.0)}
    ref = res[20.0]
    worst = 0.0
    for U, r in res.items():
        s = (20.0 / U) ** 2
        checks = [("drag", r.drag * s, ref.drag, abs(ref.drag)), ("lift", r.lift * s, ref.lift, abs(ref.drag))]
        checks += [(f"F_{n}", f * s, g, abs(g)) for n, f, g in zip(names, r.forces, ref.forces)]
        for what, v, v0, scale in checks:
            e = abs(v - v0) / scale
            worst = max(worst, e)
            print(f"  {what} at {U:g} m/s scaled to 20 m/s: {v:.6g} against {v0:.6g} ({100 * e:.2f}%)")
            if e > SPEED_TOLERANCE:
                fail(f"{what} at {U:g} m/s is not U^2 times the 20 m/s value: {v:.6g} against {v0:.6g} "
                     f"scaled, {100 * e:.2f}% > {100 * SPEED_TOLERANCE:g}%")
    print(f"flowHardCasesTest speeds: passed (curl {rot:.0f} degrees; forces / U^2 within {100 * worst:.2f}% "
          f"over 1-50 m/s)")


class CappedSolver(foamrun.FlowSolver):
    """The loop's solve path, but an unsettled end is returned, not retried."""

    def _solve(self, case):
        self._run_solver(case, "simpleFoam", "simpleFoam")
        return self._read_result(case, "simpleFoam")


def flat(case, apps, work):
    Lx, Ly, terms = planform_and_kinematics(case)
    path = os.path.join(case, "system", "controlDict")
    text, n = re.subn(r"^(endTime\s+)\d+;", rf"\g<1>{FLAT_END_TIME};", open(path).read(), count=1, flags=re.M)
    if n != 1:
        fail(f"{path}: no endTime")
    open(path, "w").write(text)
    U = 25.0
    folder = os.path.join(work, "flat")
    r = CappedSolver(case, apps, 1, LEVEL, log=print).solve(folder, [0.0] * len(terms), U)
    qA = 0.5 * RHO * U ** 2 * Lx * Ly
    cd, cl = r.drag / qA, r.lift / qA
    print(f"  flat sheet at {U:g} m/s: {r.iterations} iterations, converged {r.converged}, "
          f"window variation {r.data.get('windowVariation')}: C_D {cd:.3g}, C_L {cl:.3g}")
    if r.data.get("attempt") != 1 or (r.outside_planform or r.far_from_surface):
        fail(f"flat sheet: attempt {r.data.get('attempt')}, unmapped faces {r.outside_planform} + "
             f"{r.far_from_surface}")
    if not r.converged and not (r.iterations == FLAT_END_TIME and r.data.get("converged") is False
                                and isinstance(r.data.get("windowVariation"), (int, float))):
        fail(f"flat sheet: an unsettled end is not recorded as such ({folder}/postProcessing/shellForces/"
             "result.json)")
    # shellForces' test (ForceSettling): the variation is the larger of the drag's and the
    # scaled forces', and an unsettled end has it at or above the tolerance
    parts = [r.data.get(k) for k in ("dragVariation", "forceVariation")]
    if not all(isinstance(x, (int, float)) for x in parts) or (
            isinstance(r.data.get("windowVariation"), (int, float))
            and r.data["windowVariation"] != max(parts)):
        fail(f"flat sheet: windowVariation {r.data.get('windowVariation')} is not max(dragVariation, "
             f"forceVariation) {parts}")
    if r.converged != (max(parts) < r.data["tolerance"]) and r.data.get("convergedBy") != "residuals":
        fail(f"flat sheet: converged {r.converged} with variations {parts}, tolerance {r.data['tolerance']}")
    if abs(cd) >= FLAT_DRAG:
        fail(f"flat sheet along the flow: pressure drag coefficient {cd:.3g}, not below {FLAT_DRAG}")
    if abs(cl) >= FLAT_LIFT:
        fail(f"flat sheet along the flow: lift coefficient {cl:.3g}, not below {FLAT_LIFT} (symmetry)")
    print(f"flowHardCasesTest flat: passed (C_D {cd:.2g}, C_L {cl:.2g}; "
          f"{'settled' if r.converged else 'not settled by the window rule, recorded'}; drag variation "
          f"{parts[0]:.3g}, scaled forces {parts[1]:.3g})")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("check", choices=("speeds", "flat"))
    ap.add_argument("--work", required=True)
    ap.add_argument("--apps", required=True)
    ap.add_argument("--lib", help="folder of libsnapfoamFoamCoupling.so (simpleFoam loads shellForces from it)")
    a = ap.parse_args()
    if a.lib:
        lib = os.path.abspath(a.lib)
        os.environ["LD_LIBRARY_PATH"] = lib + (":" + os.environ["LD_LIBRARY_PATH"]
                                               if os.environ.get("LD_LIBRARY_PATH") else "")
    work = os.path.join(os.path.abspath(a.work), a.check)
    os.makedirs(work, exist_ok=True)
    case = make_case(work)
    {"speeds": speeds, "flat": flat}[a.check](case, os.path.abspath(a.apps), work)
    return 0


if __name__ == "__main__":
    sys.exit(main())
