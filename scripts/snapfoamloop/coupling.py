# SPDX-License-Identifier: GPL-3.0-or-later
"""Coupling schemes behind one interface: advance(U, q_n) -> Outcome.

FixedPoint   (the default of cases/aileron) at every velocity, iterate
             shape -> flow -> shape to the coupled equilibrium, with Aitken
             relaxation (the plain iteration alternates between two shapes
             from ~30 m/s on).
LaggedStep   the paper's scheme: the flow at U around the previous shape q_n
             gives forces F(q_n, U), held over the step; one shell step. At a
             snap (the step jumps to another branch) that velocity is solved
             again on the new shape with the fixed point until consistent.

Every shell step of a velocity starts from the previous equilibrium q_n
(the load path goes from the load q_n carries to the new forces), so its
step["snapped"] says, on every pass, whether the state of that pass is on
the other branch than q_n. The step's snap is that of the pass it reports;
snapPass is the first pass that snapped.

The fixed point, pass k: flow around the iterate x_k gives F(x_k); the
shell step from q_n under F(x_k) gives the equilibrium G(x_k); the residual
r_k = |G(x_k) - x_k| in scaled coordinates. It ends
  converged   r_k < fixedPointTolerance: reports G(x_k) and F(x_k);
  stalled     after more than stallWindow passes, the best residual of the
              last stallWindow passes is not 10% below the best before them
              (the mesh-noise floor: every shape is meshed afresh), or the
              cap maxFixedPointIterations is reached that way;
  capped      maxFixedPointIterations reached while still improving;
  diverged    r_k not finite, or above 1 and 10 times the first residual:
              a CouplingError (the loop stops, the finished steps are kept).
A stalled or capped fixed point reports the pass with the smallest residual
(its equilibrium G(x_k) and the forces F(x_k) that made it), converged false,
and the spread (min..max) of drag, lift and the generalised forces over its
last stallWindow solves as the error bar; the loop goes on.

A continuation in lambda = 1/2 rho U^2 fits the same interface (planned)."""
import math


class CouplingError(RuntimeError):
    pass


STALL_IMPROVEMENT = 0.9   # the best residual must fall below 0.9 x the earlier best within stallWindow passes
DIVERGENCE_FACTOR = 10.0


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

    def _accept(self, out, q_n, passes, index):
        k, x, r, step, norm = passes[index]
        out.q, out.flow, out.q_flow, out.residual = step["q"], r, list(x), norm
        out.snapped = bool(step["snapped"])
        if out.snapped:
            out.snap_pass = next(p[0] for p in passes if p[3]["snapped"])

    def fixed_point(self, out, U, q_n, x0, tag, first_pass):
        """Aitken-relaxed fixed point from the iterate x0; every shell step
        from the previous equilibrium q_n. See the module's docstring."""
        x, omega, prev_res = list(x0), self.cfg.relaxation, None
        passes = []
        for i in range(self.cfg.maxFixedPoint):
            k = first_pass + i
            r, solve = self._solve(out, x, U, f"{tag}.fp{i}", k)
            step = self.ctx.shell(q_n, r.forces)
            res = [a - b for a, b in zip(step["q"], x)]
            norm = scaled_norm(res, step["scale"])
            solve.update(snapped=bool(step["snapped"]), residual=norm)
            out.residuals.append(norm)
            passes.append((k, x, r, step, norm))
            self.ctx.log(f"    pass {k}: residual {norm:.3g} (tolerance {self.cfg.tolerance:g})"
                         f"{', on the other branch' if step['snapped'] else ''}")
            if norm < self.cfg.tolerance:
                self._accept(out, q_n, passes, len(passes) - 1)
                out.consistent, out.converged, out.end = True, True, "converged"
                return out
            first = out.residuals[0]
            if not math.isfinite(norm) or (i >= 1 and norm > 1.0 and norm > DIVERGENCE_FACTOR * first):
                raise CouplingError(f"fixed point at U = {U} m/s diverged: scaled residual {norm:.3g} after "
                                    f"{i + 1} solves (first {first:.3g})")
            if stalled(out.residuals, self.cfg.stallWindow):
                break
            if prev_res is not None:
                d = [a - b for a, b in zip(res, prev_res)]
                dd = sum((v / s) ** 2 for v, s in zip(d, step["scale"]))
                if dd > 0:
                    omega = -omega * sum((p / s) * (v / s) for p, v, s in zip(prev_res, d, step["scale"])) / dd
                    omega = min(1.0, max(0.05, omega))
            x = [a + omega * b for a, b in zip(x, res)]
            prev_res = res
        best = min(range(len(passes)), key=lambda j: passes[j][4])
        self._accept(out, q_n, passes, best)
        out.consistent, out.converged = False, False
        out.stalled = stalled(out.residuals, self.cfg.stallWindow)
        out.end = "stalled" if out.stalled else "capped"
        fp = [s for s in out.solves if s["tag"].startswith(f"{tag}.fp")]
        out.spread = spread(fp[-self.cfg.stallWindow:])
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


SCHEMES = {"lagged": LaggedStep, "fixedPoint": FixedPoint}
