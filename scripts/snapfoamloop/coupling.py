# SPDX-License-Identifier: GPL-3.0-or-later
"""Coupling schemes behind one interface: advance(U, q_n) -> Outcome.

LaggedStep   the paper's scheme: the flow at U around the previous shape q_n
             gives forces F(q_n, U), held over the step; one shell step. At a
             snap (the step jumps to another branch) that velocity is solved
             again on the new shape until the coupled state is consistent.
FixedPoint   at every velocity, iterate shape -> flow -> shape to the coupled
             equilibrium F(q, U) = grad E(q), with Aitken relaxation (the
             plain iteration alternates between two shapes from ~30 m/s on).

A continuation in lambda = 1/2 rho U^2 fits the same interface (planned)."""
import math


class CouplingError(RuntimeError):
    pass


class Outcome:
    def __init__(self):
        self.q = None
        self.flow = None          # FlowResult of the last solve (its shape is q_flow)
        self.q_flow = None
        self.solves = []          # one dict per flow solve
        self.snapped = False
        self.consistent = False   # the reported forces belong to the reported shape
        self.residual = None      # scaled |q_hat - q| of the last fixed-point pass


def scaled_norm(dq, scale):
    return math.sqrt(sum((d / s) ** 2 for d, s in zip(dq, scale)))


class Scheme:
    """context.flow(q, U, tag) -> FlowResult; context.shell(q_from, forces) -> step dict
    (q, snapped, jump, scale, iterations)."""

    def __init__(self, context, config):
        self.ctx, self.cfg = context, config

    def _solve(self, out, q, U, tag):
        r = self.ctx.flow(q, U, tag)
        out.solves.append({"tag": tag, "q": list(q), "drag": r.drag, "lift": r.lift, "forces": r.forces,
                           "iterations": r.iterations, "wall": r.wall, "attempt": r.data.get("attempt", 1)})
        return r

    def fixed_point(self, out, U, q0, tag):
        """Aitken-relaxed fixed point from q0; returns the consistent shape."""
        q, omega, prev_res = list(q0), self.cfg.relaxation, None
        for k in range(self.cfg.maxFixedPoint):
            r = self._solve(out, q, U, f"{tag}.fp{k}")
            step = self.ctx.shell(q, r.forces)
            res = [a - b for a, b in zip(step["q"], q)]
            norm = scaled_norm(res, step["scale"])
            out.residual = norm
            if k == 0 and step["snapped"]:
                # The first pass starts from the previous equilibrium: its load
                # path crossing a fold is the snap (src/shell/equilibria/QuasiStaticStep.hpp).
                out.snapped = True
            if norm < self.cfg.tolerance:
                out.q, out.flow, out.q_flow, out.consistent = step["q"], r, list(q), True
                return out
            if prev_res is not None:
                d = [a - b for a, b in zip(res, prev_res)]
                dd = sum((x / s) ** 2 for x, s in zip(d, step["scale"]))
                if dd > 0:
                    omega = -omega * sum((p / s) * (x / s) for p, x, s in zip(prev_res, d, step["scale"])) / dd
                    omega = min(1.0, max(0.05, omega))
            q = [a + omega * b for a, b in zip(q, res)]
            prev_res = res
        raise CouplingError(f"fixed point at U = {U} m/s did not converge in {self.cfg.maxFixedPoint} solves "
                            f"(last scaled residual {out.residual:.3g}, tolerance {self.cfg.tolerance})")


class LaggedStep(Scheme):
    name = "lagged"

    def advance(self, U, q_n, tag):
        out = Outcome()
        r = self._solve(out, q_n, U, f"{tag}.lag")
        step = self.ctx.shell(q_n, r.forces)
        if not step["snapped"]:
            out.q, out.flow, out.q_flow = step["q"], r, list(q_n)
            out.residual = scaled_norm([a - b for a, b in zip(step["q"], q_n)], step["scale"])
            return out
        # A snap: the forces of the old shape are no longer those of the new one.
        out.snapped = True
        return self.fixed_point(out, U, step["q"], tag)


class FixedPoint(Scheme):
    name = "fixedPoint"

    def advance(self, U, q_n, tag):
        out = Outcome()
        self.fixed_point(out, U, q_n, tag)
        return out


SCHEMES = {"lagged": LaggedStep, "fixedPoint": FixedPoint}
