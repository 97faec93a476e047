# SPDX-License-Identifier: GPL-3.0-or-later
"""The tip load (the paper's figure 2): tip deflection w(Lx, 0) against the
shallow tip dead load of shellEquilibria, every branch, stable solid and
unstable dashed, the folds F1 and F2 marked; and the 3-D shapes of the
stable equilibria at F1 and at F2 (the states between which the shell jumps),
evaluated from their q with the kinematics of constant/shellProperties."""
import numpy as np

from .common import plt, save, segments, set_equal_3d


def _stable_states_at(d, F, side):
    """The stable equilibria of the sweep at the sweep load nearest F on one
    side (above: the first load >= F, below: the last <= F), one per branch."""
    loads = sorted({float(r["F_N"]) for r in d.branches})
    if side == "above":
        cand = [f for f in loads if f >= F]
        f0 = cand[0] if cand else loads[-1]
    else:
        cand = [f for f in loads if f <= F]
        f0 = cand[-1] if cand else loads[0]
    return f0, [r for r in d.branches if float(r["F_N"]) == f0 and r["stable"] == "1"]


def draw(d, path):
    if not d.branches or not d.thresholds:
        return None, "no postProcessing/shellEquilibria/branches.csv or thresholds.json (run shellEquilibria)"
    sh = d.shell
    fig = plt.figure(figsize=(14, 5.2))
    ax = fig.add_subplot(1, 3, 1)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for b in sorted({int(r["branch"]) for r in d.branches}):
        rows = [r for r in d.branches if int(r["branch"]) == b]
        pts = [(float(r["F_N"]), 1e3 * float(r["tipDeflection_m"])) for r in rows]
        first = True
        for stable, seg in segments(pts, [r["stable"] == "1" for r in rows]):
            xs, ys = zip(*seg)
            ax.plot(xs, ys, "-" if stable else "--", color=colours[b % len(colours)], lw=2 if stable else 1.2,
                    label=(f"branch {b}" if first else None))
            first = False
    ax.plot([], [], "k-", lw=2, label="stable")
    ax.plot([], [], "k--", lw=1.2, label="unstable")
    shallow = d.thresholds.get("shallowDeadLoad", {})
    folds = []
    for key, name, marker in (("snapBackFold", "F1", "^"), ("snapThroughFold", "F2", "v")):
        fold = shallow.get(key)
        if fold and fold.get("q"):
            F = float(fold["load"])
            w = sh.tip_deflection(sh.q_of(fold["q"]))
            folds.append((name, F, fold))
            ax.axvline(F, color="0.5", ls=":", lw=1)
            ax.plot([F], [1e3 * w], marker, color="k", ms=9, zorder=5)
            ax.annotate(f"{name} = {F:.3g} N", (F, 1e3 * w), textcoords="offset points", xytext=(6, 6),
                        fontsize=10)
    ax.set_xlabel("tip dead load F (N)")
    ax.set_ylabel("tip deflection w(Lx, 0) (mm)")
    ax.set_title(f"Tip load, case {d.name}: stable solid, unstable dashed")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best")
    # 3-D shapes at F1 and F2
    for k, (name, F, fold) in enumerate(folds[:2]):
        ax3 = fig.add_subplot(1, 3, 2 + k, projection="3d")
        f0, states = _stable_states_at(d, F, "above" if name == "F1" else "below")
        allx, ally, allz = [], [], []
        for j, r in enumerate(states):
            q = sh.q_of(r)
            X, Y, Z = sh.grid(q)
            c = colours[int(r["branch"]) % len(colours)]
            ax3.plot_surface(X, Y, Z, color=c, alpha=0.55, linewidth=0.2, edgecolor="k")
            ax3.plot([], [], color=c, lw=6, alpha=0.6,
                     label=f"branch {r['branch']}, tip rotation {sh.tip_rotation_deg(q):.0f} deg")
            allx.append(X)
            ally.append(Y)
            allz.append(Z)
        if allx:
            set_equal_3d(ax3, np.concatenate([a.ravel() for a in allx]), np.concatenate([a.ravel() for a in ally]),
                         np.concatenate([a.ravel() for a in allz]))
        ax3.set_xlabel("x (m)")
        ax3.set_ylabel("y (m)")
        ax3.set_zlabel("z (m)")
        ax3.view_init(elev=20, azim=-60)
        ax3.set_title(f"Stable shapes at {name} = {F:.3g} N\n(sweep load {f0:.3g} N, {sh.model} surface)",
                      fontsize=10)
        ax3.legend(loc="upper left", fontsize=8)
    fig.suptitle(f"Shell alone under a tip dead load (shellEquilibria), case {d.name}")
    fig.tight_layout(rect=(0, 0, 1, 0.95))
    return save(fig, path), None
