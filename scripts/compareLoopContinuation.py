#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""A velocity loop against the continuation of the same case: which branch
each step is on, whether and where the loop alternates between branches,
its snap velocities and landings against the continuation's folds; and the
CFD cost of the two, measured side by side.

Usage:
  compareLoopContinuation.py LOOP CONTINUATION [--out PREFIX]
                             [--reference KIND=LOW,HIGH ...]
      LOOP: a loop's postProcessing/loop (loop.csv, loop.json, solves.csv;
      or loop.csv itself); CONTINUATION: a postProcessing/continuation
      (branches.csv, folds.json; or branches.csv itself). Prints a table;
      --out writes PREFIX.json (everything below), PREFIX.csv (one row per
      loop step) and PREFIX.png. --reference snapThrough=2.625,2.65625 adds
      a reference bracket (a fine loop's) each fold is held against.
  compareLoopContinuation.py cost TEMPLATE --work DIR --apps DIR [--lib DIR]
                             [--umax U] [--step H] [--np N] [--out FILE]
                             [--schemes movingMesh fixedPoint ...]
      In fresh copies of the case TEMPLATE under DIR: the continuation study
      (scripts/continuationStudy.py, system/continuation as it is) and then
      the consistent velocity loop of each scheme (scripts/velocityLoop.py,
      schedule uniform, 0 -> umax -> 0 in steps of H; umax defaults to the
      continuation's Umax; schemes default to movingMesh), one after the
      other in this one run; writes FILE (json) after each run: the flow
      solves, flow iterations and wall time of each and their ratios
      ("loops" by scheme; "loop" and "ratio" are the first scheme's). Exit 1
      when any run fails.

What the comparison does. The continuation's branches (branches.csv) are
cut at every change of stability into stretches; a loop state (U, q) is put
on the stable stretch whose point at the same U (interpolated) is nearest in
q, each coordinate divided by its range over all branch points (the loop's
coordinates are taken between `scheme` and `drag_N` of loop.csv, the
continuation's between `U` and `drag` of branches.csv, as
snapfoamloop/plotcontinuation.py does; they must be the same names). The
shapes a step passed through (every shape it solved the flow at, in pass
order (solves.csv; the first is where the step started), then its state)
are put on the stable stretch
with the nearest point at any velocity: the start and a lagged solve's
shape belong to the previous velocity, where their stretch may still exist
and at this one no longer does. Oscillation:
  between steps   within one sweep (up or down), the loop returns to a
                  stretch it had left (A -> B -> A);
  within a step   the step's sequence of shapes (start, every flow-solve
                  shape, the reported state) changes stretch more than once
                  (the lagged step snapped and the consistent state went
                  back, or a fixed point crossed back and forth);
  about a branch  on one stretch the state moves back along it while the
                  velocity goes on (between steps), or a step's shapes turn
                  back along it (within a step): over- and undershooting.
Snaps: each of loop.json's snap brackets against the continuation's fold of
the same kind (snapThrough up, snapBack down): the fold's distance to the
bracket (0 inside it), whether that is within 0.5 m/s, and whether the
fold's error bar reaches the bracket. The frozen-load limit of the stretch
that ends at the fold: the velocity at which its states stop being minima
of the shell under the load frozen at each (Hess E loses positive
definiteness), the limit of any scheme that solves the shell under a frozen
load. shellContinuation computes it (folds.json frozenLoadLimit_m_s,
src/shell/aero/FrozenLoadLimit.hpp) and that is what is reported; it is
checked against branches.csv (the branch points between which
frozenLoadSmallestEigenvalue falls to 0 or below must bracket it). Only a
record made before that field is read from branches.csv alone (the points
between which frozenLoadBarrier_J falls to 0 or below). Landing: the stretch of the loop's
state at its snap velocity against the stretch of the fold's landing state
(folds.json `landing`).
"""
import argparse
import csv
import json
import math
import os
import re
import shutil
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
PYTHON = "/usr/bin/python3"
KINDS = {"up": "snapThrough", "down": "snapBack"}
ACCEPT_M_S = 0.5          # the acceptance: a fold within 0.5 m/s of the loop
# scaled arclength: a step back along a stretch larger than this is a reversal. A consistent
# loop's states scatter about the continuation's by up to 0.011 in these units on snapCase
# (movingMesh, docs/results/movingMeshVsContinuation-snapCase.csv: remeshing noise and the
# model's error), so two of its states can seem to step back by twice that and no more.
REVERSAL = 0.02
BARRIER_ZERO = 0.0        # frozenLoadBarrier_J at or below this: not a strict frozen-load minimum


class InputError(Exception):
    pass


def _f(text):
    try:
        return float(text)
    except (TypeError, ValueError):
        return math.nan


def read_csv(path):
    if not os.path.isfile(path):
        raise InputError(f"{path}: no such file")
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        return reader.fieldnames or [], list(reader)


def names_between(header, first, after, path):
    """The coordinate names: the columns between `first` and `after`; an
    error naming the file when there are none (a silent empty comparison
    is what the q<digits> filter of the earlier version did to Legendre
    names such as p0_0, and to phi, qc, qs)."""
    if first not in header or after not in header:
        raise InputError(f"{path}: no column '{first}' or '{after}' (header {header[:8]}...)")
    names = header[header.index(first) + 1:header.index(after)]
    if not names:
        raise InputError(f"{path}: no coordinate columns between '{first}' and '{after}'")
    return names


# -- the continuation -----------------------------------------------------------------
class Continuation:
    def __init__(self, path):
        path = os.path.abspath(path)
        folder = path if os.path.isdir(path) else os.path.dirname(path)
        self.branches_csv = path if not os.path.isdir(path) else os.path.join(folder, "branches.csv")
        header, rows = read_csv(self.branches_csv)
        self.names = names_between(header, "U", "drag", self.branches_csv)
        for c in ("branch", "point", "stable", "lift"):
            if c not in header:
                raise InputError(f"{self.branches_csv}: no column '{c}'")
        points = []
        for r in rows:
            p = {"branch": int(r["branch"]), "point": int(r["point"]), "U": _f(r["U"]),
                 "q": [_f(r[n]) for n in self.names], "drag": _f(r["drag"]), "lift": _f(r["lift"]),
                 "stable": r["stable"].strip() in ("1", "true"),
                 "barrier": _f(r.get("frozenLoadBarrier_J")),
                 "frozenEigenvalue": _f(r.get("frozenLoadSmallestEigenvalue")),
                 "tip": _f(r.get("tipRotation_deg"))}
            if not all(math.isfinite(v) for v in [p["U"]] + p["q"]):
                raise InputError(f"{self.branches_csv}: branch {p['branch']} point {p['point']} is not finite")
            points.append(p)
        if not points:
            raise InputError(f"{self.branches_csv}: no branch points")
        points.sort(key=lambda p: (p["branch"], p["point"]))
        self.points = points
        # each coordinate's range over every branch point: the distance's units
        self.span = [max(1e-12, max(p["q"][j] for p in points) - min(p["q"][j] for p in points))
                     for j in range(len(self.names))]
        self.stretches = []
        for p in points:
            s = self.stretches[-1] if self.stretches else None
            if s is None or s["branch"] != p["branch"] or s["stable"] != p["stable"]:
                s = {"id": len(self.stretches), "branch": p["branch"], "stable": p["stable"], "points": []}
                self.stretches.append(s)
            s["points"].append(p)
        for s in self.stretches:
            us = [p["U"] for p in s["points"]]
            s["U_range"] = [min(us), max(us)]
            s["name"] = (f"{'stable' if s['stable'] else 'unstable'} stretch {s['id']} of branch {s['branch']} "
                         f"({s['U_range'][0]:.2f}-{s['U_range'][1]:.2f} m/s)")
        folds_json = os.path.join(folder, "folds.json")
        self.folds_json = folds_json if os.path.isfile(folds_json) else None
        self.folds = []
        self.cost = self.flow_solves = self.bistable = None
        if self.folds_json:
            with open(folds_json) as f:
                data = json.load(f)
            self.folds = data.get("folds") or []
            self.cost = data.get("cost")
            self.flow_solves = data.get("flowSolves")
            self.bistable = data.get("bistableInterval_m_s")

    def distance(self, a, b):
        return math.sqrt(sum(((x - y) / s) ** 2 for x, y, s in zip(a, b, self.span)))

    def at(self, stretch, U):
        """The stretch's points at velocity U (linear interpolation; every
        crossing of U, a stretch need not be monotonic in U)."""
        out = []
        pts = stretch["points"]
        for a, b in zip(pts, pts[1:]):
            lo, hi = sorted((a["U"], b["U"]))
            if lo <= U <= hi and hi > lo:
                t = (U - a["U"]) / (b["U"] - a["U"])
                out.append({k: a[k] + t * (b[k] - a[k]) for k in ("drag", "lift")} |
                           {"q": [x + t * (y - x) for x, y in zip(a["q"], b["q"])], "U": U})
        if len(pts) == 1 and abs(pts[0]["U"] - U) < 1e-12:
            out.append(dict(pts[0]))
        return out

    def classify(self, U, q):
        """(stable stretch, its point at U, scaled distance) nearest to q, or (None, None, inf)."""
        best = (None, None, math.inf)
        for s in self.stretches:
            if not s["stable"]:
                continue
            for p in self.at(s, U):
                d = self.distance(q, p["q"])
                if d < best[2]:
                    best = (s, p, d)
        return best

    def nearest_stretch(self, q, stable_only=True):
        best = (None, math.inf)
        for s in self.stretches:
            if stable_only and not s["stable"]:
                continue
            for p in s["points"]:
                d = self.distance(q, p["q"])
                if d < best[1]:
                    best = (s, d)
        return best

    def position(self, stretch, q):
        """Where q lies along the stretch: the scaled arclength from the
        stretch's first point to the nearest point of its polyline."""
        pts = stretch["points"]
        if "arclength" not in stretch:
            acc = [0.0]
            for a, b in zip(pts, pts[1:]):
                acc.append(acc[-1] + self.distance(a["q"], b["q"]))
            stretch["arclength"] = acc
        acc = stretch["arclength"]
        if len(pts) == 1:
            return 0.0
        best = (math.inf, 0.0)
        for k, (a, b) in enumerate(zip(pts, pts[1:])):
            ab = [(y - x) / sp for x, y, sp in zip(a["q"], b["q"], self.span)]
            aq = [(y - x) / sp for x, y, sp in zip(a["q"], q, self.span)]
            n2 = sum(v * v for v in ab)
            t = 0.0 if n2 == 0 else max(0.0, min(1.0, sum(u * v for u, v in zip(ab, aq)) / n2))
            d = math.sqrt(sum((v - t * u) ** 2 for u, v in zip(ab, aq)))
            if d < best[0]:
                best = (d, acc[k] + t * (acc[k + 1] - acc[k]))
        return best[1]

    def frozen_load_limit(self, fold):
        """The frozen-load limit of the stable stretch that ends at this fold:
        ([U, U], None) from folds.json's frozenLoadLimit_m_s (the library's),
        or (None, why) where folds.json says there is none; for a record older
        than that field, the bracket of branch points from branches.csv
        (frozen_load_bracket)."""
        if "frozenLoadLimitStatus" in fold:
            U = fold.get("frozenLoadLimit_m_s")
            if U is None:
                return None, f"folds.json: {fold['frozenLoadLimitStatus']} (no frozen-load limit before the fold)"
            return [U, U], None
        return self.frozen_load_bracket(fold, "barrier")

    def frozen_load_bracket(self, fold, column):
        """On the stable stretch that ends at this fold, walked from its far
        end towards the fold: the bracket [U, U'] of branch points between
        which `column` ("frozenEigenvalue": frozenLoadSmallestEigenvalue, the
        library's criterion; "barrier": frozenLoadBarrier_J, records without
        it) falls to 0 or below (None with a reason when it never does or the
        column is empty)."""
        s, _ = self.nearest_stretch(fold["q"]) if isinstance(fold.get("q"), list) else (None, None)
        if s is None:
            return None, "the fold's state is on no stable stretch"
        pts = s["points"]
        # walk towards the fold: the end of the stretch nearer the fold's state
        if self.distance(pts[0]["q"], fold["q"]) < self.distance(pts[-1]["q"], fold["q"]):
            pts = pts[::-1]
        name = {"barrier": "frozenLoadBarrier_J", "frozenEigenvalue": "frozenLoadSmallestEigenvalue"}[column]
        if not any(math.isfinite(p[column]) for p in pts):
            return None, f"no {name} on this stretch (not computed for this kinematics, or an older record)"
        prev = None
        for p in pts:
            if math.isfinite(p[column]) and p[column] <= BARRIER_ZERO:
                return ([prev["U"], p["U"]] if prev else [p["U"], p["U"]]), None
            prev = p
        return None, f"{name} stays positive up to the fold's last branch point"

    def check_frozen_load_limit(self, fold):
        """Does folds.json's frozenLoadLimit_m_s agree with branches.csv? The
        limit lies between the branch points where frozenLoadSmallestEigenvalue
        changes sign (or between the last of them and the fold, which
        branches.csv does not hold); no limit where it stays positive.
        (agrees, what) with agrees None when either side is missing."""
        if "frozenLoadLimitStatus" not in fold:
            return None, "folds.json has no frozenLoadLimit_m_s (an older record)"
        bracket, why = self.frozen_load_bracket(fold, "frozenEigenvalue")
        U = fold.get("frozenLoadLimit_m_s")
        if bracket is None and "stays positive" not in why:
            return None, why
        if bracket is None:
            # positive at every branch point: a limit can only lie between the last one and the fold
            s, _ = self.nearest_stretch(fold["q"])
            ends = [s["points"][0], s["points"][-1]]
            last = min(ends, key=lambda p: self.distance(p["q"], fold["q"]))
            if U is None:
                return True, "no limit; frozenLoadSmallestEigenvalue positive at every branch point of the stretch"
            lo, hi = sorted((last["U"], fold["U"]))
            return lo - 1e-9 <= U <= hi + 1e-9, f"limit {U} between the last branch point {last['U']} and the fold"
        if U is None:
            return False, f"folds.json has no limit, branches.csv a sign change in {bracket}"
        lo, hi = sorted(bracket)
        return lo - 1e-9 <= U <= hi + 1e-9, f"limit {U} against the branch points' sign change in {bracket}"


def fold_bar(fold):
    e = fold.get("errorBar_m_s")
    if isinstance(e, dict):
        e = e.get("total")
    return float(e) if isinstance(e, (int, float)) and math.isfinite(e) else None


def bracket_distance(U, bracket):
    lo, hi = sorted(bracket)
    return 0.0 if lo <= U <= hi else min(abs(U - lo), abs(U - hi))


# -- the loop -------------------------------------------------------------------------
class Loop:
    def __init__(self, path):
        path = os.path.abspath(path)
        folder = path if os.path.isdir(path) else os.path.dirname(path)
        self.loop_csv = path if not os.path.isdir(path) else os.path.join(folder, "loop.csv")
        header, rows = read_csv(self.loop_csv)
        self.names = names_between(header, "scheme", "drag_N", self.loop_csv)
        self.steps = []
        for r in rows:
            self.steps.append({"step": int(r["step"]), "U": _f(r["U_m_s"]), "direction": r["direction"],
                               "scheme": r["scheme"], "q": [_f(r[n]) for n in self.names],
                               "drag": _f(r["drag_N"]), "lift": _f(r["lift_N"]),
                               "branch": r.get("branch"), "snapped": r.get("snapped") == "1",
                               "converged": r.get("converged") == "1", "consistent": r.get("consistent") == "1",
                               "flowSolves": int(_f(r.get("flowSolves")) if r.get("flowSolves") else 0)})
        self.loop_json = os.path.join(folder, "loop.json")
        self.record = None
        if os.path.isfile(self.loop_json):
            with open(self.loop_json) as f:
                self.record = json.load(f)
        self.solves = {}
        solves_csv = os.path.join(folder, "solves.csv")
        if os.path.isfile(solves_csv):
            h, srows = read_csv(solves_csv)
            shape = [f"shape_{n}" for n in self.names]
            missing = [c for c in shape if c not in h]
            if missing:
                raise InputError(f"{solves_csv}: no column {missing} (loop.csv has {self.names})")
            for r in srows:
                self.solves.setdefault(int(r["step"]), []).append(
                    {"tag": r["tag"], "pass": int(r["pass"]), "q": [_f(r[c]) for c in shape]})


def compare(loop, cont, references):
    if loop.names != cont.names:
        raise InputError(f"{loop.loop_csv} has coordinates {loop.names}, {cont.branches_csv} has {cont.names}: "
                         "not the same kinematics")
    rows = []
    for st in loop.steps:
        s, p, d = cont.classify(st["U"], st["q"])
        row = {"step": st["step"], "U_m_s": st["U"], "direction": st["direction"],
               "loopBranch": st["branch"], "loopSnapped": int(st["snapped"]),
               "stretch": s["id"] if s else None, "distance": d if s else None}
        for n, v in zip(cont.names, st["q"]):
            row[n] = v
        for n, v in zip(cont.names, p["q"] if p else [math.nan] * len(cont.names)):
            row[f"{n}_continuation"] = v
        # along the stretch: the loop's position and its lead over the continuation's point at U
        row["position"] = cont.position(s, st["q"]) if s else None
        row["lead"] = row["position"] - cont.position(s, p["q"]) if s else None
        row["drag_N"], row["drag_continuation_N"] = st["drag"], p["drag"] if p else math.nan
        row["lift_N"], row["lift_continuation_N"] = st["lift"], p["lift"] if p else math.nan
        for k in ("drag", "lift"):
            lv, cv = row[f"{k}_N"], row[f"{k}_continuation_N"]
            row[f"{k}_difference_pct"] = 100 * (cv - lv) / lv if lv else math.nan
        # the step's shapes in order: each flow-solve shape, then its state (the first solve's shape
        # is where the step started: the previous state for lagged and fixedPoint, the previous
        # step's flow shape for movingMesh, whose runs start on the mesh they left)
        seq = [x["q"] for x in sorted(loop.solves.get(st["step"], []), key=lambda x: x["pass"])] + [st["q"]]
        # ... and along a stretch: how often the step's shapes turned back on it (over- and
        # undershooting the consistent state inside one velocity)
        turns, last_move, prev = 0, 0.0, None
        for q in seq:
            sq, _ = cont.nearest_stretch(q)
            pos = cont.position(sq, q) if sq else None
            if prev is not None and sq is not None and prev[0] is sq:
                move = pos - prev[1]
                if abs(move) > REVERSAL:
                    turns += move * last_move < 0
                    last_move = move
            else:
                last_move = 0.0
            prev = (sq, pos)
        row["inStepTurns"] = turns
        labels = []
        for q in seq:
            # by shape alone, at any velocity: the start and the lagged solve's shape belong to
            # the previous velocity, where their stretch may still exist and at U no longer does
            sq, _ = cont.nearest_stretch(q)
            lab = sq["id"] if sq else None
            if not labels or labels[-1] != lab:
                labels.append(lab)
        row["inStepStretches"] = " ".join("-" if x is None else str(x) for x in labels)
        row["inStepChanges"] = len(labels) - 1
        rows.append(row)
    # oscillation between steps: a return to a stretch left within the same sweep
    between, within = [], []
    for direction in ("up", "down"):
        left, current = set(), None
        for r in rows:
            if r["direction"] != direction or r["stretch"] is None:
                continue
            if current is not None and r["stretch"] != current:
                left.add(current)
                if r["stretch"] in left:
                    between.append({"step": r["step"], "U_m_s": r["U_m_s"], "direction": direction,
                                    "from": current, "to": r["stretch"]})
            current = r["stretch"]
    # oscillation about a branch: on one stretch within one sweep, the loop's state moves back
    # along the stretch while the continuation's point at the same velocities moves on
    about = []
    for a, b in zip(rows, rows[1:]):
        if a["stretch"] is None or a["stretch"] != b["stretch"] or a["direction"] != b["direction"]:
            continue
        moved = b["position"] - a["position"]
        expected = (b["position"] - b["lead"]) - (a["position"] - a["lead"])
        if moved * expected < 0 and abs(moved) > REVERSAL:
            about.append({"step": b["step"], "U_m_s": b["U_m_s"], "direction": b["direction"],
                          "stretch": b["stretch"], "movedBack": abs(moved),
                          "leadBefore": a["lead"], "leadAfter": b["lead"]})
    for r in rows:
        if r["inStepTurns"]:
            about.append({"step": r["step"], "U_m_s": r["U_m_s"], "direction": r["direction"],
                          "withinStep": True, "turns": r["inStepTurns"]})
        if r["inStepChanges"] > 1:
            within.append({"step": r["step"], "U_m_s": r["U_m_s"], "direction": r["direction"],
                           "stretches": r["inStepStretches"]})
    # snaps against the folds
    snaps = []
    rec = loop.record or {}
    for sn in rec.get("snaps") or []:
        kind = KINDS.get(sn.get("direction"))
        bracket = rec.get(f"{kind}Bracket")
        landing_row = next((r for r in rows if r["step"] == sn.get("step")), None)
        entry = {"kind": kind, "loopVelocity_m_s": sn.get("U"), "loopBracket_m_s": bracket,
                 "loopLandingStretch": landing_row["stretch"] if landing_row else None}
        folds = [f for f in cont.folds if f.get("kind") == kind]
        if folds and bracket:
            fold = min(folds, key=lambda f: bracket_distance(f["U"], bracket))
            bar = fold_bar(fold)
            dist = bracket_distance(fold["U"], bracket)
            limit, why = cont.frozen_load_limit(fold)
            agrees, agreement = cont.check_frozen_load_limit(fold)
            land = fold.get("landing")
            land_s = cont.nearest_stretch(land)[0] if isinstance(land, list) and len(land) == len(cont.names) else None
            entry.update({
                "fold_m_s": fold["U"], "foldErrorBar_m_s": bar,
                "foldToLoopBracket_m_s": dist, "withinAcceptance": dist <= ACCEPT_M_S,
                "withinErrorBar": (dist <= bar) if bar is not None else None,
                "frozenLoadLimit_m_s": limit, "frozenLoadLimitNote": why,
                "frozenLoadLimitAgreesWithBranches": agrees, "frozenLoadLimitCheck": agreement,
                "frozenLoadLimitToLoopBracket_m_s":
                    None if limit is None else bracket_distance(0.5 * (limit[0] + limit[1]), bracket),
                "continuationLandingStretch": land_s["id"] if land_s else None,
                "sameLanding": (land_s is not None and landing_row is not None
                                and land_s["id"] == landing_row["stretch"])})
            ref = references.get(kind)
            if ref:
                rd = bracket_distance(fold["U"], ref)
                entry.update({"referenceBracket_m_s": ref, "foldToReference_m_s": rd,
                              "foldWithinAcceptanceOfReference": rd <= ACCEPT_M_S,
                              "foldWithinErrorBarOfReference": (rd <= bar) if bar is not None else None,
                              "loopBracketToReference_m_s":
                                  bracket_distance(0.5 * (bracket[0] + bracket[1]), ref)})
        else:
            entry["note"] = "the continuation has no fold of this kind" if not folds else "loop.json has no bracket"
        snaps.append(entry)
    for kind in KINDS.values():
        if not any(s["kind"] == kind for s in snaps) and any(f.get("kind") == kind for f in cont.folds):
            snaps.append({"kind": kind, "loopVelocity_m_s": None,
                          "note": "the continuation has this fold; the loop did not snap"})
    summary = {
        "loop": {"record": loop.loop_csv, "scheme": loop.steps[0]["scheme"] if loop.steps else None,
                 "steps": len(loop.steps), "flowSolves": rec.get("flowSolves")},
        "continuation": {"branches": cont.branches_csv, "folds": cont.folds_json,
                         "flowSolves": cont.flow_solves,
                         "bistableInterval_m_s": cont.bistable,
                         "stretches": [{"id": s["id"], "branch": s["branch"], "stable": s["stable"],
                                        "U_range_m_s": s["U_range"], "name": s["name"]} for s in cont.stretches]},
        "coordinates": cont.names,
        "distanceUnits": "each coordinate divided by its range over all branch points",
        "oscillation": {"oscillates": bool(between or within), "betweenSteps": between, "withinSteps": within,
                        "aboutBranch": about, "reversalThreshold": REVERSAL,
                        "meaning": "oscillates: alternation between branches (between or within steps); "
                                   "aboutBranch: on one branch the state moved back along it while the "
                                   "velocity went on, or (withinStep) the shapes of one step turned back "
                                   "along it (over- and undershooting the consistent state)"},
        "snaps": snaps,
        "unclassifiedSteps": [r["step"] for r in rows if r["stretch"] is None and r["U_m_s"] > 0],
    }
    return summary, rows


def tip_rotation_map(cont):
    """The tip rotation as a linear map of q, a . q (deg), fitted to the
    continuation's tipRotation_deg column: the shell's tip rotation is linear
    in its coordinates, so the fit is exact to rounding where the column is
    there; None without the column or where the fit is not exact (1e-6 deg)."""
    import numpy as np
    pts = [p for p in cont.points if math.isfinite(p.get("tip", float("nan")))]
    if len(pts) <= len(cont.names):
        return None
    Q = np.array([p["q"] for p in pts])
    t = np.array([p["tip"] for p in pts])
    a, *_ = np.linalg.lstsq(Q, t, rcond=None)
    return list(a) if float(np.max(np.abs(Q @ a - t))) < 1e-6 * max(1.0, float(np.max(np.abs(t)))) else None


def plot(summary, rows, cont, loop, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    # the tip rotation where it is a known linear map of q (any number of coordinates);
    # else the coordinate that changes most over the branches (in its own range: all are 1)
    # -> the one with the largest range relative to its largest magnitude
    tip = tip_rotation_map(cont)
    if tip is not None:
        shape = lambda q: sum(a * x for a, x in zip(tip, q))  # noqa: E731
        shape_label = "tip rotation (deg)"
    else:
        j = max(range(len(cont.names)),
                key=lambda k: cont.span[k] / max(1e-12, max(abs(p["q"][k]) for p in cont.points)))
        shape = lambda q: q[j]  # noqa: E731
        shape_label = cont.names[j]
    fig, axes = plt.subplots(1, 2, figsize=(12.17, 4.6))
    for ax, key, label in ((axes[0], None, shape_label), (axes[1], "drag", "drag (N)")):
        for s in cont.stretches:
            pts = s["points"]
            ys = [shape(p["q"]) if key is None else p[key] for p in pts]
            ax.plot([p["U"] for p in pts], ys, "-" if s["stable"] else "--", color="C0" if s["stable"] else "0.5",
                    lw=1.8 if s["stable"] else 1.2, label=None)
        for f in cont.folds:
            near = min(cont.points, key=lambda p: cont.distance(p["q"], f["q"])) if isinstance(f.get("q"), list) else None
            if near is None:
                continue
            y = shape(near["q"]) if key is None else near[key]
            bar = fold_bar(f)
            ax.errorbar([f["U"]], [y], xerr=[[bar or 0], [bar or 0]], fmt="^" if f.get("kind") == "snapThrough" else "v",
                        color="k", ms=8, capsize=3, zorder=5)
        for direction, marker, colour in (("up", "o", "C3"), ("down", "s", "C2")):
            steps = [st for st in loop.steps if st["direction"] == direction]
            ax.plot([st["U"] for st in steps], [shape(st["q"]) if key is None else st[key] for st in steps],
                    marker=marker, color=colour, ls=":", ms=4, lw=0.8, label=f"loop {direction}" if key is None else None)
        for ev in summary["oscillation"]["aboutBranch"] + summary["oscillation"]["betweenSteps"]:
            st = next(x for x in loop.steps if x["step"] == ev["step"])
            ax.plot([st["U"]], [shape(st["q"]) if key is None else st[key]], "x", color="k", ms=10, mew=2, zorder=6)
        for s in summary["snaps"]:
            if s.get("loopBracket_m_s"):
                lo, hi = sorted(s["loopBracket_m_s"])
                ax.axvspan(lo, hi, color="C3" if s["kind"] == "snapThrough" else "C2", alpha=0.15, lw=0)
            if s.get("referenceBracket_m_s"):
                lo, hi = sorted(s["referenceBracket_m_s"])
                ax.axvspan(lo, hi, color="k", alpha=0.25, lw=0)
            if s.get("frozenLoadLimit_m_s"):
                ax.axvline(sum(s["frozenLoadLimit_m_s"]) / 2, color="C1", ls="-.", lw=1)
        ax.set_xlabel("U (m/s)")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[0].plot([], [], "-", color="C0", label="continuation, stable")
    axes[0].plot([], [], "--", color="0.5", label="continuation, unstable")
    axes[0].plot([], [], "k^", label="fold +- error bar")
    axes[0].plot([], [], "-.", color="C1", label="frozen-load limit")
    axes[0].plot([], [], "x", color="k", ms=8, mew=2, label="loop moved back (oscillation)")
    axes[0].legend(fontsize=9, loc="best")
    osc = summary["oscillation"]
    fig.suptitle(f"{summary['loop']['scheme']} loop against the continuation: "
                 f"{'oscillates' if osc['oscillates'] else 'no oscillation between branches'}; "
                 "shaded: loop snap brackets (grey: reference)", fontsize=11)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def print_table(summary, rows, names):
    print("| step | U (m/s) | dir | stretch | distance | " + " | ".join(f"{n} loop / cont." for n in names) +
          " | drag loop / cont. (N) | in-step stretches |")
    print("|" + "---|" * (7 + len(names)))
    for r in rows:
        qs = [f"{r[n]:.4g} / {r[n + '_continuation']:.4g}" for n in names]
        d = "-" if r["distance"] is None else f"{r['distance']:.3f}"
        print(f"| {r['step']} | {r['U_m_s']:g} | {r['direction']} | {r['stretch']} | {d} | " + " | ".join(qs) +
              f" | {r['drag_N']:.4g} / {r['drag_continuation_N']:.4g} | {r['inStepStretches']} |")
    diffs = [abs(r["drag_difference_pct"]) for r in rows if math.isfinite(r["drag_difference_pct"])]
    print(f"\nlargest drag difference {max(diffs, default=math.nan):.1f}% over {len(diffs)} loop states "
          "(continuation against loop, at the loop's velocity on the stretch it is put on)")
    for s in summary["snaps"]:
        print(json.dumps(s))
    osc = summary["oscillation"]
    print(f"oscillation between branches: {'YES' if osc['oscillates'] else 'none'}; between steps "
          f"{osc['betweenSteps']}, within steps {osc['withinSteps']}")
    print(f"about a branch (moved back along it): {osc['aboutBranch']}")


def parse_reference(items):
    out = {}
    for item in items or []:
        m = re.fullmatch(r"(snapThrough|snapBack)=([-+0-9.eE]+),([-+0-9.eE]+)", item)
        if not m:
            raise InputError(f"--reference {item!r}: expected snapThrough=LOW,HIGH or snapBack=LOW,HIGH")
        out[m.group(1)] = sorted([float(m.group(2)), float(m.group(3))])
    return out


def main_compare(argv):
    p = argparse.ArgumentParser(description="a velocity loop against the continuation")
    p.add_argument("loop")
    p.add_argument("continuation")
    p.add_argument("--out", help="PREFIX: write PREFIX.json, PREFIX.csv, PREFIX.png")
    p.add_argument("--reference", action="append", help="KIND=LOW,HIGH: a reference bracket (m/s)")
    a = p.parse_args(argv)
    try:
        refs = parse_reference(a.reference)
        loop, cont = Loop(a.loop), Continuation(a.continuation)
        summary, rows = compare(loop, cont, refs)
    except InputError as e:
        print(f"compareLoopContinuation: {e}", file=sys.stderr)
        return 2
    print_table(summary, rows, cont.names)
    if a.out:
        os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
        with open(a.out + ".json", "w") as f:
            json.dump(summary, f, indent=1)
            f.write("\n")
        with open(a.out + ".csv", "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
            w.writeheader()
            w.writerows(rows)
        plot(summary, rows, cont, loop, a.out + ".png")
        print(f"wrote {a.out}.json, .csv, .png")
    return 0


# -- cost -----------------------------------------------------------------------------
def edit_entry(path, key, value):
    with open(path) as f:
        text = f.read()
    new, n = re.subn(rf"^({key}\s+)[^;]*;", rf"\g<1>{value};", text, flags=re.M)
    if n != 1:
        raise InputError(f"{path}: entry '{key}' found {n} times, expected once")
    with open(path, "w") as f:
        f.write(new)


def delete_entry(path, key):
    """Removes KEY's entry (one line) if present."""
    with open(path) as f:
        text = f.read()
    with open(path, "w") as f:
        f.write(re.sub(rf"^{key}\s+[^;]*;[^\n]*\n", "", text, flags=re.M))


def read_entry(path, key):
    with open(path) as f:
        m = re.search(rf"^{key}\s+([^;]*);", f.read(), flags=re.M)
    if not m:
        raise InputError(f"{path}: no entry '{key}'")
    return m.group(1).strip()


def run(args, cwd, env, log):
    t0 = time.time()
    with open(log, "w") as f:
        p = subprocess.run(args, cwd=cwd, env=dict(env, PWD=cwd), stdout=f, stderr=subprocess.STDOUT)
    return p.returncode, time.time() - t0


def loop_record(case):
    """The cost of a finished (or stopped) velocity loop in CASE."""
    loop_dir = os.path.join(case, "postProcessing", "loop")
    path = os.path.join(loop_dir, "loop.json")
    rec = json.load(open(path)) if os.path.isfile(path) else {}
    iters = 0
    if os.path.isfile(os.path.join(loop_dir, "solves.csv")):
        _, srows = read_csv(os.path.join(loop_dir, "solves.csv"))
        iters = sum(int(_f(r.get("iterations")) or 0) for r in srows)
    return {"finished": rec.get("finished"), "flowSolves": rec.get("flowSolves"), "flowIterations": iters,
            "stepsWall_s": rec.get("wall_s"), "steps": rec.get("steps"),
            "snapThroughBracket_m_s": rec.get("snapThroughBracket"),
            "snapBackBracket_m_s": rec.get("snapBackBracket")}


def cost_ratio(c, lp):
    if not (c.get("flowSolves") and lp.get("flowSolves")):
        return None
    return {"flowSolves": c["flowSolves"] / lp["flowSolves"],
            "flowIterations": c["flowIterations"] / lp["flowIterations"] if lp["flowIterations"] else None,
            "wall": c["wall_s"] / lp["wall_s"] if lp["wall_s"] else None,
            "acceptance": "at most 1/4 of the consistent loop's CFD solves",
            "meets": c["flowSolves"] <= 0.25 * lp["flowSolves"]}


def main_cost(argv):
    p = argparse.ArgumentParser(description="continuation and consistent loop: CFD cost side by side")
    p.add_argument("template")
    p.add_argument("--work", required=True)
    p.add_argument("--apps", required=True)
    p.add_argument("--lib", help="folder of libsnapfoamFoamCoupling.so (put first on LD_LIBRARY_PATH)")
    p.add_argument("--umax", type=float, help="the loop's top velocity (default: system/continuation's Umax)")
    p.add_argument("--step", type=float, required=True, help="the loop's uniform step (m/s)")
    p.add_argument("--np", type=int, default=1)
    p.add_argument("--schemes", nargs="+", default=["movingMesh"], choices=["movingMesh", "fixedPoint"],
                   help="the consistent loops to run, in this order (default: movingMesh)")
    p.add_argument("--out", required=True)
    a = p.parse_args(argv)
    env = dict(os.environ)
    if a.lib:
        env["LD_LIBRARY_PATH"] = os.path.abspath(a.lib) + ":" + env.get("LD_LIBRARY_PATH", "")
    env.setdefault("OMPI_ALLOW_RUN_AS_ROOT", "1")
    env.setdefault("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
    work = os.path.abspath(a.work)
    template = os.path.abspath(a.template)
    cases = {}
    for name in ["continuation"] + ["loop-" + s for s in a.schemes]:
        c = os.path.join(work, name, os.path.basename(template))
        if os.path.isdir(os.path.dirname(c)):
            shutil.rmtree(os.path.dirname(c))
        os.makedirs(os.path.dirname(c))
        shutil.copytree(template, c)
        cases[name] = c
    try:
        umax = a.umax if a.umax is not None else float(read_entry(os.path.join(template, "system", "continuation"), "Umax"))
        for scheme in a.schemes:
            vl = os.path.join(cases["loop-" + scheme], "system", "velocityLoop")
            for key, value in (("scheme", scheme), ("schedule", "uniform"), ("Umax", repr(umax)),
                               ("step", repr(a.step)), ("fineStep", repr(a.step)), ("np", str(a.np))):
                edit_entry(vl, key, value)
            for key in ("snapResolution", "foldGuidance"):   # the adaptive schedule's own entries
                delete_entry(vl, key)
        edit_entry(os.path.join(cases["continuation"], "system", "continuation"), "np", str(a.np))
    except InputError as e:
        print(f"compareLoopContinuation cost: {e}", file=sys.stderr)
        return 2
    apps = os.path.abspath(a.apps)
    out = {"template": template, "apps": apps, "np": a.np,
           "loopSettings": {"schemes": a.schemes, "schedule": "uniform", "Umax_m_s": umax, "step_m_s": a.step},
           "loops": {}}

    def write():
        with open(a.out, "w") as f:
            json.dump(out, f, indent=1)
            f.write("\n")

    rc, wall = run([PYTHON, os.path.join(HERE, "continuationStudy.py"), cases["continuation"], "--apps", apps],
                   cases["continuation"], env, os.path.join(work, "continuation.log"))
    folds_path = os.path.join(cases["continuation"], "postProcessing", "continuation", "folds.json")
    folds = json.load(open(folds_path)) if os.path.isfile(folds_path) else {}
    store_path = os.path.join(cases["continuation"], "postProcessing", "aeroStore", "solves.json")
    samples = json.load(open(store_path))["samples"] if os.path.isfile(store_path) else []
    kinds = {}
    for s in samples:
        kinds[s.get("kind")] = kinds.get(s.get("kind"), 0) + 1
    out["continuation"] = {
        "exit": rc, "wall_s": round(wall, 1), "complete": folds.get("complete"),
        "flowSolves": (folds.get("cost") or {}).get("flowSolves", folds.get("flowSolves")),
        "storedSamples": len(samples), "solvesByKind": kinds,
        "verifiedByKind": {k: sum(1 for v in folds.get("verifications") or [] if v.get("sampleKind") == k)
                           for k in {v.get("sampleKind") for v in folds.get("verifications") or []}},
        "flowIterations": sum(int(s.get("iterations") or 0) for s in samples),
        "flowSolveWall_s": (folds.get("cost") or {}).get("flowSolveWall_s"),
        "U_range_m_s": [0, umax], "snapThrough_m_s": folds.get("snapThrough_m_s"),
        "snapBack_m_s": folds.get("snapBack_m_s"), "branches": len(folds.get("branches") or [])}
    write()
    ok = rc in (0, 3)   # continuationStudy.py's 3: finished but incomplete; its cost is measured all the same
    for scheme in a.schemes:
        case = cases["loop-" + scheme]
        rc2, wall2 = run([PYTHON, os.path.join(HERE, "velocityLoop.py"), case, "--apps", apps],
                         case, env, os.path.join(work, f"loop-{scheme}.log"))
        out["loops"][scheme] = dict(exit=rc2, wall_s=round(wall2, 1), **loop_record(case))
        out["loops"][scheme]["ratio"] = cost_ratio(out["continuation"], out["loops"][scheme])
        ok = ok and rc2 == 0
        write()
    first = out["loops"][a.schemes[0]]
    out["loop"], out["ratio"] = first, first["ratio"]
    write()
    print(json.dumps(out, indent=1))
    return 0 if ok else 1


if __name__ == "__main__":
    argv = sys.argv[1:]
    sys.exit(main_cost(argv[1:]) if argv[:1] == ["cost"] else main_compare(argv))
