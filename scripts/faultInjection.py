#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Fault injection for the velocity loop driver: SIGKILL at random moments.

Usage: faultInjection.py --apps BUILD/apps --lib BUILD/src/foamCoupling
                         [--kills N] [--seed S] [--work DIR] [--case DIR]
                         [--scheme movingMesh|fixedPoint|lagged]
                         [--schedule adaptive|uniform] [--snap-resolution R]
                         [--fold-guidance G] [--tolerance T] [--umax U]
                         [--step S] [--delay-fraction F]

On a copy of a tiny case (default tests/foamCoupling/loopCase; also
tests/foamCoupling/snapCase, whose shell snaps through and back, so that
the adaptive schedule's probes and bisection and the moving mesh's remeshes
happen) with the scheme and schedule given (default: cases/aileron's,
movingMesh and adaptive; --tolerance sets fixedPointTolerance, e.g. 0.002
for the fixed point on loopCase: two or three flow solves per velocity):
one uninterrupted reference run, then the driver started again and again,
each time SIGKILLed (its whole process group) after a random delay, and
resumed by the next start. The phase the kill hit is read from the newest
file the loop wrote (the unloaded states, meshing, remeshing, mapping,
solving with simpleFoam, shellSimpleFoam, shell step, writing the record or
outputs). After every kill the record must be readable (its checksum holds)
and equal, step by step, probe by probe and bit for bit, to the reference's
first steps; every loop that reaches the end is compared whole (records,
loop.csv, solves.csv and loop.json without wall times), then started over
with --fresh, until N kills have been made. The tools and the function
object's library are copied first, so that a rebuild meanwhile cannot change
the results.

Exit 0 when every comparison held; 1 with the differences otherwise. The
measured results are quoted in docs/reliability.md ("Faults").
"""
import argparse
import collections
import glob
import json
import os
import random
import re
import shutil
import signal
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, os.path.join(ROOT, "tests", "foamCoupling"))
import velocityLoopTest as vlt  # noqa: E402  (compare_records, Loop, set_schedule, private_tools)

PHASES = (("log.shellSurface", "meshing"), ("log.blockMesh", "meshing"), ("log.snappyHexMesh", "meshing"),
          ("log.checkMesh", "meshing"), ("log.mapFields", "mapping"), ("log.decomposePar", "solving"),
          ("log.simpleFoam", "solving"), ("log.reconstructPar", "solving"),
          ("log.shellSimpleFoam", "shellSimpleFoam"))


def phase(case):
    """What the loop was doing: the newest file it wrote (meshing in a
    moving-mesh solve's .rN folder is a remesh)."""
    newest, what = 0.0, "starting"
    work = os.path.join(case, "loopWork")
    for name, label in PHASES:
        for path in glob.glob(os.path.join(work, "*", name)):
            t = os.path.getmtime(path)
            if t > newest:
                remesh = label == "meshing" and re.search(r"\.r\d+$", os.path.dirname(path))
                newest, what = t, "remeshing" if remesh else label
    shell = os.path.join(work, "shell")
    for path, label in ((os.path.join(shell, "postProcessing", "shellEquilibria", "unloadedStates.json"),
                         "unloaded states"),
                        (os.path.join(shell, "step.json"), "shell step"),
                        (os.path.join(shell, "constant", "triSurface", "shell.vtp"), "shell step"),
                        (os.path.join(case, "postProcessing", "loop", "progress.json"), "writing"),
                        (os.path.join(case, "postProcessing", "loop", "loop.png"), "writing")):
        if os.path.exists(path) and os.path.getmtime(path) > newest:
            newest, what = os.path.getmtime(path), label
    return what


def configure(loop, a):
    """The scheme, schedule and tolerance of the campaign in the copy's system/velocityLoop."""
    loop.edit("system/velocityLoop", r"^scheme\s+\w+;", f"scheme {a.scheme};")
    vlt.set_schedule(loop, a.schedule, a.snap_resolution, a.fold_guidance)
    for key, value in (("Umax", a.umax), ("step", a.step), ("fineStep", a.step)):
        if value is not None:
            loop.edit("system/velocityLoop", rf"^{key}\s+[^;]+;", f"{key} {value:g};")
    if a.tolerance is not None:
        loop.edit("system/velocityLoop", r"^fixedPointTolerance\s+[^;]+;", f"fixedPointTolerance {a.tolerance:g};")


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
    """loop.csv, solves.csv and loop.json without their wall times."""
    import csv
    out = {}
    for name in ("loop.csv", "solves.csv"):
        path = os.path.join(loop.out, name)
        if os.path.isfile(path):
            with open(path) as f:
                out[name] = [{k: v for k, v in r.items() if k != "wall_s"} for r in csv.DictReader(f)]
    with open(os.path.join(loop.out, "loop.json")) as f:
        out["loop.json"] = {k: v for k, v in json.load(f).items() if k != "wall_s"}
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--apps", required=True)
    ap.add_argument("--lib", required=True)
    ap.add_argument("--kills", type=int, default=40)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--work", default="/tmp/snapfoam-faultInjection")
    ap.add_argument("--case", default=vlt.TEMPLATE, help="the case copied (default tests/foamCoupling/loopCase)")
    ap.add_argument("--scheme", choices=("movingMesh", "fixedPoint", "lagged"), default="movingMesh",
                    help="the coupling scheme (default movingMesh, as cases/aileron)")
    ap.add_argument("--schedule", choices=("adaptive", "uniform"), default="adaptive",
                    help="the velocity schedule (default adaptive, as cases/aileron)")
    ap.add_argument("--snap-resolution", type=float, default=0.5, help="adaptive: snapResolution (m/s)")
    ap.add_argument("--fold-guidance", type=float, default=0.0, help="adaptive: foldGuidance (cases/aileron: 0)")
    ap.add_argument("--tolerance", type=float, help="fixedPointTolerance (default: the case's)")
    ap.add_argument("--umax", type=float, help="Umax (default: the case's)")
    ap.add_argument("--step", type=float, help="step and fineStep (default: the case's)")
    ap.add_argument("--delay-fraction", type=float, default=0.5,
                    help="each kill comes after a delay drawn uniformly up to this fraction of the reference "
                         "run's wall time (default 0.5)")
    a = ap.parse_args()
    rng = random.Random(a.seed)
    vlt.RUN_TIMEOUT = 3600   # s, one driver run: a loop with snaps and remeshes under load takes minutes
    if os.path.isdir(a.work):
        shutil.rmtree(a.work)
    os.makedirs(a.work)
    args = vlt.private_tools(argparse.Namespace(work=a.work, apps=a.apps, lib=a.lib), "tools")
    case = os.path.abspath(a.case)

    t0 = time.time()
    ref = vlt.Loop(args, "reference", template=case)
    configure(ref, a)
    status, output = ref.run()
    if status != 0:
        print(f"faultInjection: the reference run exited with {status}:\n{output}")
        return 1
    ref_wall = time.time() - t0
    reference = ref.progress()
    ref_out = outputs(ref)
    solves = [x for s in reference["steps"] + reference.get("probes", []) for x in s["solves"]]
    print(f"faultInjection: {os.path.basename(case)}, scheme {a.scheme}, schedule {a.schedule}: reference run "
          f"{ref_wall:.1f} s, {len(reference['steps'])} steps, {len(reference.get('probes', []))} probes, "
          f"{len(solves)} flow solves"
          + (f" ({sum(1 for x in solves if x.get('mesh') == 'fresh')} on fresh meshes, "
             f"{sum(1 for s in reference['steps'] if s.get('remeshes'))} steps with remeshes)"
             if a.scheme == "movingMesh" else "")
          + ", snaps at "
          f"{[s['U'] for s in reference['steps'] if s['snapped']]} m/s", flush=True)

    loop = vlt.Loop(args, "killed", template=case)
    configure(loop, a)
    hits = collections.Counter()
    progress_at_kill = collections.Counter()
    problems = []
    kills = trials = 0
    log_path = os.path.join(a.work, "driver.log")
    fresh = False
    while kills < a.kills:
        delay = rng.uniform(0.0, a.delay_fraction * ref_wall)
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
            diffs = vlt.compare_records(vlt.reference_prefix(reference, n), rec)
            if diffs:
                problems.append(f"kill {kills} ({what}): record differs:\n  " + "\n  ".join(diffs[:10]))
        if what is not None:
            progress_at_kill[n] += 1
        else:
            if p.returncode != 0:
                problems.append(f"a run ended with exit {p.returncode}:\n{text[-2000:]}")
                break
            if n == len(reference["steps"]):
                trials += 1
                diffs = vlt.compare_records(reference, rec)
                if outputs(loop) != ref_out:
                    diffs.append("loop.csv / solves.csv / loop.json differ from the reference's")
                if diffs:
                    problems.append(f"trial {trials}: the finished loop differs:\n  " + "\n  ".join(diffs[:10]))
                fresh = True
        if kills and kills % 10 == 0 and what is not None:
            print(f"faultInjection: {kills}/{a.kills} kills, {trials} loops finished and compared, "
                  f"{len(problems)} problems, {time.time() - t0:.0f} s", flush=True)
    # Finish the last loop and compare it too
    status, output = loop.run()
    if status == 0:
        rec = read_record(loop)
        diffs = vlt.compare_records(reference, rec)
        if outputs(loop) != ref_out:
            diffs.append("loop.csv / solves.csv / loop.json differ from the reference's")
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
          "first steps and probes; every finished loop equal to the uninterrupted run")
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except vlt.Failure as e:
        print(f"faultInjection: FAILED: {e}")
        sys.exit(1)
