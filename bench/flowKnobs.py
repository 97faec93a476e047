# SPDX-License-Identifier: GPL-3.0-or-later
"""Shared pieces of the flow-knob studies (issue 11): bench/stoppingRule.py,
bench/warmStart.py, bench/surfaceDensity.py, bench/flowHardCases.py.

- StudySolver: foamrun.FlowSolver (the loop's single-solve path: template
  copied, shellSurface, blockMesh, snappyHexMesh, checkMesh, mapFields,
  simpleFoam serial or decomposed, shellForces' result.json read back) with
  per-study edits of the solve folder's copies of system/controlDict
  (endTime, shellForces entries) and constant/shellProperties (surface nx,
  ny), and no refusal of a solve that did not settle (recorded as such).
- history(): the per-iteration record of one solve: shellForces'
  postProcessing/shellForces/0/shellForces.dat (drag, lift, F_q per
  iteration) joined with the solver log (initial residuals, ExecutionTime,
  ClockTime per iteration).
- window_stop(): shellForces' own stopping rule (snapfoam::shell::
  ForceSettling, as shellForces.C applies it: drag (max-min)/|mean| and the
  scaled diameter of the generalised forces relative to their scaled mean,
  with the coordinateScale of the solve's result.json) replayed on a history
  for any window, tolerance and minIterations. per_force_stop(): the rule
  before it (each force on its own), for the records made with it.
- states(): the consistent upward-branch shapes q(U) of the moving-mesh loop
  record docs/benchmarks/loops/loop-movingMesh.csv (read by meshStudy's
  record_states).

The case itself is never modified: every solve runs in a folder of its own."""
import glob
import json
import os
import re
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(HERE, "..", "scripts"))

from snapfoamloop import foamrun  # noqa: E402

RECORD = os.path.join(HERE, "..", "docs", "benchmarks", "loops", "loop-movingMesh.csv")
QUANTITIES = ("drag", "lift", "F_q1", "F_q3", "F_q4")


def states(record=RECORD):
    import meshStudy   # another study's helper: reused, not changed
    return meshStudy.record_states(record)


def log_print(msg):
    print(time.strftime("%H:%M:%S ") + msg, flush=True)


def save_json(path, data):
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        json.dump(data, f, indent=1)
    os.replace(tmp, path)


def load_json(path, default):
    if os.path.isfile(path):
        with open(path) as f:
            return json.load(f)
    return default


def study_parser(doc, np_option=True):
    """The arguments every flow-knob study takes: CASE, --out, --apps (and --np)."""
    import argparse
    ap = argparse.ArgumentParser(description=doc, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("case")
    ap.add_argument("--out", required=True)
    ap.add_argument("--apps", default=os.path.join(os.environ.get("SNAPFOAM_BUILD_DIR", "build"), "apps"))
    if np_option:
        ap.add_argument("--np", type=int, default=2)
    return ap


def open_study(a, name):
    """(case, out_dir, apps, path of OUT/NAME.json, its results so far) for parsed arguments a."""
    case, out_dir, apps = (os.path.abspath(p) for p in (a.case, a.out, a.apps))
    os.makedirs(out_dir, exist_ok=True)
    path = os.path.join(out_dir, name + ".json")
    return case, out_dir, apps, path, load_json(path, {"runs": []})


def _sub(text, pattern, repl, what, path):
    new, n = re.subn(pattern, repl, text, count=1, flags=re.M)
    if n != 1:
        raise RuntimeError(f"{path}: cannot set {what}")
    return new


class StudySolver(foamrun.FlowSolver):
    """FlowSolver with edits of the solve folder's controlDict/shellProperties.

    end_time: the iteration cap (controlDict endTime); shell_forces: {entry:
    value} of the shellForces function object (window, tolerance,
    minIterations, stopOnConvergence); surface: {entry: value} of
    shellProperties surface {} (nx, ny). require_converged False: a solve
    that ends at the cap without the window rule met is returned, with
    converged false in its data (a FlowSolver solve would retry it)."""

    def __init__(self, template, apps, np_, mesh_level="coarse", log=log_print, end_time=None,
                 shell_forces=None, surface=None, require_converged=True):
        super().__init__(template, apps, np_, mesh_level, log)
        self.end_time, self.shell_forces, self.surface = end_time, dict(shell_forces or {}), dict(surface or {})
        self.require_converged = require_converged

    def _prepare(self, case, q, U, safe):
        super()._prepare(case, q, U, safe)
        path = os.path.join(case, "system", "controlDict")
        with open(path) as f:
            text = f.read()
        if self.end_time is not None:
            text = _sub(text, r"^(endTime\s+)\d+;", rf"\g<1>{int(self.end_time)};", "endTime", path)
        m = re.search(r"^    shellForces\s*\n    \{\n(.*?)^    \}", text, re.M | re.S)
        if self.shell_forces and not m:
            raise RuntimeError(f"{path}: no shellForces block")
        if m:
            block = m.group(1)
            for key, v in self.shell_forces.items():
                line = f"        {key:<15} {v};   // set by bench/flowKnobs.py StudySolver\n"
                block, n = re.subn(rf"^\s*{key}\s[^;]*;[^\n]*\n", lambda _m: line, block, count=1, flags=re.M)
                if n == 0:
                    block += line
            text = text[:m.start(1)] + block + text[m.end(1):]
        with open(path, "w") as f:
            f.write(text)
        if self.surface:
            path = os.path.join(case, "constant", "shellProperties")
            with open(path) as f:
                text = f.read()
            m = re.search(r"^surface\s*\n\{\n(.*?)^\}", text, re.M | re.S)
            block = m.group(1)
            for key, v in self.surface.items():
                block = _sub(block, rf"^(\s*{key}\s+)[^;]*;", rf"\g<1>{v};", f"surface {key}", path)
            text = text[:m.start(1)] + block + text[m.end(1):]
            with open(path, "w") as f:
                f.write(text)

    def _solve(self, case):
        if self.require_converged:
            return super()._solve(case)
        self._run_solver(case, "simpleFoam", "simpleFoam")
        return self._read_result(case, "simpleFoam")


# -- the per-iteration record -----------------------------------------------------
def read_dat(path):
    """shellForces.dat: {column: [values]} (header line '# Iteration ...')."""
    cols, rows = None, []
    with open(path) as f:
        for line in f:
            if line.startswith("#"):
                words = line[1:].split()
                if words and words[0] == "Iteration":
                    cols = words
                continue
            if line.strip():
                rows.append([float(x) for x in line.split()])
    if cols is None:
        raise RuntimeError(f"{path}: no header")
    out = {c: [r[i] for r in rows] for i, c in enumerate(cols)}
    out["Iteration"] = [int(x) for x in out["Iteration"]]
    return out


RES_RE = re.compile(r"Solving for (\w+), Initial residual = ([\d.eE+-]+)")
TIME_RE = re.compile(r"^Time = (\d+)\s*$")
CLOCK_RE = re.compile(r"ExecutionTime = ([\d.eE+-]+) s\s+ClockTime = ([\d.eE+-]+) s")


def read_log(path):
    """Per iteration of a simpleFoam/shellSimpleFoam log: the first initial
    residual of each field (U: the largest of Ux, Uy, Uz, as residualControl
    takes it), ExecutionTime and ClockTime (s, cumulative)."""
    its = {}
    cur = None
    with open(path, errors="replace") as f:
        for line in f:
            m = TIME_RE.match(line)
            if m:
                cur = {"res": {}}
                its[int(m.group(1))] = cur
                continue
            if cur is None:
                continue
            m = RES_RE.search(line)
            if m:
                name, v = m.group(1), float(m.group(2))
                key = "U" if name in ("Ux", "Uy", "Uz") else name
                if key == "U":
                    cur["res"]["U"] = max(cur["res"].get("U", 0.0), v)
                elif key not in cur["res"]:
                    cur["res"][key] = v
                continue
            m = CLOCK_RE.search(line)
            if m:
                cur["cpu"], cur["clock"] = float(m.group(1)), float(m.group(2))
    return its


def history(case, solver_log="log.simpleFoam"):
    """The per-iteration record of a solve folder: iteration, drag, lift,
    F_q.., variation, converged (shellForces.dat), residuals p U k epsilon,
    cpu and clock (log)."""
    dats = sorted(glob.glob(os.path.join(case, "postProcessing", "shellForces", "*", "shellForces*.dat")))
    if not dats:
        raise RuntimeError(f"{case}: no shellForces.dat")
    d = read_dat(dats[-1])
    lg = read_log(os.path.join(case, solver_log))
    out = {"iteration": d["Iteration"], "drag": d["drag"], "lift": d["lift"],
           "variation": d["variation"], "converged": d["converged"],
           "unmapped": d.get("unmapped"), "outsidePlanform": d.get("outsidePlanform"),
           "farFromSurface": d.get("farFromSurface"), "faces": d.get("faces"),
           "maxDistance": d.get("maxDistance")}
    for c in d:
        if c.startswith("F_"):
            out[c] = d[c]
    for key in ("p", "U", "k", "epsilon"):
        out["res_" + key] = [lg.get(i, {}).get("res", {}).get(key) for i in out["iteration"]]
    out["cpu"] = [lg.get(i, {}).get("cpu") for i in out["iteration"]]
    out["clock"] = [lg.get(i, {}).get("clock") for i in out["iteration"]]
    result = os.path.join(case, "postProcessing", "shellForces", "result.json")
    if os.path.isfile(result):
        with open(result) as f:
            scale = json.load(f).get("coordinateScale")
        if scale:   # absent in solves before shellForces' scaled test
            out["coordinateScale"] = {"F_" + s["name"]: s["value"] for s in scale}
    return out


def forces_names(h):
    return [c for c in h if c.startswith("F_")]


def window_stop(h, window=30, tolerance=2e-3, min_iterations=40, start=0):
    """shellForces' rule replayed (ForceSettling): the first iteration (index
    into h) where, over the last `window` iterations, the drag's (max - min)
    / |mean| and max_ij |(F_i - F_j) o s| / |mean(F) o s| (s the solve's
    coordinateScale, from its result.json) are both below tolerance, with at
    least min_iterations executed. start: index of the first iteration of the
    window history (the function object's first execute). None when never
    met; a RuntimeError for a history without the scale (a solve before the
    scaled test: per_force_stop replays the rule it ran with)."""
    if "coordinateScale" not in h:
        raise RuntimeError("the history has no coordinateScale (result.json of a solve before shellForces' "
                           "scaled test): replay its rule with per_force_stop")
    names = forces_names(h)
    scale = [h["coordinateScale"][c] for c in names]
    n = len(h["iteration"])
    for i in range(start, n):
        executed = i - start + 1
        if executed < window or executed < min_iterations:
            continue
        lo = i - window + 1
        drag = h["drag"][lo:i + 1]
        mean = sum(drag) / window
        dvar = 0.0 if max(drag) == min(drag) else (abs(max(drag) - min(drag)) / abs(mean) if mean
                                                   else float("inf"))
        F = [[h[c][k] * s for c, s in zip(names, scale)] for k in range(lo, i + 1)]
        meanF = [sum(col) / window for col in zip(*F)]
        diameter = max(sum((a - b) ** 2 for a, b in zip(u, v)) ** 0.5 for u in F for v in F)
        size = sum(x * x for x in meanF) ** 0.5
        fvar = 0.0 if diameter == 0 else (diameter / size if size else float("inf"))
        if dvar < tolerance and fvar < tolerance:
            return i
    return None


def per_force_stop(h, window=30, tolerance=2e-3, min_iterations=40, start=0):
    """shellForces' rule before the scaled test, replayed: the first iteration (index into h) where
    the range over the last `window` iterations of drag and each F_j,
    relative to |mean| (F_j: max(|mean|, 1e-3 max_k |mean F_k|)), is below
    tolerance, with at least min_iterations executed. start: index of the
    first iteration of the window history (the function object's first
    execute). None when never met."""
    names = ["drag"] + forces_names(h)
    n = len(h["iteration"])
    for i in range(start, n):
        executed = i - start + 1
        if executed < window or executed < min_iterations:
            continue
        lo = i - window + 1
        means = {c: sum(h[c][lo:i + 1]) / window for c in names}
        largest = max(abs(means[c]) for c in names[1:]) if len(names) > 1 else 0.0
        var = 0.0
        for c in names:
            seg = h[c][lo:i + 1]
            rng = max(seg) - min(seg)
            if rng == 0:
                continue
            scale = abs(means[c]) if c == "drag" else max(abs(means[c]), 1e-3 * largest)
            var = max(var, rng / scale if scale else float("inf"))
        if var < tolerance:
            return i
    return None


def residual_stop(h, limits, min_iterations=1):
    """The first index where every field's initial residual is below its
    limit (residualControl of fvSolution SIMPLE {}), None when never."""
    for i in range(len(h["iteration"])):
        if i + 1 < min_iterations:
            continue
        ok = True
        for key, lim in limits.items():
            v = h["res_" + key][i]
            if v is None or v >= lim:
                ok = False
                break
        if ok:
            return i
    return None


def values_at(h, i):
    return {c: h[c][i] for c in ["drag", "lift"] + forces_names(h)}


def clock_at(h, i):
    """Solver clock time (s) up to index i (ClockTime is whole seconds; the
    ExecutionTime CPU of rank 0 as a finer second number)."""
    return h["clock"][i], h["cpu"][i]


def stage_seconds(case):
    """snappyHexMesh meshing time and the solver's last ClockTime from a solve folder's logs."""
    out = {}
    try:
        with open(os.path.join(case, "log.snappyHexMesh"), errors="replace") as f:
            m = re.findall(r"Finished meshing in = ([\d.eE+-]+) s", f.read())
        out["snappyHexMesh_s"] = float(m[-1]) if m else None
    except OSError:
        out["snappyHexMesh_s"] = None
    return out


def prune_fields(case):
    """Meshes and fields of a finished solve folder go; logs, postProcessing stay."""
    import shutil
    shutil.rmtree(os.path.join(case, "constant", "polyMesh"), ignore_errors=True)
    for sub in os.listdir(case):
        full = os.path.join(case, sub)
        if os.path.isdir(full) and (re.fullmatch(r"[\d.eE+-]+", sub) and sub != "0" or sub.startswith("processor")):
            shutil.rmtree(full, ignore_errors=True)
