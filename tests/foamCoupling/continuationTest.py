#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Checks of the continuation study's driver side: the store of flow solves
(scripts/snapfoamloop/aerostore.py), the plot (plotcontinuation.py), the
driver (scripts/continuationStudy.py), the U^2 scaling of the forces it rests
on, and the whole study on snapCase with shellContinuation.

Usage: continuationTest.py <check> --work DIR [--apps BUILD/apps --lib BUILD/src/foamCoupling]

  store     (no tools) round trip; a corrupted store (altered value, half-written,
            not a store, other format) refused naming the file; the same shape
            (to 1e-9 relative), velocity and mesh key found again, another one
            not; the mesh key changes with system/fvSchemes, 0.orig/U,
            constant/transportProperties, the mesh level, and not with
            system/velocityLoop, system/continuation, constant/shellState or
            system/decomposeParDict; a write killed before os.replace leaves
            the previous store whole; rhoInf read from controlDict; the lock
  plot      (no tools) continuation.png from a synthetic branches.csv/folds.json
            with 2 and with 4 coordinates: written, non-empty, the folds and
            tunnel bands it marks (PNG text) those of the inputs
  inputs    (no tools) the driver refuses a missing or bad system/continuation
            entry naming it (exit 2), nothing run
  driver    loopCase with a scripted shellContinuation (a stand-in: requests in
            rounds, then complete): the requests solved once each, stored with
            their kind and mesh key; the budget reached is exit 1 with the
            outputs kept, raised it resumes; a second run runs no flow solve;
            not complete with no solve requested (unexplored seeds, a failed
            verification) is exit 3 with the reasons, the seeds and the
            failure logged and the outputs, cost and plot written; requests
            only of stored solves, or a bad 'incomplete' entry, are exit 1;
            a second driver in the case is refused (pid named) and a killed
            one resumes with its stale lock taken over, losing at most the
            solve in progress; only the newest solves keep their fields;
            a failing shellContinuation stops the study with its message;
            --fresh starts over
  scaling   two flow solves of loopCase at one shape (the unloaded one) at
            U = 1 and 2 m/s: c = F / lambda of the generalised forces agree to
            the tolerance of SCALING (stated there with the measured values);
            the differences of every c, drag and lift included, are printed
  scalingSnap  the same on snapCase at 1.5 and 3 m/s (the case of `study`)
  study     snapCase end to end with build/apps/shellContinuation: the study
            completes (exit 0; exit 3, finished but incomplete, fails here); folds.json has a snap-through and a snap-back each
            within 0.5 m/s of the fine velocity loop's bracket (FINE_LOOP, with
            where it comes from), and whether each fold's error bar reaches
            that bracket is printed, with the frozen-load limit beside a fold
            it does not (fold_accuracy says why); the snap-through's frozen-load
            limit (folds.json frozenLoadLimit_m_s, checked against branches.csv)
            in FROZEN_LIMIT_REGION, the snap-back's null or at the fold within
            its error bar; a second run does no new CFD
            (the store's solves counted before and after); continuation.png exists
  foldAccuracy  (no tools) the same fold check on the committed snapCase
            continuation (tests/foamCoupling/loopVsContinuation/continuation),
            its frozen-load limits as in `study` (that record is older than
            folds.json's frozenLoadLimit_m_s: read from branches.csv), and
            FINE_LOOP against its row of docs/benchmarks/velocitySchedule.csv
  snapStore  (no CFD, seconds) shellContinuation on the stored solves of a
            snapCase study (SNAP_STORE, with where they come from): complete,
            no solve asked, and the fold and frozen-load checks of `study` on
            folds.json's own frozenLoadLimit_m_s (not an older record's)

Each check works in fresh copies in WORK/<check>; exit 0 on success, 1 with
the reason on failure.
"""
import argparse
import csv
import json
import math
import os
import re
import shutil
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPTS = os.path.join(HERE, "..", "..", "scripts")
sys.path.insert(0, HERE)
sys.path.insert(0, SCRIPTS)
from velocityLoopTest import kill_group, tool_environment, wait_for  # noqa: E402  (one definition for the test drivers)
from snapLoopTest import read_png_text  # noqa: E402
from snapfoamloop import aerostore, foamrun, plotcontinuation  # noqa: E402
from snapfoamloop.lock import Lock  # noqa: E402

DRIVER = os.path.join(SCRIPTS, "continuationStudy.py")
PYTHON = "/usr/bin/python3"
LOOP_CASE = os.path.join(HERE, "loopCase")
SNAP_CASE = os.path.join(HERE, "snapCase")
RUN_TIMEOUT = 300          # s, one driver run on loopCase (a few solves of ~3 s)
STUDY_TIMEOUT = 3000       # s, the whole study on snapCase (at most 25 solves of ~5-10 s, plus shellContinuation)
# The U^2 scaling, measured per case at the unloaded shape: (template, velocities in m/s,
# tolerance on |c(U2) - c(U1)| / |c(U1)| of the generalised forces, the ones the
# equilibrium grad E = lambda c uses; drag and lift are printed). Measured here
# (Dec 2026): snapCase 0.37% (drag 1.9%, lift 45%: small and viscous), loopCase
# 8.2% (drag 7.0%): a streamlined shell in laminar flow at Re = 50-100, where the
# viscous part makes c fall with Re; its tolerance states that known deviation and
# catches a change of it, it does not confirm the scaling there.
SCALING = {"scaling": ("loopCase", (1.0, 2.0), 0.10),
           "scalingSnap": ("snapCase", (1.5, 3.0), 0.02)}
# snapCase, the fine velocity loop's snap brackets (m/s): the reference row
# "adaptive-1-0.03125-g0" of docs/benchmarks/velocitySchedule.csv (docs/benchmarks.md,
# "Velocity schedule"): scheme fixedPoint, adaptive schedule, nominal step 1 m/s, each
# snap bisected to 1/32 m/s, coarse mesh, binaries of 60b7017, made by
#     /usr/bin/python3 bench/velocitySchedule.py --out bench/results/velocitySchedule --apps "$SNAP/apps"
# Each continuation fold must lie within ACCEPT_M_S of its bracket (the acceptance);
# whether its own error bar reaches the bracket is reported, not required (see fold_accuracy).
FINE_LOOP = {"snapThrough": (2.625, 2.65625), "snapBack": (1.6875, 1.71875)}
FINE_LOOP_ROW = ("adaptive-1-0.03125-g0", os.path.join(HERE, "..", "..", "docs", "benchmarks", "velocitySchedule.csv"))
ACCEPT_M_S = 0.5
# The frozen-load limit of each fold (folds.json frozenLoadLimit_m_s; branches.csv for a
# record older than it): a loop snaps there, not at the coupled fold (docs/results.md
# section 5). The snap-through's must lie in this region about the fine loop's bracket
# (2.625-2.656 m/s; measured 2.69-2.75 and 2.63-2.68 m/s on two fresh studies, the remeshing
# noise moving it); the snap-back's stretch is a frozen-load minimum up to its fold, so its
# limit is null, or at the fold within the fold's error bar.
FROZEN_LIMIT_REGION = {"snapThrough": (2.6, 2.8)}
# the snapCase continuation committed with the loop comparison (tests/foamCoupling/loopVsContinuation)
# (older than folds.json's frozenLoadLimit_m_s)
RECORDED_FOLDS = os.path.join(HERE, "loopVsContinuation", "continuation", "folds.json")
# The store of a snapCase study (24 flow solves, coarse, np 1, 2026-12-17): made by
#     continuationTest.py study --work W --apps APPS --lib LIB
# with a snapshot of build/apps and libsnapfoamFoamCoupling.so of the commit that added it
# (postProcessing/aeroStore/solves.json of W/study/snapCase); the `study` check's folds:
# snap-through 2.946 +- 0.038 m/s (frozen-load limit 2.703), snap-back 1.695 +- 0.042 (1.703).
SNAP_STORE = os.path.join(HERE, "snapStore", "solves.json")


class Failure(Exception):
    pass


def check(condition, message, output=None):
    if not condition:
        if output is not None:
            message += "\n--- driver output (tail) ---\n" + "\n".join(output.splitlines()[-40:])
        raise Failure(message)


def fresh_copy(args, template, name):
    case = os.path.join(os.path.abspath(args.work), name)
    if os.path.isdir(case):
        shutil.rmtree(case)
    os.makedirs(os.path.dirname(case), exist_ok=True)
    shutil.copytree(template, case)
    return case


def edit(path, pattern, replacement):
    with open(path) as f:
        text = f.read()
    new, n = re.subn(pattern, replacement, text, flags=re.M)
    check(n == 1, f"could not edit {path}: {pattern!r} matched {n} times")
    with open(path, "w") as f:
        f.write(new)


def append(path, text):
    with open(path, "a") as f:
        f.write(text)


def fake_result(q, U, drag=1.0):
    class R:
        pass
    r = R()
    r.forces, r.drag, r.lift, r.iterations, r.wall = [0.1 * U * U] * len(q), drag, 0.2, 50, 1.5
    r.converged, r.mapped, r.outside_planform, r.far_from_surface = True, False, 0, 0
    r.data = {"cells": 6000}
    return r


# -- store ------------------------------------------------------------------------
def do_store(args):
    case = fresh_copy(args, LOOP_CASE, "store/case")
    key = aerostore.mesh_key(case, "coarse")
    rho = aerostore.read_rho(case)
    check(rho == 1.225, f"rhoInf read as {rho}, loopCase's controlDict says 1.225")
    store = aerostore.Store(case).load()
    check(store.samples == [], "a case without a store has samples")
    q1, q2 = [10.0, -30.0, 0.5], [10.0, -30.0, 0.6]
    s1 = store.add(aerostore.sample_from(fake_result(q1, 2.0), store.next_id(), q1, 2.0, rho, key, "start", "first"))
    check(s1["lambda"] == 0.5 * 1.225 * 4.0, f"lambda {s1['lambda']} != 1/2 rho U^2")
    store.add(aerostore.sample_from(fake_result(q2, 2.0), store.next_id(), q2, 2.0, rho, key, "extend", "second"))
    with open(store.path) as f:
        raw = json.load(f)
    check(raw["format"] == "snapfoam aeroStore 1" and len(raw["samples"]) == 2, f"store file: {raw.keys()}")
    for k in aerostore.SAMPLE_KEYS:
        check(k in raw["samples"][0], f"sample without '{k}'")
    # Round trip
    again = aerostore.Store(case).load()
    check(again.samples == store.samples, "the store read back differs from the one written")
    check(again.next_id() not in {s["id"] for s in again.samples}, "next_id repeats an id")
    # Key reuse: the same shape to 1e-9 relative, the same velocity and mesh key
    near = [v * (1 + 3e-10) for v in q1]
    check(again.find(near, 2.0, key) is s1 or again.find(near, 2.0, key) == s1, "the same shape not found again")
    check(again.find(q1, 2.0 * (1 + 1e-12), key) is not None, "the same velocity (to 1e-12) not found")
    check(again.find([v * (1 + 1e-6) for v in q1], 2.0, key) is None, "a shape 1e-6 away counted as the same")
    check(again.find(q1, 2.5, key) is None, "another velocity counted as the same solve")
    check(again.find(q1, 2.0, "other") is None, "another mesh key counted as the same solve")
    check(again.find([0.0, 0.0, 0.0], 2.0, key) is None and aerostore.same_shape([0.0], [1e-13]),
          "q = 0 tolerance")
    try:
        again.add(dict(s1, id="dup"))
    except ValueError:
        pass
    else:
        raise Failure("a sample already in the store was added again")

    # Corruption: each refused naming the file
    good = open(store.path).read()

    def refused(text, what, expect):
        with open(store.path, "w") as f:
            f.write(text)
        try:
            aerostore.Store(case).load()
        except aerostore.StoreError as e:
            check(store.path in str(e) and expect in str(e), f"{what}: the refusal '{e}' does not name the "
                                                             f"file and '{expect}'")
        else:
            raise Failure(f"{what}: the store was accepted")
    refused(good.replace('"drag": 1.0', '"drag": 1.5', 1), "an altered value", "checksum mismatch")
    refused(good[:len(good) // 2], "a half-written store", "not valid JSON")
    refused("[]", "a list", "not a flow-solve store")
    refused(good.replace("snapfoam aeroStore 1", "snapfoam aeroStore 9"), "another format", "format")
    with open(store.path, "w") as f:
        f.write(good)
    check(len(aerostore.Store(case).load().samples) == 2, "the restored store does not load")

    # Atomic write: a writer killed after writing the temporary file, before
    # os.replace, leaves the previous store whole.
    real_replace = os.replace

    def dies(src, dst):
        raise KeyboardInterrupt("killed before os.replace")
    os.replace = dies
    try:
        store.add(aerostore.sample_from(fake_result(q1, 3.0), store.next_id(), q1, 3.0, rho, key, "scaling", ""))
    except KeyboardInterrupt:
        pass
    finally:
        os.replace = real_replace
    after = aerostore.Store(case).load()
    check(len(after.samples) == 2 and open(store.path).read() == good,
          "an interrupted write changed the store on disk")
    check(not any(f.endswith(".json") and f != "solves.json" for f in os.listdir(store.dir)),
          f"stray files in {store.dir}: {os.listdir(store.dir)}")

    # The mesh key: changes with what changes a flow result, not with the rest
    def key_after(rel, pattern, replacement, level="coarse"):
        c = fresh_copy(args, LOOP_CASE, "store/key")
        if rel:
            path = os.path.join(c, rel)
            if pattern is None:
                append(path, replacement)
            else:
                edit(path, pattern, replacement)
        return aerostore.mesh_key(c, level)
    check(key_after(None, None, None) == key, "the mesh key of an unchanged copy differs")
    for rel, pattern, replacement in (("system/fvSchemes", r"grad\(U\) cellLimited Gauss linear 1;",
                                       "grad(U) cellLimited Gauss linear 0.5;"),
                                      ("0.orig/U", r"outlet\s+\{ type zeroGradient; \}", "outlet { type slip; }"),
                                      ("constant/transportProperties", r"^nu\s+1e-3;", "nu 2e-3;"),
                                      ("system/meshLevels/coarse", r"^backgroundCells \(26 6 16\);",
                                       "backgroundCells (26 6 17);"),
                                      ("system/fvSolution", r"relTol          0\.01;", "relTol 0.02;"),
                                      ("system/controlDict", r"rhoInf\s+1\.225;", "rhoInf 1.2;"),
                                      # the shell's geometry: the surface the flow sees for a q
                                      ("constant/shellProperties", r"\bnx\s+(\d+);", "nx 17;"),
                                      ("constant/shellProperties", r"xPower\s+3;", "xPower 4;"),
                                      ("constant/shellProperties", r"\bLx\s+", "Lx 0.0123; LxOld ")):
        check(key_after(rel, pattern, replacement) != key, f"the mesh key does not change with {rel} ({replacement})")
    # ... but not the shell's stiffness or natural shape: stored solves serve a changed shell
    for pattern, replacement in ((r"\bA11\s+", "A11 1234; A11old "), (r"\bh2\s+0;", "h2 3.5;")):
        check(key_after("constant/shellProperties", pattern, replacement) == key,
              f"the mesh key changes with the shell's {replacement.split()[0]}")
    # ... nor with what OpenFOAM does not read (comments) or only the moving-mesh solver
    # reads (a stored solve is at a fixed shape): aerostore.dictionary_hash, MOVING_MESH_ONLY
    for rel in ("system/fvSchemes", "0.orig/U", "system/meshLevels/coarse", "constant/transportProperties"):
        check(key_after(rel, None, "\n// changed\n") == key, f"a comment in {rel} changes the mesh key")
    for rel, pattern, replacement in (("system/shellCoupling", r"^couplingInterval\s+10;", "couplingInterval 20;"),
                                      ("0.orig/pointDisplacement", None, "\n// changed\n"),
                                      ("system/fvSolution", r"minIter         10;", "minIter 20;")):
        check(key_after(rel, pattern, replacement) == key,
              f"a moving-mesh-only input ({rel}: {replacement.strip()}) changes the mesh key")
    for rel, pattern, replacement in (("system/velocityLoop", r"^Umax\s+2;", "Umax 3;"),
                                      ("system/decomposeParDict", None, "\n// changed\n"),
                                      ("system/continuation", None, "maxSolves 3;\n"),
                                      ("constant/shellState", None, "q (1 2 3);\n")):
        check(key_after(rel, pattern, replacement) == key, f"the mesh key changes with {rel}")
    c = fresh_copy(args, LOOP_CASE, "store/key")
    shutil.copy2(os.path.join(c, "system", "meshLevels", "coarse"), os.path.join(c, "system", "meshLevels", "fine"))
    check(aerostore.mesh_key(c, "fine") != key, "the mesh key does not change with the mesh level's name")
    check(aerostore.mesh_key(c, "coarse") == key, "another mesh level's file changes the mesh key")
    # The velocity loop's fingerprint does not see system/continuation
    from snapfoamloop.config import LoopConfig
    before = LoopConfig(c).fingerprint()
    append(os.path.join(c, "system", "continuation"), "maxSolves 3;\n")
    check(LoopConfig(c).fingerprint() == before, "system/continuation changes the velocity loop's fingerprint")

    # rhoInf: read, not assumed; the aileron's controlDict (with function objects foamdict cannot read whole)
    edit(os.path.join(c, "system", "controlDict"), r"rhoInf\s+1\.225;", "rhoInf 1.18;")
    check(aerostore.read_rho(c) == 1.18, "an edited rhoInf not read")
    check(aerostore.read_rho(os.path.join(HERE, "..", "..", "cases", "aileron")) == 1.225, "cases/aileron rhoInf")
    edit(os.path.join(c, "system", "controlDict"), r"rhoInf\s+1\.18;", "")
    try:
        aerostore.read_rho(c)
    except aerostore.foamdict.DictError as e:
        check("rhoInf" in str(e) and "controlDict" in str(e), f"missing rhoInf: {e}")
    else:
        raise Failure("a controlDict without rhoInf was accepted")

    # The shared lock: a second holder refused naming the first's pid
    path = os.path.join(os.path.abspath(args.work), "store", "test.lock")
    first = Lock(path, "continuation study")
    first.acquire()
    holder = subprocess.run([PYTHON, "-c", f"import sys; sys.path.insert(0, {SCRIPTS!r})\n"
                             "from snapfoamloop.lock import Lock, LockBusy\n"
                             f"try:\n    Lock({path!r}, 'continuation study').acquire()\n"
                             "except LockBusy as e:\n    print(e)"], capture_output=True, text=True)
    first.release()
    check(f"another continuation study (pid {os.getpid()})" in holder.stdout, f"lock refusal: {holder.stdout!r}")
    print(f"store: mesh key {key[:12]}, 2 samples round trip, corruption x4 refused, atomic write, keys")


# -- plot -------------------------------------------------------------------------
def synthetic(out_dir, names, Umax, folds):
    """branches.csv with two branches over 0..Umax (a fold on each) and folds.json."""
    os.makedirs(out_dir, exist_ok=True)
    header = ["branch", "point", "lambda", "U"] + names + ["drag", "lift", "dragSd", "liftSd", "tipRotation_deg",
                                                            "stable", "smallestRealPart", "modelError", "extra"]
    rows = []
    for b, (sign, U_fold) in enumerate(((1.0, 0.8 * Umax), (-1.0, 0.4 * Umax))):
        # an S-shaped curve: U(s) rises to the fold and comes back
        for p in range(41):
            s = p / 40.0
            U = U_fold * (1 - (2 * s - 1) ** 2) ** 0.5 if sign > 0 else U_fold + Umax * 0.5 * s
            if sign < 0 and p < 20:
                U = U_fold + 0.4 * Umax * (1 - s / 0.5) ** 2
            stable = (p < 20) if sign > 0 else (p >= 10)
            rows.append([b, p, 0.5 * 1.225 * U * U, U] + [sign * (1 + j) * s for j in range(len(names))]
                        + [0.02 * U * U * (1 + 0.3 * b), 0.01 * U * U - b, 0.01 * U, 0.005 * U, 40 * s - 20 * b,
                           int(stable), -0.1 if stable else 0.2, 0.01, "x"])
    with open(os.path.join(out_dir, "branches.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        w.writerows(rows)
    with open(os.path.join(out_dir, "folds.json"), "w") as f:
        json.dump({"folds": folds, "bistableInterval_m_s": [0.4 * Umax, 0.8 * Umax], "flowSolves": 12,
                   "wall_s": 3.0, "somethingNew": {"a": 1}}, f)


def do_plot(args):
    for names, Umax, bands in ((["q1", "q4"], 4.0, []), (["q1", "q2", "q3", "q4"], 35.0, [[28.5, 29.5], [15.0, 17.0]])):
        out = os.path.join(os.path.abspath(args.work), f"plot{len(names)}", "myCase", "postProcessing", "continuation")
        shutil.rmtree(os.path.dirname(os.path.dirname(out)), ignore_errors=True)
        folds = [{"branch": 0, "U": 0.8 * Umax, "lambda": 0.5 * 1.225 * (0.8 * Umax) ** 2,
                  "q": [1 + j * 0.5 for j in range(len(names))], "kind": "snapThrough",
                  "errorBar_m_s": {"model": 0.1, "total": 0.25}, "verified": True, "residual": 0.01},
                 {"branch": 1, "U": 0.4 * Umax, "lambda": 0.5 * 1.225 * (0.4 * Umax) ** 2, "kind": "snapBack",
                  "q": [-(1 + j) * 0.25 for j in range(len(names))], "verified": False}]
        synthetic(out, names, Umax, folds)
        png = plotcontinuation.plot_continuation(out)
        check(png == os.path.join(out, "continuation.png") and os.path.getsize(png) > 10000,
              f"{len(names)} coordinates: no or a tiny {png}")
        text = read_png_text(png)
        marked = json.loads(text.get("Description", "{}"))
        check(marked.get("case") == "myCase" and marked.get("coordinates") == names,
              f"{len(names)} coordinates: the figure marks {marked}")
        got = [(f["kind"], round(f["U"], 6), f["errorBar"]) for f in marked.get("folds", [])]
        want = [("snapThrough", round(0.8 * Umax, 6), 0.25), ("snapBack", round(0.4 * Umax, 6), None)]
        check(got == want, f"{len(names)} coordinates: folds marked {got}, expected {want}")
        check(marked.get("tunnelBands") == bands, f"Umax {Umax}: tunnel bands {marked.get('tunnelBands')}, "
                                                  f"expected {bands}")
        # runnable by hand on a finished case
        p = subprocess.run([PYTHON, os.path.join(SCRIPTS, "snapfoamloop", "plotcontinuation.py"),
                            os.path.dirname(os.path.dirname(out))], capture_output=True, text=True)
        check(p.returncode == 0 and p.stdout.strip() == png, f"plotcontinuation.py CASE: {p.stdout}{p.stderr}")
        print(f"plot: {len(names)} coordinates, {os.path.getsize(png)} bytes, folds {got}, bands {bands}")


# -- inputs -----------------------------------------------------------------------
def run_driver(case, env, *extra, timeout=RUN_TIMEOUT, apps=None):
    cmd = [PYTHON, DRIVER, case] + (["--apps", apps] if apps else []) + list(extra)
    t0 = time.time()
    try:
        p = subprocess.run(cmd, cwd=case, env=dict(env, PWD=case), stdout=subprocess.PIPE,
                           stderr=subprocess.STDOUT, text=True, timeout=timeout)
    except subprocess.TimeoutExpired as e:
        raise Failure(f"the driver did not end within {timeout} s:\n{e.output or ''}")
    print(f"--- continuationStudy {' '.join(extra) or ''}: exit {p.returncode}, {time.time() - t0:.1f} s\n"
          f"{p.stdout}", flush=True)
    check("Traceback" not in p.stdout, "the driver printed a traceback:\n" + p.stdout[-3000:])
    return p.returncode, p.stdout


STUDY_DICT = """FoamFile { version 2.0; format ascii; class dictionary; object continuation; }
maxSolves   10;
np          1;
meshLevel   coarse;
"""


def do_inputs(args):
    env = dict(os.environ)
    case = fresh_copy(args, LOOP_CASE, "inputs/case")
    status, out = run_driver(case, env, apps="/nonexistent")
    check(status == 2 and "missing" in out and "system/continuation" in out, "no system/continuation", out)
    path = os.path.join(case, "system", "continuation")
    for pattern, replacement, expect in ((r"^maxSolves\s+10;", "", "missing entry 'maxSolves'"),
                                         (r"^maxSolves\s+10;", "maxSolves 2.5;", "'maxSolves' = 2.5"),
                                         (r"^np\s+1;", "np 0;", "'np' = 0"),
                                         (r"^meshLevel\s+coarse;", "meshLevel huge;", "'meshLevel' = huge")):
        with open(path, "w") as f:
            f.write(STUDY_DICT)
        edit(path, pattern, replacement)
        status, out = run_driver(case, env, apps="/nonexistent")
        check(status == 2 and expect in out and path in out, f"expected exit 2 naming {expect!r}", out)
    with open(path, "w") as f:
        f.write(STUDY_DICT)
    status, out = run_driver(case, env, apps="/nonexistent")
    check(status == 2 and "shellContinuation" in out, "a missing shellContinuation not refused", out)
    status, out = run_driver(case, env, "--max-solves", "0", apps="/nonexistent")
    check(status == 2 and "at least 1" in out, "--max-solves 0 accepted", out)
    check(not os.path.exists(os.path.join(case, "postProcessing", "aeroStore")), "a refused run wrote a store")
    print("inputs: every bad entry refused naming it")


# -- driver (a scripted shellContinuation on loopCase) ----------------------------------
FAKE = r'''#!/usr/bin/python3
"""A stand-in for shellContinuation (continuationTest.py driver): the requests of
plan.json in rounds, each round written until all its solves are in the store;
then complete, with a small branches.csv and folds.json (or, with final.json,
its "requests" as requests.json and its "folds" entries added to folds.json)."""
import json, os, sys
case = sys.argv[sys.argv.index("-case") + 1]
here = os.path.dirname(os.path.abspath(__file__))
plan = json.load(open(os.path.join(here, "plan.json")))
if os.path.exists(os.path.join(here, "fail")):
    print("--> FOAM FATAL ERROR: scripted failure of the stand-in", flush=True)
    sys.exit(1)
store = os.path.join(case, "postProcessing", "aeroStore", "solves.json")
samples = json.load(open(store))["samples"] if os.path.exists(store) else []
with open(os.path.join(here, "runs"), "a") as f:
    f.write(f"{len(samples)}\n")
out = os.path.join(case, "postProcessing", "continuation")
os.makedirs(out, exist_ok=True)
def stored(r):
    return any(abs(s["U"] - r["U"]) < 1e-9 and all(abs(a - b) < 1e-9 * max(1, abs(a)) for a, b in zip(s["q"], r["q"]))
               for s in samples)
for rnd in plan["rounds"]:
    if not all(stored(r) for r in rnd):
        json.dump({"complete": False, "requests": rnd}, open(os.path.join(out, "requests.json"), "w"))
        sys.exit(0)
with open(os.path.join(out, "branches.csv"), "w") as f:
    f.write("branch,point,lambda,U,q1,q3,q4,drag,lift,dragSd,liftSd,tipRotation_deg,stable,smallestRealPart,modelError\n")
    for p in range(5):
        U = 0.5 * p
        f.write(f"0,{p},{0.6125 * U * U},{U},1,2,3,{0.1 * U * U},{0.01 * U},0,0,{p},{int(p < 4)},-1,0.01\n")
final_path = os.path.join(here, "final.json")
final = json.load(open(final_path)) if os.path.exists(final_path) else {"requests": {"complete": True, "requests": []}}
json.dump(dict({"folds": [{"branch": 0, "U": 1.9, "lambda": 2.2, "q": [1, 2, 3], "kind": "snapThrough",
                           "errorBar_m_s": {"total": 0.1}, "verified": False}],
                "bistableInterval_m_s": None, "flowSolves": len(samples)}, **final.get("folds", {})),
          open(os.path.join(out, "folds.json"), "w"))
json.dump(final["requests"], open(os.path.join(out, "requests.json"), "w"))
'''


def unloaded_shape(case, apps, env):
    """The unloaded equilibrium of the case's shell (shellStep from q = 0 without load)."""
    work = os.path.join(case, "unloaded")
    os.makedirs(os.path.join(work, "constant"), exist_ok=True)
    shutil.copytree(os.path.join(case, "system"), os.path.join(work, "system"), dirs_exist_ok=True)
    shutil.copy2(os.path.join(case, "constant", "shellProperties"), os.path.join(work, "constant"))
    probe = os.path.join(case, "constant", "shellProperties")
    n = len(aerostore.foamdict.read(probe)["kinematics"])
    foamrun.write_state(work, [0.0] * n)
    out = os.path.join(work, "step.json")
    p = subprocess.run([os.path.join(apps, "shellStep"), "-case", work, "-noUpdate", "-output", out,
                        "-forces", "(" + " ".join(["0"] * n) + ")"], cwd=work, env=dict(env, PWD=work),
                       capture_output=True, text=True)
    check(p.returncode == 0, "shellStep failed:\n" + p.stdout[-2000:] + p.stderr[-2000:])
    with open(out) as f:
        return json.load(f)["q"]


def do_driver(args):
    env = tool_environment(args.lib)
    case = fresh_copy(args, LOOP_CASE, "driver/case")
    with open(os.path.join(case, "system", "continuation"), "w") as f:
        f.write(STUDY_DICT)
    apps = os.path.join(os.path.abspath(args.work), "driver", "apps")
    shutil.rmtree(apps, ignore_errors=True)
    os.makedirs(apps)
    for tool in ("shellSurface", "shellStep", "shellScaleFields"):
        os.symlink(os.path.join(os.path.abspath(args.apps), tool), os.path.join(apps, tool))
    with open(os.path.join(apps, "shellContinuation"), "w") as f:
        f.write(FAKE)
    os.chmod(os.path.join(apps, "shellContinuation"), 0o755)
    q0 = unloaded_shape(case, args.apps, env)
    q1 = [v * 0.98 for v in q0]
    A, B, C, D = ({"q": q0, "U": 1.0, "kind": "start", "reason": "the unloaded shape"},
                  {"q": q1, "U": 2.0, "kind": "extend", "reason": "along the branch"},
                  {"q": q1, "U": 1.5, "kind": "verify", "reason": "at the fold"},
                  {"q": q0, "U": 2.0, "kind": "scaling", "reason": "U^2 check"})
    with open(os.path.join(apps, "plan.json"), "w") as f:
        json.dump({"rounds": [[A, B], [A, dict(A, q=[v * (1 + 1e-11) for v in q0]), C], [D]]}, f)
    store_path = os.path.join(case, "postProcessing", "aeroStore", "solves.json")

    def samples():
        return json.load(open(store_path))["samples"] if os.path.exists(store_path) else []

    # The budget: 2 solves, then round 2 wants C: exit 1, the outputs and the store kept
    status, out = run_driver(case, env, "--max-solves", "2", apps=apps)
    check(status == 1 and "maxSolves = 2" in out and "NOT complete" in out, "the budget was not an error", out)
    s = samples()
    check([(x["kind"], x["U"]) for x in s] == [("start", 1.0), ("extend", 2.0)], f"stored {s}", out)
    check(all(x["meshKey"] == aerostore.mesh_key(case, "coarse") and x["rho"] == 1.225 for x in s), "keys", out)
    check(os.path.isfile(os.path.join(case, "postProcessing", "continuation", "requests.json")),
          "the last requests.json was not kept", out)
    check("[solve 2/2] extend U 2 m/s" in out and "ETA" in out, "no progress line", out)

    # A second driver is refused while one runs; the first, killed during a
    # solve, loses that solve only and its stale lock is taken over
    log_path = os.path.join(os.path.abspath(args.work), "driver", "first.log")
    with open(log_path, "w") as log:
        p = subprocess.Popen([PYTHON, DRIVER, case, "--apps", apps], cwd=case, env=dict(env, PWD=case), stdout=log,
                             stderr=subprocess.STDOUT, start_new_session=True)
        try:
            lock = os.path.join(case, "postProcessing", "continuation.lock")
            wait_for(p, lambda: os.path.isfile(lock) and open(lock).read().strip(), "the lock", log_path)
            status, out = run_driver(case, env, apps=apps)
            check(status == 2 and f"another continuation study (pid {p.pid})" in out, "no refusal", out)
            sim = os.path.join(case, "continuationWork", "s0003", "log.simpleFoam")
            wait_for(p, lambda: os.path.isfile(sim), "the third solve", log_path)
        finally:
            kill_group(p)
    check(len(samples()) == 2, f"the killed run stored {len(samples())} samples, not 2")
    status, out = run_driver(case, env, apps=apps)
    check(status == 0 and f"stale lock of pid {p.pid}" in out, "the resumed study did not finish", out)
    s = samples()
    check([(x["kind"], x["U"]) for x in s] == [("start", 1.0), ("extend", 2.0), ("verify", 1.5), ("scaling", 2.0)],
          f"after the resume the store has {[(x['kind'], x['U']) for x in s]}", out)
    check("2 already stored" in out and "1 to run" in out, "the stored solves (and the 1e-11 copy) were not "
                                                          "recognised", out)
    check(s[2]["mapped"] is True, "the third solve was not mapped from a stored one", out)
    check("snapThrough at 1.9 m/s +- 0.1" in out, "no fold summary", out)
    png = os.path.join(case, "postProcessing", "continuation", "continuation.png")
    check(os.path.isfile(png) and os.path.getsize(png) > 0, "no continuation.png", out)
    with_fields = [x["id"] for x in s if os.path.isdir(os.path.join(case, "continuationWork", x["id"], "constant",
                                                                    "polyMesh"))]
    check(len(with_fields) <= 3, f"solves with their fields kept: {with_fields}")
    check(all(os.path.isfile(os.path.join(case, "continuationWork", x["id"], "log.simpleFoam")) for x in s),
          "a solve's log was deleted")
    for x in s:
        check(all(isinstance(x[k], (int, float)) and math.isfinite(x[k]) for k in ("drag", "lift", "lambda")),
              f"sample {x['id']}: {x}")

    # A second run of the finished study: no flow solve
    status, out = run_driver(case, env, apps=apps)
    check(status == 0 and "0 new flow solves" in out and len(samples()) == 4, "the second run solved again", out)
    # ... and folds.json states the diagram's cost: every solve on this mesh, their summed wall time
    with open(os.path.join(case, "postProcessing", "continuation", "folds.json")) as f:
        cost = json.load(f).get("cost", {})
    check(cost.get("flowSolves") == 4 and cost.get("newFlowSolvesThisRun") == 0
          and abs(cost.get("flowSolveWall_s", -1) - round(sum(x["wall"] for x in samples()), 1)) <= 0.05,
          f"folds.json cost {cost}", out)

    # Not complete, no solve requested: finished but incomplete (exit 3), the
    # reasons, the seeds and the failed verification logged, everything written
    out_dir = os.path.join(case, "postProcessing", "continuation")
    final = os.path.join(apps, "final.json")
    reasons = ["1 unexplored seed(s)", "1 failed verification(s)"]
    seed = {"q": [1.5, 2.5, 3.5], "U": 1.75, "what": "an equilibrium of s0002's load frozen in direction"}
    failed = "fold 0: s0003 at U = 1.5 m/s has the coupled residual 0.2 > verifyTolerance 0.05"
    with open(final, "w") as f:
        json.dump({"requests": {"complete": False, "incomplete": reasons, "requests": []},
                   "folds": {"complete": False, "unexploredSeeds": [seed], "failedVerifications": [failed]}}, f)
    os.remove(png)
    status, out = run_driver(case, env, apps=apps)
    check(status == 3, f"an incomplete diagram with no request is exit {status}, not 3", out)
    check(all(r in out for r in reasons) and seed["what"] in out and "q (1.5, 2.5, 3.5)" in out and failed in out
          and "NOT complete" in out and "continuationStudy: FAILED" not in out,
          "the incomplete diagram's reasons not logged", out)
    check(os.path.isfile(png) and os.path.getsize(png) > 0 and "snapThrough at 1.9 m/s +- 0.1" in out,
          "the incomplete diagram was not plotted and summarised", out)
    with open(os.path.join(out_dir, "folds.json")) as f:
        cost = json.load(f).get("cost", {})
    check(cost.get("flowSolves") == 4 and cost.get("newFlowSolvesThisRun") == 0 and len(samples()) == 4,
          f"the incomplete diagram's cost {cost}", out)
    # ... but requests only of stored solves would be asked forever: exit 1
    with open(final, "w") as f:
        json.dump({"requests": {"complete": False, "incomplete": ["1 flow solve(s) requested"], "requests": [A]}}, f)
    status, out = run_driver(case, env, apps=apps)
    check(status == 1 and "requests only solves that are in the store" in out, "stored-only requests accepted", out)
    for bad in ("4 unexplored seeds", [3]):
        with open(final, "w") as f:
            json.dump({"requests": {"complete": False, "incomplete": bad, "requests": []}}, f)
        status, out = run_driver(case, env, apps=apps)
        check(status == 1 and "'incomplete'" in out and "requests.json" in out, f"'incomplete' = {bad!r} accepted",
              out)
    os.remove(final)

    # A failing shellContinuation stops the study with its message
    open(os.path.join(apps, "fail"), "w").close()
    status, out = run_driver(case, env, apps=apps)
    check(status == 1 and "scripted failure of the stand-in" in out and "shellContinuation failed" in out,
          "a failing shellContinuation did not stop the study", out)
    # --fresh: the store, the outputs and the work folder discarded (one solve allowed)
    os.remove(os.path.join(apps, "fail"))
    status, out = run_driver(case, env, "--fresh", "--max-solves", "1", apps=apps)
    check(status == 1 and "0 solves on this mesh (0 in all)" in out and len(samples()) == 1
          and not os.path.isdir(os.path.join(case, "continuationWork", "s0002")), "--fresh did not start over", out)
    print(f"driver: {len(s)} solves, budget, lock, kill + resume, second run without CFD, incomplete (exit 3), "
          "stored-only requests, tool failure, --fresh")


# -- scaling ----------------------------------------------------------------------
def do_scaling(args):
    """The U^2 scaling at a fixed shape, measured (issue 8: confirm, do not assume)."""
    name, velocities, tolerance = SCALING[args.check]
    env = tool_environment(args.lib)
    os.environ.update(env)
    case = fresh_copy(args, os.path.join(HERE, name), f"{args.check}/{name}")
    q = unloaded_shape(case, args.apps, env)
    rho = aerostore.read_rho(case)
    solver = foamrun.FlowSolver(case, os.path.abspath(args.apps), 1, "coarse", print)
    results = []
    for i, U in enumerate(velocities):
        folder = os.path.join(case, f"solve{i}")
        r = solver.solve(folder, q, U, None)
        lam = aerostore.dynamic_pressure(rho, U)
        results.append((U, lam, r))
        print(f"U {U} m/s: lambda {lam:.6g} Pa, F ({', '.join(f'{f:.6g}' for f in r.forces)}), drag {r.drag:.6g} N, "
              f"lift {r.lift:.6g} N, {r.iterations} iterations")
    (U1, l1, r1), (U2, l2, r2) = results
    c1 = r1.forces + [r1.drag, r1.lift]
    c2 = r2.forces + [r2.drag, r2.lift]
    c1 = [v / l1 for v in c1]
    c2 = [v / l2 for v in c2]
    names = [f"F{j + 1}" for j in range(len(r1.forces))] + ["drag", "lift"]
    # Relative to the size of the vector of generalised forces (components
    # near zero would make a per-component ratio meaningless), and per
    # component for drag.
    nf = len(r1.forces)
    size = math.sqrt(sum(v * v for v in c1[:nf]))
    diff_forces = math.sqrt(sum((a - b) ** 2 for a, b in zip(c1[:nf], c2[:nf]))) / size
    diff_drag = abs(c2[nf] - c1[nf]) / abs(c1[nf])
    for n, a, b in zip(names, c1, c2):
        print(f"  c_{n}: {a:.6g} at {U1} m/s, {b:.6g} at {U2} m/s, relative difference "
              f"{abs(b - a) / max(abs(a), 1e-300):.3%}")
    print(f"scaling ({name}, {U1} and {U2} m/s): |c(U2) - c(U1)| / |c(U1)| = {diff_forces:.3%} (generalised "
          f"forces), drag {diff_drag:.3%}; tolerance {tolerance:.0%} on the generalised forces")
    check(diff_forces <= tolerance, f"{name}: c = F / lambda differs by {diff_forces:.3%} between {U1} and {U2} m/s, "
                                    f"more than {tolerance:.0%}")


# -- study (snapCase with shellContinuation) -------------------------------------------
def bracket_distance(U, bracket):
    lo, hi = sorted(bracket)
    return 0.0 if lo <= U <= hi else min(abs(U - lo), abs(U - hi))


def fold_accuracy(folds, path):
    """Every snap-through and snap-back fold of folds.json against the fine loop's
    bracket: within ACCEPT_M_S (a Failure otherwise), and whether the fold's own
    total error bar reaches the bracket (printed). Where it does not, the frozen-load
    limit of the stretch ending at the fold is printed beside it: the velocity at
    which that stretch's states stop being minima of the shell under their own load
    frozen (branches.csv frozenLoadBarrier_J falls to 0), beyond which only the
    aerodynamic stiffness -lambda dc/dq holds them. A loop solves the shell under a
    frozen load at every update, so it cannot follow a stretch past that limit;
    a gap between fold and loop there is the model's dc/dq, which the error bar
    (the model's value error, the remeshing noise, the mesh bias) does not contain."""
    from compareLoopContinuation import Continuation, InputError   # scripts/ (on sys.path)
    try:
        cont = Continuation(os.path.join(os.path.dirname(path), "branches.csv"))
    except InputError as e:
        cont, why = None, str(e)
    report = []
    for kind, bracket in FINE_LOOP.items():
        found = [f for f in folds.get("folds") or [] if f.get("kind") == kind]
        check(found, f"{path}: no {kind} fold (the fine loop has one in {bracket} m/s)")
        best = min(found, key=lambda f: bracket_distance(f["U"], bracket))
        d = bracket_distance(best["U"], bracket)
        bar = (best.get("errorBar_m_s") or {}).get("total")
        check(d <= ACCEPT_M_S, f"{path}: {kind} fold at {best['U']:.3f} m/s is {d:.3f} m/s from the fine loop's "
                               f"bracket {bracket[0]}-{bracket[1]} m/s (more than {ACCEPT_M_S})")
        covered = bar is not None and d <= bar
        line = (f"{kind}: fold {best['U']:.3f} +- {bar if bar is None else round(bar, 3)} m/s, fine loop "
                f"{bracket[0]}-{bracket[1]} m/s: {d:.3f} m/s off (<= {ACCEPT_M_S}: ok); "
                f"{'within' if covered else 'NOT within'} its error bar")
        if not covered:
            if cont is None:
                line += f" (no frozen-load limit: {why})"
            else:
                limit, note = cont.frozen_load_limit(best)
                line += (f"; frozen-load limit of its stretch {limit[0]:.3f}-{limit[1]:.3f} m/s, "
                         f"{bracket_distance(0.5 * (limit[0] + limit[1]), bracket):.3f} m/s from the fine loop"
                         if limit else f"; {note}")
        report.append(line)
    if cont is not None:
        report += frozen_load_limits(folds, cont, path)
    for line in report:
        print(f"fold accuracy: {line}")
    return report


def frozen_load_limits(folds, cont, path):
    """FROZEN_LIMIT_REGION and the snap-back's null limit, on the fold nearest the
    fine loop's bracket of each kind; folds.json's field (the library's) where it
    has one, checked against branches.csv (compareLoopContinuation's check), else
    the bracket of branch points from branches.csv (an older record)."""
    report = []
    for kind, bracket in FINE_LOOP.items():
        fold = min((f for f in folds.get("folds") or [] if f.get("kind") == kind),
                   key=lambda f: bracket_distance(f["U"], bracket))
        limit, note = cont.frozen_load_limit(fold)
        source = "folds.json" if "frozenLoadLimitStatus" in fold else "branches.csv frozenLoadBarrier_J (older record)"
        if "frozenLoadLimitStatus" in fold:
            agrees, what = cont.check_frozen_load_limit(fold)
            check(agrees is not False, f"{path}: {kind}: folds.json's frozen-load limit disagrees with branches.csv: {what}")
            check(fold.get("errorBarContainsFrozenLoadGap") in (False, None),
                  f"{path}: {kind}: errorBarContainsFrozenLoadGap must be false (or null without a gap)")
            top = folds.get(f"{kind}FrozenLoadLimit_m_s")
            check(top == fold.get("frozenLoadLimit_m_s") or fold["U"] != folds.get(f"{kind}_m_s"),
                  f"{path}: {kind}FrozenLoadLimit_m_s {top} is not its fold's {fold.get('frozenLoadLimit_m_s')}")
        bar = (fold.get("errorBar_m_s") or {}).get("total") or 0.0
        if kind in FROZEN_LIMIT_REGION:
            lo, hi = FROZEN_LIMIT_REGION[kind]
            check(limit is not None, f"{path}: {kind}: no frozen-load limit ({note}); expected one in {lo}-{hi} m/s")
            check(lo <= limit[0] and limit[1] <= hi,
                  f"{path}: {kind}: frozen-load limit {limit} m/s ({source}) outside {lo}-{hi} m/s")
            report.append(f"{kind}: frozen-load limit {limit[0]:.3f}-{limit[1]:.3f} m/s ({source}), in {lo}-{hi}; "
                          f"gap to the fold {fold['U'] - 0.5 * (limit[0] + limit[1]):.3f} m/s, its error bar "
                          f"{bar:.3f}; {bracket_distance(0.5 * (limit[0] + limit[1]), bracket):.3f} m/s from the fine loop")
        else:
            check(limit is None or max(abs(limit[0] - fold["U"]), abs(limit[1] - fold["U"])) <= bar,
                  f"{path}: {kind}: frozen-load limit {limit} m/s ({source}), expected none or the fold "
                  f"{fold['U']:.3f} +- {bar:.3f} m/s")
            where = (f"none ({note})" if limit is None else
                     f"{limit[0]:.3f}-{limit[1]:.3f} m/s, at the fold {fold['U']:.3f} +- {bar:.3f}")
            report.append(f"{kind}: frozen-load limit {where} ({source}): a loop snaps at the fold")
    return report


def check_fine_loop_row():
    """FINE_LOOP as written is the reference row of the committed table (so a
    regenerated table that moved is noticed here)."""
    variant, path = FINE_LOOP_ROW
    with open(path, newline="") as f:
        row = next((r for r in csv.DictReader(f) if r["variant"] == variant), None)
    check(row is not None, f"{path}: no row {variant}")
    got = {"snapThrough": tuple(sorted((float(row["snapThroughLow"]), float(row["snapThroughHigh"])))),
           "snapBack": tuple(sorted((float(row["snapBackLow"]), float(row["snapBackHigh"]))))}
    check(got == {k: tuple(sorted(v)) for k, v in FINE_LOOP.items()},
          f"{path} row {variant} has brackets {got}, FINE_LOOP says {FINE_LOOP}")


def do_fold_accuracy(args):
    check_fine_loop_row()
    with open(RECORDED_FOLDS) as f:
        fold_accuracy(json.load(f), RECORDED_FOLDS)


def do_snap_store(args):
    """shellContinuation on SNAP_STORE in a copy of snapCase: no CFD."""
    sys.path.insert(0, SCRIPTS)
    case = fresh_copy(args, SNAP_CASE, "snapStore/snapCase")
    with open(os.path.join(SNAP_CASE, "system", "continuation")) as f:
        level = next(l.split()[1].rstrip(";") for l in f if l.split()[:1] == ["meshLevel"])
    key = aerostore.mesh_key(SNAP_CASE, level)
    with open(SNAP_STORE) as f:
        samples = json.load(f)["samples"]
    keys = {smp["meshKey"] for smp in samples}
    check(keys == {key}, f"{SNAP_STORE}: the stored solves' mesh keys {sorted(keys)} are not snapCase's {key}: the "
                         "case changed what a flow solve gives since they were made (make the store again: see SNAP_STORE)")
    os.makedirs(os.path.join(case, "postProcessing", "aeroStore"))
    shutil.copy2(SNAP_STORE, os.path.join(case, "postProcessing", "aeroStore", "solves.json"))
    env = tool_environment(args.lib)
    env["PWD"] = case
    tool = os.path.join(args.apps, "shellContinuation")
    t0 = time.time()
    p = subprocess.run([tool, "-case", case, "-meshKey", key], cwd=case, env=env, capture_output=True, text=True)
    check(p.returncode == 0, f"shellContinuation failed ({p.returncode})", p.stdout[-3000:] + p.stderr[-2000:])
    out_dir = os.path.join(case, "postProcessing", "continuation")
    with open(os.path.join(out_dir, "folds.json")) as f:
        folds = json.load(f)
    check(folds["flowSolves"] == len(samples), f"{folds['flowSolves']} solves read, the store has {len(samples)}")
    check(folds["complete"] and folds["pendingRequests"] == 0,
          f"the stored solves no longer finish the diagram: incomplete {folds['incomplete']}, "
          f"{folds['pendingRequests']} requests")
    for fold in folds["folds"]:
        check("frozenLoadLimitStatus" in fold, f"folds.json: fold at {fold['U']} m/s has no frozen-load limit fields")
    fold_accuracy(folds, os.path.join(out_dir, "folds.json"))
    # the staggered (lagged) iteration's flip on the curled stretch: before its frozen-load limit,
    # alternating (the weakening load), and where every lagged loop of docs/results.md snaps after it
    from staggeredGainCheck import check_pole_at_frozen_load_limit, flip_points
    with open(os.path.join(out_dir, "branches.csv")) as f:
        rows = list(csv.DictReader(f))
    check_pole_at_frozen_load_limit(rows, lambda msg: check(False, msg))
    flips = flip_points(rows)
    limit = folds["snapThroughFrozenLoadLimit_m_s"]
    first = min((x for x in flips if x["U"] < limit), key=lambda x: x["U"], default=None)
    check(first is not None and first["dominantSign"] < 0,
          f"no alternating flip of the staggered iteration below the snap-through's frozen-load limit {limit}: {flips}")
    print(f"snapStore: the staggered iteration flips at {first['U']:.3f} m/s on the curled stretch (gain 1, "
          f"alternating), below the frozen-load limit {limit:.3f} m/s")
    print(f"snapStore: {len(samples)} stored solves, shellContinuation {time.time() - t0:.1f} s; "
          f"snap-through {folds['snapThrough_m_s']:.3f} m/s (frozen-load limit "
          f"{folds['snapThroughFrozenLoadLimit_m_s']}), snap-back {folds['snapBack_m_s']:.3f} m/s "
          f"(frozen-load limit {folds['snapBackFrozenLoadLimit_m_s']})")


def do_study(args):
    env = tool_environment(args.lib)
    case = fresh_copy(args, SNAP_CASE, "study/snapCase")
    apps = os.path.abspath(args.apps)
    check(os.access(os.path.join(apps, "shellContinuation"), os.X_OK), f"no {apps}/shellContinuation")
    store_path = os.path.join(case, "postProcessing", "aeroStore", "solves.json")
    out_dir = os.path.join(case, "postProcessing", "continuation")
    t0 = time.time()
    status, out = run_driver(case, env, apps=apps, timeout=STUDY_TIMEOUT)
    with open(os.path.join(os.path.dirname(case), "study.log"), "w") as f:
        f.write(out)
    check(status == 0, f"the study failed (exit {status}{': finished but NOT complete' if status == 3 else ''})", out)
    first = time.time() - t0
    with open(store_path) as f:
        solves = len(json.load(f)["samples"])
    with open(os.path.join(out_dir, "folds.json")) as f:
        folds = json.load(f)
    kinds = {}
    for fold in folds.get("folds") or []:
        kinds.setdefault(fold.get("kind"), []).append(fold)
    check("snapThrough" in kinds and "snapBack" in kinds, f"folds.json has folds of kinds {sorted(kinds)}, "
                                                          "expected a snapThrough and a snapBack")
    through = [f["U"] for f in kinds["snapThrough"]]
    back = [f["U"] for f in kinds["snapBack"]]
    fold_accuracy(folds, os.path.join(out_dir, "folds.json"))
    check(os.path.isfile(os.path.join(out_dir, "continuation.png")), "no continuation.png")
    # A second run: the same diagram from the store, no new CFD
    status, out2 = run_driver(case, env, apps=apps, timeout=STUDY_TIMEOUT)
    check(status == 0, f"the second run failed (exit {status})", out2)
    with open(store_path) as f:
        again = len(json.load(f)["samples"])
    check(again == solves, f"the second run added {again - solves} flow solves to the store")
    check("0 new flow solves" in out2, "the second run reports flow solves", out2)
    print(f"study: {solves} flow solves, {first:.0f} s; snap-through {through} m/s, snap-back {back} m/s, "
          f"bistable {folds.get('bistableInterval_m_s')}; second run without CFD")


CHECKS = {"store": do_store, "plot": do_plot, "inputs": do_inputs, "driver": do_driver, "scaling": do_scaling,
          "scalingSnap": do_scaling, "study": do_study, "foldAccuracy": do_fold_accuracy,
          "snapStore": do_snap_store}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("check", choices=sorted(CHECKS))
    ap.add_argument("--work", required=True, help="folder for the case copies")
    ap.add_argument("--apps", default="", help="folder of shellStep, shellSurface, shellContinuation")
    ap.add_argument("--lib", default="", help="folder of libsnapfoamFoamCoupling.so")
    args = ap.parse_args()
    args.apps, args.lib = os.path.abspath(args.apps), os.path.abspath(args.lib)
    t0 = time.time()
    try:
        CHECKS[args.check](args)
    except Failure as e:
        print(f"continuationTest {args.check}: FAILED: {e}", flush=True)
        return 1
    print(f"continuationTest {args.check}: passed ({time.time() - t0:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
