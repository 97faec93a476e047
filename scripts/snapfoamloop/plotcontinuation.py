# SPDX-License-Identifier: GPL-3.0-or-later
"""continuation.png: the equilibrium branches of the shell under the flow,
from shellContinuation's CASE/postProcessing/continuation/branches.csv and
folds.json. Three panels against the freestream velocity U (m/s): drag (N),
lift (N) and tip rotation (deg); one line per branch, stable solid, unstable
dashed, the model's error (dragSd, liftSd) as a light band, every fold marked
and labelled with its velocity (with its error bar where folds.json gives
one), the wind tunnel's snap velocities (the aileron's, about 29 m/s through
and 15-17 m/s back; not fitted) shaded only where the plotted range reaches
them, the case in the title. Any number of coordinates (branches.csv has one
column per coordinate, between U and drag); extra columns and keys are
ignored.

Usage: python3 scripts/snapfoamloop/plotcontinuation.py CASE   (a finished case)
       (or the folder postProcessing/continuation itself)
The figure also carries what it marks as PNG text ("Description": JSON of
the case, branches and folds), for the tests."""
import csv
import json
import math
import os
import sys

# The wind tunnel's snap velocities (m/s; Corsi et al.), shown, never fitted
TUNNEL = (("wind tunnel snap-through ~29 m/s", 28.5, 29.5, "tab:purple"),
          ("wind tunnel snap-back 15-17 m/s", 15.0, 17.0, "tab:gray"))
BRANCH_COLOURS = ("C0", "C1", "C2", "C3", "C5", "C6", "C8", "C9")   # not the bands' colours
FOLD_MARKERS = {"snapThrough": "^", "snapBack": "v"}                 # others: a diamond
# Folds that are no event a user sees: marked in grey, not labelled
NO_EVENT = ("unstableFold", "unresolvedStretch")
FIXED = ("branch", "point", "lambda", "U")    # the columns before the coordinates
AFTER = "drag"                                # the first column after them


def _num(text):
    try:
        v = float(text)
    except (TypeError, ValueError):
        return float("nan")
    return v


def _flag(text):
    return str(text).strip().lower() in ("1", "true", "yes", "1.0")


def error_bar(fold):
    """The total error bar of a fold's velocity (m/s), or None: folds.json's
    errorBar_m_s is {"total": x, ...} (or a plain number)."""
    e = fold.get("errorBar_m_s")
    if isinstance(e, dict):
        e = e.get("total")
    if isinstance(e, (int, float)) and not isinstance(e, bool) and math.isfinite(e):
        return float(e)
    return None


def read_branches(path):
    """{branch: [row dict with floats]} (rows in point order) and the coordinate names."""
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        header = reader.fieldnames or []
        missing = [c for c in FIXED + (AFTER, "lift", "stable") if c not in header]
        if missing:
            raise ValueError(f"{path}: no column {', '.join(missing)}")
        names = header[header.index("U") + 1:header.index(AFTER)]
        branches = {}
        for row in reader:
            r = {k: _num(v) for k, v in row.items() if k is not None and k != "stable"}
            r["stable"] = _flag(row.get("stable"))
            r["q"] = [r[n] for n in names]
            branches.setdefault(row["branch"], []).append(r)
    for rows in branches.values():
        rows.sort(key=lambda r: r["point"])
    return branches, names


def runs(rows):
    """Consecutive points of equal stability, each run sharing its first point
    with the end of the previous one (so that the line is unbroken)."""
    out = []
    for i, r in enumerate(rows):
        if out and out[-1][0] == r["stable"]:
            out[-1][1].append(r)
        else:
            start = [rows[i - 1]] if i else []
            out.append((r["stable"], start + [r]))
    return out


def fold_point(fold, rows):
    """The branch point nearest to the fold (by q where folds.json gives it, else by lambda)."""
    q = fold.get("q")
    if isinstance(q, list) and rows and len(q) == len(rows[0]["q"]):
        def d(r):
            return sum((a - b) ** 2 for a, b in zip(r["q"], q))
    else:
        lam = fold.get("lambda", float("nan"))

        def d(r):
            return abs(r["lambda"] - lam) if isinstance(lam, (int, float)) else abs(r["U"] - fold.get("U", 0.0))
    good = [r for r in rows if all(math.isfinite(v) for v in r["q"])]
    return min(good, key=d, default=None)


def plot_continuation(out_dir):
    """Write out_dir/continuation.png; its path, or None without branches.csv."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out_dir = os.path.abspath(out_dir)
    path = os.path.join(out_dir, "branches.csv")
    if not os.path.isfile(path):
        return None
    branches, names = read_branches(path)
    folds_path = os.path.join(out_dir, "folds.json")
    summary = {}
    if os.path.isfile(folds_path):
        with open(folds_path) as f:
            summary = json.load(f)
    folds = [f for f in summary.get("folds") or [] if isinstance(f, dict) and isinstance(f.get("U"), (int, float))]
    case = os.path.basename(os.path.dirname(os.path.dirname(out_dir)))
    Us = [r["U"] for rows in branches.values() for r in rows if math.isfinite(r["U"])]
    Us += [f["U"] + (error_bar(f) or 0.0) for f in folds]
    Umax = max(Us, default=0.0)

    try:
        from .figures.common import PAGE_WIDTH_IN, min_font
    except ImportError:  # run as a script (usage above): not imported as part of the package
        sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
        from snapfoamloop.figures.common import PAGE_WIDTH_IN, min_font
    plt.rcParams.update({"font.size": 11, "xtick.labelsize": 10, "ytick.labelsize": 10, "legend.fontsize": 10})
    # the report's page width (figures/common.py): shown at its own size there, so no font below 10 pt shrinks
    fig, axes = plt.subplots(1, 3, figsize=(PAGE_WIDTH_IN, 5.2))
    panels = (("drag", "drag (N)", "dragSd"), ("lift", "lift (N)", "liftSd"),
              ("tipRotation_deg", "tip rotation (deg)", None))
    colours = {b: BRANCH_COLOURS[i % len(BRANCH_COLOURS)]
               for i, b in enumerate(sorted(branches, key=lambda b: (len(b), b)))}
    marked = {"case": case, "coordinates": names, "branches": sorted(branches), "folds": [], "tunnelBands": []}
    for ax, (key, label, sd_key) in zip(axes, panels):
        have = any(key in r and math.isfinite(r[key]) for rows in branches.values() for r in rows)
        for b, rows in sorted(branches.items(), key=lambda kv: (len(kv[0]), kv[0])):
            c = colours[b]
            if sd_key and have and any(math.isfinite(r.get(sd_key, float("nan"))) for r in rows):
                xs = [r["U"] for r in rows]
                lo = [r[key] - r.get(sd_key, 0.0) for r in rows]
                hi = [r[key] + r.get(sd_key, 0.0) for r in rows]
                ax.fill_between(xs, lo, hi, color=c, alpha=0.12, lw=0)
            labelled = set()
            for stable, seg in runs(rows) if have else []:
                text = f"branch {b} {'stable' if stable else 'unstable'}"
                ax.plot([r["U"] for r in seg], [r.get(key, float("nan")) for r in seg], "-" if stable else "--",
                        color=c, lw=2 if stable else 1.5, label=None if text in labelled else text)
                labelled.add(text)
        if not have:
            ax.text(0.5, 0.5, f"no {key} in branches.csv", transform=ax.transAxes, ha="center")
        for fold in folds:
            rows = branches.get(str(fold.get("branch")), [])
            r = fold_point(fold, rows)
            if r is None or not have or not math.isfinite(r.get(key, float("nan"))):
                continue
            err = error_bar(fold)
            kind = fold.get("kind", "fold")
            what = {"snapThrough": "snap-through", "snapBack": "snap-back"}.get(kind, kind)
            colour = "0.55" if kind in NO_EVENT else "k"
            ax.errorbar([fold["U"]], [r[key]], xerr=[[err], [err]] if err is not None else None,
                        fmt=FOLD_MARKERS.get(kind, "D"), color=colour, mfc="white", ms=9, mew=2, capsize=5, zorder=5)
            text = f"{what} {fold['U']:.2f}" + (f" ± {err:.2f}" if err is not None else "") + " m/s"
            if fold.get("verified"):
                text += " (CFD)"
            # Labelled along a dotted vertical line at its velocity, at the top
            # of the panel: labels never cover the branches or each other
            # (unless two folds lie within a label's width in U). A fold between
            # unstable stretches is no event a user sees: marked, not labelled.
            if kind in NO_EVENT:
                if key == "drag":
                    marked["folds"].append({"branch": fold.get("branch"), "kind": kind, "U": fold["U"],
                                            "errorBar": err})
                continue
            ax.axvline(fold["U"], ls=":", lw=1, color="0.3", zorder=1)
            ax.text(fold["U"], 0.98, text + " ", rotation=90, ha="right", va="top", fontsize=10,
                    transform=ax.get_xaxis_transform(), color="0.15",
                    bbox={"facecolor": "white", "edgecolor": "none", "alpha": 0.75, "pad": 1})
            if key == "drag":
                marked["folds"].append({"branch": fold.get("branch"), "kind": kind, "U": fold["U"], "errorBar": err})
        for text, lo, hi, colour in TUNNEL:
            if Umax >= lo:
                ax.axvspan(lo, hi, color=colour, alpha=0.13, label=text)
                if key == "drag":
                    marked["tunnelBands"].append([lo, hi])
        ax.set_xlabel("freestream velocity U (m/s)")
        ax.set_ylabel(label)
        ax.set_xlim(left=0.0)
        ax.grid(True, alpha=0.3)
    # One legend under the panels: branches, stability, tunnel bands, the fold markers
    from matplotlib.lines import Line2D
    handles, labels = axes[0].get_legend_handles_labels()
    for kind in sorted({f.get("kind", "fold") for f in folds}, key=lambda k: (k not in FOLD_MARKERS, k)):
        what = {"snapThrough": "snap-through", "snapBack": "snap-back",
                "unstableFold": "between unstable stretches (no snap)",
                "unresolvedStretch": "bounding a stable stretch narrower than its error bar (no snap)"}.get(kind, kind)
        handles.append(Line2D([], [], marker=FOLD_MARKERS.get(kind, "D"), ls="", mfc="white", mew=2,
                              color="0.55" if kind in NO_EVENT else "k"))
        labels.append(f"fold {what} (± error bar)" if kind in NO_EVENT else f"{what} fold (± error bar)")
    fig.legend(handles, labels, loc="lower center", ncol=min(len(labels), 3), fontsize=10, frameon=False)
    bist = summary.get("bistableInterval_m_s")
    extra = f", bistable {bist[0]:.2f}-{bist[1]:.2f} m/s" if isinstance(bist, list) and len(bist) == 2 else ""
    solves = summary.get("flowSolves")
    extra += f", {solves} flow solves" if isinstance(solves, int) else ""
    fig.suptitle(f"Equilibrium branches under the flow, case {case}\n(continuation in lambda = 1/2 rho U^2; "
                 f"stable solid, unstable dashed{extra})", fontsize=12)
    rows = (len(labels) + 2) // 3
    fig.tight_layout(rect=(0, 0.055 * rows + 0.02, 1, 1))
    fig.canvas.draw()
    marked["layout"] = {"widthIn": round(float(fig.get_size_inches()[0]), 4), "dpi": 120,
                        "minFontPt": float(min_font(fig) or 0)}
    out = os.path.join(out_dir, "continuation.png")
    fig.savefig(out + ".tmp.png", dpi=120, metadata={"Description": json.dumps(marked)})
    os.replace(out + ".tmp.png", out)
    plt.close(fig)
    return out


def main(argv):
    if len(argv) != 2:
        sys.exit("usage: plotcontinuation.py CASE   (or CASE/postProcessing/continuation)")
    target = os.path.abspath(argv[1])
    if not os.path.isfile(os.path.join(target, "branches.csv")):
        target = os.path.join(target, "postProcessing", "continuation")
    try:
        out = plot_continuation(target)
    except (OSError, ValueError) as e:
        sys.exit(f"plotcontinuation: {e}")
    if out is None:
        sys.exit(f"plotcontinuation: no {os.path.join(target, 'branches.csv')}")
    print(out)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
