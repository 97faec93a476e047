# SPDX-License-Identifier: GPL-3.0-or-later
"""Settings from an error budget (issue 11): the measured tables of
docs/benchmarks/ turned into an error model of the velocity loop, and the
cheapest settings whose predicted errors fit a case's system/accuracy.

The knobs and where their errors and costs come from (all measured on this
machine, 2 cores; docs/benchmarks.md names the runs):
- mesh level (coarse, medium, fine): meshStudy.json, the largest error over
  the velocities (Tables._mesh_errors says how each is estimated: against the
  Richardson extrapolation where the three levels are in the asymptotic range,
  else the difference from the finest plus the finest two's). Cost: solver
  CPU per consistent solve against coarse, mean over the velocities.
- coupling (scheme and fixedPointTolerance): the reproducibility of one
  consistent state. movingMesh: couplingTolerance.json (bench/couplingTolerance.py:
  two histories of the same state at 15/25/35 m/s for each tolerance), and at
  every tolerance the loop-record comparison (meshStudy.json coarseAgainstLoopRecord:
  fresh mesh and uniform start against the loop's moved mesh and mapped start,
  measured at 0.05; a spread between meshes, which tightening does not shrink),
  the larger; without couplingTolerance.json, 1e-3 has only the drag spread at the
  residual floor (docs/benchmarks.md, "The residual floor of the moving mesh")
  and lift and forces unknown. The spread is the mesh's (it does not shrink
  with the tolerance), so a level with its own measurement ("medium:0.05")
  uses it; the others take the coarse level's. Cost: flow iterations
  against 0.05; fixedPoint
  at 0.05: the remeshing noise, +-4% in drag (docs/results.md section 3), lift
  and forces at least movingMesh's. Cost against movingMesh 0.05: the loop
  wall ratio (loops/compareLoops.json) and the iteration ratio at 1e-4.
- stopping rule of each solve (shellForces window, tolerance): stoppingRule.json,
  the worst error over drag, lift, F_q at 15/25/35 m/s against the settled
  value, and the iterations against the case's rule (from a uniform start).
- Airy order: the tip-load thresholds against order 20 (docs/benchmarks.md,
  "Accuracy against cost"; the build cost is milliseconds at every order).
- velocity schedule and velocity step: the snap velocity's bracket. uniform:
  half the largest step (the bracket's midpoint); adaptive: half
  snapResolution; plus half the relative error of the generalised forces
  times Umax (a fold velocity scales as sqrt(F/c)). The step (step and
  fineStep together, the case's scaled by STEP_SCALES: never larger than the
  measured loop's, whose robustness at larger steps is not measured) sets the
  number of velocities of either schedule. velocitySchedule.json (bench/
  velocitySchedule.py, the snapping test case) checks the bracket model: a
  snap independent of the path of steps to it is inside every bracket, so
  half a bracket bounds the midpoint's error; where a measured bracket
  misses the reference's, the distance is added to the bar (0 today). Cost:
  the schedule's velocities (plus, for adaptive, the bisection of two snaps,
  log2(step / snapResolution) solves each, an upper estimate: a loop without
  a snap bisects nothing), each at the measured loop's cost per velocity
  times (step / the measured loop's step)^a, a fitted over the uniform rows of
  the same table (a smaller step starts each velocity closer to its state).

Errors of independent sources are added (a bound, not a root sum of squares).
None is an unknown: a budget that needs it is not met."""
import functools
import itertools
import json
import math
import os
import re
import types

from . import foamdict

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
BENCH = os.path.join(ROOT, "docs", "benchmarks")

QUANTITIES = ("drag", "lift", "generalisedForces")
FORCE_KEY = {"drag": "drag", "lift": "lift", "generalisedForces": "F_q1"}  # F_q1: the largest generalised force
LEVELS = ("coarse", "medium", "fine")

# Measured in text, not in a json (sources in the module docstring)
FIXED_POINT_DRAG_NOISE = 0.04          # docs/results.md section 3: remeshing noise of the fixed point
MOVING_MESH_FLOOR_DRAG = 0.0008        # docs/benchmarks.md, residual floor: drag over the last 8 updates
MOVING_MESH_FLOOR_COST = 321.0 / 186.0  # same run: iterations at tolerance 1e-4 against 0.05, 20 m/s
# docs/benchmarks.md, "Accuracy against cost": F2, F1 at Airy order n against order 20 (paper shell)
AIRY = {2: (25.9026, 14.1526), 4: (25.8668, 14.3037), 6: (25.8691, 14.3076), 8: (25.8716, 14.3058),
        12: (25.8719, 14.3057), 20: (25.8720, 14.3057)}
ACCURACY_KEYS = ("drag", "lift", "generalisedForces", "snapVelocity", "thresholds")
STEP_SCALES = (1.0, 0.5, 0.2, 0.1)     # candidate steps: the case's step and fineStep times these
MEASURED_LOOP_STEP = 5.0               # m/s: step of the loop record loops/loop-movingMesh.json (fineStep 2.5)


class BudgetError(RuntimeError):
    pass


def _load(name):
    path = os.path.join(BENCH, name)
    if not os.path.isfile(path):
        raise BudgetError(f"the measured table {path} is missing (docs/benchmarks.md says which run makes it)")
    with open(path) as f:
        return json.load(f)


class Tables:
    """The measured tables, read once."""

    def __init__(self):
        mesh = _load("meshStudy.json")
        self.mesh_errors, self.mesh_notes = self._mesh_errors(mesh)
        self.mesh_cost = self._mesh_cost(mesh)
        tolerance = _load("couplingTolerance.json") if os.path.isfile(os.path.join(BENCH, "couplingTolerance.json")) \
            else None
        loops = _load(os.path.join("loops", "compareLoops.json"))
        self.coupling = self._coupling(mesh, loops, tolerance)
        # a level's own reproducibility at tolerance 0.05 where measured ({level: {quantity: e}})
        self.level_noise = {}
        for key, sm in ((tolerance or {}).get("summary") or {}).items():
            if ":" in key and key.endswith(":0.05"):
                self.level_noise[key.split(":")[0]] = {q: sm[f"{FORCE_KEY[q]}_reproMax"] for q in QUANTITIES}
        self.stopping = self._stopping(_load("stoppingRule.json"))
        # the moving-mesh loop (coarse, np 2, quiet machine): its wall time over its velocities
        velocities = _load(os.path.join("loops", "loop-movingMesh.json"))["steps"]
        self.loop_wall_per_velocity = loops["totals"]["movingMesh"]["wall_s"] / velocities
        self.bracket_miss, self.step_cost_exponent, self.schedule_notes = \
            self._schedule(_load("velocitySchedule.json"))

    @staticmethod
    def _schedule(vs):
        """(how far the reference's snap brackets lie outside another
        schedule's, at most, in m/s; the exponent a of the cost per velocity
        against the step; notes) from the velocity-schedule study."""
        rows = [r for r in vs["rows"] if r.get("finished")]
        ref = next((r for r in rows if r["variant"] == vs["reference"]), None)
        if ref is None:
            raise BudgetError(f"velocitySchedule.json: no finished reference schedule {vs['reference']}")
        miss = 0.0
        for r in rows:
            for key in ("snapThroughBracket", "snapBackBracket"):
                lo, hi = sorted(r[key])
                rlo, rhi = sorted(ref[key])
                miss = max(miss, lo - rlo, rhi - hi)
        # cost per velocity of the uniform schedules: wall / steps against the step h, a log-log fit
        pts = [(math.log(float(r["variant"].split("-")[1])), math.log(r["wall_s"] / r["steps"]))
               for r in rows if r["variant"].startswith("uniform-") and r.get("steps")]
        a = 0.0
        if len(pts) >= 2:
            mx = sum(x for x, _ in pts) / len(pts)
            my = sum(y for _, y in pts) / len(pts)
            a = sum((x - mx) * (y - my) for x, y in pts) / sum((x - mx) ** 2 for x, _ in pts)
        a = max(a, 0.0)   # never a smaller step dearer per velocity than the measured one (not measured)
        notes = (f"velocitySchedule.json: every bracket within {miss:g} m/s of the reference's; cost per velocity "
                 f"~ step^{a:.2f} over {len(pts)} uniform schedules")
        return max(miss, 0.0), a, notes

    @staticmethod
    def _mesh_errors(mesh):
        """{level: {quantity: largest relative error over the velocities}} and the notes.
        Three converged levels in the asymptotic range (monotone, observed order p >= 1):
        each level against the Richardson extrapolation (and against the p = 2 one where p
        is above the formal order: the larger). Otherwise (p < 1, oscillatory, divergent:
        an extrapolation would not be trustworthy) each level's difference from the
        finest plus the finest two's difference (the finest's own error taken as that).
        Two levels only: the coarser one's difference from the finer. A level
        coarser than the three of the analysis (coarse, where xfine was run) is
        judged the same way against them."""
        value = {(s["level"], s["U"]): s for s in mesh["solves"]
                 if s.get("variant", "kEpsilon") == "kEpsilon" and s.get("converged")}
        errors = {lv: {q: None for q in QUANTITIES} for lv in LEVELS}
        notes = {lv: [] for lv in LEVELS}

        def put(lv, q, e, how):
            if lv in errors:
                errors[lv][q] = max(errors[lv][q] or 0.0, e)
                notes[lv].append(f"{q} at {how}")
        for a in mesh["analysis"]:
            q = next((k for k, v in FORCE_KEY.items() if v == a["quantity"]), None)
            if q is None:
                continue
            levels = a["levels"].split("/")  # finest first
            U = a["U"]
            # every solved level, also one coarser than the three the analysis used
            # (xfine at a velocity makes coarse the fourth)
            solved = levels + [lv for lv in LEVELS if lv not in levels and (lv, U) in value]
            vals = {lv: _force(value.get((lv, U)), a["quantity"]) for lv in solved}
            if len(levels) >= 3 and a.get("kind") == "monotone" and (a.get("p") or 0) >= 1.0:
                for lv in solved:
                    if vals[lv] is None:
                        continue
                    e = abs(vals[lv] / a["extrapolated"] - 1.0)
                    if a.get("aboveFormalOrder") and a.get("extrapolatedLimited"):
                        e = max(e, abs(vals[lv] / a["extrapolatedLimited"] - 1.0))
                    put(lv, q, e, f"{U:g} m/s: {e:.2%} against the extrapolation (p {a['p']:.2f})")
            elif len(levels) >= 3 and a.get("relDiffFinestTwo") is not None:
                finest, d = vals[levels[0]], abs(a["relDiffFinestTwo"])
                for lv in solved:
                    if vals[lv] is None or finest is None:
                        continue
                    e = abs(vals[lv] / finest - 1.0) + d
                    put(lv, q, e, f"{U:g} m/s: {e:.2%} ({a.get('kind')}"
                                  + (f", p {a['p']:.2f}" if a.get("p") is not None else "")
                                  + f": difference from {levels[0]} + the finest two's {d:.2%})")
            elif a.get("relDiffFinestTwo") is not None and len(levels) >= 2:
                e = abs(a["relDiffFinestTwo"])
                put(levels[1], q, e, f"{U:g} m/s: {e:.2%} against {levels[0]}")
        return errors, notes

    @staticmethod
    def _mesh_cost(mesh):
        cpu = {}
        for s in mesh["solves"]:
            if s.get("variant", "kEpsilon") == "kEpsilon" and s.get("converged") and s.get("solverCPU_s"):
                cpu.setdefault(s["level"], {})[s["U"]] = s["solverCPU_s"]
        base = cpu["coarse"]
        out = {}
        for lv, by_U in cpu.items():
            ratios = [t / base[U] for U, t in by_U.items() if U in base]
            if ratios:
                out[lv] = sum(ratios) / len(ratios)
        return out

    @staticmethod
    def _coupling(mesh, loops, tolerance=None):
        diff = {q: max(abs(c[f"{FORCE_KEY[q]}_relDiff"]) for c in mesh["coarseAgainstLoopRecord"])
                for q in QUANTITIES}
        wall = loops["totals"]
        out = {
            ("movingMesh", 0.05): {"errors": dict(diff), "cost": 1.0},
            ("movingMesh", 1e-3): {"errors": {"drag": MOVING_MESH_FLOOR_DRAG, "lift": None, "generalisedForces": None},
                                    "cost": MOVING_MESH_FLOOR_COST},
        }
        if tolerance:
            # two histories of each state at each tolerance (bench/couplingTolerance.py): the larger of
            # that and the loop-record comparison. The loop record was run at 0.05 only, but what it
            # measures (the loop's moved mesh and mapped start against a fresh mesh) is a spread
            # between meshes, which the two-histories study shows does not shrink with the tolerance
            # (2.4% in drag at 0.05, 2.2% at 1e-3): so it bounds every tolerance, not 0.05 alone.
            summary = tolerance["summary"]
            base = summary.get("0.05", {}).get("meanIterations")
            for key, sm in summary.items():
                if ":" in key:
                    continue  # another level's (level_noise)
                tol = float(key)
                errors = {q: sm[f"{FORCE_KEY[q]}_reproMax"] for q in QUANTITIES}
                errors = {q: max(errors[q], diff[q]) for q in QUANTITIES}
                cost = sm["meanIterations"] / base if base else None
                out[("movingMesh", tol)] = {"errors": errors, "cost": 1.0 if tol == 0.05 else cost}
        mm = out[("movingMesh", 0.05)]["errors"]
        out[("fixedPoint", 0.05)] = {
            "errors": {"drag": max(FIXED_POINT_DRAG_NOISE, mm["drag"]), "lift": mm["lift"],
                       "generalisedForces": max(mm["generalisedForces"], FIXED_POINT_DRAG_NOISE)},
            "cost": wall["fixedPoint"]["wall_s"] / wall["movingMesh"]["wall_s"]}
        return out

    @staticmethod
    def _stopping(sr):
        default = next(r for r in sr["rules"] if r["rule"].startswith("case default"))
        base = sum(default[f"U{int(U)}_stop"] for U in sr["velocities"])
        out = {}
        for r in sr["rules"]:
            if not r["rule"].startswith("window"):
                continue
            parts = r["rule"].replace(",", "").split()  # window 30 tol 0.002
            stops = [r[f"U{int(U)}_stop"] for U in sr["velocities"]]
            out[(int(parts[1]), float(parts[3]))] = {"error": r["maxErr_pct"] / 100.0, "cost": sum(stops) / base}
        return out


def _force(solve, key):
    """drag, lift or F_q<j> of a meshStudy solve (F_q: the list of generalised forces)."""
    if not solve:
        return None
    if key.startswith("F_q") and key[3:].isdigit():
        forces = solve.get("F_q") or solve.get("forces")
        j = int(key[3:]) - 1
        return forces[j] if forces and j < len(forces) else None
    return solve.get(key)


def read_accuracy(case):
    """system/accuracy: every entry required (a positive number; a large one
    means 'no requirement')."""
    path = os.path.join(case, "system", "accuracy")
    if not os.path.isfile(path):
        return None
    raw = foamdict.read(path)
    for key in raw:
        if key not in ACCURACY_KEYS:
            raise foamdict.DictError(f"{path}: unknown entry '{key}' (known entries: {', '.join(ACCURACY_KEYS)})")
    e = foamdict.Entries(raw, path)
    return {k: e.number(k, positive=True) for k in ACCURACY_KEYS}


def _add(*errors):
    return None if any(x is None for x in errors) else sum(errors)


def predict(tables, settings):
    """Predicted errors and wall time of the loop with these settings
    (dict: meshLevel, scheme, fixedPointTolerance, window, tolerance,
    airyOrder, schedule, step, fineStep, snapResolution, Umax, velocities)."""
    level = settings["meshLevel"]
    coupling = tables.coupling.get((settings["scheme"], settings["fixedPointTolerance"]))
    if coupling is None:  # an unmeasured tolerance: the measured one just looser, else unknown
        looser = [t for (s, t) in tables.coupling if s == settings["scheme"] and t >= settings["fixedPointTolerance"]]
        coupling = tables.coupling[(settings["scheme"], min(looser))] if looser else \
            {"errors": {q: None for q in QUANTITIES}, "cost": None}
    stop = tables.stopping.get((settings["window"], settings["tolerance"]))
    stop_error = stop["error"] if stop else None
    errors = {}
    own = tables.level_noise.get(level)
    for q in QUANTITIES:
        noise = coupling["errors"][q]
        if own and settings["scheme"] == "movingMesh" and noise is not None:
            # the spread is the mesh's, not the tolerance's (bench/couplingTolerance.py): a level
            # with its own measurement uses it at every tolerance
            noise = own[q]
        errors[q] = _add(tables.mesh_errors.get(level, {}).get(q), noise, stop_error)
    F = errors["generalisedForces"]
    half_bracket = 0.5 * (settings["snapResolution"] if settings["schedule"] == "adaptive"
                          else max(settings["fineStep"], settings["step"]))
    errors["snapVelocity"] = None if F is None else 0.5 * F * settings["Umax"] + half_bracket + tables.bracket_miss
    order = settings["airyOrder"]
    ref = AIRY[20]
    near = max((o for o in AIRY if o <= order), default=None)
    errors["thresholds"] = None if near is None else max(abs(AIRY[near][0] / ref[0] - 1),
                                                          abs(AIRY[near][1] / ref[1] - 1))
    cost = [tables.mesh_cost.get(level), coupling["cost"], stop["cost"] if stop else None,
            (settings["step"] / MEASURED_LOOP_STEP) ** tables.step_cost_exponent]
    velocities = velocity_count(settings)
    if settings["schedule"] == "adaptive":
        velocities += 2 * math.ceil(math.log2(max(settings["step"], settings["fineStep"])
                                              / settings["snapResolution"]))
    wall = None
    if all(c is not None for c in cost):
        wall = tables.loop_wall_per_velocity * velocities * math.prod(cost)
    return {"errors": errors, "wall_s": wall}


def velocity_count(settings):
    """Velocities of the loop's schedule with these step, fineStep, Umax,
    fineUp and fineDown (LoopConfig.schedule itself); settings without the
    ranges: their 'velocities'."""
    if "fineUp" not in settings:
        return settings["velocities"]
    return _velocity_count(settings["step"], settings["fineStep"], settings["Umax"], tuple(settings["fineUp"]),
                           tuple(settings["fineDown"]))


@functools.lru_cache(maxsize=None)
def _velocity_count(step, fineStep, Umax, fineUp, fineDown):
    # a choice predicts thousands of candidates with a few schedules
    from .config import LoopConfig
    ns = types.SimpleNamespace(step=step, fineStep=fineStep, Umax=Umax, fineUp=list(fineUp), fineDown=list(fineDown))
    return len(LoopConfig.schedule(ns))


def _round_step(v):
    return float(f"{v:.3g}")


def candidates(tables, base):
    """Every combination of the measured settings, on top of the case's `base`."""
    levels = [lv for lv in LEVELS if lv in tables.mesh_cost]
    rules = sorted(tables.stopping)
    orders = [o for o in AIRY if 4 <= o <= 12]
    schedules = [("uniform", None), ("adaptive", 0.5), ("adaptive", 0.25), ("adaptive", 0.125)]
    steps = [(_round_step(base["step"] * f), _round_step(base["fineStep"] * f)) for f in STEP_SCALES]
    for lv, coupling, rule, order, (kind, res), (step, fine) in itertools.product(
            levels, sorted(tables.coupling), rules, orders, schedules, steps):
        s = dict(base, meshLevel=lv, scheme=coupling[0], fixedPointTolerance=coupling[1], window=rule[0],
                 tolerance=rule[1], airyOrder=order, schedule=kind, step=step, fineStep=fine)
        if kind == "adaptive":
            if res > fine:
                continue   # a bracket no finer than the step: the uniform schedule's
            s["snapResolution"] = res
        yield s


KEEP_MARGIN = 0.10  # a present setting is kept unless another one saves more than this fraction


def choose(tables, budget, base):
    """The cheapest measured settings whose predicted errors fit the budget:
    (settings, prediction, unmet). Among those within KEEP_MARGIN of the
    cheapest, the one with the fewest changes from `base` (a saving inside
    the spread of the measured costs is not worth a change, nor a new key of
    the stored flow solves). When no setting fits, unmet names the quantities
    and the settings are the closest: fewest unmet, then the smallest excess."""
    fits, fallback = [], None
    for s in candidates(tables, base):
        p = predict(tables, s)
        if p["wall_s"] is None:
            continue
        unmet = [k for k in ACCURACY_KEYS if p["errors"][k] is None or p["errors"][k] > budget[k]]
        if not unmet:
            fits.append((s, p))
        else:
            excess = sum((p["errors"][k] / budget[k]) if p["errors"][k] is not None else 1e9 for k in unmet)
            key = (len(unmet), excess, p["wall_s"])
            if fallback is None or key < fallback[0]:
                fallback = (key, (s, p, unmet))
    if fits:
        cheapest = min(p["wall_s"] for _, p in fits)
        near = [(s, p) for s, p in fits if p["wall_s"] <= cheapest * (1 + KEEP_MARGIN)]
        s, p = min(near, key=lambda sp: (changes(base, sp[0]), sp[1]["wall_s"]))
        return s, p, []
    return fallback[1]


KNOBS = ("meshLevel", "scheme", "fixedPointTolerance", "window", "tolerance", "airyOrder", "schedule",
         "snapResolution", "step", "fineStep")


def changes(a, b):
    return sum(1 for k in KNOBS if a.get(k) != b.get(k))


# -- the case's settings ---------------------------------------------------------
SHELL_FORCES_BLOCK = re.compile(r"(\bshellForces\s*\{)([^{}]*)(\})")
AIRY_ORDER = re.compile(r"(\bairyOrder\s+)(\d+)(\s*;)")


def _entry(block, key):
    m = re.search(rf"\b{key}\s+([^;\s]+)\s*;", block)
    return m.group(1) if m else None


def case_settings(case):
    """The settings the error model needs, as the case has them now."""
    from .config import LoopConfig
    cfg = LoopConfig(case)
    with open(os.path.join(case, "system", "controlDict")) as f:
        m = SHELL_FORCES_BLOCK.search(f.read())
    if not m:
        raise BudgetError(f"{case}/system/controlDict: no shellForces {{ }} block (the stopping rule)")
    window, tolerance = _entry(m.group(2), "window"), _entry(m.group(2), "tolerance")
    with open(os.path.join(case, "constant", "shellProperties")) as f:
        a = AIRY_ORDER.search(f.read())
    if window is None or tolerance is None or a is None:
        raise BudgetError(f"{case}: no shellForces window/tolerance in system/controlDict or no airyOrder in "
                          "constant/shellProperties")
    return {"meshLevel": cfg.meshLevel, "scheme": cfg.scheme, "fixedPointTolerance": cfg.tolerance,
            "window": int(window), "tolerance": float(tolerance), "airyOrder": int(a.group(2)),
            "schedule": cfg.schedule_kind, "snapResolution": cfg.snapResolution,
            "foldGuidance": cfg.foldGuidance, "step": cfg.step, "fineStep": cfg.fineStep,
            "Umax": cfg.Umax, "fineUp": list(cfg.fineUp), "fineDown": list(cfg.fineDown),
            "velocities": len(cfg.schedule())}


def _set(text, key, value, path):
    new, n = re.subn(rf"^(\s*{key}\s+)[^;]*;", lambda m: f"{m.group(1)}{value};", text, count=1, flags=re.M)
    if n != 1:
        if key in ("snapResolution", "foldGuidance"):
            anchor = re.search(r"^schedule\s[^\n]*\n", new, flags=re.M)
            if anchor:
                return new[:anchor.end()] + f"{key} {value};\n" + new[anchor.end():]
        raise BudgetError(f"{path}: no entry '{key}' to set")
    return new


def _drop(text, key):
    return re.sub(rf"^\s*{key}\s[^;\n]*;[^\n]*\n", "", text, flags=re.M)


def apply(case, s):
    """Write the settings of s that differ from the case's into system/velocityLoop
    (meshLevel, scheme, fixedPointTolerance, schedule, snapResolution,
    foldGuidance, step, fineStep), the shellForces block of system/controlDict (window,
    tolerance) and constant/shellProperties (airyOrder). An unchanged file is
    not touched (system/controlDict is part of the stored flow solves' key)."""
    now = case_settings(case)
    diff = {k for k in KNOBS + ("foldGuidance",) if s.get(k) != now.get(k)}
    if diff & {"meshLevel", "scheme", "fixedPointTolerance", "schedule", "snapResolution", "foldGuidance", "step",
               "fineStep"}:
        path = os.path.join(case, "system", "velocityLoop")
        with open(path) as f:
            text = f.read()
        for key in ("meshLevel", "scheme", "fixedPointTolerance", "schedule", "step", "fineStep"):
            if key in diff:
                text = _set(text, key, f"{s[key]:g}" if isinstance(s[key], float) else s[key], path)
        if s["schedule"] == "adaptive":
            text = _set(text, "snapResolution", f"{s['snapResolution']:g}", path)
            text = _set(text, "foldGuidance", f"{s.get('foldGuidance') or 0:g}", path)
        else:
            text = _drop(_drop(text, "snapResolution"), "foldGuidance")
        with open(path, "w") as f:
            f.write(text)
    if diff & {"window", "tolerance"}:
        path = os.path.join(case, "system", "controlDict")
        with open(path) as f:
            text = f.read()
        m = SHELL_FORCES_BLOCK.search(text)
        block = _set(_set(m.group(2), "window", str(s["window"]), path), "tolerance", f"{s['tolerance']:g}", path)
        text = text[:m.start(2)] + block + text[m.end(2):]
        with open(path, "w") as f:
            f.write(text)
    if "airyOrder" in diff:
        path = os.path.join(case, "constant", "shellProperties")
        with open(path) as f:
            text = f.read()
        text = AIRY_ORDER.sub(lambda m: f"{m.group(1)}{s['airyOrder']}{m.group(3)}", text, count=1)
        with open(path, "w") as f:
            f.write(text)


MEASURED_CASE = os.path.join(ROOT, "cases", "aileron")
SET_UP_FILES = ("system/blockMeshDict", "system/snappyHexMeshDict", "system/flowConditions", "system/fvSchemes",
                "system/fvSolution", "constant/transportProperties", "constant/turbulenceProperties")


def tables_apply(case):
    """(True, '') when the case has the flow set-up and shell geometry the
    tables were measured on (cases/aileron's); else (False, what differs)."""
    from .aerostore import shell_geometry_key
    from .config import sha256_file
    differ = []
    for rel in SET_UP_FILES:
        a, b = os.path.join(case, rel), os.path.join(MEASURED_CASE, rel)
        if (os.path.isfile(a), os.path.isfile(b)) != (True, True) or sha256_file(a) != sha256_file(b):
            differ.append(rel)
    a, b = os.path.join(case, "constant", "shellProperties"), os.path.join(MEASURED_CASE, "constant", "shellProperties")
    if not os.path.isfile(a) or shell_geometry_key(a) != shell_geometry_key(b):
        differ.append("constant/shellProperties (geometry)")
    return (not differ), ", ".join(differ)


# --- modelling errors: what the numerical error bars do not cover --------------
# Measured, not estimated: each comes from a stored study (the source is named in the
# output), and none is added to the numerical bars (they are errors of the model, not
# of its solution: a user decides which model to trust, the bars say how well it is
# solved).
ANSATZ_STUDY = os.path.join(ROOT, "docs", "model", "ansatz-legendre.csv")
CONVERGED_LOOP = "docs/model.md 8.3 (docs/model/convergedLoop-legendre12.csv)"


def _ansatz_signature(terms):
    """The set {(i, j)} such that the case's kinematics span x^2 x^i y^j, or
    None when the terms are not of that form (root coordinates, x^a with a < 2,
    a span that is not a down-set, so no study row can have it). A Legendre
    term x^2 P_i(2x/Lx-1) P_j(2y/Ly) spans the same space as x^2 x^i y^j together
    with the lower terms, so a down-set of (i, j) (j' of j's parity) is one space
    in either basis."""
    sig = set()
    for t in terms:
        if t.a < 2:
            return None
        if t.n == 0 and t.m == 0:
            i, j = t.a - 2, t.b
        elif t.a == 2 and t.b == 0:
            i, j = t.n, t.m
        else:
            return None
        sig.add((i, j))
    for i, j in sig:
        for i2 in range(i + 1):
            for j2 in range(j % 2, j + 1, 2):
                if (i2, j2) not in sig:
                    return None
    return frozenset(sig)


def _study_signature(text):
    """'p0_0 p1_0 p0_2' -> {(0, 0), (1, 0), (0, 2)}."""
    out = set()
    for word in text.split():
        m = re.fullmatch(r"p(\d+)_(\d+)", word)
        if not m:
            return None
        out.add((int(m.group(1)), int(m.group(2))))
    return frozenset(out)


def shape_model_error(case):
    """The truncation error of the case's kinematics (its tip-load threshold F2
    against the most converged ansatz of the Legendre study, docs/model.md 7.1),
    or the reason it is unknown."""
    import csv
    from . import kinematics
    try:
        terms, _, _ = kinematics.read(os.path.join(case, "constant", "shellProperties"))
    except (foamdict.DictError, OSError, KeyError, ValueError) as e:
        return {"error": None, "text": f"unknown: the kinematics could not be read ({e})"}
    if not os.path.isfile(ANSATZ_STUDY):
        return {"error": None, "text": f"unknown: no {os.path.relpath(ANSATZ_STUDY, ROOT)}"}
    with open(ANSATZ_STUDY) as f:
        rows = [r for r in csv.DictReader(f) if r["basis"] == "legendre" and not r["error"] and r["F2_N"]]
    finest = max(rows, key=lambda r: (int(r["degree"]), int(r["airyOrder"])))
    ref = float(finest["F2_N"])
    # the reference's own uncertainty: the change of F2 from the degree below it (same Airy order)
    below = [r for r in rows if int(r["degree"]) == int(finest["degree"]) - 1 and r["airyOrder"] == finest["airyOrder"]]
    ref_spread = abs(float(below[0]["F2_N"]) / ref - 1) if below else None
    sig = _ansatz_signature(terms)
    match = [r for r in rows if sig is not None and _study_signature(r["terms"]) == sig]
    where = (f"docs/model.md 7.1, {os.path.relpath(ANSATZ_STUDY, ROOT)}: F2 of the Legendre degree "
             f"{finest['degree']} ansatz ({finest['coordinates']} coordinates, Airy order {finest['airyOrder']}) "
             f"{ref:.4g} N" + (f", itself within {100 * ref_spread:.2g}% of degree {int(finest['degree']) - 1}"
                               if ref_spread is not None else ""))
    if not match:
        return {"error": None, "reference_N": ref,
                "text": "unknown for these kinematics (not a case of the ansatz study; run scripts/ansatzStudy.py "
                        f"to measure it); {where}"}
    row = max(match, key=lambda r: int(r["airyOrder"]))
    F2 = float(row["F2_N"])
    err = abs(F2 / ref - 1)
    text = (f"the tip-load threshold F2 of these kinematics ({row['coordinates']} coordinates) is {F2:.4g} N "
            f"against {where}: {100 * err:.3g}% off")
    if int(row["degree"]) == 3:  # the paper's three coordinates
        text += (f"; under the flow the converged ansatz snaps through at 24.5 +- 0.2 m/s where these "
                 f"kinematics open without a snap up to 35 m/s ({CONVERGED_LOOP})")
    return {"error": err, "F2_N": F2, "reference_N": ref, "text": text}


def turbulence_model_error():
    """The largest relative change of drag, lift and F_q1 at the same fixed shapes
    when kEpsilon is replaced by kOmegaSST (docs/benchmarks.md, "Flow mesh",
    turbulence model), or None with the reason."""
    try:
        ke = _load("stoppingRule.json")["settled"]
        sst = _load("turbulenceModel-kOmegaSST.json")["settled"]
    except (BudgetError, KeyError) as e:
        return {"errors": None, "text": f"unknown: {e}"}
    common = sorted(set(ke) & set(sst), key=float)
    change = {q: [sst[U][FORCE_KEY[q]] / ke[U][FORCE_KEY[q]] - 1 for U in common] for q in QUANTITIES}
    errors = {q: max(abs(c) for c in change[q]) for q in QUANTITIES}
    direction = ("always less load" if all(c < 0 for q in QUANTITIES for c in change[q]) else
                 "always more load" if all(c > 0 for q in QUANTITIES for c in change[q]) else "of either sign")
    return {"errors": errors, "velocities": [float(U) for U in common],
            "text": "kOmegaSST against kEpsilon with wall functions on the same fixed shapes (coarse "
                    f"mesh, {', '.join(common)} m/s; docs/benchmarks/turbulenceModel-kOmegaSST.json): drag "
                    f"{100 * errors['drag']:.2g}%, lift {100 * errors['lift']:.2g}%, generalised forces "
                    f"{100 * errors['generalisedForces']:.2g}%, {direction}"}


def near_wall_error(level):
    """The largest relative change of drag, lift and the largest generalised force
    at the same fixed shapes when prism layers are added on the shell (the same
    wall functions, the first cell nearer the wall: bench/wallTreatment.py,
    docs/benchmarks/wallTreatment.json), at `level` where measured, else at the
    coarsest level measured (the largest change: it shrinks with refinement)."""
    try:
        runs = [r for r in _load("wallTreatment.json")["runs"] if r.get("converged") and "F_q" in r]
    except (BudgetError, KeyError) as e:
        return {"errors": None, "text": f"unknown: {e}"}
    base = {(r["level"], r["U"]): r for r in runs if r["variant"] == "kEpsilon"}
    pairs = {}
    for r in runs:
        b = base.get((r["level"], r["U"]))
        if r["variant"] == "layers" and b:
            pairs.setdefault(r["level"], []).append((r, b))
    if not pairs:
        return {"errors": None, "text": "unknown: no pair of solves with and without prism layers"}
    used = level if level in pairs else next(lv for lv in ("coarse", "medium", "fine", "xfine") if lv in pairs)

    def change(r, b, q):
        if q == "generalisedForces":
            j = max(range(len(b["F_q"])), key=lambda k: abs(b["F_q"][k]))
            return r["F_q"][j] / b["F_q"][j] - 1
        return r[q] / b[q] - 1
    changes = {q: [change(r, b, q) for r, b in pairs[used]] for q in QUANTITIES}
    errors = {q: max(abs(c) for c in changes[q]) for q in QUANTITIES}
    direction = ("always more load with layers" if all(c > 0 for q in ("drag", "generalisedForces")
                                                       for c in changes[q]) else "of either sign")
    velocities = sorted(r["U"] for r, _ in pairs[used])
    return {"errors": errors, "level": used, "velocities": velocities,
            "text": f"prism layers on the shell (the same wall functions, the first cell nearer the wall: "
                    f"y+ mostly above 300 on coarse, 30-300 with layers) against the case's mesh, {used} level, "
                    f"{', '.join(f'{U:g}' for U in velocities)} m/s (docs/benchmarks/wallTreatment.json): drag "
                    f"{100 * errors['drag']:.2g}%, lift {100 * errors['lift']:.2g}%, generalised forces "
                    f"{100 * errors['generalisedForces']:.2g}%, {direction}"
                    + ("" if used == level else f" (not measured on {level})")}


def model_errors(case):
    """What the numerical bars do not cover, measured where it was: the shape
    model's truncation and the turbulence model; the rest named."""
    turbulence = turbulence_model_error()
    near_wall = near_wall_error(case_settings(case).get("meshLevel", "coarse"))
    applies, differ = tables_apply(case)
    if not applies:  # measured on cases/aileron: a hint for this case, not its error
        turbulence = {"errors": None, "aileron": turbulence.get("errors"),
                      "text": f"not measured for this case (its set-up differs from cases/aileron's in {differ}); "
                              f"on cases/aileron: {turbulence['text']}"}
        near_wall = {"errors": None, "aileron": near_wall.get("errors"),
                     "text": f"not measured for this case; on cases/aileron: {near_wall['text']}"}
    return {"shapeModel": shape_model_error(case), "turbulenceModel": turbulence, "nearWall": near_wall,
            "notMeasured": ["the membrane boundary conditions at the free edges (docs/model.md)",
                            "unsteadiness of the wake (a steady RANS; the kOmegaSST solve at 25 m/s oscillates)",
                            "velocities outside 15-35 m/s (the tables' range)"]}


def error_bars(case, tables=None):
    """The case's own predicted error bars (its present settings), for loop.json
    and the report: {quantity: relative error or m/s, None where unknown}."""
    ok, differ = tables_apply(case)
    if not ok:
        raise BudgetError(f"the measured tables are of cases/aileron's set-up; this case differs in {differ}")
    tables = tables or Tables()
    s = case_settings(case)
    p = predict(tables, s)
    return {"settings": s, "errors": p["errors"], "predictedWall_s": p["wall_s"],
            "meshNotes": tables.mesh_notes.get(s["meshLevel"], []), "modelErrors": model_errors(case),
            "source": "scripts/snapfoamloop/errorbudget.py on docs/benchmarks/*.json (measured on 2 cores)"}
