# SPDX-License-Identifier: GPL-3.0-or-later
"""Independent flow solves of a study as the tasks of one job array.

The solves of a study that do not depend on each other (the sample shapes
one round of the continuation study requests, a list of (q, U) points, a
sweep of velocities or mesh levels) are written into a job folder JOBS as
the tasks of one Slurm job array; scripts/studyJobs.py is the command. No
scheduler is written here: Slurm runs the array (sbatch), and on one
machine the same per-task script runs N at a time as plain subprocesses.

    JOBS/tasks.json     the rows (index, q, U, meshLevel, kind, reason, the
                        mesh key) and the settings (np, apps, lib, the
                        case whose store receives the results)
    JOBS/case/          the case's flow set-up as it was when the jobs were
                        written (foamrun.TEMPLATE_FILES): every task solves
                        from it, so an edit of the case afterwards changes
                        no task, and the mesh key is that of this copy
    JOBS/array.sbatch   the job array: #SBATCH directives (--array, --ntasks,
                        --time, --mem, --output per task) and the per-task
                        command; `bash JOBS/array.sbatch I` runs task I
                        without Slurm (what the local run does)
    JOBS/work/NNNN/     task NNNN's own solve folder (foamrun.FlowSolver, the
                        single-solve path of the loop and the continuation)
    JOBS/results/NNNN.json  its result: {"status": "ok", "sample": a store
                        sample (aerostore.sample_from)} or {"status":
                        "failed", "error": ...}; written atomically, last
    JOBS/logs/task-NNNN.out  its output (Slurm's --output, the local run's too)

A task whose result is ok is finished: it is not run again (the task exits
at once), so a resubmitted array or a second local run only runs what is
missing or failed. collect() imports finished results into the case's
store (aerostore.Store, under the continuation study's lock: one writer of
solves.json at a time); a result already in the store is not added twice.
Tasks never write the store themselves (many jobs, one file)."""
import itertools
import json
import os
import re
import shlex
import shutil
import subprocess
import sys
import time

from . import aerostore, coordinates, foamdict, foamrun, record
from .config import MAX_NP
from .lock import Lock

FORMAT = "snapfoam studyJobs 1"
MAX_TASKS = 10000             # a typo must not write a million-task array
SWEEPABLE = ("U", "meshLevel")
TIME_RE = re.compile(r"^(\d+-)?\d+(:\d\d){0,2}$")      # Slurm's --time: [D-]HH[:MM[:SS]] or minutes
MEM_RE = re.compile(r"^\d+[KMGT]?$")                 # Slurm's --mem: 4G, 4000M, ...


class JobsError(ValueError):
    """Bad rows, settings or job folder; the message names the input."""


def task_name(index):
    return f"{index:04d}"


def paths(jobs):
    jobs = os.path.abspath(jobs)
    return {"jobs": jobs, "tasks": os.path.join(jobs, "tasks.json"), "case": os.path.join(jobs, "case"),
            "script": os.path.join(jobs, "array.sbatch"), "work": os.path.join(jobs, "work"),
            "results": os.path.join(jobs, "results"), "logs": os.path.join(jobs, "logs"),
            "locks": os.path.join(jobs, "locks")}


def log_path(jobs, index):
    return os.path.join(paths(jobs)["logs"], f"task-{task_name(index)}.out")


def result_path(jobs, index):
    return os.path.join(paths(jobs)["results"], f"{task_name(index)}.json")


def work_path(jobs, index):
    return os.path.join(paths(jobs)["work"], task_name(index))


# -- rows ----------------------------------------------------------------------------
def rows_from_file(path):
    """The rows of a JSON file: a list of {"q", "U"[, "meshLevel", "kind",
    "reason"]}, or an object with such a list under "rows", "points" or
    "requests" (the continuation study's requests.json)."""
    try:
        with open(path) as f:
            data = json.load(f)
    except OSError as e:
        raise JobsError(f"cannot read {path}: {e.strerror}") from None
    except (ValueError, UnicodeDecodeError) as e:
        raise JobsError(f"{path} is not valid JSON: {e}") from None
    if isinstance(data, dict):
        lists = [k for k in ("rows", "points", "requests") if isinstance(data.get(k), list)]
        if not lists:
            raise JobsError(f"{path}: expected a list of rows or an object with 'rows', 'points' or 'requests'")
        data = data[lists[0]]
    if not isinstance(data, list):
        raise JobsError(f"{path}: expected a list of rows")
    return data


def sweep_rows(q, sweeps):
    """Rows of the Cartesian product of sweeps ["U=10,20", "meshLevel=coarse,fine"]
    at shape q (every row's kind is "sweep")."""
    axes = {}
    for text in sweeps:
        name, eq, values = text.partition("=")
        if not eq or name not in SWEEPABLE or not values:
            raise JobsError(f"--sweep '{text}': expected NAME=v1,v2,... with NAME one of {', '.join(SWEEPABLE)}")
        if name in axes:
            raise JobsError(f"--sweep '{text}': {name} swept twice")
        vals = [v.strip() for v in values.split(",") if v.strip()]
        if name == "U":
            try:
                vals = [float(v) for v in vals]
            except ValueError:
                raise JobsError(f"--sweep '{text}': a velocity is not a number") from None
        axes[name] = vals
    if "U" not in axes:
        raise JobsError("--sweep: no velocities (--sweep U=v1,v2,...)")
    names = list(axes)
    out = []
    for combo in itertools.product(*(axes[n] for n in names)):
        row = dict(zip(names, combo))
        row.update(q=list(q), kind="sweep", reason="sweep " + ", ".join(f"{n} {row[n]}" for n in names))
        out.append(row)
    return out


def check_rows(raw, n, default_level, levels_dir, where):
    """Validated rows [{q, U, meshLevel, kind, reason}], duplicates dropped
    (the same shape, velocity and mesh level once); JobsError naming the row."""
    rows = []
    for i, r in enumerate(raw):
        at = f"{where}: row {i}"
        if not isinstance(r, dict):
            raise JobsError(f"{at} is not an object with q and U")
        unknown = set(r) - {"q", "U", "meshLevel", "kind", "reason", "id"}
        if unknown:
            raise JobsError(f"{at}: unknown entries {', '.join(sorted(unknown))} (known: q, U, meshLevel, kind, reason)")
        q, U = r.get("q"), r.get("U")
        if not isinstance(q, list) or len(q) != n or not all(aerostore._finite(v) for v in q):
            raise JobsError(f"{at}: 'q' = {q!r} is not a list of {n} finite numbers (the coordinates of "
                            "constant/shellProperties: kinematics, then support/clamp)")
        if not aerostore._finite(U) or not U > 0:
            raise JobsError(f"{at}: 'U' = {U!r} is not a positive velocity")
        level = r.get("meshLevel", default_level)
        if level is None:
            raise JobsError(f"{at}: no meshLevel (give --mesh-level or a meshLevel per row)")
        if not isinstance(level, str) or "/" in level or not os.path.isfile(os.path.join(levels_dir, level)):
            have = sorted(os.listdir(levels_dir)) if os.path.isdir(levels_dir) else []
            raise JobsError(f"{at}: meshLevel {level!r}: no file {os.path.join(levels_dir, str(level))} "
                            f"(have: {', '.join(have) or 'none'})")
        kind = r.get("kind", "job")
        reason = r.get("reason", "")
        row = {"q": [float(v) for v in q], "U": float(U), "meshLevel": level,
               "kind": kind if isinstance(kind, str) and kind else "job",
               "reason": reason if isinstance(reason, str) else json.dumps(reason)}
        if not any(o["meshLevel"] == level and aerostore.same_shape(o["q"], row["q"])
                   and aerostore.same_velocity(o["U"], row["U"]) for o in rows):
            rows.append(row)
    if not rows:
        raise JobsError(f"{where}: no rows")
    if len(rows) > MAX_TASKS:
        raise JobsError(f"{where}: {len(rows)} rows, more than {MAX_TASKS} tasks")
    return rows


# -- the job folder ------------------------------------------------------------------
class Settings:
    """The scheduler settings of the array (each a Slurm option)."""

    def __init__(self, np_=1, time_limit="01:00:00", mem="4G", partition=None, account=None, max_running=None,
                 nodes=None, job_name="snapfoam-study"):
        if isinstance(np_, bool) or not isinstance(np_, int) or not 1 <= np_ <= MAX_NP:
            raise JobsError(f"np {np_!r} must be an integer in 1..{MAX_NP}")
        if not TIME_RE.match(time_limit or ""):
            raise JobsError(f"--time '{time_limit}' is not a Slurm time ([D-]HH:MM:SS, HH:MM or minutes)")
        if not MEM_RE.match(mem or ""):
            raise JobsError(f"--mem '{mem}' is not a Slurm memory size (4G, 4000M, ...)")
        for name, v in (("--partition", partition), ("--account", account), ("--job-name", job_name)):
            if v is not None and not re.match(r"^[\w.+-]+$", v):
                raise JobsError(f"{name} '{v}': letters, digits and ._+- only")
        if max_running is not None and (not isinstance(max_running, int) or max_running < 1):
            raise JobsError(f"--max-running {max_running!r} must be an integer >= 1")
        if nodes is not None and (not isinstance(nodes, int) or nodes < 1 or nodes > np_):
            raise JobsError(f"--nodes {nodes!r} must be an integer in 1..np ({np_})")
        self.np, self.time, self.mem, self.partition, self.account = np_, time_limit, mem, partition, account
        self.max_running, self.nodes, self.job_name = max_running, nodes, job_name

    def to_json(self):
        return dict(vars(self))


def array_spec(indices, max_running=None):
    """Slurm's --array value: ranges of consecutive indices, a %N throttle."""
    indices = sorted(set(indices))
    parts = []
    for _, group in itertools.groupby(enumerate(indices), key=lambda t: t[1] - t[0]):
        g = [v for _, v in group]
        parts.append(str(g[0]) if len(g) == 1 else f"{g[0]}-{g[-1]}")
    return ",".join(parts) + (f"%{max_running}" if max_running else "")


def sbatch_text(jobs, n_tasks, settings, python, repo, lib):
    """The job array script: directives, then the per-task command (task
    index: the first argument, else SLURM_ARRAY_TASK_ID)."""
    p = paths(jobs)
    q = shlex.quote
    lines = ["#!/bin/bash",
             f"# snapfoam: {n_tasks} independent flow solves as one job array, written by scripts/studyJobs.py",
             f"#   submit: sbatch {q(p['script'])}   (only some tasks: sbatch --array=1,4 ...)",
             f"#   one task without Slurm: bash {q(p['script'])} INDEX",
             f"#   collect into the store: {q(python)} {q(os.path.join(repo, 'scripts', 'studyJobs.py'))} "
             f"collect {q(p['jobs'])}",
             f"#SBATCH --job-name={settings.job_name}",
             f"#SBATCH --array={array_spec(range(n_tasks), settings.max_running)}",
             f"#SBATCH --ntasks={settings.np}",
             "#SBATCH --cpus-per-task=1"]
    if settings.nodes:
        lines.append(f"#SBATCH --nodes={settings.nodes}")
    lines += [f"#SBATCH --time={settings.time}",
              f"#SBATCH --mem={settings.mem}",
              f"#SBATCH --output={os.path.join(p['logs'], 'task-%4a.out')}"]
    if settings.partition:
        lines.append(f"#SBATCH --partition={settings.partition}")
    if settings.account:
        lines.append(f"#SBATCH --account={settings.account}")
    lines += ["set -eu",
              'INDEX="${1:-${SLURM_ARRAY_TASK_ID:-}}"',
              'if [ -z "$INDEX" ]; then echo "array.sbatch: no task index (argument or SLURM_ARRAY_TASK_ID)" >&2; '
              'exit 2; fi',
              f". {q(os.path.join(repo, 'scripts', 'environment.sh'))}",
              f'export LD_LIBRARY_PATH={q(lib)}"${{LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}}"',
              f"exec {q(python)} {q(os.path.join(repo, 'scripts', 'studyJobs.py'))} task {q(p['jobs'])} \"$INDEX\"",
              ""]
    return "\n".join(lines)


def snapshot_case(case, dest):
    """The flow set-up of `case` (foamrun.TEMPLATE_FILES) copied into dest."""
    if os.path.isdir(dest):
        shutil.rmtree(dest)
    os.makedirs(os.path.join(dest, "constant"))
    for rel in foamrun.TEMPLATE_FILES:
        src = os.path.join(case, rel)
        if os.path.isdir(src):
            shutil.copytree(src, os.path.join(dest, rel))
        elif os.path.isfile(src):
            shutil.copy2(src, os.path.join(dest, rel))


def prepare(case, jobs, raw_rows, where, settings, apps, lib, repo, python, default_level=None, keep_fields=False):
    """Write the job folder for the rows not already in the case's store.
    Returns (tasks.json's content, rows found in the store)."""
    case = os.path.abspath(case)
    p = paths(jobs)
    if os.path.exists(p["tasks"]):
        raise JobsError(f"{p['jobs']} already holds jobs ({p['tasks']}): run or collect them, or give --fresh")
    try:
        n = len(coordinates.coordinate_names(case))
        rho = aerostore.read_rho(case)
        foamrun.FlowConditions(case)
    except foamdict.DictError as e:
        raise JobsError(str(e)) from None
    rows = check_rows(raw_rows, n, default_level, os.path.join(case, "system", "meshLevels"), where)
    store = aerostore.Store(case)
    try:
        store.load()
    except aerostore.StoreError as e:
        raise JobsError(str(e)) from None
    keys = {}
    for level in sorted({r["meshLevel"] for r in rows}):
        try:
            keys[level] = aerostore.mesh_key(case, level)
        except foamdict.DictError as e:
            raise JobsError(str(e)) from None
    todo, stored = [], []
    for r in rows:
        r["meshKey"] = keys[r["meshLevel"]]
        (stored if store.find(r["q"], r["U"], r["meshKey"]) else todo).append(r)
    if not todo:
        return None, stored
    for i, r in enumerate(todo):
        r["index"] = i
    for d in (p["jobs"], p["work"], p["results"], p["logs"], p["locks"]):
        os.makedirs(d, exist_ok=True)
    snapshot_case(case, p["case"])
    # The copy must key as the case does (it holds every input of the key)
    for level, key in keys.items():
        if aerostore.mesh_key(p["case"], level) != key:
            raise JobsError(f"{p['case']}: the copy of the case does not give the case's mesh key for {level}")
    payload = {"format": FORMAT, "case": case, "apps": os.path.abspath(apps), "lib": os.path.abspath(lib),
               "rho": rho, "coordinates": n, "keepFields": bool(keep_fields), "settings": settings.to_json(),
               "written": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()), "tasks": todo}
    payload["checksum"] = record.checksum(payload)
    record.atomic_write(p["script"], sbatch_text(p["jobs"], len(todo), settings, python, repo, lib))
    os.chmod(p["script"], 0o755)
    record.atomic_write(p["tasks"], json.dumps(payload, indent=1))
    return payload, stored


def load(jobs):
    """tasks.json of a job folder, checked; JobsError naming the file."""
    path = paths(jobs)["tasks"]
    try:
        with open(path) as f:
            data = json.load(f)
    except FileNotFoundError:
        raise JobsError(f"no {path}: not a job folder (scripts/studyJobs.py prepare writes one)") from None
    except (OSError, ValueError, UnicodeDecodeError) as e:
        raise JobsError(f"cannot read {path}: {e}") from None
    if not isinstance(data, dict) or data.get("format") != FORMAT or "checksum" not in data:
        raise JobsError(f"{path} is not a '{FORMAT}' job list")
    stored = data.pop("checksum")
    if stored != record.checksum(data):
        raise JobsError(f"{path}: checksum mismatch (edited or corrupted)")
    return data


# -- one task ------------------------------------------------------------------------
def read_result(jobs, index):
    """The task's result (a dict), or None when there is none readable."""
    try:
        with open(result_path(jobs, index)) as f:
            data = json.load(f)
    except (OSError, ValueError, UnicodeDecodeError):
        return None
    return data if isinstance(data, dict) and data.get("index") == index else None


def finished(jobs, index):
    r = read_result(jobs, index)
    return r is not None and r.get("status") == "ok" and isinstance(r.get("sample"), dict)


def run_task(jobs, index, foam_path=lambda p: p, drop_fields=None, log=print):
    """Task `index` of the job folder: its row solved by foamrun.FlowSolver in
    JOBS/work/NNNN, the result written to JOBS/results/NNNN.json. Returns the
    exit status (0 solved or already finished, 1 failed, 3 running elsewhere)."""
    data = load(jobs)
    tasks = data["tasks"]
    if isinstance(index, bool) or not isinstance(index, int) or not 0 <= index < len(tasks):
        raise JobsError(f"task index {index!r}: the job folder {paths(jobs)['jobs']} has tasks 0..{len(tasks) - 1}")
    row = tasks[index]
    host = os.uname().nodename
    if finished(jobs, index):
        log(f"task {index}: already finished ({result_path(jobs, index)}): not run again")
        return 0
    lock = Lock(os.path.join(paths(jobs)["locks"], f"task-{task_name(index)}.lock"), f"run of task {index}")
    try:
        lock.acquire()
    except Exception as e:   # LockBusy or OSError
        log(f"task {index}: {e}")
        return 3
    try:
        folder = work_path(jobs, index)
        t0 = time.time()
        log(f"task {index} of {len(tasks)} on {host}, pid {os.getpid()}, start {t0:.3f} (epoch s): "
            f"U {row['U']} m/s, q ({', '.join(f'{v:.6g}' for v in row['q'])}), mesh {row['meshLevel']}, "
            f"np {data['settings']['np']}, folder {folder}")
        template = paths(jobs)["case"]
        out = {"index": index, "host": host, "log": log_path(jobs, index), "folder": folder}
        try:
            key = aerostore.mesh_key(template, row["meshLevel"])
            solver = foamrun.FlowSolver(foam_path(template), data["apps"], data["settings"]["np"], row["meshLevel"],
                                        lambda m: log(m))
            os.makedirs(paths(jobs)["work"], exist_ok=True)
            r = solver.solve(foam_path(folder), row["q"], row["U"], None)
        except (foamrun.StageError, foamdict.DictError, OSError) as e:
            out.update(status="failed", error=str(e), wall=round(time.time() - t0, 3))
            record.atomic_write(result_path(jobs, index), json.dumps(out, indent=1))
            log(f"task {index}: FAILED after {time.time() - t0:.1f} s: {e}")
            return 1
        sample = aerostore.sample_from(r, None, row["q"], row["U"], data["rho"], key, row["kind"],
                                       row["reason"] or f"studyJobs task {index}")
        if key != row["meshKey"]:
            log(f"task {index}: warning: the mesh key of {template} changed since the jobs were written")
        if drop_fields and not data.get("keepFields"):
            drop_fields(folder)
        out.update(status="ok", sample=sample, wall=round(time.time() - t0, 3))
        record.atomic_write(result_path(jobs, index), json.dumps(out, indent=1))
        log(f"task {index}: done, end {time.time():.3f} (epoch s), {r.wall:.1f} s: drag {r.drag:.6g} N, lift "
            f"{r.lift:.6g} N, {r.iterations} iterations, {r.data.get('cells', '?')} cells ({result_path(jobs, index)})")
        return 0
    finally:
        lock.release()


# -- the local run: the same script, N at a time ---------------------------------------
def run_local(jobs, n_parallel, log=print, poll=0.2):
    """Every unfinished task of the job folder, `bash JOBS/array.sbatch I`,
    at most n_parallel at a time, output to the task's log (the path Slurm's
    --output gives). Returns {index: exit status} of the tasks it ran."""
    data = load(jobs)
    p = paths(jobs)
    todo = [t["index"] for t in data["tasks"] if not finished(jobs, t["index"])]
    done = len(data["tasks"]) - len(todo)
    log(f"studyJobs: {len(data['tasks'])} tasks, {done} finished (not run again), {len(todo)} to run, "
        f"{n_parallel} at a time, np {data['settings']['np']} each")
    if n_parallel * data["settings"]["np"] > (os.cpu_count() or 1):
        log(f"studyJobs: warning: {n_parallel} x np {data['settings']['np']} processes on {os.cpu_count()} cores")
    running, status = {}, {}
    pending = list(todo)
    try:
        while pending or running:
            while pending and len(running) < n_parallel:
                i = pending.pop(0)
                os.makedirs(p["logs"], exist_ok=True)
                out = open(log_path(jobs, i), "w")
                proc = subprocess.Popen(["bash", p["script"], str(i)], stdout=out, stderr=subprocess.STDOUT,
                                        stdin=subprocess.DEVNULL, start_new_session=True)
                out.close()
                running[i] = proc
                log(f"studyJobs: task {i} started (pid {proc.pid}, log {log_path(jobs, i)})")
            time.sleep(poll)
            for i, proc in list(running.items()):
                rc = proc.poll()
                if rc is not None:
                    del running[i]
                    status[i] = rc
                    log(f"studyJobs: task {i} ended, exit {rc}")
    except BaseException:
        for proc in running.values():
            try:
                os.killpg(proc.pid, 15)
            except ProcessLookupError:
                pass
        for proc in running.values():
            proc.wait()
        raise
    return status


# -- collect -------------------------------------------------------------------------
def one_line(error, limit=300):
    """A failed task's error in one line: its first line and each failed
    stage's first line (the whole text stays in the result and the log)."""
    lines = [ln.strip() for ln in str(error).splitlines() if ln.strip()]
    keep = [ln.rstrip(":") for ln in lines[:1]] + [ln for ln in lines[1:] if re.match(r"^[\w.]+ failed: ", ln)]
    text = "; ".join(dict.fromkeys(keep))
    return text if len(text) <= limit else text[:limit - 3] + "..."


def collect(jobs, log=print):
    """Finished tasks' samples into the case's store (each once); every task
    not finished reported by index with its log. Returns (added, already
    stored, [(index, what, log)] not finished)."""
    data = load(jobs)
    case = data["case"]
    lock = Lock(os.path.join(case, "postProcessing", "continuation.lock"), "writer of the store (continuation study "
                "or studyJobs collect)")
    lock.acquire()
    try:
        store = aerostore.Store(case)
        store.load()
        added, already, missing = 0, 0, []
        for t in data["tasks"]:
            i = t["index"]
            r = read_result(jobs, i)
            lp = log_path(jobs, i)
            where = lp if os.path.isfile(lp) else f"{lp} (absent: never started here)"
            if r is None:
                missing.append((i, "missing (not run, still running, or killed before it ended)", where))
            elif r.get("status") != "ok":
                missing.append((i, f"FAILED: {one_line(r.get('error', '?'))}", where))
            else:
                s = dict(r["sample"])
                if store.find(s["q"], s["U"], s["meshKey"]) is not None:
                    already += 1
                    continue
                s["id"] = store.next_id()
                store.add(s)
                added += 1
        return added, already, missing
    finally:
        lock.release()
