# SPDX-License-Identifier: GPL-3.0-or-later
"""The staggered iteration's gain along a branch (branches.csv staggeredGain,
staggeredGainDominantReal; src/shell/aero/StaggeredGain.hpp), read the same
way by the tests of stored studies (continuationTest.py snapStore,
aileronStore/aileronStoreTest.py)."""
import math


def _num(text):
    return float(text) if text not in ("", None) else math.nan


def flip_points(rows):
    """Per branch, the velocities at which the gain of consecutive stable points
    crosses 1 from below (linear interpolation in U), each with the sign of the
    dominant eigenvalue's real part just past it (-1: the iterates alternate)."""
    out = []
    by_branch = {}
    for r in rows:
        by_branch.setdefault(r["branch"], []).append(r)
    for branch, pts in by_branch.items():
        for a, b in zip(pts, pts[1:]):
            if a["stable"] != "1" or b["stable"] != "1":
                continue
            ga, gb = _num(a["staggeredGain"]), _num(b["staggeredGain"])
            if ga < 1 <= gb:
                Ua, Ub = float(a["U"]), float(b["U"])
                U = Ua + (1 - ga) / (gb - ga) * (Ub - Ua) if math.isfinite(gb) else Ub
                out.append({"branch": branch, "U": U, "dominantSign": math.copysign(1, _num(b["staggeredGainDominantReal"]))
                            if math.isfinite(_num(b["staggeredGainDominantReal"])) else math.nan})
    return out


def check_pole_at_frozen_load_limit(rows, fail):
    """Where a stable stretch's Hess E loses positive definiteness (the frozen-load
    limit), (Hess E)^-1 has a pole: the gain must exceed 1 at or before it."""
    by_branch = {}
    for r in rows:
        by_branch.setdefault(r["branch"], []).append(r)
    for branch, pts in by_branch.items():
        for a, b in zip(pts, pts[1:]):
            if a["stable"] == "1" and b["stable"] == "1" and _num(a["frozenLoadSmallestEigenvalue"]) > 0 \
                    >= _num(b["frozenLoadSmallestEigenvalue"]):
                gains = [_num(p["staggeredGain"]) for p in pts[:pts.index(b) + 1]]
                if not any(g >= 1 for g in gains if not math.isnan(g)):
                    fail(f"branch {branch}: the frozen-load limit near {b['U']} m/s is not preceded by a "
                         f"staggered gain of 1 or more (largest {max(g for g in gains if not math.isnan(g)):.3g})")
