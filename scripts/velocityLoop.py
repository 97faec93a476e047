#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""The quasi-static aeroelastic loop of the aileron (the main job).

Usage: velocityLoop.py [CASE] [--np N] [--fresh] [--max-steps N]

For each velocity of the schedule in CASE/system/velocityLoop (0 -> Umax -> 0):
write the shell surface for the current state, mesh, map the previous
solution, solve the steady flow (simpleFoam with the shellForces function
object), and move the shell to its new equilibrium with the coupling scheme
of the dictionary. Every finished step is recorded atomically in
CASE/postProcessing/loop/progress.json: a killed loop started again resumes
at the first unfinished step. Outputs in CASE/postProcessing/loop/: loop.csv,
solves.csv, loop.json (snap velocities), loop.png, shapes/*.vtp + shapes.pvd.
"""
import argparse
import json
import os
import shutil
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from snapfoamloop import coupling, foamdict, foamrun, plot, record  # noqa: E402
from snapfoamloop.config import LoopConfig  # noqa: E402


def fmt(v, n=4):
    return f"{v:.{n}g}"


class Context:
    """What the coupling schemes see: a flow solve and a shell step."""

    def __init__(self, case, work, apps, cfg, log):
        self.case, self.work, self.apps, self.cfg, self.log = case, work, apps, cfg, log
        self.solver = foamrun.FlowSolver(case, apps, cfg.np, cfg.meshLevel, log)
        self.previous = None  # folder of the last flow solve: the mapping source
        self.shell_case = os.path.join(work, "shell")
        os.makedirs(os.path.join(self.shell_case, "constant"), exist_ok=True)
        shutil.copytree(os.path.join(case, "system"), os.path.join(self.shell_case, "system"), dirs_exist_ok=True)
        shutil.copy2(os.path.join(case, "constant", "shellProperties"), os.path.join(self.shell_case, "constant"))
        self.scale = None
        self.names = None

    def flow(self, q, U, tag):
        folder = os.path.join(self.work, tag)
        r = self.solver.solve(folder, q, U, self.previous)
        self.previous = folder
        res = r.data.get("initialResiduals", {})
        self.log(f"    flow {tag}: U {fmt(U)} m/s, {r.iterations} iterations, drag {fmt(r.drag)} N, "
                 f"lift {fmt(r.lift)} N, residuals p {fmt(res.get('p', float('nan')), 2)} "
                 f"U {fmt(res.get('U', float('nan')), 2)}, window variation "
                 f"{fmt(r.data.get('windowVariation', float('nan')), 2)}, {r.data.get('cells', '?')} cells, "
                 f"{r.wall:.0f} s")
        return r

    def shell(self, q_from, forces):
        foamrun.write_state(self.shell_case, q_from)
        out = os.path.join(self.shell_case, "step.json")
        args = [os.path.join(self.apps, "shellStep"), "-case", self.shell_case, "-noUpdate", "-output", out,
                "-forces", "(" + " ".join(repr(float(f)) for f in forces) + ")",
                "-minimiser", self.cfg.minimiser, "-snapDistance", repr(self.cfg.snapDistance),
                "-loadIncrements", str(self.cfg.loadIncrements)]
        p = subprocess.run(args, capture_output=True, text=True)
        if p.returncode != 0:
            raise coupling.CouplingError("shellStep failed:\n" + (p.stdout + p.stderr)[-2000:])
        with open(out) as f:
            step = json.load(f)
        self.scale, self.names = step["scale"], step["names"]
        return step

    def shape(self, q, target):
        """VTK of shape q (ParaView), written by shellSurface in the shell case."""
        foamrun.write_state(self.shell_case, q)
        p = subprocess.run([os.path.join(self.apps, "shellSurface"), "-case", self.shell_case],
                           capture_output=True, text=True)
        src = os.path.join(self.shell_case, "constant", "triSurface", "shell.vtp")
        if p.returncode != 0 or not os.path.isfile(src):
            raise coupling.CouplingError("shellSurface failed:\n" + (p.stdout + p.stderr)[-2000:])
        shutil.copy2(src, target)


def prune(work, keep):
    """Drop meshes and fields of old flow solves (logs and results stay)."""
    for d in os.listdir(work):
        path = os.path.join(work, d)
        if d == "shell" or path in keep or not os.path.isdir(path):
            continue
        for sub in os.listdir(path):
            full = os.path.join(path, sub)
            if sub == "constant":
                shutil.rmtree(os.path.join(full, "polyMesh"), ignore_errors=True)
            elif sub.replace(".", "").replace("e-", "").isdigit() or sub.startswith("processor"):
                shutil.rmtree(full, ignore_errors=True)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("case", nargs="?", default=".")
    ap.add_argument("--np", type=int, help="processes per flow solve (overrides the dictionary)")
    ap.add_argument("--fresh", action="store_true", help="discard the record and start again")
    ap.add_argument("--max-steps", type=int, help="stop after this many new steps (the rest resumes later)")
    ap.add_argument("--apps", default=os.path.join(os.environ.get("SNAPFOAM_BUILD_DIR", "build"), "apps"))
    a = ap.parse_args()

    case = os.path.abspath(a.case)
    apps = os.path.abspath(a.apps)

    def log(msg):
        print(msg, flush=True)

    try:
        cfg = LoopConfig(case)
    except foamdict.DictError as e:
        sys.exit(f"velocityLoop: {e}")
    if a.np:
        cfg.np = a.np
    for tool in ("shellStep", "shellSurface"):
        if not os.access(os.path.join(apps, tool), os.X_OK):
            sys.exit(f"velocityLoop: no {apps}/{tool}: run ./Allwmake first")

    out_dir = os.path.join(case, "postProcessing", "loop")
    work = os.path.join(case, "loopWork")
    if a.fresh:
        shutil.rmtree(out_dir, ignore_errors=True)
        shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work, exist_ok=True)
    ctx = Context(case, work, apps, cfg, log)
    scheme = coupling.SCHEMES[cfg.scheme](ctx, cfg)

    # The unloaded state: the clamped shell is monostable (shellEquilibria
    # shows it), so the minimum reached from q = 0 without load is that state.
    probe = os.path.join(case, "constant", "shellProperties")
    try:
        n = len(foamdict.Entries(foamdict.read(probe), probe).sub("kinematics"))
    except foamdict.DictError as e:
        sys.exit(f"velocityLoop: {e}")
    first = ctx.shell([0.0] * n, [0.0] * n)
    q0 = first["q"]

    rec = record.Record(out_dir, cfg.fingerprint(), ctx.names)
    try:
        rec.load(a.fresh)
    except RuntimeError as e:
        sys.exit(f"velocityLoop: {e}")
    rec.start = rec.start or {"q": q0}
    schedule = cfg.schedule()
    done = len(rec.steps)
    if done:
        log(f"velocityLoop: resuming after {done} finished steps (of {len(schedule)})")
        last = rec.steps[-1]
        q, branch = last["q"], last["branch"]
        if last.get("flowDir") and os.path.isdir(last["flowDir"]):
            ctx.previous = last["flowDir"]
    else:
        q, branch = q0, 0
    log(f"velocityLoop: {len(schedule)} velocities, scheme {cfg.scheme}, mesh {cfg.meshLevel}, np {cfg.np}; "
        f"unloaded q = ({', '.join(fmt(v) for v in q0)})")

    session_walls = []
    new_steps = 0
    for index in range(done, len(schedule)):
        if a.max_steps is not None and new_steps >= a.max_steps:
            log(f"velocityLoop: stopped after {new_steps} new steps (--max-steps); run again to resume")
            return 0
        U, direction = schedule[index]
        t0 = time.time()
        tag = f"step{index:03d}"
        try:
            if U == 0.0:
                out = coupling.Outcome()
                step = ctx.shell(q, [0.0] * n)
                out.q, out.consistent = step["q"], True
                out.snapped = step["snapped"]
                drag = lift = side = 0.0
                forces = [0.0] * n
            else:
                out = scheme.advance(U, q, tag)
                drag, lift, side, forces = out.flow.drag, out.flow.lift, out.flow.side, out.flow.forces
            shape = f"{tag}.vtp"
            ctx.shape(out.q, os.path.join(out_dir, "shapes", shape))
        except (foamrun.StageError, coupling.CouplingError) as e:
            log(f"velocityLoop: step {index} at U = {U} m/s FAILED: {e}")
            kept = done + new_steps
            where = f"are kept in {rec.path}" if kept else "were finished"
            log(f"velocityLoop: {kept} finished steps {where}; fix and run again to resume")
            return 1
        if out.snapped:
            branch = 1 - branch
        q = out.q  # the next step starts from this equilibrium (quasi-static)
        wall = time.time() - t0
        rec.steps.append({"step": index, "U": U, "direction": direction, "q": out.q, "qFlow": out.q_flow,
                          "drag": drag, "lift": lift, "side": side, "forces": forces, "branch": branch,
                          "snapped": out.snapped, "consistent": out.consistent, "residual": out.residual,
                          "converged": True, "solves": out.solves, "wall": wall, "shape": shape,
                          "flowDir": ctx.previous})
        rec.save()
        try:
            plot.plot_loop(out_dir)
        except Exception as e:  # a plot problem must not lose a finished step
            log(f"velocityLoop: warning: plot failed: {e}")
        prune(work, {ctx.previous})
        new_steps += 1
        session_walls.append(wall)
        left = len(schedule) - index - 1
        eta = left * sum(session_walls) / len(session_walls)
        its = sum(s["iterations"] for s in out.solves)
        log(f"[{index + 1}/{len(schedule)}] U {fmt(U)} m/s {direction:4s} solves {len(out.solves)} its {its} "
            f"drag {fmt(drag)} N lift {fmt(lift)} N q ({', '.join(fmt(v) for v in out.q)})"
            f"{' SNAP' if out.snapped else ''} branch {branch}  {wall:.0f} s, ETA {eta / 60:.1f} min")

    # Also after a resume with nothing left to run (killed after the record
    # was written but before the outputs were).
    rec.write_outputs()
    try:
        plot.plot_loop(out_dir)
    except Exception as e:
        log(f"velocityLoop: warning: plot failed: {e}")
    summary = rec.summary()
    def snap(key, bracket, when):
        if summary[key] is None:
            return f"no {when}"
        lo, hi = summary[bracket]
        return f"{when} at {summary[key]} m/s (between {lo} and {hi})"

    log(f"velocityLoop: done: {snap('snapThroughVelocity', 'snapThroughBracket', 'snap-through')}, "
        f"{snap('snapBackVelocity', 'snapBackBracket', 'snap-back')} up to {cfg.Umax} m/s; "
        f"{summary['flowSolves']} flow solves, {summary['wall_s']} s of steps")
    log(f"velocityLoop: outputs in {out_dir}: loop.csv, solves.csv, loop.json, loop.png, shapes.pvd")
    return 0


if __name__ == "__main__":
    sys.exit(main())
