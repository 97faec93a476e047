#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Independent flow solves of a study as a Slurm job array (or N at a time here).

Usage:
  studyJobs.py prepare CASE (--points FILE | --q Q.. --sweep U=v,.. [--sweep meshLevel=a,..])
                       [--jobs DIR] [--mesh-level L] [--np N] [--time T] [--mem M]
                       [--partition P] [--account A] [--nodes K] [--max-running N]
                       [--apps DIR] [--lib DIR] [--keep-fields] [--fresh]
  studyJobs.py run JOBS --local N     the unfinished tasks, N at a time, then collect
  studyJobs.py collect JOBS           finished tasks into CASE's store; the others by index
  studyJobs.py task JOBS INDEX        one task (what array.sbatch runs)
  studyJobs.py key CASE [--mesh-level L]  the store's mesh key (shellContinuation -meshKey)

prepare writes the job folder (default CASE/studyJobs/<job name>; see
scripts/snapfoamloop/jobs.py for its files) with one task per row that is
not already in CASE/postProcessing/aeroStore/solves.json, and the job array
JOBS/array.sbatch. Rows: --points FILE, a JSON list of {"q": [...], "U": m/s
[, "meshLevel", "kind", "reason"]} or an object with such a list under
"rows", "points" or "requests" (the continuation study's requests.json:
the sample shapes one round asks for); or --q with --sweep, the Cartesian
product of the swept values at shape q. The mesh level of a row without
one: --mesh-level, else system/continuation's meshLevel.

Then either `sbatch JOBS/array.sbatch` (Slurm: one array task per row,
--ntasks np, each in its own JOBS/work/NNNN, its output in
JOBS/logs/task-NNNN.out) and, when the array is done, `studyJobs.py collect
JOBS`; or `studyJobs.py run JOBS --local N`, which runs the same script
(`bash JOBS/array.sbatch I`) for N tasks at a time on this machine and
collects. Both are resumable: a finished task is never run again, collect
adds each result to the store once and names every task not finished by
index with its log; resubmit only those with `sbatch --array=I,J ...`.

Flow solves over MPI across machines: SNAPFOAM_MPI_HOSTFILE=FILE (an Open
MPI hostfile, `host slots=N` per line) makes every flow solve with np > 1 run
`mpirun --hostfile FILE -np N`; inside a Slurm job leave it unset (mpirun
takes the job's allocation). docs/benchmarks.md, "Past one machine".

Exit status: 0 done (collect: every task finished and stored), 1 failed or
missing tasks, 2 bad inputs.
"""
import argparse
import shutil
import json
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

import continuationStudy  # noqa: E402  (drop_fields: one definition)
import velocityLoop  # noqa: E402  (foam_path, integer_at_least, InputError)
from snapfoamloop import aerostore, foamdict, jobs  # noqa: E402
from snapfoamloop.lock import LockBusy  # noqa: E402

REPO = os.path.dirname(HERE)
InputError = velocityLoop.InputError


def log(msg):
    print(msg, flush=True)


def default_level(case):
    path = os.path.join(case, "system", "continuation")
    if not os.path.isfile(path):
        return None
    try:
        return foamdict.Entries(foamdict.read(path), path).word("meshLevel")
    except foamdict.DictError as e:
        raise InputError(str(e)) from None


def report(jobs_dir, added, already, missing, n):
    log(f"studyJobs: collect: {n} tasks, {n - len(missing)} finished: {added} added to the store, "
        f"{already} already in it")
    for i, what, where in missing:
        log(f"studyJobs: task {i} {what} (log {where})")
    if missing:
        idx = ",".join(str(i) for i, _, _ in missing)
        log(f"studyJobs: {len(missing)} tasks not finished; run them again: sbatch --array={idx} "
            f"{jobs.paths(jobs_dir)['script']}  or  studyJobs.py run {jobs.paths(jobs_dir)['jobs']} --local N")
        return 1
    return 0


def do_collect(jobs_dir):
    data = jobs.load(jobs_dir)
    try:
        added, already, missing = jobs.collect(jobs_dir, log)
    except LockBusy as e:
        raise InputError(str(e)) from None
    except aerostore.StoreError as e:
        log(f"studyJobs: FAILED: {e}")
        return 1
    log(f"studyJobs: store {aerostore.Store(data['case']).path}")
    return report(jobs_dir, added, already, missing, len(data["tasks"]))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="command", required=True)
    at_least_1 = velocityLoop.integer_at_least(1, "must be at least 1")
    build = os.environ.get("SNAPFOAM_BUILD_DIR", os.path.join(REPO, "build"))

    p = sub.add_parser("prepare", help="write the job folder and array.sbatch")
    p.add_argument("case")
    src = p.add_mutually_exclusive_group(required=True)
    src.add_argument("--points", help="JSON file of rows (or a requests.json)")
    src.add_argument("--sweep", action="append", help="NAME=v1,v2,.. (NAME: U or meshLevel); with --q")
    p.add_argument("--q", type=float, nargs="+", help="the shape of a sweep")
    p.add_argument("--jobs", help="the job folder (default CASE/studyJobs/<job name>)")
    p.add_argument("--job-name", default="study")
    p.add_argument("--mesh-level", help="mesh level of rows without one (default: system/continuation's)")
    p.add_argument("--np", type=at_least_1, default=1, help="processes per flow solve (Slurm --ntasks)")
    p.add_argument("--time", default="01:00:00", help="Slurm --time per task")
    p.add_argument("--mem", default="4G", help="Slurm --mem per task (per node)")
    p.add_argument("--partition")
    p.add_argument("--account")
    p.add_argument("--nodes", type=at_least_1, help="Slurm --nodes per task (default: Slurm's choice)")
    p.add_argument("--max-running", type=at_least_1, help="at most this many tasks at once (--array=..%%N)")
    p.add_argument("--apps", default=os.path.join(build, "apps"), help="folder of shellSurface")
    p.add_argument("--lib", default=os.path.join(build, "src", "foamCoupling"),
                   help="folder of libsnapfoamFoamCoupling.so")
    p.add_argument("--keep-fields", action="store_true", help="keep every task's mesh and fields")
    p.add_argument("--fresh", action="store_true", help="discard an existing job folder first")

    r = sub.add_parser("run", help="run the unfinished tasks here, N at a time, then collect")
    r.add_argument("jobs")
    r.add_argument("--local", type=at_least_1, required=True, metavar="N")

    c = sub.add_parser("collect", help="finished tasks into the store")
    c.add_argument("jobs")

    t = sub.add_parser("task", help="one task (what array.sbatch runs)")
    t.add_argument("jobs")
    t.add_argument("index")

    k = sub.add_parser("key", help="the mesh key of CASE for a mesh level")
    k.add_argument("case")
    k.add_argument("--mesh-level")

    a = ap.parse_args(argv)
    try:
        if a.command == "prepare":
            case = os.path.abspath(a.case)
            if not os.path.isdir(case):
                raise InputError(f"case directory {case} does not exist")
            if a.points:
                rows, where = jobs.rows_from_file(a.points), a.points
            else:
                if not a.q:
                    raise InputError("--sweep needs --q (the shape)")
                rows, where = jobs.sweep_rows(a.q, a.sweep), "--sweep"
            settings = jobs.Settings(a.np, a.time, a.mem, a.partition, a.account, a.max_running, a.nodes,
                                     f"snapfoam-{a.job_name}")
            jobs_dir = os.path.abspath(a.jobs or os.path.join(case, "studyJobs", a.job_name))
            if a.fresh and os.path.isdir(jobs_dir):
                shutil.rmtree(jobs_dir)
            for tool in ("shellSurface",):
                if not os.access(os.path.join(a.apps, tool), os.X_OK):
                    raise InputError(f"no {os.path.join(a.apps, tool)}: run ./Allwmake first (or give --apps)")
            python = os.environ.get("SNAPFOAM_PYTHON", "/usr/bin/python3")
            payload, stored = jobs.prepare(case, jobs_dir, rows, where, settings, a.apps, a.lib, REPO, python,
                                           a.mesh_level or default_level(case), a.keep_fields)
            if payload is None:
                log(f"studyJobs: all {len(stored)} rows are already in the store: no task written")
                return 0
            n = len(payload["tasks"])
            log(f"studyJobs: {n} tasks in {jobs_dir} ({len(stored)} rows already in the store, not made tasks), "
                f"np {a.np}, mesh {', '.join(sorted({t['meshLevel'] for t in payload['tasks']}))}")
            log(f"studyJobs: Slurm: sbatch {jobs.paths(jobs_dir)['script']}, then studyJobs.py collect {jobs_dir}")
            log(f"studyJobs: here: studyJobs.py run {jobs_dir} --local N")
            return 0
        if a.command == "task":
            try:
                index = int(a.index)
            except ValueError:
                raise InputError(f"task index '{a.index}' is not an integer") from None
            return jobs.run_task(a.jobs, index, velocityLoop.foam_path, continuationStudy.drop_fields, log)
        if a.command == "run":
            status = jobs.run_local(a.jobs, a.local, log)
            failed = sorted(i for i, rc in status.items() if rc != 0)
            log(f"studyJobs: local run: {len(status)} tasks ran, {len(failed)} exited non-zero"
                + (f" ({', '.join(map(str, failed))})" if failed else ""))
            return do_collect(a.jobs)
        if a.command == "collect":
            return do_collect(a.jobs)
        if a.command == "key":
            case = os.path.abspath(a.case)
            level = a.mesh_level or default_level(case)
            if not level:
                raise InputError("no --mesh-level and no system/continuation meshLevel")
            print(aerostore.mesh_key(case, level))
            return 0
    except (jobs.JobsError, foamdict.DictError) as e:
        raise InputError(str(e)) from None
    return 2


if __name__ == "__main__":
    try:
        sys.exit(main())
    except InputError as e:
        sys.exit(print(f"studyJobs: {e}", file=sys.stderr) or 2)
    except KeyboardInterrupt:
        sys.exit(print("studyJobs: interrupted; finished tasks are kept (run again to resume)", file=sys.stderr)
                 or 130)
