#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Fuzz of the velocity loop driver's inputs (scripts/velocityLoop.py).

Usage: fuzzInputs.py [--case DIR] [--work DIR] [--seed N] [--random N] [--quick]

Mutates a copy of a case (default tests/foamCoupling/loopCase): entries of
system/velocityLoop (missing, duplicated, wrong type, zero, negative, NaN,
inf, huge, out of order, unknown, removed; schedule adaptive's snapResolution
and foldGuidance; scheme movingMesh's maxRemeshes and the files it needs:
system/shellCoupling, constant/dynamicMeshDict, 0.orig/pointDisplacement),
its structure (truncated, no ';', binary, empty, a directory, #include,
$macro), system/flowConditions (intensity, LyRef), and the command line
(--np 0 / -1 / abc, --max-steps, --start, --fresh, a missing or wrong case).
Each mutation runs the driver with --apps set to an empty folder, so that
nothing is ever solved: an input the driver accepts ends in
"no .../shellStep: run ./Allwmake first". (The contents of shellCoupling,
dynamicMeshDict and pointDisplacement are read by shellSimpleFoam, not by
the driver: tests/foamCoupling/fuzz/fuzz.py fuzzes them there.)

Each mutation expects one of
  refused   exit 2, the file (and the key, where there is one) named in the
            message, no traceback, within 20 s, no loopWork/ nor record made;
  accepted  a valid control (exit 2 with the missing-shellStep message only).
The catalogue is fixed; --random N adds N combinations of 2-3 invalid
mutations drawn with --seed (deterministic). --quick: a fixed subset for the
ctest (velocityLoop.fuzz). Exit 0 when every mutation behaved, 1 otherwise
(the misbehaving ones listed with their output).
"""
import argparse
import os
import random
import re
import shutil
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
DRIVER = os.path.join(HERE, "velocityLoop.py")
PYTHON = "/usr/bin/python3"
TIMEOUT = 20
LOOP = "system/velocityLoop"
FLOW = "system/flowConditions"

# Values that are invalid for an entry of each kind in any valid dictionary
# (an independent oracle: written from the documented ranges in
# docs/reliability.md, "Driver inputs", not from config.py).
NOT_NUMBER = ["", "abc", "nan", "NaN", "inf", "-inf", "1e999", "(1 2)", "{ }", "yes", '"2"', "1 2"]
BAD = {
    "Umax": NOT_NUMBER + ["0", "-1", "-0", "151", "1e300", "0.5"],          # 0.5 < step 1
    "step": NOT_NUMBER + ["0", "-1", "1e300", "3"],                          # 3 > Umax 2
    "fineStep": NOT_NUMBER + ["0", "-1e-3", "2"],                            # 2 > step
    "fineUp": ["(2 1)", "(0)", "(0 1 2)", "(-1 1)", "(0 3)", "(a b)", "(nan 1)", "1", "(0 inf)", "()"],
    "fineDown": ["(2 1)", "(0)", "(0 1 2)", "(-1 1)", "(0 3)", "(a b)", "(nan 1)", "1", "()"],
    "schedule": ["Uniform", "bisect", "1", "(uniform)", '""'],
    "scheme": ["Lagged", "fixedpoint", "1", "(lagged)", '""', "aitken"],
    "initialRelaxation": NOT_NUMBER + ["0", "-0.5", "1.5"],
    "fixedPointTolerance": NOT_NUMBER + ["0", "-1", "11"],
    "maxFixedPointIterations": ["0", "-1", "2.5", "abc", "nan", "1e9", "99999999999", "(4)", "1"],  # 1: <= stallWindow
    "stallWindow": ["0", "-1", "1.5", "abc", "4", "1e3", "99999999999"],    # 4: not below the cap 4
    "loadIncrements": ["0", "-1", "2.5", "abc", "nan", "1e9", "99999999999", "(20)"],
    "minimiser": ["bfgs", "Newton", "1", "(newton)"],
    "np": ["0", "-1", "1.5", "abc", "nan", "100000", "(1)"],
    "meshLevel": ["medium", "../coarse", "1", "(coarse)", "fine"],
    "maxRemeshes": ["-1", "2.5", "abc", "nan", "inf", "101", "1e9", "99999999999", "(4)", "", "yes"],  # 0..100
}
GOOD = {  # valid values (controls: must be accepted)
    "Umax": ["1.5", "3"], "step": ["2"], "fineStep": ["0.25", "1e-300"], "fineUp": ["(1 2)", "(0 0)"],
    "scheme": ["fixedPoint", "movingMesh"], "initialRelaxation": ["1", "0.05"], "maxFixedPointIterations": ["10"],
    "loadIncrements": ["1", "100"], "minimiser": ["lbfgs"], "np": ["2"], "maxRemeshes": ["0", "100"],
}
# scheme movingMesh needs the coupled solver's files (config.py): each one missing is refused
MOVING_MESH_FILES = ("system/shellCoupling", "constant/dynamicMeshDict", "0.orig/pointDisplacement")
FLOW_BAD = {"intensity": NOT_NUMBER + ["0", "-0.1", "2"], "LyRef": NOT_NUMBER + ["0", "-1"]}


class Mutation:
    def __init__(self, name, expect, names, edits=(), argv=None, case_fn=None):
        self.name, self.expect, self.names = name, expect, list(names)
        self.edits, self.argv, self.case_fn = list(edits), argv, case_fn


def set_entry(text, key, value):
    new, n = re.subn(rf"^(\s*){re.escape(key)}\s[^;\n]*;", lambda m: f"{m.group(1)}{key} {value};", text,
                     count=1, flags=re.M)
    if n != 1:
        raise RuntimeError(f"no entry {key} to mutate")
    return new


def delete_entry(text, key):
    return re.sub(rf"^\s*{re.escape(key)}\s[^;\n]*;[^\n]*\n", "", text, count=1, flags=re.M)


def catalogue(keys):
    out = []
    for key in keys:
        out.append(Mutation(f"{key}: missing", "refused", [LOOP, key],
                            [(LOOP, lambda t, k=key: delete_entry(t, k))]))
        out.append(Mutation(f"{key}: given twice", "refused", [LOOP, key],
                            [(LOOP, lambda t, k=key: t + f"\n{k} 1;\n")]))
        for v in BAD.get(key, []):
            out.append(Mutation(f"{key} = {v!r}", "refused", [LOOP, key],
                                [(LOOP, lambda t, k=key, v=v: set_entry(t, k, v))]))
        for v in GOOD.get(key, []):
            out.append(Mutation(f"{key} = {v!r} (valid)", "accepted", [],
                                [(LOOP, lambda t, k=key, v=v: set_entry(t, k, v))]))
    out.append(Mutation("fineUp (0 2) with fineStep 1e-6: too many velocities", "refused", [LOOP, "fineStep"],
                        [(LOOP, lambda t: set_entry(set_entry(t, "fineUp", "(0 2)"), "fineStep", "1e-6"))]))
    out.append(Mutation("schedule adaptive without snapResolution", "refused", [LOOP, "snapResolution"],
                        [(LOOP, lambda t: set_entry(t, "schedule", "adaptive") + "\nfoldGuidance 0.5;\n")]))
    out.append(Mutation("snapResolution with schedule uniform", "refused", [LOOP, "snapResolution", "adaptive"],
                        [(LOOP, lambda t: t + "\nsnapResolution 0.1;\n")]))
    for v in NOT_NUMBER + ["0", "-0.1", "2"]:  # 2 > fineStep
        out.append(Mutation(f"schedule adaptive, snapResolution = {v!r}", "refused", [LOOP, "snapResolution"],
                            [(LOOP, lambda t, v=v: set_entry(t, "schedule", "adaptive")
                              + f"\nsnapResolution {v};\nfoldGuidance 0.5;\n")]))
    for v in NOT_NUMBER + ["-0.1", "1.5"]:
        out.append(Mutation(f"schedule adaptive, foldGuidance = {v!r}", "refused", [LOOP, "foldGuidance"],
                            [(LOOP, lambda t, v=v: set_entry(t, "schedule", "adaptive")
                              + f"\nsnapResolution 0.25;\nfoldGuidance {v};\n")]))
    out.append(Mutation("schedule adaptive without foldGuidance", "refused", [LOOP, "foldGuidance"],
                        [(LOOP, lambda t: set_entry(t, "schedule", "adaptive") + "\nsnapResolution 0.25;\n")]))
    out.append(Mutation("schedule adaptive, snapResolution 0.25, foldGuidance 0 (valid)", "accepted", [],
                        [(LOOP, lambda t: set_entry(t, "schedule", "adaptive")
                          + "\nsnapResolution 0.25;\nfoldGuidance 0;\n")]))
    for v in ("0.1", "1"):   # the adaptive schedule's entries given twice
        for key in ("snapResolution", "foldGuidance"):
            out.append(Mutation(f"schedule adaptive, {key} given twice (second {v})", "refused", [LOOP, key],
                                [(LOOP, lambda t, k=key, v=v: set_entry(t, "schedule", "adaptive")
                                  + f"\nsnapResolution 0.25;\nfoldGuidance 0.5;\n{k} {v};\n")]))
    # the default main job: scheme movingMesh (with schedule adaptive), its files
    movingMesh = lambda t: set_entry(t, "scheme", "movingMesh")
    for rel in MOVING_MESH_FILES:
        out.append(Mutation(f"scheme movingMesh without {rel}", "refused", [LOOP, rel, "movingMesh"],
                            [(LOOP, movingMesh)], case_fn=lambda c, r=rel: os.remove(os.path.join(c, r))))
        out.append(Mutation(f"scheme movingMesh, {rel} a directory", "refused", [LOOP, rel, "movingMesh"],
                            [(LOOP, movingMesh)], case_fn=lambda c, r=rel: (os.remove(os.path.join(c, r)),
                                                                             os.mkdir(os.path.join(c, r)))))
        out.append(Mutation(f"scheme lagged without {rel} (valid: not needed)", "accepted", [],
                            case_fn=lambda c, r=rel: os.remove(os.path.join(c, r))))
    out.append(Mutation("scheme movingMesh, schedule adaptive (valid)", "accepted", [],
                        [(LOOP, lambda t: set_entry(movingMesh(t), "schedule", "adaptive")
                          + "\nsnapResolution 0.25;\nfoldGuidance 0.5;\n")]))
    out.append(Mutation("scheme movingMesh, maxRemeshes 0 (valid)", "accepted", [],
                        [(LOOP, lambda t: set_entry(movingMesh(t), "maxRemeshes", "0"))]))
    for v in BAD["maxRemeshes"][:6]:
        out.append(Mutation(f"scheme movingMesh, maxRemeshes = {v!r}", "refused", [LOOP, "maxRemeshes"],
                            [(LOOP, lambda t, v=v: set_entry(movingMesh(t), "maxRemeshes", v))]))
    for typo in ("Umaxx", "fineup", "shceme", "np2", "loadIncrement", "maxRemesh", "snapresolution"):
        out.append(Mutation(f"unknown entry {typo}", "refused", [LOOP, typo],
                            [(LOOP, lambda t, x=typo: t + f"\n{x} 1;\n")]))
    out.append(Mutation("removed entry snapDistance", "refused", [LOOP, "snapDistance", "removed"],
                        [(LOOP, lambda t: t + "\nsnapDistance 0.5;\n")]))
    structural = [
        ("no ';' after Umax", lambda t: re.sub(r"^(Umax\s+[^;]*);", r"\1", t, flags=re.M)),
        ("unbalanced '('", lambda t: set_entry(t, "fineUp", "(0 0")),
        ("unbalanced '{'", lambda t: t + "\nextra { a 1;\n"),
        ("stray '}'", lambda t: t + "\n}\n"),
        ("empty file", lambda t: ""),
        ("only comments", lambda t: "// nothing\n/* here */\n"),
        ("#include", lambda t: t + '\n#include "other"\n'),
        ("$macro", lambda t: t + "\n$Umax;\n"),
        ("unterminated comment", lambda t: t + "\n/* ...\n"),
    ]
    for name, fn in structural:
        out.append(Mutation(f"structure: {name}", "refused", [LOOP], [(LOOP, fn)]))
    out.append(Mutation("structure: binary", "refused", [LOOP],
                        [(LOOP, lambda t: None)], case_fn=lambda c: open(os.path.join(c, LOOP), "wb").write(
                            bytes(range(256)) * 4)))
    out.append(Mutation("structure: a directory", "refused", [LOOP], [],
                        case_fn=lambda c: (os.remove(os.path.join(c, LOOP)), os.mkdir(os.path.join(c, LOOP)))))
    out.append(Mutation("structure: missing", "refused", [LOOP], [],
                        case_fn=lambda c: os.remove(os.path.join(c, LOOP))))
    for key, values in FLOW_BAD.items():
        out.append(Mutation(f"flowConditions {key}: missing", "refused", [FLOW, key],
                            [(FLOW, lambda t, k=key: delete_entry(t, k))]))
        for v in values:
            out.append(Mutation(f"flowConditions {key} = {v!r}", "refused", [FLOW, key],
                                [(FLOW, lambda t, k=key, v=v: set_entry(t, k, v))]))
    out.append(Mutation("flowConditions: missing file", "refused", [FLOW], [],
                        case_fn=lambda c: os.remove(os.path.join(c, FLOW))))
    for opt, values in (("--np", ["0", "-1", "abc", "1.5", ""]), ("--max-steps", ["-1", "abc", "1e3"])):
        for v in values:
            out.append(Mutation(f"option {opt} {v!r}", "refused", [opt], argv=[opt, v]))
    for v in ("Curled", "flat", "", "1", "curled,flattest"):
        out.append(Mutation(f"option --start {v!r}", "refused", ["--start"], argv=["--start", v]))
    out.append(Mutation("option --start without a value", "refused", ["--start"], argv=["--start"]))
    for v in ("curled", "flattest"):
        out.append(Mutation(f"option --start {v} (valid)", "accepted", [], argv=["--start", v]))
    out.append(Mutation("option --start flattest with scheme movingMesh (valid)", "accepted", [],
                        [(LOOP, lambda t: set_entry(t, "scheme", "movingMesh"))], argv=["--start", "flattest"]))
    out.append(Mutation("option --fresh with a value", "refused", ["yes"], argv=["--fresh", "yes"]))
    out.append(Mutation("option --np 2 (valid)", "accepted", [], argv=["--np", "2"]))
    out.append(Mutation("option --bogus", "refused", ["--bogus"], argv=["--bogus"]))
    out.append(Mutation("case: missing directory", "refused", ["does-not-exist"],
                        argv=["@CASE@/does-not-exist"]))
    out.append(Mutation("case: a file", "refused", ["system/velocityLoop"], argv=["@CASE@/system/velocityLoop"]))
    out.append(Mutation("case: no system/", "refused", [LOOP], case_fn=lambda c: shutil.rmtree(
        os.path.join(c, "system"))))
    out.append(Mutation("unchanged (valid)", "accepted", []))
    return out


def combos(keys, n, seed):
    rng = random.Random(seed)
    out = []
    for i in range(n):
        chosen = rng.sample([k for k in keys if BAD.get(k)], rng.choice((2, 3)))
        edits, names = [], [LOOP]
        label = []
        for k in chosen:
            v = rng.choice(BAD[k])
            edits.append((LOOP, lambda t, k=k, v=v: set_entry(t, k, v)))
            label.append(f"{k}={v!r}")
        out.append(Mutation("combo: " + ", ".join(label), "refused-any", names + chosen, edits))
    return out


def run_one(m, template, work, apps, index):
    case = os.path.join(work, f"m{index:04d}")
    if os.path.exists(case):
        shutil.rmtree(case)
    shutil.copytree(template, case, ignore=shutil.ignore_patterns("postProcessing", "loopWork"))
    for rel, fn in m.edits:
        path = os.path.join(case, rel)
        with open(path) as f:
            text = f.read()
        new = fn(text)
        if new is not None:
            with open(path, "w") as f:
                f.write(new)
    if m.case_fn:
        m.case_fn(case)
    argv = []
    target = case
    if m.argv:
        argv = [a for a in m.argv]
        if argv[0].startswith("@CASE@"):
            target = argv[0].replace("@CASE@", case)
            argv = argv[1:]
    cmd = [PYTHON, DRIVER, target, "--apps", apps] + argv
    t0 = time.time()
    try:
        p = subprocess.run(cmd, cwd=work, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                           timeout=TIMEOUT, errors="replace")
        status, output = p.returncode, p.stdout
    except subprocess.TimeoutExpired as e:
        return case, f"hang: no end within {TIMEOUT} s", (e.output or "")
    seconds = time.time() - t0
    problems = []
    if "Traceback" in output:
        problems.append("traceback")
    if os.path.isdir(os.path.join(case, "loopWork")):
        problems.append("loopWork/ made")
    if os.path.isfile(os.path.join(case, "postProcessing", "loop", "progress.json")):
        problems.append("a record made")
    apps_error = f"no {apps}/shellStep: run ./Allwmake first" in output
    if m.expect == "accepted":
        if not (status == 2 and apps_error):
            problems.append(f"a valid input was not accepted (exit {status})")
    else:
        if status != 2:
            problems.append(f"exit {status}, not 2")
        if apps_error:
            problems.append("accepted (reached the shellStep check)")
        need = m.names if m.expect == "refused" else m.names[:1]
        missing = [x for x in need if x not in output]
        if m.expect == "refused-any" and not any(k in output for k in m.names[1:]):
            missing.append("any of " + ", ".join(m.names[1:]))
        if missing:
            problems.append("the message does not name " + ", ".join(missing))
        if len(output.strip().splitlines()) > 20:
            problems.append("more than 20 lines of output")
    return case, "; ".join(problems), output if problems else f"{seconds:.2f} s"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--case", default=os.path.join(HERE, "..", "tests", "foamCoupling", "loopCase"))
    ap.add_argument("--work", help="folder for the mutated copies (default: a temporary one)")
    ap.add_argument("--seed", type=int, default=20261216)
    ap.add_argument("--random", type=int, default=300, help="random combinations (default 300)")
    ap.add_argument("--quick", action="store_true", help="the fixed subset of the ctest")
    a = ap.parse_args()
    template = os.path.abspath(a.case)
    work = os.path.abspath(a.work) if a.work else tempfile.mkdtemp(prefix="snapfoam-fuzz-")
    if os.path.isdir(work):
        shutil.rmtree(work)
    os.makedirs(work)
    apps = os.path.join(work, "noApps")
    os.makedirs(apps)
    keys = list(BAD)
    mutations = catalogue(keys)
    if a.quick:
        # a fixed fifth of the catalogue (every kind of mutation is in it) and 10 combinations
        mutations = mutations[::5] + combos(keys, 10, a.seed)
    else:
        mutations += combos(keys, a.random, a.seed)
    t0 = time.time()
    failures = 0
    kinds = {}
    for i, m in enumerate(mutations):
        case, problem, detail = run_one(m, template, work, apps, i)
        kinds.setdefault(m.expect, [0, 0])[0] += 1
        if problem:
            failures += 1
            kinds[m.expect][1] += 1
            print(f"FAIL [{i}] {m.name}: {problem}\n  case {case}\n  " + "\n  ".join(detail.splitlines()[-12:]),
                  flush=True)
        else:
            shutil.rmtree(case, ignore_errors=True)
        if (i + 1) % 50 == 0:
            print(f"fuzzInputs: {i + 1}/{len(mutations)} mutations, {failures} misbehaved, "
                  f"{time.time() - t0:.0f} s", flush=True)
    summary = ", ".join(f"{k}: {n} ({f} misbehaved)" for k, (n, f) in sorted(kinds.items()))
    print(f"fuzzInputs: {len(mutations)} mutations (seed {a.seed}) in {time.time() - t0:.1f} s: {summary}")
    if failures:
        print(f"fuzzInputs: {failures} mutations misbehaved (cases kept in {work})")
        return 1
    shutil.rmtree(work, ignore_errors=True)
    print("fuzzInputs: every mutation ended in a named error (or, for the valid controls, was accepted)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
