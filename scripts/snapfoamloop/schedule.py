# SPDX-License-Identifier: GPL-3.0-or-later
"""Which velocity the loop solves next: `schedule uniform` (the fixed list of
LoopConfig.schedule) or `schedule adaptive` (issue 11, velocity schedule).

adaptive:
- the nominal step is the uniform one (`step`, `fineStep` inside the fine
  ranges), shortened to `foldGuidance` (0: never; 0.5: half) times the
  distance to the fold that the last state's
  frozen-direction estimate predicts in the direction of travel (never below
  `snapResolution`; an estimate the state has already passed is ignored):
  large steps far from a fold, small ones near it;
- a step that snaps from the last accepted state over more than
  `snapResolution` is not accepted: it is kept as a probe (its flow solves
  count, its state is recorded) and the interval is bisected, each midpoint
  solved from the last accepted state. A midpoint that does not snap is
  accepted and becomes the new start; one that snaps is the new probe. Once
  the last accepted velocity and the nearest probe are within
  `snapResolution`, that probe is accepted as the snap: the snap velocity is
  then bracketed to `snapResolution`, whatever `step` is.

The decision is a function of the record alone (accepted steps and probes),
so a resumed loop takes exactly the decisions an uninterrupted one takes."""
import math

EPS = 1e-9


class Action:
    """solve: U, direction (from the last accepted state); promote: probe index."""

    def __init__(self, kind, U=None, direction=None, probe=None, reason=""):
        self.kind, self.U, self.direction, self.probe, self.reason = kind, U, direction, probe, reason

    def __repr__(self):
        return f"Action({self.kind}, U={self.U}, {self.direction}, probe={self.probe}, {self.reason})"


def _round(U):
    return round(U, 10)


def _within_resolution(cfg, U, last):
    """The bisection's end: U and the last accepted velocity are snapResolution apart or less
    (one rule for promoting a probe and for accepting a snapped solve)."""
    return abs(U - last) <= cfg.snapResolution * (1 + 1e-9)


def _position(steps):
    """(U, direction) of the last accepted state: (0, 'up') before the first step."""
    if not steps:
        return 0.0, "up"
    return float(steps[-1]["U"]), steps[-1]["direction"]


def travel(cfg, steps):
    """The direction of the next step, None when the loop is finished."""
    U, direction = _position(steps)
    if direction == "up":
        return "up" if U < cfg.Umax - EPS else "down"
    return "down" if U > EPS else None


def active_probes(steps, probes, direction):
    """Indices of the probes that bound the present bisection: snapped, not
    accepted, recorded after the last accepted snap, in the direction of
    travel and beyond the last accepted velocity."""
    U, _ = _position(steps)
    last_snap = max((int(s["step"]) for s in steps if s["snapped"]), default=-1)
    out = []
    for k, p in enumerate(probes):
        if p.get("promotedToStep") is not None or p["afterStep"] <= last_snap or p["direction"] != direction:
            continue
        beyond = float(p["U"]) > U + EPS if direction == "up" else float(p["U"]) < U - EPS
        if beyond:
            out.append(k)
    return out


def nominal_step(cfg, U, direction):
    """The uniform schedule's step at U in this direction (fineStep inside the
    fine range: [low, high) up, (low, high] down, as LoopConfig.schedule)."""
    lo, hi = cfg.fineUp if direction == "up" else cfg.fineDown
    inside = (lo - EPS <= U < hi - EPS) if direction == "up" else (lo + EPS < U <= hi + EPS)
    return cfg.fineStep if inside else cfg.step


def next_action(cfg, steps, probes):
    """The next thing to do, or None when the loop is finished."""
    direction = travel(cfg, steps)
    if direction is None:
        return None
    if cfg.schedule_kind == "uniform":
        plan = cfg.schedule()
        n = len(steps)
        if n >= len(plan):
            return None
        U, d = plan[n]
        return Action("solve", U, d, reason="uniform schedule")
    U, _ = _position(steps)
    active = active_probes(steps, probes, direction)
    if active:
        nearest = min(active, key=lambda k: abs(float(probes[k]["U"]) - U))
        Up = float(probes[nearest]["U"])
        if _within_resolution(cfg, Up, U):
            return Action("promote", Up, direction, probe=nearest,
                          reason=f"snap bracketed to {abs(Up - U):g} m/s <= snapResolution")
        return Action("solve", _round(0.5 * (U + Up)), direction,
                      reason=f"bisection of the snap between {U:g} and {Up:g} m/s")
    h = nominal_step(cfg, U, direction)
    reason = "nominal step"
    fold = steps[-1].get("frozenFoldAbove" if direction == "up" else "frozenFoldBelow") if steps else None
    if fold is not None and math.isfinite(fold) and cfg.foldGuidance > 0:
        margin = fold - U if direction == "up" else U - fold
        # an estimate already behind the present state is wrong (the shell went past it
        # without a snap): ignored; the bisection brackets the snap whatever the estimate
        limited = max(cfg.snapResolution, cfg.foldGuidance * margin)
        if margin > 0 and limited < h:
            h = limited
            reason = f"{cfg.foldGuidance:g} x the distance to the frozen-direction fold at {fold:.4g} m/s"
    if direction == "up":
        target = cfg.Umax if U + h >= cfg.Umax - EPS else U + h
    else:
        target = 0.0 if U - h <= EPS else U - h
    return Action("solve", _round(target), direction, reason=reason)


def accept_or_probe(cfg, steps, snapped, U):
    """Whether a finished solve at U from the last accepted state is accepted
    (True) or kept as a probe of a bisection (False)."""
    if cfg.schedule_kind == "uniform" or not snapped:
        return True
    last, _ = _position(steps)
    return _within_resolution(cfg, U, last)


def remaining_estimate(cfg, steps):
    """About how many solves are left (for the ETA): the uniform schedule's
    velocities beyond the present position; exact for `uniform`."""
    plan = cfg.schedule()
    if cfg.schedule_kind == "uniform":
        return max(0, len(plan) - len(steps))
    U, _ = _position(steps)
    direction = travel(cfg, steps)
    if not steps:
        return len(plan)
    if direction is None:
        return 0
    for i, (u, d) in enumerate(plan):
        if d == direction and ((d == "up" and u > U + EPS) or (d == "down" and u < U - EPS)):
            return len(plan) - i
    return 1
