#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Fault injection for the velocity loop driver: SIGKILL at random moments.

Usage: faultInjection.py --apps BUILD/apps --lib BUILD/src/foamCoupling
                         [--kills N] [--seed S] [--work DIR] [--case DIR]

On a copy of the tiny case tests/foamCoupling/loopCase with the fixedPoint
scheme (tolerance 0.002: two or three flow solves per velocity, so mapping
between passes is exercised): one uninterrupted reference run, then the
driver started again and again, each time SIGKILLed (its whole process
group) after a random delay, and resumed by the next start. The phase the
kill hit is read from the newest file the loop wrote (meshing, mapping,
solving, shell step, writing the record or outputs). After every kill the
record must be readable (its checksum holds) and equal, step by step and bit
for bit, to the reference's first steps; every loop that reaches the end is
compared whole (records, loop.csv and solves.csv without wall times), then
started over with --fresh, until N kills have been made. The shell tools are
copied first, so that a rebuild meanwhile cannot change the results.

Exit 0 when every comparison held; 1 with the differences otherwise. The
measured result is quoted in docs/reliability.md ("Faults").
"""
import argparse
import collections
import glob
import json
import os
import random
import shutil
import signal
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, os.path.join(ROOT, "tests", "foamCoupling"))
import velocityLoopTest as vlt  # noqa: E402  (compare_records, Loop, fixed_point_case)

PHASES = (("log.shellSurface", "meshing"), ("log.blockMesh", "meshing"), ("log.snappyHexMesh", "meshing"),
          ("log.checkMesh", "meshing"), ("log.mapFields", "mapping"), ("log.decomposePar", "solving"),
          ("log.simpleFoam", "solving"), ("log.reconstructPar", "solving"))


def phase(case):
    """What the loop was doing: the newest file it wrote."""
    newest, what = 0.0, "starting"
    work = os.path.join(case, "loopWork")
    for name, label in PHASES:
        for path in glob.glob(os.path.join(work, "step*", name)):
            t = os.path.getmtime(path)
            if t > newest:
                newest, what = t, label
    for path, label in ((os.path.join(work, "shell", "step.json"), "shell step"),
                        (os.path.join(work, "shell", "constant", "triSurface", "shell.vtp"), "shell step"),
                        (os.path.join(case, "postProcessing", "loop", "progress.json"), "writing"),
                        (os.path.join(case, "postProcessing", "loop", "loop.png"), "writing")):
        if os.path.exists(path) and os.path.getmtime(path) > newest:
            newest, what = os.path.getmtime(path), label
    return what


def read_record(loop):
    path = os.path.join(loop.out, "progress.json")
    if not os.path.isfile(path):
        return None
    with open(path) as f:
        data = json.load(f)
    stored = data.pop("checksum")
    sys.path.insert(0, HERE)
    from snapfoamloop import record
    if stored != record.checksum(data):
        raise vlt.Failure(f"{path}: checksum mismatch after a kill")
    return data


def outputs(loop):
    import csv
    out = {}
    for name in ("loop.csv", "solves.csv"):
        with open(os.path.join(loop.out, name)) as f:
            out[name] = [{k: v for k, v in r.items() if k != "wall_s"} for r in csv.DictReader(f)]
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--apps", required=True)
    ap.add_argument("--lib", required=True)
    ap.add_argument("--kills", type=int, default=40)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--work", default="/tmp/snapfoam-faultInjection")
    a = ap.parse_args()
    rng = random.Random(a.seed)
    if os.path.isdir(a.work):
        shutil.rmtree(a.work)
    os.makedirs(a.work)
    apps = os.path.join(a.work, "apps")
    os.makedirs(apps)
    for tool in ("shellStep", "shellSurface"):
        shutil.copy2(os.path.join(a.apps, tool), os.path.join(apps, tool))
    args = argparse.Namespace(work=a.work, apps=apps, lib=a.lib)

    t0 = time.time()
    ref = vlt.Loop(args, "reference")
    vlt.fixed_point_case(ref)
    status, output = ref.run()
    if status != 0:
        print(f"faultInjection: the reference run exited with {status}:\n{output}")
        return 1
    ref_wall = time.time() - t0
    reference = ref.progress()
    ref_out = outputs(ref)
    print(f"faultInjection: reference run {ref_wall:.1f} s, {len(reference['steps'])} steps, "
          f"{sum(len(s['solves']) for s in reference['steps'])} flow solves", flush=True)

    loop = vlt.Loop(args, "killed")
    vlt.fixed_point_case(loop)
    hits = collections.Counter()
    progress_at_kill = collections.Counter()
    problems = []
    kills = trials = finished_without_kill = 0
    log_path = os.path.join(a.work, "driver.log")
    fresh = False
    while kills < a.kills:
        delay = rng.uniform(0.0, ref_wall / 2)
        extra = ("--fresh",) if fresh else ()
        fresh = False
        with open(log_path, "w") as log:
            p = loop.start(*extra, log=log)
            t = time.time()
            while p.poll() is None and time.time() - t < delay:
                time.sleep(0.005)
            if p.poll() is None:
                what = phase(loop.case)
                os.killpg(p.pid, signal.SIGKILL)
                p.wait()
                vlt.kill_group(p)
                kills += 1
                hits[what] += 1
            else:
                what = None
        text = open(log_path).read()
        if "Traceback" in text:
            problems.append(f"kill {kills}: a traceback:\n{text[-2000:]}")
        try:
            rec = read_record(loop)
        except (ValueError, vlt.Failure) as e:
            problems.append(f"kill {kills} ({what}): the record cannot be read: {e}")
            break
        n = len(rec["steps"]) if rec else 0
        if rec:
            diffs = vlt.compare_records({"start": reference["start"], "steps": reference["steps"][:n]}, rec)
            if diffs:
                problems.append(f"kill {kills} ({what}): record differs:\n  " + "\n  ".join(diffs[:10]))
        if what is not None:
            progress_at_kill[n] += 1
        if what is None:
            if p.returncode != 0:
                problems.append(f"a run ended with exit {p.returncode}:\n{text[-2000:]}")
                break
            if n == len(reference["steps"]):
                trials += 1
                diffs = vlt.compare_records(reference, rec)
                if outputs(loop) != ref_out:
                    diffs.append("loop.csv / solves.csv differ from the reference's")
                if diffs:
                    problems.append(f"trial {trials}: the finished loop differs:\n  " + "\n  ".join(diffs[:10]))
                fresh = True
            else:
                finished_without_kill += 1
        if kills and kills % 10 == 0 and what is not None:
            print(f"faultInjection: {kills}/{a.kills} kills, {trials} loops finished and compared, "
                  f"{len(problems)} problems, {time.time() - t0:.0f} s", flush=True)
    # Finish the last loop and compare it too
    status, output = loop.run()
    if status == 0:
        rec = read_record(loop)
        diffs = vlt.compare_records(reference, rec)
        if outputs(loop) != ref_out:
            diffs.append("loop.csv / solves.csv differ from the reference's")
        trials += 1
        if diffs:
            problems.append(f"trial {trials}: the finished loop differs:\n  " + "\n  ".join(diffs[:10]))
    else:
        problems.append(f"the final resume exited with {status}:\n{output[-2000:]}")
    print(f"faultInjection: {kills} SIGKILLs (seed {a.seed}) in {time.time() - t0:.0f} s; phases hit: "
          + ", ".join(f"{k} {v}" for k, v in sorted(hits.items()))
          + f"; {trials} interrupted loops finished and compared with the uninterrupted one")
    print("faultInjection: steps recorded at the kills: "
          + ", ".join(f"{k} steps: {v}" for k, v in sorted(progress_at_kill.items())))
    if problems:
        print(f"faultInjection: {len(problems)} PROBLEMS:\n" + "\n".join(problems))
        return 1
    print("faultInjection: every record after a kill was intact and equal (bit for bit) to the reference's "
          "first steps; every finished loop equal to the uninterrupted run")
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except vlt.Failure as e:
        print(f"faultInjection: FAILED: {e}")
        sys.exit(1)
