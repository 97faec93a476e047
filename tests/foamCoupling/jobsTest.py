#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Checks of "past one machine": flow solves over MPI with a hostfile
(scripts/snapfoamloop/foamrun.py, SNAPFOAM_MPI_HOSTFILE) and a study's
independent solves as a job array (scripts/studyJobs.py, snapfoamloop/jobs.py).

Usage: jobsTest.py <check> --work DIR --apps BUILD/apps --lib BUILD/src/foamCoupling

  hostfile      (no tools, no MPI) the generated command lines: without the
                variable as before; with it `mpirun --hostfile ABS -x VAR.. -np N`
                (-x for each of LD_LIBRARY_PATH, WM_PROJECT_DIR, PATH that is set), the
                slots of every host summed (comments, max_slots, a host twice);
                np above the slots, a missing file, a folder, a host without
                slots=, a bad token, a hostfile with no host: each an error
                naming the file (and np and the slots); the flow solver's
                runner issues decomposePar / mpirun --hostfile ... -parallel /
                reconstructPar; a bad hostfile stops a solve (simpleFoam's and the
                moving mesh's) before any meshing
  hostfileSolve a real np-2 flow solve of loopCase with SNAPFOAM_MPI_HOSTFILE
                (localhost slots=2) through a recording mpirun on PATH: the
                recorded command has --hostfile FILE -np 2, the solve ends with
                2 processes (log.simpleFoam nProcs 2)
  sbatch        studyJobs.py prepare on loopCase: array.sbatch parses (bash -n;
                every #SBATCH line before the first command, where sbatch stops
                reading them) and its directives are the settings (--array
                0-2 for 3 tasks, %N throttle, --ntasks np, --time, --mem,
                --partition, --output per task = the log path the local run
                writes); the per-task command runs studyJobs.py task JOBS INDEX;
                tasks.json rows (a duplicate dropped, a row already in the store
                not made a task) with the case's mesh key; a sweep and a
                continuation requests.json as inputs; bad rows and settings exit
                2 naming them; a task index out of range is refused
  local         3 tasks on loopCase (the real single-solve path, ~3 s each), one
                made to fail (a mesh level without backgroundCells): collect
                before running names all 3 missing with their log paths; run
                --local 2 runs the 3 through array.sbatch, at most 2 at once
                (two overlapping), reports task 2 FAILED with its log, stores
                0 and 1; fixed, a second run runs only task 2 (0 and 1 not
                rerun: logs and results untouched) and stores it; collect
                again adds nothing

Each check works in WORK/<check>; exit 0 on success, 1 with the reason.
"""
import argparse
import json
import os
import re
import shutil
import stat
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPTS = os.path.join(HERE, "..", "..", "scripts")
sys.path.insert(0, HERE)
sys.path.insert(0, SCRIPTS)
from velocityLoopTest import tool_environment  # noqa: E402
from snapfoamloop import aerostore, foamrun, jobs, movingmesh  # noqa: E402

STUDY_JOBS = os.path.abspath(os.path.join(SCRIPTS, "studyJobs.py"))
PYTHON = "/usr/bin/python3"
LOOP_CASE = os.path.join(HERE, "loopCase")
TIMEOUT = 300


class Failure(Exception):
    pass


def check(condition, message, output=None):
    if not condition:
        if output is not None:
            message += "\n--- output (tail) ---\n" + "\n".join(output.splitlines()[-40:])
        raise Failure(message)


def expect_error(fn, *needles):
    try:
        fn()
    except (foamrun.HostfileError, foamrun.StageError, jobs.JobsError) as e:
        for n in needles:
            check(n in str(e), f"the error does not name {n!r}: {e}")
        return str(e)
    raise Failure(f"no error (expected one naming {', '.join(needles)})")


def fresh(args, name):
    d = os.path.join(os.path.abspath(args.work), name)
    shutil.rmtree(d, ignore_errors=True)
    os.makedirs(d)
    return d


def write(path, text):
    with open(path, "w") as f:
        f.write(text)
    return path


def studyjobs(env, *argv, timeout=TIMEOUT):
    p = subprocess.run([PYTHON, STUDY_JOBS, *argv], capture_output=True, text=True, env=env, timeout=timeout)
    return p.returncode, p.stdout + p.stderr


# -- hostfile ---------------------------------------------------------------------------
def do_hostfile(args):
    work = fresh(args, "hostfile")
    env_of = lambda path: {foamrun.HOSTFILE_ENV: path}  # noqa: E731
    cores = os.cpu_count() or 1
    check(foamrun.mpirun_args(2, {}) == ["mpirun", "-np", "2"] + (["--oversubscribe"] if 2 > cores else []),
          f"without a hostfile: {foamrun.mpirun_args(2, {})}")
    check(foamrun.mpirun_args(cores + 1, {foamrun.HOSTFILE_ENV: ""})[-1] == "--oversubscribe",
          "an empty SNAPFOAM_MPI_HOSTFILE is not 'no hostfile'")
    good = write(os.path.join(work, "hosts"), "# two nodes\nnode1 slots=4\n\nnode2 slots=4 max_slots=8  # big\n"
                                              "node1 slots=2\n")
    args_ = foamrun.mpirun_args(10, env_of(good))
    check(args_ == ["mpirun", "--hostfile", good, "-np", "10"], f"with a hostfile of 10 slots: {args_}")
    # the solvers' environment passed on to remote ranks (-x), for each variable that is set
    args_ = foamrun.mpirun_args(4, dict(env_of(good), LD_LIBRARY_PATH="/lib/x", WM_PROJECT_DIR="/of", HOME="/h"))
    check(args_ == ["mpirun", "--hostfile", good, "-x", "LD_LIBRARY_PATH", "-x", "WM_PROJECT_DIR", "-np", "4"],
          f"with LD_LIBRARY_PATH and WM_PROJECT_DIR set: {args_}")
    check(foamrun.hostfile_slots(good) == 10, f"slots {foamrun.hostfile_slots(good)}, expected 4 + 4 + 2")
    # a relative path is made absolute (mpirun runs in the solve folder)
    cwd = os.getcwd()
    os.chdir(work)
    try:
        rel = foamrun.mpirun_args(2, env_of("hosts"))
    finally:
        os.chdir(cwd)
    check(rel[2] == good, f"relative hostfile passed as {rel[2]}, not {good}")
    expect_error(lambda: foamrun.mpirun_args(11, env_of(good)), good, "11 processes", "10 slots")
    missing = os.path.join(work, "no-such-hostfile")
    expect_error(lambda: foamrun.mpirun_args(2, env_of(missing)), missing, "cannot read")
    expect_error(lambda: foamrun.mpirun_args(2, env_of(work)), work, "cannot read")
    noslots = write(os.path.join(work, "noslots"), "node1 slots=2\nnode2\n")
    expect_error(lambda: foamrun.mpirun_args(2, env_of(noslots)), noslots, "line 2", "no slots")
    for bad in ("node1 slots=0", "node1 cpus=3", "node1 slots=two"):
        f = write(os.path.join(work, "bad"), bad + "\n")
        expect_error(lambda: foamrun.mpirun_args(1, env_of(f)), f, "line 1", bad.split()[1])
    empty = write(os.path.join(work, "empty"), "# nothing\n\n")
    expect_error(lambda: foamrun.mpirun_args(1, env_of(empty)), empty, "no host")

    # The solver's runner: decomposePar, mpirun --hostfile ... -parallel, reconstructPar
    case = os.path.join(work, "case")
    shutil.copytree(LOOP_CASE, case)
    solver = foamrun.FlowSolver(case, "/nonexistent-apps", 2, "coarse", print)
    issued = []
    solver._run = lambda c, stage, argv, check_=None: issued.append((stage, argv)) or ""
    os.environ[foamrun.HOSTFILE_ENV] = good
    try:
        solver._run_solver(case, "simpleFoam", "simpleFoam")
        forwarded = [a for v in ("LD_LIBRARY_PATH", "WM_PROJECT_DIR", "PATH") if v in os.environ for a in ("-x", v)]
        check(issued == [("decomposePar", ["decomposePar", "-force"]),
                         ("simpleFoam", ["mpirun", "--hostfile", good] + forwarded
                          + ["-np", "2", "simpleFoam", "-parallel"]),
                         ("reconstructPar", ["reconstructPar", "-latestTime"])], f"the runner issued {issued}")
        # A bad hostfile: the solve stops before anything is meshed (no folder), naming it
        os.environ[foamrun.HOSTFILE_ENV] = missing
        folder = os.path.join(work, "solve")
        real = foamrun.FlowSolver(case, "/nonexistent-apps", 2, "coarse", print)
        expect_error(lambda: real.solve(folder, [0.0, 0.0, 0.0], 1.0), missing, "mpirun failed")
        check(not os.path.exists(folder), "a solve with a bad hostfile made its folder (meshing started)")
        moving = movingmesh.MovingMeshSolver(case, "/nonexistent-apps", 2, "coarse", 1, print)
        expect_error(lambda: moving.solve_coupled(folder, [0.0, 0.0, 0.0], 1.0), missing, "mpirun failed")
        check(not os.path.exists(folder), "a moving-mesh solve with a bad hostfile made its folder")
        # Serial solves never use it
        issued.clear()
        solver.np = 1
        solver._run_solver(case, "simpleFoam", "simpleFoam")
        check(issued == [("simpleFoam", ["simpleFoam"])], f"serial: {issued}")
    finally:
        os.environ.pop(foamrun.HOSTFILE_ENV, None)
    print("hostfile: command lines with and without a hostfile, 8 refusals naming the file, the runner's commands")


def do_hostfile_solve(args):
    work = fresh(args, "hostfileSolve")
    env = tool_environment(args.lib)
    real = shutil.which("mpirun", path=env.get("PATH"))
    check(real is not None, "no mpirun on PATH")
    bin_ = os.path.join(work, "bin")
    os.makedirs(bin_)
    record = os.path.join(work, "mpirun.args")
    wrapper = write(os.path.join(bin_, "mpirun"), f'#!/bin/sh\necho "$@" >> "{record}"\nexec "{real}" "$@"\n')
    os.chmod(wrapper, 0o755)
    hosts = write(os.path.join(work, "hosts"), "localhost slots=2\n")
    case = os.path.join(work, "case")
    shutil.copytree(LOOP_CASE, case)
    env.update(PATH=bin_ + os.pathsep + env["PATH"], **{foamrun.HOSTFILE_ENV: hosts})
    code = ("import sys; sys.path.insert(0, sys.argv[1]); from snapfoamloop import foamrun\n"
            "r = foamrun.FlowSolver(sys.argv[2], sys.argv[3], 2, 'coarse', print).solve(sys.argv[4], [0, 0, 0], 1.0)\n"
            "print('drag', r.drag, 'iterations', r.iterations)\n")
    folder = os.path.join(work, "solve")
    p = subprocess.run([PYTHON, "-c", code, os.path.abspath(SCRIPTS), case, args.apps, folder], capture_output=True,
                       text=True, env=env, timeout=TIMEOUT, cwd=work)
    out = p.stdout + p.stderr
    check(p.returncode == 0, f"the np-2 solve with a hostfile failed (exit {p.returncode})", out)
    with open(record) as f:
        calls = f.read().split("\n")
    check(any(c.startswith(f"--hostfile {hosts} -x LD_LIBRARY_PATH -x WM_PROJECT_DIR -x PATH -np 2 simpleFoam "
                           "-parallel") for c in calls),
          f"mpirun was called as {calls}")
    with open(os.path.join(folder, "log.simpleFoam")) as f:
        log = f.read()
    check(re.search(r"nProcs\s*:\s*2\b", log), "log.simpleFoam does not show 2 processes")
    print(f"hostfileSolve: {out.strip().splitlines()[-1]}; mpirun {calls[0]}")


# -- sbatch -------------------------------------------------------------------------------
def sbatch_parts(path):
    """(shebang, {option: value} of the #SBATCH lines sbatch reads, command lines)."""
    with open(path) as f:
        lines = f.read().splitlines()
    directives, commands, reading = {}, [], True
    for line in lines[1:]:
        s = line.strip()
        if reading and s.startswith("#SBATCH"):
            m = re.match(r"#SBATCH\s+--([\w-]+)=(\S+)$", s)
            check(m is not None, f"{path}: directive '{s}' is not --option=value")
            directives[m.group(1)] = m.group(2)
        elif s.startswith("#SBATCH"):
            raise Failure(f"{path}: '{s}' after the first command: sbatch would ignore it")
        elif s and not s.startswith("#"):
            reading = False
            commands.append(s)
    return lines[0], directives, commands


def do_sbatch(args):
    work = fresh(args, "sbatch")
    env = tool_environment(args.lib)
    case = os.path.join(work, "case")
    shutil.copytree(LOOP_CASE, case)
    key = aerostore.mesh_key(case, "coarse")
    # One row already in the store: it must not become a task
    store = aerostore.Store(case)
    store.add({"id": "s0001", "q": [0.5, 0.0, 0.0], "U": 9.0, "rho": 1.0, "lambda": 40.5, "forces": [0, 0, 0],
               "drag": 1.0, "lift": 0.0, "meshKey": key, "kind": "start", "reason": "", "cells": 1,
               "iterations": 1, "wall": 1.0, "converged": True, "mapped": False, "unmapped": [0, 0],
               "solvedAt": "2026-12-16T00:00:00+00:00"})
    rows = [{"q": [0.1, 0.2, 0.3], "U": 1.0}, {"q": [0.1, 0.2, 0.3], "U": 2.0, "kind": "explore"},
            {"q": [0.1, 0.2, 0.3], "U": 1.0 + 1e-12},            # the first again (to 1e-9): dropped
            {"q": [0.5, 0.0, 0.0], "U": 9.0},                    # in the store: not a task
            {"q": [0.0, 0.0, -1.0], "U": 3.0, "meshLevel": "coarse", "reason": "third"}]
    points = write(os.path.join(work, "points.json"), json.dumps(rows))
    jobs_dir = os.path.join(work, "jobs")
    status, out = studyjobs(env, "prepare", case, "--points", points, "--jobs", jobs_dir, "--mesh-level", "coarse",
                            "--np", "2", "--time", "02:30:00", "--mem", "6G", "--partition", "compute",
                            "--apps", args.apps, "--lib", args.lib)
    check(status == 0 and "3 tasks" in out and "1 rows already in the store" in out, "prepare failed", out)
    script = os.path.join(jobs_dir, "array.sbatch")
    check(os.stat(script).st_mode & stat.S_IXUSR, "array.sbatch is not executable")
    p = subprocess.run(["bash", "-n", script], capture_output=True, text=True)
    check(p.returncode == 0, f"bash -n {script}: {p.stderr}")
    shebang, d, commands = sbatch_parts(script)
    check(shebang == "#!/bin/bash", f"shebang {shebang}")
    expected = {"array": "0-2", "ntasks": "2", "time": "02:30:00", "mem": "6G", "partition": "compute",
                "output": os.path.join(jobs_dir, "logs", "task-%4a.out"), "job-name": "snapfoam-study",
                "cpus-per-task": "1"}
    check(d == expected, f"directives {d}, expected {expected}")
    # Slurm's %4a is the array index zero-padded to 4: the path the local run writes
    check(d["output"].replace("%4a", "0002") == jobs.log_path(jobs_dir, 2), "--output is not the task's log path")
    check(commands[-1] == f'exec {PYTHON} {STUDY_JOBS} task {jobs_dir} "$INDEX"', f"per-task command {commands[-1]}")
    check(any('SLURM_ARRAY_TASK_ID' in c for c in commands), "the index does not come from SLURM_ARRAY_TASK_ID")
    data = jobs.load(jobs_dir)
    got = [(t["index"], t["q"], t["U"], t["meshLevel"], t["kind"], t["meshKey"]) for t in data["tasks"]]
    want = [(0, [0.1, 0.2, 0.3], 1.0, "coarse", "job", key), (1, [0.1, 0.2, 0.3], 2.0, "coarse", "explore", key),
            (2, [0.0, 0.0, -1.0], 3.0, "coarse", "job", key)]
    check(got == want, f"tasks {got}, expected {want}")
    check(data["settings"]["np"] == 2 and data["case"] == case, f"settings {data['settings']}, case {data['case']}")
    check(aerostore.mesh_key(os.path.join(jobs_dir, "case"), "coarse") == key, "the job's case copy keys differently")
    # the same folder again is refused; --fresh starts over
    status, out = studyjobs(env, "prepare", case, "--points", points, "--jobs", jobs_dir, "--mesh-level", "coarse",
                            "--apps", args.apps, "--lib", args.lib)
    check(status == 2 and "already holds jobs" in out, "a second prepare into the same folder was not refused", out)
    # Throttle, and array ranges
    status, out = studyjobs(env, "prepare", case, "--points", points, "--jobs", jobs_dir, "--fresh", "--mesh-level",
                            "coarse", "--max-running", "2", "--apps", args.apps, "--lib", args.lib)
    _, d, _ = sbatch_parts(script)
    check(status == 0 and d["array"] == "0-2%2" and d["ntasks"] == "1" and "partition" not in d,
          f"--max-running 2: {d}", out)
    check(jobs.array_spec([8, 0, 1, 2, 5, 7]) == "0-2,5,7-8", f"array_spec: {jobs.array_spec([8, 0, 1, 2, 5, 7])}")
    # A sweep: velocities x mesh levels at one shape
    sweep_dir = os.path.join(work, "sweep")
    status, out = studyjobs(env, "prepare", case, "--q", "0.1", "0.2", "0.3", "--sweep", "U=1,2,4",
                            "--sweep", "meshLevel=coarse", "--jobs", sweep_dir, "--apps", args.apps, "--lib", args.lib)
    sweep = jobs.load(sweep_dir)["tasks"] if status == 0 else []
    check(status == 0 and [t["U"] for t in sweep] == [1.0, 2.0, 4.0] and {t["kind"] for t in sweep} == {"sweep"},
          "the sweep's tasks", out)
    # The continuation's requests.json
    req = write(os.path.join(work, "requests.json"), json.dumps(
        {"complete": False, "requests": [{"q": [0.1, 0.2, 0.3], "U": 5.0, "kind": "extend", "reason": "branch 0"}]}))
    status, out = studyjobs(env, "prepare", case, "--points", req, "--jobs", os.path.join(work, "req"),
                            "--mesh-level", "coarse", "--apps", args.apps, "--lib", args.lib)
    t = jobs.load(os.path.join(work, "req"))["tasks"] if status == 0 else []
    check(status == 0 and len(t) == 1 and t[0]["kind"] == "extend" and t[0]["reason"] == "branch 0",
          "requests.json as rows", out)
    # Bad inputs: exit 2 naming them, nothing written
    bad_cases = [([{"q": [1, 2], "U": 1}], [], "row 0: 'q'"),
                 ([{"q": [1, 2, 3], "U": 1}, {"q": [1, 2, 3], "U": -1}], [], "row 1: 'U'"),
                 ([{"q": [1, 2, 3], "U": 1, "meshLevel": "nope"}], [], "meshLevel 'nope'"),
                 ([{"q": [1, 2, 3], "U": 1, "speed": 3}], [], "unknown entries speed"),
                 ([{"q": [1, 2, 3], "U": 1}], ["--time", "soon"], "--time 'soon'"),
                 ([{"q": [1, 2, 3], "U": 1}], ["--mem", "lots"], "--mem 'lots'")]
    for i, (rows_, extra, needle) in enumerate(bad_cases):
        f = write(os.path.join(work, f"bad{i}.json"), json.dumps(rows_))
        d_ = os.path.join(work, f"bad{i}")
        status, out = studyjobs(env, "prepare", case, "--points", f, "--jobs", d_, "--mesh-level", "coarse",
                                "--apps", args.apps, "--lib", args.lib, *extra)
        check(status == 2 and needle in out and not os.path.exists(os.path.join(d_, "tasks.json")),
              f"bad input {i} ({needle}) not refused naming it", out)
    # The task script: an index out of range, no index
    p = subprocess.run(["bash", script, "7"], capture_output=True, text=True, env=env, timeout=60)
    check(p.returncode == 2 and "task index 7" in p.stdout + p.stderr and "tasks 0..2" in p.stdout + p.stderr,
          "task 7 of 3 not refused", p.stdout + p.stderr)
    env_no = {k: v for k, v in env.items() if k != "SLURM_ARRAY_TASK_ID"}
    p = subprocess.run(["bash", script], capture_output=True, text=True, env=env_no, timeout=60)
    check(p.returncode == 2 and "no task index" in p.stderr, "no task index not refused", p.stdout + p.stderr)
    print(f"sbatch: directives {expected}; tasks, sweep, requests.json, {len(bad_cases)} bad inputs, bad indices")


# -- local ------------------------------------------------------------------------------------
def task_interval(path):
    with open(path) as f:
        text = f.read()
    start = re.search(r"start (\d+\.\d+) \(epoch s\)", text)
    end = re.search(r"end (\d+\.\d+) \(epoch s\)", text)
    return (float(start.group(1)) if start else None, float(end.group(1)) if end else None, text)


def do_local(args):
    from continuationTest import unloaded_shape
    work = fresh(args, "local")
    env = tool_environment(args.lib)
    case = os.path.join(work, "case")
    shutil.copytree(LOOP_CASE, case)
    # A mesh level that fails (blockMesh: no backgroundCells), for task 2
    write(os.path.join(case, "system", "meshLevels", "broken"), "surfaceLevel (2 2);\n")
    q = unloaded_shape(case, args.apps, env)
    rows = [{"q": q, "U": 1.0}, {"q": q, "U": 1.5}, {"q": q, "U": 2.0, "meshLevel": "broken"}]
    points = write(os.path.join(work, "points.json"), json.dumps(rows))
    jobs_dir = os.path.join(work, "jobs")
    status, out = studyjobs(env, "prepare", case, "--points", points, "--jobs", jobs_dir, "--mesh-level", "coarse",
                            "--apps", args.apps, "--lib", args.lib)
    check(status == 0 and "3 tasks" in out, "prepare failed", out)
    store_path = os.path.join(case, "postProcessing", "aeroStore", "solves.json")

    def samples():
        if not os.path.isfile(store_path):
            return []
        with open(store_path) as f:
            return json.load(f)["samples"]

    # Nothing run yet: every task missing, by index, with its log path
    status, out = studyjobs(env, "collect", jobs_dir)
    for i in range(3):
        check(f"task {i} missing" in out and jobs.log_path(jobs_dir, i) in out, f"collect did not name task {i}", out)
    check(status == 1 and samples() == [], "collect before any run: exit 1, empty store", out)

    # The local run, 2 at a time: 0 and 1 solve, 2 fails and is reported with its log
    t0 = time.time()
    status, out = studyjobs(env, "run", jobs_dir, "--local", "2")
    first = time.time() - t0
    check(status == 1, f"the run with a failing task exited {status}, not 1", out)
    check(re.search(r"task 2 FAILED: .*blockMesh.*\(log " + re.escape(jobs.log_path(jobs_dir, 2)) + r"\)", out),
          "task 2's failure not reported by index with its log", out)
    check("task 0 " not in out.split("collect:")[-1] and "task 1 " not in out.split("collect:")[-1],
          "tasks 0/1 reported as not finished", out)
    check("2 added to the store" in out and "sbatch --array=2 " in out, "the summary of the first run", out)
    got = sorted((s["U"], s["meshKey"]) for s in samples())
    key = aerostore.mesh_key(case, "coarse")
    check(got == [(1.0, key), (1.5, key)], f"the store after the first run: {got}", out)
    intervals = {i: task_interval(jobs.log_path(jobs_dir, i)) for i in range(3)}
    for i in range(3):
        check(f"task {i} of 3 on" in intervals[i][2], f"task {i}'s log is not the task script's output:\n"
                                                        f"{intervals[i][2][-2000:]}")
    (s0, e0, _), (s1, e1, _), (s2, _, _) = intervals[0], intervals[1], intervals[2]
    check(None not in (s0, e0, s1, e1, s2), "a task log without its start/end times", out)
    check(s1 < e0 and s0 < e1, f"tasks 0 and 1 did not run at the same time: 0 {s0}-{e0}, 1 {s1}-{e1}")
    check(s2 >= min(e0, e1) - 0.5, f"task 2 started at {s2} before a slot was free (ends {e0}, {e1}): more than 2")
    before = {i: (os.path.getmtime(jobs.log_path(jobs_dir, i)), os.path.getmtime(jobs.result_path(jobs_dir, i)))
              for i in (0, 1)}

    # Fixed (in the job's copy of the case), the second run runs only task 2
    shutil.copy2(os.path.join(case, "system", "meshLevels", "coarse"),
                 os.path.join(jobs_dir, "case", "system", "meshLevels", "broken"))
    status, out = studyjobs(env, "run", jobs_dir, "--local", "2")
    check(status == 0, f"the second run exited {status}", out)
    check("2 finished (not run again), 1 to run" in out and "task 2 started" in out
          and "task 0 started" not in out and "task 1 started" not in out, "the second run reran finished tasks", out)
    check("1 added to the store, 2 already in it" in out, "the second collect", out)
    after = {i: (os.path.getmtime(jobs.log_path(jobs_dir, i)), os.path.getmtime(jobs.result_path(jobs_dir, i)))
             for i in (0, 1)}
    check(after == before, "tasks 0/1's logs or results changed in the second run")
    check(len(samples()) == 3 and sorted(s["U"] for s in samples()) == [1.0, 1.5, 2.0], "the store after the fix")
    # A third collect: nothing new, nothing run
    status, out = studyjobs(env, "collect", jobs_dir)
    check(status == 0 and "0 added to the store, 3 already in it" in out and len(samples()) == 3, "collect again", out)
    print(f"local: 3 tasks 2 at a time ({first:.1f} s), task 2's failure reported with its log, fixed and resumed "
          f"without rerunning 0 and 1, collect idempotent")


CHECKS = {"hostfile": do_hostfile, "hostfileSolve": do_hostfile_solve, "sbatch": do_sbatch, "local": do_local}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("check", choices=sorted(CHECKS))
    ap.add_argument("--work", required=True)
    ap.add_argument("--apps", default="")
    ap.add_argument("--lib", default="")
    args = ap.parse_args()
    args.apps, args.lib = os.path.abspath(args.apps), os.path.abspath(args.lib)
    t0 = time.time()
    try:
        CHECKS[args.check](args)
    except Failure as e:
        print(f"jobsTest {args.check}: FAILED: {e}", flush=True)
        return 1
    print(f"jobsTest {args.check}: passed ({time.time() - t0:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
