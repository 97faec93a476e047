# SPDX-License-Identifier: GPL-3.0-or-later
"""The shell along the loop (the paper's figure 3 right superposes
wind-tunnel snapshots in the same way): side views (x, z) of the centreline
y = 0 (thick) and of the outline (free edge and tip, thin) at every step,
coloured by velocity, one panel per stretch of the loop between snaps (up
before / after each snap-through, down before / after each snap-back); the
state before a snap is drawn dashed black, the one after it solid red.
And a 3-D view of the unloaded, the most loaded (highest velocity) and,
where there is one, the last state before the snap-through and the snapped
shell."""
import matplotlib
import numpy as np

from .common import PAGE_WIDTH_IN, plt, save, set_equal_3d


def stretches(rows):
    """Consecutive steps with the same direction and branch."""
    out = []
    for r in rows:
        key = (r["direction"], r["branch"])
        if out and out[-1][0] == key:
            out[-1][1].append(r)
        else:
            out.append((key, [r]))
    return out


def draw_side(d, path):
    if not d.rows:
        return None, "no postProcessing/loop/loop.csv (run scripts/velocityLoop.py)"
    sh, rows = d.shell, d.rows
    parts = stretches(rows)
    Umax = max(float(r["U_m_s"]) for r in rows) or 1.0
    norm = matplotlib.colors.Normalize(0.0, Umax)
    cmap = plt.get_cmap("viridis")
    snaps = {int(s["step"]): s for s in d.snaps()}
    n = len(parts)
    ncol = min(n, 2)
    nrow = (n + ncol - 1) // ncol
    fig, axes = plt.subplots(nrow, ncol, figsize=(PAGE_WIDTH_IN, 4.4 * nrow), squeeze=False)
    q0 = d.unloaded_q()
    xs_all, zs_all = [], []
    for k, ((direction, branch), sel) in enumerate(parts):
        ax = axes[k // ncol][k % ncol]
        if q0 is not None:
            x, z = sh.centreline(q0)
            ax.plot(x, z, color="0.6", lw=1, ls=":", label="unloaded")
        for r in sel:
            q = d.q(r)
            c = cmap(norm(float(r["U_m_s"])))
            x, z = sh.centreline(q)
            ox, oz = sh.outline(q)
            xs_all += [x, ox]
            zs_all += [z, oz]
            ax.plot(ox, oz, color=c, lw=0.7, alpha=0.8)
            ax.plot(x, z, color=c, lw=2)
        first = sel[0]
        if int(first["step"]) in snaps:
            prev = d.row_of_step(int(first["step"]) - 1)
            what = "snap-through" if direction == "up" else "snap-back"
            if prev is not None:
                x, z = sh.centreline(d.q(prev))
                ax.plot(x, z, "k--", lw=2.2, label=f"before {what} ({float(prev['U_m_s']):g} m/s)")
            x, z = sh.centreline(d.q(first))
            ax.plot(x, z, color="C3", lw=2.8, label=f"after {what} ({float(first['U_m_s']):g} m/s)")
        Us = [float(r["U_m_s"]) for r in sel]
        before_after = ""
        later = [s for s in d.snaps() if int(s["step"]) > int(sel[-1]["step"])]
        if int(first["step"]) in snaps:
            before_after = f", after the {'snap-through' if direction == 'up' else 'snap-back'}"
        elif later and later[0]["direction"] == direction:
            before_after = f", before the {'snap-through' if direction == 'up' else 'snap-back'}"
        ax.set_title(f"velocity {direction}, branch {branch}{before_after}\n{min(Us):g}-{max(Us):g} m/s "
                     f"({len(sel)} steps)")
        ax.set_xlabel("x (m, flow direction)")
        ax.set_ylabel("z (m)")
        ax.set_aspect("equal", adjustable="datalim")
        ax.grid(True, alpha=0.3)
        ax.plot([], [], color="k", lw=2, label="centreline y = 0")
        ax.plot([], [], color="k", lw=0.7, label="outline (free edge, tip)" if sh.symmetric_in_y()
                else "outline (both free edges, tip: twisted)")
        ax.legend(loc="best")
    for k in range(n, nrow * ncol):
        axes[k // ncol][k % ncol].set_visible(False)
    fig.suptitle(f"Shell side view at every loop step, case {d.name}, scheme {d.scheme}, "
                 f"{sh.model} surface\n(colour: velocity)")
    fig.tight_layout(rect=(0, 0, 0.92, 0.95))
    cax = fig.add_axes((0.93, 0.12, 0.015, 0.75))
    cb = fig.colorbar(matplotlib.cm.ScalarMappable(norm=norm, cmap=cmap), cax=cax)
    cb.set_label("freestream velocity U (m/s)")
    return save(fig, path), None


def key_states(d):
    """[(label, q)]: unloaded, most loaded (highest velocity, first reached),
    snapped (the first state after the first snap-through), where they exist."""
    out = []
    q0 = d.unloaded_q()
    if q0 is not None:
        out.append(("unloaded", q0))
    if d.rows:
        top = max(d.rows, key=lambda r: (float(r["U_m_s"]), -int(r["step"])))
        out.append((f"most loaded: U = {float(top['U_m_s']):g} m/s ({top['direction']}, branch {top['branch']})",
                    d.q(top)))
        through = [s for s in d.snaps() if s["direction"] == "up"]
        if through:
            # the most deformed curled state: under a snapping loop the highest velocity is on the opened
            # branch and looks like the snapped one
            prev = d.row_of_step(int(through[0]["step"]) - 1)
            if prev is not None and prev is not top:
                out.append((f"before the snap-through: U = {float(prev['U_m_s']):g} m/s", d.q(prev)))
            r = d.row_of_step(through[0]["step"])
            out.append((f"snapped: U = {float(r['U_m_s']):g} m/s, after the snap-through", d.q(r)))
    return out


def draw_3d(d, path):
    states = key_states(d)
    if not states:
        return None, "no loop record and no unloaded state"
    sh = d.shell
    ncol = 2 if len(states) in (2, 4) else min(len(states), 3)
    nrow = (len(states) + ncol - 1) // ncol
    fig = plt.figure(figsize=(PAGE_WIDTH_IN, (4.8 if ncol == 3 else 5.6) * nrow))
    grids = [sh.grid(q) for _, q in states]
    allX = np.concatenate([g[0].ravel() for g in grids])
    allY = np.concatenate([g[1].ravel() for g in grids])
    allZ = np.concatenate([g[2].ravel() for g in grids])
    colours = ["C0", "C1", "C2", "C3"]
    for k, ((label, q), (X, Y, Z)) in enumerate(zip(states, grids)):
        ax = fig.add_subplot(nrow, ncol, k + 1, projection="3d")
        c = "C3" if label.startswith("snapped") else colours[k % 3]
        ax.plot_surface(X, Y, Z, color=c, alpha=0.7, linewidth=0.2, edgecolor="k")
        ax.plot([], [], color=c, lw=6, label=f"tip rotation {sh.tip_rotation_deg(q):.0f} deg")
        set_equal_3d(ax, allX, allY, allZ)
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        ax.set_zlabel("z (m)")
        ax.view_init(elev=20, azim=-60)
        ax.set_title(label, fontsize=10)
        ax.legend(loc="upper left")
    fig.suptitle(f"Shell in 3-D, case {d.name}, scheme {d.scheme}, {sh.model} surface (flow along +x)")
    fig.tight_layout()
    return save(fig, path), None, None, {"states": [label for label, _ in states]}
