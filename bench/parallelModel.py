#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Speed-up and memory per rank of one flow solve against the number of ranks,
and the fine-mesh loop's wall time on n ranks: a model from measured inputs
(issue 11, "Parallel" and "Past one machine"). Nothing is run here.

    bench/parallelModel.py [--timing docs/benchmarks/parallelTiming.json]
                           [--mesh docs/benchmarks/meshStudy.json] [--out docs/benchmarks]

Inputs (each named in the output):
- seconds per SIMPLE iteration at np 1 and np 2 of one coarse solve, for every
  pair in --timing (bench/flowHardCases.py --cases np2,np1; the seed's quiet
  pair is in the file too); Amdahl's serial fraction f from each pair,
  1/S = f + (1 - f)/2, clipped to [0, 1]: S(n) = 1 / (f + (1 - f)/n);
- memory per rank: peak RSS per rank = M0 + m x cells / n, a least-squares
  fit over the mesh study's solves (shellSimpleFoam, np 2, three levels) and,
  for simpleFoam, the np 1 / np 2 pair of --timing;
- the fine-mesh loop: the measured coarse loops (loops/compareLoops.json:
  flow solves, each on a fresh mesh, and flow iterations per scheme), the fine level's iterations 1.42
  times coarse's and its cost per iteration and per mesh in proportion to the
  cells (7.22 times), one solve at a time on n ranks:
  T(n) = meshes x t_mesh + iterations x t1 x (f + (1 - f)/n).
Writes OUT/parallelModel.csv and OUT/parallelModel.png, prints the tables."""
import argparse
import csv
import json
import os

HERE = os.path.dirname(os.path.abspath(__file__))
BENCH = os.path.join(HERE, "..", "docs", "benchmarks")
RANKS = (1, 2, 4, 8, 16, 32, 64, 128)
COARSE_CELLS, FINE_CELLS = 50836, 367264      # "Flow solve" and the mesh study (docs/benchmarks.md)
FINE_ITERATIONS_RATIO = 254 / 179             # one solve at 25 m/s, fine / coarse (docs/results.md section 3)
MESH_SECONDS_COARSE = 4.4                     # snappyHexMesh, coarse, serial ("Flow solve")


def amdahl(t1, t2):
    S = t1 / t2
    return S, min(max(2.0 / S - 1.0, 0.0), 1.0)


def fit_memory(points):
    """Least squares y = M0 + m x over (x = cells per rank, y = MiB per rank)."""
    n = len(points)
    mx = sum(x for x, _ in points) / n
    my = sum(y for _, y in points) / n
    m = sum((x - mx) * (y - my) for x, y in points) / sum((x - mx) ** 2 for x, _ in points)
    return my - m * mx, m


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--timing", default=os.path.join(BENCH, "parallelTiming.json"))
    ap.add_argument("--mesh", default=os.path.join(BENCH, "meshStudy.json"))
    ap.add_argument("--loops", default=os.path.join(BENCH, "loops", "compareLoops.json"))
    ap.add_argument("--out", default=BENCH)
    a = ap.parse_args()
    timing = json.load(open(a.timing))
    pairs = []
    for p in timing["pairs"]:
        S, f = amdahl(p["secondsPerIteration_np1"], p["secondsPerIteration_np2"])
        pairs.append(dict(p, speedUp=S, f=f))
        print(f"pair {p['label']}: {p['secondsPerIteration_np1']:.3f} / {p['secondsPerIteration_np2']:.3f} s per "
              f"iteration, S(2) = {S:.2f}, f = {f:.2f} ({p['load']})")

    mesh = json.load(open(a.mesh))
    pts = [(s["cells"] / s["np"], s["peakRSSPerRank_MiB"]) for s in mesh["solves"]
           if s.get("converged") and s.get("variant", "kEpsilon") == "kEpsilon" and s.get("peakRSSPerRank_MiB")
           and s["level"] in ("coarse", "medium", "fine")]
    M0, m = fit_memory(pts)
    print(f"memory per rank, shellSimpleFoam (mesh study, {len(pts)} solves at np 2): {M0:.0f} MiB + "
          f"{1000 * m:.2f} MiB per 1000 cells of the rank")
    simple = [(COARSE_CELLS / r["np"], r["peakRSSPerRank_MiB"]) for r in timing.get("memory", [])]
    M0s, ms = fit_memory(simple) if len(simple) >= 2 else (None, None)
    if M0s is not None:
        print(f"memory per rank, simpleFoam (np 1 / np 2 pair): {M0s:.0f} MiB + {1000 * ms:.2f} MiB per 1000 cells")

    loops = json.load(open(a.loops))["totals"]
    ratio = FINE_CELLS / COARSE_CELLS
    t_mesh = MESH_SECONDS_COARSE * ratio
    rows = []
    for n in RANKS:
        row = {"ranks": n, "memoryPerRankFine_MiB": round(M0 + m * FINE_CELLS / n),
               "memoryPerRankCoarse_MiB": round(M0 + m * COARSE_CELLS / n)}
        for p in pairs:
            t1 = p["secondsPerIteration_np1"] * ratio
            row[f"speedUp_{p['label']}"] = round(1.0 / (p["f"] + (1 - p["f"]) / n), 3)
            for scheme in ("movingMesh", "fixedPoint"):
                its = loops[scheme]["iterations"] * FINE_ITERATIONS_RATIO
                meshes = loops[scheme]["flowSolves"]   # a fresh mesh per flow solve (21 and 55, "The whole loop")
                T = meshes * t_mesh + its * t1 * (p["f"] + (1 - p["f"]) / n)
                row[f"fineLoop_{scheme}_{p['label']}_min"] = round(T / 60, 1)
        rows.append(row)
    os.makedirs(a.out, exist_ok=True)
    with open(os.path.join(a.out, "parallelModel.csv"), "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    keys = list(rows[0])
    print("| " + " | ".join(keys) + " |")
    print("|" + "---|" * len(keys))
    for r in rows:
        print("| " + " | ".join(str(r[k]) for k in keys) + " |")

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(1, 3, figsize=(13, 4))
    for p in pairs:
        ax[0].plot(RANKS, [r[f"speedUp_{p['label']}"] for r in rows], "o-", label=f"f = {p['f']:.2f} ({p['label']})")
        ax[1].plot(RANKS, [r[f"fineLoop_movingMesh_{p['label']}_min"] for r in rows], "o-",
                   label=f"movingMesh, f = {p['f']:.2f}")
        ax[1].plot(RANKS, [r[f"fineLoop_fixedPoint_{p['label']}_min"] for r in rows], "s--",
                   label=f"fixedPoint, f = {p['f']:.2f}")
        ax[0].plot([1, 2], [1, p["speedUp"]], "k*", ms=10)
    ax[0].plot(RANKS, RANKS, ":", color="grey", label="linear")
    ax[0].set(xscale="log", yscale="log", xlabel="ranks n", ylabel="speed-up S(n) (model; * measured)",
              title="one coarse solve: Amdahl")
    ax[1].set(xscale="log", xlabel="ranks n of the one running solve", ylabel="fine loop 0-35-0 m/s (min)",
              title="fine-mesh loop (model)")
    ax[2].plot(RANKS, [r["memoryPerRankFine_MiB"] for r in rows], "o-", label="fine (model)")
    ax[2].plot(RANKS, [r["memoryPerRankCoarse_MiB"] for r in rows], "s-", label="coarse (model)")
    ax[2].plot([2] * len(pts), [s[1] for s in pts], "k*", ms=10, label="measured, np 2 (coarse, medium, fine)")
    ax[2].set(xscale="log", xlabel="ranks n", ylabel="peak memory per rank (MiB)", title="memory per rank")
    for x in ax:
        x.grid(True, which="both", alpha=0.3)
        x.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(a.out, "parallelModel.png"), dpi=110)
    print(f"wrote {os.path.join(a.out, 'parallelModel.csv')} and parallelModel.png")


if __name__ == "__main__":
    main()
