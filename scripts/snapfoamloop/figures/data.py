# SPDX-License-Identifier: GPL-3.0-or-later
"""Everything the report reads from a case, in one place: the loop's record
(postProcessing/loop: loop.csv, loop.json, solves.csv, progress.json), the
tip-load study (postProcessing/shellEquilibria), the continuation's branches
(postProcessing/continuation/branches.csv, when it exists), the case's
dictionaries, the y = 0 plane samples of the solve folders (loopWork/<tag>/
postProcessing/yPlane/<time>/), and the software versions. A missing output
is None (the page says what is missing), never an invented value."""
import csv
import glob
import json
import os
import re
import subprocess

import numpy as np

from .. import foamdict
from .geometry import Shell


def read_csv(path):
    if not os.path.isfile(path):
        return None
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def read_json(path):
    if not os.path.isfile(path):
        return None
    with open(path) as f:
        return json.load(f)


def num(v):
    """A csv cell as a float, None when empty."""
    if v is None or v == "":
        return None
    return float(v)


def read_raw(path):
    """An OpenFOAM raw surface file: columns x y z values..."""
    return np.loadtxt(path, comments="#", ndmin=2)


class CaseData:
    def __init__(self, case):
        self.case = os.path.abspath(case)
        self.name = os.path.basename(self.case.rstrip("/"))
        pp = os.path.join(self.case, "postProcessing")
        self.shell = Shell(os.path.join(self.case, "constant", "shellProperties"))
        self.names = self.shell.names
        # -- the loop
        ld = os.path.join(pp, "loop")
        self.loop_dir = ld
        self.rows = read_csv(os.path.join(ld, "loop.csv"))
        self.summary = read_json(os.path.join(ld, "loop.json"))
        self.solves = read_csv(os.path.join(ld, "solves.csv")) or []
        self.progress = read_json(os.path.join(ld, "progress.json"))
        if self.rows:
            missing = [n for n in self.names if n not in self.rows[0]]
            if missing:
                raise ValueError(f"{ld}/loop.csv has no column for coordinate(s) {', '.join(missing)} of "
                                 "constant/shellProperties kinematics: the record belongs to other kinematics")
        self.scheme = (self.summary or {}).get("scheme") or (self.rows[0]["scheme"] if self.rows else None)
        # -- the tip load study
        ed = os.path.join(pp, "shellEquilibria")
        self.branches = read_csv(os.path.join(ed, "branches.csv"))
        self.thresholds = read_json(os.path.join(ed, "thresholds.json"))
        # -- the continuation (another tool's output, optional)
        self.continuation = read_csv(os.path.join(pp, "continuation", "branches.csv"))
        self.continuation_folds = read_json(os.path.join(pp, "continuation", "folds.json"))
        self.continuation_png = os.path.join(pp, "continuation", "continuation.png")
        # -- dictionaries
        self.velocity_loop = self._dict(os.path.join(self.case, "system", "velocityLoop"))
        self.flow_conditions = self._dict(os.path.join(self.case, "system", "flowConditions"))
        self.rho = self._rho()

    def _dict(self, path):
        try:
            return foamdict.read(path)
        except (OSError, foamdict.DictError):
            return None

    def _rho(self):
        """rhoInf of the shellForces function object (simpleFoam's p is kinematic)."""
        path = os.path.join(self.case, "system", "controlDict")
        try:
            with open(path) as f:
                text = f.read()
        except OSError:
            return None
        m = re.search(r"shellForces\s*\{[^}]*?rhoInf\s+([0-9.eE+-]+)\s*;", text, re.S)
        return float(m.group(1)) if m else None

    # -- loop rows -------------------------------------------------------------
    def q(self, row):
        return self.shell.q_of(row)

    def unloaded_q(self):
        if self.progress and self.progress.get("start"):
            return np.array(self.progress["start"]["q"], dtype=float)
        if self.thresholds and self.thresholds.get("unloaded"):
            return self.shell.q_of(self.thresholds["unloaded"])
        return None

    def snaps(self):
        return (self.summary or {}).get("snaps", [])

    def row_of_step(self, step):
        for r in self.rows or []:
            if int(r["step"]) == int(step):
                return r
        return None

    def last_solve(self, step):
        """The last flow solve of a step (solves.csv): its folder tag and shape.
        An adaptive schedule's probe that was not accepted as a step has a row
        of its own whose `step` is the index of the NEXT accepted step (the
        number of steps when it was taken) and comes after every step's rows:
        it is another velocity, often on the other branch, never a solve of
        that step (a promoted probe's solves are written as its step's, with
        an empty probe cell)."""
        sel = [s for s in self.solves if int(s["step"]) == int(step) and (s.get("probe") or "") == ""]
        return sel[-1] if sel else None

    def plane_sample(self, tag, U=None, q=None):
        """(points (n, 3), p (n,), U (n, 3), folder) of the yPlane sample of
        solve folder `tag`, or None. The latest time folder is used. A sample
        solved again by --resolve-flow (report/flowWork/<tag>) counts only if
        its velocity and shape (source.json) are those asked for: a later loop
        reuses the tags."""
        for base in (os.path.join(self.case, "loopWork", tag), os.path.join(self.loop_dir, "..", "report",
                                                                            "flowWork", tag)):
            if "flowWork" in base:
                src = read_json(os.path.join(base, "source.json"))
                if not src or U is None or q is None or abs(src["U"] - float(U)) > 1e-12 or \
                        len(src["q"]) != len(q) or max(abs(a - b) for a, b in zip(src["q"], q)) > 1e-9:
                    continue
            times = glob.glob(os.path.join(base, "postProcessing", "yPlane", "*"))
            times = [t for t in times if os.path.isdir(t)]
            if not times:
                continue
            t = max(times, key=lambda d: float(os.path.basename(d)))
            pf = glob.glob(os.path.join(t, "p_*.raw"))
            uf = glob.glob(os.path.join(t, "U_*.raw"))
            if not pf or not uf:
                continue
            p = read_raw(pf[0])
            u = read_raw(uf[0])
            if len(p) != len(u) or p.shape[1] < 4 or u.shape[1] < 6:
                continue
            return p[:, :3], p[:, 3], u[:, 3:6], t
        return None

    # -- sizes, times, versions ------------------------------------------------
    def cells(self):
        c = [int(float(s["cells"])) for s in self.solves if s.get("cells") not in (None, "")]
        return (min(c), max(c)) if c else None

    def meshes(self):
        """(meshes made, remeshes, flow solves) from solves.csv: a solve with a
        cell count made its mesh; under movingMesh a solve that reuses the
        previous mesh leaves it empty, and a mesh made because the previous
        one could not follow the shell has the tag <solve>.r<n>."""
        made = [s for s in self.solves if s.get("cells") not in (None, "")]
        remeshes = [s for s in made if re.search(r"\.r\d+$", s.get("tag") or "")]
        return len(made), len(remeshes), len(self.solves)


def run_text(args, cwd=None, timeout=30):
    try:
        p = subprocess.run(args, capture_output=True, text=True, cwd=cwd, timeout=timeout)
        return (p.stdout + p.stderr).strip() if p.returncode == 0 else None
    except (OSError, subprocess.TimeoutExpired):
        return None


def versions(root):
    """Software that made the results: OpenFOAM (dpkg, else simpleFoam -help),
    this repository's commit, python, matplotlib."""
    out = {}
    v = run_text(["dpkg-query", "-W", "-f", "${Version}", "openfoam"])
    if v:
        out["OpenFOAM"] = f"OpenFOAM v{v.split('.')[0]} (Debian package openfoam {v})"
    else:
        text = run_text(["simpleFoam", "-help"]) or ""
        m = re.search(r"OpenFOAM-(\S+)", text)
        out["OpenFOAM"] = m.group(0) if m else "not found"
    commit = run_text(["git", "-C", root, "rev-parse", "--short=12", "HEAD"])
    if commit:
        dirty = run_text(["git", "-C", root, "status", "--porcelain", "--untracked-files=no"])
        out["snapfoam commit"] = commit + (" (work tree has uncommitted changes)" if dirty else "")
    else:
        out["snapfoam commit"] = "not a git checkout"
    import platform
    import matplotlib
    out["Python"] = platform.python_version()
    out["matplotlib"] = matplotlib.__version__
    return out


def mesh_error_statement(root, case_name, case_dir=None):
    """The case's predicted error bars from the error model
    (snapfoamloop/errorbudget.py: the measured tables of docs/benchmarks/ for
    the case's mesh level, coupling, stopping rule, Airy order and schedule);
    for a case whose set-up the tables were not measured on
    (errorbudget.tables_apply: cases/aileron's flow set-up and geometry), the
    statement that there are none and why."""
    from .. import errorbudget
    if not case_dir:
        return None
    out = _numerical_error_statement(errorbudget, case_dir)
    # the errors of the model itself, beside (never inside) the numerical bars
    out["modelErrors"] = errorbudget.model_errors(case_dir)
    return out


def _numerical_error_statement(errorbudget, case_dir):
    applies, differ = errorbudget.tables_apply(case_dir)
    if not applies:
        # said on the page, not left out: a missing bar must not read as a small one
        return {"source": "scripts/snapfoamloop/errorbudget.py (tables_apply)", "relative": {},
                "text": "no error bars: the error model's tables (docs/benchmarks/) were measured on cases/aileron's "
                        f"flow set-up and shell geometry, and this case differs in {differ}; the only bars on this "
                        "page are the snap brackets and, for a non-converged fixed point, the spread of its last "
                        "solves"}
    try:
        bars = errorbudget.error_bars(case_dir)
    except Exception as e:  # the report names what is missing instead of a bar
        return {"source": "scripts/snapfoamloop/errorbudget.py", "text": f"no error bars: {e}",
                "relative": {}}
    e, st = bars["errors"], bars["settings"]

    def pct(k):
        return "unknown" if e.get(k) is None else f"±{100 * e[k]:.2g}%"
    text = (f"predicted for these settings (mesh {st['meshLevel']}, {st['scheme']} at tolerance "
            f"{st['fixedPointTolerance']:g}, stopping window {st['window']} / {st['tolerance']:g}, Airy order "
            f"{st['airyOrder']}, schedule {st['schedule']}): drag {pct('drag')}, lift {pct('lift')}, generalised "
            f"forces {pct('generalisedForces')}, snap velocities "
            + ("unknown" if e.get("snapVelocity") is None else f"±{e['snapVelocity']:.2g} m/s")
            + f", tip-load thresholds {pct('thresholds')}; the mesh part: " + "; ".join(bars["meshNotes"]))
    return {"source": bars["source"], "text": text, "relative": {k: e.get(k) for k in ("drag", "lift")},
            "errors": e, "settings": st}
