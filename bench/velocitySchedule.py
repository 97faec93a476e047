#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Velocity schedule (issue 11): snap velocities and the loop's cost against
the step, uniform steps against the adaptive schedule, on a case that snaps.

Each variant is the whole velocity loop (scripts/velocityLoop.py, 0 -> Umax
-> 0) in its own copy of CASE (default tests/foamCoupling/snapCase: a soft
shell that snaps through near 2.5-3 m/s and back near 1.5-2 m/s, 14k cells,
serial solves) under OUT/<variant>/, with only system/velocityLoop's schedule
entries changed. A variant that has finished is not run again (the loop's own
resume); an interrupted one resumes. Then the table: each snap's bracket
(previous accepted velocity, snap velocity), its width, its midpoint and that
midpoint's distance from the reference (the variant with the narrowest
brackets), flow solves, flow iterations and the time in the steps.

Usage:
    bench/velocitySchedule.py [CASE] --out DIR --apps BUILD/apps [--variants a,b] [--scheme S]
    bench/velocitySchedule.py --out DIR --analyse        # table, csv, json, png from the records
Variants: uniform-<step> (step = fineStep) or
adaptive-<step>-<snapResolution>-g<foldGuidance>, e.g. uniform-0.25,
adaptive-1-0.0625-g0 (bisection only), adaptive-1-0.125-g0.5."""
import argparse
import csv
import json
import os
import re
import shutil
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.join(HERE, "..")
DRIVER = os.path.join(ROOT, "scripts", "velocityLoop.py")
DEFAULT_CASE = os.path.join(ROOT, "tests", "foamCoupling", "snapCase")
DEFAULT_VARIANTS = ("uniform-1,uniform-0.5,uniform-0.25,uniform-0.125,"
                    "adaptive-1-0.125-g0,adaptive-1-0.125-g0.5,adaptive-0.5-0.125-g0,adaptive-1-0.03125-g0")


def parse_variant(name):
    m = re.fullmatch(r"uniform-([0-9.]+)", name)
    if m:
        return {"schedule": "uniform", "step": float(m.group(1)), "fineStep": float(m.group(1))}
    m = re.fullmatch(r"adaptive-([0-9.]+)-([0-9.]+)-g([0-9.]+)", name)
    if m:
        return {"schedule": "adaptive", "step": float(m.group(1)), "fineStep": float(m.group(1)),
                "snapResolution": float(m.group(2)), "foldGuidance": float(m.group(3))}
    raise SystemExit(f"velocitySchedule: variant {name!r} is neither uniform-<step> nor "
                     "adaptive-<step>-<snapResolution>-g<foldGuidance>")


def set_entries(path, entries):
    with open(path) as f:
        text = f.read()
    for key, value in entries.items():
        text, n = re.subn(rf"^{key}\s[^;]*;", f"{key} {value:g};" if isinstance(value, float) else
                          f"{key} {value};", text, flags=re.M)
        if n == 0:
            text += f"\n{key} {value:g};\n" if isinstance(value, float) else f"\n{key} {value};\n"
    with open(path, "w") as f:
        f.write(text)


def prepare(case, out, name, scheme):
    folder = os.path.join(out, name)
    if not os.path.isdir(folder):
        tmp = folder + ".tmp"
        shutil.rmtree(tmp, ignore_errors=True)
        shutil.copytree(case, tmp, ignore=shutil.ignore_patterns("postProcessing", "loopWork", "processor*"))
        entries = dict(parse_variant(name), fineUp="(0 0)", fineDown="(0 0)")
        if scheme:
            entries["scheme"] = scheme
        set_entries(os.path.join(tmp, "system", "velocityLoop"), entries)
        os.replace(tmp, folder)
    return folder


def run(a):
    case = os.path.abspath(a.case)
    os.makedirs(a.out, exist_ok=True)
    for name in a.variants.split(","):
        folder = prepare(case, a.out, name, a.scheme)
        summary = os.path.join(folder, "postProcessing", "loop", "loop.json")
        if os.path.isfile(summary):
            with open(summary) as f:
                if json.load(f).get("finished"):
                    print(f"velocitySchedule: {name} finished before: kept", flush=True)
                    continue
        print(time.strftime("%H:%M:%S ") + f"velocitySchedule: {name} ...", flush=True)
        with open(os.path.join(folder, "loop.log"), "a") as log:
            p = subprocess.run([sys.executable, DRIVER, folder, "--apps", a.apps], stdout=log,
                               stderr=subprocess.STDOUT)
        print(time.strftime("%H:%M:%S ") + f"velocitySchedule: {name} exit {p.returncode}", flush=True)
    analyse(a.out)


def load(folder):
    with open(os.path.join(folder, "postProcessing", "loop", "progress.json")) as f:
        rec = json.load(f)
    with open(os.path.join(folder, "postProcessing", "loop", "loop.json")) as f:
        summary = json.load(f)
    return rec, summary


def analyse(out):
    rows = []
    for name in sorted(os.listdir(out)):
        folder = os.path.join(out, name)
        if not os.path.isfile(os.path.join(folder, "postProcessing", "loop", "loop.json")):
            continue
        rec, s = load(folder)
        probes = [p for p in rec.get("probes", []) if p.get("promotedToStep") is None]
        runs = rec["steps"] + probes
        row = {"variant": name, "scheme": s.get("scheme"), "finished": s["finished"], "steps": len(rec["steps"]), "probes": len(probes),
               "flowSolves": s["flowSolves"],
               "flowIterations": sum(x["iterations"] for r in runs for x in r["solves"]),
               "wall_s": s["wall_s"], "notConverged": len(s["notConverged"])}
        for key, br in (("snapThrough", "snapThroughBracket"), ("snapBack", "snapBackBracket")):
            b = s.get(br)
            row[f"{key}Bracket"] = b
            row[f"{key}Width"] = abs(b[1] - b[0]) if b else None
            row[f"{key}Mid"] = 0.5 * (b[0] + b[1]) if b else None
        rows.append(row)
    if not rows:
        print("velocitySchedule: no records")
        return
    done = [r for r in rows if r["finished"] and r["snapThroughWidth"] is not None and r["snapBackWidth"] is not None]
    ref = min(done, key=lambda r: r["snapThroughWidth"] + r["snapBackWidth"]) if done else None
    for r in rows:
        for key in ("snapThrough", "snapBack"):
            r[f"{key}ErrorOfMid"] = (abs(r[f"{key}Mid"] - ref[f"{key}Mid"]) if ref and r[f"{key}Mid"] is not None
                                     else None)
            # the bracket's half width is the error bar of its midpoint; the reference's own half width adds
            r[f"{key}ErrorBar"] = (0.5 * r[f"{key}Width"] + 0.5 * ref[f"{key}Width"]
                                   if ref and r[f"{key}Width"] is not None else None)
        r["wallRatio"] = r["wall_s"] / ref["wall_s"] if ref and ref["wall_s"] else None
    with open(os.path.join(out, "velocitySchedule.json"), "w") as f:
        json.dump({"reference": ref["variant"] if ref else None, "rows": rows}, f, indent=1)
    keys = [k for k in rows[0] if not k.endswith("Bracket")]
    with open(os.path.join(out, "velocitySchedule.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=["variant", "snapThroughLow", "snapThroughHigh", "snapBackHigh",
                                          "snapBackLow"] + keys[1:])
        w.writeheader()
        for r in rows:
            t, b = r["snapThroughBracket"] or ["", ""], r["snapBackBracket"] or ["", ""]
            w.writerow(dict({k: r[k] for k in keys}, snapThroughLow=t[0], snapThroughHigh=t[1],
                            snapBackHigh=b[0], snapBackLow=b[1]))

    def f(v, n=4):
        return "-" if v is None else f"{v:.{n}g}"
    print(f"reference: {ref['variant'] if ref else 'none'} (narrowest brackets)")
    print("| variant | snap-through bracket (m/s) | snap-back bracket (m/s) | midpoint errors (m/s) | steps + probes "
          "| flow solves | flow iterations | time in steps (s) | time / reference |")
    print("|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        t, b = r["snapThroughBracket"], r["snapBackBracket"]
        print(f"| {r['variant']}{'' if r['finished'] else ' (unfinished)'} | "
              f"{'-' if not t else f'{t[0]:g}-{t[1]:g}'} | {'-' if not b else f'{b[1]:g}-{b[0]:g}'} | "
              f"{f(r['snapThroughErrorOfMid'], 3)} / {f(r['snapBackErrorOfMid'], 3)} | {r['steps']} + {r['probes']} | "
              f"{r['flowSolves']} | {r['flowIterations']} | {f(r['wall_s'])} | {f(r['wallRatio'], 3)} |")
    plot(out, rows, ref)


def plot(out, rows, ref):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.6))
    for ax, key, title in ((axes[0], "snapThrough", "snap-through"), (axes[1], "snapBack", "snap-back")):
        for i, r in enumerate(rows):
            b = r[f"{key}Bracket"]
            if not b:
                continue
            lo, hi = sorted(b)
            marker = "s" if r["variant"].startswith("uniform") else "o"
            ax.errorbar(r["wall_s"], 0.5 * (lo + hi), yerr=0.5 * (hi - lo), fmt=marker, color=f"C{i % 10}",
                        capsize=4, label=r["variant"])
        ax.set_xlabel("time in the loop's steps (s, whole loop 0 -> Umax -> 0)")
        ax.set_ylabel(f"{title} velocity (m/s): bracket of the loop")
        ax.set_title(f"{title}: uniform steps (squares) against adaptive (circles)", fontsize=10)
        ax.grid(True, alpha=0.3)
    axes[1].legend(fontsize=8, loc="upper right", title="variant: uniform-step or\nadaptive-step-resolution-g", 
                   title_fontsize=8)
    case = "snapCase"
    fig.suptitle(f"Velocity schedule, case {case}: the snap bracket against the loop's cost"
                 + (f" (reference {ref['variant']})" if ref else ""), fontsize=10)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "velocitySchedule.png"), dpi=130)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("case", nargs="?", default=DEFAULT_CASE)
    ap.add_argument("--out", required=True)
    ap.add_argument("--apps", default=os.path.join(ROOT, "build", "apps"))
    ap.add_argument("--variants", default=DEFAULT_VARIANTS)
    ap.add_argument("--scheme", help="coupling scheme of every variant (default: the case's)")
    ap.add_argument("--analyse", action="store_true", help="only the table, csv, json and png of the records")
    a = ap.parse_args()
    a.out = os.path.abspath(a.out)
    if a.analyse:
        analyse(a.out)
    else:
        a.apps = os.path.abspath(a.apps)
        run(a)


if __name__ == "__main__":
    main()
