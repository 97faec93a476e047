# SPDX-License-Identifier: GPL-3.0-or-later
"""One flow solve: the case template copied into a step folder, the shell
surface written for a state q, meshed (blockMesh + snappyHexMesh, checked),
the previous step's solution mapped in, simpleFoam run (serial or -np N),
and the shellForces function object's result read back.

A failed stage is retried once with safer settings (a uniform start and,
when the case provides them, system/fvSolution.safe / fvSchemes.safe /
snappyHexMeshDict.safe), then reported with the log that shows why."""
import json
import math
import os
import re
import shutil
import subprocess
import time

TEMPLATE_FILES = ("system", "0.orig", "constant/shellProperties", "constant/transportProperties",
                  "constant/turbulenceProperties", "constant/momentumTransport")


class StageError(RuntimeError):
    def __init__(self, stage, log, detail):
        super().__init__(f"{stage} failed: {detail} (log: {log})")
        self.stage, self.log = stage, log


def generalised_forces(data):
    """result.json lists them as {"name": ..., "value": ...} in kinematics order."""
    return [float(x["value"]) if isinstance(x, dict) else float(x) for x in data.get("generalisedForces", [])]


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


def full(x):
    return repr(float(x))


def write_state(case, q):
    path = os.path.join(case, "constant", "shellState")
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        f.write("FoamFile { version 2.0; format ascii; class dictionary; object shellState; }\n")
        f.write("q (" + " ".join(full(v) for v in q) + ");\n")
    os.replace(tmp, path)


def write_flow_conditions(case, U, intensity=0.1, Ly=0.15):
    """The paper's inlet turbulence: k = 3/2 (I U)^2, epsilon = (2/3 k)^1.5 / Ly."""
    k = 1.5 * (intensity * U) ** 2
    eps = (2.0 / 3.0 * k) ** 1.5 / Ly
    with open(os.path.join(case, "system", "flowConditions"), "w") as f:
        f.write("// written by the velocity loop: k = 3/2 (I U)^2, epsilon = (2/3 k)^1.5 / Ly\n")
        f.write(f"Uinf {full(U)};\nintensity {intensity};\nLyRef {Ly};\n")
        f.write(f"kInlet {full(k)};\nepsilonInlet {full(eps)};\n")


class FlowSolver:
    def __init__(self, template, apps, np_, mesh_level, log=print):
        self.template, self.apps, self.np, self.mesh_level, self.log = template, apps, np_, mesh_level, log

    # -- helpers -------------------------------------------------------------
    def _run(self, case, stage, args, check=None):
        log = os.path.join(case, f"log.{stage}")
        with open(log, "w") as f:
            status = subprocess.call(args, cwd=case, stdout=f, stderr=subprocess.STDOUT)
        with open(log, errors="replace") as f:
            text = f.read()
        if status != 0 or "FOAM FATAL" in text:
            tail = "\n".join(text.strip().splitlines()[-8:])
            raise StageError(stage, log, f"exit status {status}\n{tail}")
        if check and not check(text):
            raise StageError(stage, log, "output check failed")
        return text

    def _prepare(self, case, q, U, safe):
        if os.path.isdir(case):
            shutil.rmtree(case)
        os.makedirs(os.path.join(case, "constant"))
        for rel in TEMPLATE_FILES:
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
        write_flow_conditions(case, U)

    def _mesh(self, case):
        self._run(case, "shellSurface", [os.path.join(self.apps, "shellSurface"), "-halfY"])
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

    def _solve(self, case, previous):
        if previous and os.path.isdir(previous):
            # A mapped start converges in about half the iterations (coupling notes).
            self._run(case, "mapFields", ["mapFields", previous, "-consistent", "-sourceTime", "latestTime"])
        if self.np > 1:
            dp = os.path.join(case, "system", "decomposeParDict")
            with open(dp) as f:
                text = f.read()
            text = re.sub(r"numberOfSubdomains\s+\d+;", f"numberOfSubdomains {self.np};", text)
            text = re.sub(r"(\n\s*n\s+)\([^)]*\);", rf"\g<1>({self.np} 1 1);", text)
            with open(dp, "w") as f:
                f.write(text)
            self._run(case, "decomposePar", ["decomposePar", "-force"])
            self._run(case, "simpleFoam", ["mpirun", "-np", str(self.np), "simpleFoam", "-parallel"])
            self._run(case, "reconstructPar", ["reconstructPar", "-latestTime"])
            for d in os.listdir(case):
                if d.startswith("processor"):
                    shutil.rmtree(os.path.join(case, d))
        else:
            self._run(case, "simpleFoam", ["simpleFoam"])
        path = os.path.join(case, "postProcessing", "shellForces", "result.json")
        if not os.path.isfile(path):
            raise StageError("simpleFoam", os.path.join(case, "log.simpleFoam"), f"no {path}")
        with open(path) as f:
            data = json.load(f)
        values = [data.get("drag"), data.get("lift")] + generalised_forces(data)
        if not all(isinstance(v, (int, float)) and math.isfinite(v) for v in values):
            raise StageError("simpleFoam", os.path.join(case, "log.simpleFoam"),
                             "diverged: non-finite forces in result.json")
        if not data.get("converged", False):
            raise StageError("simpleFoam", os.path.join(case, "log.simpleFoam"),
                             f"not converged after {data.get('iterations')} iterations")
        return data

    # -- the one public call ---------------------------------------------------
    def solve(self, case, q, U, previous=None):
        """Flow at velocity U around shape q in folder `case`; FlowResult."""
        t0 = time.time()
        errors = []
        for attempt, safe in enumerate((False, True)):
            try:
                self._prepare(case, q, U, safe)
                cells = self._mesh(case)
                data = self._solve(case, None if safe else previous)
                data["cells"] = cells
                data["attempt"] = attempt + 1
                return FlowResult(data, case, time.time() - t0)
            except StageError as e:
                errors.append(str(e))
                self.log(f"  ! attempt {attempt + 1} at U = {U} m/s: {e}")
                if attempt == 0:
                    # Keep the evidence of the first failure next to the retry.
                    keep = case.rstrip("/") + ".failed"
                    if os.path.isdir(keep):
                        shutil.rmtree(keep)
                    if os.path.isdir(case):
                        shutil.copytree(case, keep, ignore=shutil.ignore_patterns("polyMesh", "processor*"))
        raise StageError("flow solve", case, "both attempts failed:\n" + "\n".join(errors))
