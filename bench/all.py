#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Every benchmark study of docs/benchmarks.md, one after the other, from one
command (issue 11).

    bench/all.py [--quick] [--only a,b] [--out bench/results] [--apps build/apps] [--np N] [--snapshot]

Each study writes under OUT/<study>/ (git-ignored) and keeps what it has
finished: a second run resumes (the studies skip finished solves). The
output of each is in OUT/<study>.log; OUT/all.json lists every study with its
command, exit status and wall time, and the end prints that table. --quick
runs each study at its smallest useful size (one velocity, one or two
variants, a short loop, the coarse mesh level only) to check that the whole
chain works on a machine (its measured time is in docs/benchmarks.md; the
full set is several hours, and the fine and xfine mesh levels of meshStudy
longer). A study that fails does
not stop the others; the exit status is 1 when any failed. --snapshot
first copies the built tools, benchmarks and the function object's library
into OUT/bin and runs every study on that copy: a rebuild during the run
(another user of the build tree) then cannot swap or truncate a binary under a
running study (a relinked libsnapfoamFoamCoupling.so read half-written fails
every tool that loads it with "file too short").

Studies (the quick variant in brackets):
  shellCore        bench/run.sh: energy, gradient, Hessian, thresholds; C++ against numpy [same]
  couplingSchemes  fixed point against moving mesh per velocity [one pair 25:27.5]
  stoppingRule     forces against iterations, rules replayed [25 m/s, 300 iterations]
  warmStart        uniform, mapped, moved starts [20:25, uniform and moved]
  surfaceDensity   triangulation of the surface [40x15,80x30 at 25 m/s]
  flowHardCases    1 and 50 m/s, flat shell, np 1/2 [U1,flat]
  meshStudy        consistent state on the mesh levels [coarse:25; a medium solve alone is 10 min or more]
  velocitySchedule snap bracket against the loop's cost, uniform and adaptive [uniform-1]
  couplingTolerance reproducibility of a consistent state against the coupling tolerance (an input of
                   the error budget) [tolerance 0.05 at 25 m/s]
  turbulenceModel  kOmegaSST against kEpsilon on the same fixed shapes [25 m/s, 300 iterations]
  wallTreatment    y+ on the shell per mesh level and velocity, the wall functions' window [coarse at 25 m/s]
  wholeLoop        the whole loop with fixedPoint and movingMesh, side by side [0 -> 5 -> 0 m/s]
  parallelModel    speed-up, memory per rank and the fine loop on n ranks, a model from the stored
                   measurements (docs/benchmarks/parallelTiming.json, meshStudy.json) [same; no solve]
"""
import argparse
import json
import os
import shlex
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, ".."))
CASE = os.path.join(ROOT, "cases", "aileron")
PY = sys.executable


def studies(a):
    out = a.out
    common = ["--apps", a.apps]
    np = ["--np", str(a.np)] if a.np else []

    def s(name):
        return os.path.join(out, name)
    full = {
        "shellCore": ["bash", os.path.join(HERE, "run.sh"), a.build, s("shellCore")],
        "couplingSchemes": [PY, os.path.join(HERE, "couplingSchemes.py"), CASE, "--out", s("couplingSchemes")]
        + common + np,
        "stoppingRule": [PY, os.path.join(HERE, "stoppingRule.py"), CASE, "--out", s("stoppingRule")] + common + np,
        "warmStart": [PY, os.path.join(HERE, "warmStart.py"), CASE, "--out", s("warmStart")] + common + np,
        "surfaceDensity": [PY, os.path.join(HERE, "surfaceDensity.py"), CASE, "--out", s("surfaceDensity")]
        + common + np,
        # no --np: each of its cases has its own (np1, np2)
        "flowHardCases": [PY, os.path.join(HERE, "flowHardCases.py"), CASE, "--out", s("flowHardCases")] + common,
        "meshStudy": [PY, os.path.join(HERE, "meshStudy.py"), CASE, "--out", s("meshStudy"), "--apps", a.apps,
                      "--np", str(a.np or 2)],
        "velocitySchedule": [PY, os.path.join(HERE, "velocitySchedule.py"), "--out", s("velocitySchedule"),
                             "--apps", a.apps],
        "couplingTolerance": [PY, os.path.join(HERE, "couplingTolerance.py"), CASE, "--out", s("couplingTolerance"),
                              "--apps", a.apps] + np,
        "turbulenceModel": [PY, os.path.join(HERE, "turbulenceModel.py"), CASE, "--out", s("turbulenceModel"),
                            "--apps", a.apps] + np,
        "wallTreatment": [PY, os.path.join(HERE, "wallTreatment.py"), CASE, "--out", s("wallTreatment"),
                          "--apps", a.apps] + np,
        "wholeLoop": [PY, os.path.join(HERE, "wholeLoop.py"), CASE, "--out", s("wholeLoop"), "--apps", a.apps] + np,
        "parallelModel": [PY, os.path.join(HERE, "parallelModel.py"), "--out", s("parallelModel")],
    }
    quick = {
        "couplingSchemes": ["--pairs", "25:27.5"],
        "stoppingRule": ["--velocities", "25", "--iterations", "300"],
        "warmStart": ["--pairs", "20:25", "--starts", "uniform,moved"],
        "surfaceDensity": ["--grids", "40x15,80x30"],
        "flowHardCases": ["--cases", "U1,flat"],
        "meshStudy": ["--runs", "coarse:25"],
        "velocitySchedule": ["--variants", "uniform-1"],
        "couplingTolerance": ["--tolerances", "0.05", "--velocities", "25"],
        "turbulenceModel": ["--velocities", "25", "--iterations", "300"],
        "wallTreatment": ["--levels", "coarse", "--velocities", "25"],
        "wholeLoop": ["--umax", "5"],
    }
    if a.quick:
        for k, extra in quick.items():
            full[k] = full[k] + extra
    return full


def snapshot(build, dest):
    """A copy of BUILD's tools in the layout the studies expect (apps/,
    src/foamCoupling/ with the library, bench/ with the benchmark programs)."""
    import shutil
    if os.path.isdir(dest):
        shutil.rmtree(dest)
    shutil.copytree(os.path.join(build, "apps"), os.path.join(dest, "apps"),
                    ignore=shutil.ignore_patterns("CMakeFiles", "*.dir", "*.cmake"))
    lib = os.path.join(dest, "src", "foamCoupling")
    os.makedirs(lib)
    shutil.copy2(os.path.join(build, "src", "foamCoupling", "libsnapfoamFoamCoupling.so"), lib)
    os.makedirs(os.path.join(dest, "bench"))
    for prog in ("benchShellModel", "benchGeneralisedForces"):
        shutil.copy2(os.path.join(build, "bench", prog), os.path.join(dest, "bench", prog))
    print(f"bench/all.py: the tools copied from {build} into {dest}", flush=True)
    return dest


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="each study at its smallest useful size")
    ap.add_argument("--only", help="comma-separated study names (default: all)")
    ap.add_argument("--out", default=os.path.join(ROOT, "bench", "results"))
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--apps", help="default: BUILD/apps")
    ap.add_argument("--np", type=int, help="processes per flow solve (default: each study's own)")
    ap.add_argument("--snapshot", action="store_true", help="run on a copy of the built tools in OUT/bin")
    a = ap.parse_args()
    a.out = os.path.abspath(a.out + ("/quick" if a.quick else ""))
    a.build = os.path.abspath(a.build)
    if a.snapshot:
        if a.apps:
            print("bench/all.py: --snapshot copies BUILD/apps; give --build, not --apps", file=sys.stderr)
            return 2
        a.build = snapshot(a.build, os.path.join(a.out, "bin"))
    a.apps = os.path.abspath(a.apps or os.path.join(a.build, "apps"))
    table = studies(a)
    names = a.only.split(",") if a.only else list(table)
    unknown = [n for n in names if n not in table]
    if unknown:
        print(f"bench/all.py: unknown studies {', '.join(unknown)} (known: {', '.join(table)})", file=sys.stderr)
        return 2
    if not os.access(os.path.join(a.apps, "shellStep"), os.X_OK):
        print(f"bench/all.py: no {a.apps}/shellStep: run ./Allwmake first", file=sys.stderr)
        return 2
    os.makedirs(a.out, exist_ok=True)
    env = dict(os.environ, LD_LIBRARY_PATH=os.path.join(a.build, "src", "foamCoupling") + ":"
               + os.environ.get("LD_LIBRARY_PATH", ""))
    done = []
    t_all = time.time()
    for i, name in enumerate(names):
        cmd = table[name]
        log = os.path.join(a.out, f"{name}.log")
        print(time.strftime("%H:%M:%S ") + f"[{i + 1}/{len(names)}] {name}: {' '.join(shlex.quote(c) for c in cmd)}"
              f"  (log {log})", flush=True)
        t0 = time.time()
        with open(log, "w") as f:
            code = subprocess.run(cmd, stdout=f, stderr=subprocess.STDOUT, env=env, cwd=ROOT).returncode
        wall = time.time() - t0
        done.append({"study": name, "command": cmd, "exit": code, "wall_s": round(wall, 1), "log": log})
        left = len(names) - i - 1
        print(time.strftime("%H:%M:%S ") + f"  {name}: exit {code}, {wall / 60:.1f} min; {left} studies left",
              flush=True)
        with open(os.path.join(a.out, "all.json"), "w") as f:
            json.dump({"quick": a.quick, "studies": done}, f, indent=1)
    print(f"\nbench/all.py: {len(done)} studies in {(time.time() - t_all) / 60:.1f} min ({'quick' if a.quick else 'full'})")
    for d in done:
        print(f"  {d['study']:18s} exit {d['exit']}  {d['wall_s'] / 60:6.1f} min  {d['log']}")
    return 1 if any(d["exit"] != 0 for d in done) else 0


if __name__ == "__main__":
    sys.exit(main())
