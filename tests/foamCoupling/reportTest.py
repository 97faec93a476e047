#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Checks of the report (scripts/paperFigures.py -> postProcessing/report/):
the page is built, rendered in headless Chromium, screenshotted, and every
<img> must have loaded (naturalWidth > 0, read back from the page's own
image check, <pre id="image-check">, through --dump-dom).

Usage: reportTest.py <check> --work DIR --apps BUILD/apps --lib BUILD/src/foamCoupling

  snap          a synthetic snapping record on snapCase's shell (2 coordinates, q1 q4):
                the tip-load study by shellEquilibria, a loop 0 -> 3.5 -> 0 m/s that
                snaps through at 3 and back at 1.5 m/s (q on the stable branches of
                the tip-load study), one non-converged step, y = 0 plane samples, a
                continuation branches.csv and its figure: all 6 figures drawn and loaded, the page
                names both snap velocities, the screenshot is a real PNG
  noSnap        the real velocity loop on loopCase (3 coordinates, lagged, ~10 s) with
                the yPlane function object of cases/aileron added to its controlDict:
                the flow figure from OpenFOAM's own plane samples, no tip-load study
                (named as not drawn), "no snap" on the page, every image loaded
  missingImage  the snap report with forces.png deleted in a copy: the check must
                find exactly that image not loaded and the page must show its warning
                (the test fails if the missing image is not detected)
  tracedTipLoad the tip-load figure of a traced-path study (the aileron's shell with an
                imperfect clamp): two states in each 3-D panel (the fold state and the
                other stable state at its load), the path drawn as one
  geometry      the report's surface S(x, y) from q (scripts/snapfoamloop/figures/
                geometry.py) against shellSurface's VTK for loopCase, snapCase, a Legendre
                ansatz with support and clamp, and a twist term odd in y: < 1e-6 m; the
                side-view outline passes through both free edges
  tools         chromium is installed (./Allwmake installs Debian's chromium)

Exit 0 on success, 1 with the reason on failure.
"""
import argparse
import csv
import html
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", ".."))
SCRIPTS = os.path.join(ROOT, "scripts")
sys.path.insert(0, SCRIPTS)
PYTHON = "/usr/bin/python3"
FIGURES = ("tipload", "shapes", "shapes3d", "flow", "forces")


class Failure(Exception):
    pass


def check(cond, message, output=None):
    if not cond:
        raise Failure(message + (f"\n--- output ---\n{output[-4000:]}" if output else ""))


def tool_environment(lib):
    env = dict(os.environ)
    env["LD_LIBRARY_PATH"] = os.path.abspath(lib) + (":" + env["LD_LIBRARY_PATH"] if env.get("LD_LIBRARY_PATH") else "")
    env.setdefault("WM_PROJECT_DIR", "/usr/share/openfoam")
    env.setdefault("OMPI_ALLOW_RUN_AS_ROOT", "1")
    env.setdefault("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
    return env


def run(args, env=None, cwd=None, timeout=600):
    p = subprocess.run(args, capture_output=True, text=True, env=env, cwd=cwd, timeout=timeout)
    return p.returncode, p.stdout + p.stderr


def fresh(work, name):
    path = os.path.join(os.path.abspath(work), name)
    if os.path.isdir(path):
        shutil.rmtree(path)
    os.makedirs(path)
    return path


def copy_case(src, dst):
    for sub in ("0.orig", "constant", "system"):
        if os.path.isdir(os.path.join(src, sub)):
            shutil.copytree(os.path.join(src, sub), os.path.join(dst, sub))


# -- Chromium -------------------------------------------------------------------
def chromium():
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    raise Failure("chromium not found (Debian package 'chromium'; ./Allwmake installs it)")


def render(index, shot):
    """Headless Chromium: the image check of the page (dict) and a screenshot."""
    exe = chromium()
    url = "file://" + os.path.abspath(index)
    with tempfile.TemporaryDirectory(prefix="snapfoam-chromium-") as profile:
        # a proxy that does not exist: a page that fetched anything from the network would lose it (offline)
        common = [exe, "--headless", "--disable-gpu", "--no-sandbox", "--hide-scrollbars",
                  f"--user-data-dir={profile}", "--virtual-time-budget=15000", "--proxy-server=127.0.0.1:9",
                  "--window-size=1280,6000"]
        status, out = run(common + ["--dump-dom", url], timeout=120)
        check(status == 0, f"chromium --dump-dom failed (status {status})", out)
        m = re.search(r'<pre id="image-check">(.*?)</pre>', out, re.S)
        check(m is not None, "no <pre id=\"image-check\"> in the rendered page", out)
        text = html.unescape(m.group(1))
        check(text.strip() != "not run", "the page's image check did not run (no load event?)", out)
        result = json.loads(text)
        result["warningShown"] = bool(re.search(r'<p id="image-warning">[^<]+</p>', out))
        status, out2 = run(common + [f"--screenshot={shot}", url], timeout=120)
        check(status == 0 and os.path.isfile(shot), f"chromium --screenshot failed (status {status})", out2)
    with open(shot, "rb") as f:
        head = f.read(24)
    check(head[:8] == b"\x89PNG\r\n\x1a\n", f"{shot} is not a PNG")
    w, h = int.from_bytes(head[16:20], "big"), int.from_bytes(head[20:24], "big")
    check((w, h) == (1280, 6000) and os.path.getsize(shot) > 50000,
          f"screenshot {shot}: {w}x{h}, {os.path.getsize(shot)} bytes (expected 1280x6000, > 50 kB)")
    return result


def network_references(page):
    """Every src/href/url() of a page that is not a local relative path."""
    refs = re.findall(r"""(?:src|href)\s*=\s*["']([^"']*)["']""", page, re.I)
    refs += re.findall(r"""url\(\s*["']?([^"')]*)""", page, re.I)
    return [r for r in refs if re.match(r"^(?:[a-z][a-z0-9+.-]*:|//)", r.strip(), re.I)]


def check_offline(page):
    # the checker must see a network reference when there is one
    check(network_references('<img src="https://example.org/a.png"><link href="//cdn/x.css">'
                             '<style>b{background:url(http://x/y)}</style>') ==
          ["https://example.org/a.png", "//cdn/x.css", "http://x/y"], "network_references misses a reference")
    bad = network_references(page)
    check(not bad, f"the page is not offline: it refers to {bad}")


def check_fonts(manifest, result):
    """Each figure drawn PAGE_WIDTH_IN wide is shown that wide, so its smallest
    font (report.json, measured on the figure) is that size on the page:
    apparent pt = minFontPt * displayed CSS px / (width in * 96) >= 10."""
    shown = {r["src"]: r.get("displayedWidth") for r in result["results"]}
    for f in manifest["figures"]:
        if not f.get("file"):
            continue
        lay = f.get("layout")
        check(lay and lay.get("minFontPt") and lay.get("widthIn"), f"{f['id']}: no layout in report.json: {lay}")
        px = shown.get(f["file"])
        check(px, f"{f['id']}: no displayed width from the page ({px})")
        apparent = lay["minFontPt"] * px / (96.0 * lay["widthIn"])
        check(apparent >= 9.95, f"{f['id']}: smallest font {lay['minFontPt']} pt in a {lay['widthIn']} in figure "
              f"shown {px} px wide: {apparent:.3g} pt on the page (< 10)")
        check(abs(px - 96.0 * lay["widthIn"]) <= 2, f"{f['id']}: drawn {96 * lay['widthIn']:.0f} px wide for a "
              f"page that shows it {px} px wide")
        print(f"  {f['id']}: smallest font {lay['minFontPt']:g} pt, shown at {apparent:.3g} pt ({px:.0f} px wide)")


def check_page(case, expected_figures):
    """paperFigures' manifest and the rendered page: the expected figures drawn,
    each one an <img> that loaded."""
    out = os.path.join(case, "postProcessing", "report")
    with open(os.path.join(out, "report.json")) as f:
        manifest = json.load(f)
    drawn = [x["id"] for x in manifest["figures"] if x.get("file")]
    check(drawn == list(expected_figures), f"figures drawn {drawn}, expected {list(expected_figures)}: "
          f"{[(x['id'], x.get('reason')) for x in manifest['figures'] if not x.get('file')]}")
    result = render(os.path.join(out, "index.html"), os.path.join(out, "screenshot.png"))
    srcs = [r["src"] for r in result["results"]]
    check(sorted(srcs) == sorted(f"{x}.png" for x in expected_figures),
          f"images on the page {srcs}, expected {list(expected_figures)}")
    check(result["failed"] == 0 and all(r["ok"] and r["naturalWidth"] > 0 for r in result["results"]),
          f"images that did not load: {[r for r in result['results'] if not r['ok']]}")
    check(not result["warningShown"], "the page shows its missing-image warning although all images loaded")
    with open(os.path.join(out, "index.html")) as f:
        check_offline(f.read())
    check_fonts(manifest, result)
    print(f"  rendered {len(srcs)} images, all loaded: "
          + ", ".join(f"{r['src']} {r['naturalWidth']} px" for r in result["results"]))
    with open(os.path.join(out, "index.html")) as f:
        return manifest, f.read()


def paper_figures(case, env, *extra):
    status, out = run([PYTHON, os.path.join(SCRIPTS, "paperFigures.py"), case, *extra], env=env)
    check(status == 0, f"paperFigures.py exit {status}", out)
    return out


# -- the synthetic snapping case --------------------------------------------------
def raw_file(path, name, header, rows):
    with open(path, "w") as f:
        f.write(f"# {name}  FACE_DATA {len(rows)}\n# {header}\n")
        for r in rows:
            f.write(" ".join(f"{v:.8g}" for v in r) + "\n")


def synthetic_plane(folder, U, Lx):
    """A y = 0 plane sample of the raw format: a smooth flow past the origin."""
    rows_p, rows_u = [], []
    n = 0
    for i in range(80):
        for k in range(60):
            x = -1.5 * Lx + 4.5 * Lx * i / 79
            z = -1.5 * Lx + 3.5 * Lx * k / 59
            r2 = (x - 0.4 * Lx) ** 2 + z ** 2 + (0.3 * Lx) ** 2
            ux = U * (1 - (0.3 * Lx) ** 2 * ((x - 0.4 * Lx) ** 2 - z ** 2) / r2 ** 2)
            uz = -U * (0.3 * Lx) ** 2 * 2 * (x - 0.4 * Lx) * z / r2 ** 2
            p = 0.5 * (U * U - ux * ux - uz * uz)
            rows_p.append((x, 0.0, z, p))
            rows_u.append((x, 0.0, z, ux, 0.0, uz))
            n += 1
    os.makedirs(folder)
    raw_file(os.path.join(folder, "p_symmetryPlane.raw"), "p", "x  y  z  p", rows_p)
    raw_file(os.path.join(folder, "U_symmetryPlane.raw"), "U", "x  y  z  U_x  U_y  U_z", rows_u)


def write_csv(path, rows):
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)


def synthetic_snap_case(args, name):
    """snapCase's inputs, its tip-load study, and a made-up loop record that
    snaps through at 3 m/s and back at 1.5 m/s (q on the study's stable branches)."""
    case = fresh(args.work, name)
    copy_case(os.path.join(HERE, "snapCase"), case)
    env = tool_environment(args.lib)
    status, out = run([os.path.join(args.apps, "shellEquilibria"), "-case", case], env=dict(env, PWD=case),
                      cwd=case, timeout=120)
    check(status == 0, "shellEquilibria on snapCase failed", out)
    eq = os.path.join(case, "postProcessing", "shellEquilibria")
    with open(os.path.join(eq, "branches.csv")) as f:
        branches = list(csv.DictReader(f))
    with open(os.path.join(eq, "thresholds.json")) as f:
        th = json.load(f)
    names = [k for k in branches[0] if k not in ("F_N", "branch", "stable", "tipDeflection_m", "smallestEigenvalue_J")]
    check(names == ["q1", "q4"], f"snapCase coordinates {names}, expected q1 q4")
    stable = [r for r in branches if r["stable"] == "1"]
    curled = stable[0]["branch"]  # the stable branch at zero load
    opened = [r for r in stable if r["branch"] != curled]
    check(opened, "the tip-load study of snapCase has one stable branch only")
    opened_id = opened[0]["branch"]
    F1, F2 = th["F1"], th["F2"]

    def state(F, which):
        sel = [r for r in stable if r["branch"] == which]
        r = min(sel, key=lambda r: abs(float(r["F_N"]) - F))
        return [float(r[n]) for n in names]

    up = [0.5 * i for i in range(1, 8)]             # 0.5 .. 3.5
    down = [3.5 - 0.5 * i for i in range(1, 8)]     # 3.0 .. 0
    Fmax = F2 * 1.3
    rows, solves, steps = [], [], []
    branch = 0
    for i, (U, direction) in enumerate([(u, "up") for u in up] + [(u, "down") for u in down]):
        F = Fmax * (U / 3.5) ** 2
        snapped = (direction == "up" and U == 3.0) or (direction == "down" and U == 1.5)
        if snapped:
            branch = 1 - branch
        q = state(max(F, 1.05 * F1) if branch else F, opened_id if branch else curled)
        drag = (0.004 if branch == 0 else 0.0015) * U * U
        lift = (-0.001 if branch == 0 else 0.0008) * U * U
        nc = i == 3  # one non-converged fixed point: its spread is the error bar
        tag = f"step{i:03d}.fp0"
        row = {"step": i, "U_m_s": U, "direction": direction, "scheme": "fixedPoint"}
        row.update(dict(zip(names, q)))
        row.update({"drag_N": drag, "lift_N": lift,
                    "drag_min_N": 0.95 * drag if nc else "", "drag_max_N": 1.04 * drag if nc else "",
                    "lift_min_N": 1.05 * lift if nc else "", "lift_max_N": 0.96 * lift if nc else "",
                    "branch": branch, "snapped": int(snapped), "converged": int(not nc),
                    "flowSolves": 0 if U == 0 else 2, "wall_s": 5.0})
        rows.append(row)
        steps.append({"step": i, "U": U, "direction": direction, "branch": branch, "snapped": snapped})
        if U > 0:
            s = {"step": i, "U_m_s": U, "scheme": "fixedPoint", "tag": tag, "pass": 0, "probe": ""}
            s.update({f"shape_{n}": v for n, v in zip(names, q)})
            s.update({"drag_N": drag, "lift_N": lift, "cells": 14000 + i})
            solves.append(s)
            synthetic_plane(os.path.join(case, "loopWork", tag, "postProcessing", "yPlane", "40"), U, 0.1)
    # An adaptive schedule's probe that snapped and was bisected away (not promoted): record.py writes its
    # solve after every step's, with `step` the index of the next accepted step (4, the step before the
    # snap-through) and its own velocity and snapped shape; it is not a solve of step 4
    qp = state(Fmax * (3.5 / 3.5) ** 2, opened_id)
    probe = {"step": 4, "U_m_s": 3.5, "scheme": "fixedPoint", "tag": "probe000.fp0", "pass": 0, "probe": 0}
    probe.update({f"shape_{n}": v for n, v in zip(names, qp)})
    probe.update({"drag_N": 0.0015 * 3.5 ** 2, "lift_N": 0.0008 * 3.5 ** 2, "cells": 14100})
    solves.append(probe)
    synthetic_plane(os.path.join(case, "loopWork", "probe000.fp0", "postProcessing", "yPlane", "40"), 3.5, 0.1)
    loop = os.path.join(case, "postProcessing", "loop")
    os.makedirs(loop)
    write_csv(os.path.join(loop, "loop.csv"), rows)
    write_csv(os.path.join(loop, "solves.csv"), solves)
    snaps = [{"step": s["step"], "U": s["U"], "direction": s["direction"], "branch": s["branch"], "snapPass": 1}
             for s in steps if s["snapped"]]
    summary = {"scheme": "fixedPoint", "snapThroughVelocity": 3.0, "snapThroughBracket": [2.5, 3.0],
               "snapBackVelocity": 1.5, "snapBackBracket": [2.0, 1.5], "snaps": snaps, "converged": False,
               "notConverged": [{"step": 3}], "finished": True, "steps": len(rows),
               "flowSolves": 2 * len(solves), "mapFieldsFailures": 0, "wall_s": 5.0 * len(rows)}
    with open(os.path.join(loop, "loop.json"), "w") as f:
        json.dump(summary, f)
    # the continuation's output (its documented columns), made up the same way
    cont = []
    for b, which in ((0, curled), (1, opened_id)):
        sel = sorted([r for r in branches if r["branch"] == which], key=lambda r: float(r["F_N"]))
        for k, r in enumerate(sel[::10]):
            F = float(r["F_N"])
            U = 3.5 * math.sqrt(F / Fmax)
            c = {"branch": b, "point": k, "lambda": 0.5 * 1.225 * U * U, "U": U}
            c.update({n: r[n] for n in names})
            c.update({"drag": (0.004 if b == 0 else 0.0015) * U * U, "lift": (-0.001 if b == 0 else 0.0008) * U * U,
                      "dragSd": 0.0, "liftSd": 0.0, "tipRotation_deg": 0.0, "stable": r["stable"],
                      "smallestRealPart": r["smallestEigenvalue_J"], "modelError": 0.0})
            cont.append(c)
    os.makedirs(os.path.join(case, "postProcessing", "continuation"))
    write_csv(os.path.join(case, "postProcessing", "continuation", "branches.csv"), cont)
    # and its own figure, which the report copies (its layout read from the PNG's text)
    from snapfoamloop import plotcontinuation
    plotcontinuation.plot_continuation(os.path.join(case, "postProcessing", "continuation"))
    return case, env


# -- checks -------------------------------------------------------------------------
def do_snap(args):
    case, env = synthetic_snap_case(args, "snap")
    out = paper_figures(case, env)
    manifest, page = check_page(case, FIGURES + ("continuation",))
    check(manifest["coordinates"] == ["q1", "q4"], f"coordinates {manifest['coordinates']}")
    check(manifest["snapThroughVelocity"] == 3.0 and manifest["snapBackVelocity"] == 1.5,
          f"snap velocities in report.json: {manifest['snapThroughVelocity']}, {manifest['snapBackVelocity']}")
    # the brackets [2.5, 3] and [2, 1.5] of loop.json as middle +- half-width
    check("snaps through at 2.75 &plusmn; 0.25 m/s" in page and "back at 1.75 &plusmn; 0.25 m/s" in page,
          "the page does not name the snaps with their brackets")
    check("after the snap-through" in page and "before the snap-back" in page,
          "the page does not name the states around the snaps")
    check("Case <code>snap</code>" in page and "fixedPoint" in page, "captions do not name the case and scheme")
    check("spread of the last solves" in page, "the non-converged step's spread is not in the key numbers")
    tip = [x for x in manifest["figures"] if x["id"] == "tipload"][0]
    states = [(p["fold"], p["states"]) for p in (tip.get("info") or {}).get("panels", [])]
    check(states == [("F1", 2), ("F2", 2)], f"states in the tip-load 3-D panels {states}, expected two at F1 and F2")
    s3d = ([x for x in manifest["figures"] if x["id"] == "shapes3d"][0].get("info") or {}).get("states", [])
    check([x.split(":")[0] for x in s3d] == ["unloaded", "most loaded", "before the snap-through", "snapped"],
          f"3-D states {s3d}")
    flow_panels = {p["step"]: p for p in ([x for x in manifest["figures"] if x["id"] == "flow"][0].get("info") or {})
                   .get("panels", [])}
    check(4 in flow_panels and flow_panels[4]["solve"] == "step004.fp0",
          f"the flow panel before the snap-through shows solve {flow_panels.get(4)}, not step 4's own step004.fp0 "
          "(the adaptive schedule's probe row is not a solve of that step)")
    # snapCase's set-up is not the aileron's: the page must say there are no bars and why, not leave them out
    check("error bars (error model)" in page and "no error bars" in page and "differs in" in page,
          "the page does not say why the error model gives no bars")
    check("&plusmn;" not in page.split("Key numbers")[1].split("Figures")[0].replace(
        "2.75 &plusmn; 0.25", "").replace("1.75 &plusmn; 0.25", ""),
          "an error-model bar quoted for a case the tables are not of")
    check("a new mesh for every flow solve (14 meshes for 14 solves)" in page,
          "the mesh row does not count the fixed point's meshes (13 loaded steps of one solve each, 1 probe)")
    check("equilibria.nLoads" in page, "the equilibria block of shellProperties is not in the settings")
    for name in ("q1", "q4"):
        check(f"kinematics {name}" in page, f"coordinate {name} missing from the settings table")
    check("q3" not in page.split("Case settings")[1], "a third coordinate q3 appears in the settings")


def do_traced_tip_load(args):
    """The tip-load figure of a traced-path study: the aileron's shell with an
    imperfect clamp (5 coordinates, q1 q3 q4 qc qs), for which shellEquilibria
    traces one path by continuation (thresholds.json method) instead of the
    exhaustive sweep. Its F1 (14.0 N) and F2 (23.5 N) are both on the curled
    branch's load range (0 to F2), so each 3-D panel must show two states: the
    fold state and the stable state of the other stretch at that load. The
    sweep's equal-load rule found at most one (an empty F1 panel on the
    36-coordinate aileron)."""
    case = fresh(args.work, "tracedTipLoad")
    copy_case(os.path.join(ROOT, "cases", "aileron"), case)
    props = os.path.join(case, "constant", "shellProperties")
    text = open(props).read()
    text, n = re.subn(r"^membrane\b", "clamp { rootDisplacementStiffness 3e7; rootSlopeStiffness 2e5; }\nmembrane",
                      text, count=1, flags=re.M)
    check(n == 1, "no membrane entry in the aileron's shellProperties to put the clamp before")
    open(props, "w").write(text)
    env = tool_environment(args.lib)
    status, out = run([os.path.join(args.apps, "shellEquilibria"), "-case", case, "-noPlot"], env=dict(env, PWD=case),
                      cwd=case, timeout=120)
    check(status == 0, "shellEquilibria on the aileron with an imperfect clamp failed", out)
    with open(os.path.join(case, "postProcessing", "shellEquilibria", "thresholds.json")) as f:
        th = json.load(f)
    check(th["shallowDeadLoad"]["method"].startswith("pseudo-arclength continuation"),
          f"not a traced-path study: {th['shallowDeadLoad']['method']}")
    check(th.get("F1") is not None and 0 < th["F1"] < th["F2"], f"F1 {th.get('F1')}, F2 {th.get('F2')}: "
          "the case was chosen for 0 < F1 < F2 (both folds within the curled branch's loads)")
    paper_figures(case, env)
    manifest, page = check_page(case, ("tipload", "shapes3d"))  # shapes3d: the unloaded state alone
    tip = [x for x in manifest["figures"] if x["id"] == "tipload"][0]
    info = tip.get("info") or {}
    check(info.get("traced") is True, f"the figure did not see a traced path: {info}")
    panels = {p["fold"]: p for p in info.get("panels", [])}
    for name in ("F1", "F2"):
        check(name in panels and panels[name]["states"] == 2,
              f"{name} panel: {panels.get(name)} (expected the fold state and one other stable state)")
    check(not tip.get("notes"), f"the figure names parts it could not show: {tip.get('notes')}")
    check("traced by continuation" in page, "the caption does not say the path is traced")
    for entry in ("clamp.rootDisplacementStiffness", "clamp.rootSlopeStiffness", "<h3>system/shellCoupling</h3>",
                  "<h3>constant/turbulenceProperties</h3>", "RAS.RASModel"):
        check(entry in page, f"{entry} is not in the case settings")
    print(f"  traced path: F1 {th['F1']:.4g} N, F2 {th['F2']:.4g} N, two states in each 3-D panel")


def do_no_snap(args):
    case = fresh(args.work, "noSnap")
    copy_case(os.path.join(HERE, "loopCase"), case)
    from snapfoamloop.figures import flow
    path = os.path.join(case, "system", "controlDict")
    with open(path) as f:
        cd = f.read()
    with open(path, "w") as f:
        f.write(flow.add_plane_sampling(cd))
    env = tool_environment(args.lib)
    status, out = run([PYTHON, os.path.join(SCRIPTS, "velocityLoop.py"), case, "--apps", args.apps], env=env,
                      timeout=300)
    check(status == 0, f"velocityLoop.py on loopCase exit {status}", out)
    samples = [d for d in os.listdir(os.path.join(case, "loopWork"))
               if os.path.isdir(os.path.join(case, "loopWork", d, "postProcessing", "yPlane"))]
    check(len(samples) >= 2, f"yPlane samples in {len(samples)} solve folders (expected one per solve)")
    out = paper_figures(case, env)
    manifest, page = check_page(case, ("shapes", "shapes3d", "flow", "forces"))
    tip = [x for x in manifest["figures"] if x["id"] == "tipload"][0]
    check("shellEquilibria" in (tip.get("reason") or ""), f"tipload not drawn for the wrong reason: {tip}")
    check("Not drawn" in page, "the page does not say the tip-load figure is not drawn")
    check("<b>No snap</b>" in page and "none up to 2 m/s" in page, "the page does not say there is no snap")
    check(manifest["coordinates"] == ["q1", "q3", "q4"], f"coordinates {manifest['coordinates']}")


def do_missing_image(args):
    case, env = synthetic_snap_case(args, "missingImage")
    paper_figures(case, env)
    report = os.path.join(case, "postProcessing", "report")
    copy = os.path.join(args.work, "missingImage", "reportCopy")
    shutil.copytree(report, copy)
    os.remove(os.path.join(copy, "forces.png"))
    result = render(os.path.join(copy, "index.html"), os.path.join(copy, "screenshot.png"))
    bad = [r["src"] for r in result["results"] if not r["ok"]]
    check(bad == ["forces.png"] and result["failed"] == 1,
          f"a deleted forces.png was not detected as the one image not loaded: {result}")
    check(result["warningShown"], "the page does not show its warning for the missing image")
    print("  the deleted forces.png was detected (naturalWidth 0), the others loaded")


def do_geometry(args):
    from snapfoamloop.figures import geometry
    import numpy as np
    env = tool_environment(args.lib)
    # the third: Legendre factors in x and y, a compliant support and an
    # imperfect clamp (phi, qc, qs appended): every kind of term the model has
    legendre = """kinematics
{
    p0 { xPower 2; yPower 0; coefficient 0.5; }
    p1 { xPower 2; yPower 0; coefficient 0.5; xLegendre 1; }
    p2 { xPower 2; yPower 0; coefficient 0.5; yLegendre 2; }
    p3 { xPower 2; yPower 0; coefficient 0.5; xLegendre 3; yLegendre 2; }
    p4 { xPower 3; yPower 0; coefficient 0.5; xLegendre 2; yLegendre 4; }
}
support { rotationalStiffness 100; }
clamp { rootDisplacementStiffness 3e7; rootSlopeStiffness 2e3; }
"""
    # the fourth: a twist term odd in y (p5, x^2 y) on the whole span (mirrorY no: a half case refuses it)
    twist = legendre.replace("    p4 {", "    p5 { xPower 2; yPower 1; coefficient 0.5; }\n    p4 {")
    for name, source, q in (("loopCase", "loopCase", (8.0, -60.0, -70.0)), ("snapCase", "snapCase", (20.0, -40.0)),
                            ("legendre", "loopCase", (8.0, -3.0, -30.0, 2.0, -1.0, 0.05, 2.0, -30.0)),
                            ("twist", "loopCase", (8.0, -3.0, -30.0, 2.0, 20.0, -1.0, 0.05, 2.0, -30.0))):
        case = fresh(args.work, f"geometry.{name}")
        copy_case(os.path.join(HERE, source), case)
        if name in ("legendre", "twist"):
            props = os.path.join(case, "constant", "shellProperties")
            text = open(props).read()
            text, n = re.subn(r"^kinematics[^\n]*\n\{.*?^\}\n", legendre if name == "legendre" else twist, text,
                              count=1, flags=re.M | re.S)
            check(n == 1, "no kinematics block in loopCase's shellProperties")
            if name == "twist":
                text, n = re.subn(r"^(\s*mirrorY\s+)yes;", r"\1no;", text, count=1, flags=re.M)
                check(n == 1, "no mirrorY yes in loopCase's shellProperties")
            open(props, "w").write(text)
        status, out = run([os.path.join(args.apps, "shellSurface"), "-case", case, "-q",
                           "(" + " ".join(map(str, q)) + ")"], env=dict(env, PWD=case), cwd=case, timeout=60)
        check(status == 0, f"shellSurface on {name} failed", out)
        pts, mat = geometry.read_vtp_points(os.path.join(case, "constant", "triSurface", "shell.vtp"))
        shell = geometry.Shell(os.path.join(case, "constant", "shellProperties"))
        X, Y, Z = shell.position(np.array(q), mat[:, 0], mat[:, 1])
        err = float(np.abs(np.c_[X, Y, Z] - pts).max())
        check(err < 1e-6, f"{name}: the report's surface differs from shellSurface's by {err:.3g} m")
        print(f"  {name} ({len(q)} coordinates, {shell.model}): largest difference {err:.2g} m over {len(pts)} points")
        # the side view's outline must pass through both free edges of shellSurface's surface (a shell
        # symmetric in y projects one onto the other; the twist's do not coincide)
        ox, oz = shell.outline(np.array(q))
        line = np.c_[ox, oz][np.isfinite(ox)]
        edges = [e for e in (shell.Ly / 2, -shell.Ly / 2) if np.any(np.abs(mat[:, 1] - e) < 1e-9)]
        check(len(edges) == (1 if name != "twist" else 2), f"{name}: free edges in the VTK {edges}")
        for edge in edges:  # a half case (mirrorY) has the +Ly/2 edge only
            on = np.abs(mat[:, 1] - edge) < 1e-9
            gap = max(float(np.hypot(*(line - p).T).min()) for p in pts[on][:, [0, 2]])
            check(gap < 2e-3, f"{name}: the outline misses shellSurface's free edge y = {edge:.4g} m by {gap:.3g} m")


def do_tools(args):
    exe = chromium()
    status, out = run([exe, "--version"], timeout=60)
    check(status == 0, "chromium --version failed", out)
    print(f"  {out.strip().splitlines()[-1]}")


CHECKS = {"snap": do_snap, "noSnap": do_no_snap, "tracedTipLoad": do_traced_tip_load, "missingImage": do_missing_image, "geometry": do_geometry,
          "tools": do_tools}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("check", choices=sorted(CHECKS))
    ap.add_argument("--work", required=True)
    ap.add_argument("--apps", required=True)
    ap.add_argument("--lib", required=True)
    args = ap.parse_args()
    args.work, args.apps, args.lib = (os.path.abspath(x) for x in (args.work, args.apps, args.lib))
    os.makedirs(args.work, exist_ok=True)
    t0 = time.time()
    try:
        CHECKS[args.check](args)
    except (Failure, subprocess.TimeoutExpired) as e:
        print(f"reportTest {args.check}: FAILED: {e}", flush=True)
        return 1
    print(f"reportTest {args.check}: passed ({time.time() - t0:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
