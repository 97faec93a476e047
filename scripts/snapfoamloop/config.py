# SPDX-License-Identifier: GPL-3.0-or-later
"""system/velocityLoop: the velocity schedule and the coupling settings.

Every entry is required (no defaults hidden in the driver), an unknown entry
is refused (a typo must not be ignored), and every value is range-checked;
each error names the dictionary and the key. The entries and their meaning:
cases/aileron/system/velocityLoop and docs/reliability.md ("Driver inputs")."""
import difflib
import glob
import hashlib
import json
import math
import os

from . import foamdict

# Upper bounds that keep a typo from starting a loop that never ends
UMAX_LIMIT = 150.0          # m/s: far above the wind tunnel's 30 m/s, still incompressible-ish
MAX_VELOCITIES = 1000       # velocities in one schedule
MAX_FIXED_POINT = 100       # flow solves at one velocity
MAX_LOAD_INCREMENTS = 10000     # shellStep fails beyond (its continuation step cap)
MAX_NP = 256
MAX_REMESHES = 100          # fresh meshes per velocity (scheme movingMesh)
MAX_COLUMNS = 1000          # IQN-ILS secant pairs (it keeps at most one per coordinate anyway)
# The accelerators of the shell update (src/shell/coupling/FixedPointAccelerator.hpp),
# the same for fixedPoint (apps/shellCouplingUpdate) and movingMesh (apps/shellSimpleFoam)
ACCELERATORS = ("constant", "aitken", "IQN-ILS")

KEYS = ("Umax", "step", "fineStep", "fineUp", "fineDown", "schedule", "snapResolution", "foldGuidance", "scheme", "accelerator", "maxColumns", "initialRelaxation",
        "fixedPointTolerance", "maxFixedPointIterations", "stallWindow", "loadIncrements",
        "minimiser", "np", "meshLevel", "maxRemeshes", "lagSnaps")

REMOVED = {
    "snapDistance": "it was removed: shellStep decides a snap by following the equilibrium path "
                    "of the step's load increments (step.json 'snapped'), not by the size of a jump; "
                    "delete the entry",
}

# The files of a case whose content changes a result of the loop (the
# resume fingerprint; system/decomposeParDict is written by the driver and
# np may change, system/meshLevel is written from meshLevel).
INPUT_FILES = ("constant/shellProperties", "constant/transportProperties", "constant/turbulenceProperties",
               "constant/momentumTransport", "system/controlDict", "system/fvSchemes", "system/fvSchemes.safe",
               "system/fvSolution", "system/fvSolution.safe", "system/blockMeshDict",
               "system/snappyHexMeshDict", "system/snappyHexMeshDict.safe", "system/flowConditions",
               "constant/dynamicMeshDict", "system/shellCoupling")
INPUT_FOLDERS = ("system/meshLevels", "0.orig")


def sha256_file(path):
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 16), b""):
            h.update(chunk)
    return h.hexdigest()


class LoopConfig:
    def __init__(self, case):
        self.case = os.path.abspath(case)
        path = os.path.join(self.case, "system", "velocityLoop")
        if not os.path.isfile(path):
            raise foamdict.DictError(f"missing {path} (the loop's dictionary)")
        raw = foamdict.read(path)
        self.path = path
        self.raw = raw
        for key in raw:
            if key in REMOVED:
                raise foamdict.DictError(f"{path}: entry '{key}': {REMOVED[key]}")
            if key not in KEYS:
                near = difflib.get_close_matches(key, KEYS, n=1)
                hint = f" (did you mean '{near[0]}'?)" if near else f" (known entries: {', '.join(KEYS)})"
                raise foamdict.DictError(f"{path}: unknown entry '{key}'{hint}")
        e = foamdict.Entries(raw, path)
        self.Umax = e.number("Umax", positive=True, maximum=UMAX_LIMIT)
        self.step = e.number("step", positive=True)
        if self.step > self.Umax:
            raise foamdict.DictError(f"{path}: entry 'step' = {self.step} must not exceed Umax = {self.Umax}")
        self.fineStep = e.number("fineStep", positive=True)
        if self.fineStep > self.step:
            raise foamdict.DictError(f"{path}: entry 'fineStep' = {self.fineStep} must not exceed "
                                     f"step = {self.step}")
        self.fineUp = self._range(e, "fineUp")
        self.fineDown = self._range(e, "fineDown")
        n = self._count()
        if n > MAX_VELOCITIES:
            raise foamdict.DictError(f"{path}: entries 'step' / 'fineStep' give {n} velocities "
                                     f"(more than {MAX_VELOCITIES})")
        # uniform: the list of schedule(); adaptive: steps shortened near the
        # predicted fold and a snap bisected to snapResolution (snapfoamloop/schedule.py)
        self.schedule_kind = e.word("schedule", ("uniform", "adaptive"))
        if self.schedule_kind == "adaptive":
            self.snapResolution = e.number("snapResolution", positive=True)
            if self.snapResolution > self.fineStep:
                raise foamdict.DictError(f"{path}: entry 'snapResolution' = {self.snapResolution} must not "
                                         f"exceed fineStep = {self.fineStep} (it is the finest bisection step)")
            # the step is at most foldGuidance x the distance to the predicted fold (0: no guidance)
            self.foldGuidance = e.number("foldGuidance", minimum=0.0, maximum=1.0)
        else:
            for key in ("snapResolution", "foldGuidance"):
                if key in raw:
                    raise foamdict.DictError(f"{path}: entry '{key}' is used only by 'schedule adaptive' "
                                             "(the uniform schedule's snaps are bracketed by its steps); delete it")
            self.snapResolution = self.foldGuidance = None
        self.scheme = e.word("scheme", ("lagged", "fixedPoint", "movingMesh"))
        # lagged only, optional: what a lagged step that snaps does. resolve (the default): that
        # velocity is solved again on the new shape to the consistent state (a snap then stands
        # only if the consistent state is on the other branch); follow: the paper's staggered
        # scheme left to itself, the snapped shape is the state and the next velocity's flow is
        # solved around it (so a snap the flow of the new shape cannot hold shows as a snap back)
        if e.has("lagSnaps") and self.scheme != "lagged":
            raise foamdict.DictError(f"{path}: entry 'lagSnaps' is used only by 'scheme lagged'; delete it")
        self.lagSnaps = e.word("lagSnaps", ("resolve", "follow")) if e.has("lagSnaps") else "resolve"
        self.accelerator = e.word("accelerator", ACCELERATORS)
        self.maxColumns = e.integer("maxColumns", minimum=1, maximum=MAX_COLUMNS)
        self.relaxation = e.number("initialRelaxation", positive=True, maximum=1.0)
        self.tolerance = e.number("fixedPointTolerance", positive=True, maximum=10.0)
        self.maxFixedPoint = e.integer("maxFixedPointIterations", minimum=1, maximum=MAX_FIXED_POINT)
        self.stallWindow = e.integer("stallWindow", minimum=1, maximum=MAX_FIXED_POINT)
        if self.stallWindow >= self.maxFixedPoint:
            raise foamdict.DictError(f"{path}: entry 'stallWindow' = {self.stallWindow} must be below "
                                     f"maxFixedPointIterations = {self.maxFixedPoint}")
        self.loadIncrements = e.integer("loadIncrements", minimum=1, maximum=MAX_LOAD_INCREMENTS)
        self.np = e.integer("np", minimum=1, maximum=MAX_NP)
        self.meshLevel = e.word("meshLevel")
        levels = os.path.join(self.case, "system", "meshLevels")
        if not os.path.isfile(os.path.join(levels, self.meshLevel)) or "/" in self.meshLevel:
            have = sorted(os.listdir(levels)) if os.path.isdir(levels) else []
            raise foamdict.DictError(f"{path}: entry 'meshLevel' = {self.meshLevel}: no file "
                                     f"{os.path.join(levels, self.meshLevel)} (have: {', '.join(have) or 'none'})")
        self.minimiser = e.word("minimiser", ("newton", "lbfgs"))
        self.maxRemeshes = e.integer("maxRemeshes", minimum=0, maximum=MAX_REMESHES)
        if self.scheme == "movingMesh":
            for rel in ("system/shellCoupling", "constant/dynamicMeshDict", "0.orig/pointDisplacement"):
                if not os.path.isfile(os.path.join(self.case, rel)):
                    raise foamdict.DictError(f"{path}: scheme movingMesh needs {os.path.join(self.case, rel)} "
                                             "(the coupled solver's settings, mesh motion and point displacement; "
                                             "see cases/aileron)")

    def _range(self, e, key):
        lo, hi = e.numbers(key, 2)
        if not 0 <= lo <= hi <= self.Umax:
            raise foamdict.DictError(f"{self.path}: entry '{key}' = ({lo:g} {hi:g}) must satisfy "
                                     f"0 <= low <= high <= Umax = {self.Umax:g}")
        return [lo, hi]

    def _count(self):
        """An upper bound of the schedule's length, before building it."""
        coarse = math.ceil(self.Umax / self.step) + 1
        fine = math.ceil((self.fineUp[1] - self.fineUp[0] + self.fineDown[1] - self.fineDown[0])
                         / self.fineStep) + 2
        return 2 * coarse + fine

    # -- resume ------------------------------------------------------------------
    def fingerprint(self):
        """{input: sha256} of everything that changes a result (np may change).
        A missing optional file is recorded as absent: adding one later is a change."""
        keep = {k: v for k, v in self.raw.items() if k != "np"}
        out = {"system/velocityLoop (all entries but np)":
               hashlib.sha256(json.dumps(keep, sort_keys=True).encode()).hexdigest()}
        for rel in INPUT_FILES:
            full = os.path.join(self.case, rel)
            out[rel] = sha256_file(full) if os.path.isfile(full) else "absent"
        for folder in INPUT_FOLDERS:
            for full in sorted(glob.glob(os.path.join(glob.escape(os.path.join(self.case, folder)), "*"))):
                if os.path.isfile(full):
                    out[os.path.relpath(full, self.case)] = sha256_file(full)
        return out

    @staticmethod
    def changed_inputs(recorded, now):
        """The inputs whose hash differs (or that appeared or went away)."""
        if not isinstance(recorded, dict):
            return ["(the record has no per-file fingerprint: it was written by an older driver)"]
        return sorted(k for k in set(recorded) | set(now) if recorded.get(k, "absent") != now.get(k, "absent"))

    # -- schedule ------------------------------------------------------------------
    def schedule(self):
        """[(U, direction)], up 0 -> Umax then down to 0, fine steps inside
        the fine ranges (where the snaps are expected), U = 0 excluded on the
        way up (the unloaded state is exact) and included at the end."""
        def ramp(lo, hi, fine):
            out, U = [], lo
            while U < hi - 1e-9:
                h = self.fineStep if fine[0] - 1e-9 <= U < fine[1] - 1e-9 else self.step
                U = min(hi, U + h)
                out.append(round(U, 10))
            return out

        up = ramp(0.0, self.Umax, self.fineUp)
        down = [self.Umax - u for u in ramp(0.0, self.Umax, [self.Umax - self.fineDown[1], self.Umax - self.fineDown[0]])]
        return [(u, "up") for u in up] + [(round(max(u, 0.0), 10), "down") for u in down]
