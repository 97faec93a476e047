# SPDX-License-Identifier: GPL-3.0-or-later
"""loop.png: drag and lift against U, the up and down paths, snaps marked,
non-converged (stalled) fixed points with their spread as error bars and an
open marker, the wind tunnel's snap velocities shown for comparison (not
fitted). Titles and legends name the coupling scheme that made the curve."""
import csv
import json
import os


def draw_loop_paths(ax, rows, key, scheme, label_prefix=""):
    """The loop's up and down paths of `key` (drag or lift, loop.csv rows) on
    ax, the down path joined to the last up point, and the non-converged
    steps with the spread of their last solves as error bars (loop.png and
    the report's forces.png)."""
    ups = [r for r in rows if r["direction"] == "up"]
    for direction, style, colour in (("up", "-o", "C0"), ("down", "--s", "C3")):
        sel = [r for r in rows if r["direction"] == direction]
        pts = [(float(r["U_m_s"]), float(r[f"{key}_N"])) for r in sel]
        if direction == "down" and sel and ups:
            pts = [(float(ups[-1]["U_m_s"]), float(ups[-1][f"{key}_N"]))] + pts
        if pts:
            xs, ys = zip(*pts)
            ax.plot(xs, ys, style, color=colour, ms=4, label=f"{label_prefix}velocity {direction} ({scheme})")
        bad = [r for r in sel if r.get("converged") == "0" and r.get(f"{key}_min_N")]
        if bad:
            x = [float(r["U_m_s"]) for r in bad]
            y = [float(r[f"{key}_N"]) for r in bad]
            lo = [yy - float(r[f"{key}_min_N"]) for yy, r in zip(y, bad)]
            hi = [float(r[f"{key}_max_N"]) - yy for yy, r in zip(y, bad)]
            ax.errorbar(x, y, yerr=[lo, hi], fmt="o", mfc="white", color=colour, capsize=4,
                        label=f"not converged ({direction}): spread of the last solves")


def plot_loop(out_dir):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    path = os.path.join(out_dir, "loop.csv")
    if not os.path.isfile(path):
        return None
    with open(path) as f:
        rows = list(csv.DictReader(f))
    with open(os.path.join(out_dir, "loop.json")) as f:
        summary = json.load(f)
    scheme = summary.get("scheme") or (rows[0].get("scheme") if rows else "?")
    Umax = max((float(r["U_m_s"]) for r in rows), default=0.0)
    case = os.path.basename(os.path.dirname(os.path.dirname(os.path.abspath(out_dir))))
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.8))
    for ax, key, label in ((axes[0], "drag", "drag (N)"), (axes[1], "lift", "lift (N)")):
        draw_loop_paths(ax, rows, key, scheme)
        for s in summary["snaps"]:
            r = [x for x in rows if int(x["step"]) == s["step"]][0]
            what = "snap-through" if s["direction"] == "up" else "snap-back"
            ax.annotate(f"{what} {float(r['U_m_s']):g} m/s", (float(r["U_m_s"]), float(r[f"{key}_N"])),
                        xytext=(0, 22 if s["direction"] == "up" else -28), textcoords="offset points",
                        ha="center", fontsize=8, arrowprops={"arrowstyle": "->"})
        # The wind tunnel's snaps (the aileron's; not fitted), where the loop reaches them.
        if Umax >= 28.5:
            ax.axvspan(28.5, 29.5, color="C0", alpha=0.12, label="wind tunnel snap-through ~29 m/s")
        if Umax >= 15:
            ax.axvspan(15, 17, color="C3", alpha=0.12, label="wind tunnel snap-back 15-17 m/s")
        ax.set_xlabel("freestream velocity U (m/s)")
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
    shaded = " (shaded: wind tunnel snaps)" if Umax >= 15 else ""
    axes[0].set_title(f"Drag against velocity, case {case}, scheme {scheme}{shaded}", fontsize=10)
    axes[1].set_title(f"Lift against velocity, case {case}, scheme {scheme}", fontsize=10)
    axes[0].legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    out = os.path.join(out_dir, "loop.png")
    # What the figure marks, also as PNG text (tests read it back).
    marked = {"case": case, "scheme": scheme,
              "snaps": [{"step": s["step"], "U": s["U"], "direction": s["direction"]} for s in summary["snaps"]]}
    fig.savefig(out + ".tmp.png", dpi=130, metadata={"Description": json.dumps(marked)})
    os.replace(out + ".tmp.png", out)
    plt.close(fig)
    return out
