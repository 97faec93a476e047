#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""The coupled snap, end to end: the velocity loop (scripts/velocityLoop.py)
on tests/foamCoupling/snapCase, a small soft shell that snaps through near
3 m/s and back near 1.5 m/s (constant/shellProperties says why it snaps),
run with one coupling scheme to the end, then checked from outside the loop.

Usage: snapLoopTest.py <scheme> --work DIR --apps BUILD/apps --lib BUILD/src/foamCoupling
       [--schedule uniform|adaptive]   (adaptive: the default of cases/aileron,
                                        each snap bisected to 0.25 m/s)
       [--finished CASE]   (check a finished loop in CASE instead of running one)
       [--lag-snaps resolve|follow]   (lagged only: follow = the paper's staggered
                                       scheme left to itself after a snap)

Checks (each failure names what it compared):
  records      the loop finished; loop.json has exactly one snap-through (up)
               and one snap-back (down), with brackets [previous U, U];
               loop.csv flags the same steps snapped and names the scheme;
               loop.png exists and the snaps it marks (its PNG text, written
               from the same data it draws) are those of loop.json
  brackets     the snap velocities against the folds of the shell under the
               generalised forces measured at the last state before each snap,
               frozen in direction (shellEquilibria -loadDirection: exhaustive
               equilibria and Moore-Spence folds, not the loop's path
               follower): for the consistent schemes (fixedPoint, movingMesh)
               the frozen fold lies inside the loop's bracket (above the last
               velocity the branch carried, at or below the snap velocity; on
               the way down the mirror image); for the lagged scheme, whose
               load lags the shape, at most one velocity step beyond it
  landings     each landing state, under its own measured forces frozen in
               direction, is one of the stable equilibria of the exhaustive
               search at its load (for a consistent landing one of at least two;
               a followed lagged snap, --lag-snaps follow, carries the curled
               shape's load, past its fold), and on the other branch: the landing of the
               snap-through, unloaded along its direction, meets a fold (at a
               load-minimum fold of the exhaustive study), so it is not
               connected to the unloaded state; the landing of the snap-back
               unloads to the unloaded state (shellEquilibria's) without a fold
"""
import argparse
import csv
import glob
import json
import math
import os
import re
import shutil
import struct
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from velocityLoopTest import tool_environment  # noqa: E402  (one definition for both test drivers)
TEMPLATE = os.path.join(HERE, "snapCase")
DRIVER = os.path.join(HERE, "..", "..", "scripts", "velocityLoop.py")
PYTHON = "/usr/bin/python3"
RUN_TIMEOUT = 1800   # s: about 40 flow solves of 14k cells, 3-5 min on 2 cores
SAME_STATE = 1e-6    # relative distance of two solutions of the same equilibrium (both Newton-polished)
SAME_FOLD = 1e-3     # relative: the path follower's fold load against Moore-Spence's


class Failure(Exception):
    pass


def check(condition, message):
    if not condition:
        raise Failure(message)


def read_png_text(path):
    """The tEXt chunks of a PNG file, as a dict."""
    out = {}
    with open(path, "rb") as f:
        check(f.read(8) == b"\x89PNG\r\n\x1a\n", f"{path} is not a PNG file")
        while True:
            head = f.read(8)
            if len(head) < 8:
                break
            length, kind = struct.unpack(">I4s", head)
            data = f.read(length)
            f.read(4)
            if kind == b"tEXt":
                key, _, value = data.partition(b"\0")
                out[key.decode("latin-1")] = value.decode("latin-1")
            if kind == b"IEND":
                break
    return out


class Case:
    def __init__(self, args):
        self.scheme = args.scheme
        self.name = args.scheme + ("" if args.schedule == "uniform" else "-" + args.schedule) \
            + ("" if args.lag_snaps == "resolve" else "-" + args.lag_snaps)
        self.root = os.path.join(os.path.abspath(args.work), self.name)
        self.case = os.path.join(self.root, "snapCase")
        self.apps = os.path.abspath(args.apps)
        if os.path.isdir(self.root):
            shutil.rmtree(self.root)
        os.makedirs(self.root)
        shutil.copytree(TEMPLATE, self.case)
        path = os.path.join(self.case, "system", "velocityLoop")
        with open(path) as f:
            text = f.read()
        text, n = re.subn(r"\nscheme(\s+)\w+;", rf"\nscheme\g<1>{args.scheme};", text)
        check(n == 1, f"{path}: no scheme entry to set")
        if args.lag_snaps != "resolve":
            check(args.scheme == "lagged", "--lag-snaps is for the lagged scheme")
            text += f"\nlagSnaps {args.lag_snaps};\n"
        if args.schedule == "adaptive":
            # The aileron's schedule: a snap found by a step is bisected from
            # the last accepted state to snapResolution; no fold guidance.
            text, n = re.subn(r"\nschedule(\s+)uniform;", "\nschedule\\g<1>adaptive;\nsnapResolution 0.25;\nfoldGuidance 0;",
                              text)
            check(n == 1, f"{path}: no 'schedule uniform;' entry to change")
        with open(path, "w") as f:
            f.write(text)
        self.env = tool_environment(args.lib)
        self.out = os.path.join(self.case, "postProcessing", "loop")
        with open(os.path.join(self.case, "system", "controlDict")) as f:
            m = re.search(r"\n\s*rhoInf\s+([0-9.eE+-]+)\s*;", f.read())
        check(m is not None, "system/controlDict: no rhoInf")
        self.rho = float(m.group(1))
        self.tool_runs = 0

    def loop(self):
        t0 = time.time()
        p = subprocess.run([PYTHON, DRIVER, self.case, "--apps", self.apps], env=dict(self.env, PWD=self.case),
                           cwd=self.case, capture_output=True, text=True, timeout=RUN_TIMEOUT)
        with open(os.path.join(self.root, "loop.log"), "w") as f:
            f.write(p.stdout + p.stderr)
        tail = "\n".join((p.stdout + p.stderr).splitlines()[-30:])
        check(p.returncode == 0, f"the loop failed (exit {p.returncode}):\n{tail}")
        print(f"snapLoopTest {self.name}: loop finished in {time.time() - t0:.0f} s")
        return p.stdout

    # -- the shell tools, in folders of their own (not the loop's case) -------
    def _tool_case(self, q=None):
        self.tool_runs += 1
        d = os.path.join(self.root, "tools", f"run{self.tool_runs:02d}")
        os.makedirs(os.path.join(d, "constant"))
        os.makedirs(os.path.join(d, "system"))
        shutil.copy2(os.path.join(self.case, "constant", "shellProperties"), os.path.join(d, "constant"))
        with open(os.path.join(d, "system", "controlDict"), "w") as f:
            f.write("FoamFile { version 2.0; format ascii; class dictionary; object controlDict; }\n"
                    "application none; startFrom startTime; startTime 0; stopAt endTime; endTime 1;\n"
                    "deltaT 1; writeControl timeStep; writeInterval 1;\n")
        if q is not None:
            with open(os.path.join(d, "constant", "shellState"), "w") as f:
                f.write("FoamFile { version 2.0; format ascii; class dictionary; object shellState; }\n"
                        "q (" + " ".join(repr(float(v)) for v in q) + ");\n")
        return d

    def _run(self, d, args):
        p = subprocess.run(args, cwd=d, env=dict(self.env, PWD=d), capture_output=True, text=True, timeout=300)
        check(p.returncode == 0, f"{' '.join(args)} failed in {d}:\n{(p.stdout + p.stderr)[-1500:]}")

    def frozen(self, direction, lambda_max, at=None):
        d = self._tool_case()
        args = [os.path.join(self.apps, "shellEquilibria"), "-case", d, "-noPlot",
                "-loadDirection", "(" + " ".join(repr(float(c)) for c in direction) + ")",
                "-lambdaMax", repr(float(lambda_max)), "-nLoads", "801"]
        if at is not None:
            args += ["-lambda", repr(float(at))]
        self._run(d, args)
        with open(os.path.join(d, "postProcessing", "shellEquilibria", "frozenLoad.json")) as f:
            return json.load(f)

    def unloaded(self):
        d = self._tool_case()
        self._run(d, [os.path.join(self.apps, "shellEquilibria"), "-case", d, "-noPlot"])
        with open(os.path.join(d, "postProcessing", "shellEquilibria", "thresholds.json")) as f:
            data = json.load(f)
        u = data["unloaded"]
        return [float(v) for v in (u.values() if isinstance(u, dict) else u)]

    def unload(self, q):
        """shellStep from q to zero load: the path along q's own load direction."""
        d = self._tool_case(q)
        out = os.path.join(d, "step.json")
        self._run(d, [os.path.join(self.apps, "shellStep"), "-case", d, "-noUpdate", "-output", out,
                      "-forces", "(" + " ".join("0" for _ in q) + ")", "-loadIncrements", "20"])
        with open(out) as f:
            return json.load(f)


def distance(a, b):
    return math.sqrt(sum((x - y) ** 2 for x, y in zip(a, b))) / max(1e-300, math.sqrt(sum(y * y for y in b)))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("scheme", choices=("fixedPoint", "lagged", "movingMesh"))
    ap.add_argument("--work", required=True)
    ap.add_argument("--apps", required=True)
    ap.add_argument("--lib", required=True)
    ap.add_argument("--schedule", choices=("uniform", "adaptive"), default="uniform")
    ap.add_argument("--finished", help="a case whose loop has finished: check it, run nothing")
    ap.add_argument("--lag-snaps", choices=("resolve", "follow"), default="resolve")
    args = ap.parse_args()
    c = Case(args)
    if args.finished:
        c.case = os.path.abspath(args.finished)
        c.out = os.path.join(c.case, "postProcessing", "loop")
    try:
        if not args.finished:
            c.loop()
        with open(os.path.join(c.out, "loop.json")) as f:
            summary = json.load(f)
        with open(os.path.join(c.out, "progress.json")) as f:
            steps = json.load(f)["steps"]
        with open(os.path.join(c.out, "loop.csv")) as f:
            rows = list(csv.DictReader(f))

        # -- records ---------------------------------------------------------
        check(summary.get("finished") is True, "loop.json: not finished")
        check(summary.get("scheme") == args.scheme, f"loop.json scheme {summary.get('scheme')}")
        snaps = summary["snaps"]
        up = [s for s in snaps if s["direction"] == "up"]
        down = [s for s in snaps if s["direction"] == "down"]
        check(len(up) == 1 and len(down) == 1, f"loop.json snaps {snaps}: expected one up and one down")
        check(summary["snapThroughVelocity"] == up[0]["U"] and summary["snapBackVelocity"] == down[0]["U"],
              "loop.json snap velocities differ from its snaps list")
        flagged = [int(r["step"]) for r in rows if r["snapped"] == "1"]
        check(flagged == [up[0]["step"], down[0]["step"]], f"loop.csv snapped steps {flagged}, loop.json {snaps}")
        check(all(r.get("scheme") == args.scheme for r in rows), "loop.csv: a row without this scheme")
        png = os.path.join(c.out, "loop.png")
        check(os.path.isfile(png) and os.path.getsize(png) > 10000, "loop.png missing or empty")
        marked = json.loads(read_png_text(png).get("Description", "{}"))
        check(marked.get("scheme") == args.scheme, f"loop.png is labelled with scheme {marked.get('scheme')}")
        check([(s["step"], s["direction"]) for s in marked.get("snaps", [])]
              == [(s["step"], s["direction"]) for s in snaps], f"loop.png marks {marked.get('snaps')}, loop.json {snaps}")
        # every solved step's folder has the y = 0 plane samples of its final fields (the
        # report's flow figure), whatever the scheme
        work = os.path.join(c.case, "loopWork")
        missing = [s["step"] for s in steps if s["U"] > 0 and s.get("flowDir")
                   and not glob.glob(os.path.join(work, s["flowDir"], "postProcessing", "yPlane", "*", "p_*.raw"))]
        check(not missing, f"no yPlane samples in the flow folders of steps {missing}")
        by_step = {s["step"]: s for s in steps}
        s_up, s_down = by_step[up[0]["step"]], by_step[down[0]["step"]]
        before_up, before_down = by_step[up[0]["step"] - 1], by_step[down[0]["step"] - 1]
        for s in (s_up, s_down, before_up, before_down):
            check(s["converged"], f"step {s['step']} at {s['U']} m/s is not converged: the checks need its forces")
        check(summary["snapThroughBracket"] == [before_up["U"], s_up["U"]], "snap-through bracket")
        check(summary["snapBackBracket"] == [before_down["U"], s_down["U"]], "snap-back bracket")
        # The lagged scheme's load lags the shape by one step, so its snap may come
        # one step late; the consistent schemes snap inside their own bracket.
        slack_up = abs(s_up["U"] - before_up["U"]) if args.scheme == "lagged" else 0.0
        slack_down = abs(s_down["U"] - before_down["U"]) if args.scheme == "lagged" else 0.0

        def lam(U):
            return 0.5 * c.rho * U * U

        def velocity(lam_):
            return math.sqrt(2.0 * lam_ / c.rho)

        # -- brackets --------------------------------------------------------
        direction = [F / lam(before_up["U"]) for F in before_up["forces"]]
        study = c.frozen(direction, 4.0 * lam(s_up["U"]))
        maxima = [f["lambda"] for f in study["folds"] if f["loadMaximum"] and f["lambda"] > lam(before_up["U"])]
        check(maxima, f"no fold above {before_up['U']} m/s under the frozen forces of step {before_up['step']}")
        u_fold = velocity(min(maxima))
        print(f"snapLoopTest {args.scheme}: snap-through at {s_up['U']} m/s (after {before_up['U']}); "
              f"frozen-direction fold at {u_fold:.4g} m/s")
        driver = before_up.get("frozenFoldAbove")
        check(driver is not None and abs(driver - u_fold) <= SAME_FOLD * u_fold,
              f"step {before_up['step']}: the loop's frozen-direction fold above ({driver} m/s, its load path) "
              f"differs from the exhaustive study's {u_fold:.6g} m/s")
        check(before_up["U"] < u_fold <= s_up["U"] + slack_up,
              f"snap-through at {s_up['U']} m/s, frozen-direction fold {u_fold:.4g} m/s outside "
              f"({before_up['U']}, {s_up['U'] + slack_up}]")

        direction = [F / lam(before_down["U"]) for F in before_down["forces"]]
        study = c.frozen(direction, 1.5 * lam(before_down["U"]))
        minima = [f["lambda"] for f in study["folds"] if not f["loadMaximum"] and f["lambda"] < lam(before_down["U"])]
        check(minima, f"no load-minimum fold below {before_down['U']} m/s under the frozen forces of step "
                      f"{before_down['step']}")
        u_fold = velocity(max(minima))
        print(f"snapLoopTest {args.scheme}: snap-back at {s_down['U']} m/s (after {before_down['U']}); "
              f"frozen-direction fold at {u_fold:.4g} m/s")
        driver = before_down.get("frozenFoldBelow")
        check(driver is not None and abs(driver - u_fold) <= SAME_FOLD * u_fold,
              f"step {before_down['step']}: the loop's frozen-direction fold below ({driver} m/s, its load path) "
              f"differs from the exhaustive study's {u_fold:.6g} m/s")
        check(s_down["U"] - slack_down <= u_fold < before_down["U"],
              f"snap-back at {s_down['U']} m/s, frozen-direction fold {u_fold:.4g} m/s outside "
              f"[{s_down['U'] - slack_down}, {before_down['U']})")

        # -- landings --------------------------------------------------------
        q0 = c.unloaded()
        for s, opened in ((s_up, True), (s_down, False)):
            load = lam(s["U"])
            direction = [F / load for F in s["forces"]]
            study = c.frozen(direction, 1.5 * load, at=load)
            stable = study["stableAtLambda"]
            near = min(distance(s["q"], e) for e in stable) if stable else float("inf")
            check(near < SAME_STATE, f"step {s['step']}: q {s['q']} is not a stable equilibrium of the exhaustive "
                                     f"search under its forces (nearest at relative distance {near:.3g})")
            back = c.unload(s["q"])
            if opened:
                # A consistent landing carries the opened shape's own (smaller) load, under which the
                # curled state exists too; a followed lagged snap carries the load of the curled shape
                # before it, past the curled branch's fold, so the opened state may be the only one.
                if args.lag_snaps == "resolve":
                    check(len(stable) >= 2, f"step {s['step']}: {len(stable)} stable equilibria at its load, "
                                            "expected the curled and the opened one")
                check(back["snapped"], f"step {s['step']} unloads to the unloaded state without a fold: "
                                       "it is on the curled branch, not the other one")
                t = back["snapLoadFraction"]
                lam_fold = load * (1.0 - t)
                minima = [f["lambda"] for f in study["folds"] if not f["loadMaximum"]]
                best = min((abs(m - lam_fold) / lam_fold for m in minima), default=float("inf"))
                check(best < SAME_FOLD, f"step {s['step']}: the unloading path folds at lambda {lam_fold:.6g}, "
                                        f"the exhaustive study's load-minimum folds are {minima}")
            else:
                check(not back["snapped"] and distance(back["q"], q0) < SAME_STATE,
                      f"step {s['step']}: unloading does not lead to the unloaded state {q0} without a fold "
                      f"(snapped {back['snapped']}, q {back['q']})")
        print(f"snapLoopTest {args.scheme}: passed")
        return 0
    except (Failure, subprocess.TimeoutExpired, OSError, KeyError, ValueError) as e:
        print(f"snapLoopTest {args.scheme}: FAILED: {type(e).__name__ if not isinstance(e, Failure) else ''}"
              f"{e}\n(work folder {c.root})")
        return 1


if __name__ == "__main__":
    sys.exit(main())
