# SPDX-License-Identifier: GPL-3.0-or-later
"""The tip load (the paper's figure 2): tip deflection w(Lx, 0) against the
shallow tip dead load of shellEquilibria, stable solid and unstable dashed,
the folds F1 and F2 marked; and the 3-D shapes at F1 and at F2: the fold
state itself (thresholds.json, where a stable branch ends) and the other
stable state(s) at that load (where the shell lands), evaluated from their q
with the kinematics of constant/shellProperties.

branches.csv comes in two forms. The exhaustive study (up to 8 coordinates,
the perfect clamp) lists every equilibrium at each sweep load, one branch id
per equilibrium branch. The traced study (a richer ansatz, the imperfect
clamp: shellEquilibria's continuationStudy) holds ONE path, in path order,
with a new branch id after each fold: it is drawn as one path, and its rows
share no load, so the states at a fold are found by bracketing the fold's
load on each other stable stretch, not by equal sweep loads."""
import numpy as np

from .common import plt, save, segments, set_equal_3d, PAGE_WIDTH_IN


def traced(d):
    """True for the traced-path study (thresholds.json shallowDeadLoad.method)."""
    method = ((d.thresholds or {}).get("shallowDeadLoad") or {}).get("method") or ""
    return method.startswith("pseudo-arclength continuation")


def _stretches(d):
    """{branch id: rows in file order} of branches.csv."""
    out = {}
    for r in d.branches:
        out.setdefault(r["branch"], []).append(r)
    return out


def fold_states(d, F, q_fold):
    """The stable states at a fold's load F other than the fold's own branch:
    (own branch id, [rows]). The own branch is the one of the stable row
    nearest the fold state (its stable end); on every other branch, two
    consecutive stable rows whose loads bracket F give its state there (the
    row of the two nearer F; an exact equilibrium at a load within one step
    of F, not an interpolation). A branch that does not reach F gives none:
    no state is claimed at a load the study did not reach."""
    names = d.names
    stable = [r for r in d.branches if r["stable"] == "1"]
    if not stable:
        return None, []
    qrow = lambda r: np.array([float(r[n]) for n in names])  # noqa: E731
    own = min(stable, key=lambda r: float(np.linalg.norm(qrow(r) - q_fold)))["branch"]
    found = []
    for b, rows in _stretches(d).items():
        if b == own:
            continue
        best = None
        for a, c in zip(rows, rows[1:]):
            if a["stable"] != "1" or c["stable"] != "1":
                continue
            fa, fc = float(a["F_N"]), float(c["F_N"])
            if min(fa, fc) <= F <= max(fa, fc):
                r = a if abs(fa - F) <= abs(fc - F) else c
                if best is None or abs(float(r["F_N"]) - F) < abs(float(best["F_N"]) - F):
                    best = r
        if best is not None:
            found.append(best)
    return own, found


def _draw_path(ax, d):
    """Tip deflection against load: the traced path as one path, or every branch of the sweep."""
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    if traced(d):
        rows = d.branches
        pts = [(float(r["F_N"]), 1e3 * float(r["tipDeflection_m"])) for r in rows]
        first = True
        for stable, seg in segments(pts, [r["stable"] == "1" for r in rows]):
            xs, ys = zip(*seg)
            ax.plot(xs, ys, "-" if stable else "--", color="C0", lw=2 if stable else 1.2,
                    label="traced path (continuation from the unloaded state)" if first else None)
            first = False
        return
    for b, rows in sorted(_stretches(d).items(), key=lambda kv: int(kv[0])):
        pts = [(float(r["F_N"]), 1e3 * float(r["tipDeflection_m"])) for r in rows]
        first = True
        for stable, seg in segments(pts, [r["stable"] == "1" for r in rows]):
            xs, ys = zip(*seg)
            ax.plot(xs, ys, "-" if stable else "--", color=colours[int(b) % len(colours)], lw=2 if stable else 1.2,
                    label=(f"branch {b}" if first else None))
            first = False


def _fold_missing(d, name):
    th = d.thresholds or {}
    if name == "F1" and th.get("snapBackBeyondTrace"):
        return "F1: no snap-back fold: the branch landed on at F2 survives to the end of the traced load range"
    return "F1: no snap-back fold in thresholds.json" if name == "F1" else "F2: no snap-through fold in thresholds.json"


def draw(d, path):
    """(path, reason, notes, info): notes name what a panel could not show,
    info counts the states drawn per panel (report.json)."""
    if not d.branches or not d.thresholds:
        return None, "no postProcessing/shellEquilibria/branches.csv or thresholds.json (run shellEquilibria)"
    sh = d.shell
    shallow = d.thresholds.get("shallowDeadLoad", {})
    folds, notes = [], []
    for key, name in (("snapBackFold", "F1"), ("snapThroughFold", "F2")):
        fold = shallow.get(key)
        if fold and fold.get("q") and fold.get("load") is not None:
            folds.append((name, float(fold["load"]), sh.q_of(fold["q"])))
        else:
            notes.append(_fold_missing(d, name))
    fig = plt.figure(figsize=(PAGE_WIDTH_IN, 10.5))
    gs = fig.add_gridspec(2, 2, height_ratios=(1, 1.05))
    ax = fig.add_subplot(gs[0, :])
    _draw_path(ax, d)
    ax.plot([], [], "k-", lw=2, label="stable")
    ax.plot([], [], "k--", lw=1.2, label="unstable")
    for name, F, q in folds:
        w = sh.tip_deflection(q)
        marker = "^" if name == "F1" else "v"
        ax.axvline(F, color="0.5", ls=":", lw=1)
        ax.plot([F], [1e3 * w], marker, color="k", ms=9, zorder=5)
        # the label along the fold's dotted line, at the foot of the axes (clear of the path near the fold
        # point): on the left of F1 and the right of F2, where the path does not continue
        ax.annotate(f"{name} = {F:.3g} N", (F, 0.03), xycoords=("data", "axes fraction"), textcoords="offset points",
                    xytext=(-4, 0) if name == "F1" else (4, 0), ha="right" if name == "F1" else "left",
                    va="bottom", rotation=90, bbox={"boxstyle": "round,pad=0.2", "fc": "white", "ec": "0.7",
                                                    "alpha": 0.9})
    ax.set_xlabel("tip dead load F (N)")
    ax.set_ylabel("tip deflection w(Lx, 0) (mm)")
    kind = "traced path" if traced(d) else "every equilibrium of the sweep"
    ax.set_title(f"Tip load ({kind}), case {d.name}, shell alone (no flow): stable solid, unstable dashed")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best")
    info = {"traced": traced(d), "panels": []}
    for k, name in enumerate(("F1", "F2")):
        slot = gs[1, k]
        fold = [f for f in folds if f[0] == name]
        if not fold:
            # no empty axes: the panel says why there is no shape
            axn = fig.add_subplot(slot)
            axn.axis("off")
            axn.text(0.5, 0.5, "Not drawn.\n" + _fold_missing(d, name).replace(": ", ":\n", 1), ha="center",
                     va="center", transform=axn.transAxes, wrap=True)
            info["panels"].append({"fold": name, "states": 0})
            continue
        _, F, qf = fold[0]
        own, others = fold_states(d, F, qf)
        ax3 = fig.add_subplot(slot, projection="3d")
        states = [(f"fold state (branch {own} ends), tip rotation {sh.tip_rotation_deg(qf):.0f} deg", qf, "C3")]
        for j, r in enumerate(others):
            q = sh.q_of(r)
            states.append((f"stable, branch {r['branch']} at {float(r['F_N']):.4g} N, tip rotation "
                           f"{sh.tip_rotation_deg(q):.0f} deg", q, ("C0", "C2", "C4", "C1")[j % 4]))
        grids = []
        for label, q, c in states:
            X, Y, Z = sh.grid(q)
            ax3.plot_surface(X, Y, Z, color=c, alpha=0.55, linewidth=0.2, edgecolor="k")
            ax3.plot([], [], color=c, lw=6, alpha=0.6, label=label)
            grids.append((X, Y, Z))
        set_equal_3d(ax3, *(np.concatenate([g[i].ravel() for g in grids]) for i in range(3)))
        ax3.set_xlabel("x (m)")
        ax3.set_ylabel("y (m)")
        ax3.set_zlabel("z (m)")
        ax3.view_init(elev=20, azim=-60)
        what = "snap-back" if name == "F1" else "snap-through"
        title = f"{name} = {F:.3g} N ({what}):\nthe fold state and the other stable state(s) at that load"
        if not others:
            note = (f"{name}: only the fold state; no other stable state at {F:.3g} N in branches.csv "
                    f"(no other stable stretch reaches that load)")
            notes.append(note)
            title = f"{name} = {F:.3g} N ({what}): the fold state only\n(no other stable state at that load in " \
                    f"branches.csv)"
        ax3.set_title(title)
        ax3.legend(loc="upper left", bbox_to_anchor=(0.0, 1.0))
        info["panels"].append({"fold": name, "states": len(states), "load_N": F,
                               "otherBranches": [r["branch"] for r in others]})
    fig.suptitle(f"Shell alone under a tip dead load (shellEquilibria), case {d.name}, {sh.model} surface")
    fig.tight_layout(rect=(0, 0, 1, 0.96))
    return save(fig, path), None, notes, info
