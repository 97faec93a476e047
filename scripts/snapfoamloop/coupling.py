# SPDX-License-Identifier: GPL-3.0-or-later
"""Coupling schemes behind one interface: advance(U, q_n) -> Outcome.

FixedPoint   at every velocity, iterate shape -> flow -> shape to the
             coupled equilibrium, a fresh mesh per shape, with Aitken
             relaxation (the plain iteration alternates between two shapes
             from ~30 m/s on).
LaggedStep   the paper's scheme: the flow at U around the previous shape q_n
             gives forces F(q_n, U), held over the step; one shell step. At a
             snap (the step jumps to another branch) that velocity is solved
             again on the new shape with the fixed point until consistent.

The fixed point relaxes the load, not the shape, so that every iterate is
an exact equilibrium of the shell on a branch it reached along a load path.
Pass k: x_k is the equilibrium of the load L_k it carries (L_0 = grad E(q_n),
x_0 = q_n for the fixed-point scheme); the flow around x_k gives F(x_k); the
residual is r_k = |G(x_k) - x_k| in scaled coordinates, with G(x_k) the
equilibrium reached from x_k under F(x_k). The next load is
L_{k+1} = L_k + omega_k (F(x_k) - L_k), omega_k by Aitken on the load
residual F(x_k) - L_k (scaled force units), and x_{k+1} the equilibrium
reached from x_k along the straight load path L_k -> L_{k+1} (shellStep).
If that path meets a fold well inside the full step F(x_k) - L_k, the step
stops short of the fold (FOLD_APPROACH of the way; shell steps only, no
flow solve) and the next pass looks again with the flow around that
shape: the iteration leaves a branch only when the fold lies within
FOLD_ACCEPT of the full step, i.e. when the branch cannot carry the flow's
load at this velocity however the step is relaxed. Such a crossing is a snap event (pass,
load fraction, from, to); Aitken and the stall test restart on the new
branch, whose residuals are the only ones the stall test then judges.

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
              with no snap in between: a CouplingError (the loop stops, the
              finished steps are kept).
A stalled or capped fixed point reports the pass with the smallest residual
(its equilibrium G(x_k) and the forces F(x_k) that made it), converged false,
and the spread (min..max) of drag, lift and the generalised forces over its
last stallWindow + 1 solves as the error bar; the loop goes on.

MovingMesh   (the default of cases/aileron) one coupled solve per
             velocity, the mesh moving with the shell (apps/shellSimpleFoam);
             see its docstring. It ends diverged by the same rule as the
             fixed point (diverging() below, DIVERGENCE_FACTOR; the solver's
             ShellCouplingIteration states it in C++ with the same factor,
             which its record carries and tests/foamCoupling/movingMeshTest.py
             compares), a CouplingError too.

The continuation in lambda = 1/2 rho U^2 (scripts/continuationStudy.py)
samples the flow at chosen shapes instead of following one branch."""
import math
import os

FOLD_ACCEPT = 0.05       # a fold within this fraction of the full load step F(x) - L(x) is crossed (the snap)
FOLD_APPROACH = 0.9      # otherwise the step stops at this fraction of the way to the fold
MAX_APPROACH = 8         # shell steps tried per pass (a path that folds again nearer is taken shorter)
BRANCH_TOLERANCE = 1e-6   # scaled distance: the same equilibrium, found again by the load path


class CouplingError(RuntimeError):
    pass


STALL_IMPROVEMENT = 0.9   # the best residual must fall below 0.9 x the earlier best within stallWindow passes
DIVERGENCE_FACTOR = 10.0  # the same in src/shell/coupling/ShellCouplingIteration.hpp (CouplingOptions)


def diverging(residuals, snapped):
    """The divergence rule: the latest scaled residual not finite, or above 1
    and above DIVERGENCE_FACTOR times the first, with no snap among the
    updates (a new branch: the first residual says nothing about it)."""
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

    def fixed_point(self, out, U, q_n, x0, tag, first_pass):
        """Load-relaxed fixed point; see the module's docstring."""
        x = list(x0)
        load = self.ctx.load_of(x)           # the load x carries: x is its exact equilibrium
        omega, prev_rho = self.cfg.relaxation, None
        passes = []
        for i in range(self.cfg.maxFixedPoint):
            k = first_pass + i
            r, solve = self._solve(out, x, U, f"{tag}.fp{i}", k)
            full = self.ctx.shell(x, r.forces)          # G(x): the unrelaxed step, for the residual
            norm = scaled_norm([a - b for a, b in zip(full["q"], x)], full["scale"])
            solve.update(snapped=bool(full["snapped"]), residual=norm)
            out.residuals.append(norm)
            passes.append((k, x, r, full, norm))
            self.ctx.log(f"    pass {k}: residual {norm:.3g} (tolerance {self.cfg.tolerance:g})"
                         f"{', the full step leaves the branch' if full['snapped'] else ''}")
            if norm < self.cfg.tolerance:
                self._accept(out, U, q_n, passes, len(passes) - 1)
                out.consistent, out.converged, out.end = True, True, "converged"
                return out
            first = out.residuals[0]
            if diverging(out.residuals, bool(out.snap_events)):
                raise CouplingError(f"fixed point at U = {U} m/s diverged: scaled residual {norm:.3g} after "
                                    f"{i + 1} solves (first {first:.3g})")
            if stalled(out.residuals[out.residuals_branch_start:], self.cfg.stallWindow):
                break
            # Aitken on the load residual rho = (F(x) - L(x)), in scaled force units.
            scale = full["scale"]
            rho = [(f - l) * s for f, l, s in zip(r.forces, load, scale)]
            if prev_rho is not None:
                d = [a - b for a, b in zip(rho, prev_rho)]
                dd = sum(v * v for v in d)
                if dd > 0:
                    omega = -omega * sum(p * v for p, v in zip(prev_rho, d)) / dd
                    omega = min(1.0, max(0.05, omega))
            # A relaxed load that crosses a fold of the branch: where the fold
            # lies well inside the step, stop short of it (FOLD_APPROACH of the
            # way) and look again with the flow around that shape; only a fold
            # within FOLD_ACCEPT of the full step F(x) - L(x), i.e. a branch
            # that cannot carry the flow's load however the step is relaxed,
            # is crossed: that is the snap.
            if omega == 1.0:   # the unrelaxed step: already taken, as G(x)
                target, step = list(r.forces), full
            else:
                target = [l + omega * (f - l) for l, f in zip(load, r.forces)]
                step = self.ctx.shell(x, target)
            for _ in range(MAX_APPROACH):
                if not step["snapped"]:
                    break
                reach = omega * float(step.get("snapLoadFraction") or 0.0)
                if reach <= FOLD_ACCEPT:
                    break
                self.ctx.log(f"    pass {k}: omega {omega:.3g} crosses a fold at {reach:.3g} of the full step: "
                             f"stopping at {FOLD_APPROACH * reach:.3g}")
                omega = FOLD_APPROACH * reach
                target = [l + omega * (f - l) for l, f in zip(load, r.forces)]
                step = self.ctx.shell(x, target)
            if step["snapped"]:
                # The relaxed load path left the branch at a fold: the shell
                # snaps there. The residual history belongs to the old branch.
                out.snap_events.append({"pass": k, "U": U, "loadFraction": step.get("snapLoadFraction"),
                                        "from": list(x), "to": list(step["q"])})
                self.ctx.log(f"    pass {k}: the relaxed load (omega {omega:.3g}) crosses a fold at load fraction "
                             f"{step.get('snapLoadFraction')}: snap to q ({', '.join(f'{v:.4g}' for v in step['q'])})")
                omega, prev_rho = self.cfg.relaxation, None
                out.residuals_branch_start = len(out.residuals)
            else:
                prev_rho = rho
            x, load = list(step["q"]), target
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
