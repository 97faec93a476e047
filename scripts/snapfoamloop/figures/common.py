# SPDX-License-Identifier: GPL-3.0-or-later
"""Shared matplotlib set-up: Agg (headless), fonts readable at the width the
page shows the figures (about 1000 px for 12 in at 100 dpi), atomic saves."""
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

plt.rcParams.update({"font.size": 11, "axes.titlesize": 11, "axes.labelsize": 11, "legend.fontsize": 9,
                     "xtick.labelsize": 10, "ytick.labelsize": 10, "figure.dpi": 100})

DPI = 110


def save(fig, path):
    tmp = path + ".tmp.png"
    fig.savefig(tmp, dpi=DPI)
    os.replace(tmp, path)
    plt.close(fig)
    return path


def segments(points, stable_flags):
    """Runs of equal stability, each continuous with the next (solid/dashed)."""
    out, cur, st = [], [], None
    for p, s in zip(points, stable_flags):
        if st is not None and s != st and cur:
            out.append((st, cur))
            cur = [cur[-1]]
        cur.append(p)
        st = s
    if cur:
        out.append((st, cur))
    return out


def set_equal_3d(ax, X, Y, Z):
    """Equal scales on the three axes of a 3-D plot."""
    import numpy as np
    lo = np.array([np.min(X), np.min(Y), np.min(Z)])
    hi = np.array([np.max(X), np.max(Y), np.max(Z)])
    c, r = (lo + hi) / 2, (hi - lo).max() / 2
    ax.set_xlim(c[0] - r, c[0] + r)
    ax.set_ylim(c[1] - r, c[1] + r)
    ax.set_zlim(c[2] - r, c[2] + r)
    try:
        ax.set_box_aspect((1, 1, 1))
    except AttributeError:
        pass
