#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Checks of the velocity loop driver (scripts/velocityLoop.py) on the tiny
case tests/foamCoupling/loopCase (0 -> 2 -> 0 m/s in steps of 1 m/s: three
laminar flow solves of about 6k cells and one unloaded step, ~10 s).

Usage: velocityLoopTest.py <check> --work DIR --apps BUILD/apps --lib BUILD/src/foamCoupling

  run           the loop finishes: exit 0, one loop.csv row per velocity of the
                schedule, loop.json finished, drag up at 2 m/s > drag up at 1 m/s,
                every step starts from the previous step's shape (lagged scheme),
                the shell moves measurably, shapes/*.vtp + shapes.pvd, loop.png
  resume        --max-steps 1, then again: "resuming after 1 finished steps",
                finished, the first step's record unchanged (JSON-equal)
  kill          SIGKILL of the process group while the second step runs; the
                restart resumes after the finished step and finishes
  meshFailure   a snappyHexMeshDict with locationInMesh outside the domain after
                one good step: exit != 0, "snappyHexMesh failed" and the log path
                named, the finished step kept; fixed, the loop resumes and finishes
  notConverged  endTime 3 (shellForces cannot converge): exit != 0, "not converged"
  missingKey    Umax deleted from system/velocityLoop: exit != 0,
                "missing entry 'Umax'", nothing run

Each check works in a fresh copy of the case in WORK/<check>; exit 0 on success,
1 with the reason (and the driver's output) on failure.
"""
import argparse
import csv
import glob
import json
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


def check(condition, message, output=None):
    if not condition:
        if output is not None:
            message += "\n--- driver output (tail) ---\n" + "\n".join(output.splitlines()[-40:])
        raise Failure(message)


class Loop:
    """A fresh copy of the case in WORK/<name> and the driver run on it."""

    def __init__(self, args, name):
        self.case = os.path.join(os.path.abspath(args.work), name)
        self.apps = os.path.abspath(args.apps)
        if os.path.isdir(self.case):
            shutil.rmtree(self.case)
        os.makedirs(os.path.dirname(self.case), exist_ok=True)
        shutil.copytree(TEMPLATE, self.case)
        self.env = dict(os.environ)
        lib = os.path.abspath(args.lib)
        self.env["LD_LIBRARY_PATH"] = lib + (":" + self.env["LD_LIBRARY_PATH"]
                                             if self.env.get("LD_LIBRARY_PATH") else "")
        self.env.setdefault("WM_PROJECT_DIR", "/usr/share/openfoam")
        self.env.setdefault("OMPI_ALLOW_RUN_AS_ROOT", "1")
        self.env.setdefault("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
        self.env["PWD"] = self.case
        self.out = os.path.join(self.case, "postProcessing", "loop")
        self.runs = 0

    def command(self, *extra):
        return [PYTHON, DRIVER, self.case, "--apps", self.apps] + list(extra)

    def run(self, *extra):
        """(exit status, stdout + stderr) of one driver run."""
        self.runs += 1
        t0 = time.time()
        try:
            p = subprocess.run(self.command(*extra), cwd=self.case, env=self.env, stdout=subprocess.PIPE,
                               stderr=subprocess.STDOUT, text=True, timeout=RUN_TIMEOUT)
        except subprocess.TimeoutExpired as e:
            raise Failure(f"the driver did not end within {RUN_TIMEOUT} s:\n{e.output or ''}")
        print(f"--- run {self.runs} ({' '.join(extra) or 'no options'}): exit {p.returncode}, "
              f"{time.time() - t0:.1f} s", flush=True)
        print(p.stdout, flush=True)
        return p.returncode, p.stdout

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


def do_run(args):
    loop = Loop(args, "run")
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
    # Nothing of the group (OpenFOAM children) survives
    for _ in range(100):
        try:
            os.killpg(p.pid, 0)
        except ProcessLookupError:
            break
        time.sleep(0.05)
    else:
        raise Failure("processes of the killed loop are still running")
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


def do_mesh_failure(args):
    loop = Loop(args, "meshFailure")
    status, output = loop.run("--max-steps", "1")
    check(status == 0, f"the first step exited with {status}", output)
    kept = loop.progress()["steps"]
    check(len(kept) == 1, f"{len(kept)} steps after --max-steps 1", output)

    # Break the mesh of the next steps (not part of the record's fingerprint)
    shm = "system/snappyHexMeshDict"
    good = open(os.path.join(loop.case, shm)).read()
    loop.edit(shm, r"^(\s*locationInMesh\s+)\([^)]*\);", r"\g<1>(5 5 5);")  # outside the domain
    status, output = loop.run()
    check(status != 0, "the loop with a failing snappyHexMesh exited with 0", output)
    check("resuming after 1 finished steps" in output, "no 'resuming after 1 finished steps'", output)
    check("snappyHexMesh failed" in output, "the message does not name the failing stage snappyHexMesh", output)
    logs = re.findall(r"\(log: ([^)\s]*log\.snappyHexMesh)\)", output)
    check(logs, "the message does not name the snappyHexMesh log", output)
    check(all(os.path.isfile(x) for x in logs), f"the named log {logs[0]} does not exist", output)
    check("step 1 at U = 2.0 m/s FAILED" in output, "the failing step and velocity are not named", output)
    check(loop.progress()["steps"] == kept, "the finished step was not kept unchanged", output)
    check(len(loop.rows()) == 1, "loop.csv lost or gained rows", output)
    with open(logs[0], errors="replace") as f:
        check("is not inside the mesh" in f.read(), f"{logs[0]} does not show snappyHexMesh's reason")

    # Fixed, the loop resumes there and finishes
    with open(os.path.join(loop.case, shm), "w") as f:
        f.write(good)
    status, output = loop.run()
    check(status == 0, f"the loop after the fix exited with {status}", output)
    check("resuming after 1 finished steps" in output, "no 'resuming after 1 finished steps' after the fix", output)
    _, _, steps = check_finished(loop, output)
    check(steps[0] == kept[0], "the kept step changed")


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


CHECKS = {"run": do_run, "resume": do_resume, "kill": do_kill, "meshFailure": do_mesh_failure,
          "notConverged": do_not_converged, "missingKey": do_missing_key}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("check", choices=sorted(CHECKS))
    ap.add_argument("--work", required=True, help="folder for the case copies")
    ap.add_argument("--apps", required=True, help="folder of shellStep and shellSurface")
    ap.add_argument("--lib", required=True, help="folder of libsnapfoamFoamCoupling.so")
    args = ap.parse_args()
    t0 = time.time()
    try:
        CHECKS[args.check](args)
    except Failure as e:
        print(f"velocityLoopTest {args.check}: FAILED: {e}", flush=True)
        return 1
    print(f"velocityLoopTest {args.check}: passed ({time.time() - t0:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
