#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Checks of the velocity loop driver (scripts/velocityLoop.py) on the tiny
case tests/foamCoupling/loopCase (0 -> 2 -> 0 m/s in steps of 1 m/s: three
laminar flow solves of about 6k cells and one unloaded step, ~10 s).

Usage: velocityLoopTest.py <check> --work DIR --apps BUILD/apps --lib BUILD/src/foamCoupling

  run           the loop finishes: exit 0, one loop.csv row per velocity of the
                schedule, loop.json finished, drag up at 2 m/s > drag up at 1 m/s,
                every solve's inlet k = 1.5 (I U)^2 from system/flowConditions' I,
                every step starts from the previous step's shape (lagged scheme),
                the shell moves measurably, shapes/*.vtp + shapes.pvd, loop.png
  resume        --max-steps 1, then again: "resuming after 1 finished steps",
                finished, the first step's record unchanged (JSON-equal)
  kill          SIGKILL of the process group while the second step runs; the
                restart resumes after the finished step and finishes
  meshFailure   a failing snappyHexMesh first on PATH after one good step: exit 1,
                "snappyHexMesh failed" and the log path named, the finished step
                kept; removed, the loop resumes and finishes
  mapFailure    a failing mapFields: uniform starts, the loop finishes, solves.csv
                mapped 0 / mapReason, loop.csv mapFieldsFailures, loop.json
  notConverged  endTime 3 (shellForces cannot converge): exit != 0, "not converged"
  missingKey    Umax deleted from system/velocityLoop: exit != 0,
                "missing entry 'Umax'", nothing run
  faults        fixedPoint loop SIGKILLed at 5 moments in a row, resumed after each:
                the record equals an uninterrupted run's, bit for bit
  faultsMovingMesh  the same for the default combination (movingMesh, adaptive):
                kills also inside shellSimpleFoam (fresh and moved mesh) and while
                mapping onto the moved mesh
  fixedPoint    scheme fixedPoint to the end: consistent steps, scheme columns
  stall         tolerance 1e-9: not converged, stalled/capped by the documented
                rule, best pass and spread reported, the loop goes on
  decompose     decomposeParDict for np 1, 2, 3 + decomposePar; a step with --np 3
  fingerprint   each input (a list written here: controlDict, fvSolution, snappyHexMeshDict,
                flowConditions, shellProperties, shellCoupling, dynamicMeshDict, ...) changed
                refuses the resume naming that file alone; --np may change
  corrupt       half-written / altered / empty progress.json refused with --fresh advice
  lock          a second loop refuses naming the first's pid; a stale lock is taken over
  spaces        the loop in a case path with spaces and quotes (lagged and movingMesh)
  safeRetry     checkMesh fails once: redone with the safe settings and counted
                (solves.csv attempt; loop.csv and loop.json safeRetries)
  plotFailure   a failing plot: steps kept, loop.json plotError, exit 3; fixed: drawn, 0
  aileronDefault  cases/aileron/system/velocityLoop by the driver's reader: a
                consistent scheme (fixedPoint or movingMesh), not lagged
  coupling      the schemes on a scripted context (no tools): a snap on pass 2 (recorded),
                stall, cap, divergence, lagged re-solve
  tools         every tool the coupled checks need is there (a missing one fails)
  curledStart   a shell with two stable unloaded states starts from the most curled
                one (homotopy), with --start flattest from the other (and a resume
                without it is refused); the paper's three terms are recorded monostable
  manyCoordinatesStart  9 coordinates (beyond the homotopy): the states of the
                tip-load study, not exhaustive; --start flattest at the opened one

Each check works in a fresh copy of the case in WORK/<check>; exit 0 on success,
1 with the reason (and the driver's output) on failure.
"""
import argparse
import csv
import glob
import json
import math
import os
import re
import shutil
import signal
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
TEMPLATE = os.path.join(HERE, "loopCase")
DRIVER = os.path.join(HERE, "..", "..", "scripts", "velocityLoop.py")
PYTHON = "/usr/bin/python3"
RUN_TIMEOUT = 240  # s, one driver run (the whole loop takes ~10 s)

# The schedule of loopCase/system/velocityLoop (Umax 2, step 1), written out
# independently of the driver's LoopConfig.schedule.
SCHEDULE = [(1.0, "up"), (2.0, "up"), (1.0, "down"), (0.0, "down")]


class Failure(Exception):
    pass


def tool_environment(lib):
    """The environment the coupled tools need (what scripts/environment.sh
    sets), with the function object's library folder `lib` on the loader path."""
    env = dict(os.environ)
    lib = os.path.abspath(lib)
    env["LD_LIBRARY_PATH"] = lib + (":" + env["LD_LIBRARY_PATH"] if env.get("LD_LIBRARY_PATH") else "")
    env.setdefault("WM_PROJECT_DIR", "/usr/share/openfoam")
    env.setdefault("OMPI_ALLOW_RUN_AS_ROOT", "1")
    env.setdefault("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
    return env


def check(condition, message, output=None):
    if not condition:
        if output is not None:
            message += "\n--- driver output (tail) ---\n" + "\n".join(output.splitlines()[-40:])
        raise Failure(message)


class Loop:
    """A fresh copy of the case in WORK/<name> and the driver run on it."""

    def __init__(self, args, name, folder=None, template=TEMPLATE):
        self.name = name
        self.case = os.path.join(os.path.abspath(args.work), folder or name)
        self.apps = os.path.abspath(args.apps)
        if os.path.isdir(self.case):
            shutil.rmtree(self.case)
        os.makedirs(os.path.dirname(self.case), exist_ok=True)
        shutil.copytree(template, self.case)
        self.env = tool_environment(args.lib)
        self.env["PWD"] = self.case
        self.out = os.path.join(self.case, "postProcessing", "loop")
        self.runs = 0

    def command(self, *extra):
        return [PYTHON, DRIVER, self.case, "--apps", self.apps] + list(extra)

    def run(self, *extra, timeout=RUN_TIMEOUT):
        """(exit status, stdout + stderr) of one driver run."""
        self.runs += 1
        t0 = time.time()
        try:
            p = subprocess.run(self.command(*extra), cwd=self.case, env=self.env, stdout=subprocess.PIPE,
                               stderr=subprocess.STDOUT, text=True, timeout=timeout)
        except subprocess.TimeoutExpired as e:
            raise Failure(f"the driver did not end within {timeout} s:\n{e.output or ''}")
        print(f"--- run {self.runs} ({' '.join(extra) or 'no options'}): exit {p.returncode}, "
              f"{time.time() - t0:.1f} s", flush=True)
        print(p.stdout, flush=True)
        if "Traceback" in p.stdout:
            raise Failure("the driver printed a traceback:\n" + p.stdout[-3000:])
        return p.returncode, p.stdout

    def start(self, *extra, log=None):
        """The driver in the background (its own process group)."""
        return subprocess.Popen(self.command(*extra), cwd=self.case, env=self.env, stdout=log or subprocess.DEVNULL,
                                stderr=subprocess.STDOUT, start_new_session=True)

    def edit(self, rel, pattern, replacement):
        path = os.path.join(self.case, rel)
        with open(path) as f:
            text = f.read()
        new, n = re.subn(pattern, replacement, text, flags=re.M)
        check(n == 1, f"could not edit {path}: {pattern!r} matched {n} times")
        with open(path, "w") as f:
            f.write(new)

    def progress(self):
        path = os.path.join(self.out, "progress.json")
        check(os.path.isfile(path), f"no {path}")
        with open(path) as f:
            return json.load(f)

    def rows(self):
        path = os.path.join(self.out, "loop.csv")
        check(os.path.isfile(path), f"no {path}")
        with open(path) as f:
            return list(csv.DictReader(f))

    def summary(self):
        path = os.path.join(self.out, "loop.json")
        check(os.path.isfile(path), f"no {path}")
        with open(path) as f:
            return json.load(f)


def check_finished(loop, output):
    """The outputs of a loop that ran to the end."""
    rows = loop.rows()
    check(len(rows) == len(SCHEDULE), f"loop.csv has {len(rows)} rows, the schedule {len(SCHEDULE)} velocities",
          output)
    got = [(float(r["U_m_s"]), r["direction"]) for r in rows]
    check(got == SCHEDULE, f"loop.csv velocities {got}, expected {SCHEDULE}", output)
    check([int(r["step"]) for r in rows] == list(range(len(SCHEDULE))),
          f"loop.csv steps {[r['step'] for r in rows]} are not 0..{len(SCHEDULE) - 1}", output)
    check(all(int(r["converged"]) == 1 for r in rows), "a step is not marked converged", output)
    summary = loop.summary()
    check(summary.get("finished") is True, f"loop.json: finished = {summary.get('finished')!r}", output)
    check(summary.get("steps") == len(SCHEDULE), f"loop.json: steps = {summary.get('steps')!r}", output)
    steps = loop.progress()["steps"]
    check(len(steps) == len(SCHEDULE), f"progress.json has {len(steps)} steps", output)
    return rows, summary, steps


INTENSITY = 0.037   # written into the case's system/flowConditions by the run check (the file says 0.1)


def do_run(args):
    loop = Loop(args, "run")
    loop.edit("system/flowConditions", r"^intensity\s+[^;]+;", f"intensity {INTENSITY};")
    t0 = time.time()
    status, output = loop.run()
    check(status == 0, f"the loop exited with {status}", output)
    rows, summary, steps = check_finished(loop, output)
    print(f"loop: {time.time() - t0:.1f} s, {summary['flowSolves']} flow solves")

    # Drag grows with the velocity on the way up
    up = {float(r["U_m_s"]): float(r["drag_N"]) for r in rows if r["direction"] == "up"}
    check(up[2.0] > up[1.0] > 0, f"drag on the way up: {up[1.0]} N at 1 m/s, {up[2.0]} N at 2 m/s", output)
    check(summary["flowSolves"] == 3, f"{summary['flowSolves']} flow solves, expected 3 (U = 0 needs none)")

    # Quasi-static: each step starts from the previous equilibrium (the lagged
    # scheme solves the flow around it), the first from the unloaded state.
    progress = loop.progress()
    q0 = progress["start"]["q"]
    previous = q0
    for s in steps:
        if s["solves"]:
            check(s["solves"][0]["q"] == previous,
                  f"step {s['step']} solved the flow around {s['solves'][0]['q']}, not around the previous "
                  f"equilibrium {previous}")
            check(s["qFlow"] == previous, f"step {s['step']}: qFlow {s['qFlow']} != previous q {previous}")
        previous = s["q"]
    # The flow moves the shell measurably, and the unloaded end is the start again
    q_at_2 = steps[1]["q"]
    rel = abs(q_at_2[0] - q0[0]) / abs(q0[0])
    check(rel > 5e-3, f"q1 moved by only {rel:.2e} (relative) at 2 m/s: {q0[0]} -> {q_at_2[0]}")
    end = steps[-1]["q"]
    check(all(abs(a - b) <= 1e-6 * max(1.0, abs(b)) for a, b in zip(end, q0)),
          f"the unloaded end state {end} is not the unloaded start state {q0}")
    print(f"q1: {q0[0]:.5g} unloaded, {q_at_2[0]:.5g} at 2 m/s ({100 * rel:.2f} %)")

    # Shapes and the plot
    for s in steps:
        vtp = os.path.join(loop.out, "shapes", s["shape"])
        check(os.path.isfile(vtp) and os.path.getsize(vtp) > 0, f"no shape {vtp}")
        with open(vtp, errors="replace") as f:
            check("<VTKFile" in f.read(2000), f"{vtp} is not a VTK XML file")
    pvd = os.path.join(loop.out, "shapes.pvd")
    check(os.path.isfile(pvd), f"no {pvd}")
    with open(pvd) as f:
        text = f.read()
    listed = re.findall(r'file="([^"]+)"', text)
    check(listed == [f"shapes/{s['shape']}" for s in steps], f"shapes.pvd lists {listed}")
    png = os.path.join(loop.out, "loop.png")
    check(os.path.isfile(png), f"no {png}", output)
    with open(png, "rb") as f:
        check(f.read(8) == b"\x89PNG\r\n\x1a\n", f"{png} is not a PNG")
    check("warning: plot failed" not in output, "the plot failed", output)

    # The inlet turbulence of each solve comes from the case's system/flowConditions:
    # k = 3/2 (I U)^2 with the intensity set above, epsilon = (2/3 k)^1.5 / LyRef
    for s in steps:
        for x in s["solves"]:
            with open(os.path.join(loop.case, "loopWork", x["tag"], "system", "flowConditions")) as f:
                text = f.read()
            written = {k: float(re.search(rf"^{k}\s+([^;\s]+);", text, re.M).group(1))
                       for k in ("Uinf", "kInlet", "epsilonInlet")}
            k = 1.5 * (INTENSITY * s["U"]) ** 2
            want = {"Uinf": s["U"], "kInlet": k, "epsilonInlet": (2.0 / 3.0 * k) ** 1.5 / 0.05}
            for key, v in want.items():
                check(abs(written[key] - v) <= 1e-12 * abs(v),
                      f"solve {x['tag']} at {s['U']} m/s: {key} {written[key]!r} written, {v!r} from intensity "
                      f"{INTENSITY} (system/flowConditions)")
    print(f"inlet: kInlet 1.5 (I U)^2 with I = {INTENSITY} in every solve's system/flowConditions")


def do_resume(args):
    loop = Loop(args, "resume")
    status, output = loop.run("--max-steps", "1")
    check(status == 0, f"--max-steps 1 exited with {status}", output)
    check("stopped after 1 new steps" in output, "no 'stopped after 1 new steps'", output)
    first = loop.progress()
    check(len(first["steps"]) == 1, f"progress.json has {len(first['steps'])} steps after --max-steps 1", output)
    check(loop.summary()["finished"] is False, "loop.json says finished after one step", output)
    saved = json.loads(json.dumps(first["steps"][0]))

    status, output = loop.run()
    check(status == 0, f"the resumed loop exited with {status}", output)
    check("resuming after 1 finished steps" in output, "no 'resuming after 1 finished steps'", output)
    _, _, steps = check_finished(loop, output)
    check(steps[0] == saved, f"the first step's record changed on resume:\nbefore {saved}\nafter  {steps[0]}")
    check(loop.progress()["start"] == first["start"], "the start record changed on resume")
    # The resumed step 1 starts from the recorded equilibrium of step 0
    check(steps[1]["solves"][0]["q"] == saved["q"], "step 1 did not start from step 0's recorded shape")


def do_kill(args):
    loop = Loop(args, "kill")
    log_path = os.path.join(os.path.abspath(args.work), "kill.log")
    t0 = time.time()
    with open(log_path, "w") as log:
        p = subprocess.Popen(loop.command(), cwd=loop.case, env=loop.env, stdout=log, stderr=subprocess.STDOUT,
                             start_new_session=True)
        try:
            pattern = os.path.join(loop.case, "loopWork", "step001*")
            while not glob.glob(pattern):
                check(p.poll() is None, f"the loop ended (exit {p.returncode}) before step 1 started",
                      open(log_path).read())
                check(time.time() - t0 < RUN_TIMEOUT, "step 1 did not start", open(log_path).read())
                time.sleep(0.05)
            time.sleep(0.3)  # inside step 1's meshing or solve (it takes ~2 s)
            check(p.poll() is None, "the loop ended before the kill", open(log_path).read())
        finally:
            if p.poll() is None:
                os.killpg(p.pid, signal.SIGKILL)
            p.wait()
    # Nothing of the group (OpenFOAM children) survives, within 5 s
    kill_group(p, polls=100)
    killed_output = open(log_path).read()
    print(f"--- killed run (SIGKILL after {time.time() - t0:.1f} s, exit {p.returncode}):\n{killed_output}")
    check(p.returncode == -signal.SIGKILL, f"the loop was not killed (exit {p.returncode})", killed_output)
    before = loop.progress()
    n = len(before["steps"])
    check(n == 1, f"{n} finished steps recorded at the kill in step 1 (expected 1)", killed_output)

    status, output = loop.run()
    check(status == 0, f"the restarted loop exited with {status}", output)
    check(f"resuming after {n} finished steps" in output, f"no 'resuming after {n} finished steps'", output)
    _, _, steps = check_finished(loop, output)
    check(steps[:n] == before["steps"], "the steps finished before the kill changed on restart")


def fake_tool(loop, name, message):
    """A failing `name` first on the PATH of the loop's runs (an injected
    fault of the tool, not a change of the case's inputs)."""
    folder = os.path.join(os.path.dirname(loop.case), loop.name + ".fakebin")
    os.makedirs(folder, exist_ok=True)
    path = os.path.join(folder, name)
    with open(path, "w") as f:
        f.write(f"#!/bin/sh\necho '--> FOAM FATAL ERROR: {message}'\nexit 1\n")
    os.chmod(path, 0o755)
    loop.env["PATH"] = folder + os.pathsep + loop.env.get("PATH", "")
    return folder


def do_mesh_failure(args):
    loop = Loop(args, "meshFailure")
    status, output = loop.run("--max-steps", "1")
    check(status == 0, f"the first step exited with {status}", output)
    kept = loop.progress()["steps"]
    check(len(kept) == 1, f"{len(kept)} steps after --max-steps 1", output)

    # snappyHexMesh fails (a fake one on PATH: the case's inputs stay as they were)
    fake = fake_tool(loop, "snappyHexMesh", "injected meshing failure (velocityLoopTest meshFailure)")
    status, output = loop.run()
    check(status == 1, f"the loop with a failing snappyHexMesh exited with {status}, not 1", output)
    check("resuming after 1 finished steps" in output, "no 'resuming after 1 finished steps'", output)
    check("snappyHexMesh failed" in output, "the message does not name the failing stage snappyHexMesh", output)
    check("Traceback" not in output, "a traceback", output)
    logs = re.findall(r"\(log: ([^)\s]*log\.snappyHexMesh)\)", output)
    check(logs, "the message does not name the snappyHexMesh log", output)
    check(all(os.path.isfile(x) for x in logs), f"the named log {logs[0]} does not exist", output)
    check("step 1 at U = 2.0 m/s FAILED" in output, "the failing step and velocity are not named", output)
    check(loop.progress()["steps"] == kept, "the finished step was not kept unchanged", output)
    check(len(loop.rows()) == 1, "loop.csv lost or gained rows", output)
    with open(logs[0], errors="replace") as f:
        check("injected meshing failure" in f.read(), f"{logs[0]} does not show the tool's message")

    # Fixed, the loop resumes there and finishes
    loop.env["PATH"] = loop.env["PATH"].replace(fake + os.pathsep, "", 1)
    status, output = loop.run()
    check(status == 0, f"the loop after the fix exited with {status}", output)
    check("resuming after 1 finished steps" in output, "no 'resuming after 1 finished steps' after the fix", output)
    _, _, steps = check_finished(loop, output)
    check(steps[0] == kept[0], "the kept step changed")


def do_map_failure(args):
    """mapFields fails: the solves start from uniform fields, the loop
    finishes, and the record says which solves were not mapped and why."""
    loop = Loop(args, "mapFailure")
    fake_tool(loop, "mapFields", "injected mapping failure (velocityLoopTest mapFailure)")
    status, output = loop.run()
    check(status == 0, f"the loop with a failing mapFields exited with {status}", output)
    rows, summary, steps = check_finished(loop, output)
    check("mapFields failed" in output, "the progress does not report the failed mapFields", output)
    with open(os.path.join(loop.out, "solves.csv")) as f:
        solves = list(csv.DictReader(f))
    check([s["mapped"] for s in solves] == ["0", "0", "0"], f"solves.csv mapped {[s['mapped'] for s in solves]}")
    check(solves[0]["mapReason"].startswith("no previous solution"), f"first solve: {solves[0]['mapReason']}")
    for s in solves[1:]:
        check("mapFields failed" in s["mapReason"] and "log.mapFields" in s["mapReason"],
              f"solve {s['tag']}: mapReason {s['mapReason']!r} does not say mapFields failed and name its log")
    check([r["mapFieldsFailures"] for r in rows] == ["0", "1", "1", "0"],
          f"loop.csv mapFieldsFailures {[r['mapFieldsFailures'] for r in rows]}")
    check(summary["mapFieldsFailures"] == 2, f"loop.json mapFieldsFailures {summary['mapFieldsFailures']}")
    for s in steps[1:3]:
        check(s["solves"][0]["mapped"] is False, f"step {s['step']} recorded as mapped")


def do_safe_retry(args):
    """A stage that fails once (the second checkMesh of the loop: step 1's
    first attempt) is done again with the safe settings; the retry is
    counted in solves.csv (attempt), loop.csv and loop.json (safeRetries)."""
    loop = Loop(args, "safeRetry")
    real = shutil.which("checkMesh", path=loop.env.get("PATH"))
    check(real is not None, "no checkMesh on PATH")
    folder = os.path.join(os.path.dirname(loop.case), "safeRetry.fakebin")
    os.makedirs(folder, exist_ok=True)
    counter = os.path.join(folder, "calls")
    with open(counter, "w") as f:
        f.write("0\n")
    with open(os.path.join(folder, "checkMesh"), "w") as f:
        f.write(f"#!/bin/sh\nn=$(($(cat '{counter}') + 1))\necho $n > '{counter}'\n"
                "if [ $n -eq 2 ]; then echo '--> FOAM FATAL ERROR: injected checkMesh failure'; exit 1; fi\n"
                f"exec '{real}' \"$@\"\n")
    os.chmod(os.path.join(folder, "checkMesh"), 0o755)
    loop.env["PATH"] = folder + os.pathsep + loop.env.get("PATH", "")
    status, output = loop.run()
    check(status == 0, f"the loop with one failing checkMesh exited with {status}", output)
    rows, summary, steps = check_finished(loop, output)
    with open(os.path.join(loop.out, "solves.csv")) as f:
        attempts = [r["attempt"] for r in csv.DictReader(f)]
    check(attempts == ["1", "2", "1"], f"solves.csv attempts {attempts}, expected 1 2 1")
    check([r["safeRetries"] for r in rows] == ["0", "1", "0", "0"],
          f"loop.csv safeRetries {[r['safeRetries'] for r in rows]}")
    check(summary["safeRetries"] == 1, f"loop.json safeRetries {summary.get('safeRetries')}")
    check("safe-settings RETRY x1" in output, "the progress line does not report the retry", output)


def do_plot_failure(args):
    """A plot that fails (a matplotlib that cannot be imported) loses no
    step: the loop finishes, loop.json records plotError, no stale loop.png
    is left, and the run exits 3; run again with a working plot, it draws
    loop.png, clears plotError and exits 0."""
    loop = Loop(args, "plotFailure")
    status, output = loop.run("--max-steps", "1")
    check(status == 0 and os.path.isfile(os.path.join(loop.out, "loop.png")), "the first step failed", output)
    fake = os.path.join(os.path.dirname(loop.case), "plotFailure.python", "matplotlib")
    os.makedirs(fake, exist_ok=True)
    with open(os.path.join(fake, "__init__.py"), "w") as f:
        f.write("raise ImportError('injected plot failure (velocityLoopTest plotFailure)')\n")
    loop.env["PYTHONPATH"] = os.path.dirname(fake)
    status, output = loop.run()
    check(status == 3, f"the loop with a failing plot exited with {status}, not 3", output)
    check_finished(loop, output)
    summary = loop.summary()
    check("injected plot failure" in (summary.get("plotError") or ""), f"loop.json plotError {summary.get('plotError')!r}")
    check(not os.path.exists(os.path.join(loop.out, "loop.png")), "a loop.png of fewer steps was left", output)
    check("loop.png could NOT be drawn" in output, "the end of the run does not say so", output)
    del loop.env["PYTHONPATH"]
    status, output = loop.run()
    check(status == 0, f"the run after the fix exited with {status}", output)
    check("plotError" not in loop.summary(), "plotError stayed in loop.json after a good plot", output)
    check(os.path.isfile(os.path.join(loop.out, "loop.png")), "no loop.png after the fix", output)


def do_aileron_default(args):
    """The shipped cases/aileron/system/velocityLoop, read by the driver's
    own reader (every entry required and range-checked, the files its scheme
    needs present), selects a consistent coupling scheme: the lagged one (the
    paper's) draws a hysteresis that is an artefact of its lag (issue 7)."""
    sys.path.insert(0, os.path.join(HERE, "..", "..", "scripts"))
    from snapfoamloop import foamrun
    from snapfoamloop.config import LoopConfig
    case = os.path.join(HERE, "..", "..", "cases", "aileron")
    cfg = LoopConfig(case)
    check(cfg.scheme in ("fixedPoint", "movingMesh"),
          f"cases/aileron/system/velocityLoop: scheme {cfg.scheme}, not a consistent one (fixedPoint, movingMesh)")
    foamrun.FlowConditions(case)   # the inlet turbulence the driver reads
    print(f"cases/aileron: scheme {cfg.scheme}, schedule {cfg.schedule_kind}, tolerance {cfg.tolerance:g}")


def do_not_converged(args):
    loop = Loop(args, "notConverged")
    # 3 iterations: shellForces (minIterations 15, window 10) cannot converge,
    # result.json says converged false
    loop.edit("system/controlDict", r"^endTime\s+\d+;", "endTime         3;")
    status, output = loop.run()
    check(status != 0, "the loop with a non-converging solve exited with 0", output)
    check("not converged" in output, "no 'not converged' in the message", output)
    check("simpleFoam failed" in output, "the message does not name the stage simpleFoam", output)
    check("step 0 at U = 1.0 m/s FAILED" in output, "the failing step and velocity are not named", output)
    result = os.path.join(loop.case, "loopWork", "step000.lag", "postProcessing", "shellForces", "result.json")
    check(os.path.isfile(result), f"no {result}", output)
    with open(result) as f:
        check(json.load(f).get("converged") is False, f"{result} does not say converged false")
    check(not os.path.isfile(os.path.join(loop.out, "progress.json"))
          or not loop.progress()["steps"], "a step was recorded as finished", output)


def do_missing_key(args):
    loop = Loop(args, "missingKey")
    loop.edit("system/velocityLoop", r"^Umax\s[^\n]*\n", "")
    status, output = loop.run()
    check(status != 0, "the loop without Umax exited with 0", output)
    check("missing entry 'Umax'" in output, "no \"missing entry 'Umax'\" in the message", output)
    check("system/velocityLoop" in output, "the message does not name the dictionary", output)
    check(not os.path.exists(os.path.join(loop.case, "loopWork")), "the loop started working without Umax", output)


# Wall times are the only entries of a record that may differ between runs
WALL_KEYS = ("wall",)


def _compare_entries(what, a, b, diffs):
    """Every entry of two step (or probe) records but the wall times, and
    every entry of their solves."""
    for k in sorted((set(a) | set(b)) - set(WALL_KEYS) - {"solves"}):
        if a.get(k) != b.get(k):
            diffs.append(f"{what} {k}: {a.get(k)!r} != {b.get(k)!r}")
    if len(a["solves"]) != len(b["solves"]):
        diffs.append(f"{what}: {len(b['solves'])} solves, expected {len(a['solves'])}")
    for x, y in zip(a["solves"], b["solves"]):
        for k in sorted((set(x) | set(y)) - set(WALL_KEYS)):
            if x.get(k) != y.get(k):
                diffs.append(f"{what} solve {x['tag']} {k}: {x.get(k)!r} != {y.get(k)!r}")


def compare_records(ref, got):
    """Differences between two progress.json records, step by step and probe
    by probe (the adaptive schedule's): every entry (q, forces, iterations,
    snap events, the coupled solver's end, ...) compared exactly (the tools
    are deterministic for the same inputs); only wall times may differ. A
    probe of `got` not yet promoted may be promoted later in `ref`."""
    diffs = []
    if ref["start"] != got["start"]:
        diffs.append(f"start {ref['start']} != {got['start']}")
    if len(ref["steps"]) != len(got["steps"]):
        diffs.append(f"{len(got['steps'])} steps, expected {len(ref['steps'])}")
    for a, b in zip(ref["steps"], got["steps"]):
        _compare_entries(f"step {a['step']}", a, b, diffs)
    ref_probes, got_probes = ref.get("probes", []), got.get("probes", [])
    if len(got_probes) > len(ref_probes):
        diffs.append(f"{len(got_probes)} probes, the reference has {len(ref_probes)}")
    before = sum(1 for p in ref_probes if p["afterStep"] < len(got["steps"]))
    if len(got_probes) < before:
        diffs.append(f"{len(got_probes)} probes, the reference has {before} before step {len(got['steps'])}")
    for a, b in zip(ref_probes, got_probes):
        if b.get("promotedToStep") is None and a.get("promotedToStep") is not None:
            if a["promotedToStep"] < len(got["steps"]):
                diffs.append(f"probe {a['probe']} not promoted, the reference promoted it to step "
                             f"{a['promotedToStep']}")
            a = {k: v for k, v in a.items() if k != "promotedToStep"}
        _compare_entries(f"probe {a['probe']}", a, b, diffs)
    return diffs


def wait_for(p, predicate, what, log_path, timeout=RUN_TIMEOUT):
    t0 = time.time()
    while not predicate():
        if p.poll() is not None:
            raise Failure(f"the loop ended (exit {p.returncode}) before {what}:\n" + open(log_path).read()[-3000:])
        if time.time() - t0 > timeout:
            raise Failure(f"{what} did not happen within {timeout} s")
        time.sleep(0.01)


def kill_group(p, polls=200):
    """SIGKILL the process group of p; Failure if any of it is still there
    after `polls` checks 0.05 s apart."""
    if p.poll() is None:
        os.killpg(p.pid, signal.SIGKILL)
    p.wait()
    for _ in range(polls):
        try:
            os.killpg(p.pid, 0)
        except ProcessLookupError:
            return
        time.sleep(0.05)
    raise Failure("processes of the killed loop are still running")


def fixed_point_case(loop):
    """loopCase with scheme fixedPoint and a tolerance (0.002) below its lagged
    steps' residuals (0.003-0.009): every flow step takes 2+ passes."""
    loop.edit("system/velocityLoop", r"^scheme\s+\w+;", "scheme fixedPoint;")
    loop.edit("system/velocityLoop", r"^fixedPointTolerance\s+[^;]+;", "fixedPointTolerance 0.002;")


def set_schedule(loop, kind, snap_resolution=0.5, fold_guidance=0.0):
    """system/velocityLoop's schedule: uniform, or adaptive with its two
    entries (cases/aileron's default: adaptive, foldGuidance 0)."""
    path = os.path.join(loop.case, "system", "velocityLoop")
    with open(path) as f:
        text = f.read()
    text = re.sub(r"^(snapResolution|foldGuidance)\s[^;]*;[^\n]*\n", "", text, flags=re.M)
    entries = f"schedule {kind};\n" + (f"snapResolution {snap_resolution:g};\nfoldGuidance {fold_guidance:g};\n"
                                       if kind == "adaptive" else "")
    text, n = re.subn(r"^schedule\s+\w+;[^\n]*\n", lambda m: entries, text, count=1, flags=re.M)
    check(n == 1, f"{path}: no schedule entry")
    with open(path, "w") as f:
        f.write(text)


def moving_mesh_case(loop):
    """The default combination of cases/aileron: scheme movingMesh, schedule adaptive."""
    loop.edit("system/velocityLoop", r"^scheme\s+\w+;", "scheme movingMesh;")
    set_schedule(loop, "adaptive")


def reference_prefix(reference, n):
    """The part of a finished record a record of n steps must equal."""
    return {"start": reference["start"], "steps": reference["steps"][:n], "probes": reference.get("probes", [])}


def private_tools(args, name):
    """Private copies of the tools and of the function object's library (first
    on LD_LIBRARY_PATH, before the tools' RUNPATH): a rebuild by someone else
    during a comparison must not change the results it compares, nor fail it."""
    apps = os.path.join(os.path.abspath(args.work), name + ".apps")
    lib = os.path.join(apps, "lib")
    os.makedirs(lib, exist_ok=True)
    for tool in ("shellStep", "shellSurface", "shellEquilibria", "shellSimpleFoam", "shellScaleFields",
                 "shellCouplingUpdate"):
        shutil.copy2(os.path.join(args.apps, tool), os.path.join(apps, tool))
    shutil.copy2(os.path.join(args.lib, "libsnapfoamFoamCoupling.so"), os.path.join(lib, "libsnapfoamFoamCoupling.so"))
    return argparse.Namespace(work=args.work, apps=apps, lib=lib)


def kill_and_resume(args, name, configure, moments):
    """The loop of `configure` SIGKILLed at each of `moments` in a row
    (what, ready(work), delay, marker folder), resumed by the next start;
    after every kill the record equals an uninterrupted run's first steps,
    and at the end the record, loop.csv, solves.csv, loop.json, the shapes
    and loop.png equal or match the uninterrupted run's."""
    args = private_tools(args, name)
    ref = Loop(args, name + ".reference")
    configure(ref)
    status, output = ref.run()
    check(status == 0, f"the uninterrupted run exited with {status}", output)
    check_finished(ref, output)
    reference = ref.progress()

    loop = Loop(args, name)
    configure(loop)
    work = os.path.join(loop.case, "loopWork")
    progress = os.path.join(loop.out, "progress.json")

    def steps_recorded():
        try:
            with open(progress) as f:
                return len(json.load(f)["steps"])
        except (OSError, ValueError, KeyError):
            return 0

    log_path = os.path.join(os.path.abspath(args.work), name + ".log")
    kills = []
    for what, ready, delay, folder in moments:
        if folder:  # markers of an unfinished step, left by a previous kill
            shutil.rmtree(os.path.join(work, folder), ignore_errors=True)
        before = steps_recorded()
        with open(log_path, "w") as log:
            p = loop.start(log=log)
            wait_for(p, lambda: ready(work, steps_recorded()), what, log_path)
            time.sleep(delay)
            if p.poll() is not None:
                raise Failure(f"the loop ended before the kill at {what}:\n{open(log_path).read()[-3000:]}")
            kill_group(p)
        after = steps_recorded()
        kills.append(f"{what}: {before} -> {after} steps recorded")
        print(f"--- SIGKILL at {what}: {after} finished steps recorded", flush=True)
        if after:
            diffs = compare_records(reference_prefix(reference, after), loop.progress())
            check(not diffs, f"after the kill at {what} the record differs:\n" + "\n".join(diffs[:20]))
    status, output = loop.run()
    check(status == 0, f"the final resume exited with {status}", output)
    check_finished(loop, output)
    diffs = compare_records(reference, loop.progress())
    check(not diffs, "the interrupted loop's record differs from the uninterrupted one:\n" + "\n".join(diffs[:20]))
    for name_ in ("loop.csv", "solves.csv"):
        with open(os.path.join(ref.out, name_)) as f:
            a = [{k: v for k, v in r.items() if k != "wall_s"} for r in csv.DictReader(f)]
        with open(os.path.join(loop.out, name_)) as f:
            b = [{k: v for k, v in r.items() if k != "wall_s"} for r in csv.DictReader(f)]
        check(a == b, f"{name_} differs from the uninterrupted run's (wall times aside)")
    # the other outputs are complete too
    for s in loop.progress()["steps"]:
        vtp = os.path.join(loop.out, "shapes", s["shape"])
        check(os.path.isfile(vtp) and os.path.getsize(vtp) > 0, f"no shape {vtp} after the kills")
    with open(os.path.join(loop.out, "shapes.pvd")) as f:
        check(len(re.findall(r"<DataSet ", f.read())) == len(SCHEDULE), "shapes.pvd does not list every step")
    check(loop.summary() == ref.summary() | {"wall_s": loop.summary()["wall_s"]},
          "loop.json differs from the uninterrupted run's (wall time aside)")
    with open(os.path.join(loop.out, "loop.png"), "rb") as f:
        check(f.read(8) == b"\x89PNG\r\n\x1a\n", "no loop.png after the kills")
    print("kills: " + "; ".join(kills))
    return reference


def exists(rel):
    return lambda work, steps: os.path.exists(os.path.join(work, rel))


def do_faults(args):
    """SIGKILL of the loop (fixedPoint scheme) at five moments in a row -- the
    unloaded state, meshing, mapping, solving, writing the record's outputs --
    each followed by a resume; the final record equals, step by step and bit
    for bit, that of an uninterrupted run, and the outputs are complete."""
    kill_and_resume(args, "faults", fixed_point_case, [
        ("the unloaded state", lambda work, steps: True, 0.0, None),
        ("meshing step 1", exists("step001.fp0/log.snappyHexMesh"), 0.0, "step001.fp0"),
        ("mapping step 1, pass 1", exists("step001.fp1/log.mapFields"), 0.0, "step001.fp1"),
        ("solving step 2", exists("step002.fp0/log.simpleFoam"), 0.3, "step002.fp0"),
        ("writing after step 2", lambda work, steps: steps >= 3, 0.0, None)])


def do_faults_moving_mesh(args):
    """The same for the default combination of cases/aileron (scheme
    movingMesh, schedule adaptive): SIGKILLs at the unloaded state, meshing
    the first velocity, inside shellSimpleFoam on the fresh mesh, mapping the
    fields onto the previous velocity's moved mesh, inside shellSimpleFoam on
    a moved mesh, and writing; each resume must reuse the moved mesh and
    coupling.json of the last finished velocity as the uninterrupted run did
    (the records are equal, remeshes and the solver's ends included)."""
    reference = kill_and_resume(args, "faultsMovingMesh", moving_mesh_case, [
        ("the unloaded state", lambda work, steps: True, 0.0, None),
        ("meshing the first velocity", exists("run000/log.snappyHexMesh"), 0.0, "run000"),
        ("shellSimpleFoam on the fresh mesh", exists("run000/log.shellSimpleFoam"), 0.3, "run000"),
        ("mapping onto the moved mesh", exists("run001/log.mapFields"), 0.0, "run001"),
        ("shellSimpleFoam on a moved mesh", exists("run002/log.shellSimpleFoam"), 0.3, "run002"),
        ("writing after step 2", lambda work, steps: steps >= 3, 0.0, None)])
    meshes = [x["mesh"] for s in reference["steps"] for x in s["solves"]]
    # what the kills above must have hit: a fresh first mesh, then moved ones
    check(meshes == ["fresh", "reused", "reused"], f"the reference's meshes {meshes}: not fresh, then reused")
    check(all(s["scheme"] == "movingMesh" for s in reference["steps"]), "not the movingMesh scheme")


def do_fixed_point(args):
    """The fixedPoint scheme to the end: every flow step consistent (residual
    below the tolerance), every shell step from the previous equilibrium, the
    scheme named in loop.csv, solves.csv, loop.json and the plot's title."""
    loop = Loop(args, "fixedPoint")
    fixed_point_case(loop)
    status, output = loop.run()
    check(status == 0, f"the loop exited with {status}", output)
    rows, summary, steps = check_finished(loop, output)
    check(summary["scheme"] == "fixedPoint", f"loop.json scheme {summary.get('scheme')!r}")
    check(all(r["scheme"] == "fixedPoint" for r in rows), "loop.csv scheme column is not fixedPoint everywhere")
    with open(os.path.join(loop.out, "solves.csv")) as f:
        solves = list(csv.DictReader(f))
    check(all(r["scheme"] == "fixedPoint" for r in solves), "solves.csv scheme column is not fixedPoint")
    for s in steps[:-1]:
        check(s["consistent"] and s["converged"] and s["fixedPointEnd"] == "converged",
              f"step {s['step']}: consistent {s['consistent']}, end {s['fixedPointEnd']}", output)
        check(s["residual"] < 0.002, f"step {s['step']}: residual {s['residual']} not below the tolerance 0.002")
        check(len(s["solves"]) >= 2, f"step {s['step']}: {len(s['solves'])} solves (a fixed point needs 2+)")
        check([x["pass"] for x in s["solves"]] == list(range(len(s["solves"]))), f"step {s['step']} passes")
        check(s["residuals"][-1] == s["residual"], f"step {s['step']}: residual is not the last pass's")
        # the reported forces are those of the flow around qFlow, the last pass's shape
        check(s["qFlow"] == s["solves"][-1]["q"] and s["forces"] == s["solves"][-1]["forces"],
              f"step {s['step']}: reported forces are not those of the last pass")
    check("scheme fixedPoint" in output, "the progress does not name the scheme", output)
    check(any("fixedPoint solves" in line for line in output.splitlines()), "progress lines lack the scheme", output)


def do_stall(args):
    """A fixed point that cannot reach its tolerance (1e-9, far below the
    remeshing noise) is recorded, not converged, with its spread, and the loop
    goes on to the end; stalled is decided by the documented rule."""
    loop = Loop(args, "stall")
    loop.edit("system/velocityLoop", r"^scheme\s+\w+;", "scheme fixedPoint;")
    loop.edit("system/velocityLoop", r"^fixedPointTolerance\s+[^;]+;", "fixedPointTolerance 1e-9;")
    loop.edit("system/velocityLoop", r"^Umax\s+[^;]+;", "Umax 1;")
    status, output = loop.run()
    check(status == 0, f"the loop with a stalling fixed point exited with {status}", output)
    steps = loop.progress()["steps"]
    check([(s["U"], s["direction"]) for s in steps] == [(1.0, "up"), (0.0, "down")],
          f"steps {[(s['U'], s['direction']) for s in steps]}", output)
    s = steps[0]
    check(s["converged"] is False and s["consistent"] is False, "the stalled step is marked converged", output)
    res = s["residuals"]
    window, cap = 2, 4  # loopCase/system/velocityLoop
    best = min(res)
    check(s["residual"] == best, f"the reported pass is not the best: residual {s['residual']}, best {best}")
    k = res.index(best)
    check(s["solves"][k]["q"] == s["qFlow"] and s["solves"][k]["forces"] == s["forces"],
          "the reported forces are not those of the best pass")

    def stalled(r):
        return len(r) > window and min(r[-window:]) > 0.9 * min(r[:-window])
    stop = next((i + 1 for i in range(len(res)) if stalled(res[:i + 1])), None)
    check(len(res) == (stop or cap), f"{len(res)} passes; the rule stops after {stop or cap}")
    check(s["stalled"] == stalled(res), f"stalled {s['stalled']} but residuals {res}")
    check(s["fixedPointEnd"] == ("stalled" if s["stalled"] else "capped"), f"end {s['fixedPointEnd']}")
    last = s["solves"][-(window + 1):]
    check(s["spread"]["drag"] == [min(x["drag"] for x in last), max(x["drag"] for x in last)],
          f"spread {s['spread']['drag']} is not min..max of the last {window + 1} solves' drag")
    rows = loop.rows()
    check(rows[0]["converged"] == "0" and rows[0]["stalled"] == str(int(s["stalled"])) and rows[0]["drag_min_N"],
          f"loop.csv row: converged {rows[0]['converged']} stalled {rows[0]['stalled']} drag_min {rows[0]['drag_min_N']!r}")
    summary = loop.summary()
    check(summary["converged"] is False and summary["notConverged"][0]["step"] == 0,
          f"loop.json converged {summary['converged']}, notConverged {summary['notConverged']}")
    check("NOT CONVERGED" in output and "the loop goes on" in output, "the progress line hides it", output)


def do_decompose(args):
    """The driver's decomposeParDict writer and decomposePar on loopCase's
    mesh for 1, 2 and 3 processes; then one loop step with --np 3 (more
    processes than cores) against the serial one."""
    sys.path.insert(0, os.path.join(HERE, "..", "..", "scripts"))
    from snapfoamloop import decompose
    loop = Loop(args, "decompose")
    env = dict(loop.env)
    shutil.copytree(os.path.join(loop.case, "0.orig"), os.path.join(loop.case, "0"))
    with open(os.path.join(loop.case, "system", "decomposeParDict"), "w") as f:
        f.write("numberOfSubdomains 7; method hierarchical; coeffs { n (7 1 1); order xyz; }\n")  # one-line coeffs
    p = subprocess.run(["blockMesh"], cwd=loop.case, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                       text=True)
    check(p.returncode == 0, "blockMesh failed", p.stdout)
    total = None
    for n in (1, 2, 3):
        decompose.write(os.path.join(loop.case, "system", "decomposeParDict"), n)
        p = subprocess.run(["decomposePar", "-force"], cwd=loop.case, env=env, stdout=subprocess.PIPE,
                           stderr=subprocess.STDOUT, text=True)
        check(p.returncode == 0 and "FOAM FATAL" not in p.stdout, f"decomposePar for {n} failed", p.stdout)
        dirs = sorted(d for d in os.listdir(loop.case) if d.startswith("processor"))
        check(dirs == [f"processor{i}" for i in range(n)], f"np {n}: processor folders {dirs}")
        cells = [int(x) for x in re.findall(r"Number of cells = (\d+)", p.stdout)]
        check(len(cells) == n and all(c > 0 for c in cells), f"np {n}: cells per processor {cells}", p.stdout)
        total = total if n > 1 else sum(cells)
        check(sum(cells) == total, f"np {n}: {sum(cells)} cells in all, np 1 had {total}")
        print(f"np {n}: {dirs}, cells {cells}")
    for bad in (0, -1, "abc", 2.5, True):
        try:
            decompose.text(bad)
        except ValueError:
            continue
        raise Failure(f"decompose.text({bad!r}) did not refuse")

    serial = Loop(args, "decompose.serial")
    status, output = serial.run("--max-steps", "1")
    check(status == 0, f"the serial step exited with {status}", output)
    par = Loop(args, "decompose.np3")
    status, output = par.run("--max-steps", "1", "--np", "3")
    check(status == 0, f"the step with --np 3 exited with {status}", output)
    check("np 3" in output, "the progress does not say np 3", output)
    log = os.path.join(par.case, "loopWork", "step000.lag", "log.decomposePar")
    check(os.path.isfile(log), f"no {log}: the step did not run in parallel")
    a, b = serial.progress()["steps"][0], par.progress()["steps"][0]
    rel = abs(a["drag"] - b["drag"]) / abs(a["drag"])
    check(rel < 0.02, f"drag serial {a['drag']} vs np 3 {b['drag']}: {100 * rel:.2f} % apart")
    print(f"drag serial {a['drag']:.6g} N, np 3 {b['drag']:.6g} N ({100 * rel:.3f} % apart)")


# Every input of loopCase that changes a result, with an edit of it: written
# here, not taken from the driver's config.INPUT_FILES, so that a file dropped
# from the fingerprint fails the check.
FINGERPRINTED = (("system/controlDict", r"^endTime\s+\d+;", "endTime 401;"),
                 ("system/fvSchemes", r"^(ddtSchemes.*)$", r"\g<1> // changed"),
                 ("system/fvSolution", r"\Z", "\n// changed\n"),
                 ("system/snappyHexMeshDict", r"\Z", "\n// changed\n"),
                 ("system/flowConditions", r"^intensity\s+[^;]+;", "intensity 0.11;"),
                 ("system/shellCoupling", r"^maxCouplings\s+\d+;", "maxCouplings 41;"),
                 ("system/blockMeshDict", r"\Z", "\n// changed\n"),
                 ("system/meshLevels/coarse", r"\Z", "\n// changed\n"),
                 ("constant/shellProperties", r"\Z", "\n// changed\n"),
                 ("constant/dynamicMeshDict", r"\Z", "\n// changed\n"),
                 ("constant/transportProperties", r"^nu\s+1e-3;", "nu 1.1e-3;"),
                 ("0.orig/U", r"^(dimensions.*)$", r"\g<1> // changed"),
                 ("system/velocityLoop", r"^minimiser\s+\w+;", "minimiser lbfgs;"))


def do_fingerprint(args):
    """A changed input refuses the resume and names the file (that file
    alone); np may change."""
    loop = Loop(args, "fingerprint")
    status, output = loop.run("--max-steps", "1")
    check(status == 0, f"--max-steps 1 exited with {status}", output)
    for rel, pattern, repl in FINGERPRINTED:
        path = os.path.join(loop.case, rel)
        good = open(path).read()
        loop.edit(rel, pattern, repl)
        status, output = loop.run()
        check(status == 2, f"a resume after changing {rel} exited with {status}, not 2", output)
        named = re.search(r"changed since: (.*?); restore", output)
        named = named.group(1).split(", ") if named else []
        want = ["system/velocityLoop (all entries but np)"] if rel == "system/velocityLoop" else [rel]
        check(named == want and "--fresh" in output,
              f"after changing {rel} the refusal names {named}, not {want} (and --fresh)", output)
        with open(path, "w") as f:
            f.write(good)
    status, output = loop.run("--max-steps", "1", "--np", "2")
    check(status == 0 and "resuming after 1 finished steps" in output, "--np 2 did not resume", output)
    check(len(loop.progress()["steps"]) == 2, "the resume with --np 2 did not add a step", output)


def do_corrupt(args):
    """A half-written or altered progress.json is refused with --fresh advice."""
    loop = Loop(args, "corrupt")
    status, output = loop.run("--max-steps", "2")
    check(status == 0, f"--max-steps 2 exited with {status}", output)
    path = os.path.join(loop.out, "progress.json")
    good = open(path).read()
    with open(path, "w") as f:
        f.write(good[:len(good) // 2])  # half-written
    status, output = loop.run()
    check(status == 2 and "corrupted or half-written" in output and "--fresh" in output,
          f"a half-written record: exit {status}", output)
    data = json.loads(good)
    data["steps"][1]["drag"] *= 1.01  # valid JSON, altered value
    with open(path, "w") as f:
        json.dump(data, f)
    status, output = loop.run()
    check(status == 2 and "checksum mismatch" in output and "--fresh" in output,
          f"an altered record: exit {status}", output)
    with open(path, "w") as f:
        f.write("")
    status, output = loop.run()
    check(status == 2 and "corrupted" in output, f"an empty record: exit {status}", output)
    with open(path, "w") as f:
        f.write(good)
    status, output = loop.run()
    check(status == 0 and "resuming after 2 finished steps" in output, "the restored record did not resume", output)
    check_finished(loop, output)
    status, output = loop.run("--fresh", "--max-steps", "1")
    check(status == 0 and "resuming" not in output, "--fresh did not start over", output)


def do_lock(args):
    """A second loop in the same case refuses (naming the first's pid); a
    stale lock of a dead process is detected and taken over."""
    loop = Loop(args, "lock")
    log_path = os.path.join(os.path.abspath(args.work), "lock.log")
    with open(log_path, "w") as log:
        p = loop.start(log=log)
        try:
            lock = os.path.join(loop.case, "postProcessing", "loop.lock")
            wait_for(p, lambda: os.path.isfile(lock) and open(lock).read().strip(), "the lock", log_path)
            status, output = loop.run()
            check(status == 2, f"the second loop exited with {status}, not 2", output)
            check(f"another velocity loop (pid {p.pid})" in output, "the refusal does not name the first's pid", output)
        finally:
            kill_group(p)
    # The killed loop left its pid in the lock file: stale
    status, output = loop.run()
    check(status == 0, f"the loop after a stale lock exited with {status}", output)
    check(f"stale lock of pid {p.pid}" in output, "the stale lock was not reported", output)
    check_finished(loop, output)


def do_spaces(args):
    """A case path with spaces and quotes (OpenFOAM rejects them in a case
    path: the driver runs the tools in an alias)."""
    for name, configure in (("spaces", None), ("spacesMovingMesh", moving_mesh_case)):
        loop = Loop(args, name, folder=f"with space 'single' \"double\"/{name} dir")
        if configure:
            configure(loop)
        status, output = loop.run()
        check(status == 0, f"the loop in {loop.case!r} exited with {status}", output)
        _, summary, _ = check_finished(loop, output)
        check(summary["scheme"] == ("movingMesh" if configure else "lagged"), f"scheme {summary['scheme']}")


def do_coupling(args):
    """The coupling schemes on a scripted context (no tools): a toy bistable
    shell (curled branch x = L for L < 1, opened branch x = 2 + L for
    L > 0.5; a load path that passes the end of its branch snaps to the
    other) under a flow load F(x) = c (1 - 0.1 x). Checked: convergence on
    the branch, a snap-through where the curled branch cannot carry the load
    (c > 1.11), staying opened where both branches carry it (bistable), a
    snap-back, the lagged scheme's re-solve, the stall, cap and divergence
    ends."""
    sys.path.insert(0, os.path.join(HERE, "..", "..", "scripts"))
    from snapfoamloop import coupling
    import velocityLoop
    # a failed frozen-direction estimate records why, not OpenFOAM's banner
    why = velocityLoop.failure_reason("shellStep failed:\n\n\n--> FOAM FATAL ERROR: \nquasi-static step: the landing "
                                      "is not a converged stable minimum\n\n    From function main")
    check(why == "shellStep failed: quasi-static step: the landing is not a converged stable minimum",
          f"failure_reason kept {why!r}")

    class Cfg:
        relaxation, tolerance, maxFixedPoint, stallWindow = 0.5, 1e-6, 40, 3
        lagSnaps = "resolve"  # the lagged snap re-solved (LoopConfig's default)

    class Flow:
        def __init__(self, f):
            self.forces, self.drag, self.lift, self.side = [f], 10 * f, -f, 0.0
            self.iterations, self.wall, self.data = 50, 1.0, {"attempt": 1}
            self.mapped, self.map_reason, self.outside_planform, self.far_from_surface = True, "mapped", 0, 0

    def opened(x):
        return x > 1.5

    class Ctx:
        def __init__(self, aero):
            self.aero, self.solves, self.starts = aero, 0, []

        def log(self, m):
            pass

        def flow(self, q, U, tag):
            self.solves += 1
            return Flow(self.aero(q[0], self.solves))

        def load_of(self, q):
            return [q[0] - 2.0 if opened(q[0]) else q[0]]

        def shell(self, q_from, forces):
            x0, L = q_from[0], forces[0]
            L0 = self.load_of(q_from)[0]
            self.starts.append(x0)
            if opened(x0) and L <= 0.5:
                t = (0.5 - L0) / (L - L0)  # the fraction of the load path at which the branch ends
                return {"q": [L], "snapped": True, "snapLoadFraction": t, "scale": [1.0], "startForces": [L0]}
            if not opened(x0) and L >= 1.0:
                t = (1.0 - L0) / (L - L0)
                return {"q": [2.0 + L], "snapped": True, "snapLoadFraction": t, "scale": [1.0],
                        "startForces": [L0]}
            return {"q": [2.0 + L if opened(x0) else L], "snapped": False, "snapLoadFraction": None,
                    "scale": [1.0], "startForces": [L0]}

    def aero(c):
        return lambda x, n: c * (1.0 - 0.1 * x)

    class ToyUpdate:
        """The shell update on the toy shell, for the schemes' own logic (ends,
        records, snap detection): constant relaxation of the load by
        initialRelaxation, a fold crossed where the relaxed path meets it. The
        real update (apps/shellCouplingUpdate: ShellCouplingIteration, its
        accelerators and fold approach) is tested by couplingUpdate.* and
        tests/shell/CouplingReplayTest.cpp."""
        def update(self, start, history):
            x, load, residuals, snapped = list(start), self.ctx.load_of(start), [], False
            for p in history:
                check(p["state"] == x, f"toy update: a pass solved at {p['state']}, not at {x}")
                full = self.ctx.shell(x, p["forces"])
                residuals.append(abs(full["q"][0] - x[0]))
                u = {"residual": residuals[-1], "converged": residuals[-1] < self.cfg.tolerance,
                     "fullStep": full["q"], "fullStepSnaps": full["snapped"], "firstResidual": residuals[0],
                     "approaches": 0, "relaxation": self.cfg.relaxation, "snapped": False,
                     "snapLoadFraction": None, "next": x}
                u["diverged"] = not u["converged"] and coupling.diverging(residuals, snapped)
                if not (u["converged"] or u["diverged"]):
                    target = [l + self.cfg.relaxation * (f - l) for l, f in zip(load, p["forces"])]
                    step = self.ctx.shell(x, target)
                    u.update(next=step["q"], snapped=step["snapped"], snapLoadFraction=step["snapLoadFraction"])
                    snapped = snapped or step["snapped"]
                    x, load = step["q"], target
            return u

    class ToyFixedPoint(ToyUpdate, coupling.FixedPoint):
        pass

    class ToyLagged(ToyUpdate, coupling.LaggedStep):
        pass

    def run(c, x0, scheme=ToyFixedPoint):
        ctx = Ctx(aero(c))
        out = scheme(ctx, Cfg()).advance(5.0, [x0], "t")
        return ctx, out

    # on the curled branch: x = c / (1 + 0.1 c)
    ctx, out = run(0.5, 0.3)
    check(out.converged and not out.snapped and abs(out.q[0] - 0.5 / 1.05) < 1e-5,
          f"curled: converged {out.converged}, snapped {out.snapped}, q {out.q}")
    check(not out.snap_events, f"curled: snap events {out.snap_events}")
    # snap-through: the curled branch cannot carry c = 2; opened x = (2 + c) / (1 + 0.1 c)
    ctx, out = run(2.0, 0.45)
    check(out.converged and out.snapped and abs(out.q[0] - 4.0 / 1.2) < 1e-5,
          f"snap-through: converged {out.converged}, snapped {out.snapped}, q {out.q}")
    check(len(out.snap_events) == 1 and out.snap_pass == out.snap_events[0]["pass"],
          f"snap-through events {out.snap_events}, snapPass {out.snap_pass}")
    # A snap on a later pass, recorded: by hand, pass 0 moves the load from
    # 0.45 by 0.5 of the full step to c (1 - 0.045) = 1.91, to 1.18, past the
    # end of the curled branch (1): snapPass 0 (the pass whose step snapped).
    check(out.snap_pass == 0, f"snap-through on pass {out.snap_pass}, expected the first pass (0)")
    # bistable c = 0.8: from the opened side it stays opened (x = 2.8 / 1.08), from the curled side curled
    ctx, out = run(0.8, 2.6)
    check(out.converged and not out.snapped and abs(out.q[0] - 2.8 / 1.08) < 1e-5,
          f"bistable from opened: snapped {out.snapped}, q {out.q}")
    ctx, out = run(0.8, 0.7)
    check(out.converged and not out.snapped and abs(out.q[0] - 0.8 / 1.08) < 1e-5,
          f"bistable from curled: snapped {out.snapped}, q {out.q}")
    # snap-back: the opened branch cannot carry c = 0.4; curled x = 0.4 / 1.04
    ctx, out = run(0.4, 2.59)
    check(out.converged and out.snapped and abs(out.q[0] - 0.4 / 1.04) < 1e-5,
          f"snap-back: converged {out.converged}, snapped {out.snapped}, q {out.q}")
    # lagged: no snap -> one solve; a snap -> re-solved to the consistent opened state
    ctx, out = run(0.5, 0.3, ToyLagged)
    check(not out.snapped and len(out.solves) == 1 and out.end == "single", "lagged without a snap")
    ctx, out = run(2.0, 0.45, ToyLagged)
    check(out.snapped and out.snap_pass == 0 and out.converged and abs(out.q[0] - 4.0 / 1.2) < 1e-5,
          f"lagged snap: snapped {out.snapped}, snapPass {out.snap_pass}, q {out.q}")
    # lagSnaps follow (the paper's scheme left to itself): the snapped step stands, one solve, not consistent
    ctx = Ctx(aero(2.0))
    follow = type("FollowCfg", (Cfg,), {"lagSnaps": "follow"})()
    out = ToyLagged(ctx, follow).advance(5.0, [0.45], "t")
    check(out.snapped and out.snap_pass == 0 and len(out.solves) == 1 and not out.consistent
          and out.q[0] > 1.5 and out.q_flow == [0.45],
          f"lagged snap followed: snapped {out.snapped}, {len(out.solves)} solves, consistent {out.consistent}, "
          f"q {out.q}, flow at {out.q_flow}")
    # a noise floor on the curled branch: stalled, best pass reported with the spread
    ctx, out = run(0.5, 0.3)
    noisy = Ctx(lambda x, n: 0.5 * (1 - 0.1 * x) + 0.02 * (-1) ** n)
    out = ToyFixedPoint(noisy, Cfg()).advance(5.0, [0.3], "t")
    check(not out.converged and out.stalled and out.end == "stalled", f"end {out.end}, residuals {out.residuals}")
    check(len(out.solves) < Cfg.maxFixedPoint, f"the stall was not detected early: {len(out.solves)} solves")
    k = out.residuals.index(min(out.residuals))
    check(out.residual == out.residuals[k] and out.q_flow == out.solves[k]["q"], "not the best pass reported")
    last = out.solves[-(Cfg.stallWindow + 1):]
    check(out.spread["drag"] == [min(s["drag"] for s in last), max(s["drag"] for s in last)], "spread")

    class Capped(Cfg):
        maxFixedPoint = 2
    out = ToyFixedPoint(Ctx(aero(0.5)), Capped()).advance(5.0, [0.0], "t")
    check(not out.converged and not out.stalled and out.end == "capped" and len(out.solves) == 2,
          f"end {out.end}, {len(out.solves)} solves, residuals {out.residuals}")
    # divergence: a load that grows without bound with the shape
    try:
        ToyFixedPoint(Ctx(lambda x, n: -30.0 * x - 0.2 if n > 1 else 0.1), Cfg()).advance(5.0, [0.0], "t")
    except coupling.CouplingError as e:
        check("diverged" in str(e), str(e))
    else:
        raise Failure("a diverging fixed point was not refused")


def do_curled_start(args):
    """A shell with two stable unloaded states (the aileron with the complete
    degree-5 ansatz, docs/model.md section 7): the loop starts from the most
    curled one (the largest tip rotation), found by the homotopy; the paper's
    three terms (loopCase as it is) are monostable."""
    sys.path.insert(0, os.path.join(HERE, "..", "..", "scripts"))
    import ansatzStudy
    plain = Loop(args, "curledStartPlain")
    status, output = plain.run("--max-steps", "0")
    check(status == 0, "--max-steps 0 failed", output)
    start = plain.progress()["start"]
    check(start.get("monostable") is True and len(start["stableUnloadedStates"]) == 1,
          f"loopCase's shell is not recorded as monostable: {start}")
    loop = Loop(args, "curledStart")
    with open(os.path.join(HERE, "..", "..", "cases", "aileron", "constant", "shellProperties")) as f:
        text = f.read()
    text, n = re.subn(r"^kinematics[^\n]*\n\{.*?^\}", ansatzStudy.kinematics_block(ansatzStudy.ansatz(5)), text,
                      count=1, flags=re.M | re.S)
    check(n == 1, "no kinematics block in cases/aileron/constant/shellProperties")
    with open(os.path.join(loop.case, "constant", "shellProperties"), "w") as f:
        f.write(text)
    status, output = loop.run("--max-steps", "0")
    check(status == 0, "--max-steps 0 failed on the degree-5 shell", output)
    start = loop.progress()["start"]
    rot = start["tipRotations_deg"]
    check(len(start["stableUnloadedStates"]) >= 2 and start["monostable"] is False,
          f"the degree-5 aileron should have two stable unloaded states: {start}")
    names = loop.progress()["names"]
    sys.path.insert(0, os.path.join(HERE, "..", "..", "scripts"))
    from snapfoamloop import coordinates
    got = math.degrees(coordinates.tip_rotation(loop.case, start["q"]))
    check(abs(got - max(rot, key=abs)) < 1e-3 * abs(got) and abs(got) > min(abs(r) for r in rot) + 1.0,
          f"the start's tip rotation {got:.2f} deg is not the largest of {rot} ({names})")
    # the clamp's coordinates (w += qc y^2/2, qs x y^2/2) have no slope on the centreline
    soft = Loop(args, "tipRotationClamp")
    with open(os.path.join(soft.case, "constant", "shellProperties"), "a") as f:
        f.write("\nclamp { rootDisplacementStiffness 3e7; rootSlopeStiffness 2.25e3; }\n")
    names = coordinates.coordinate_names(soft.case)
    check(names[-2:] == ["qc", "qs"], f"coordinates with the clamp: {names}")
    unit = [0.0] * (len(names) - 2) + [1.0, 1.0]
    check(coordinates.tip_rotation(soft.case, unit) == 0.0, "qc or qs changes the centreline's tip rotation")
    flat = Loop(args, "flattestStart")
    shutil.copy2(os.path.join(loop.case, "constant", "shellProperties"), os.path.join(flat.case, "constant"))
    status, output = flat.run("--max-steps", "0", "--start", "flattest")
    check(status == 0, "--start flattest failed", output)
    got_flat = math.degrees(coordinates.tip_rotation(flat.case, flat.progress()["start"]["q"]))
    check(abs(got_flat - min(rot, key=abs)) < 1e-3 * abs(got_flat) + 1e-6,
          f"--start flattest began at {got_flat:.2f} deg, not the smallest of {rot}")
    status, output = flat.run("--max-steps", "0")
    check(status == 2 and "--start flattest to resume" in output,
          "a record of --start flattest resumed without it", output)
    print(f"curledStart: stable unloaded tip rotations {', '.join(f'{r:.1f}' for r in rot)} deg; "
          f"start {got:.1f} deg, --start flattest {got_flat:.1f} deg")


def do_many_coordinates_start(args):
    """Beyond the homotopy's 8 coordinates (the complete degree-6 ansatz in
    Legendre coordinates, 9 of them): the stable unloaded states come from
    shellEquilibria's tip-load study (the opened one only from its traced
    path), recorded as not exhaustive; --start flattest begins at the opened
    one, the default at the curled one."""
    sys.path.insert(0, os.path.join(HERE, "..", "..", "scripts"))
    import ansatzStudy
    from snapfoamloop import coordinates
    with open(os.path.join(HERE, "..", "..", "cases", "aileron", "constant", "shellProperties")) as f:
        text = f.read()
    text, n = re.subn(r"^kinematics[^\n]*\n\{.*?^\}", ansatzStudy.kinematics_block(
        ansatzStudy.ansatz(6, basis="legendre")), text, count=1, flags=re.M | re.S)
    check(n == 1, "no kinematics block in cases/aileron/constant/shellProperties")
    # one choice (each costs the whole tip-load study, about a minute): the
    # flattest, the state only the traced path finds; the curled one must be
    # among the states (the pick by max is curledStart's)
    loop = Loop(args, "manyCoordinates")
    with open(os.path.join(loop.case, "constant", "shellProperties"), "w") as f:
        f.write(text)
    # the 9-coordinate tip-load study alone takes 150-190 s on this machine: more
    # than one run of the other checks, less than the ctest timeout (400 s)
    status, output = loop.run("--max-steps", "0", "--start", "flattest", timeout=380)
    check(status == 0, "--max-steps 0 --start flattest failed on the 9-coordinate shell", output)
    start = loop.progress()["start"]
    check(len(loop.progress()["names"]) == 9, f"coordinates {loop.progress()['names']}")
    check(start["statesExhaustive"] is False and start["monostable"] is False
          and len(start["stableUnloadedStates"]) >= 2,
          f"the 9-coordinate shell: expected two or more stable unloaded states, not exhaustive: {start}")
    rot = start["tipRotations_deg"]
    got = math.degrees(coordinates.tip_rotation(loop.case, start["q"]))
    want = min(rot, key=abs)
    check(abs(got - want) < 1e-3 * abs(want) + 1e-6 and abs(got) < 60.0 and max(abs(r) for r in rot) > 120.0,
          f"--start flattest began at {got:.2f} deg, not the opened {want:.2f} deg of {rot} (with a curled one)")
    print(f"manyCoordinatesStart: 9 coordinates, stable unloaded tip rotations {', '.join(f'{r:.1f}' for r in rot)}"
          f" deg (not exhaustive: the tip-load study's states); --start flattest {got:.1f} deg")


def do_tools(args):
    """Every tool the coupled checks need is there (a missing one FAILS)."""
    missing = [t for t in ("blockMesh", "snappyHexMesh", "checkMesh", "mapFields", "simpleFoam", "decomposePar",
                           "reconstructPar", "mpirun") if not shutil.which(t)]
    missing += [t for t in ("shellStep", "shellSurface", "shellEquilibria", "shellSimpleFoam", "shellScaleFields",
                              "shellCouplingUpdate")
                if not os.access(os.path.join(args.apps, t), os.X_OK)]
    if not os.path.isfile(os.path.join(args.lib, "libsnapfoamFoamCoupling.so")):
        missing.append(os.path.join(args.lib, "libsnapfoamFoamCoupling.so"))
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        missing.append(f"matplotlib for {sys.executable}")
    check(not missing, "missing: " + ", ".join(missing))


CHECKS = {"run": do_run, "resume": do_resume, "kill": do_kill, "meshFailure": do_mesh_failure,
          "mapFailure": do_map_failure, "notConverged": do_not_converged, "missingKey": do_missing_key,
          "faults": do_faults, "faultsMovingMesh": do_faults_moving_mesh, "fixedPoint": do_fixed_point,
          "stall": do_stall, "decompose": do_decompose,
          "fingerprint": do_fingerprint, "corrupt": do_corrupt, "lock": do_lock, "spaces": do_spaces,
          "coupling": do_coupling, "safeRetry": do_safe_retry, "plotFailure": do_plot_failure,
          "aileronDefault": do_aileron_default, "tools": do_tools, "curledStart": do_curled_start,
          "manyCoordinatesStart": do_many_coordinates_start}


def run_checks(name, checks, description, apps_help):
    """A test driver's main: one check of `checks` by name (--work, --apps,
    --lib), 1 on a Failure, 0 when it passes; the driver named `name`."""
    ap = argparse.ArgumentParser(description=description, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("check", choices=sorted(checks))
    ap.add_argument("--work", required=True, help="folder for the case copies")
    ap.add_argument("--apps", required=True, help=apps_help)
    ap.add_argument("--lib", required=True, help="folder of libsnapfoamFoamCoupling.so")
    args = ap.parse_args()
    t0 = time.time()
    try:
        checks[args.check](args)
    except Failure as e:
        print(f"{name} {args.check}: FAILED: {e}", flush=True)
        return 1
    print(f"{name} {args.check}: passed ({time.time() - t0:.1f} s)")
    return 0


def main():
    return run_checks("velocityLoopTest", CHECKS, __doc__, "folder of shellStep and shellSurface")


if __name__ == "__main__":
    sys.exit(main())
