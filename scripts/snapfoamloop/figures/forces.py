# SPDX-License-Identifier: GPL-3.0-or-later
"""Drag and lift against velocity (the paper's figures 4 and 5 left): the up
and down paths of the loop, each labelled with its coupling scheme, snaps
marked, non-converged fixed points with the spread of their last solves as
error bars, the wind tunnel's snap velocities (about 29 m/s up, 15-17 m/s
down; not fitted) as labelled bands, and, when
postProcessing/continuation/branches.csv exists, its branches on the same
axes (stable solid, unstable dashed)."""
from .common import PAGE_WIDTH_IN, plt, save, segments
from ..plot import draw_loop_paths

TUNNEL = ((28.5, 29.5, "C0", "wind tunnel snap-through ~29 m/s"),
          (15.0, 17.0, "C3", "wind tunnel snap-back 15-17 m/s"))


def draw(d, path):
    if not d.rows:
        return None, "no postProcessing/loop/loop.csv (run scripts/velocityLoop.py)"
    rows, scheme = d.rows, d.scheme
    Umax = max(float(r["U_m_s"]) for r in rows)
    cont = d.continuation or []
    if cont:
        Umax = max([Umax] + [float(r["U"]) for r in cont if r.get("U") not in (None, "")])
    fig, axes = plt.subplots(1, 2, figsize=(PAGE_WIDTH_IN, 6.4))
    shades = ("C2", "C4", "C5", "C8", "C9")
    for ax, key, label in ((axes[0], "drag", "drag (N)"), (axes[1], "lift", "lift (N)")):
        draw_loop_paths(ax, rows, key, scheme, label_prefix="loop, ")
        for s in d.snaps():
            r = d.row_of_step(s["step"])
            if r is None:
                continue
            what = "snap-through" if s["direction"] == "up" else "snap-back"
            U, F = float(r["U_m_s"]), float(r[f"{key}_N"])
            ax.plot([U], [F], "*", color="k", ms=14, zorder=6)
            ax.annotate(f"{what} at {U:g} m/s", (U, F), xytext=(0, 24 if s["direction"] == "up" else -30),
                        textcoords="offset points", ha="center", fontsize=10, arrowprops={"arrowstyle": "->"})
        if d.snaps():
            ax.plot([], [], "*", color="k", ms=12, label="snap (first velocity on the other branch)")
        for b in sorted({r["branch"] for r in cont}):
            br = [r for r in cont if r["branch"] == b and r.get("U") not in (None, "")]
            br.sort(key=lambda r: float(r["point"]))
            pts = [(float(r["U"]), float(r[key])) for r in br]
            first = True
            for stable, seg in segments(pts, [str(r["stable"]).strip().lower() in ("1", "true", "yes", "1.0") for r in br]):
                xs, ys = zip(*seg)
                ax.plot(xs, ys, "-" if stable else "--", color=shades[int(float(b)) % len(shades)],
                        lw=1.6 if stable else 1.1,
                        label=f"continuation branch {b} (stable solid, unstable dashed)" if first else None)
                first = False
        outside = []
        for lo, hi, colour, text in TUNNEL:
            if Umax >= lo:
                ax.axvspan(lo, hi, color=colour, alpha=0.13, label=text)
                ax.text((lo + hi) / 2, 0.98, text.split(" ", 3)[-1], transform=ax.get_xaxis_transform(),
                        ha="center", va="top", fontsize=10, rotation=90, color=colour)
            else:
                outside.append(text.replace("wind tunnel ", ""))
        if outside:
            ax.plot([], [], " ", label=f"wind tunnel snaps ({'; '.join(outside)}): beyond this loop's "
                                      f"{Umax:.3g} m/s")
        ax.set_xlabel("freestream velocity U (m/s)")
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
    axes[0].set_title(f"Drag against velocity\ncase {d.name}, scheme {scheme}")
    axes[1].set_title(f"Lift against velocity\ncase {d.name}, scheme {scheme}")
    # one legend for both panels (the same series), below them
    handles, labels = [], []
    for ax in axes:
        for h, lab in zip(*ax.get_legend_handles_labels()):
            if lab not in labels:
                handles.append(h)
                labels.append(lab)
    fig.legend(handles, labels, loc="lower center", ncol=2, fontsize=10, frameon=False)
    rows_of_legend = (len(labels) + 1) // 2
    fig.tight_layout(rect=(0, 0.045 * rows_of_legend + 0.02, 1, 1))
    return save(fig, path), None
