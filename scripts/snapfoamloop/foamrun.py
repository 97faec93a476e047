# SPDX-License-Identifier: GPL-3.0-or-later
"""One flow solve: the case template copied into a step folder, the shell
surface written for a state q, meshed (blockMesh + snappyHexMesh, checked),
the previous step's solution mapped in, simpleFoam run (serial or -np N),
and the shellForces function object's result read back.

A failed stage is retried once with safer settings (a uniform start and,
when the case provides them, system/fvSolution.safe / fvSchemes.safe /
snappyHexMeshDict.safe), then reported with the log that shows why. A
failing mapFields is not a failed solve: the solve starts from uniform
fields instead, and the result says so (mapped false, mapReason)."""
import json
import math
import os
import re
import shutil
import subprocess
import time

from . import decompose, foamdict

TEMPLATE_FILES = ("system", "0.orig", "constant/shellProperties", "constant/transportProperties",
                  "constant/turbulenceProperties", "constant/momentumTransport")


class StageError(RuntimeError):
    def __init__(self, stage, log, detail):
        super().__init__(f"{stage} failed: {detail} (log: {log})")
        self.stage, self.log = stage, log


def generalised_forces(data):
    """result.json lists them as {"name": ..., "value": ...} in kinematics order."""
    return [float(x["value"]) if isinstance(x, dict) else float(x) for x in data.get("generalisedForces", [])]


def unmapped_faces(data):
    """(outsidePlanform, farFromSurface) face counts of shellForces' result.json:
    in its "mapping" block today, read at the top level too; None where absent."""
    out = []
    for key in ("outsidePlanform", "farFromSurface"):
        v = None
        for where in (data.get("mapping"), data):
            if isinstance(where, dict) and key in where:
                v = where[key]
                if isinstance(v, dict):  # {"count": n, ...}
                    v = v.get("count", v.get("faces"))
                break
        out.append(int(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else None)
    return tuple(out)


class FlowResult:
    def __init__(self, data, directory, wall):
        self.data = data
        self.directory = directory
        self.wall = wall
        self.drag = float(data["drag"])
        self.lift = float(data["lift"])
        self.side = float(data.get("side", 0.0))
        self.forces = generalised_forces(data)
        self.iterations = int(data.get("iterations", 0))
        self.converged = bool(data.get("converged", False))
        self.mapped = bool(data.get("mapped", False))
        self.map_reason = data.get("mapReason", "")
        self.outside_planform, self.far_from_surface = unmapped_faces(data)


def full(x):
    return repr(float(x))


def write_state(case, q):
    path = os.path.join(case, "constant", "shellState")
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        f.write("FoamFile { version 2.0; format ascii; class dictionary; object shellState; }\n")
        f.write("q (" + " ".join(full(v) for v in q) + ");\n")
    os.replace(tmp, path)


class FlowConditions:
    """The case's system/flowConditions: the one source of the inlet
    turbulence (intensity I, length LyRef). Per velocity, a copy with
    Uinf, kInlet = 3/2 (I U)^2 and epsilonInlet = (2/3 k)^1.5 / LyRef as
    plain numbers; every other line of the case's file is kept."""

    KEYS = ("intensity", "LyRef")

    def __init__(self, case):
        self.path = os.path.join(case, "system", "flowConditions")
        d = foamdict.read(self.path)
        e = foamdict.Entries(d, self.path)
        self.intensity = e.number("intensity", positive=True, maximum=1.0)
        self.LyRef = e.number("LyRef", positive=True)
        with open(self.path) as f:
            self.text = f.read()

    def velocity(self):
        """The freestream velocity Uinf this file sets (None when it sets none)."""
        m = re.search(r"^[ \t]*Uinf\s+([^;\s]+)\s*;", self.text, flags=re.M)
        try:
            return float(m.group(1)) if m else None
        except ValueError:
            return None

    def values(self, U):
        k = 1.5 * (self.intensity * U) ** 2
        eps = (2.0 / 3.0 * k) ** 1.5 / self.LyRef
        return {"Uinf": U, "kInlet": k, "epsilonInlet": eps}

    def write(self, case, U):
        text = self.text
        for key, v in self.values(U).items():
            entry = f"{key:<15} {full(v)};  // velocity loop: k = 3/2 (I U)^2, epsilon = (2/3 k)^1.5 / LyRef"
            text, n = re.subn(rf"^[ \t]*{key}\s[^;]*;[^\n]*$", lambda m: entry, text, count=1, flags=re.M)
            if n == 0:
                text = text.rstrip("\n") + "\n" + entry + "\n"
        path = os.path.join(case, "system", "flowConditions")
        with open(path + ".tmp", "w") as f:
            f.write(text)
        os.replace(path + ".tmp", path)


HOSTFILE_ENV = "SNAPFOAM_MPI_HOSTFILE"   # an Open MPI hostfile: mpirun --hostfile FILE (docs/benchmarks.md, "Past one machine")


FORWARDED_ENV = ("LD_LIBRARY_PATH", "WM_PROJECT_DIR", "PATH")   # mpirun -x, with a hostfile


class HostfileError(ValueError):
    """The hostfile named by SNAPFOAM_MPI_HOSTFILE cannot be used; the message names it."""


def hostfile_slots(path):
    """The slots of an Open MPI hostfile: one host per line, `host slots=N`
    (max_slots=M allowed, not counted), '#' comments, a host listed twice
    counted twice. A host without slots= is refused: Open MPI would give it
    that host's core count, which cannot be checked from here."""
    try:
        with open(path) as f:
            lines = f.read().splitlines()
    except OSError as e:
        raise HostfileError(f"{HOSTFILE_ENV}={path}: cannot read the hostfile: {e.strerror}") from None
    except UnicodeDecodeError:
        raise HostfileError(f"{HOSTFILE_ENV}={path}: the hostfile is not text") from None
    total, hosts = 0, 0
    for number, line in enumerate(lines, 1):
        words = line.split("#", 1)[0].split()
        if not words:
            continue
        slots = None
        for word in words[1:]:
            key, _, value = word.partition("=")
            key = key.replace("-", "_")
            if key not in ("slots", "max_slots") or not value.isdigit() or int(value) < 1:
                raise HostfileError(f"{HOSTFILE_ENV}={path}: line {number} '{line.strip()}': '{word}' is not "
                                    "slots=N or max_slots=N with N >= 1")
            if key == "slots":
                slots = int(value)
        if slots is None:
            raise HostfileError(f"{HOSTFILE_ENV}={path}: line {number} '{line.strip()}': no slots=N (give every "
                                "host its slot count: without it Open MPI takes that host's cores, unknown here)")
        total += slots
        hosts += 1
    if not hosts:
        raise HostfileError(f"{HOSTFILE_ENV}={path}: the hostfile lists no host")
    return total


def hostfile(np_, environ=None):
    """The absolute path of the hostfile of SNAPFOAM_MPI_HOSTFILE (None when
    it is unset or empty), checked: readable, every host with its slots,
    and at least np_ slots in all."""
    value = (os.environ if environ is None else environ).get(HOSTFILE_ENV, "")
    if not value:
        return None
    path = os.path.abspath(value)
    slots = hostfile_slots(path)
    if np_ > slots:
        raise HostfileError(f"{HOSTFILE_ENV}={path}: {np_} processes asked for (np) but the hostfile has "
                            f"{slots} slots")
    return path


def mpirun_args(np_, environ=None):
    """mpirun for np processes. With SNAPFOAM_MPI_HOSTFILE set: --hostfile
    FILE and -x for each of FORWARDED_ENV that is set (np checked against
    the hostfile's slots, never oversubscribed); without it,
    this machine, with --oversubscribe when np exceeds the cores (Open MPI
    refuses more processes than slots otherwise)."""
    env = os.environ if environ is None else environ
    path = hostfile(np_, env)
    if path is not None:
        # Ranks started on other hosts (ssh) get none of this shell's
        # environment: pass on what the solvers need (the shellForces library
        # on LD_LIBRARY_PATH, OpenFOAM's etc/ through WM_PROJECT_DIR, PATH)
        exported = [a for v in FORWARDED_ENV if v in env for a in ("-x", v)]
        return ["mpirun", "--hostfile", path] + exported + ["-np", str(np_)]
    args = ["mpirun", "-np", str(np_)]
    if np_ > (os.cpu_count() or 1):
        args.append("--oversubscribe")
    return args


class FlowSolver:
    template_files = TEMPLATE_FILES   # copied from the case into every solve folder

    def __init__(self, template, apps, np_, mesh_level, log=print, scale_start=True):
        self.template, self.apps, self.np, self.mesh_level, self.log = template, apps, np_, mesh_level, log
        self.conditions = FlowConditions(template)
        # A start mapped from another velocity is rescaled to this one
        # (apps/shellScaleFields); False keeps it as solved (bench/couplingSchemes.py)
        self.scale_start = scale_start

    # -- helpers -------------------------------------------------------------
    def _run(self, case, stage, args, check=None):
        log = os.path.join(case, f"log.{stage}")
        env = dict(os.environ, PWD=case)  # OpenFOAM takes the case path from PWD (a safe alias, see velocityLoop.py)
        with open(log, "w") as f:
            try:
                status = subprocess.call(args, cwd=case, stdout=f, stderr=subprocess.STDOUT, env=env)
            except OSError as e:
                raise StageError(stage, log, f"cannot run {args[0]}: {e.strerror}") from None
        with open(log, errors="replace") as f:
            text = f.read()
        if status != 0 or "FOAM FATAL" in text:
            tail = "\n".join(text.strip().splitlines()[-8:])
            raise StageError(stage, log, f"exit status {status}\n{tail}")
        if check and not check(text):
            raise StageError(stage, log, "output check failed")
        return text

    def _prepare(self, case, q, U, safe):
        if self.np > 1:
            self._mpirun(case, "mpirun")   # a bad hostfile: before any meshing (the moving mesh's solver too)
        if os.path.isdir(case):
            shutil.rmtree(case)
        os.makedirs(os.path.join(case, "constant"))
        for rel in self.template_files:
            src = os.path.join(self.template, rel)
            if os.path.isdir(src):
                shutil.copytree(src, os.path.join(case, rel))
            elif os.path.isfile(src):
                shutil.copy2(src, os.path.join(case, rel))
        shutil.copytree(os.path.join(case, "0.orig"), os.path.join(case, "0"))
        with open(os.path.join(case, "system", "meshLevel"), "w") as f:
            f.write(f'#include "meshLevels/{self.mesh_level}"\n')
        if safe:
            for name in ("fvSolution", "fvSchemes", "snappyHexMeshDict"):
                alt = os.path.join(case, "system", name + ".safe")
                if os.path.isfile(alt):
                    shutil.copy2(alt, os.path.join(case, "system", name))
        write_state(case, q)
        self.conditions.write(case, U)
        decompose.write(os.path.join(case, "system", "decomposeParDict"), self.np)

    def _mesh(self, case):
        # No -halfY: shellSurface reads surface { mirrorY } of constant/shellProperties
        self._run(case, "shellSurface", [os.path.join(self.apps, "shellSurface")])
        self._run(case, "blockMesh", ["blockMesh"])
        self._run(case, "snappyHexMesh", ["snappyHexMesh", "-overwrite"])
        text = self._run(case, "checkMesh", ["checkMesh"])
        if "Mesh OK" not in text:
            raise StageError("checkMesh", os.path.join(case, "log.checkMesh"), "the mesh is not OK")
        cells = 0
        for line in text.splitlines():
            if line.strip().startswith("cells:"):
                cells = int(line.split()[1])
                break
        return cells

    def _map(self, case, previous, safe):
        """(mapped, reason): the previous solution mapped into 0/, or why not."""
        if safe:
            return False, "retry with safe settings: uniform start"
        if not previous:
            return False, "no previous solution: uniform start"
        if not os.path.isdir(previous):
            return False, f"previous solution {os.path.basename(previous)} is gone: uniform start"
        source = os.path.relpath(previous, case)  # relative: no characters OpenFOAM rejects
        try:
            # A mapped start needs about half the iterations of a uniform one
            self._run(case, "mapFields", ["mapFields", source, "-consistent", "-sourceTime", "latestTime"])
            reason = f"mapped from {os.path.basename(previous)}"
            scaled = self._scale_start(case, previous)
            return True, reason + (f", {scaled}" if scaled else "")
        except StageError as e:
            # mapFields may have written part of 0/: back to the uniform start
            shutil.rmtree(os.path.join(case, "0"), ignore_errors=True)
            shutil.copytree(os.path.join(case, "0.orig"), os.path.join(case, "0"))
            reason = f"mapFields failed (log: {e.log}): uniform start"
            self.log(f"  ! {reason}")
            return False, reason

    def _scale_start(self, case, previous):
        """The mapped start rescaled from the previous solve's freestream to
        this one's (the flow at a fixed shape scales with U: apps/
        shellScaleFields); a note for the map reason, or None when the
        velocities are the same or scaling is off. A failure is a StageError,
        which _map turns into a uniform start."""
        if not self.scale_start:
            return None
        U_from, U_to = (FlowConditions(d).velocity() for d in (previous, case))
        if U_from is None or U_to is None or U_from <= 0 or U_from == U_to:
            return None
        self._run(case, "shellScaleFields", [os.path.join(self.apps, "shellScaleFields"),
                                             "-from", full(U_from), "-to", full(U_to)])
        return f"scaled from {U_from:g} to {U_to:g} m/s"

    def _run_solver(self, case, stage, solver):
        """The flow solver (a name on PATH or a path) serial, or decomposed,
        run with mpirun -parallel and reconstructed (latest time) for np > 1."""
        if self.np > 1:
            mpirun = self._mpirun(case, stage)
            self._run(case, "decomposePar", ["decomposePar", "-force"])
            self._run(case, stage, mpirun + [solver, "-parallel"])
            self._run(case, "reconstructPar", ["reconstructPar", "-latestTime"])
            for d in os.listdir(case):
                if d.startswith("processor"):
                    shutil.rmtree(os.path.join(case, d))
        else:
            self._run(case, stage, [solver])

    def _mpirun(self, case, stage):
        """mpirun_args for this solver's np; a hostfile that cannot be used is
        a StageError of `stage` naming it (logged as the stage's log)."""
        try:
            return mpirun_args(self.np)
        except HostfileError as e:
            raise StageError(stage, os.environ.get(HOSTFILE_ENV), str(e)) from None

    def _read_result(self, case, stage):
        """shellForces' result.json, its forces finite (else: diverged)."""
        log = os.path.join(case, f"log.{stage}")
        path = os.path.join(case, "postProcessing", "shellForces", "result.json")
        if not os.path.isfile(path):
            raise StageError(stage, log, f"no {path}")
        try:
            with open(path) as f:
                data = json.load(f)
        except ValueError as e:
            raise StageError(stage, log, f"{path} is not JSON: {e}")
        values = [data.get("drag"), data.get("lift")] + generalised_forces(data)
        if not all(isinstance(v, (int, float)) and math.isfinite(v) for v in values):
            raise StageError(stage, log, "diverged: non-finite forces in result.json")
        return data

    @staticmethod
    def _keep_failed(case):
        """The evidence of a first failure, next to the retry (no meshes)."""
        keep = case.rstrip("/") + ".failed"
        if os.path.isdir(keep):
            shutil.rmtree(keep)
        if os.path.isdir(case):
            shutil.copytree(case, keep, ignore=shutil.ignore_patterns("polyMesh", "processor*"))

    def _solve(self, case):
        self._run_solver(case, "simpleFoam", "simpleFoam")
        data = self._read_result(case, "simpleFoam")
        if not data.get("converged", False):
            raise StageError("simpleFoam", os.path.join(case, "log.simpleFoam"),
                             f"not converged after {data.get('iterations')} iterations")
        return data

    # -- the one public call ---------------------------------------------------
    def solve(self, case, q, U, previous=None):
        """Flow at velocity U around shape q in folder `case`; FlowResult."""
        t0 = time.time()
        if self.np > 1:
            self._mpirun(case, "mpirun")   # a bad hostfile: before any meshing, and not retried
        errors = []
        for attempt, safe in enumerate((False, True)):
            try:
                self._prepare(case, q, U, safe)
                cells = self._mesh(case)
                mapped, reason = self._map(case, previous, safe)
                data = self._solve(case)
                data.update(cells=cells, attempt=attempt + 1, mapped=mapped, mapReason=reason)
                return FlowResult(data, case, time.time() - t0)
            except StageError as e:
                errors.append(str(e))
                self.log(f"  ! attempt {attempt + 1} at U = {U} m/s: {e}")
                if attempt == 0:
                    self._keep_failed(case)
        raise StageError("flow solve", case, "both attempts failed:\n" + "\n".join(errors))
