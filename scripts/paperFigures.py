#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Every figure of the paper from a case's own results, and the page that
ties them together.

Usage: paperFigures.py [CASE] [--resolve-flow] [--np N] [--apps DIR]

Reads CASE/postProcessing/{shellEquilibria,loop,continuation} (whatever
exists) and CASE/loopWork/<solve>/postProcessing/yPlane (the y = 0 plane
samples the case's controlDict writes at every flow solve), and writes into
CASE/postProcessing/report/:

  tipload.png   tip deflection against a tip force, stable solid, unstable
                dashed, F1 and F2 marked (a traced path as one path); in 3-D at
                F1 and F2 the fold state and the other stable state(s) there
  shapes.png    side view of the centreline and outline at every loop step,
                coloured by velocity, one panel per stretch between snaps
  shapes3d.png  the unloaded, the most loaded, the last curled and the
                snapped shell in 3-D
  flow.png      pressure coefficient (one scale) and streamlines in y = 0 at
                the lowest and highest velocity and before/after each snap
  forces.png    drag and lift against U, up and down, scheme, snaps, the wind
                tunnel's snap bands, the continuation's branches if any
  continuation.png  the continuation's own figure, copied, when it exists
  index.html    the page (static, offline); report.json the same numbers

--resolve-flow solves the flow of the states of flow.png that have no plane
sample again (the loop's FlowSolver, same mesh and settings, --np processes,
in postProcessing/report/flowWork/): for records made before the yPlane
function object existed. Exit status 0, 1 when a figure failed (the page
still names it), 2 on bad inputs. docs/report.md says how and why.
"""
import argparse
import os
import shlex
import shutil
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from snapfoamloop import foamdict, report  # noqa: E402
from snapfoamloop.figures import common, data, flow, forces, shapes, tipload  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

FLOW_NOTE = (
    "OpenFOAM's own <code>surfaces</code> function object (<code>yPlane</code> in the case's "
    "<code>system/controlDict</code>) samples p and U on the <code>symmetryPlane</code> patch, which is the plane "
    "y = 0 of the half domain, as plain-text face values (<code>raw</code>), once per flow solve with its final "
    "fields. The velocity loop deletes the fields of old solves but keeps each solve's <code>postProcessing/</code>, "
    "so every solve leaves its plane (a few hundred kB) in <code>loopWork/&lt;solve&gt;/postProcessing/yPlane/</code>, "
    "and the figure is drawn later by matplotlib with no extra solve, no display and no GPU: a Delaunay "
    "triangulation of the face centres with the triangles that cut the shell masked (the shell is a baffle, the "
    "pressure jumps across it), pressure filled, streamlines of (U<sub>x</sub>, U<sub>z</sub>) interpolated onto a "
    "regular grid. Why not ParaView's pvbatch: it needs an offscreen OpenGL (OSMesa or Xvfb) build on a headless "
    "machine and a large extra package, and rendering after the loop would need the fields the loop deletes; the "
    "sample costs nothing at solve time and the drawing needs only matplotlib, already used for every other "
    "figure. The shell drawn in each panel is the shape of that solve (solves.csv), the flow is that of the last "
    "solve of the step. For a record made before the function object was added, "
    "<code>paperFigures.py --resolve-flow</code> solves the few states needed again with the loop's own solver.")


def png_description(path):
    """The JSON of a PNG's tEXt 'Description' chunk (plotcontinuation.py's:
    json.dumps writes ASCII, so matplotlib stores it as tEXt), or None."""
    import json
    import struct
    try:
        with open(path, "rb") as f:
            data = f.read()
    except OSError:
        return None
    i = 8
    while i + 8 <= len(data):
        n, kind = struct.unpack(">I4s", data[i:i + 8])
        body = data[i + 8:i + 8 + n]
        if kind == b"tEXt" and body.startswith(b"Description\0"):
            try:
                return json.loads(body[len(b"Description\0"):].decode("latin-1"))
            except ValueError:
                return None
        i += 12 + n
    return None


def caption(kind, d):
    cs = f"Case <code>{report.esc(d.name)}</code>, scheme {report.esc(d.scheme or 'n/a')}, " \
         f"{report.esc(d.shell.model)} surface."
    th = d.thresholds or {}
    return {
        "tipload": "Top: tip deflection w(L<sub>x</sub>, 0) of the clamped shell against a tip dead load "
                   "(shallow description, the paper's figure 2) from <code>shellEquilibria</code>: "
                   + ("the one path traced by continuation from the unloaded state (a richer ansatz or the "
                      "imperfect clamp: the exhaustive search does not apply), "
                      if tipload.traced(d) else "every equilibrium branch of the sweep, ")
                   + "stable solid, unstable dashed; F1 = "
                   f"{report.fmt(th.get('F1'))} N, F2 = {report.fmt(th.get('F2'))} N marked at the folds. "
                   "Bottom: at F1 and at F2, the fold state (thresholds.json: the stable branch that ends "
                   "there) and the other stable state(s) at the same load (the row of each other stable "
                   "stretch of branches.csv nearest that load): the states between which the shell jumps. " + cs,
        "shapes": "Side view (x, z) of the shell at every step of the velocity loop: centreline y = 0 (thick) and "
                  "outline (free edge and tip, thin), coloured by velocity; one panel per stretch of the loop "
                  "between snaps, the state before a snap dashed black, after it red (compare the paper's "
                  "figure 3 right, wind-tunnel snapshots). " + cs,
        "shapes3d": "The unloaded shell, the shell at the highest velocity of the loop and, where the loop snapped "
                    "through, the last state before the snap-through (the most deformed curled state) and the first "
                    "after it, on equal axes. " + cs,
        "flow": "Pressure coefficient (colour, C<sub>p</sub> = (p &minus; p<sub>outlet</sub>) / "
                "(&frac12; &rho; U<sup>2</sup>) with U the step's freestream velocity, on one scale for every panel "
                "so that panels at different velocities, and before and after a snap, compare) and streamlines of "
                "the in-plane velocity in the symmetry plane y = 0, around the shape solved, at the lowest and "
                "highest velocity of the loop and before and after each snap (the paper's figure 5 right); each "
                "panel is the last solve of its step (an adaptive schedule's probes are not). " + cs,
        "forces": "Drag and lift of the whole shell against the freestream velocity, up (solid) and down (dashed) "
                  "paths labelled with the coupling scheme, snaps starred, non-converged fixed points with the "
                  "spread of their last solves; the wind tunnel's snap velocities as labelled bands (not fitted), "
                  "the continuation's branches (postProcessing/continuation/branches.csv) when present, stable "
                  "solid, unstable dashed (the paper's figures 4 and 5 left). " + cs,
        "continuation": "The continuation's own figure (postProcessing/continuation/continuation.png, drawn by "
                        "scripts/snapfoamloop/plotcontinuation.py, copied as it is): the shell's equilibrium "
                        "branches under the flow against U, stable solid, unstable dashed, folds marked. " + cs,
    }[kind]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("case", nargs="?", default=".")
    ap.add_argument("--resolve-flow", action="store_true",
                    help="solve again the flow states of flow.png that have no plane sample")
    ap.add_argument("--np", type=int, default=1, help="processes for --resolve-flow solves (default 1)")
    ap.add_argument("--apps", default=os.path.join(os.environ.get("SNAPFOAM_BUILD_DIR", os.path.join(ROOT, "build")),
                                                   "apps"))
    a = ap.parse_args(argv)
    t0 = time.time()
    case = os.path.abspath(a.case)
    if not os.path.isfile(os.path.join(case, "constant", "shellProperties")):
        print(f"paperFigures: {case} is not a snapfoam case (no constant/shellProperties)", file=sys.stderr)
        return 2
    try:
        d = data.CaseData(case)
    except (ValueError, foamdict.DictError, OSError) as e:
        print(f"paperFigures: {e}", file=sys.stderr)
        return 2
    out = os.path.join(case, "postProcessing", "report")
    os.makedirs(out, exist_ok=True)
    if a.resolve_flow and d.rows:
        lib = os.path.join(os.path.dirname(os.path.abspath(a.apps)), "src", "foamCoupling")
        os.environ["LD_LIBRARY_PATH"] = lib + (":" + os.environ["LD_LIBRARY_PATH"]
                                               if os.environ.get("LD_LIBRARY_PATH") else "")
        try:
            flow.resolve(d, os.path.abspath(a.apps), a.np, os.path.join(out, "flowWork"))
        except Exception as e:  # noqa: BLE001 - reported, the rest of the page is still made
            print(f"paperFigures: --resolve-flow failed: {e}", file=sys.stderr)

    def copy_continuation(p):
        """The continuation's own figure (scripts/snapfoamloop/plotcontinuation.py), as it drew it; its
        width and smallest font from the JSON it carries as PNG text (Description), for report.json."""
        shutil.copy2(d.continuation_png, p + ".tmp")
        os.replace(p + ".tmp", p)
        layout = (png_description(p) or {}).get("layout")
        return p, None, None, None, layout

    figures, failed = [], []
    jobs = [("tipload", "Tip load: equilibria, thresholds and shapes", lambda p: tipload.draw(d, p)),
            ("shapes", "Shell shapes along the loop (side view)", lambda p: shapes.draw_side(d, p)),
            ("shapes3d", "Shell shapes in 3-D", lambda p: shapes.draw_3d(d, p)),
            ("flow", "Flow in the plane y = 0", lambda p: flow.draw(d, p)),
            ("forces", "Drag and lift against velocity", lambda p: forces.draw(d, p))]
    if os.path.isfile(d.continuation_png):
        jobs.append(("continuation", "Equilibrium branches under the flow (continuation)", copy_continuation))
    for fid, title, job in jobs:
        path = os.path.join(out, f"{fid}.png")
        entry = {"id": fid, "title": title, "file": None, "caption": caption(fid, d)}
        try:
            # (path or None, reason) or, for some figures, (path, reason, notes, info): notes are the parts the
            # figure could not show (named on the page), info goes to report.json
            result = job(path)
            made, reason = result[0], result[1]
            if len(result) > 2 and result[2]:
                entry["missing" if fid == "flow" else "notes"] = result[2]
            if len(result) > 3 and result[3]:
                entry["info"] = result[3]
            if made and (common.layout(made) or (len(result) > 4 and result[4])):
                entry["layout"] = common.layout(made) or result[4]
        except Exception as e:  # noqa: BLE001 - one failed figure must not lose the others
            import traceback
            traceback.print_exc()
            made, reason = None, f"FAILED: {type(e).__name__}: {e}"
            failed.append(fid)
        if made:
            entry["file"] = os.path.basename(made)
        else:
            entry["reason"] = reason
            if os.path.exists(path):
                os.remove(path)  # no stale figure from an earlier run
        figures.append(entry)
        print(f"paperFigures: {fid}: {'wrote ' + made if made else 'not drawn: ' + reason}")
    versions = data.versions(ROOT)
    mesh = data.mesh_error_statement(ROOT, d.name, d.case)
    command = "scripts/paperFigures.py " + " ".join(shlex.quote(x) for x in (argv if argv is not None else sys.argv[1:]))
    page = report.write(d, out, figures, versions, mesh, command.strip(), time.time() - t0, FLOW_NOTE)
    print(f"paperFigures: wrote {page} ({sum(1 for f in figures if f['file'])} figures) in {time.time() - t0:.1f} s")
    if failed:
        print(f"paperFigures: FAILED figures: {', '.join(failed)}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
