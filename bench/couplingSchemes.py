#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Per consistent velocity: the fixed point (a fresh mesh per shape) against
the moving-mesh coupled solver (apps/shellSimpleFoam), side by side, in one run.

Usage: bench/couplingSchemes.py CASE --out DIR [--apps DIR] [--np N]
                                [--pairs 5:10,15:20,25:27.5,32.5:35]
                                [--schemes fixedPoint,movingMesh]
                                [--loop LOOP_CSV] [--unscaledStart]

For each pair U_prev:U and each scheme, both from the same start state
q_n (the consistent state at U_prev of CASE/postProcessing/loop/loop.csv, or
of --loop, the upward branch; the unloaded state for U_prev = 0): a warm-up step at U_prev
(untimed: it gives the scheme the previous velocity's solution its loop step
would start from: fields to map for the fixed point, a mesh to move for the
moving mesh), then the timed step at U from the warm-up's state. Measured per
timed step: wall time, the CPU time of every process it ran (user + system,
getrusage of the driver and its children: all ranks, meshing and mapping tools; a cost that a
busy machine stretches far less than the wall time), the load average before
and after, flow solves (meshes), flow iterations, remeshes, the final coupled
residual, converged or not, drag, lift, generalised forces.
Writes DIR/couplingSchemes.json (every step, resumable: a finished pair is
not run again) and DIR/couplingSchemes.csv, and prints the table with the
wall-time and CPU-time ratios and the drag difference. CASE is not modified (the steps run
in DIR/work, where their logs and coupling records stay).

The start of each timed step is the warm-up's solution rescaled from U_prev
to U (apps/shellScaleFields, both schemes, as the loop does); --unscaledStart
maps it as solved (the loop before the rescaling), to measure what it saves."""
import argparse
import csv
import json
import os
import resource
import shutil
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "scripts"))

import velocityLoop  # noqa: E402
from snapfoamloop import coupling  # noqa: E402
from snapfoamloop.config import LoopConfig  # noqa: E402


def loop_states(path):
    """{U: q} of the upward branch of a loop record (loop.csv: the
    coordinates are the columns between scheme and drag_N, any number)."""
    with open(path) as f:
        rows = list(csv.DictReader(f))
    header = list(rows[0]) if rows else []
    if "scheme" not in header or "drag_N" not in header:
        raise SystemExit(f"{path}: not a loop record (no scheme and drag_N columns)")
    names = header[header.index("scheme") + 1:header.index("drag_N")]
    if not names:
        raise SystemExit(f"{path}: no coordinate columns between scheme and drag_N")
    out = {}
    for r in rows:
        if r["direction"] == "up":
            out[float(r["U_m_s"])] = [float(r[n]) for n in names]
    return out


def cpu_seconds():
    """User + system seconds of this driver and every finished child process
    (and theirs)."""
    return sum(r.ru_utime + r.ru_stime for r in (resource.getrusage(resource.RUSAGE_SELF),
                                                 resource.getrusage(resource.RUSAGE_CHILDREN)))


class Timer:
    """Wall time, children's CPU time and the load average of one step."""
    def __init__(self):
        self.wall0, self.cpu0, self.load0 = time.time(), cpu_seconds(), os.getloadavg()[0]

    def done(self):
        return {"wall": time.time() - self.wall0, "cpu": cpu_seconds() - self.cpu0,
                "load": [round(self.load0, 2), round(os.getloadavg()[0], 2)]}


def summary(out, wall, cpu=None, load=None):
    """One step's record; cpu (children's CPU seconds) and load when measured."""
    its = sum(s["iterations"] for s in out.solves)
    timing = {"wall_s": round(wall, 2)}
    if cpu is not None:
        timing.update(cpu_s=round(cpu, 2), loadAverage=load)
    return {**timing, "flowSolves": len(out.solves), "flowIterations": its,
            "remeshes": out.remeshes if out.remeshes is not None else max(0, len(out.solves) - 1),
            "freshMeshes": sum(1 for s in out.solves if s.get("mesh", "fresh") == "fresh"),
            "residual": out.residual, "converged": out.converged, "end": out.coupled_end or out.end,
            "snapped": out.snapped, "drag": out.flow.drag, "lift": out.flow.lift,
            "forces": out.flow.forces, "q": out.q}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("case")
    ap.add_argument("--out", required=True)
    ap.add_argument("--apps", default=os.path.join(os.environ.get("SNAPFOAM_BUILD_DIR", "build"), "apps"))
    ap.add_argument("--np", type=int)
    ap.add_argument("--pairs", default="5:10,15:20,25:27.5,32.5:35")
    ap.add_argument("--schemes", default="fixedPoint,movingMesh")
    ap.add_argument("--loop", help="the loop record with the start states (default CASE/postProcessing/loop/loop.csv)")
    ap.add_argument("--unscaledStart", action="store_true",
                    help="map the previous velocity's fields as solved, not rescaled to the new velocity")
    a = ap.parse_args(argv)
    case, out_dir, apps = (os.path.abspath(p) for p in (a.case, a.out, a.apps))
    os.makedirs(out_dir, exist_ok=True)
    result_path = os.path.join(out_dir, "couplingSchemes.json")
    results = json.load(open(result_path)) if os.path.isfile(result_path) else {"steps": []}
    done = {(s["pair"], s["scheme"]) for s in results["steps"]}
    states = loop_states(os.path.abspath(a.loop) if a.loop else
                         os.path.join(case, "postProcessing", "loop", "loop.csv"))
    pairs = [tuple(float(v) for v in p.split(":")) for p in a.pairs.split(",")]

    def log(msg):
        print(msg, flush=True)

    for U_prev, U in pairs:
        for name in a.schemes.split(","):
            key = f"{U_prev:g}:{U:g}"
            if (key, name) in done:
                continue
            cfg = LoopConfig(case)
            cfg.scheme = name
            if a.np:
                cfg.np = a.np
            work = os.path.join(out_dir, "work", f"{name}-{key.replace(':', '-')}")
            shutil.rmtree(work, ignore_errors=True)
            os.makedirs(work)
            ctx = velocityLoop.Context(case, work, apps, cfg, log)
            for solver in (ctx.solver, ctx.moving):
                if solver is not None:
                    solver.scale_start = not a.unscaledStart
            scheme = coupling.SCHEMES[name](ctx, cfg)
            n = len(next(iter(states.values())))
            q_n = states.get(U_prev) if U_prev > 0 else ctx.shell([0.0] * n, [0.0] * n)["q"]
            if q_n is None:
                raise SystemExit(f"no consistent state at {U_prev} m/s in {case}/postProcessing/loop/loop.csv")
            log(f"== {name} {key}: warm-up at {U_prev:g} m/s")
            t = Timer()
            warm = scheme.advance(U_prev, q_n, "warm")
            warm_s = summary(warm, **t.done())
            log(f"== {name} {key}: timed step at {U:g} m/s")
            t = Timer()
            out = scheme.advance(U, warm.q, "step")
            s = summary(out, **t.done())
            s.update(pair=key, scheme=name, U=U, warmUp=warm_s, np=cfg.np, scaledStart=not a.unscaledStart)
            log(f"== {name} {key}: {s['wall_s']} s ({s['cpu_s']} s CPU, load {s['loadAverage']}), "
                f"{s['flowSolves']} solves, {s['flowIterations']} iterations, "
                f"residual {s['residual']}, {s['end']}, drag {s['drag']:.4g} N")
            results["steps"].append(s)
            tmp = result_path + ".tmp"
            with open(tmp, "w") as f:
                json.dump(results, f, indent=1)
            os.replace(tmp, result_path)
            velocityLoop.prune(work, set())   # meshes and fields go, logs and records stay

    rows = []
    by = {(s["pair"], s["scheme"]): s for s in results["steps"]}
    for U_prev, U in pairs:
        key = f"{U_prev:g}:{U:g}"
        fp, mm = by.get((key, "fixedPoint")), by.get((key, "movingMesh"))
        for s in (fp, mm):
            if s:
                rows.append({k: s.get(k) for k in ("U", "scheme", "wall_s", "cpu_s", "flowSolves", "flowIterations",
                                                   "remeshes", "residual", "converged", "end", "drag", "lift")})
        if fp and mm:
            rows.append({"U": U, "scheme": "ratio fixedPoint/movingMesh",
                         "wall_s": round(fp["wall_s"] / mm["wall_s"], 2),
                         "cpu_s": round(fp["cpu_s"] / mm["cpu_s"], 2) if fp.get("cpu_s") and mm.get("cpu_s") else None,
                         "drag": f"{100 * (mm['drag'] - fp['drag']) / fp['drag']:+.2f}%"})
    with open(os.path.join(out_dir, "couplingSchemes.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=["U", "scheme", "wall_s", "cpu_s", "flowSolves", "flowIterations", "remeshes",
                                          "residual", "converged", "end", "drag", "lift"])
        w.writeheader()
        w.writerows(rows)
    for r in rows:
        print("  ".join(f"{k}={v}" for k, v in r.items()))
    plot(results["steps"], os.path.join(out_dir, "couplingSchemes.png"), case)


def plot(steps, path, case):
    """Wall time and flow iterations per consistent velocity, each scheme,
    and the drag of each (the agreement)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.6))
    for name, colour, dx in (("fixedPoint", "tab:blue", -0.4), ("movingMesh", "tab:orange", 0.4)):
        ss = sorted((s for s in steps if s["scheme"] == name), key=lambda s: s["U"])
        if not ss:
            continue
        U = [s["U"] for s in ss]
        axes[0].bar([u + dx for u in U], [s["wall_s"] for s in ss], width=0.8, color=colour, label=name)
        axes[1].bar([u + dx for u in U], [s["flowIterations"] for s in ss], width=0.8, color=colour, label=name)
        for s in ss:
            axes[0].annotate(f"{s['flowSolves']} mesh{'es' if s['flowSolves'] != 1 else ''}",
                             (s["U"] + dx, s["wall_s"]), ha="center", va="bottom", fontsize=8)
        axes[2].plot(U, [s["drag"] for s in ss], "o-" if name == "fixedPoint" else "s--", color=colour,
                     label=name)
    for ax in axes[:2]:
        ax.set_ylim(0, 1.25 * ax.get_ylim()[1])   # room for the labels and the legend
    axes[0].set_ylabel("wall time per consistent velocity (s)")
    axes[1].set_ylabel("flow iterations per consistent velocity")
    axes[2].set_ylabel("drag (N)")
    for ax in axes:
        ax.set_xlabel("U (m/s)")
        ax.grid(alpha=0.3)
        ax.legend()
    fig.suptitle(f"Fixed point (a fresh mesh per shape) against the moving mesh (shellSimpleFoam): "
                 f"{os.path.basename(case)}, each step from the same consistent state")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    main()
