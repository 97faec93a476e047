# SPDX-License-Identifier: GPL-3.0-or-later
"""Shared matplotlib set-up: Agg (headless), atomic saves, and fonts that are
readable at the size the page shows the figures.

The page (report.py) shows every figure at PAGE_WIDTH_PX CSS pixels wide, and
a CSS inch is 96 px. A figure PAGE_WIDTH_IN = PAGE_WIDTH_PX / 96 inches wide
is therefore shown at its own size whatever the DPI it is saved at (DPI only
sets the sharpness), so a font of s pt in matplotlib is s pt on the page.
Every figure is made that wide and no text is below MIN_FONT_PT; save()
measures both on the figure it writes (layout(), in report.json, checked by
tests/foamCoupling/reportTest.py against the width Chromium displays)."""
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.text  # noqa: E402

PAGE_WIDTH_PX = 1168
PAGE_WIDTH_IN = PAGE_WIDTH_PX / 96.0
MIN_FONT_PT = 10.0
DPI = 144  # 1.5 device pixels per CSS pixel: sharp on high-density screens

plt.rcParams.update({"font.size": 11, "axes.titlesize": 11, "axes.labelsize": 11, "legend.fontsize": 10,
                     "xtick.labelsize": 10, "ytick.labelsize": 10, "figure.dpi": 100,
                     "figure.titlesize": 12})

_LAYOUT = {}


def min_font(fig):
    """The smallest font (pt) of any visible, non-empty text of the figure
    (titles, labels, tick labels, legends, annotations)."""
    def shown(t):
        return t.get_visible() and t.get_text().strip() and (t.axes is None or t.axes.get_visible())
    sizes = [t.get_fontsize() for t in fig.findobj(matplotlib.text.Text) if shown(t)]
    return min(sizes) if sizes else None


def save(fig, path):
    fig.canvas.draw()  # ticks and legends are made at draw time
    width_in = float(fig.get_size_inches()[0])
    min_pt = min_font(fig)
    tmp = path + ".tmp.png"
    fig.savefig(tmp, dpi=DPI)
    os.replace(tmp, path)
    plt.close(fig)
    _LAYOUT[os.path.abspath(path)] = {"widthIn": round(width_in, 4), "dpi": DPI,
                                      "minFontPt": None if min_pt is None else float(min_pt)}
    return path


def layout(path):
    """{widthIn, dpi, minFontPt} of a figure save() wrote, or None."""
    return _LAYOUT.get(os.path.abspath(path))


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
