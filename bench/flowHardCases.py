#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Hard flow cases and the cost of one solve on one and two processes.

Usage: bench/flowHardCases.py CASE --out DIR [--apps DIR] [--cases NAMES] [--analyse]

Cases (names for --cases, comma separated; default all):
  U1          1 m/s on the unloaded shape (Re ~ 7e3 on the 0.1 m curl)
  U50         50 m/s on the unloaded shape
  flat        25 m/s on the nearly flat shell aligned with the flow, q = (0.5, 0, -0.5)
  np1, np2    25 m/s on q(25) of the moving-mesh loop record, -np 1 and -np 2 (speed-up,
              memory per rank, Amdahl's serial fraction as a model)
Every solve is the loop's own single-solve path (foamrun.FlowSolver: fresh
coarse mesh, uniform start, the case's stopping rule; a failed or unsettled
first attempt is retried once with the safe settings, and a failure is
reported with the tool's message), run once. Peak memory: VmHWM of the
solver processes (meshStudy.MemoryMonitor). DIR/flowHardCases.json
(resumable), .csv."""
import json
import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import flowKnobs as fk  # noqa: E402

UNLOADED = os.path.join("postProcessing", "shellEquilibria", "thresholds.json")


def unloaded(case):
    with open(os.path.join(case, UNLOADED)) as f:
        d = json.load(f)["unloaded"]
    return [d["q1"], d["q3"], d["q4"]]


def main(argv=None):
    import meshStudy
    ap = fk.study_parser(__doc__, np_option=False)
    ap.add_argument("--cases", default="U1,U50,flat,np1,np2")
    ap.add_argument("--analyse", action="store_true")
    a = ap.parse_args(argv)
    case, out_dir, apps, path, results = fk.open_study(a, "flowHardCases")
    q0 = unloaded(case)
    spec = {"U1": (q0, 1.0, 2, "unloaded shape"), "U50": (q0, 50.0, 2, "unloaded shape"),
            "flat": ([0.5, 0.0, -0.5], 25.0, 2, "nearly flat, aligned with the flow"),
            "np1": (fk.states()[25.0], 25.0, 1, "q(25) of loop-movingMesh"),
            "np2": (fk.states()[25.0], 25.0, 2, "q(25) of loop-movingMesh")}
    if not a.analyse:
        for name in a.cases.split(","):
            if any(r["name"] == name for r in results["runs"]):
                fk.log_print(f"{name}: done, skipped")
                continue
            q, U, np_, what = spec[name]
            folder = os.path.join(out_dir, "work", name)
            fk.log_print(f"{name}: {U:g} m/s, q = {q} ({what}), np {np_}")
            solver = fk.StudySolver(case, apps, np_, "coarse", log=fk.log_print)
            mon = meshStudy.MemoryMonitor()
            mon.start()
            t0 = time.time()
            rec = {"name": name, "U": U, "q": q, "shape": what, "np": np_,
                   "date": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())}
            try:
                res = solver.solve(folder, q, U)
                rec.update(ok=True, iterations=res.iterations, converged=res.converged, drag=res.drag,
                           lift=res.lift, F_q=res.forces, attempt=res.data.get("attempt"),
                           cells=res.data.get("cells"), outsidePlanform=res.outside_planform,
                           farFromSurface=res.far_from_surface, convergedBy=res.data.get("convergedBy"),
                           initialResiduals=res.data.get("initialResiduals"))
            except Exception as e:   # the tool's own message is the result
                rec.update(ok=False, error=str(e))
            finally:
                mon.stop()
            rec["wall_s"] = round(time.time() - t0, 1)
            rec["peakRSSPerRank_MiB"] = round(mon.peak.get("simpleFoam", 0) / 1024, 1)
            rec["peakRSSAllRanks_MiB"] = round(mon.peak_sum.get("simpleFoam", 0) / 1024, 1)
            rec["peakRSSSnappyHexMesh_MiB"] = round(mon.peak.get("snappyHexMesh", 0) / 1024, 1)
            try:
                h = fk.history(folder)
                rec["solverClock_s"], rec["solverCPU_s"] = h["clock"][-1], h["cpu"][-1]
                rec["historyIterations"] = len(h["iteration"])
                rec["history"] = h
            except Exception as e:
                rec["historyError"] = str(e)
            rec.update(fk.stage_seconds(folder))
            results["runs"] = [r for r in results["runs"] if r["name"] != name] + [rec]
            fk.save_json(path, results)
            fk.prune_fields(folder)
            fk.log_print(f"{name}: {'ok' if rec['ok'] else 'FAILED'} {rec.get('iterations')} iterations, "
                         f"{rec['wall_s']} s, drag {rec.get('drag')}, {rec.get('error', '')[:300]}")
    analyse(results, out_dir)


def analyse(results, out_dir):
    import csv
    rows = []
    for r in results["runs"]:
        rows.append({k: r.get(k) for k in ("name", "U", "shape", "np", "ok", "attempt", "iterations", "converged",
                                            "cells", "drag", "lift", "outsidePlanform", "farFromSurface",
                                            "solverClock_s", "solverCPU_s", "wall_s", "snappyHexMesh_s",
                                            "peakRSSPerRank_MiB", "peakRSSAllRanks_MiB")}
                    | {"F_q": r.get("F_q"), "error": (r.get("error") or "")[:400]})
    by = {r["name"]: r for r in results["runs"]}
    summary = {"rows": rows}
    if "np1" in by and "np2" in by and by["np1"].get("ok") and by["np2"].get("ok"):
        t1 = by["np1"]["solverClock_s"] / by["np1"]["iterations"]
        t2 = by["np2"]["solverClock_s"] / by["np2"]["iterations"]
        S = t1 / t2
        f = 2.0 / S - 1.0    # Amdahl: 1/S = f + (1 - f)/2
        summary["parallel"] = {"secondsPerIteration_np1": t1, "secondsPerIteration_np2": t2, "speedUp": S,
                               "serialFractionAmdahl": f,
                               "note": "solver clock per SIMPLE iteration (ClockTime, whole seconds) on a machine "
                                       "shared with another CFD benchmark; Amdahl's law is a model"}
        print(f"np1 {t1:.3f} s/it, np2 {t2:.3f} s/it, speed-up {S:.2f}, serial fraction (Amdahl) {f:.2f}")
    with open(os.path.join(out_dir, "flowHardCases.csv"), "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)
    fk.save_json(os.path.join(out_dir, "flowHardCases-summary.json"), summary)
    for r in rows:
        print("  ".join(f"{k}={v}" for k, v in r.items()))


if __name__ == "__main__":
    main()
