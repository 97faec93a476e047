#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""y+ on the shell: is the case's near-wall treatment (kEpsilon with wall
functions on the zero-thickness baffle) used where it is valid? (issue 11:
near-wall treatment and turbulence model)

Usage: bench/wallTreatment.py [CASE] --out DIR [--apps DIR] [--np 2]
           [--levels coarse,medium] [--velocities 15,25,35]
           [--variant kEpsilon|kOmegaSST|layers] [--analyse]

Per (mesh level, U): the consistent upward-branch shape q(U) of the
moving-mesh loop record (docs/benchmarks/loops/loop-movingMesh.csv, read by
bench/flowKnobs.py states()), fixed; one plain steady solve through the
loop's FlowSolver path (fresh mesh of that level, uniform start, np 2, the
case's stopping rule: shellForces' window 30, tolerance 2e-3, cap 400),
a solve that ends at the cap is kept and marked not converged (it is never
reported as a converged number). Then, serially on the reconstructed latest
time:

    simpleFoam -postProcess -funcs '(yPlus wallShearStress)' -latestTime
    foamFormatConvert -constant -latestTime      (writeFormat ascii: the mesh
                                                  and fields read back here)

and per shell face (patches shell and shell_slave: the two sides of the
baffle): its area, y+ as the yPlus function object gives it for a
nutkWallFunction patch, which is the wall function's own y* = C_mu^1/4
sqrt(k_P) y_P / nu (the quantity that decides log law or laminar in
nutkWallFunction), and the friction y+ = u_tau y_P / nu with u_tau =
sqrt(|wallShearStress|) (y_P from y*: kqRWallFunction is zeroGradient, so
the patch k is the wall cell's k). Kept per solve in
DIR/work/<variant>/<level>-U<U>/shellFaces.csv (the fields and the mesh are
deleted); a finished solve is not run again.

Analysis (DIR/wallTreatment.{json,csv,png}; --analyse: from the stored
shellFaces.csv only): per solve and per face set (shell, shell_slave, both):
y+ min, area-weighted mean, max; the area fractions with y+ < 11 (viscous
sublayer and buffer layer: the log law does not hold), 11-30 (buffer
layer), 30-300 (the log-law window, where wall functions are valid),
> 300 (first cell beyond the log layer's usual extent); and the fraction
below nutkWallFunction's switch yPlusLam = 11.53 (kappa 0.41, E 9.8): there
the wall function sets nut_w = 0 (a laminar wall); the same for the
friction y+. The solve's cost: iterations, the solver's CPU (rank 0's
ExecutionTime) and the CPU of every process of the solve (meshing
included: the children's rusage). The yPlus function object's own
min/max per patch (postProcessing/yPlus/<time>/yPlus.dat) is checked against
the values read back here. Drag, lift and F_q of each solve (shellForces'
result.json, pressure forces); for a variant, their change against the
kEpsilon solve of the same level and U.

--variant kOmegaSST: bench/turbulenceModel.py's variant of CASE (its
make_variant), the same near wall (omegaWallFunction, nutkWallFunction).
--variant layers: CASE with prism layers on both sides of the baffle
(make_layers_variant: snappyHexMeshDict addLayers true, 3 layers of
expansion ratio 1.2, final layer 0.4 of the surface cell; the case itself
has addLayers false); the same wall functions."""
import csv
import json
import math
import os
import re
import resource
import shutil
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import flowKnobs as fk  # noqa: E402
import stoppingRule  # noqa: E402
import turbulenceModel  # noqa: E402

PATCHES = ("shell", "shell_slave")
BANDS = ((0.0, 11.0, "below11"), (11.0, 30.0, "11to30"), (30.0, 300.0, "30to300"), (300.0, math.inf, "above300"))
CMU = turbulenceModel.CMU
KAPPA, E_WALL = 0.41, 9.8      # nutkWallFunction's defaults (v1912)
NU = 1.5e-5                    # constant/transportProperties (read from the case where it is there)


def y_plus_lam(kappa=KAPPA, E=E_WALL):
    """nutWallFunction::yPlusLam of v1912: the fixed point of y = log(E y)/kappa."""
    y = 11.0
    for _ in range(10):
        y = math.log(max(E * y, 1.0)) / kappa
    return y


YPLUS_LAM = y_plus_lam()


# -- reading OpenFOAM ascii files -------------------------------------------------
class FoamReadError(RuntimeError):
    pass


def _body(path):
    """The text of an ascii OpenFOAM file after its FoamFile header, comments
    removed; FoamReadError for a binary one (this reader takes ascii only)."""
    with open(path, errors="replace") as f:
        text = f.read()
    m = re.search(r"FoamFile\s*\{(.*?)\}", text, re.S)
    if m and re.search(r"format\s+binary\s*;", m.group(1)):
        raise FoamReadError(f"{path}: binary format (run foamFormatConvert with writeFormat ascii first)")
    text = text[m.end():] if m else text
    text = re.sub(r"//[^\n]*", "", text)
    return re.sub(r"/\*.*?\*/", "", text, flags=re.S)


def _numbers(text):
    return [float(x) for x in re.findall(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?", text)]


def _list_after(text, start):
    """(count, inner text) of the OpenFOAM list 'N ( ... )' or 'N{v}' at or after index start."""
    m = re.compile(r"(\d+)\s*([({])").search(text, start)
    if not m:
        raise FoamReadError("no list")
    n, opening = int(m.group(1)), m.group(2)
    close = ")" if opening == "(" else "}"
    depth, i = 0, m.end(2) - 1
    while i < len(text):
        c = text[i]
        if c == opening:
            depth += 1
        elif c == close:
            depth -= 1
            if depth == 0:
                return n, text[m.end(2):i], opening
        i += 1
    raise FoamReadError("unterminated list")


def read_boundary(mesh_dir):
    """{patch: (startFace, nFaces)} of constant/polyMesh/boundary."""
    text = _body(os.path.join(mesh_dir, "boundary"))
    out = {}
    for m in re.finditer(r"(\w+)\s*\{([^{}]*)\}", text):
        s, n = re.search(r"startFace\s+(\d+)", m.group(2)), re.search(r"nFaces\s+(\d+)", m.group(2))
        if s and n:
            out[m.group(1)] = (int(s.group(1)), int(n.group(1)))
    return out


def read_points(mesh_dir):
    text = _body(os.path.join(mesh_dir, "points"))
    n, inner, _ = _list_after(text, 0)
    v = _numbers(inner)
    if len(v) != 3 * n:
        raise FoamReadError(f"{mesh_dir}/points: {len(v)} numbers for {n} points")
    return [tuple(v[3 * i:3 * i + 3]) for i in range(n)]


def read_faces(mesh_dir, wanted):
    """{face index: [point labels]} for the faces in `wanted` (a set), from a
    faceList ('4(a b c d)' per face) or a faceCompactList (offsets, labels)."""
    path = os.path.join(mesh_dir, "faces")
    text = _body(path)
    n, inner, opening = _list_after(text, 0)
    hi = max(wanted) if wanted else -1
    out = {}
    if re.search(r"\d+\s*\(", inner):   # faceList: each face its own sub-list
        for i, m in enumerate(re.finditer(r"(\d+)\s*\(([^()]*)\)", inner)):
            if i > hi:
                break
            if i in wanted:
                out[i] = [int(x) for x in m.group(2).split()]
    else:                               # faceCompactList: offsets then labels
        offsets = [int(x) for x in inner.split()] if opening == "(" else None
        if offsets is None or len(offsets) != n:
            raise FoamReadError(f"{path}: cannot read the offsets")
        end = text.find(inner) + len(inner) + 1
        _, labels_text, _ = _list_after(text, end)
        labels = [int(x) for x in labels_text.split()]
        for i in wanted:
            out[i] = labels[offsets[i]:offsets[i + 1]]
    missing = wanted - set(out)
    if missing:
        raise FoamReadError(f"{path}: {len(missing)} patch faces not found")
    return out


def face_geometry(points, labels):
    """(area, centre) of a polygon: |sum 0.5 p_i x p_i+1| is the magnitude of
    OpenFOAM's face area vector (the sum of its triangles' about any point);
    the centre is the point average (for the face table only)."""
    ax = ay = az = 0.0
    ps = [points[i] for i in labels]
    for a, b in zip(ps, ps[1:] + ps[:1]):
        ax += a[1] * b[2] - a[2] * b[1]
        ay += a[2] * b[0] - a[0] * b[2]
        az += a[0] * b[1] - a[1] * b[0]
    area = 0.5 * math.sqrt(ax * ax + ay * ay + az * az)
    c = tuple(sum(p[k] for p in ps) / len(ps) for k in range(3))
    return area, c


def read_patch_field(path, patch, n_faces, components=1):
    """The boundary values of `patch` in a volField file: a list of n_faces
    scalars (components 1) or tuples; 'value uniform X' repeated."""
    text = _body(path)
    bf = text.find("boundaryField")
    if bf < 0:
        raise FoamReadError(f"{path}: no boundaryField")
    m = re.compile(rf"(?<![\w\"]){re.escape(patch)}\s*\{{").search(text, bf)
    if not m:
        raise FoamReadError(f"{path}: no patch {patch}")
    v = re.compile(r"\bvalue\s+(uniform|nonuniform)\s*").search(text, m.end())
    if not v:
        raise FoamReadError(f"{path}: patch {patch} has no value")
    if v.group(1) == "uniform":
        w = re.match(r"\(([^)]*)\)|([^;\s]+)", text[v.end():])
        vals = _numbers(w.group(1) or w.group(2))
        if len(vals) != components:
            raise FoamReadError(f"{path}: patch {patch}: uniform value of {len(vals)} components")
        one = vals[0] if components == 1 else tuple(vals)
        return [one] * n_faces
    n, inner, opening = _list_after(text, v.end())
    vals = _numbers(inner)
    if opening == "{":                   # 'N{value}': every face the same
        vals = vals * n
    if n != n_faces or len(vals) != n * components:
        raise FoamReadError(f"{path}: patch {patch}: {n} values ({len(vals)} numbers) for {n_faces} faces")
    if components == 1:
        return vals
    return [tuple(vals[components * i:components * i + components]) for i in range(n)]


def read_nu(case):
    try:
        m = re.search(r"\bnu\s+(?:\[[^\]]*\]\s*)?([-+0-9.eE]+)\s*;",
                      _body(os.path.join(case, "constant", "transportProperties")))
        return float(m.group(1)) if m else NU
    except OSError:
        return NU


def shell_faces(case, time_dir, patches=PATCHES):
    """Rows per shell face: patch, face, area (m^2), centre x y z, yPlus (the
    wall function's y*), k (patch = wall cell), tauW (|wallShearStress|,
    m^2/s^2), yP (wall distance of the cell centre, m), yPlusTau."""
    mesh_dir = os.path.join(case, "constant", "polyMesh")
    boundary = read_boundary(mesh_dir)
    nu = read_nu(case)
    points = read_points(mesh_dir)
    wanted = set()
    for p in patches:
        if p not in boundary:
            raise FoamReadError(f"{mesh_dir}/boundary: no patch {p} (have {', '.join(boundary)})")
        s, n = boundary[p]
        wanted.update(range(s, s + n))
    faces = read_faces(mesh_dir, wanted)
    rows = []
    for p in patches:
        s, n = boundary[p]
        yp = read_patch_field(os.path.join(time_dir, "yPlus"), p, n)
        k = read_patch_field(os.path.join(time_dir, "k"), p, n)
        tau = read_patch_field(os.path.join(time_dir, "wallShearStress"), p, n, components=3)
        for i in range(n):
            area, c = face_geometry(points, faces[s + i])
            t = math.sqrt(sum(x * x for x in tau[i]))
            kk = max(k[i], 1e-30)
            y = yp[i] * nu / (CMU ** 0.25 * math.sqrt(kk))
            rows.append({"patch": p, "face": i, "area": area, "x": c[0], "y": c[1], "z": c[2],
                         "yPlus": yp[i], "k": k[i], "tauW": t, "yP": y, "yPlusTau": y * math.sqrt(t) / nu})
    return rows


FACE_FIELDS = ("patch", "face", "area", "x", "y", "z", "yPlus", "k", "tauW", "yP", "yPlusTau")


def write_faces(path, rows):
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=FACE_FIELDS)
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.8g}" if isinstance(v, float) else v) for k, v in r.items()})


def read_faces_csv(path):
    with open(path) as f:
        return [{k: (v if k == "patch" else (int(v) if k == "face" else float(v))) for k, v in r.items()}
                for r in csv.DictReader(f)]


def statistics(rows, key="yPlus"):
    """min, area-weighted mean, max of rows[key]; the area fraction in each of
    BANDS and below yPlusLam; faces, area. None for no rows."""
    if not rows:
        return None
    area = sum(r["area"] for r in rows)
    vals = [r[key] for r in rows]
    out = {"faces": len(rows), "area_m2": area, "min": min(vals), "max": max(vals),
           "mean": sum(r["area"] * r[key] for r in rows) / area}
    for lo, hi, name in BANDS:
        out["frac_" + name] = sum(r["area"] for r in rows if lo <= r[key] < hi) / area
    out["frac_belowYPlusLam"] = sum(r["area"] for r in rows if r[key] < YPLUS_LAM) / area
    out["frac_logLawWindow"] = out["frac_30to300"]
    return out


def histogram(rows, key="yPlus", lo=-1.0, hi=4.0, step=0.1):
    """Area fraction per bin of log10(y+) (bins from lo to hi; values outside go to the end bins)."""
    n = int(round((hi - lo) / step))
    area = sum(r["area"] for r in rows) or 1.0
    h = [0.0] * n
    for r in rows:
        v = math.log10(max(r[key], 1e-30))
        h[min(n - 1, max(0, int((v - lo) / step)))] += r["area"] / area
    return {"log10_lo": lo, "step": step, "areaFraction": h}


def check_against_function_object(case, rows):
    """The yPlus function object's min/max per patch (its yPlus.dat) against
    the values read back here: a list of mismatches (empty: they agree)."""
    dats = sorted(glob_dat(case))
    if not dats:
        return ["no postProcessing/yPlus/*/yPlus.dat"]
    bad = []
    with open(dats[-1]) as f:
        for line in f:
            w = line.split()
            if line.startswith("#") or len(w) < 4 or w[1] not in PATCHES:
                continue
            mine = [r["yPlus"] for r in rows if r["patch"] == w[1]]
            for label, theirs, ours in (("min", float(w[2]), min(mine)), ("max", float(w[3]), max(mine))):
                if abs(theirs - ours) > 1e-4 * max(abs(theirs), 1e-12):
                    bad.append(f"{w[1]} {label}: yPlus.dat {theirs} against {ours}")
    return bad


def glob_dat(case):
    import glob
    return glob.glob(os.path.join(case, "postProcessing", "yPlus", "*", "yPlus*.dat"))


# -- the solves --------------------------------------------------------------------
LAYERS = {"nSurfaceLayers": 3, "expansionRatio": 1.2, "finalLayerThickness": 0.4}


def make_layers_variant(case, dest):
    """A copy of `case` in `dest` (replaced) whose snappyHexMeshDict adds
    LAYERS prism layers on both sides of the baffle ("shell.*"; sizes
    relative to the surface cells, as the case's addLayersControls has
    relativeSizes true); turbulenceModel.VariantError naming the file when an
    expected entry is missing."""
    if os.path.isdir(dest):
        shutil.rmtree(dest)
    os.makedirs(dest)
    for d in ("system", "constant", "0.orig"):
        shutil.copytree(os.path.join(case, d), os.path.join(dest, d))
    path = os.path.join(dest, "system", "snappyHexMeshDict")
    edit = turbulenceModel._edit
    edit(path, r"^addLayers\s+false\s*;", "addLayers       true;   // bench/wallTreatment.py layers variant",
         "addLayers false", flags=re.M)
    edit(path, r"^(\s*)layers\s*\{\s*\}", r'\g<1>layers { "shell.*" { nSurfaceLayers '
         + f'{LAYERS["nSurfaceLayers"]}' + "; } }", "empty layers {} entry", flags=re.M)
    for key in ("expansionRatio", "finalLayerThickness"):
        edit(path, rf"^(\s*{key}\s+)[^;]*;", rf"\g<1>{LAYERS[key]};", f"{key} entry", flags=re.M)
    return dest


class YPlusSolver(fk.StudySolver):
    """StudySolver (the case's rule, no retry of an unsettled solve) followed
    by the y+ post-processing on the reconstructed latest time."""

    def post_process(self, case):
        times = [d for d in os.listdir(case) if re.fullmatch(r"\d+", d) and d != "0"]
        if not times:
            raise fk.foamrun.StageError("yPlus", case, "no solved time directory")
        latest = max(times, key=int)
        path = os.path.join(case, "system", "controlDict")
        with open(path) as f:
            text = f.read()
        with open(path, "w") as f:   # the solve is over: what is written now is read back here
            f.write(re.sub(r"^writeFormat\s+\w+;", "writeFormat     ascii;", text, count=1, flags=re.M))
        self._run(case, "yPlus", ["simpleFoam", "-postProcess", "-funcs", "(yPlus wallShearStress)",
                                  "-latestTime"])
        self._run(case, "foamFormatConvert", ["foamFormatConvert", "-constant", "-latestTime"])
        return os.path.join(case, latest)


def read_generalised_forces(folder):
    """F_q (kinematics order) of shellForces' result.json in a solve folder; None when it is gone."""
    try:
        with open(os.path.join(folder, "postProcessing", "shellForces", "result.json")) as f:
            return fk.foamrun.generalised_forces(json.load(f))
    except (OSError, ValueError):
        return None


def layer_report(folder):
    """What snappyHexMesh's layer addition reports in the folder's log (None
    when it added none): per patch faces, mean layers, overall thickness (m,
    % of the target); the last 'Extruding n out of m faces' and 'Added n out
    of m cells' lines."""
    try:
        with open(os.path.join(folder, "log.snappyHexMesh"), errors="replace") as f:
            text = f.read()
    except OSError:
        return None
    table = re.search(r"patch\s+faces\s+layers\s+overall thickness.*?\n-----[^\n]*\n(.*?)\n\s*\n", text, re.S)
    if not table:
        return None
    out = {"patches": {}}
    for line in table.group(1).splitlines():
        w = line.split()
        if len(w) == 5:
            out["patches"][w[0]] = {"faces": int(w[1]), "meanLayers": float(w[2]), "thickness_m": float(w[3]),
                                    "thicknessOfTarget_pct": float(w[4])}
    for key, pattern in (("extruded", r"Extruding \d+ out of \d+ faces \([\d.]+%\)"),
                         ("addedCells", r"Added \d+ out of \d+ cells \([\d.]+%\)")):
        m = re.findall(pattern, text)
        out[key] = m[-1] if m else None
    return out


def children_cpu():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def run_key(variant, level, U):
    return f"{variant}/{level}/{U:g}"


def run_one(case, out_dir, apps, np_, variant, level, U, q):
    folder = os.path.join(out_dir, "work", variant, f"{level}-U{U:g}")
    solver = YPlusSolver(case, apps, np_, level, require_converged=False)
    fk.log_print(f"{variant} {level} {U:g} m/s: q = {q}, np {np_} ({folder})")
    t0, c0 = time.time(), children_cpu()
    res = solver.solve(folder, q, U)
    t_solve, c_solve = time.time() - t0, children_cpu() - c0
    time_dir = solver.post_process(folder)
    rows = shell_faces(folder, time_dir)
    write_faces(os.path.join(folder, "shellFaces.csv"), rows)
    mismatch = check_against_function_object(folder, rows)
    log = fk.read_log(os.path.join(folder, "log.simpleFoam"))
    last = log[max(log)] if log else {}
    h = fk.history(folder)
    rule = stoppingRule.CASE_RULE
    window = fk.window_stop(h, rule["window"], rule["tolerance"], rule["minIterations"])
    run = {"variant": variant, "level": level, "U": U, "q": q, "np": np_, "cells": res.data.get("cells"),
           "converged": bool(res.converged), "iterations": res.data.get("iterations", len(h["iteration"])),
           "windowRuleMetAt": h["iteration"][window] if window is not None else None,
           "solverCPU_rank0_s": last.get("cpu"), "solverClock_s": last.get("clock"),
           "allProcessesCPU_s": round(c_solve, 1), "wall_s": round(t_solve, 1),
           "postProcessWall_s": round(time.time() - t0 - t_solve, 1),
           "drag": res.drag, "lift": res.lift, "F_q": res.forces, "functionObjectCheck": mismatch or "agrees",
           "load1": os.getloadavg()[0], "date": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
           **fk.stage_seconds(folder)}
    fk.prune_fields(folder)
    return run, rows


# -- analysis ----------------------------------------------------------------------
def analyse(results, out_dir):
    table, runs_out = [], []
    for run in sorted(results["runs"], key=lambda r: (r["variant"], LEVEL_ORDER.get(r["level"], 9), r["U"])):
        path = os.path.join(out_dir, "work", run["variant"], f"{run['level']}-U{run['U']:g}", "shellFaces.csv")
        rows = read_faces_csv(path)
        sets = {"both": rows, **{p: [r for r in rows if r["patch"] == p] for p in PATCHES}}
        entry = dict(run)
        entry["yPlus"] = {name: statistics(s) for name, s in sets.items()}
        entry["yPlusTau"] = {name: statistics(s, "yPlusTau") for name, s in sets.items()}
        height = statistics(rows, "yP")   # the wall distance of the cell centres: no bands
        entry["firstCellHeight_m"] = {k: height[k] for k in ("min", "mean", "max")}
        if "F_q" not in entry:   # the generalised forces, from the solve's own result (kept with the logs)
            entry["F_q"] = read_generalised_forces(os.path.dirname(path))
        layers = layer_report(os.path.dirname(path))
        if layers:
            entry["prismLayers"] = layers
        entry["histogram"] = {"yPlus": histogram(rows), "yPlusTau": histogram(rows, "yPlusTau")}
        runs_out.append(entry)
        for key in ("yPlus", "yPlusTau"):
            for name, s in entry[key].items():
                table.append({"variant": run["variant"], "level": run["level"], "U": run["U"],
                              "cells": run["cells"], "quantity": key, "faceSet": name,
                              "converged": run["converged"], "iterations": run["iterations"],
                              "solverCPU_rank0_s": run["solverCPU_rank0_s"],
                              "allProcessesCPU_s": run["allProcessesCPU_s"], "drag": run["drag"], "lift": run["lift"],
                              **{f"F_{n}": v for n, v in zip(("q1", "q3", "q4"), entry["F_q"] or [])},
                              **{k: v for k, v in s.items()}})
    return table, runs_out


LEVEL_ORDER = {"coarse": 0, "medium": 1, "fine": 2, "xfine": 3}
VARIANT_LINES = {"kEpsilon": "-", "kOmegaSST": "--", "layers": "-."}


def against_case(runs_out):
    """For each variant solve: drag and lift against the kEpsilon solve of the
    same level and U (relative change), or None where there is none."""
    base = {(r["level"], r["U"]): r for r in runs_out if r["variant"] == "kEpsilon"}
    for r in runs_out:
        b = base.get((r["level"], r["U"]))
        if r["variant"] == "kEpsilon" or b is None:
            continue
        r["againstKEpsilon"] = {q: r[q] / b[q] - 1 for q in ("drag", "lift")}
        if r.get("F_q") and b.get("F_q"):
            r["againstKEpsilon"]["F_q"] = [x / y - 1 for x, y in zip(r["F_q"], b["F_q"])]
        r["againstKEpsilon"]["bothConverged"] = bool(r["converged"] and b["converged"])


def write(out_dir, table, runs_out):
    fields = list(table[0])
    with open(os.path.join(out_dir, "wallTreatment.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields)
        w.writeheader()
        for r in table:
            w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})
    fk.save_json(os.path.join(out_dir, "wallTreatment.json"),
                 {"yPlusLam": YPLUS_LAM, "bands": [b[2] for b in BANDS], "runs": runs_out,
                  "method": __doc__.split("Usage")[0].strip() + "\n" + __doc__.split("Analysis")[1].strip()})
    plot(out_dir, runs_out)


def short_name(r):
    """The tick label of a solve: level, variant (not for kEpsilon), not converged."""
    name = r["level"] + ("" if r["variant"] == "kEpsilon" else "\n" + r["variant"])
    return name + ("" if r["converged"] else "\nNOT conv.")


def plot(out_dir, runs):
    """Top: the area distribution of the wall function's y+ per velocity, one
    line per level (line style: variant); middle and bottom: the area in
    each band of the wall function's y+ and of the friction y+."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    velocities = sorted({r["U"] for r in runs})
    fig, axs = plt.subplots(3, len(velocities), figsize=(5.6 * len(velocities), 13), squeeze=False)
    colours_level = {"coarse": "tab:blue", "medium": "tab:orange", "fine": "tab:green", "xfine": "tab:red"}
    for j, U in enumerate(velocities):
        rs = [r for r in runs if r["U"] == U]
        ax = axs[0, j]
        for r in rs:
            h = r["histogram"]["yPlus"]
            edges = [10 ** (h["log10_lo"] + i * h["step"]) for i in range(len(h["areaFraction"]) + 1)]
            lab = f"{r['level']} ({r['cells'] / 1e3:.0f}k)" + ("" if r["variant"] == "kEpsilon" else
                                                             f", {r['variant']}")
            ax.stairs([100 * x for x in h["areaFraction"]], edges, color=colours_level.get(r["level"], "k"),
                      ls=VARIANT_LINES.get(r["variant"], ":"), lw=1.6,
                      label=lab + ("" if r["converged"] else ", NOT converged"))
        for x in (11, 30, 300):
            ax.axvline(x, color="k", lw=0.9, ls=":")
        ax.set_xscale("log")
        ax.set_xlim(1, 3e3)
        ax.set_xlabel("y+ of the wall function, C_mu^1/4 sqrt(k) y / nu (both faces)")
        ax.set_ylabel("% of shell area per 0.1 decade")
        ax.set_title(f"U = {U:g} m/s")
        ax.legend(fontsize=8, loc="upper left")
        ax.grid(alpha=0.3, which="both")
        for row, key, what in ((1, "yPlus", "wall function's y+"), (2, "yPlusTau", "friction y+ (u_tau y / nu)")):
            ax = axs[row, j]
            bottom = [0.0] * len(rs)
            for (lo, hi, band), col, lab in zip(BANDS, ("tab:red", "tab:orange", "tab:green", "tab:purple"),
                                                ("< 11", "11-30", "30-300 (log law)", "> 300")):
                vals = [100 * r[key]["both"]["frac_" + band] for r in rs]
                ax.bar(range(len(rs)), vals, bottom=bottom, color=col, label=lab)
                bottom = [b + v for b, v in zip(bottom, vals)]
            ax.set_xticks(range(len(rs)))
            ax.set_xticklabels([short_name(r) for r in rs], fontsize=8)
            ax.set_ylabel("% of shell area (both faces)")
            ax.set_ylim(0, 100)
            ax.set_title(f"U = {U:g} m/s: {what} in each band", fontsize=10)
            ax.legend(fontsize=7, loc="lower right")
    fig.suptitle("y+ on the shell: cases/aileron, simpleFoam with wall functions (nutk, epsilon, kqR), fixed "
                 "consistent shapes q(U) of loop-movingMesh, the case's stopping rule, np 2;\n"
                 "line style / label: the case (solid), kOmegaSST (dashed), prism layers on the baffle "
                 "(dash-dot); dotted: y+ = 11, 30, 300")
    fig.tight_layout(rect=(0, 0, 1, 0.95))
    fig.savefig(os.path.join(out_dir, "wallTreatment.png"), dpi=80)
    plt.close(fig)


def print_table(runs_out):
    print("| variant | level | cells | U m/s | converged (iterations) | y+ min | mean | max | <11 | 11-30 | "
          "30-300 | >300 | < yPlusLam | friction y+ mean | solver CPU s (rank 0) | all CPU s |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in runs_out:
        s, t = r["yPlus"]["both"], r["yPlusTau"]["both"]
        print(f"| {r['variant']} | {r['level']} | {r['cells']} | {r['U']:g} | "
              f"{'yes' if r['converged'] else 'NO'} ({r['iterations']}) | {s['min']:.3g} | {s['mean']:.3g} | "
              f"{s['max']:.3g} | {100 * s['frac_below11']:.1f}% | {100 * s['frac_11to30']:.1f}% | "
              f"{100 * s['frac_30to300']:.1f}% | {100 * s['frac_above300']:.1f}% | "
              f"{100 * s['frac_belowYPlusLam']:.1f}% | {t['mean']:.3g} | {r['solverCPU_rank0_s']} | "
              f"{r['allProcessesCPU_s']} |")
    for r in runs_out:
        if "againstKEpsilon" in r:
            c = r["againstKEpsilon"]
            print(f"{r['variant']} {r['level']} {r['U']:g} m/s against kEpsilon: drag {100 * c['drag']:+.1f}%, "
                  f"lift {100 * c['lift']:+.1f}%"
                  + (", F_q " + " ".join(f"{100 * x:+.1f}%" for x in c["F_q"]) if c.get("F_q") else "")
                  + ("" if c["bothConverged"] else " (one of the two NOT converged)"))


def main(argv=None):
    ap = fk.study_parser(__doc__)
    ap.set_defaults(case=os.path.join(HERE, "..", "cases", "aileron"))
    for action in ap._actions:
        if action.dest == "case":
            action.nargs = "?"
    ap.add_argument("--levels", default="coarse,medium")
    ap.add_argument("--velocities", default="15,25,35")
    ap.add_argument("--variant", default="kEpsilon", choices=("kEpsilon", "kOmegaSST", "layers"))
    ap.add_argument("--analyse", action="store_true", help="no solves: the tables from the stored face files")
    a = ap.parse_args(argv)
    case, out_dir, apps, path, results = fk.open_study(a, "wallTreatment-runs")
    failed = []
    if not a.analyse:
        if a.variant == "kOmegaSST":
            case = turbulenceModel.make_variant(case, os.path.join(out_dir, "kOmegaSST-case"))
        elif a.variant == "layers":
            case = make_layers_variant(case, os.path.join(out_dir, "layers-case"))
        qs = fk.states()
        for level in a.levels.split(","):
            for U in (float(u) for u in a.velocities.split(",")):
                key = run_key(a.variant, level, U)
                if any(run_key(r["variant"], r["level"], r["U"]) == key for r in results["runs"]):
                    fk.log_print(f"{key}: done, skipped")
                    continue
                try:
                    run, rows = run_one(case, out_dir, apps, a.np, a.variant, level, U, qs[U])
                except (fk.foamrun.StageError, FoamReadError, KeyError, turbulenceModel.VariantError) as e:
                    fk.log_print(f"{key}: FAILED: {e}")
                    failed.append(key)
                    continue
                results["runs"] = [r for r in results["runs"]
                                   if run_key(r["variant"], r["level"], r["U"]) != key] + [run]
                fk.save_json(path, results)
                s = statistics(rows)
                fk.log_print(f"{key}: {'converged' if run['converged'] else 'NOT converged'} in "
                             f"{run['iterations']} iterations, solver CPU {run['solverCPU_rank0_s']} s (rank 0), "
                             f"y+ {s['min']:.3g} / {s['mean']:.3g} / {s['max']:.3g}, "
                             f"log-law window {100 * s['frac_30to300']:.1f}% of the area; "
                             f"function object check: {run['functionObjectCheck']}")
    if not results["runs"]:
        print("wallTreatment: no solve stored", file=sys.stderr)
        return 2
    table, runs_out = analyse(results, out_dir)
    against_case(runs_out)
    write(out_dir, table, runs_out)
    print_table(runs_out)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
