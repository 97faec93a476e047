#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Mesh convergence of the CONSISTENT coupled state (the shell in equilibrium
under the flow around its own shape; each mesh level its own state).

Usage: bench/meshStudy.py CASE --out DIR [--apps DIR] [--np N]
           [--levels coarse,medium,fine,xfine] [--velocities 15,25,35]
           [--runs LEVEL:U,...] [--variant NAME] [--record CSV] [--analyse]

One moving-mesh coupled solve (apps/shellSimpleFoam through the Python
MovingMeshSolver, exactly as bench/couplingSchemes.py runs its movingMesh
steps: velocityLoop.Context + coupling.MovingMesh.advance) per (level, U),
each on a fresh mesh of that level from the consistent coarse state at U of
the loop record (--record, default docs/benchmarks/loops/loop-movingMesh.csv,
its upward branch) with a uniform flow start. The levels are the files of
CASE/system/meshLevels; h/h_coarse = coarse's backgroundCells / the level's.

Measured per solve: cells, flow iterations, wall time, peak memory (VmHWM
of /proc/PID/status, polled once a second, of every process of this run's
process tree: the largest over the solver's ranks, and the largest
snappyHexMesh), remeshes, final coupled residual, converged, drag, lift,
generalised forces, q.

DIR/meshStudy.json holds every finished solve (written after each; a
finished (variant, level, U, np) is not run again: a killed run resumes),
DIR/work the solves' logs and coupling records (meshes pruned). The analysis
(each U, each quantity: the three finest converged levels, the observed
order p from the generalised Richardson equation for unequal ratios solved
by bisection, the extrapolated value, every level's error against it, the
GCI of the finest two with Fs = 1.25, oscillatory or divergent convergence
flagged) goes to DIR/meshStudy.csv and DIR/meshStudy.png. --analyse only
redoes the analysis. --variant labels the solves of another CASE (e.g. a
copy with kOmegaSST); the analysis uses the variant 'kEpsilon' at the np
given."""
import argparse
import json
import math
import os
import re
import shutil
import sys
import threading
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(HERE, "..", "scripts"))

import couplingSchemes  # noqa: E402
import velocityLoop  # noqa: E402
from snapfoamloop import coupling  # noqa: E402
from snapfoamloop.config import LoopConfig  # noqa: E402

QUANTITIES = ("drag", "lift", "F_q1", "F_q3", "F_q4", "q1", "q3", "q4")
FS = 1.25                # Roache's safety factor for three or more grids
P_FORMAL = 2.0           # formal order of the discretisation (linearUpwind / limitedLinear, Gauss linear)
SCHEME = "movingMesh"   # every solve of the study: one coupled shellSimpleFoam solve (in every csv row)
DEFAULT_RECORD = os.path.join(HERE, "..", "docs", "benchmarks", "loops", "loop-movingMesh.csv")


# -- inputs ---------------------------------------------------------------------
def level_factor(case, level):
    """Cell size of coarse / cell size of the level (backgroundCells x; the
    refinement levels are the same on every level)."""
    def bg(name):
        with open(os.path.join(case, "system", "meshLevels", name)) as f:
            m = re.search(r"^\s*backgroundCells\s*\(\s*(\d+)", f.read(), re.M)
        if not m:
            raise SystemExit(f"{case}/system/meshLevels/{name}: no backgroundCells")
        return int(m.group(1))
    return bg(level) / bg("coarse")


def record_states(record):
    """{U: q} of the upward branch of a loop record (a loop.csv), read by
    couplingSchemes.loop_states."""
    return couplingSchemes.loop_states(os.path.abspath(record))


# -- peak memory ----------------------------------------------------------------
class MemoryMonitor(threading.Thread):
    """Peak resident memory (VmHWM, kB) of every descendant process of this
    one, by process name, polled every `interval` s. VmHWM is the kernel's
    high-water mark of each process, so the poll misses only growth in a
    process's last interval."""

    def __init__(self, interval=1.0):
        super().__init__(daemon=True)
        self.interval, self.peak, self.stop_flag = interval, {}, threading.Event()
        self.peak_sum = {}   # name -> largest sum of VmRSS over its live processes at one poll

    def run(self):
        me = os.getpid()
        while not self.stop_flag.wait(self.interval):
            self.sample(me)

    def sample(self, me):
        parent, names = {}, {}
        for pid in os.listdir("/proc"):
            if not pid.isdigit():
                continue
            try:
                with open(f"/proc/{pid}/stat") as f:
                    s = f.read()
                rest = s[s.rindex(")") + 2:].split()
                parent[int(pid)] = int(rest[1])
                names[int(pid)] = s[s.index("(") + 1:s.rindex(")")]
            except (OSError, ValueError):
                continue
        mine = set()
        for pid in parent:
            p, seen = pid, 0
            while p in parent and p != me and seen < 64:
                p, seen = parent[p], seen + 1
            if p == me and pid != me:
                mine.add(pid)
        sums = {}
        for pid in mine:
            try:
                with open(f"/proc/{pid}/status") as f:
                    st = f.read()
            except OSError:
                continue
            hwm = re.search(r"^VmHWM:\s*(\d+)", st, re.M)
            rss = re.search(r"^VmRSS:\s*(\d+)", st, re.M)
            name = names[pid]
            if hwm:
                self.peak[name] = max(self.peak.get(name, 0), int(hwm.group(1)))
            if rss:
                sums[name] = sums.get(name, 0) + int(rss.group(1))
        for name, v in sums.items():
            self.peak_sum[name] = max(self.peak_sum.get(name, 0), v)

    def stop(self):
        self.stop_flag.set()
        self.join()


# -- one solve ------------------------------------------------------------------
def key_of(s):
    return f"{s['variant']}|{s['level']}|{s['U']:g}|np{s['np']}"


def run_one(case, out_dir, apps, level, U, q0, np_, variant, log):
    cfg = LoopConfig(case)
    if "/" in level or not os.path.isfile(os.path.join(case, "system", "meshLevels", level)):
        raise SystemExit(f"no mesh level {level} in {case}/system/meshLevels")
    cfg.scheme, cfg.meshLevel, cfg.np = SCHEME, level, np_
    work = os.path.join(out_dir, "work", f"{variant}-{level}-U{U:g}-np{np_}")
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    ctx = velocityLoop.Context(case, work, apps, cfg, log)
    scheme = coupling.SCHEMES[SCHEME](ctx, cfg)
    mon = MemoryMonitor()
    mon.start()
    t0 = time.time()
    try:
        out = scheme.advance(U, q0, "solve")
    finally:
        mon.stop()
    s = couplingSchemes.summary(out, time.time() - t0)
    solver = "shellSimpleFoam"
    s.update(variant=variant, level=level, U=U, np=np_, start_q=list(q0),
             cells=out.solves[-1].get("cells"), runs=len(out.solves),
             cellsPerRun=[x.get("cells") for x in out.solves],
             peakRSSPerRank_MiB=round(mon.peak.get(solver, 0) / 1024, 1),
             peakRSSAllRanks_MiB=round(mon.peak_sum.get(solver, 0) / 1024, 1),
             peakRSSSnappyHexMesh_MiB=round(mon.peak.get("snappyHexMesh", 0) / 1024, 1),
             memoryMethod="VmHWM of /proc/PID/status polled every 1 s over this run's process tree "
                          "(per rank: the largest shellSimpleFoam process; all ranks: the largest sum of VmRSS)",
             date=time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()))
    s["F_q"] = s.pop("forces")
    velocityLoop.prune(work, set())   # meshes and fields go, logs and records stay
    s.update(stage_times(work) or {})
    return s


def work_dir(out_dir, s):
    return os.path.join(out_dir, "work", f"{s['variant']}-{s['level']}-U{s['U']:g}-np{s['np']}")


def stage_times(work):
    """From the logs the pruned work folder keeps, summed over the solve's
    runs (solve, solve.r1, ...): the coupled solver's last ClockTime and
    ExecutionTime (CPU of rank 0) and snappyHexMesh's meshing time, s."""
    out = {"solverClock_s": 0.0, "solverCPU_s": 0.0, "snappyHexMesh_s": 0.0}
    if not os.path.isdir(work):
        return None
    for d in sorted(os.listdir(work)):
        if not d.startswith("solve") or d.endswith(".failed"):
            continue
        try:
            with open(os.path.join(work, d, "log.shellSimpleFoam"), errors="replace") as f:
                m = re.findall(r"ExecutionTime = ([\d.eE+-]+) s\s+ClockTime = ([\d.eE+-]+) s", f.read())
            if m:
                out["solverCPU_s"] += float(m[-1][0])
                out["solverClock_s"] += float(m[-1][1])
            with open(os.path.join(work, d, "log.snappyHexMesh"), errors="replace") as f:
                m = re.findall(r"Finished meshing in = ([\d.eE+-]+) s", f.read())
            if m:
                out["snappyHexMesh_s"] += float(m[-1])
        except OSError:
            continue
    return out


def save(path, results):
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        json.dump(results, f, indent=1)
    os.replace(tmp, path)


# -- analysis -------------------------------------------------------------------
def value(s, name):
    if name == "drag" or name == "lift":
        return s[name]
    if name.startswith("F_q"):
        return s["F_q"][int({"1": 0, "3": 1, "4": 2}[name[3:]])]
    return s["q"][int({"1": 0, "3": 1, "4": 2}[name[1:]])]


def richardson(h, f):
    """Three levels h1 < h2 < h3 (finest first), values f1, f2, f3.
    The generalised Richardson equation for unequal ratios r21 = h2/h1,
    r32 = h3/h2 with f = f_ext + C h^p:
        (f3 - f2)/(f2 - f1) = r21^p (r32^p - 1)/(r21^p - 1),
    whose right side grows with p from ln r32/ln r21 at p -> 0; solved by
    bisection. Returns a dict with kind monotone | oscillatory | divergent |
    exact, and p, extrapolated value, GCI of the finest two where monotone."""
    (h1, h2, h3), (f1, f2, f3) = h, f
    r21, r32 = h2 / h1, h3 / h2
    e21, e32 = f2 - f1, f3 - f2
    out = {"r21": r21, "r32": r32, "e21": e21, "e32": e32,
           "relDiffFinestTwo": (f1 - f2) / f1 if f1 else None}
    if e21 == 0 or e32 == 0:
        out.update(kind="exact" if e21 == 0 and e32 == 0 else "undetermined")
        return out
    ratio = e32 / e21
    if ratio < 0:
        out.update(kind="oscillatory", ratio=ratio)
        return out

    def rhs(p):
        return r21 ** p * (r32 ** p - 1) / (r21 ** p - 1)
    lo, hi = 1e-6, 12.0
    if ratio <= rhs(lo):
        # increments that do not shrink with h as any positive power: divergent (or p ~ 0)
        out.update(kind="divergent", ratio=ratio)
        return out
    if ratio >= rhs(hi):
        out.update(kind="monotone (order above 12: treat as exact at the finest level)", ratio=ratio, p=None)
        return out
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if rhs(mid) < ratio:
            lo = mid
        else:
            hi = mid
    p = 0.5 * (lo + hi)
    ext = f1 + (f1 - f2) / (r21 ** p - 1)
    ea21 = abs((f1 - f2) / f1) if f1 else float("nan")
    out.update(kind="monotone", ratio=ratio, p=p, extrapolated=ext,
               gciFine=FS * ea21 / (r21 ** p - 1),
               gciMedium=FS * abs((f2 - f3) / f2) / (r32 ** p - 1) if f2 else None)
    # An observed order above the formal one is not asymptotic convergence
    # (noise of the solves, or cancelling errors): the conservative GCI and
    # extrapolation with p limited to the formal order (Roache)
    pl = min(p, P_FORMAL)
    out.update(pLimited=pl, extrapolatedLimited=f1 + (f1 - f2) / (r21 ** pl - 1),
               gciFineLimited=FS * ea21 / (r21 ** pl - 1), aboveFormalOrder=p > P_FORMAL)
    # the asymptotic-range check of Roache: GCI_32 / (r21^p GCI_21) ~ 1
    if out["gciMedium"] is not None and out["gciFine"]:
        out["asymptoticRatio"] = out["gciMedium"] / (r21 ** p * out["gciFine"])
    return out


def record_forces(record):
    """{U: {drag, lift, F_q1, F_q3, F_q4}} of the record's upward branch (the
    loop's coarse consistent state, reached from the previous velocity)."""
    import csv
    out = {}
    with open(record) as f:
        for r in csv.DictReader(f):
            if r["direction"] == "up":
                out[float(r["U_m_s"])] = {"drag": float(r["drag_N"]), "lift": float(r["lift_N"]),
                                          **{k: float(r[k]) for k in ("F_q1", "F_q3", "F_q4")}}
    return out


def reproducibility(results, record, np_, variant="kEpsilon"):
    """The coarse solve of this study (fresh mesh, uniform start) against the
    loop record's coarse state at the same U (mesh moved from the previous
    velocity, mapped start): the same level and equations, another history.
    Their difference is the floor below which level-to-level differences
    are not resolved (the coupling tolerance, the forces' settling rule)."""
    rec = record_forces(record)
    out = []
    for s in results["solves"]:
        if s["variant"] == variant and s["np"] == np_ and s["level"] == "coarse" and "error" not in s \
                and s["U"] in rec:
            out.append({"U": s["U"], **{f"{k}_relDiff": (value(s, k) - v) / v for k, v in rec[s["U"]].items()},
                        "record": rec[s["U"]]})
    return sorted(out, key=lambda d: d["U"])


def comparisons(results, np_):
    """Other variants (e.g. kOmegaSST) against kEpsilon at the same level, U
    and np; and np 1 against np (the same level and U): the speed-up
    S = T_1 / T_n and Amdahl's serial fraction f from S = 1 / (f + (1 - f)/n),
    f = (n/S - 1)/(n - 1), a model of the measured pair."""
    ok = {key_of(s): s for s in results["solves"] if "error" not in s}
    out = {"variants": [], "parallel": []}
    for s in ok.values():
        base = ok.get(f"kEpsilon|{s['level']}|{s['U']:g}|np{s['np']}")
        if s["variant"] != "kEpsilon" and base:
            out["variants"].append({
                "variant": s["variant"], "level": s["level"], "U": s["U"], "np": s["np"],
                "converged": s["converged"], "baseConverged": base["converged"],
                **{f"{k}_relDiff": (value(s, k) - value(base, k)) / value(base, k) for k in ("drag", "lift", "F_q1")},
                "wall_s": s["wall_s"], "baseWall_s": base["wall_s"], "flowIterations": s["flowIterations"],
                "baseFlowIterations": base["flowIterations"]})
        if s["variant"] == "kEpsilon" and s["np"] == 1:
            for n_s in ok.values():
                if n_s["variant"] == "kEpsilon" and n_s["np"] > 1 and n_s["level"] == s["level"] and n_s["U"] == s["U"]:
                    n = n_s["np"]
                    S = s["wall_s"] / n_s["wall_s"]
                    per_it = (s["wall_s"] / s["flowIterations"]) / (n_s["wall_s"] / n_s["flowIterations"])
                    out["parallel"].append({
                        "level": s["level"], "U": s["U"], "np": n, "wall1_s": s["wall_s"], "walln_s": n_s["wall_s"],
                        "iterations1": s["flowIterations"], "iterationsn": n_s["flowIterations"],
                        "speedup": S, "speedupPerIteration": per_it,
                        "serialFractionAmdahl": (n / S - 1) / (n - 1),
                        "serialFractionAmdahlPerIteration": (n / per_it - 1) / (n - 1),
                        "peakRSSPerRank1_MiB": s["peakRSSPerRank_MiB"], "peakRSSPerRankn_MiB": n_s["peakRSSPerRank_MiB"],
                        "peakRSSAllRanksn_MiB": n_s["peakRSSAllRanks_MiB"],
                        "drag_relDiff": (n_s["drag"] - s["drag"]) / s["drag"]})
    return out


def analyse(case, results, np_, variant="kEpsilon"):
    """Per U and quantity: the levels, their values, and the Richardson
    analysis of the three finest converged ones."""
    rows, summary = [], []
    solves = [s for s in results["solves"] if s["variant"] == variant and s["np"] == np_ and "error" not in s]
    for U in sorted({s["U"] for s in solves}):
        at = sorted((s for s in solves if s["U"] == U), key=lambda s: -s["h"])   # coarse first
        good = [s for s in at if s["converged"]]
        three = sorted(good, key=lambda s: s["h"])[:3]   # finest first
        for name in QUANTITIES:
            rich = richardson([s["h"] for s in three], [value(s, name) for s in three]) if len(three) == 3 else \
                {"kind": f"only {len(three)} converged levels"}
            if len(three) == 2:
                f1, f2 = value(three[0], name), value(three[1], name)
                rich["relDiffFinestTwo"] = (f1 - f2) / f1 if f1 else None
            ext = rich.get("extrapolated")
            summary.append(dict(U=U, quantity=name, levels="/".join(s["level"] for s in three), **rich))
            for s in at:
                v = value(s, name)
                rows.append({"U": U, "quantity": name, "level": s["level"], "h_over_hcoarse": round(s["h"], 4),
                             "cells": s["cells"], "value": v, "converged": int(bool(s["converged"])),
                             "wall_s": s["wall_s"], "solverClock_s": s.get("solverClock_s", ""), "solverCPU_s": s.get("solverCPU_s", ""),
                             "snappyHexMesh_s": s.get("snappyHexMesh_s", ""), "flowIterations": s["flowIterations"],
                             "peakRSSPerRank_MiB": s["peakRSSPerRank_MiB"],
                             "relErrorVsExtrapolated": (v - ext) / ext if ext else "",
                             "observedOrder": rich.get("p") if rich.get("p") is not None else "",
                             "convergence": rich["kind"], "extrapolated": ext if ext is not None else "",
                             "GCI_fine": rich.get("gciFine", ""),
                             "GCI_fine_pLimited2": rich.get("gciFineLimited", ""),
                             "extrapolated_pLimited2": rich.get("extrapolatedLimited", ""),
                             "relDiffFinestTwo": rich.get("relDiffFinestTwo", "")})
    return rows, summary


def write_csv(path, rows):
    import csv
    fields = ["scheme", "U", "quantity", "level", "h_over_hcoarse", "cells", "value", "converged", "wall_s", "solverClock_s", "solverCPU_s",
              "snappyHexMesh_s",
              "flowIterations", "peakRSSPerRank_MiB", "relErrorVsExtrapolated", "observedOrder", "convergence",
              "extrapolated", "GCI_fine", "GCI_fine_pLimited2", "extrapolated_pLimited2", "relDiffFinestTwo"]
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields)
        w.writeheader()
        w.writerows(dict(r, scheme=SCHEME) for r in rows)


def plot(rows, summary, path, case):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    plt.rcParams.update({"font.size": 11})
    fig, axes = plt.subplots(2, 2, figsize=(15, 11))
    axes = axes.ravel()
    Us = sorted({r["U"] for r in rows})
    colours = dict(zip(Us, ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple")))
    for ax, name, label in zip(axes[:3], ("drag", "lift", "F_q1"), ("drag", "lift", "F_q1")):
        named = set()
        for U in Us:
            rs = sorted((r for r in rows if r["U"] == U and r["quantity"] == name and r["converged"]),
                        key=lambda r: r["wall_s"])
            if not rs:
                continue
            if rs[0]["relErrorVsExtrapolated"] != "":
                pts = [(r["wall_s"], abs(r["relErrorVsExtrapolated"]) * 100, r["level"]) for r in rs]
                style, lab = "o-", f"U = {U:g} m/s"
            else:
                # no extrapolation (oscillatory, divergent, too few levels): against the finest level
                finest = min(rs, key=lambda r: r["h_over_hcoarse"])
                pts = [(r["wall_s"], abs(r["value"] - finest["value"]) / abs(finest["value"]) * 100, r["level"])
                       for r in rs if r is not finest]
                style, lab = "s--", f"U = {U:g} m/s: vs {finest['level']} ({rs[0]['convergence']})"
            pts = [(w, max(e, 1e-3), lv) for w, e, lv in pts]
            if not pts:
                continue
            ax.loglog([p[0] for p in pts], [p[1] for p in pts], style, color=colours[U], label=lab)
            for w, e, lv in pts:
                if lv not in named:   # each level named once per panel
                    named.add(lv)
                    ax.annotate(lv, (w, e), textcoords="offset points", xytext=(4, 4), fontsize=9)
        ax.axhline(2.0, color="grey", ls=":", lw=1)
        ax.set_xlabel("wall time per consistent solve (s, np 2, incl. meshing)")
        ax.set_ylabel(f"|{label} error| / |Richardson extrapolation| (%)")
        ax.set_title(f"{label}: relative error against cost (dotted: 2%)")
        ax.grid(alpha=0.3, which="both")
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=9)
    ax = axes[3]
    for U in Us:
        rs = sorted((r for r in rows if r["U"] == U and r["quantity"] == "drag"), key=lambda r: r["h_over_hcoarse"])
        ok = [r for r in rs if r["converged"]]
        ax.plot([r["h_over_hcoarse"] for r in ok], [r["value"] for r in ok], "o-", color=colours[U],
                label=f"U = {U:g} m/s")
        bad = [r for r in rs if not r["converged"]]
        if bad:
            ax.plot([r["h_over_hcoarse"] for r in bad], [r["value"] for r in bad], "x", color=colours[U], ms=9,
                    label=f"U = {U:g} m/s, not converged")
        sm = next((s for s in summary if s["U"] == U and s["quantity"] == "drag"), None)
        if sm and sm.get("extrapolated") is not None:
            import numpy as np
            h = np.linspace(0, 1, 50)
            f1, h1 = [(r["value"], r["h_over_hcoarse"]) for r in ok][0]
            C = (f1 - sm["extrapolated"]) / h1 ** sm["p"]
            ax.plot(h, sm["extrapolated"] + C * h ** sm["p"], "--", color=colours[U], lw=1)
            ax.plot([0], [sm["extrapolated"]], "*", color=colours[U], ms=12)
            ax.annotate(f"{sm['extrapolated']:.2f} N (p = {sm['p']:.2f})", (0, sm["extrapolated"]),
                        textcoords="offset points", xytext=(6, -12), fontsize=9)
    ax.set_xlim(-0.03, 1.05)
    ax.set_xlabel("cell size h / h_coarse")
    ax.set_ylabel("drag of the consistent state (N)")
    ax.set_title("drag against cell size (*: Richardson extrapolation, dashed: f_ext + C h^p)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=9)
    fig.suptitle(f"Mesh convergence of the consistent coupled state: {os.path.basename(case)}, scheme {SCHEME} "
                 "(shellSimpleFoam), kEpsilon\nlevels coarse/medium/fine/xfine: h_coarse / 1, 1.5, 2, 3; each level its own "
                 "consistent state", fontsize=13)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def print_summary(summary, log):
    for s in summary:
        if s["quantity"] not in ("drag", "lift", "F_q1", "F_q3", "F_q4"):
            continue
        if s.get("p") is not None:
            log(f"  U {s['U']:g} {s['quantity']:>5} ({s['levels']}): order {s['p']:.2f}, extrapolated "
                f"{s['extrapolated']:.5g}, GCI_fine {100 * s['gciFine']:.2f}%"
                + (f" (p above the formal {P_FORMAL:g}: with p = {P_FORMAL:g} extrapolated "
                   f"{s['extrapolatedLimited']:.5g}, GCI_fine {100 * s['gciFineLimited']:.2f}%)"
                   if s["aboveFormalOrder"] else "")
                + f", finest two differ {100 * s['relDiffFinestTwo']:+.2f}%")
        else:
            rd = s.get("relDiffFinestTwo")
            log(f"  U {s['U']:g} {s['quantity']:>5} ({s['levels']}): {s['kind']}"
                + (f", finest two differ {100 * rd:+.2f}%" if rd is not None else ""))


def estimate(results, case, level, np_):
    """Wall time of a solve at `level`: the mean of the measured ones at that
    level, else the finest measured level's scaled with (h ratio)^3.3
    (cells ~ h^-3, iterations growing slowly)."""
    ok = [s for s in results["solves"] if s["np"] == np_ and "error" not in s]
    same = [s["wall_s"] for s in ok if s["level"] == level]
    if same:
        return sum(same) / len(same)
    if not ok:
        return None
    f = level_factor(case, level)
    ref = max(ok, key=lambda s: 1 / s["h"])
    walls = [s["wall_s"] for s in ok if s["level"] == ref["level"]]
    return sum(walls) / len(walls) * (f * ref["h"]) ** 3.3


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("case")
    ap.add_argument("--out", required=True)
    ap.add_argument("--apps", default=os.path.join(os.environ.get("SNAPFOAM_BUILD_DIR", "build"), "apps"))
    ap.add_argument("--np", type=int, default=2)
    ap.add_argument("--levels", default="coarse,medium,fine,xfine")
    ap.add_argument("--velocities", default="15,25,35")
    ap.add_argument("--runs", help="explicit LEVEL:U list instead of levels x velocities (in this order)")
    ap.add_argument("--variant", default="kEpsilon", help="label of CASE's flow model (e.g. kOmegaSST for a copy)")
    ap.add_argument("--record", default=DEFAULT_RECORD)
    ap.add_argument("--analyse", action="store_true", help="no solves: the analysis of the stored ones")
    a = ap.parse_args(argv)
    case, out_dir, apps = (os.path.abspath(p) for p in (a.case, a.out, a.apps))
    os.makedirs(out_dir, exist_ok=True)
    result_path = os.path.join(out_dir, "meshStudy.json")
    results = json.load(open(result_path)) if os.path.isfile(result_path) else {"solves": []}

    def log(msg):
        print(msg, flush=True)

    if a.runs:
        runs = [(r.split(":")[0], float(r.split(":")[1])) for r in a.runs.split(",")]
    else:
        runs = [(lv, float(U)) for lv in a.levels.split(",") for U in a.velocities.split(",")]
    states = record_states(a.record)
    if not a.analyse:
        todo = []
        for level, U in runs:
            k = f"{a.variant}|{level}|{U:g}|np{a.np}"
            if k in {key_of(s) for s in results["solves"] if "error" not in s}:   # a failed one is tried again
                log(f"meshStudy: {level} at {U:g} m/s ({a.variant}, np {a.np}) done: skipped")
                continue
            if U not in states:
                raise SystemExit(f"no consistent state at {U:g} m/s in {a.record} (upward branch)")
            todo.append((level, U))
        t_start = time.time()
        for i, (level, U) in enumerate(todo):
            left = [estimate(results, case, lv, a.np) for lv, _ in todo[i:]]
            eta = f"{sum(left) / 60:.0f} min" if all(v is not None for v in left) else "unknown (no solve measured yet)"
            log(f"== meshStudy solve {i + 1}/{len(todo)}: {level} (h/h_coarse {1 / level_factor(case, level):.3g}) "
                f"at {U:g} m/s, {a.variant}, np {a.np}; elapsed {(time.time() - t_start) / 60:.1f} min, "
                f"estimated left {eta} [{time.strftime('%H:%M:%S', time.gmtime())} UTC]")
            try:
                s = run_one(case, out_dir, apps, level, U, states[U], a.np, a.variant, log)
            except Exception as e:   # recorded, not used; the study goes on
                s = {"variant": a.variant, "level": level, "U": U, "np": a.np, "error": str(e)[-2000:],
                     "converged": False}
                log(f"== {level} at {U:g} m/s FAILED: {e}")
            s["h"] = 1 / level_factor(case, level)
            results["solves"] = [x for x in results["solves"] if key_of(x) != key_of(s)] + [s]
            save(result_path, results)
            if "error" not in s:
                log(f"== {level} at {U:g} m/s: {s['cells']} cells, {s['wall_s']:.0f} s, {s['flowIterations']} "
                    f"iterations, {s['remeshes']} remeshes, residual {s['residual']}, {s['end']}, "
                    f"drag {s['drag']:.5g} N, lift {s['lift']:.5g} N, F_q {s['F_q']}, peak RSS per rank "
                    f"{s['peakRSSPerRank_MiB']} MiB")
            rows, summary = analyse(case, results, a.np)
            write_csv(os.path.join(out_dir, "meshStudy.csv"), rows)
    for s in results["solves"]:
        if "error" not in s and "solverClock_s" not in s:
            st = stage_times(work_dir(out_dir, s))
            if st:
                s.update(st)
    rows, summary = analyse(case, results, a.np)
    results["analysis"] = summary
    results["coarseAgainstLoopRecord"] = reproducibility(results, a.record, a.np)
    results["comparisons"] = comparisons(results, a.np)
    save(result_path, results)
    for d in results["comparisons"]["variants"]:
        log(f"  {d['variant']} against kEpsilon, {d['level']} at {d['U']:g} m/s: drag {100 * d['drag_relDiff']:+.2f}%, "
            f"lift {100 * d['lift_relDiff']:+.2f}%, F_q1 {100 * d['F_q1_relDiff']:+.2f}%, wall {d['wall_s']:.0f} s against "
            f"{d['baseWall_s']:.0f} s, converged {d['converged']}")
    for d in results["comparisons"]["parallel"]:
        log(f"  np 1 against np {d['np']}, {d['level']} at {d['U']:g} m/s: {d['wall1_s']:.0f} s / {d['walln_s']:.0f} s, "
            f"speed-up {d['speedup']:.2f} (per iteration {d['speedupPerIteration']:.2f}), Amdahl serial fraction "
            f"{d['serialFractionAmdahl']:.2f} (per iteration {d['serialFractionAmdahlPerIteration']:.2f}), peak RSS per "
            f"rank {d['peakRSSPerRank1_MiB']} / {d['peakRSSPerRankn_MiB']} MiB")
    for d in results["coarseAgainstLoopRecord"]:
        log(f"  coarse at {d['U']:g} m/s against the loop record (same level, another history): drag "
            f"{100 * d['drag_relDiff']:+.2f}%, lift {100 * d['lift_relDiff']:+.2f}%, F_q1 {100 * d['F_q1_relDiff']:+.2f}%")
    write_csv(os.path.join(out_dir, "meshStudy.csv"), rows)
    if rows:
        plot(rows, summary, os.path.join(out_dir, "meshStudy.png"), case)
    print_summary(summary, log)


if __name__ == "__main__":
    main()
