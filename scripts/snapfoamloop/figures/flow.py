# SPDX-License-Identifier: GPL-3.0-or-later
"""The flow in the y = 0 plane (the paper's figure 5 right): the pressure
coefficient (colour, one scale for every panel) and in-plane streamlines around the shell, at the lowest and the
highest velocity of the loop and before and after each snap.

The data are OpenFOAM's own: the `yPlane` surfaces function object of the
case's controlDict writes p and U on the symmetryPlane patch (the half
domain's y = 0 plane), as plain-text face values, once per solve with the
final fields, into loopWork/<solve>/postProcessing/yPlane/<time>/; the loop
deletes the fields but keeps that folder. For a record made without it,
resolve() solves the few states needed again with the loop's own FlowSolver
(same mesh, same settings) in postProcessing/report/flowWork/. Drawn with
matplotlib only: a Delaunay triangulation of the face centres, the
triangles that cut the shell (a baffle: the pressure jumps across it)
masked, streamlines on a regular grid interpolated from it."""
import json
import os
import re
import shutil

import numpy as np

from .common import PAGE_WIDTH_IN, plt, save

FO = """
    // Added by scripts/paperFigures.py --resolve-flow (the report's flow figure)
    yPlane
    {
        type            surfaces;
        libs            ("libsampling.so");
        writeControl    writeTime;
        surfaceFormat   raw;
        fields          (p U);
        surfaces
        (
            symmetryPlane { type patch; patches (symmetryPlane); interpolate false; }
        );
    }
"""


def add_plane_sampling(text):
    """controlDict text with the yPlane function object appended at the END of
    its functions block: it must come after shellForces, whose writeAndEnd
    makes the converged iteration a write time for the objects after it."""
    m = re.search(r"^functions\s*\{", text, re.M)
    if not m:
        return text + "\nfunctions\n{" + FO + "}\n"
    depth, i = 1, m.end()
    while depth and i < len(text):
        if text.startswith("//", i):
            i = text.find("\n", i)
            i = len(text) if i < 0 else i
            continue
        if text.startswith("/*", i):
            j = text.find("*/", i + 2)
            i = len(text) if j < 0 else j + 2
            continue
        depth += {"{": 1, "}": -1}.get(text[i], 0)
        i += 1
    if depth:
        raise ValueError("controlDict: unbalanced braces in the functions block")
    return text[:i - 1] + FO + text[i - 1:]


def flow_states(d):
    """[(label, loop row)]: lowest and highest loaded velocity, and the step
    before and the step of each snap; each step once."""
    rows = [r for r in d.rows or [] if float(r["U_m_s"]) > 0]
    if not rows:
        return []
    out = []
    low = min(rows, key=lambda r: (float(r["U_m_s"]), int(r["step"])))
    high = min(rows, key=lambda r: (-float(r["U_m_s"]), int(r["step"])))
    out.append((f"lowest velocity {float(low['U_m_s']):g} m/s ({low['direction']})", low))
    out.append((f"highest velocity {float(high['U_m_s']):g} m/s ({high['direction']})", high))
    for s in d.snaps():
        what = "snap-through" if s["direction"] == "up" else "snap-back"
        prev = d.row_of_step(int(s["step"]) - 1)
        this = d.row_of_step(s["step"])
        if prev is not None and float(prev["U_m_s"]) > 0:
            out.append((f"before the {what}: {float(prev['U_m_s']):g} m/s ({prev['direction']})", prev))
        if this is not None and float(this["U_m_s"]) > 0:
            out.append((f"after the {what}: {float(this['U_m_s']):g} m/s ({this['direction']})", this))
    seen, unique = set(), []
    for label, r in out:
        if r["step"] in seen:
            for i, (l2, r2) in enumerate(unique):
                if r2["step"] == r["step"]:
                    unique[i] = (l2 + "; " + label.split(":")[0], r2)
            continue
        seen.add(r["step"])
        unique.append((label, r))
    return unique


def solved_shape(d, row):
    """The tag and shape q of the last flow solve of a step (the flow shown)."""
    s = d.last_solve(row["step"])
    if s is None:
        return None, d.q(row)
    try:
        q = np.array([float(s[f"shape_{n}"]) for n in d.names])
    except (KeyError, ValueError):
        q = d.q(row)
    return s["tag"], q


def _crossing_mask(tri, sx, sz):
    """True for the triangles one of whose edges crosses the polyline (sx, sz)."""
    x, z, t = tri.x, tri.y, tri.triangles
    mask = np.zeros(len(t), dtype=bool)
    ax_, az_ = sx[:-1], sz[:-1]
    bx_, bz_ = sx[1:], sz[1:]
    for i, j in ((0, 1), (1, 2), (2, 0)):
        px, pz = x[t[:, i]][:, None], z[t[:, i]][:, None]
        qx, qz = x[t[:, j]][:, None], z[t[:, j]][:, None]

        def orient(ox, oz, ux, uz, vx, vz):
            return np.sign((ux - ox) * (vz - oz) - (uz - oz) * (vx - ox))
        o1 = orient(px, pz, qx, qz, ax_, az_)
        o2 = orient(px, pz, qx, qz, bx_, bz_)
        o3 = orient(ax_, az_, bx_, bz_, px, pz)
        o4 = orient(ax_, az_, bx_, bz_, qx, qz)
        mask |= np.any((o1 != o2) & (o3 != o4), axis=1)
    return mask


def draw(d, path):
    import matplotlib.tri as mtri
    states = flow_states(d)
    if not states:
        return None, "no loaded step in the loop record", []
    have, missing = [], []
    for label, row in states:
        tag, q = solved_shape(d, row)
        sample = d.plane_sample(tag, row["U_m_s"], list(q)) if tag else None
        if sample is None:
            missing.append(f"{label} (solve {tag or '?'})")
        else:
            have.append((label, row, tag, q, sample))
    if not have:
        return None, ("no y = 0 plane samples in the solve folders (a record made before the yPlane function "
                      "object was in system/controlDict): run scripts/paperFigures.py --resolve-flow"), missing
    sh = d.shell
    n = len(have)
    ncol = min(n, 2)
    nrow = (n + ncol - 1) // ncol
    # the panels' data first: one pressure scale for all of them needs every panel's values
    panels = []
    for label, row, tag, q, (pts, p, U, folder) in have:
        cx, cz = sh.centreline(q, n=241)
        L = sh.Lx
        x0, x1 = cx.min() - 0.8 * L, cx.max() + 1.6 * L
        z0, z1 = cz.min() - 0.8 * L, cz.max() + 0.8 * L
        # never beyond the sampled plane (a small domain)
        x0, x1 = max(x0, pts[:, 0].min()), min(x1, pts[:, 0].max())
        z0, z1 = max(z0, pts[:, 2].min()), min(z1, pts[:, 2].max())
        pad = 0.3 * L
        sel = (pts[:, 0] > x0 - pad) & (pts[:, 0] < x1 + pad) & (pts[:, 2] > z0 - pad) & (pts[:, 2] < z1 + pad)
        tri = mtri.Triangulation(pts[sel, 0], pts[sel, 2])
        tri.set_mask(_crossing_mask(tri, cx, cz))
        # simpleFoam's p is kinematic (p/rho): Cp = p / (U^2/2) needs no density, and makes panels at different
        # velocities comparable on one scale (the kinematic pressure grows as U^2)
        Uinf = float(row["U_m_s"])
        cp = p[sel] / (0.5 * Uinf * Uinf)
        panels.append((label, tag, folder, cx, cz, (x0, x1, z0, z1), tri, cp, U[sel]))
    lim = float(np.percentile(np.abs(np.concatenate([pn[7] for pn in panels])), 99)) or 1.0
    lim = float(np.ceil(lim * 20) / 20)  # a round full scale (steps of 0.05)
    levels = np.linspace(-lim, lim, 41)
    # constrained layout: one colour bar for every panel (the scale is shared), beside them
    fig, axes = plt.subplots(nrow, ncol, figsize=(PAGE_WIDTH_IN, 4.6 * nrow + 0.6), squeeze=False,
                             layout="constrained")
    for k, (label, tag, folder, cx, cz, (x0, x1, z0, z1), tri, cp, Us) in enumerate(panels):
        ax = axes[k // ncol][k % ncol]
        cs = ax.tricontourf(tri, cp, levels=levels, cmap="RdBu_r", extend="both")
        gx = np.linspace(x0, x1, 160)
        gz = np.linspace(z0, z1, int(160 * (z1 - z0) / (x1 - x0)) + 2)
        GX, GZ = np.meshgrid(gx, gz)
        ux = mtri.LinearTriInterpolator(tri, Us[:, 0])(GX, GZ)
        uz = mtri.LinearTriInterpolator(tri, Us[:, 2])(GX, GZ)
        speed = np.ma.sqrt(ux ** 2 + uz ** 2)
        ax.streamplot(gx, gz, ux.filled(np.nan), uz.filled(np.nan), color="k", linewidth=0.6, density=1.4,
                      arrowsize=0.7)
        ax.plot(cx, cz, color="gold", lw=3.5, solid_capstyle="round")
        ax.plot(cx, cz, color="k", lw=1.2, label="shell centreline (shape solved)")
        ax.plot([], [], color="k", lw=0.6, label=f"streamlines of (U_x, U_z)\n|U| max {float(speed.max()):.3g} m/s")
        ax.set_xlim(x0, x1)
        ax.set_ylim(z0, z1)
        ax.set_aspect("equal")
        ax.set_xlabel("x (m, flow direction)")
        ax.set_ylabel("z (m)")
        again = " (solved again by --resolve-flow)" if "flowWork" in folder else ""
        ax.set_title(f"{label}\ncase {d.name}, scheme {d.scheme}, solve {tag}{again}", fontsize=10)
        ax.legend(loc="lower right", framealpha=0.85)
    for k in range(n, nrow * ncol):
        axes[k // ncol][k % ncol].set_visible(False)
    cb = fig.colorbar(cs, ax=[a for a in axes.ravel() if a.get_visible()], shrink=min(0.9, 0.45 + 0.2 * nrow),
                      ticks=np.linspace(-lim, lim, 5), format="%.3g")
    # two lines: one would run past the figure edge at the page width
    cb.set_label("pressure coefficient, one scale for every panel\nCp = (p - p_outlet) / (rho U^2 / 2)")
    fig.suptitle(f"Flow in the symmetry plane y = 0 (OpenFOAM surfaces sample of p and U), case {d.name}")
    info = {"panels": [{"label": label, "step": int(row["step"]), "U_m_s": float(row["U_m_s"]), "solve": tag}
                       for label, row, tag, q, sample in have], "cpScale": [-lim, lim]}
    return save(fig, path), None, missing, info


def resolve(d, apps, np_, work, log=print):
    """Solve the flow of every state of flow_states() that has no plane sample
    again, with the loop's FlowSolver, in work/<tag> (the case's settings; the
    yPlane function object added to a copy of the case when its controlDict
    has none). Returns the tags solved."""
    from .. import foamrun
    template = d.case
    with open(os.path.join(d.case, "system", "controlDict")) as f:
        cd = f.read()
    if not re.search(r"\byPlane\s*\{", cd):
        template = os.path.join(work, "template")
        if os.path.isdir(template):
            shutil.rmtree(template)
        os.makedirs(os.path.join(template, "constant"))
        for rel in foamrun.TEMPLATE_FILES + ("system/velocityLoop",):
            src = os.path.join(d.case, rel)
            if os.path.isdir(src):
                shutil.copytree(src, os.path.join(template, rel))
            elif os.path.isfile(src):
                shutil.copy2(src, os.path.join(template, rel))
        with open(os.path.join(template, "system", "controlDict"), "w") as f:
            f.write(add_plane_sampling(cd))
    level = str((d.velocity_loop or {}).get("meshLevel", "coarse"))
    solver = foamrun.FlowSolver(template, apps, np_, level, log)
    done = []
    for label, row in flow_states(d):
        tag, q = solved_shape(d, row)
        tag = tag or f"step{int(row['step']):03d}"
        if d.plane_sample(tag, row["U_m_s"], list(q)) is not None:
            continue
        folder = os.path.join(work, tag)
        log(f"paperFigures: solving the flow again for '{label}' (U {float(row['U_m_s']):g} m/s) in {folder}")
        r = solver.solve(folder, list(q), float(row["U_m_s"]))
        log(f"paperFigures:   drag {r.drag:.4g} N, lift {r.lift:.4g} N (record: {float(row['drag_N']):.4g}, "
            f"{float(row['lift_N']):.4g} N), {r.iterations} iterations")
        for sub in os.listdir(folder):  # keep logs, the sample and the result; drop mesh and fields
            full = os.path.join(folder, sub)
            if sub.replace(".", "").replace("e-", "").isdigit() or sub.startswith("processor"):
                shutil.rmtree(full, ignore_errors=True)
        shutil.rmtree(os.path.join(folder, "constant", "polyMesh"), ignore_errors=True)
        with open(os.path.join(folder, "source.json"), "w") as f:
            json.dump({"U": float(row["U_m_s"]), "q": [float(v) for v in q], "step": int(row["step"]),
                       "drag": r.drag, "lift": r.lift, "recordDrag": float(row["drag_N"]),
                       "recordLift": float(row["lift_N"])}, f, indent=1)
        done.append(tag)
    return done
