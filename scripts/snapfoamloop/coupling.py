# SPDX-License-Identifier: GPL-3.0-or-later
"""Coupling schemes behind one interface: advance(U, q_n) -> Outcome.

FixedPoint   at every velocity, iterate shape -> flow -> shape to the
             coupled equilibrium, a fresh mesh per shape, the load relaxed
             by the accelerator of system/velocityLoop (constant, aitken or
             IQN-ILS; the plain iteration alternates between two shapes from
             ~30 m/s on).
LaggedStep   the paper's scheme: the flow at U around the previous shape q_n
             gives forces F(q_n, U), held over the step; one shell step. At a
             snap (the step jumps to another branch) that velocity is solved
             again on the new shape with the fixed point until consistent
             (lagSnaps resolve, the default), or the snapped shape is kept
             and the loop steps on from it (lagSnaps follow: the paper's
             staggered iteration left to itself).

The fixed point's shell update is shellSimpleFoam's (movingMesh): one
implementation, src/shell/coupling/ShellCouplingIteration, which this
module reaches through apps/shellCouplingUpdate after every flow solve
(Scheme.update: the start state and every pass's state and forces are
replayed, so no C++ state is kept between the solves), with the settings
of system/velocityLoop (accelerator, maxColumns, initialRelaxation,
fixedPointTolerance, loadIncrements, minimiser) read by the same reader.
It relaxes the load, not the shape, so that every iterate is an exact
equilibrium of the shell on a branch it reached along a load path. Pass
k: x_k is the equilibrium of the load L_k it carries (L_0 = grad E(x_0),
x_0 = q_n for the fixed-point scheme); the flow around x_k gives F(x_k);
the residual is r_k = |G(x_k) - x_k| in scaled coordinates, with G(x_k)
the equilibrium reached from x_k under F(x_k). The next load L_{k+1} is
the accelerator's from L_k and F(x_k) (scaled force units), and x_{k+1}
the equilibrium reached from x_k along the straight load path
L_k -> L_{k+1}. If that path meets a fold well inside the full step
F(x_k) - L_k, the step stops short of the fold (shell steps only, no flow
solve; Aitken goes on from the relaxation so applied) and the next pass
looks again with the flow around that shape: the iteration leaves a
branch only when the fold lies within reach of the full step, i.e. when
the branch cannot carry the flow's load at this velocity however the step
is relaxed (CouplingOptions foldAccept, foldApproach, maxApproach). Such a
crossing is a snap event (pass, load fraction, from, to); the accelerator
and the stall test restart on the new branch, whose residuals are the
only ones the stall test then judges.

Whether the velocity snapped is decided from the reported state, not from
the events (an iteration may snap and snap back): the state is on the
branch of q_n when the load path from its load back to the load of q_n
meets no fold and ends at q_n (same_branch).

A fixed point ends
  converged   r_k < fixedPointTolerance: reports G(x_k) and F(x_k);
  stalled     after more than stallWindow passes on the present branch, the
              best residual of the last stallWindow passes is not 10% below
              the best before them (the mesh-noise floor: every shape is
              meshed afresh), or the cap maxFixedPointIterations is reached
              that way;
  capped      maxFixedPointIterations reached while still improving;
  diverged    r_k not finite, or above 1 and 10 times the first residual
              with no snap in between (the update's rule): a CouplingError
              (the loop stops, the finished steps are kept).
A stalled or capped fixed point reports the pass with the smallest residual
(its equilibrium G(x_k) and the forces F(x_k) that made it), converged false,
and the spread (min..max) of drag, lift and the generalised forces over its
last stallWindow + 1 solves as the error bar; the loop goes on.

MovingMesh   (the default of cases/aileron) one coupled solve per
             velocity, the mesh moving with the shell (apps/shellSimpleFoam);
             see its docstring. It ends diverged by the same rule as the
             fixed point, ShellCouplingIteration's, in each run, and by
             diverging() below over all of a velocity's runs (remeshes
             included; DIVERGENCE_FACTOR, the C++ factor, which the solver's
             record carries and tests/foamCoupling/movingMeshTest.py
             compares), a CouplingError too.

The continuation in lambda = 1/2 rho U^2 (scripts/continuationStudy.py)
samples the flow at chosen shapes instead of following one branch."""
import json
import math
import os
import subprocess

UPDATE_TOOL = "shellCouplingUpdate"   # apps/: the shell update of the fixed point


def run_shell_tool(apps, name, case, args, out, keys):
    """apps/<name> -case CASE ARGS -output OUT (a shell-side tool that writes
    a JSON record): the record, with every one of `keys` in it. A tool that
    cannot run or fails, or a record that is missing or lacks a key, is a
    CouplingError naming the tool (and the output file)."""
    if os.path.exists(out):
        os.remove(out)
    tool = os.path.join(apps, name)
    try:
        p = subprocess.run([tool, "-case", case] + list(args) + ["-output", out], capture_output=True,
                           text=True, cwd=case, env=dict(os.environ, PWD=case))
    except OSError as e:
        raise CouplingError(f"cannot run {tool}: {e.strerror}") from None
    if p.returncode != 0:
        raise CouplingError(f"{name} failed:\n" + (p.stdout + p.stderr)[-2000:])
    try:
        with open(out) as f:
            record = json.load(f)
        for key in keys:
            record[key]
    except (OSError, ValueError, KeyError) as e:
        raise CouplingError(f"{name} wrote no usable {out}: {e}") from None
    return record
BRANCH_TOLERANCE = 1e-6   # scaled distance: the same equilibrium, found again by the load path


class CouplingError(RuntimeError):
    pass


STALL_IMPROVEMENT = 0.9   # the best residual must fall below 0.9 x the earlier best within stallWindow passes
DIVERGENCE_FACTOR = 10.0  # the same in src/shell/coupling/ShellCouplingIteration.hpp (CouplingOptions)


def diverging(residuals, snapped):
    """The divergence rule of ShellCouplingIteration, over updates of several
    of its runs (movingMesh remeshes: snapfoamloop/movingmesh.py): the latest
    scaled residual not finite, or above 1 and above DIVERGENCE_FACTOR times
    the first, with no snap among the updates (a new branch: the first
    residual says nothing about it)."""
    r = residuals[-1]
    if not math.isfinite(r):
        return True
    return len(residuals) >= 2 and not snapped and r > 1.0 and r > DIVERGENCE_FACTOR * residuals[0]


class Outcome:
    def __init__(self, scheme):
        self.scheme = scheme
        self.q = None
        self.flow = None          # FlowResult of the reported pass (its shape is q_flow)
        self.q_flow = None
        self.solves = []          # one dict per flow solve
        self.snapped = False
        self.snap_pass = None     # first pass whose shell step snapped, when the step is a snap
        self.consistent = False   # the reported forces belong to the reported shape (to the tolerance)
        self.converged = True     # False: a fixed point that stalled or hit its cap
        self.stalled = False
        self.end = "single"       # single | converged | stalled | capped
        self.residual = None      # scaled |G(x) - x| of the reported pass
        self.residuals = []       # of every fixed-point pass
        self.spread = None        # error bar of a non-converged fixed point
        self.residuals_branch_start = 0  # stall is judged on the residuals since the last snap
        self.snap_events = []     # every fold the relaxed load path crossed: pass, U, loadFraction, from, to
        self.coupled_end = None   # movingMesh: the solver's end (converged, capped, iterationCap, remeshCap)
        self.remeshes = None      # movingMesh: fresh meshes made because the mesh could not follow


def scaled_norm(dq, scale):
    return math.sqrt(sum((d / s) ** 2 for d, s in zip(dq, scale)))


def stalled(residuals, window):
    """No 10% improvement of the best residual within the last `window` passes."""
    if len(residuals) <= window:
        return False
    return min(residuals[-window:]) > STALL_IMPROVEMENT * min(residuals[:-window])


def spread(solves):
    def mm(values):
        return [min(values), max(values)]
    return {"solves": [s["tag"] for s in solves],
            "drag": mm([s["drag"] for s in solves]), "lift": mm([s["lift"] for s in solves]),
            "forces": [mm(list(col)) for col in zip(*[s["forces"] for s in solves])]}


class Scheme:
    """context.flow(q, U, tag) -> FlowResult; context.shell(q_from, forces) -> step dict
    (q, snapped, scale, names, converged)."""

    def __init__(self, context, config):
        self.ctx, self.cfg = context, config

    def _solve(self, out, q, U, tag, k):
        r = self.ctx.flow(q, U, tag)
        solve = {"tag": tag, "pass": k, "q": list(q), "drag": r.drag, "lift": r.lift, "forces": r.forces,
                 "iterations": r.iterations, "wall": r.wall, "attempt": r.data.get("attempt", 1),
                 "cells": r.data.get("cells"), "mapped": r.mapped, "mapReason": r.map_reason,
                 "outsidePlanform": r.outside_planform, "farFromSurface": r.far_from_surface}
        out.solves.append(solve)
        return r, solve

    def _accept(self, out, U, q_n, passes, index):
        k, x, r, step, norm = passes[index]
        out.q, out.flow, out.q_flow, out.residual = step["q"], r, list(x), norm
        # Snapped: the reported state is not on the branch of q_n (checked,
        # not inferred from the passes, which may snap and snap back).
        out.snapped = not self.same_branch(out.q, q_n)
        if out.snapped:
            out.snap_pass = out.snap_events[0]["pass"] if out.snap_events else k

    def same_branch(self, q, q_n):
        """True when the equilibrium q is on the branch of q_n: the load path
        from the load q carries back to the load q_n carries meets no fold
        and ends at q_n (the branch is the set of states connected without a
        fold; a load path that folds, or ends elsewhere, left it)."""
        back = self.ctx.shell(q, self.ctx.load_of(q_n))
        return (not back["snapped"]) and scaled_norm([a - b for a, b in zip(back["q"], q_n)],
                                                     back["scale"]) < BRANCH_TOLERANCE

    def update(self, start, history):
        """The shell update of the last pass of `history` ([{"state", "forces"}],
        the first state `start`): apps/shellCouplingUpdate replays the passes
        through ShellCouplingIteration with the settings of the shell case's
        system/velocityLoop (the case's, copied by the context) and writes the
        update (its keys: the tool's description). A tool that fails, or a
        record without the update, is a CouplingError."""
        folder = os.path.join(self.ctx.shell_case, "coupling")
        os.makedirs(folder, exist_ok=True)
        path, out = os.path.join(folder, "history.json"), os.path.join(folder, "update.json")
        with open(path, "w") as f:
            json.dump({"start": list(start), "passes": history}, f)
        return run_shell_tool(self.ctx.apps, UPDATE_TOOL, self.ctx.shell_case, ["-history", path], out,
                              ("residual", "converged", "diverged", "fullStep", "fullStepSnaps", "next",
                               "relaxation", "approaches", "snapped", "snapLoadFraction", "firstResidual"))

    def fixed_point(self, out, U, q_n, x0, tag, first_pass):
        """Load-relaxed fixed point; see the module's docstring."""
        x = list(x0)
        passes = []
        history = []                          # what the update replays: every pass's state and forces
        for i in range(self.cfg.maxFixedPoint):
            k = first_pass + i
            r, solve = self._solve(out, x, U, f"{tag}.fp{i}", k)
            history.append({"state": list(x), "forces": list(r.forces)})
            u = self.update(x0, history)
            full = {"q": u["fullStep"], "snapped": bool(u["fullStepSnaps"])}   # G(x): the unrelaxed step
            norm = float("nan") if u["residual"] is None else u["residual"]   # null: not finite
            solve.update(snapped=full["snapped"], residual=norm)
            out.residuals.append(norm)
            passes.append((k, x, r, full, norm))
            self.ctx.log(f"    pass {k}: residual {norm:.3g} (tolerance {self.cfg.tolerance:g})"
                         f"{', the full step leaves the branch' if full['snapped'] else ''}")
            if u["converged"]:
                self._accept(out, U, q_n, passes, len(passes) - 1)
                out.consistent, out.converged, out.end = True, True, "converged"
                return out
            if u["diverged"]:
                first = float("nan") if u["firstResidual"] is None else u["firstResidual"]
                raise CouplingError(f"fixed point at U = {U} m/s diverged: scaled residual {norm:.3g} after "
                                    f"{i + 1} solves (first {first:.3g})")
            if stalled(out.residuals[out.residuals_branch_start:], self.cfg.stallWindow):
                break
            if u["approaches"] and not u["snapped"]:
                self.ctx.log(f"    pass {k}: the relaxed load meets a fold well inside the full step: stopping "
                             f"short of it (relaxation {u['relaxation']:.3g} of the full step, "
                             f"{u['approaches']} shortened step(s))")
            if u["snapped"]:
                # The relaxed load path left the branch at a fold: the shell
                # snaps there. The residual history belongs to the old branch.
                out.snap_events.append({"pass": k, "U": U, "loadFraction": u["snapLoadFraction"],
                                        "from": list(x), "to": list(u["next"])})
                self.ctx.log(f"    pass {k}: the relaxed load (relaxation {u['relaxation']:.3g}) crosses a fold at "
                             f"load fraction {u['snapLoadFraction']}: snap to q "
                             f"({', '.join(f'{v:.4g}' for v in u['next'])})")
                out.residuals_branch_start = len(out.residuals)
            x = list(u["next"])
        best = min(range(len(passes)), key=lambda j: passes[j][4])
        self._accept(out, U, q_n, passes, best)
        out.consistent, out.converged = False, False
        out.stalled = stalled(out.residuals[out.residuals_branch_start:], self.cfg.stallWindow)
        out.end = "stalled" if out.stalled else "capped"
        fp = [s for s in out.solves if s["tag"].startswith(f"{tag}.fp")]
        out.spread = spread(fp[-(self.cfg.stallWindow + 1):])
        return out


class LaggedStep(Scheme):
    name = "lagged"

    def advance(self, U, q_n, tag):
        out = Outcome(self.name)
        r, solve = self._solve(out, q_n, U, f"{tag}.lag", 0)
        step = self.ctx.shell(q_n, r.forces)
        norm = scaled_norm([a - b for a, b in zip(step["q"], q_n)], step["scale"])
        solve.update(snapped=bool(step["snapped"]), residual=norm)
        if not step["snapped"]:
            out.q, out.flow, out.q_flow, out.residual = step["q"], r, list(q_n), norm
            return out
        if self.cfg.lagSnaps == "follow":
            # The paper's scheme left to itself: the snapped shape stands with the old shape's
            # forces (not consistent); the next velocity's flow is solved around it.
            self.ctx.log(f"    lagged step snapped at U = {U} m/s: followed (lagSnaps follow), not re-solved")
            out.q, out.flow, out.q_flow, out.residual = step["q"], r, list(q_n), norm
            out.snapped, out.snap_pass = True, 0
            return out
        # A snap: the forces of the old shape are no longer those of the new
        # one. Solve again on the new shape to the consistent state; the snap
        # stands if that state is still on the other branch.
        self.ctx.log(f"    lagged step snapped at U = {U} m/s: fixed point on the new shape")
        self.fixed_point(out, U, q_n, step["q"], tag, first_pass=1)
        if not out.snapped:
            self.ctx.log(f"    the consistent state at U = {U} m/s is back on the previous branch: no snap")
        elif out.snap_pass is not None:
            out.snap_pass = 0
        return out


class FixedPoint(Scheme):
    name = "fixedPoint"

    def advance(self, U, q_n, tag):
        out = Outcome(self.name)
        return self.fixed_point(out, U, q_n, q_n, tag, first_pass=0)


class MovingMesh(Scheme):
    """One coupled solve per velocity (apps/shellSimpleFoam through
    snapfoamloop/movingmesh.py): the shell is moved inside the flow
    iterations by the load-relaxed update of this module's fixed point
    (src/shell/coupling/ShellCouplingIteration), the mesh with it, and
    remeshed only when it cannot follow. Converged: the coupled residual
    below fixedPointTolerance with the forces settled at that shape;
    reported: G(q) and F(q). Otherwise (the solver's cap of updates or
    iterations, or maxRemeshes) converged false, the spread of the last
    three updates as the error bar, and the loop goes on. A diverging
    coupled iteration (the solver's end "diverged", or the rule over the
    updates of all of the velocity's runs, remeshes included) is a
    CouplingError raised by movingmesh.py: the loop stops."""
    name = "movingMesh"

    def advance(self, U, q_n, tag):
        out = Outcome(self.name)
        result = self.ctx.coupled_flow(q_n, U, tag)
        for k, run in enumerate(result.runs):
            r, rec = run["flow"], run["record"]
            updates = rec.get("updates", [])
            out.solves.append({
                "tag": os.path.basename(run["folder"]), "pass": k, "q": list(rec.get("q") or q_n),
                "drag": r.drag, "lift": r.lift, "forces": r.forces,
                "iterations": int(rec.get("flowIterations") or r.iterations), "wall": run["wall"],
                "attempt": run["attempt"], "cells": r.data.get("cells"), "mapped": r.mapped,
                "mapReason": r.map_reason, "outsidePlanform": r.outside_planform,
                "farFromSurface": r.far_from_surface, "mesh": run["mesh"], "end": rec.get("end"),
                "updates": len(updates), "residual": rec.get("residual"),
                "snapped": any(u.get("snapped") for u in updates)})
        out.flow, out.q, out.q_flow = result.flow, list(result.q), list(result.q_flow)
        out.residual = result.residual
        out.residuals = [u["residual"] for u in result.updates]
        out.snap_events = [{"pass": i, "U": U, "loadFraction": None, "from": u["state"], "to": u["next"]}
                           for i, u in enumerate(result.updates) if u.get("snapped")]
        out.snapped = not self.same_branch(out.q, q_n)
        if out.snapped:
            out.snap_pass = out.snap_events[0]["pass"] if out.snap_events else 0
        out.consistent = out.converged = result.converged
        out.coupled_end = result.end
        out.remeshes = result.remeshes
        if not result.converged:
            out.end = "capped"
            last = result.updates[-3:]
            if last:
                def mm(values):
                    return [min(values), max(values)]
                out.spread = {"solves": [f"update {u['iteration']}" for u in last],
                              "drag": mm([u["drag"] for u in last]), "lift": mm([u["lift"] for u in last]),
                              "forces": [mm(list(col)) for col in zip(*[u["forces"] for u in last])]}
        else:
            out.end = "converged"
        return out


SCHEMES = {"lagged": LaggedStep, "fixedPoint": FixedPoint, "movingMesh": MovingMesh}
