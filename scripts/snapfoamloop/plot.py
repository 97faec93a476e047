# SPDX-License-Identifier: GPL-3.0-or-later
"""loop.png: drag and lift against U, the up and down paths, snaps marked,
the wind tunnel's snap velocities shown for comparison (not fitted)."""
import csv
import json
import os


def plot_loop(out_dir):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    path = os.path.join(out_dir, "loop.csv")
    if not os.path.isfile(path):
        return None
    rows = list(csv.DictReader(open(path)))
    summary = json.load(open(os.path.join(out_dir, "loop.json")))
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.8))
    for ax, key, label in ((axes[0], "drag_N", "drag (N)"), (axes[1], "lift_N", "lift (N)")):
        for direction, style, colour in (("up", "-o", "C0"), ("down", "--s", "C3")):
            pts = [(float(r["U_m_s"]), float(r[key])) for r in rows if r["direction"] == direction]
            if direction == "down" and rows and any(r["direction"] == "up" for r in rows):
                last_up = [r for r in rows if r["direction"] == "up"][-1]
                pts = [(float(last_up["U_m_s"]), float(last_up[key]))] + pts
            if pts:
                xs, ys = zip(*pts)
                ax.plot(xs, ys, style, color=colour, ms=4, label=f"velocity {direction}")
        for s in summary["snaps"]:
            r = [x for x in rows if int(x["step"]) == s["step"]][0]
            ax.annotate("snap", (float(r["U_m_s"]), float(r[key])), xytext=(0, 18), textcoords="offset points",
                        ha="center", arrowprops={"arrowstyle": "->"})
        ax.axvspan(28.5, 29.5, color="C0", alpha=0.12, label="wind tunnel snap-through ~29 m/s")
        ax.axvspan(15, 17, color="C3", alpha=0.12, label="wind tunnel snap-back 15-17 m/s")
        ax.set_xlabel("freestream velocity U (m/s)")
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
    axes[0].set_title("Drag against velocity (model; shaded: wind tunnel snaps)")
    axes[1].set_title("Lift against velocity")
    axes[0].legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    out = os.path.join(out_dir, "loop.png")
    fig.savefig(out, dpi=130)
    plt.close(fig)
    return out
