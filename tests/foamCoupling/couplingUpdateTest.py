#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""The one shell update of the coupling schemes (issue 9): the velocity loop's
fixed point (scripts/snapfoamloop/coupling.py) takes every next state from
apps/shellCouplingUpdate, which replays its passes through
ShellCouplingIteration, the update shellSimpleFoam applies (movingMesh); the
accelerator (constant | aitken | IQN-ILS) and maxColumns are entries of
system/velocityLoop for both.

Usage: couplingUpdateTest.py CHECK --work DIR --apps DIR --lib DIR

  replay          the tool on a scripted history of the soft snapCase shell
                  (no flow): a dead load beyond the fold, then a smaller one.
                  Checked against rules computed here, not against the tool:
                  constant relaxation moves the load by initialRelaxation of the
                  full step; Aitken's factor is Irons & Tuck's over the load
                  step actually taken, also after a step shortened before a
                  fold (the relaxation applied is measured here from the loads);
                  a shortened step is a load path that meets no fold and ends
                  at the state handed out (shellStep); IQN-ILS uses secant
                  pairs; the same history gives the same answer twice (resume);
                  a history whose states are not the iteration's is refused
                  naming the pass; the settings are velocityLoop's
  iqnLoop         the fixedPoint loop with accelerator IQN-ILS on loopCase to
                  the end, every flow step consistent; each velocity's recorded
                  passes, replayed by the tool, lead from each pass's state to
                  the next one's and use secant pairs
  badAccelerator  accelerator 'iqn', a missing accelerator, maxColumns 0: the
                  driver (exit 2) and the tool refuse them naming the key and
                  system/velocityLoop; nothing is solved
"""
import json
import math
import os
import re
import shutil
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import velocityLoopTest as vlt  # noqa: E402  (Loop, check, tool_environment, fixed_point_case)
from velocityLoopTest import check, run_checks  # noqa: E402

SNAP_CASE = os.path.join(HERE, "snapCase")
TOOL = "shellCouplingUpdate"


def scaled(a, b, scale):
    return math.sqrt(sum(((x - y) / s) ** 2 for x, y, s in zip(a, b, scale)))


def load_norm(v, scale):
    """The coupling's scaled load norm: a force times its coordinate's scale."""
    return math.sqrt(sum((x * s) ** 2 for x, s in zip(v, scale)))


class ShellCase:
    """A shell-only case (snapCase's shell and system/) for shellStep and the tool."""

    def __init__(self, args, name, template=SNAP_CASE):
        self.dir = os.path.join(os.path.abspath(args.work), name)
        if os.path.isdir(self.dir):
            shutil.rmtree(self.dir)
        os.makedirs(os.path.join(self.dir, "constant"))
        shutil.copytree(os.path.join(template, "system"), os.path.join(self.dir, "system"))
        shutil.copy2(os.path.join(template, "constant", "shellProperties"), os.path.join(self.dir, "constant"))
        self.apps = os.path.abspath(args.apps)
        self.env = vlt.tool_environment(args.lib)
        self.env["PWD"] = self.dir
        self.calls = 0

    def edit(self, pattern, replacement):
        path = os.path.join(self.dir, "system", "velocityLoop")
        with open(path) as f:
            text = f.read()
        new, n = re.subn(pattern, replacement, text, flags=re.M)
        check(n == 1, f"could not edit {path}: {pattern!r} matched {n} times")
        with open(path, "w") as f:
            f.write(new)

    def run(self, tool, *args):
        p = subprocess.run([os.path.join(self.apps, tool), "-case", self.dir] + list(args), cwd=self.dir,
                           env=self.env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        return p.returncode, p.stdout

    def step(self, q, forces):
        """shellStep from q to the forces: (q, snapped, scale)."""
        with open(os.path.join(self.dir, "constant", "shellState"), "w") as f:
            f.write("FoamFile { version 2.0; format ascii; class dictionary; object shellState; }\n"
                    f"q ({' '.join(repr(float(v)) for v in q)});\n")
        out = os.path.join(self.dir, "step.json")
        status, output = self.run("shellStep", "-noUpdate", "-output", out,
                                  "-forces", "(" + " ".join(repr(float(v)) for v in forces) + ")")
        check(status == 0, f"shellStep failed:\n{output[-1500:]}")
        with open(out) as f:
            return json.load(f)

    def update(self, start, passes, expect_failure=False):
        """The tool's update of the last pass (its record), or its output when it must fail."""
        self.calls += 1
        history = os.path.join(self.dir, f"history{self.calls}.json")
        out = os.path.join(self.dir, f"update{self.calls}.json")
        with open(history, "w") as f:
            json.dump({"start": list(start), "passes": passes}, f)
        status, output = self.run(TOOL, "-history", history, "-output", out)
        if expect_failure:
            check(status != 0, f"{TOOL} accepted {history}:\n{output[-1500:]}")
            return output
        check(status == 0, f"{TOOL} failed on {history}:\n{output[-2000:]}")
        with open(out) as f:
            return json.load(f)


def scripted_iteration(case, q0, flow, passes_max=40):
    """The fixed point's calls with a scripted flow: flow(k, x) gives the forces
    of pass k around x. Returns the records of the tool, one per pass."""
    passes, records, x = [], [], list(q0)
    for k in range(passes_max):
        passes.append({"state": list(x), "forces": list(flow(k, x))})
        u = case.update(q0, passes)
        records.append(u)
        if u["converged"]:
            break
        check(not u["diverged"], f"pass {k}: diverged")
        x = u["next"]
    return passes, records


def applied(u):
    """The relaxation the load was moved by, from the loads (scaled norms)."""
    s = u["scale"]
    return load_norm([a - b for a, b in zip(u["nextLoad"], u["load"])], s) / \
        load_norm([a - b for a, b in zip(u["forces"], u["load"])], s)


def do_replay(args):
    case = ShellCase(args, "replay")
    unloaded = case.step([0.0, 0.0], [0.0, 0.0])
    q0, scale = unloaded["q"], unloaded["scale"]
    # The fold of the branch of q0 along the pattern of the snapCase flow's forces
    # (about -3.3e-5 and -5e-9 at 2.5 m/s, progress records of snapLoop)
    d = [-1.0, -1.535e-4]
    probe = case.step(q0, [1e-4 * v for v in d])
    check(probe["snapped"] and probe["snapLoadFraction"], f"no fold between 0 and 1e-4 along {d}: {probe}")
    fold = 1e-4 * probe["snapLoadFraction"]
    beyond = [1.3 * fold * v for v in d]    # the branch cannot carry it
    below = [0.9 * fold * v for v in d]     # it can
    # A flow beyond the fold for the first three passes (a relaxed step meets
    # the fold well inside itself: 1.3 F2 from 0 by 0.5, 1 and 0.5 steps), then
    # below it: the step after the approach is a plain one, and the iteration
    # converges on the branch of q0
    flow = lambda k, x: beyond if k < 3 else below  # noqa: E731

    seen = {}
    for accelerator in ("constant", "aitken", "IQN-ILS"):
        case.edit(r"^accelerator\s+[^;]+;", f"accelerator {accelerator};")
        passes, records = scripted_iteration(case, q0, flow)
        check(records[-1]["converged"], f"{accelerator}: not converged in {len(records)} passes")
        for k, u in enumerate(records):
            check(u["settings"]["accelerator"] == accelerator and u["update"] == k,
                  f"{accelerator} pass {k}: settings {u['settings']}, update {u['update']}")
            check(u["settings"]["initialRelaxation"] == 0.5 and u["settings"]["maxColumns"] == 8
                  and u["settings"]["tolerance"] == 0.05 and u["settings"]["loadIncrements"] == 20,
                  f"not snapCase's velocityLoop settings: {u['settings']}")
            if u["converged"]:
                continue
            # every move is an exact equilibrium reached along an unsnapped load path
            # from the state (shellStep, another tool)
            if u["approaches"]:
                s = case.step(u["state"], u["nextLoad"])
                check(not s["snapped"] and scaled(s["q"], u["next"], scale) < 1e-8,
                      f"{accelerator} pass {k}: the shortened step is not the unsnapped path to nextLoad "
                      f"(shellStep: snapped {s['snapped']}, at {scaled(s['q'], u['next'], scale):.3g})")
            w = applied(u)
            check(abs(w - u["relaxation"]) < 1e-9 * w, f"pass {k}: relaxation {u['relaxation']} is not {w}")
            first = k == 0 or records[k - 1]["snapped"]
            if accelerator == "constant" and not u["approaches"]:
                check(abs(w - 0.5) < 1e-9, f"constant pass {k}: relaxation {w}, not initialRelaxation 0.5")
            if accelerator == "aitken" and not u["approaches"] and not first:
                a = records[k - 1]
                ra = [(f - l) * s for f, l, s in zip(a["forces"], a["load"], scale)]
                rb = [(f - l) * s for f, l, s in zip(u["forces"], u["load"], scale)]
                dr = [y - x for x, y in zip(ra, rb)]
                expected = min(1.0, max(0.05, -applied(a) * sum(x * y for x, y in zip(ra, dr))
                                        / sum(y * y for y in dr)))
                check(abs(w - expected) < 1e-7 * expected,
                      f"aitken pass {k}: factor {w}, Irons & Tuck over the step taken {expected}"
                      f"{' (after a fold approach)' if a['approaches'] else ''}")
                if a["approaches"]:
                    raw = -applied(a) * sum(x * y for x, y in zip(ra, dr)) / sum(y * y for y in dr)
                    seen["aitkenAfterApproach"] = (k, w, applied(a), raw)
            if accelerator == "IQN-ILS" and not first:
                check(u["secantPairs"] >= 1, f"IQN-ILS pass {k}: no secant pair")
                seen["secantPairs"] = max(seen.get("secantPairs", 0), u["secantPairs"])
        approaches = sum(u["approaches"] for u in records)
        check(approaches > 0, f"{accelerator}: no fold approach (the check would say nothing)")
        check(not any(u["snapped"] for u in records), f"{accelerator}: the iteration left the branch of q0")
        relaxations = ", ".join(f"{u['relaxation']:.3g}" for u in records)
        print(f"replay: {accelerator}: {len(records)} passes, {approaches} fold approaches, relaxations {relaxations}")
        # Resume: the same history, the same answer
        again = case.update(q0, passes)
        check(again == records[-1], f"{accelerator}: the same history gave another answer")
        # A state that is not where the iteration leads: refused naming the pass
        bad = json.loads(json.dumps(passes))
        bad[2]["state"][0] += 1e-6 * scale[0]
        out = case.update(q0, bad, expect_failure=True)
        check("state of pass 2" in out, f"{accelerator}: the refusal does not name pass 2:\n{out[-1500:]}")
    check("aitkenAfterApproach" in seen, "no plain Aitken step after a fold approach")
    k, w, before, raw = seen["aitkenAfterApproach"]
    print(f"replay: aitken pass {k} after the fold approach: factor {w:.4g} (unclamped {raw:.4g}) from the "
          f"applied relaxation {before:.4g}")


def do_iqn_loop(args):
    loop = vlt.Loop(args, "iqnLoop")
    vlt.fixed_point_case(loop)
    loop.edit("system/velocityLoop", r"^accelerator\s+[^;]+;", "accelerator IQN-ILS;")
    status, output = loop.run()
    check(status == 0, f"the fixedPoint loop with IQN-ILS exited with {status}", output)
    rows, summary, steps = vlt.check_finished(loop, output)
    check(summary["scheme"] == "fixedPoint", f"loop.json scheme {summary.get('scheme')!r}")
    case = ShellCase(args, "iqnLoop.shell", template=loop.case)
    pairs = 0
    for s in steps[:-1]:
        check(s["consistent"] and s["converged"] and s["fixedPointEnd"] == "converged",
              f"step {s['step']}: consistent {s['consistent']}, end {s['fixedPointEnd']}", output)
        check(s["residual"] < 0.002, f"step {s['step']}: residual {s['residual']} not below the tolerance 0.002")
        passes = [{"state": p["q"], "forces": p["forces"]} for p in s["solves"]]
        for k in range(len(passes)):
            u = case.update(passes[0]["state"], passes[:k + 1])
            check(u["settings"]["accelerator"] == "IQN-ILS", f"settings {u['settings']}")
            check(abs(u["residual"] - s["residuals"][k]) <= 1e-12 * s["residuals"][k],
                  f"step {s['step']} pass {k}: residual {u['residual']}, recorded {s['residuals'][k]}")
            if k + 1 < len(passes):
                check(u["next"] == passes[k + 1]["state"],
                      f"step {s['step']} pass {k}: next {u['next']}, the next pass was solved at "
                      f"{passes[k + 1]['state']}")
            else:
                check(u["converged"], f"step {s['step']}: the last pass is not converged")
            pairs = max(pairs, u["secantPairs"])
    check(pairs >= 1, "no IQN-ILS step used a secant pair")
    print(f"iqnLoop: {len(steps)} steps, {sum(len(s['solves']) for s in steps)} flow solves, "
          f"up to {pairs} secant pairs")


def do_bad_accelerator(args):
    bad = [("accelerator 'iqn'", r"^accelerator\s+[^;]+;", "accelerator iqn;", "accelerator"),
           ("no accelerator", r"^accelerator\s[^\n]*\n", "", "accelerator"),
           ("maxColumns 0", r"^maxColumns\s+[^;]+;", "maxColumns 0;", "maxColumns")]
    for what, pattern, replacement, key in bad:
        loop = vlt.Loop(args, "badAccelerator")
        loop.edit("system/velocityLoop", r"^scheme\s+\w+;", "scheme fixedPoint;")
        loop.edit("system/velocityLoop", pattern, replacement)
        status, output = loop.run()
        check(status == 2, f"{what}: the driver exited with {status}, not 2", output)
        check(f"'{key}'" in output and "system/velocityLoop" in output,
              f"{what}: the driver's message does not name '{key}' and system/velocityLoop", output)
        check(not os.path.exists(os.path.join(loop.case, "loopWork")), f"{what}: the loop started", output)
        # the tool reads the same entry (and shellSimpleFoam, through system/shellCoupling's #include)
        case = ShellCase(args, "badAccelerator.shell", template=loop.case)
        out = case.update([0.0], [{"state": [0.0], "forces": [0.0]}], expect_failure=True)
        check(f"'{key}'" in out and "velocityLoop" in out,
              f"{what}: {TOOL} does not name '{key}' and velocityLoop:\n{out[-1500:]}")
        print(f"badAccelerator: {what}: refused by the driver and by {TOOL}, naming '{key}'")


CHECKS = {"replay": do_replay, "iqnLoop": do_iqn_loop, "badAccelerator": do_bad_accelerator}


def main():
    return run_checks("couplingUpdateTest", CHECKS, __doc__, "folder of shellStep and shellCouplingUpdate")


if __name__ == "__main__":
    sys.exit(main())
