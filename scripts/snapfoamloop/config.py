# SPDX-License-Identifier: GPL-3.0-or-later
"""system/velocityLoop: the velocity schedule and the coupling settings."""
import hashlib
import json
import os

from . import foamdict


class LoopConfig:
    def __init__(self, case):
        self.case = os.path.abspath(case)
        path = os.path.join(self.case, "system", "velocityLoop")
        if not os.path.isfile(path):
            raise foamdict.DictError(f"missing {path} (the loop's dictionary)")
        raw = foamdict.read(path)
        e = foamdict.Entries(raw, path)
        self.raw = raw
        self.Umax = e.number("Umax", positive=True)
        self.step = e.number("step", positive=True)
        self.fineStep = e.number("fineStep", positive=True)
        self.fineUp = e.numbers("fineUp", 2)
        self.fineDown = e.numbers("fineDown", 2)
        self.scheme = e.word("scheme", ("lagged", "fixedPoint"))
        self.relaxation = e.number("initialRelaxation", positive=True)
        if self.relaxation > 1:
            raise foamdict.DictError(f"{path}: initialRelaxation must be in (0, 1]")
        self.tolerance = e.number("fixedPointTolerance", positive=True)
        self.maxFixedPoint = e.integer("maxFixedPointIterations", minimum=1)
        self.snapDistance = e.number("snapDistance", positive=True)
        self.loadIncrements = e.integer("loadIncrements", minimum=1) if e.has("loadIncrements") else 20
        self.np = e.integer("np", minimum=1)
        self.meshLevel = e.word("meshLevel", ("coarse", "medium", "fine"))
        self.minimiser = e.word("minimiser", ("newton", "lbfgs"))
        if self.fineStep > self.step:
            raise foamdict.DictError(f"{path}: fineStep must not exceed step")

    def fingerprint(self):
        """What must not change for a resume to be valid (np may)."""
        keep = {k: v for k, v in self.raw.items() if k != "np"}
        files = []
        for rel in ("constant/shellProperties",):
            with open(os.path.join(self.case, rel), "rb") as f:
                files.append(hashlib.sha256(f.read()).hexdigest())
        return hashlib.sha256(json.dumps([keep, files], sort_keys=True).encode()).hexdigest()[:16]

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
