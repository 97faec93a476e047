# SPDX-License-Identifier: GPL-3.0-or-later
"""postProcessing/report/index.html: one static page (no network, relative
image paths) with every figure of scripts/paperFigures.py, the key numbers,
the loop's steps and the case settings that produced them; report.json holds
the same numbers and the list of figures for scripts and tests.

The page checks itself: an inline script records, once the page has loaded,
whether each <img> loaded (naturalWidth > 0) in <pre id="image-check"> (JSON)
and shows a warning naming any figure that did not; the report test reads it
back from headless Chromium (tests/foamCoupling/reportTest.py)."""
import datetime
import html
import json
import math
import os
import re

from . import foamdict, kinematics
from .figures.common import PAGE_WIDTH_PX
from .figures.data import num

CHECK_SCRIPT = """
<script>
window.addEventListener("load", function () {
  var imgs = document.images, results = [], failed = [];
  for (var i = 0; i < imgs.length; i++) {
    var ok = imgs[i].complete && imgs[i].naturalWidth > 0;
    results.push({src: imgs[i].getAttribute("src"), naturalWidth: imgs[i].naturalWidth, ok: ok,
                  displayedWidth: imgs[i].getBoundingClientRect().width});
    if (!ok) failed.push(imgs[i].getAttribute("src"));
  }
  document.getElementById("image-check").textContent =
    JSON.stringify({images: imgs.length, failed: failed.length, results: results});
  if (failed.length) {
    var w = document.getElementById("image-warning");
    w.textContent = "Figure(s) that did not load: " + failed.join(", ") +
                    " (run scripts/paperFigures.py again in the case)";
    w.hidden = false;
  }
});
</script>
"""

STYLE = """
body { font-family: sans-serif; max-width: %(w)dpx; margin: 1em auto; padding: 0 16px; line-height: 1.4; color: #222; }
h1 { font-size: 1.6em; } h2 { border-bottom: 1px solid #ccc; padding-bottom: 0.2em; margin-top: 1.6em; }
table { border-collapse: collapse; margin: 0.6em 0; font-size: 0.95em; }
td, th { border: 1px solid #bbb; padding: 0.25em 0.6em; text-align: left; vertical-align: top; }
th { background: #f0f0f0; } td.n { text-align: right; font-variant-numeric: tabular-nums; }
figure { margin: 1.2em 0; }
figure img { display: block; width: 100%%; max-width: %(w)dpx; height: auto; box-sizing: border-box;
             border: 1px solid #ddd; }
details.q summary { cursor: pointer; color: #555; } div.q { max-width: 36em; font-size: 0.9em; }
figcaption { font-size: 0.95em; color: #333; margin-top: 0.3em; }
.missing { background: #fff4e0; border-left: 4px solid #e0a030; padding: 0.4em 0.8em; }
#image-warning { background: #ffe0e0; border-left: 4px solid #d03030; padding: 0.4em 0.8em; }
code { background: #f4f4f4; padding: 0 0.2em; } pre#image-check { display: none; }
""" % {"w": PAGE_WIDTH_PX}  # figures are shown PAGE_WIDTH_PX wide, the width figures/common.py draws them for


def esc(x):
    return html.escape(str(x))


def fmt(v, n=4):
    if v is None:
        return "n/a"
    if isinstance(v, float):
        if not math.isfinite(v):
            return str(v)
        return f"{v:.{n}g}"
    return str(v)


def table(rows, header=None):
    out = ["<table>"]
    if header:
        out.append("<tr>" + "".join(f"<th>{esc(h)}</th>" for h in header) + "</tr>")
    for r in rows:
        cells = []
        for c in r:
            cls = ' class="n"' if isinstance(c, (int, float)) else ""
            cells.append(f"<td{cls}>{esc(fmt(c)) if isinstance(c, (int, float)) else c}</td>")
        out.append("<tr>" + "".join(cells) + "</tr>")
    out.append("</table>")
    return "\n".join(out)


def dict_rows(d, prefix=""):
    """Flatten an OpenFOAM dictionary to (key, value) rows."""
    rows = []
    for k, v in (d or {}).items():
        if isinstance(v, dict):
            rows += dict_rows(v, f"{prefix}{k}.")
        else:
            val = "(" + " ".join(str(x) for x in v) + ")" if isinstance(v, list) else str(v)
            rows.append((esc(prefix + k), esc(val)))
    return rows


def settings_rows(path):
    """(rows, note) of a case dictionary for the settings tables, (None, '') when
    it does not exist. An #include line (system/shellCoupling includes
    system/velocityLoop, shown in its own table) is left out and named."""
    if not os.path.isfile(path):
        return None, ""
    with open(path) as f:
        text = f.read()
    includes = re.findall(r'^\s*#include\s+"([^"]+)"', text, re.M)
    text = re.sub(r'^\s*#include\s+"[^"]+"[^\n]*$', "", text, flags=re.M)
    try:
        values = foamdict.parse(text, path)
    except foamdict.DictError as e:
        return [("(not read)", esc(str(e)))], ""
    values.pop("FoamFile", None)
    note = f"; it includes {', '.join(includes)} (that table)" if includes else ""
    return dict_rows(values), note


def q_cell(names, q):
    """The coordinates of a loop step: inline for a few, else folded away (a
    36-coordinate ansatz would make every row 36 numbers wide) into a
    <details> that wraps 'name value' pairs."""
    if len(q) <= 4:
        return esc(" ".join(f"{v:.4g}" for v in q))
    pairs = ", ".join(f"{esc(n)}&nbsp;{v:.4g}" for n, v in zip(names, q))
    return f'<details class="q"><summary>{len(q)} values</summary><div class="q">{pairs}</div></details>'


def force_with_bar(r, key, mesh):
    """'23.46 N' plus the spread of a non-converged fixed point and, where the
    case has one, the error model's bar for its settings (figures/data.py
    mesh_error_statement: mesh level, coupling noise, stopping rule)."""
    v = float(r[f"{key}_N"])
    s = f"{v:.4g} N"
    lo, hi = num(r.get(f"{key}_min_N")), num(r.get(f"{key}_max_N"))
    if lo is not None and hi is not None:
        s += f" (spread of the last solves {lo:.4g}..{hi:.4g} N)"
    rel = (mesh or {}).get("relative", {}).get(key)
    if rel is not None and v != 0.0:
        s += f" &plusmn; {rel * abs(v):.2g} N (error model: {100 * rel:.2g}%)"
    return s


def bracket_pm(v, bracket):
    """'2.75 &plusmn; 0.25 m/s': the middle of the snap's bracket (the last
    velocity on the old branch, the first on the new) and its half-width; the
    recorded velocity when there is no bracket."""
    if not bracket or len(bracket) != 2 or None in bracket:
        return f"{v:g} m/s (no bracket recorded)"
    lo, hi = sorted(float(x) for x in bracket)
    return f"{(lo + hi) / 2:.4g} &plusmn; {(hi - lo) / 2:.2g} m/s"


def snap_velocity(v, bracket, errors):
    text = bracket_pm(v, bracket)
    if bracket and len(bracket) == 2 and None not in bracket:
        text += f" (the snap happened between {bracket[0]:g} and {bracket[1]:g} m/s; first velocity on the new " \
                f"branch {v:g} m/s)"
    e = (errors or {}).get("snapVelocity")
    if e is not None:
        text += f"; error model &plusmn; {e:.2g} m/s"
    return text


def chosen_rows(d):
    """The loop steps the key-numbers table shows: lowest and highest loaded
    velocity, the largest drag, the steps around each snap, the first
    non-converged ones."""
    rows = [r for r in d.rows or [] if float(r["U_m_s"]) > 0]
    if not rows:
        return []
    picks = [("lowest velocity", min(rows, key=lambda r: (float(r["U_m_s"]), int(r["step"])))),
             ("largest drag", max(rows, key=lambda r: float(r["drag_N"]))),
             ("highest velocity", min(rows, key=lambda r: (-float(r["U_m_s"]), int(r["step"]))))]
    for s in d.snaps():
        what = "snap-through" if s["direction"] == "up" else "snap-back"
        prev = d.row_of_step(int(s["step"]) - 1)
        if prev is not None and float(prev["U_m_s"]) > 0:
            picks.append((f"before the {what}", prev))
        this = d.row_of_step(s["step"])
        if this is not None and float(this["U_m_s"]) > 0:
            picks.append((f"after the {what}", this))
    picks += [("not converged", r) for r in rows if r.get("converged") == "0"][:3]
    out, seen = [], {}
    for why, r in picks:
        if r["step"] in seen:
            out[seen[r["step"]]][0] += ", " + why
        else:
            seen[r["step"]] = len(out)
            out.append([why, r])
    return out


def key_numbers(d, mesh, versions, extra):
    K = []  # (quantity, value html, source)
    th = d.thresholds or {}
    errors = (mesh or {}).get("errors") or {}

    def threshold(v):
        if v is None:
            return "none"
        rel = errors.get("thresholds")
        return f"{v:.4g} N" + (f" &plusmn; {rel * abs(v):.2g} N (error model: {100 * rel:.2g}%)" if rel else "")
    if th:
        K.append(("F1 (snap-back threshold, tip dead load)", threshold(th.get("F1")), "shellEquilibria/thresholds.json"))
        K.append(("F2 (snap-through threshold, tip dead load)", threshold(th.get("F2")),
                  "shellEquilibria/thresholds.json"))
    else:
        K.append(("F1, F2", "not computed (no shellEquilibria output)", ""))
    s = d.summary or {}
    Umax = max((float(r["U_m_s"]) for r in d.rows or []), default=None)
    if d.rows:
        finished = "" if s.get("finished") else " (loop not finished)"
        if s.get("snapThroughVelocity") is not None:
            K.append(("snap-through velocity", snap_velocity(s["snapThroughVelocity"], s.get("snapThroughBracket"),
                                                             errors), "loop/loop.json"))
        else:
            K.append(("snap-through velocity", f"none up to {Umax:g} m/s{finished}", "loop/loop.json"))
        if s.get("snapBackVelocity") is not None:
            K.append(("snap-back velocity", snap_velocity(s["snapBackVelocity"], s.get("snapBackBracket"), errors),
                      "loop/loop.json"))
        else:
            why = "" if s.get("snapThroughVelocity") is not None else " (no snap-through to come back from)"
            K.append(("snap-back velocity", f"none{why}{finished}", "loop/loop.json"))
        K.append(("wind tunnel (paper, for comparison; not fitted)", "snap-through ~29 m/s, snap-back 15-17 m/s",
                  "the paper"))
        folds = [num(r.get("frozenFoldAbove_m_s")) for r in d.rows if num(r.get("frozenFoldAbove_m_s")) is not None]
        if folds:
            K.append(("frozen-direction fold above the states (an estimate of the snap-through velocity)",
                      f"{min(folds):.3g}-{max(folds):.3g} m/s", "loop/loop.csv frozenFoldAbove_m_s"))
        for why, r in chosen_rows(d):
            K.append((f"drag at {float(r['U_m_s']):g} m/s ({r['direction']}, {why})",
                      force_with_bar(r, "drag", mesh), "loop/loop.csv"))
            K.append((f"lift at {float(r['U_m_s']):g} m/s ({r['direction']}, {why})",
                      force_with_bar(r, "lift", mesh), "loop/loop.csv"))
        conv = "all converged" if s.get("converged") else f"{len(s.get('notConverged', []))} not converged"
        K.append(("velocities / flow solves", f"{s.get('steps', len(d.rows))} steps, {s.get('flowSolves', '?')} flow "
                  f"solves ({conv})", "loop/loop.json"))
        if s.get("wall_s") is not None:
            K.append(("wall time of the loop's steps", f"{s['wall_s']:.0f} s ({s['wall_s'] / 60:.1f} min)",
                      "loop/loop.json wall_s"))
    else:
        K.append(("velocity loop", "not run (no postProcessing/loop/loop.csv)", ""))
    cf = d.continuation_folds or {}
    for fold in cf.get("folds") or []:
        if isinstance(fold, dict) and isinstance(fold.get("U"), (int, float)):
            e = fold.get("errorBar_m_s")
            e = e.get("total") if isinstance(e, dict) else e
            bar = f" &plusmn; {e:.2g}" if isinstance(e, (int, float)) and not isinstance(e, bool) else ""
            K.append((f"continuation fold ({esc(fold.get('kind', 'fold'))}, branch {esc(fold.get('branch', '?'))})",
                      f"{fold['U']:.4g}{bar} m/s", "continuation/folds.json"))
    bist = cf.get("bistableInterval_m_s")
    if isinstance(bist, list) and len(bist) == 2 and all(isinstance(x, (int, float)) for x in bist):
        K.append(("bistable velocity interval (continuation)", f"{bist[0]:.4g}-{bist[1]:.4g} m/s",
                  "continuation/folds.json"))
    cells = d.cells()
    level = (d.velocity_loop or {}).get("meshLevel", "?")
    if cells:
        made, remeshes, solves = d.meshes()
        size = f"{cells[0]}-{cells[1]} cells" if cells[0] != cells[1] else f"{cells[0]} cells"
        if d.scheme == "movingMesh":
            how = (f"movingMesh: {made} mesh{'es' if made != 1 else ''} for {solves} flow solves; the mesh moves "
                   f"with the shell and was made again {remeshes} time{'s' if remeshes != 1 else ''} where it "
                   "could not follow")
        else:
            how = f"{d.scheme}: a new mesh for every flow solve ({made} meshes for {solves} solves)"
        K.append(("mesh size", f"{size}, level {esc(level)} ({esc(how)})", "loop/solves.csv cells, tag"))
    if mesh:
        K.append(("error bars (error model)", esc(mesh["text"]), esc(mesh["source"])))
        me = mesh.get("modelErrors")
        if me:
            K.append(("not in the bars: shape model (kinematics)", esc(me["shapeModel"]["text"]),
                      "docs/model/ansatz-legendre.csv"))
            K.append(("not in the bars: turbulence model", esc(me["turbulenceModel"]["text"]),
                      "docs/benchmarks/turbulenceModel-kOmegaSST.json"))
            if me.get("nearWall"):  # records made before the near-wall study have none
                K.append(("not in the bars: near-wall treatment", esc(me["nearWall"]["text"]),
                          "docs/benchmarks/wallTreatment.json"))
            K.append(("not in the bars, not measured", esc("; ".join(me["notMeasured"])), "docs/benchmarks.md"))
    for k, v in versions.items():
        K.append((f"software: {k}", esc(v), ""))
    for k, v in extra:
        K.append((k, v, ""))
    return K


def figure_html(f):
    if f.get("file"):
        extra = ""
        if f.get("missing"):
            extra = ('<p class="missing">Not drawn (no sample): ' + esc("; ".join(f["missing"])) +
                     ". <code>scripts/paperFigures.py --resolve-flow</code> solves them again.</p>")
        if f.get("notes"):
            extra += '<p class="missing">Not shown: ' + esc("; ".join(f["notes"])) + ".</p>"
        return (f'<figure id="{esc(f["id"])}"><img src="{esc(f["file"])}" alt="{esc(f["title"])}">'
                f'<figcaption><b>{esc(f["title"])}.</b> {f["caption"]}</figcaption></figure>{extra}')
    return f'<h3>{esc(f["title"])}</h3><p class="missing">Not drawn: {esc(f["reason"])}.</p>'


def write(d, out_dir, figures, versions, mesh, command, seconds, flow_note):
    s = d.summary or {}
    when = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    title = f"snapfoam report: case {d.name}" + (f", scheme {d.scheme}" if d.scheme else "")
    parts = [f"<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{esc(title)}</title>"
             f"<style>{STYLE}</style></head><body>",
             f"<h1>{esc(title)}</h1>",
             f"<p>Made {when} by <code>{esc(command)}</code> from the outputs in <code>{esc(d.case)}/postProcessing"
             f"</code> (in {seconds:.0f} s). Nothing on this page is fitted to the wind tunnel; every number is read "
             f"from the case's outputs (sources named).</p>",
             '<p id="image-warning" hidden></p>']
    # short verdict
    if d.rows:
        Umax = max(float(r["U_m_s"]) for r in d.rows)
        if s.get("snapThroughVelocity") is not None:
            verdict = (f"The shell <b>snaps through at {bracket_pm(s['snapThroughVelocity'], s.get('snapThroughBracket'))}"
                       "</b>" +
                       (f" and <b>back at {bracket_pm(s['snapBackVelocity'], s.get('snapBackBracket'))}</b>"
                        if s.get("snapBackVelocity") is not None else " and does not snap back")
                       + f" in the loop 0 &rarr; {Umax:g} &rarr; 0 m/s")
        else:
            verdict = f"<b>No snap</b> in the loop 0 &rarr; {Umax:g} &rarr; 0 m/s"
        parts.append(f"<p>{verdict} (coupling scheme {esc(d.scheme)}; the wind tunnel snapped at about 29 m/s and "
                     f"back at 15-17 m/s).</p>")
    parts.append("<h2>Key numbers</h2>")
    parts.append(table([(esc(a), b, esc(c)) for a, b, c in key_numbers(d, mesh, versions, [])],
                       ["quantity", "value", "source"]))
    parts.append("<h2>Figures</h2>")
    parts += [figure_html(f) for f in figures]
    parts.append("<h2>How the flow figure is made</h2>")
    parts.append(f"<p>{flow_note}</p>")
    if d.rows:
        parts.append("<h2>Every loop step</h2><details open><summary>loop.csv (q: "
                     + esc(", ".join(d.names)) + ")</summary>")
        rows = []
        for r in d.rows:
            q = d.q(r)
            rows.append((int(r["step"]), float(r["U_m_s"]), esc(r["direction"]), float(r["drag_N"]),
                         float(r["lift_N"]), round(d.shell.tip_rotation_deg(q), 1), esc(r["branch"]),
                         "yes" if r.get("snapped") == "1" else "", int(float(r.get("flowSolves") or 0)),
                         "yes" if r.get("converged") == "1" else "NO", q_cell(d.names, q)))
        parts.append(table(rows, ["step", "U (m/s)", "direction", "drag (N)", "lift (N)", "tip rotation (deg)",
                                  "branch", "snapped", "flow solves", "converged", "q"]))
        parts.append("</details>")
    parts.append("<h2>Case settings</h2>")
    sh = d.shell.raw
    kin = [(esc(n), esc(f"q {t.c:.6g} {kinematics.describe(t)}")) for n, t in zip(d.names, d.shell.terms)]
    shell_rows = []
    # every block that changes the shell's equilibria (support: the rotational stiffness of a compliant support,
    # clamp: the imperfect clamp's stiffnesses, equilibria: the tip-load study's range), not only the coordinates
    for block in ("planform", "naturalShape", "stiffness", "membrane", "surface", "support", "clamp", "equilibria"):
        if isinstance(sh.get(block), dict):
            shell_rows += dict_rows(sh[block], block + ".")
    parts.append("<h3>constant/shellProperties</h3>" + table(shell_rows + [("kinematics " + a, b) for a, b in kin],
                                                            ["entry", "value"]))
    if d.velocity_loop:
        parts.append("<h3>system/velocityLoop</h3>" + table(dict_rows(d.velocity_loop), ["entry", "value"]))
    if d.flow_conditions:
        parts.append("<h3>system/flowConditions</h3>" + table(dict_rows(d.flow_conditions), ["entry", "value"]))
    for rel, why in (("system/shellCoupling", "the coupling inside one flow solve (movingMesh)"),
                     ("constant/turbulenceProperties", "the turbulence model"),
                     ("system/accuracy", "the error budget the settings were chosen for")):
        rows, note = settings_rows(os.path.join(d.case, rel))
        if rows is not None:
            parts.append(f"<h3>{esc(rel)}</h3><p>{esc(why)}{esc(note)}</p>" + table(rows, ["entry", "value"]))
    parts.append('<pre id="image-check">not run</pre>')
    parts.append(CHECK_SCRIPT)
    parts.append("</body></html>\n")
    path = os.path.join(out_dir, "index.html")
    with open(path + ".tmp", "w") as f:
        f.write("\n".join(parts))
    os.replace(path + ".tmp", path)
    manifest = {"case": d.name, "scheme": d.scheme, "coordinates": d.names, "made": when,
                "figures": [{k: f.get(k) for k in ("id", "file", "title", "reason", "missing", "notes",
                                                          "info", "layout")} for f in figures],
                "snapThroughVelocity": s.get("snapThroughVelocity"), "snapBackVelocity": s.get("snapBackVelocity"),
                "F1": (d.thresholds or {}).get("F1"), "F2": (d.thresholds or {}).get("F2"),
                "flowSolves": s.get("flowSolves"), "cells": d.cells(), "versions": versions, "meshError": mesh}
    with open(os.path.join(out_dir, "report.json.tmp"), "w") as f:
        json.dump(manifest, f, indent=1)
    os.replace(os.path.join(out_dir, "report.json.tmp"), os.path.join(out_dir, "report.json"))
    return path
