#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Every equilibrium branch of the shell under the flow: the continuation study.

Usage: continuationStudy.py [CASE] [--np N] [--apps DIR] [--max-solves N] [--fresh]

At a fixed shape the pressure forces scale with the dynamic pressure,
F(q, U) = lambda c(q) with lambda = 1/2 rho U^2, so the equilibria under the
flow are grad E(q) = lambda c(q). shellContinuation (build/apps) fits a model
of c(q) to the flow solves of the case's store, traces every branch by
pseudo-arclength continuation and writes CASE/postProcessing/continuation/
(branches.csv, folds.json, requests.json); requests.json lists the flow
solves it still needs ({"complete": false, "requests": [{"q", "U", "kind",
"reason"}], "incomplete": [why not complete]}). This driver closes the loop:

    run shellContinuation -case CASE -meshKey KEY (the stored solves of this
    mesh key only; nonzero exit: stop with its message)
    read requests.json; complete: done; not complete and no solve requested
    (seeds left unexplored once the exploration budget is spent, a failed or
    unmatched verification): done, the diagram finished but incomplete (its
    reasons, folds.json's unexploredSeeds and failedVerifications logged)
    solve each request not already in the store (CASE/continuationWork/<id>/,
    the previous solution mapped from the nearest stored solve whose fields
    are still there), add it to the store (saved after every solve), print
    progress; then run shellContinuation again

The store (CASE/postProcessing/aeroStore/solves.json, snapfoamloop/aerostore.py)
is keyed by shape, mesh key and velocity: a request already in it costs no
CFD, so a second run of a finished study runs shellContinuation once and no
flow solve, and a killed study resumes losing at most the solve in progress.
Settings in CASE/system/continuation (maxSolves, np, meshLevel; the entries of
shellContinuation live in the same file and are its own). maxSolves bounds the
flow solves of the study on this mesh (the store's samples of its mesh key):
reaching it with requests still open is an error (the outputs of the last
shellContinuation run stay; raise maxSolves and run again). One study per
case at a time (CASE/postProcessing/continuation.lock). At the end
continuation.png (snapfoamloop/plotcontinuation.py). --fresh discards the
store, the outputs and the work folder first (all stored CFD is lost).
Exit status 0 when the diagram is complete; 3 when it is finished but
incomplete (no flow solve requested, yet not complete: the outputs, the cost
and continuation.png are written as for a complete one); 1 on a failed flow
solve, a failed shellContinuation, the budget reached or requests only of
solves already stored; 2 on bad inputs.
"""
import argparse
import json
import os
import shutil
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import velocityLoop  # noqa: E402  (foam_path, integer_at_least, fmt, InputError: one definition)
from snapfoamloop import aerostore, coordinates, foamdict, foamrun, plotcontinuation  # noqa: E402
from snapfoamloop.config import MAX_NP  # noqa: E402
from snapfoamloop.lock import Lock, LockBusy  # noqa: E402

InputError = velocityLoop.InputError
fmt = velocityLoop.fmt

INCOMPLETE = 3         # exit status: finished, no solve requested, yet not complete
MAX_SOLVES = 10000     # a typo must not start a study that never ends
KEEP_FIELDS = 3        # solve folders whose mesh and fields are kept (to map from); the others keep logs only
KINDS = ("start", "scaling", "extend", "explore", "verify")   # request kinds shellContinuation writes (any word is accepted)


class StudyFailed(Exception):
    """A failed flow solve, a failed shellContinuation or the budget reached: exit 1.
    outputs_current: shellContinuation's last outputs are whole (the budget
    reached), so the partial diagram is plotted."""

    def __init__(self, message, outputs_current=False):
        super().__init__(message)
        self.outputs_current = outputs_current


class ContinuationConfig:
    """The driver's entries of CASE/system/continuation (every one required;
    the other entries belong to shellContinuation and are not read here)."""

    def __init__(self, case):
        self.path = os.path.join(case, "system", "continuation")
        if not os.path.isfile(self.path):
            raise foamdict.DictError(f"missing {self.path} (the continuation study's dictionary)")
        e = foamdict.Entries(foamdict.read(self.path), self.path)
        self.maxSolves = e.integer("maxSolves", minimum=1, maximum=MAX_SOLVES)
        self.np = e.integer("np", minimum=1, maximum=MAX_NP)
        self.meshLevel = e.word("meshLevel")
        levels = os.path.join(case, "system", "meshLevels")
        if "/" in self.meshLevel or not os.path.isfile(os.path.join(levels, self.meshLevel)):
            have = sorted(os.listdir(levels)) if os.path.isdir(levels) else []
            raise foamdict.DictError(f"{self.path}: entry 'meshLevel' = {self.meshLevel}: no file "
                                     f"{os.path.join(levels, self.meshLevel)} (have: {', '.join(have) or 'none'})")


def read_requests(path, n):
    """(complete, [request], [why not complete]) from shellContinuation's
    requests.json (its 'incomplete' list is optional); StudyFailed naming the
    file and the entry when it is not what the tool promises."""
    try:
        with open(path) as f:
            data = json.load(f)
    except FileNotFoundError:
        raise StudyFailed(f"shellContinuation exited 0 but wrote no {path}") from None
    except (ValueError, UnicodeDecodeError) as e:
        raise StudyFailed(f"{path} is not valid JSON: {e}") from None
    if not isinstance(data, dict) or not isinstance(data.get("complete"), bool) \
            or not isinstance(data.get("requests"), list):
        raise StudyFailed(f"{path}: expected {{\"complete\": true|false, \"requests\": [...]}}")
    out = []
    for i, r in enumerate(data["requests"]):
        where = f"{path}: request {i}"
        if not isinstance(r, dict):
            raise StudyFailed(f"{where} is not an object")
        q, U = r.get("q"), r.get("U")
        if not isinstance(q, list) or len(q) != n or not all(aerostore._finite(v) for v in q):
            raise StudyFailed(f"{where}: 'q' = {q!r} is not a list of {n} finite numbers "
                              f"(the coordinates of constant/shellProperties: kinematics, then support/clamp)")
        if not aerostore._finite(U) or not U > 0:
            raise StudyFailed(f"{where}: 'U' = {U!r} is not a positive velocity")
        kind = r.get("kind", "")
        if not isinstance(kind, str) or not kind:
            raise StudyFailed(f"{where}: 'kind' = {kind!r} is not a word ({', '.join(KINDS)})")
        reason = r.get("reason", "")
        out.append({"q": [float(v) for v in q], "U": float(U), "kind": kind,
                    "reason": reason if isinstance(reason, str) else json.dumps(reason)})
    if data["complete"] and out:
        raise StudyFailed(f"{path}: complete is true but {len(out)} requests are listed")
    incomplete = data.get("incomplete", [])
    if not isinstance(incomplete, list) or not all(isinstance(w, str) for w in incomplete):
        raise StudyFailed(f"{path}: 'incomplete' = {incomplete!r} is not a list of reasons (strings)")
    if data["complete"] and incomplete:
        raise StudyFailed(f"{path}: complete is true but 'incomplete' lists {incomplete}")
    return data["complete"], out, incomplete


def has_fields(folder):
    """A solve folder mapFields can read: its mesh and a solution time."""
    if not os.path.isdir(os.path.join(folder, "constant", "polyMesh")):
        return False
    return any(d != "0" and d.replace(".", "", 1).replace("e-", "", 1).isdigit() for d in os.listdir(folder))


def drop_fields(folder):
    """Mesh and fields of a finished solve (logs, system/ and postProcessing/ stay)."""
    if not os.path.isdir(folder):
        return
    for sub in os.listdir(folder):
        full = os.path.join(folder, sub)
        if sub == "constant":
            shutil.rmtree(os.path.join(full, "polyMesh"), ignore_errors=True)
        elif sub == "0" or sub.startswith("processor") or sub.replace(".", "", 1).replace("e-", "", 1).isdigit():
            shutil.rmtree(full, ignore_errors=True)


def record_cost(path, store, key, new, wall):
    """The diagram's cost in folds.json (shellContinuation writes the rest):
    its flow solves on this mesh and their summed wall time (each solve's own,
    from the store: what the diagram cost however many runs it took), this
    run's new solves and its wall time."""
    with open(path) as f:
        folds = json.load(f)
    mine = [s for s in store.samples if s["meshKey"] == key]
    folds["cost"] = {"flowSolves": len(mine), "flowSolveWall_s": round(sum(float(s.get("wall") or 0.0) for s in mine), 1),
                     "newFlowSolvesThisRun": new, "thisRunWall_s": round(wall, 1)}
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        json.dump(folds, f, indent=2)
    os.replace(tmp, path)


class Study:
    def __init__(self, a, case, work, apps, cfg, names, rho, key, store, log):
        self.a, self.case, self.work, self.apps, self.cfg = a, case, work, apps, cfg
        self.names, self.rho, self.key, self.store, self.log = names, rho, key, store, log
        self.out_dir = os.path.join(case, "postProcessing", "continuation")
        self.requests_path = os.path.join(self.out_dir, "requests.json")
        self.solver = foamrun.FlowSolver(case, apps, cfg.np, cfg.meshLevel, log)
        self.walls = []       # this session's solve times (the estimate of the time left)
        # Folders whose mesh and fields are kept (newest last): those of an
        # earlier run that still have them, at most KEEP_FIELDS
        kept = [os.path.join(work, s["id"]) for s in store.samples if s["meshKey"] == key]
        self.recent = [f for f in kept if has_fields(f)]
        for old in self.recent[:-KEEP_FIELDS]:
            drop_fields(old)
        self.recent = self.recent[-KEEP_FIELDS:]

    def continuation(self, round_):
        """Run shellContinuation once on the solves of this mesh key; its log
        in the work folder (log.shellContinuation, and .N per round)."""
        tool = os.path.join(self.apps, "shellContinuation")
        if os.path.exists(self.requests_path):
            os.remove(self.requests_path)  # never read a previous run's requests as this one's
        foam_case = velocityLoop.foam_path(self.case)
        log_path = os.path.join(self.work, "log.shellContinuation")
        t0 = time.time()
        try:
            p = subprocess.run([tool, "-case", foam_case, "-meshKey", self.key], capture_output=True, text=True,
                               cwd=foam_case,
                               env=dict(os.environ, PWD=foam_case))
        except OSError as e:
            raise StudyFailed(f"cannot run {tool}: {e.strerror}") from None
        with open(log_path, "w") as f:
            f.write(p.stdout + p.stderr)
        shutil.copy2(log_path, f"{log_path}.{round_}")
        if p.returncode != 0:
            tail = "\n".join((p.stdout + p.stderr).strip().splitlines()[-20:])
            raise StudyFailed(f"shellContinuation failed (exit {p.returncode}, log {log_path}):\n{tail}")
        return time.time() - t0

    def map_source(self, q):
        s = self.store.nearest(q, self.key, lambda s: has_fields(os.path.join(self.work, s["id"])))
        return os.path.join(self.work, s["id"]) if s else None

    def solve(self, req, index, total_open):
        n_before = self.store.count(self.key)
        sid = self.store.next_id()
        folder = os.path.join(self.work, sid)
        previous = self.map_source(req["q"])
        try:
            r = self.solver.solve(folder, req["q"], req["U"], previous)
        except foamrun.StageError as e:
            raise StudyFailed(f"flow solve {sid} ({req['kind']}, U = {fmt(req['U'])} m/s, q = "
                              f"({', '.join(fmt(v) for v in req['q'])})) FAILED: {e}") from None
        sample = aerostore.sample_from(r, sid, req["q"], req["U"], self.rho, self.key, req["kind"], req["reason"])
        self.store.add(sample)
        # Disk: only the newest KEEP_FIELDS solves keep mesh and fields (the mapping sources)
        self.recent.append(folder)
        for old in self.recent[:-KEEP_FIELDS]:
            drop_fields(old)
        self.recent = self.recent[-KEEP_FIELDS:]
        self.walls.append(r.wall)
        # The time left: this round's open requests, and at most the budget
        # (how many rounds shellContinuation still needs is not known ahead)
        budget_left = self.cfg.maxSolves - n_before - 1
        left = min(total_open - index - 1, budget_left)
        mean = sum(self.walls) / len(self.walls)
        eta = left * mean
        mapped = f"mapped from {os.path.basename(previous)}" if r.mapped else f"NOT mapped ({r.map_reason})"
        self.log(f"[solve {n_before + 1}/{self.cfg.maxSolves}] {req['kind']} U {fmt(req['U'])} m/s "
                 f"q ({', '.join(fmt(v) for v in req['q'])}) drag {fmt(r.drag)} N lift {fmt(r.lift)} N, "
                 f"{r.iterations} its, {r.data.get('cells', '?')} cells, {mapped}, {r.wall:.0f} s, "
                 f"ETA {eta / 60:.1f} min ({left} more solves this round), at most {budget_left * mean / 60:.1f} min "
                 f"({budget_left} to the budget)")
        return sample

    def run(self):
        """(new flow solves, None when the diagram is complete or the reasons it
        is finished but not complete)."""
        round_ = 0
        new = 0
        while True:
            round_ += 1
            wall = self.continuation(round_)
            complete, requests, incomplete = read_requests(self.requests_path, len(self.names))
            if complete:
                self.log(f"continuationStudy: round {round_}: shellContinuation ({wall:.0f} s) reports the "
                         f"diagram complete")
                return new, None
            open_ = []
            for req in requests:
                if self.store.find(req["q"], req["U"], self.key) is None and \
                        not any(aerostore.same_shape(o["q"], req["q"]) and aerostore.same_velocity(o["U"], req["U"])
                                for o in open_):
                    open_.append(req)
            kinds = ", ".join(f"{sum(1 for r in open_ if r['kind'] == k)} {k}"
                              for k in sorted({r["kind"] for r in open_}))
            self.log(f"continuationStudy: round {round_}: shellContinuation ({wall:.0f} s) requests "
                     f"{len(requests)} solves, {len(requests) - len(open_)} already stored, {len(open_)} to run"
                     f"{' (' + kinds + ')' if kinds else ''}")
            if not requests:
                # Nothing more a flow solve would answer (the exploration budget is
                # spent, a verification failed or matched no solve): a finished diagram,
                # reported as incomplete rather than a failed study.
                reasons = incomplete or [f"no reason given (see {os.path.join(self.work, 'log.shellContinuation')})"]
                self.log(f"continuationStudy: round {round_}: shellContinuation ({wall:.0f} s) requests no flow "
                         f"solve, yet the diagram is NOT complete: {'; '.join(reasons)}")
                return new, reasons
            if not open_:
                raise StudyFailed(f"{self.requests_path}: shellContinuation requests only solves that are in the "
                                  f"store ({self.store.path}) and is not complete: it would ask again forever "
                                  "(does it read the store?)")
            for i, req in enumerate(open_):
                done = self.store.count(self.key)
                if done >= self.cfg.maxSolves:
                    raise StudyFailed(f"maxSolves = {self.cfg.maxSolves} flow solves reached on this mesh with "
                                      f"{len(open_) - i} requests still open: the diagram is NOT complete (the "
                                      f"outputs of the last shellContinuation run stay in {self.out_dir}); raise "
                                      f"maxSolves in system/continuation (or --max-solves) and run again: the "
                                      f"{done} stored solves are reused", outputs_current=True)
                self.solve(req, i, len(open_))
                new += 1


def summary_line(out_dir):
    try:
        with open(os.path.join(out_dir, "folds.json")) as f:
            folds = json.load(f)
    except (OSError, ValueError):
        return "no readable folds.json"
    parts = []
    for fold in folds.get("folds") or []:
        err = plotcontinuation.error_bar(fold)
        parts.append(f"{fold.get('kind', 'fold')} at {fmt(fold.get('U'))} m/s"
                     + (f" +- {fmt(err, 2)}" if err is not None else "")
                     + f" (branch {fold.get('branch', '?')}{', verified' if fold.get('verified') else ''})")
    interval = folds.get("bistableInterval_m_s")
    bist = f"bistable {fmt(interval[0])}..{fmt(interval[1])} m/s" if interval else "no bistable interval"
    return (", ".join(parts) or "no fold") + f"; {bist}"


def incomplete_lines(out_dir):
    """What folds.json leaves open: each unexplored seed, failed verification
    and verification target without a matching solve, one line each."""
    try:
        with open(os.path.join(out_dir, "folds.json")) as f:
            folds = json.load(f)
    except (OSError, ValueError) as e:
        return [f"no readable folds.json ({e})"]
    lines = []
    for u in folds.get("unexploredSeeds") or []:
        q = u.get("q") if isinstance(u, dict) else None
        where = f" q ({', '.join(fmt(v) for v in q)})" if isinstance(q, list) else ""
        lines.append(f"unexplored seed: {u.get('what', '?') if isinstance(u, dict) else u}{where}")
    lines += [f"verification FAILED: {v}" for v in folds.get("failedVerifications") or []]
    lines += [f"verification target without a matching solve: {v}" for v in folds.get("unverifiedTargets") or []]
    return lines


def parse_args(argv):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("case", nargs="?", default=".")
    at_least_1 = velocityLoop.integer_at_least(1, "must be at least 1")
    ap.add_argument("--np", type=at_least_1, help="processes per flow solve (overrides the dictionary)")
    ap.add_argument("--apps", default=os.path.join(os.environ.get("SNAPFOAM_BUILD_DIR", "build"), "apps"),
                    help="folder of shellContinuation, shellSurface and shellScaleFields")
    ap.add_argument("--max-solves", type=at_least_1, help="flow solves of the study on this mesh, at most "
                    "(overrides maxSolves)")
    ap.add_argument("--fresh", action="store_true", help="discard the store (all its flow solves), the "
                    "outputs and the work folder, and start over")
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
        cfg = ContinuationConfig(case)
        foamrun.FlowConditions(case)
        names = coordinates.coordinate_names(case)
        rho = aerostore.read_rho(case)
        key = aerostore.mesh_key(case, cfg.meshLevel)
    except foamdict.DictError as e:
        raise InputError(str(e)) from None
    if a.np is not None:
        cfg.np = a.np
    if a.max_solves is not None:
        cfg.maxSolves = a.max_solves
    # shellScaleFields: every mapped start is rescaled to the solve's velocity (foamrun)
    for tool in ("shellContinuation", "shellSurface", "shellScaleFields"):
        path = os.path.join(apps, tool)
        if not os.access(path, os.X_OK):
            raise InputError(f"no {path}: run ./Allwmake first")

    work_real = os.path.join(case, "continuationWork")
    lock = Lock(os.path.join(case, "postProcessing", "continuation.lock"), "continuation study")
    try:
        note = lock.acquire()
    except LockBusy as e:
        raise InputError(str(e)) from None
    except OSError as e:
        raise InputError(f"cannot create the lock {lock.path}: {e.strerror}") from None
    try:
        if note:
            log(f"continuationStudy: {note}")
        store = aerostore.Store(case)
        if a.fresh:
            for d in (store.dir, os.path.join(case, "postProcessing", "continuation"), work_real):
                shutil.rmtree(d, ignore_errors=True)
        try:
            store.load()
        except aerostore.StoreError as e:
            raise InputError(str(e)) from None
        os.makedirs(work_real, exist_ok=True)
        os.makedirs(os.path.join(case, "postProcessing", "continuation"), exist_ok=True)
        work = velocityLoop.foam_path(work_real)
        stored = store.count(key)
        log(f"continuationStudy: case {os.path.basename(case)}, mesh {cfg.meshLevel} (key {key[:12]}), np {cfg.np}, "
            f"rho {fmt(rho)} kg/m^3, coordinates {', '.join(names)}; store {store.path}: {stored} solves on this "
            f"mesh ({len(store.samples)} in all), budget maxSolves {cfg.maxSolves}")
        study = Study(a, case, work, apps, cfg, names, rho, key, store, log)
        t0 = time.time()
        try:
            new, incomplete = study.run()
        except StudyFailed as e:
            log(f"continuationStudy: FAILED: {e}")
            if e.outputs_current:
                try:
                    png = plotcontinuation.plot_continuation(study.out_dir)
                    if png:
                        log(f"continuationStudy: the diagram of the last shellContinuation run (NOT complete): {png}; "
                            f"{summary_line(study.out_dir)}")
                except Exception as plot_error:
                    log(f"continuationStudy: warning: plot failed: {plot_error}")
            log(f"continuationStudy: {store.count(key)} solves on this mesh are kept in {store.path}; "
                "fix and run again to resume")
            return 1
        except aerostore.StoreError as e:
            log(f"continuationStudy: FAILED: {e}")
            return 1
        out_dir = study.out_dir
        record_cost(os.path.join(out_dir, "folds.json"), store, key, new, time.time() - t0)
        try:
            png = plotcontinuation.plot_continuation(out_dir)
        except Exception as e:  # a plot problem must not fail a finished study
            png = None
            log(f"continuationStudy: warning: plot failed: {e}")
        if incomplete is not None:
            for line in incomplete_lines(out_dir):
                log(f"continuationStudy: {line}")
        log(f"continuationStudy: {'done' if incomplete is None else 'finished, the diagram NOT complete'}: "
            f"{summary_line(out_dir)}; {new} new flow solves this run, "
            f"{store.count(key)} on this mesh in the store, {time.time() - t0:.0f} s")
        log(f"continuationStudy: outputs in {out_dir}: branches.csv, folds.json, requests.json"
            + (", continuation.png" if png else ""))
        if incomplete is not None:
            log(f"continuationStudy: exit {INCOMPLETE}: finished but incomplete ({'; '.join(incomplete)}); no "
                "flow solve would be asked by running again (raise maxExploreSamples in system/continuation "
                "to explore the seeds, or see the failed verifications)")
            return INCOMPLETE
        return 0
    finally:
        lock.release()


if __name__ == "__main__":
    try:
        sys.exit(main())
    except InputError as e:
        sys.exit(print(f"continuationStudy: {e}", file=sys.stderr) or 2)
    except KeyboardInterrupt:
        sys.exit(print("continuationStudy: interrupted; the stored solves are kept (run again to resume)",
                       file=sys.stderr) or 130)
