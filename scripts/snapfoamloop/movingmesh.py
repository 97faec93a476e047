# SPDX-License-Identifier: GPL-3.0-or-later
"""One coupled solve per velocity with apps/shellSimpleFoam: the flow and
the shell converged together, the mesh moving with the shell.

A velocity's solve runs in a folder of its own, from the previous
velocity's mesh and fields when there are any: its moved mesh becomes this
folder's reference mesh (constant/polyMesh, with constant/shellMeshState
the state it was moved to), its fields are mapped in (the same mesh: cell
for cell), and the solver's first motion takes the mesh to the new start
state. Only when the mesh cannot follow (the solver ends with "remesh", or
the first velocity) is the shape meshed afresh (shellSurface, blockMesh,
snappyHexMesh), at the state the solver asked for, with the last fields
mapped in; the solver then goes on from that state. At most maxRemeshes
fresh meshes per velocity (system/velocityLoop).

A coupled iteration that diverges is a coupling.CouplingError naming the
velocity and the residuals (the loop stops, its finished steps kept): the
solver's end "diverged" (its rule within one run), or the same rule
(coupling.diverging) over the updates of all the velocity's runs, where a
remesh between them would hide it from the solver.

Results: coupling.json (postProcessing/shellCoupling, the solver's record:
every update's residual, forces and states, every motion and its mesh
quality) and shellForces' result.json, read into a CoupledResult."""
import json
import math
import os
import shutil
import time

from . import coupling, foamrun

COUPLING_JSON = os.path.join("postProcessing", "shellCoupling", "coupling.json")


def write_mesh_state(case, q):
    path = os.path.join(case, "constant", "shellMeshState")
    with open(path + ".tmp", "w") as f:
        f.write("FoamFile { version 2.0; format ascii; class dictionary; object shellMeshState; }\n")
        f.write("// the state the mesh in constant/polyMesh was made or moved for\n")
        f.write("q (" + " ".join(foamrun.full(v) for v in q) + ");\n")
    os.replace(path + ".tmp", path)


def latest_time(case):
    """The latest time folder of a case (None when only 0)."""
    best = None
    for d in os.listdir(case):
        try:
            t = float(d)
        except ValueError:
            continue
        if t > 0 and os.path.isdir(os.path.join(case, d)) and (best is None or t > best[0]):
            best = (t, d)
    return best[1] if best else None


class CoupledResult:
    """What one velocity's coupled solve gave: the solver's record of its
    last run, that run's forces (a FlowResult), and every run (one per mesh)."""

    def __init__(self, runs, flow, record):
        self.runs = runs            # one dict per shellSimpleFoam run
        self.flow = flow            # FlowResult of the last run
        self.record = record        # the last run's coupling.json
        self.end = record.get("end")
        self.converged = bool(record.get("converged"))
        self.residual = record.get("residual")
        self.q = record.get("qEquilibrium") or record.get("q")   # G(q) under the last forces
        self.q_flow = record.get("q")                           # the shape the forces belong to
        self.updates = [u for r in runs for u in r["record"].get("updates", [])]
        self.remeshes = sum(1 for r in runs if r["record"].get("end") == "remesh")


class MovingMeshSolver(foamrun.FlowSolver):
    template_files = foamrun.TEMPLATE_FILES + ("constant/dynamicMeshDict",)

    def __init__(self, template, apps, np_, mesh_level, max_remeshes, log=print):
        super().__init__(template, apps, np_, mesh_level, log)
        self.max_remeshes = max_remeshes

    def _reuse_mesh(self, case, previous, record):
        """The previous run's mesh as it ended (moved) becomes this case's
        reference mesh; True when there is one to reuse."""
        t = latest_time(previous)
        src = os.path.join(previous, "constant", "polyMesh")
        if not t or not os.path.isdir(src) or not record.get("q"):
            return False
        dst = os.path.join(case, "constant", "polyMesh")
        shutil.copytree(src, dst)
        moved = os.path.join(previous, t, "polyMesh", "points")
        if os.path.isfile(moved):
            shutil.copy2(moved, os.path.join(dst, "points"))
        write_mesh_state(case, record["q"])
        return True

    def _fields(self, case, previous, safe):
        mapped, reason = self._map(case, previous, safe)
        # The motion solver's own field would start the next motion from a
        # displacement relative to another reference
        for name in ("cellDisplacement", "pointDisplacement"):
            path = os.path.join(case, "0", name)
            if os.path.exists(path):
                os.remove(path)
        shutil.copy2(os.path.join(case, "0.orig", "pointDisplacement"), os.path.join(case, "0", "pointDisplacement"))
        return mapped, reason

    def _run_coupled(self, case):
        self._run_solver(case, "shellSimpleFoam", os.path.join(self.apps, "shellSimpleFoam"))
        log = os.path.join(case, "log.shellSimpleFoam")
        try:
            with open(os.path.join(case, COUPLING_JSON)) as f:
                record = json.load(f)
        except (OSError, ValueError) as e:
            raise foamrun.StageError("shellSimpleFoam", log, f"no usable record: {e}") from None
        data = self._read_result(case, "shellSimpleFoam")
        if record.get("end") not in ("converged", "remesh", "capped", "iterationCap", "diverged"):
            raise foamrun.StageError("shellSimpleFoam", log, f"ended '{record.get('end')}'")
        return record, data

    def _one(self, case, q, U, previous, previous_record, fresh):
        """One run of the solver in folder `case` (two attempts, the second
        with safe settings, a fresh mesh and a uniform start)."""
        errors = []
        for attempt, safe in enumerate((False, True)):
            t0 = time.time()
            try:
                self._prepare(case, q, U, safe)
                reuse = (not fresh and not safe and previous is not None
                         and self._reuse_mesh(case, previous, previous_record or {}))
                cells = None
                if not reuse:
                    cells = self._mesh(case)
                    write_mesh_state(case, q)
                mapped, reason = self._fields(case, previous, safe)
                record, data = self._run_coupled(case)
                data.update(cells=cells or record.get("cells"), attempt=attempt + 1, mapped=mapped,
                            mapReason=reason)
                flow = foamrun.FlowResult(data, case, time.time() - t0)
                return {"folder": case, "mesh": "reused" if reuse else "fresh", "record": record,
                        "flow": flow, "wall": time.time() - t0, "attempt": attempt + 1}
            except foamrun.StageError as e:
                errors.append(str(e))
                self.log(f"  ! attempt {attempt + 1} at U = {U} m/s: {e}")
                if attempt == 0:
                    self._keep_failed(case)
        raise foamrun.StageError("coupled solve", case, "both attempts failed:\n" + "\n".join(errors))

    def solve_coupled(self, case, q, U, previous=None, previous_record=None):
        """The coupled state at velocity U from state q; CoupledResult.
        previous: the folder of the last solve (its fields are mapped in);
        previous_record: its coupling.json when it was a moving-mesh solve,
        whose mesh the first run then moves on (else a fresh mesh). Every
        "remesh" end is followed by a fresh mesh at the state it names."""
        runs = []
        fresh = previous_record is None   # no moving-mesh solve before: no mesh to move on
        state = list(q)
        while True:
            folder = case if not runs else f"{case}.r{len(runs)}"
            run = self._one(folder, state, U, previous, previous_record, fresh)
            runs.append(run)
            rec = run["record"]
            n_updates = len(rec.get("updates", []))
            self.log(f"    shellSimpleFoam {os.path.basename(folder)}: {run['mesh']} mesh, {rec.get('end')} after "
                     f"{rec.get('flowIterations')} iterations, {n_updates} updates, residual "
                     f"{rec.get('residual')}, {run['wall']:.0f} s")
            updates = [u for r in runs for u in r["record"].get("updates", [])]
            # a residual that is not finite is written as null
            residuals = [math.inf if u.get("residual") is None else u["residual"] for u in updates]
            if rec.get("end") == "diverged" or (
                    residuals and coupling.diverging(residuals, any(u.get("snapped") for u in updates))):
                shown = ", ".join(f"{r:.3g}" for r in residuals)
                raise coupling.CouplingError(
                    f"the coupled solve at U = {U} m/s diverged (shellSimpleFoam {os.path.basename(folder)}: end "
                    f"{rec.get('end')}): scaled residuals {shown} over {len(residuals)} updates (the divergence rule: the "
                    f"last not finite, or above 1 and {coupling.DIVERGENCE_FACTOR:g} times the first, no snap)")
            if rec.get("end") != "remesh":
                return CoupledResult(runs, run["flow"], rec)
            if len(runs) > self.max_remeshes:
                rec = dict(rec, end="remeshCap")
                self.log(f"    the mesh could not follow after {self.max_remeshes} remeshes at U = {U} m/s "
                         "(maxRemeshes): not converged")
                return CoupledResult(runs, run["flow"], rec)
            state = rec["remeshState"]
            previous, previous_record, fresh = folder, rec, True
