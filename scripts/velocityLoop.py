#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""The quasi-static aeroelastic loop of the aileron (the main job).

Usage: velocityLoop.py [CASE] [--np N] [--fresh] [--max-steps N] [--apps DIR]

For each velocity of the schedule in CASE/system/velocityLoop (0 -> Umax -> 0,
uniform or adaptive: scripts/snapfoamloop/schedule.py): the coupled state of
the shell and the steady flow by the coupling scheme of the dictionary
(scripts/snapfoamloop/coupling.py): movingMesh (cases/aileron's default: one
shellSimpleFoam solve with the mesh moving with the shell, from the previous
velocity's moved mesh and fields, remeshed when it cannot follow), or
fixedPoint / lagged (write the shell surface for the current state, mesh, map
the previous solution, simpleFoam with the shellForces function object, and
move the shell to its new equilibrium).
Every finished step is recorded atomically, with a checksum, in
CASE/postProcessing/loop/progress.json: a killed loop started again resumes
at the first unfinished step, provided no input of the case changed (the
changed files are named). One loop per case at a time
(CASE/postProcessing/loop.lock). Outputs in CASE/postProcessing/loop/:
loop.csv, solves.csv, loop.json (snap velocities), loop.png,
shapes/*.vtp + shapes.pvd. Exit status 0 when the schedule is done (or
--max-steps reached), 1 on a failed step, 2 on bad inputs, 3 when the steps
are done but loop.png could not be drawn (loop.json plotError).
"""
import argparse
import hashlib
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from snapfoamloop import coordinates, coupling, foamdict, foamrun, movingmesh, plot, record  # noqa: E402
from snapfoamloop.config import LoopConfig, MAX_VELOCITIES, sha256_file  # noqa: E402
from snapfoamloop import errorbudget, schedule  # noqa: E402
from snapfoamloop.lock import Lock, LockBusy  # noqa: E402


HOMOTOPY_MAX_COORDINATES = 8  # as shellEquilibria's homotopyMaxCoordinates (3^N paths)


def failure_reason(text):
    """The line of a tool's failure that says why: the one after OpenFOAM's
    'FOAM FATAL ERROR' banner where there is one, else the first line."""
    lines = [l.strip() for l in text.splitlines() if l.strip()]
    for i, l in enumerate(lines):
        if "FATAL ERROR" in l and i + 1 < len(lines):
            return lines[0].rstrip(":") + ": " + lines[i + 1]
    return lines[0] if lines else text


class InputError(Exception):
    """Bad inputs: exit 2 with the message, nothing run."""


def fmt(v, n=4):
    return f"{v:.{n}g}" if isinstance(v, (int, float)) else "n/a"


def integer_at_least(minimum, what):
    """An argparse type: an integer >= minimum."""
    def parse(text):
        try:
            v = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"'{text}' is not an integer") from None
        if v < minimum:
            raise argparse.ArgumentTypeError(f"{v} {what}")
        return v
    return parse


# OpenFOAM strips (and, in debug, refuses) whitespace and quotes in a case
# path (fileName::stripInvalid): the tools then run in a symlinked alias.
_UNSAFE = re.compile(r"[\s\"']")


def foam_path(real):
    """`real` itself, or a symlink to it in the temporary folder when its path
    has characters OpenFOAM rejects."""
    if not _UNSAFE.search(real):
        return real
    base = os.path.join(tempfile.gettempdir(), f"snapfoam-{os.getuid()}")
    os.makedirs(base, exist_ok=True)
    alias = os.path.join(base, hashlib.sha256(real.encode()).hexdigest()[:16])
    if _UNSAFE.search(alias):
        raise InputError(f"{real}: the path has spaces or quotes and so has the temporary folder {base}")
    if os.path.islink(alias) and os.readlink(alias) == real:
        return alias
    tmp = alias + f".{os.getpid()}"
    if os.path.lexists(tmp):
        os.remove(tmp)
    os.symlink(real, tmp)
    os.replace(tmp, alias)
    return alias


class Context:
    """What the coupling schemes see: a flow solve and a shell step."""

    def __init__(self, case, work, apps, cfg, log):
        self.case, self.work, self.apps, self.cfg, self.log = case, work, apps, cfg, log
        self.solver = foamrun.FlowSolver(case, apps, cfg.np, cfg.meshLevel, log)
        self.moving = movingmesh.MovingMeshSolver(case, apps, cfg.np, cfg.meshLevel, cfg.maxRemeshes, log) \
            if cfg.scheme == "movingMesh" else None
        self.previous = None  # folder of the last flow solve: the mapping source
        self.shell_case = os.path.join(work, "shell")
        os.makedirs(os.path.join(self.shell_case, "constant"), exist_ok=True)
        shutil.copytree(os.path.join(case, "system"), os.path.join(self.shell_case, "system"), dirs_exist_ok=True)
        shutil.copy2(os.path.join(case, "constant", "shellProperties"), os.path.join(self.shell_case, "constant"))
        self.scale = None
        self.names = None
        self.loads = {}  # grad E(q) by state q, from the steps' startForces (load_of)

    def flow(self, q, U, tag):
        folder = os.path.join(self.work, tag)
        r = self.solver.solve(folder, q, U, self.previous)
        self.previous = folder
        res = r.data.get("initialResiduals", {})
        unmapped = "" if r.outside_planform is None else \
            f", unmapped faces {r.outside_planform} outside / {r.far_from_surface} far"

        def num(v, n=2):
            return fmt(v, n) if isinstance(v, (int, float)) else "?"
        self.log(f"    flow {tag}: U {fmt(U)} m/s, {r.iterations} iterations, drag {fmt(r.drag)} N, "
                 f"lift {fmt(r.lift)} N, residuals p {num(res.get('p'))} U {num(res.get('U'))}, window variation "
                 f"{num(r.data.get('windowVariation'))}, {r.data.get('cells', '?')} cells, "
                 f"{'mapped' if r.mapped else 'NOT mapped (' + r.map_reason + ')'}{unmapped}, {r.wall:.0f} s")
        return r

    def coupled_flow(self, q, U, tag):
        """The coupled state at U from q with the mesh moving with the shell
        (scheme movingMesh): from the previous solve's mesh and fields."""
        folder = os.path.join(self.work, tag)
        previous_record = None
        if self.previous:
            try:
                with open(os.path.join(self.previous, movingmesh.COUPLING_JSON)) as f:
                    previous_record = json.load(f)
            except (OSError, ValueError):
                previous_record = None   # not a moving-mesh solve: mapped onto a fresh mesh
        # A previous solve of another scheme: a fresh mesh, its fields mapped in
        result = self.moving.solve_coupled(folder, q, U, self.previous, previous_record)
        self.previous = result.runs[-1]["folder"]
        return result

    def shell(self, q_from, forces):
        foamrun.write_state(self.shell_case, q_from)
        out = os.path.join(self.shell_case, "step.json")
        args = ["-noUpdate", "-forces", "(" + " ".join(repr(float(f)) for f in forces) + ")",
                "-minimiser", self.cfg.minimiser, "-loadIncrements", str(self.cfg.loadIncrements)]
        step = coupling.run_shell_tool(self.apps, "shellStep", self.shell_case, args, out,
                                       ("scale", "names", "q", "snapped"))
        self.scale, self.names = step["scale"], step["names"]
        if step.get("converged") is False:
            raise coupling.CouplingError(f"shellStep did not converge: {step.get('message', '')}")
        if "startForces" in step:
            self.loads[tuple(float(v) for v in q_from)] = list(step["startForces"])
        return step

    def frozen_folds(self, q, forces, U, U_probe):
        """How close a snap is: where the branch of q would end if the flow kept
        the pattern of these forces, frozen in direction and scaled with U^2.
        The load path from q (an equilibrium of `forces`) to (U_probe / U)^2
        forces, and to zero, is followed by shellStep; the first fold on each
        gives a velocity (None where the path meets none). An estimate, named
        as such: the real pattern changes with the shape. Returns
        (above, below, error): error is the shellStep failure, if any."""
        try:
            ratio = (U_probe / U) ** 2
            up = self.shell(q, [f * ratio for f in forces])
            down = self.shell(q, [0.0] * len(q))
        except coupling.CouplingError as e:
            return None, None, failure_reason(str(e))
        above = below = None
        if up["snapped"] and up.get("snapLoadFraction") is not None:
            above = U * math.sqrt(1.0 + up["snapLoadFraction"] * (ratio - 1.0))
        if down["snapped"] and down.get("snapLoadFraction") is not None:
            below = U * math.sqrt(max(0.0, 1.0 - down["snapLoadFraction"]))
        return above, below, None

    def unloaded_start(self, q_min, which="curled"):
        """The loop's first state. The paper's clamped shell is monostable, but a
        richer ansatz or a soft root can have several stable unloaded states: the
        loop starts from the most curled one (the largest tip rotation: the shape
        the shell is released in, as in the wind tunnel), whichever the
        minimiser from q = 0 (q_min) reached. The stable states come from
        shellEquilibria: every one by the homotopy for up to 8 coordinates
        (-unloadedStates); beyond, those its tip-load study finds (Newton's
        starts and the traced path's stable crossings of F = 0), recorded as
        not exhaustive (statesExhaustive false, monostable unknown when one)."""
        names = coordinates.coordinate_names(self.case)
        tool = os.path.join(self.apps, "shellEquilibria")
        # Up to 8 coordinates every stable state by the homotopy (-unloadedStates);
        # beyond, the whole tip-load study, whose traced path also finds the
        # opened states Newton's starts miss (where it crosses F = 0 stably).
        many = len(names) > HOMOTOPY_MAX_COORDINATES
        option, result = (["-noPlot"], "thresholds.json") if many else (["-unloadedStates"], "unloadedStates.json")
        try:
            p = subprocess.run([tool, "-case", self.shell_case] + option, capture_output=True,
                               text=True, cwd=self.shell_case, env=dict(os.environ, PWD=self.shell_case))
        except OSError as e:
            raise coupling.CouplingError(f"cannot run {tool}: {e.strerror}") from None
        path = os.path.join(self.shell_case, "postProcessing", "shellEquilibria", result)
        if p.returncode != 0 or not os.path.isfile(path):
            raise coupling.CouplingError(f"shellEquilibria {' '.join(option)} (the stable unloaded states) "
                                         "failed:\n" + (p.stdout + p.stderr)[-2000:])
        with open(path) as f:
            t = json.load(f)
        if many:
            t = {"states": t.get("unloadedStableStatesFound") or [t["unloaded"]], "exhaustive": False,
                 "method": t.get("unloadedStatesMethod", "")}
        found = t["states"]
        exhaustive = bool(t["exhaustive"])
        if not found:
            raise coupling.CouplingError("shellEquilibria found no stable unloaded state")
        states = [[float(s[k]) for k in names] for s in found]
        rotation = [coordinates.tip_rotation(self.case, s) for s in states]
        pick = max if which == "curled" else min
        best = pick(range(len(states)), key=lambda i: abs(rotation[i]))
        q = q_min
        scale = max(1.0, max(abs(v) for v in q_min))
        if max(abs(a - b) for a, b in zip(states[best], q_min)) > 1e-3 * scale:
            # the minimiser's state is another stable state: polish the chosen one with shellStep
            self.log(f"velocityLoop: {len(states)} stable unloaded states (tip rotations "
                     f"{', '.join(f'{math.degrees(r):.1f}' for r in rotation)} deg); the loop starts from the "
                     f"{'most curled' if which == 'curled' else 'flattest'} ({math.degrees(rotation[best]):.1f} deg), "
                     "not the one reached from q = 0")
            q = self.shell(states[best], [0.0] * len(q_min))["q"]
        return {"q": q, "stableUnloadedStates": states,
                "tipRotations_deg": [math.degrees(r) for r in rotation],
                # monostable only when the search was exhaustive (up to 8
                # coordinates); beyond, the states Newton's starts reached
                "monostable": (len(states) == 1) if exhaustive else (False if len(states) > 1 else None),
                "statesExhaustive": exhaustive, "statesMethod": t["method"],
                "start": which,
                "choice": "the most curled stable unloaded state (largest tip rotation)" if which == "curled"
                          else "the flattest stable unloaded state (smallest tip rotation; --start flattest)"}

    def load_of(self, q):
        """The generalised forces q is in equilibrium with, grad E(q): shellStep's
        startForces of any step from q (kept from every step; a step to zero
        load only for a state no step has started from yet)."""
        key = tuple(float(v) for v in q)
        if key not in self.loads:
            self.shell(q, [0.0] * len(q))
        return list(self.loads[key])

    def shape(self, q, target):
        """VTK of shape q (ParaView), written by shellSurface in the shell case."""
        foamrun.write_state(self.shell_case, q)
        src = os.path.join(self.shell_case, "constant", "triSurface", "shell.vtp")
        if os.path.exists(src):
            os.remove(src)
        tool = os.path.join(self.apps, "shellSurface")
        try:
            p = subprocess.run([tool, "-case", self.shell_case], capture_output=True, text=True,
                               cwd=self.shell_case, env=dict(os.environ, PWD=self.shell_case))
        except OSError as e:
            raise coupling.CouplingError(f"cannot run {tool}: {e.strerror}") from None
        if p.returncode != 0 or not os.path.isfile(src):
            raise coupling.CouplingError("shellSurface failed:\n" + (p.stdout + p.stderr)[-2000:])
        shutil.copy2(src, target + ".tmp")
        os.replace(target + ".tmp", target)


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


def step_line(index, total, U, direction, out, branch, wall, eta):
    its = sum(s["iterations"] for s in out.solves)
    status = {"single": "", "converged": f" consistent (residual {fmt(out.residual, 2)})",
              "stalled": f" NOT CONVERGED: STALLED (residual {fmt(out.residual, 2)})",
              "capped": f" NOT CONVERGED: iteration cap (residual {fmt(out.residual, 2)}, still decreasing)"}[out.end]
    if out.spread:
        status += f", drag {fmt(out.spread['drag'][0])}..{fmt(out.spread['drag'][1])} N"
    outside = [s["outsidePlanform"] for s in out.solves if s.get("outsidePlanform") is not None]
    far = [s["farFromSurface"] for s in out.solves if s.get("farFromSurface") is not None]
    faces = f" unmapped faces {max(outside)}/{max(far)}" if outside else ""
    unmapped_starts = sum(1 for s in out.solves if "mapFields failed" in s.get("mapReason", ""))
    maps = f" mapFields FAILED x{unmapped_starts}" if unmapped_starts else ""
    retries = sum(1 for s in out.solves if s.get("attempt", 1) > 1)
    maps += f" safe-settings RETRY x{retries}" if retries else ""
    snap = f" SNAP (pass {out.snap_pass})" if out.snapped else ""
    if out.remeshes is not None:
        maps += f" remeshes {out.remeshes}" + ("" if out.coupled_end in (None, "converged") else f" ({out.coupled_end})")
    drag = out.flow.drag if out.flow else 0.0
    lift = out.flow.lift if out.flow else 0.0
    return (f"[{index + 1}/{total}] U {fmt(U)} m/s {direction:4s} {out.scheme} solves {len(out.solves)} its {its}"
            f"{status} drag {fmt(drag)} N lift {fmt(lift)} N q ({', '.join(fmt(v) for v in out.q)}){snap}"
            f" branch {branch}{faces}{maps}  {wall:.0f} s, ETA {eta / 60:.1f} min")


def draw(rec, out_dir, log):
    """loop.png from the outputs. A failure does not lose a finished step: the
    loop goes on, loop.json records it (plotError) and a loop.png of fewer
    steps is removed, so that no figure older than the record stands; the run
    then ends with exit status 3 (plot_status). Returns the error or None."""
    try:
        plot.plot_loop(out_dir)
        error = None
    except Exception as e:  # whatever matplotlib raises: the steps are kept
        error = f"{type(e).__name__}: {e}"
        log(f"velocityLoop: warning: plot failed: {error}")
        png = os.path.join(out_dir, "loop.png")
        if os.path.exists(png):
            os.remove(png)
    if error != rec.extras.get("plotError"):
        if error:
            rec.extras["plotError"] = error
        else:
            rec.extras.pop("plotError", None)
        rec.write_outputs()
    return error


def plot_status(plot_error, rec, log):
    """The exit status of a run whose steps are done: 0, or 3 when loop.png
    could not be drawn (the record and the other outputs are complete)."""
    if not plot_error:
        return 0
    log(f"velocityLoop: loop.png could NOT be drawn ({plot_error}; loop.json plotError); the steps are kept in "
        f"{rec.path}: fix the plot and run again to draw it")
    return 3


def error_bars(case, log):
    """The error model's bars for the case's settings (loop.json errorBars),
    and a warning when system/accuracy asks for other settings."""
    try:
        tables = errorbudget.Tables()
        bars = errorbudget.error_bars(case, tables)
    except (errorbudget.BudgetError, foamdict.DictError, OSError, KeyError, ValueError) as e:
        return {"errors": None, "reason": str(e)}
    e = bars["errors"]
    log("velocityLoop: error bars of these settings (error model, docs/benchmarks.md): " + ", ".join(
        f"{k} {'unknown' if v is None else (f'{v:.2g} m/s' if k == 'snapVelocity' else f'{100 * v:.2g}%')}"
        for k, v in e.items()))
    try:
        budget = errorbudget.read_accuracy(case)
        if budget:
            chosen, _, unmet = errorbudget.choose(tables, budget, bars["settings"])
            differ = [k for k in errorbudget.KNOBS if chosen.get(k) != bars["settings"].get(k)]
            if differ:
                log(f"velocityLoop: warning: system/accuracy asks for other settings ({', '.join(differ)}): "
                    "run scripts/chooseSettings.py --write in the case")
            bars["budget"], bars["budgetUnmet"] = budget, unmet
    except (errorbudget.BudgetError, foamdict.DictError) as err:
        log(f"velocityLoop: warning: system/accuracy: {err}")
    return {"errors": e, "settings": bars["settings"], "predictedWall_s": bars["predictedWall_s"],
            "source": bars["source"], **{k: bars[k] for k in ("budget", "budgetUnmet") if k in bars}}


def parse_args(argv):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("case", nargs="?", default=".")
    ap.add_argument("--np", type=integer_at_least(1, "must be at least 1"), help="processes per flow solve (overrides the dictionary)")
    ap.add_argument("--fresh", action="store_true", help="discard the record and start again")
    ap.add_argument("--start", choices=("curled", "flattest"), default="curled",
                    help="which stable unloaded state the loop starts from when there are several (default: the "
                         "most curled, as the shell is released in the tunnel; flattest: the opened one)")
    ap.add_argument("--max-steps", type=integer_at_least(0, "must not be negative"), help="stop after this many new steps (the rest resumes later)")
    ap.add_argument("--apps", default=os.path.join(os.environ.get("SNAPFOAM_BUILD_DIR", "build"), "apps"))
    return ap.parse_args(argv)


def main(argv=None):
    a = parse_args(argv)
    case = os.path.abspath(a.case)
    apps = os.path.abspath(a.apps)

    def log(msg):
        print(msg, flush=True)

    # -- inputs: all checked before anything runs --------------------------------
    if not os.path.isdir(case):
        raise InputError(f"case directory {case} does not exist")
    try:
        cfg = LoopConfig(case)
        foamrun.FlowConditions(case)
        names = coordinates.coordinate_names(case)
        errorbudget.read_accuracy(case)  # a bad system/accuracy is an input error, before anything runs
        fingerprint = cfg.fingerprint()
    except foamdict.DictError as e:
        raise InputError(str(e)) from None
    if a.np is not None:
        cfg.np = a.np
    tools = {}
    # every tool the scheme runs, before anything runs (hashed: a rebuild during a record is reported)
    for tool in ("shellStep", "shellSurface", "shellEquilibria", "shellScaleFields", "shellCouplingUpdate") + (
            ("shellSimpleFoam",) if cfg.scheme == "movingMesh" else ()):
        path = os.path.join(apps, tool)
        if not os.access(path, os.X_OK):
            raise InputError(f"no {path}: run ./Allwmake first")
        tools[tool] = sha256_file(path)

    out_dir = os.path.join(case, "postProcessing", "loop")
    work_real = os.path.join(case, "loopWork")
    lock = Lock(os.path.join(case, "postProcessing", "loop.lock"))
    try:
        note = lock.acquire()
    except LockBusy as e:
        raise InputError(str(e)) from None
    except OSError as e:
        raise InputError(f"cannot create the lock {lock.path}: {e.strerror}") from None
    try:
        if note:
            log(f"velocityLoop: {note}")
        if a.fresh:
            shutil.rmtree(out_dir, ignore_errors=True)
            shutil.rmtree(work_real, ignore_errors=True)
        try:
            rec = record.Record(out_dir, fingerprint, names, cfg.scheme, tools)
            rec.load(LoopConfig.changed_inputs)
        except record.RecordError as e:
            raise InputError(str(e)) from None
        except OSError as e:
            raise InputError(f"cannot read or write {out_dir}: {e.strerror}") from None
        for w in rec.warnings:
            log(f"velocityLoop: warning: {w}")
        rec.extras["errorBars"] = error_bars(case, log)
        os.makedirs(work_real, exist_ok=True)
        return run(a, case, foam_path(work_real), apps, cfg, rec, out_dir, log)
    finally:
        lock.release()


def run(a, case, work, apps, cfg, rec, out_dir, log):
    ctx = Context(case, work, apps, cfg, log)
    scheme = coupling.SCHEMES[cfg.scheme](ctx, cfg)
    n = len(rec.names)
    done = len(rec.steps)
    try:
        if rec.start is None:
            first = ctx.shell([0.0] * n, [0.0] * n)
            if first["names"] != rec.names:
                raise coupling.CouplingError(f"shellStep's coordinates {first['names']} are not those of "
                                             f"constant/shellProperties kinematics {rec.names}")
            rec.start = ctx.unloaded_start(first["q"], a.start)
            rec.save()  # a resume does not search the unloaded states again
    except coupling.CouplingError as e:
        log(f"velocityLoop: the unloaded state FAILED: {e}")
        return 1
    if rec.start.get("start", "curled") != a.start:
        log(f"velocityLoop: the record started from the {rec.start.get('start', 'curled')} unloaded state, not "
            f"--start {a.start}: run with --start {rec.start.get('start', 'curled')} to resume, or --fresh")
        return 2
    q0 = rec.start["q"]
    if done:
        total = done + schedule.remaining_estimate(cfg, rec.steps)
        log(f"velocityLoop: resuming after {done} finished steps (of {'' if cfg.schedule_kind == 'uniform' else 'about '}"
            f"{total}{f', and {len(rec.probes)} probes' if rec.probes else ''})")
        last = rec.steps[-1]
        q, branch = last["q"], last["branch"]
        # the mapping source: the flow solved last (a probe recorded after the last step, or that step)
        last_flow = (rec.probes[-1] if rec.probes and rec.probes[-1]["afterStep"] == done else last).get("flowDir")
        if last_flow and os.path.isdir(os.path.join(work, last_flow)):
            ctx.previous = os.path.join(work, last_flow)
    else:
        q, branch = q0, 0
    accepted_flow = os.path.join(work, rec.steps[-1]["flowDir"]) if done and rec.steps[-1].get("flowDir") else None
    planned = schedule.remaining_estimate(cfg, [])
    what = f"{planned} velocities" if cfg.schedule_kind == "uniform" else \
        f"adaptive schedule (about {planned} velocities at the nominal steps, snaps bisected to " \
        f"{cfg.snapResolution:g} m/s)"
    lag = f" (lagSnaps {cfg.lagSnaps})" if cfg.scheme == "lagged" else ""
    log(f"velocityLoop: {what}, scheme {cfg.scheme}{lag}, mesh {cfg.meshLevel}, np {cfg.np}; "
        f"unloaded q = ({', '.join(fmt(v) for v in q0)})")

    session_walls = []
    new_steps = 0
    plot_error = None
    while True:
        action = schedule.next_action(cfg, rec.steps, rec.probes)
        if action is None:
            break
        if len(rec.steps) + len(rec.probes) >= MAX_VELOCITIES:
            log(f"velocityLoop: {len(rec.steps)} steps and {len(rec.probes)} probes, the most one loop may solve "
                f"({MAX_VELOCITIES}); the record is kept: widen snapResolution or step")
            return 1
        if a.max_steps is not None and new_steps >= a.max_steps:
            log(f"velocityLoop: stopped after {new_steps} new steps (--max-steps); run again to resume")
            return plot_status(plot_error, rec, log)
        if action.kind == "promote":
            promoted = dict(rec.probes[action.probe], step=len(rec.steps), promotedFromProbe=action.probe)
            for k in ("afterStep", "probe"):
                promoted.pop(k, None)
            rec.probes[action.probe]["promotedToStep"] = len(rec.steps)
            rec.steps.append(promoted)
            rec.save()
            q, branch = promoted["q"], promoted["branch"]
            if promoted.get("flowDir"):
                ctx.previous = accepted_flow = os.path.join(work, promoted["flowDir"])
            log(f"velocityLoop: probe {action.probe} at U {fmt(action.U)} m/s accepted as the snap "
                f"({action.reason}); branch {branch}")
            continue
        U, direction = action.U, action.direction
        index = len(rec.steps)
        t0 = time.time()
        # flow folders: one per solve (the adaptive schedule's probes have their own)
        tag = f"step{index:03d}" if cfg.schedule_kind == "uniform" else f"run{index + len(rec.probes):03d}"
        if action.reason.startswith("bisection") and accepted_flow:
            ctx.previous = accepted_flow  # map from the accepted state's flow, not the snapped probe's
        try:
            if U == 0.0:
                out = coupling.Outcome(cfg.scheme)
                step = ctx.shell(q, [0.0] * n)
                out.q, out.consistent, out.snapped = step["q"], True, bool(step["snapped"])
                out.snap_pass = 0 if out.snapped else None
                drag = lift = side = 0.0
                forces = [0.0] * n
            else:
                out = scheme.advance(U, q, tag)
                drag, lift, side, forces = out.flow.drag, out.flow.lift, out.flow.side, out.flow.forces
            accepted = schedule.accept_or_probe(cfg, rec.steps, out.snapped, U)
            shape = f"step{index:03d}.vtp" if accepted else f"probe{len(rec.probes):03d}.vtp"
            ctx.shape(out.q, os.path.join(out_dir, "shapes", shape))
        except (foamrun.StageError, coupling.CouplingError) as e:
            log(f"velocityLoop: step {index} at U = {U} m/s FAILED: {e}")
            kept = len(rec.steps)
            where = f"are kept in {rec.path}" if kept else "were finished"
            log(f"velocityLoop: {kept} finished steps {where}; fix and run again to resume")
            return 1
        fold_above = fold_below = fold_error = None
        if U > 0.0:
            fold_above, fold_below, fold_error = ctx.frozen_folds(out.q, forces, U, 2.0 * cfg.Umax)
            if fold_error:
                log(f"velocityLoop: warning: step {index}: no frozen-direction fold estimate ({fold_error}); "
                    "recorded as such")
        wall = time.time() - t0
        entry = {"step": index, "U": U, "direction": direction, "scheme": cfg.scheme, "q": out.q,
                 "qFlow": out.q_flow, "drag": drag, "lift": lift, "side": side, "forces": forces,
                 "branch": 1 - branch if out.snapped else branch, "snapped": out.snapped,
                 "snapPass": out.snap_pass, "snapEvents": out.snap_events,
                 "consistent": out.consistent, "converged": out.converged, "stalled": out.stalled,
                 "fixedPointEnd": out.end, "coupledEnd": out.coupled_end, "remeshes": out.remeshes,
                 "residual": out.residual, "residuals": out.residuals,
                 "spread": out.spread, "solves": out.solves, "wall": wall, "shape": shape,
                 "frozenFoldAbove": fold_above, "frozenFoldBelow": fold_below,
                 "frozenFoldError": fold_error, "scheduleReason": action.reason,
                 "flowDir": os.path.basename(ctx.previous) if ctx.previous else None}
        if accepted:
            rec.steps.append(entry)
            branch = entry["branch"]
            q = out.q  # the next step starts from this equilibrium (quasi-static)
            accepted_flow = ctx.previous
        else:
            entry.update(probe=len(rec.probes), afterStep=len(rec.steps))
            rec.probes.append(entry)
        rec.save()
        plot_error = draw(rec, out_dir, log)
        bounds = {os.path.join(work, rec.probes[k]["flowDir"])
                  for k in schedule.active_probes(rec.steps, rec.probes, direction) if rec.probes[k].get("flowDir")}
        prune(work, {ctx.previous, accepted_flow} | bounds)
        new_steps += 1
        session_walls.append(wall)
        left = schedule.remaining_estimate(cfg, rec.steps)
        total = len(rec.steps) + left
        eta = left * sum(session_walls) / len(session_walls)
        margin = ""
        if fold_above is not None or fold_below is not None:
            margin = " frozen-direction fold " + ", ".join(
                f"{what} {fmt(v)} m/s" for what, v in (("above", fold_above), ("below", fold_below)) if v is not None)
        line = step_line(index, total, U, direction, out, entry["branch"], wall, eta) + margin
        if not accepted:
            line = f"probe {entry['probe']}: snapped over more than snapResolution {cfg.snapResolution:g} m/s, " \
                   f"kept as a probe; bisecting. {line}"
        log(line)
        if not out.converged:
            log(f"velocityLoop: warning: step {index} at U = {U} m/s is not converged ({out.end}); recorded with "
                f"converged false and its spread as the error bar; the loop goes on")

    # Also after a resume with nothing left to run (killed after the record
    # was written but before the outputs were).
    rec.write_outputs()
    plot_error = draw(rec, out_dir, log)
    summary = rec.summary()

    def snap(key, bracket, when):
        if summary[key] is None:
            return f"no {when}"
        lo, hi = summary[bracket]
        return f"{when} at {summary[key]} m/s (between {lo} and {hi})"

    log(f"velocityLoop: done ({cfg.scheme}): {snap('snapThroughVelocity', 'snapThroughBracket', 'snap-through')}, "
        f"{snap('snapBackVelocity', 'snapBackBracket', 'snap-back')} up to {cfg.Umax} m/s; "
        f"{summary['flowSolves']} flow solves, {summary['wall_s']} s of steps")
    bad = summary["notConverged"]
    if bad:
        log(f"velocityLoop: {len(bad)} steps NOT converged: "
            + ", ".join(f"{b['U']} m/s {b['direction']} ({b['end']}, residual {fmt(b['residual'], 2)})" for b in bad))
    log(f"velocityLoop: outputs in {out_dir}: loop.csv, solves.csv, loop.json, "
        f"{'' if plot_error else 'loop.png, '}shapes.pvd")
    return plot_status(plot_error, rec, log)


if __name__ == "__main__":
    try:
        sys.exit(main())
    except InputError as e:
        sys.exit(print(f"velocityLoop: {e}", file=sys.stderr) or 2)
    except KeyboardInterrupt:
        sys.exit(print("velocityLoop: interrupted; the finished steps are kept (run again to resume)",
                       file=sys.stderr) or 130)
