#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Convergence of the reduced shell as polynomial terms are added (issue 10,
docs/model.md section 5): the tip-load thresholds F1, F2 and the unloaded
shape of the perfectly clamped shell for ansaetze of complete degree 3 (the
paper's three terms) to 8, even in y (the clamp, the natural shape and the tip
load are symmetric in y), plus the same with the twist terms odd in y (their
equilibria stay symmetric; they only add instability modes), each at Airy
order 8 and, from degree 5 up, at order 12 (the Gaussian curvature of a
richer w has a higher degree, so the membrane Ritz basis must follow).

Each ansatz is a run of `shellEquilibria -noPlot` on a scratch copy of
cases/aileron's shellProperties with the kinematics replaced (the case is not
touched): F2, F1 along the traced tip-load path (Moore-Spence polished), and
the unloaded states, exhaustive by homotopy up to 8 coordinates. Wall time of
each run is measured here; the homotopy's own time where it ran.

Usage: scripts/ansatzStudy.py [--out docs/model] [--build build] [--max-degree 8]
       scripts/ansatzStudy.py --choose 0.01 [--max-degree 10] [--airy 12]
       (source scripts/environment.sh first: shellEquilibria is an OpenFOAM app)
Writes OUT/ansatz.csv, OUT/ansatz.png and prints the markdown table. With
--choose it only picks the smallest complete degree after which the next two
change F2, F1 and the unloaded tip rotation by less than the tolerance, prints
the kinematics block for constant/shellProperties and why (exit 2: none did).
"""
import argparse
import csv
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import rootSwitchStudy  # noqa: E402 (the scratch case of the root-switch study)
from snapfoamloop import kinematics  # noqa: E402
from snapfoamloop.kinematics import Term  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CASE = os.path.join(ROOT, "cases", "aileron")
LX, LY = 0.33, 0.15


def terms_of_degree(d, odd):
    """Monomials x^a y^b of total degree d with a >= 2 (the clamp), b even (or odd)."""
    return [(a, d - a) for a in range(d, 1, -1) if (d - a) % 2 == (1 if odd else 0)]


PAPER = [Term("q1", 2, 0, 0.5), Term("q3", 3, 0, 1.0 / 6.0), Term("q4", 2, 2, 0.5)]


def ansatz(degree, odd=False, basis="monomial"):
    """The terms of complete degree `degree` (at least the paper's three, which
    degree 3 is), even in y (and odd with `odd`), as kinematics.Term:

      monomial: the paper's three first (same names), then every x^a y^b,
                a >= 2, a + b <= degree, coefficient 1/a! (/(b!/2) for b >= 2);
      legendre: x^2 P_n(2x/Lx - 1) P_m(2y/Ly), n + m + 2 <= degree (and
                (n, m) = (0, 2) at degree 3), coefficient 1/2: the same
                functions as the monomials, well-conditioned coordinates."""
    if basis == "legendre":
        nm = [(0, 0), (1, 0), (0, 2)]
        for d in range(2, degree + 1):
            for m in range(0, d - 1):
                if m % 2 == 1 and not odd:
                    continue
                if (d - 2 - m, m) not in nm:
                    nm.append((d - 2 - m, m))
        return [Term("p%d_%d" % (n, m), 2, 0, 0.5, n, m) for n, m in nm]
    if basis != "monomial":
        raise ValueError("basis must be monomial or legendre, not %r" % basis)
    terms = list(PAPER)
    for d in range(2, degree + 1):
        for a, b in terms_of_degree(d, False) + (terms_of_degree(d, True) if odd else []):
            if all((t.a, t.b) != (a, b) for t in terms):
                terms.append(Term("q%d_%d" % (a, b), a, b, coefficient(a, b)))
    return terms


def coefficient(a, b):
    # the paper's: 1/2 x^2, 1/6 x^3, 1/2 x^2 y^2; generally 1/a! (1/(b!/2) for b >= 2)
    return 1.0 / math.factorial(a) / (math.factorial(b) / 2 if b >= 2 else 1)


def kinematics_block(terms):
    lines = ["kinematics", "{"]
    for t in terms:
        extra = (" xLegendre %d;" % t.n if t.n else "") + (" yLegendre %d;" % t.m if t.m else "")
        lines.append("    %s { xPower %d; yPower %d; coefficient %.17g;%s }" % (t.name, t.a, t.b, t.c, extra))
    lines.append("}")
    return "\n".join(lines)


def write_case(work, terms, airy, switches=""):
    """A scratch shellEquilibria case: the aileron's shellProperties with these
    terms, Airy order and root `switches` (e.g. "clamp { ... }") added."""
    def edit(text):
        text, n = re.subn(r"^kinematics[^\n]*\n\{.*?^\}", kinematics_block(terms), text, count=1,
                          flags=re.M | re.S)
        if n != 1:
            sys.exit("no kinematics block in cases/aileron/constant/shellProperties")
        text, n = re.subn(r"airyOrder\s+\d+;", "airyOrder %d;" % airy, text, count=1)
        if n != 1:
            sys.exit("no airyOrder in cases/aileron/constant/shellProperties")
        return re.sub(r"^membrane", switches + "\nmembrane", text, count=1, flags=re.M) if switches else text
    rootSwitchStudy.scratch_shell_case(work, edit)


# A foam foundation of modulus k = 2 E_f / t_f (N/m^3) under the clamped depth
# Lc = 30 mm: k_w = k Lc, k_s = k Lc^3 / 12 (docs/model.md 3.2)
FOAM_DEPTH = 0.03


def foam_clamp(k):
    return "clamp { rootDisplacementStiffness %.6g; rootSlopeStiffness %.6g; }" % (
        k * FOAM_DEPTH, k * FOAM_DEPTH ** 3 / 12)


def clamp_map(app, degree, basis, airy, foams, out, scratch):
    """F1, F2 and the stable unloaded states of one ansatz with a foam clamp of
    each modulus (and the perfect clamp first): OUT/ansatz-<basis>-d<degree>-clamp.csv."""
    terms = ansatz(degree, basis=basis)
    rows = []
    for k in [None] + list(foams):
        work = os.path.join(scratch, "clamp%s" % ("rigid" if k is None else "%g" % k))
        write_case(work, terms, airy, "" if k is None else foam_clamp(k))
        res, seconds = run(app, work, [])
        row = {"basis": basis, "degree": degree, "coordinates": len(terms) + (0 if k is None else 2),
               "airyOrder": airy, "foam_N_m3": "" if k is None else k, "wall_s": round(seconds, 1)}
        if res.returncode != 0:
            row["error"] = (res.stdout + res.stderr).strip().splitlines()[-1][:200]
        else:
            t = json.load(open(os.path.join(work, "postProcessing", "shellEquilibria", "thresholds.json")))
            full = kinematics.terms_of_list(terms, [] if k is None else ["qc", "qs"])
            rot = lambda q: shape(full, q)[0]
            found = t.get("unloadedStableStatesFound", [t["unloaded"]])
            row.update(F2_N=t.get("F2"), F1_N=t.get("F1"), tipRotation_deg=round(rot(t["unloaded"]), 2),
                       unloadedStable=t.get("unloadedStableEquilibria"),
                       unloadedTipRotations_deg=" ".join("%.1f" % rot(q) for q in found),
                       monostableUnloaded=t.get("monostableUnloaded"))
        print("degree %d %s, foam %s: F2 %s N, F1 %s N, stable unloaded %s (%s deg), %.0f s" % (
            degree, basis, "rigid" if k is None else "%g N/m^3" % k, row.get("F2_N"), row.get("F1_N"),
            row.get("unloadedStable"), row.get("unloadedTipRotations_deg"), seconds), flush=True)
        rows.append(row)
    keys = ["basis", "degree", "coordinates", "airyOrder", "foam_N_m3", "F2_N", "F1_N", "tipRotation_deg",
            "unloadedStable", "unloadedTipRotations_deg", "monostableUnloaded", "wall_s", "error"]
    path = os.path.join(out, "ansatz-%s-d%d-clamp.csv" % (basis, degree))
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        for r in rows:
            w.writerow({k: r.get(k, "") for k in keys})
    print("wrote", path)


def run(app, work, extra):
    t0 = time.time()
    out = subprocess.run([app, "-case", work, "-noPlot"] + extra, capture_output=True, text=True)
    return out, time.time() - t0


def shape(terms, q):
    """Tip rotation theta(Lx) = w_x(Lx, 0) (deg), tip deflection w(Lx, 0) and w(Lx, Ly/2) (m), shallow;
    q a dict name -> value or a list in the terms' order."""
    v = [q[t.name] for t in terms] if isinstance(q, dict) else list(q)
    at = lambda m, x, y: float(kinematics.w_derivative(terms, v, m, 0, x, y, LX, LY))
    return math.degrees(at(1, LX, 0.0)), at(0, LX, 0.0), at(0, LX, LY / 2)


def thresholds_of(app, work, terms, airy):
    """F2, F1 (N) and the unloaded tip rotation (deg) of one ansatz, or an error string."""
    write_case(work, terms, airy)
    out, seconds = run(app, work, [])
    if out.returncode != 0:
        return None, (out.stdout + out.stderr).strip().splitlines()[-1][:200], seconds
    t = json.load(open(os.path.join(work, "postProcessing", "shellEquilibria", "thresholds.json")))
    return (t.get("F2"), t.get("F1"), shape(terms, t["unloaded"])[0]), None, seconds


def choose(results_of, tolerance, max_degree, basis="monomial"):
    """Model only what the scene needs: add the terms of the next complete degree
    until F2, F1 (relative to F2) and the unloaded tip rotation (relative to
    itself) change by less than `tolerance` over two consecutive degrees (one
    small change can be a coincidence: the sequence is not monotone). Prints
    the degrees tried and the kinematics block chosen; returns its terms or None.
    results_of(degree, terms) -> ((F2, F1, tip rotation), error, seconds): a
    run of shellEquilibria, or the row of a stored study (--merge)."""
    history = []
    for degree in range(3, max_degree + 1):
        terms = ansatz(degree, basis=basis)
        result, error, seconds = results_of(degree, terms)
        if error:
            print("degree %d (N = %d): shellEquilibria failed: %s" % (degree, len(terms), error))
            return None
        F2, F1, rot = result
        history.append((degree, terms, F2, F1, rot))
        line = "degree %d (N = %d): F2 %s N, F1 %s N, unloaded tip rotation %.2f deg (%.1f s)" % (
            degree, len(terms), "none" if F2 is None else "%.3f" % F2, "none" if F1 is None else "%.3f" % F1,
            rot, seconds)
        if len(history) >= 2:
            changes = []
            for (d0, _, a2, a1, ar), (d1, _, b2, b1, br) in list(zip(history[:-1], history[1:]))[-2:]:
                if None in (a2, b2, a1, b1):
                    changes.append(float("inf"))
                    continue
                scale = max(abs(b2), 1e-12)
                changes.append(max(abs(b2 - a2) / scale, abs(b1 - a1) / scale, abs(br - ar) / max(abs(br), 1e-12)))
            line += "; change from degree %d: %.2g" % (degree - 1, changes[-1])
            print(line)
            if len(changes) >= 2 and max(changes[-2:]) < tolerance:
                degree, terms = history[-2][0], history[-2][1]
                print("chosen: complete degree %d, N = %d (F2, F1 and the unloaded tip rotation change by less "
                      "than %g from the degree below it and to the degree above it)" % (degree, len(terms), tolerance))
                print(kinematics_block(terms))
                return terms
        else:
            print(line)
    print("no degree up to %d meets the tolerance %g over two consecutive degrees: the ansatz has not "
          "converged; do not trust the thresholds to that tolerance" % (max_degree, tolerance))
    return None


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "model"))
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--max-degree", type=int, default=8)
    ap.add_argument("--choose", type=float, metavar="TOLERANCE",
                    help="only choose the ansatz: add degrees until F2, F1 and the unloaded shape change by "
                         "less than TOLERANCE (relative) twice in a row; prints the kinematics block")
    ap.add_argument("--airy", type=int, default=12, help="Airy order for --choose")
    ap.add_argument("--basis", choices=("monomial", "legendre"), default="monomial",
                    help="the coordinates: monomials x^a y^b (docs/model.md 7) or x^2 P_n(2x/Lx-1) P_m(2y/Ly), "
                         "the same functions, well conditioned; legendre writes OUT/ansatz-legendre.{csv,png}")
    ap.add_argument("--min-degree", type=int, default=3)
    ap.add_argument("--no-odd", action="store_true", help="skip the variants with the terms odd in y")
    ap.add_argument("--odd-degrees", type=int, nargs="+", metavar="D",
                    help="only the variants with the terms odd in y (twist), at these degrees")
    ap.add_argument("--second-airy", type=int, default=0, metavar="ORDER",
                    help="the second Airy order from degree 5 on (default: 12 below degree 8, 14 from it)")
    ap.add_argument("--foam", type=float, nargs="+", metavar="K",
                    help="only map the imperfect clamp: the ansatz of --max-degree with a foam clamp of each "
                         "modulus K (N/m^3; k_w = K 0.03 m, k_s = K 0.03^3/12 m^3) and the rigid one, Airy --airy")
    ap.add_argument("--merge", nargs="+", metavar="CSV",
                    help="only merge earlier runs' CSVs into OUT/NAME.csv and its plot (no runs)")
    ap.add_argument("--name", default="ansatz", help="with --merge: the output's name")
    a = ap.parse_args()
    app = os.path.join(a.build, "apps", "shellEquilibria")
    if a.merge:
        rows = [r for path in a.merge for r in read_rows(path)]
        rows.sort(key=lambda r: (r.get("basis", ""), r["oddInY"], r["degree"], r["airyOrder"]))
        if a.choose is not None:
            # the rule on a stored study: per degree the row of this basis,
            # even in y, at the highest Airy order it has
            def stored(degree, terms):
                sel = [r for r in rows if r.get("basis") == a.basis and not r["oddInY"] and r["degree"] == degree
                       and "error" not in r]
                if not sel:
                    return None, "no row of degree %d (%s) in the merged CSVs" % (degree, a.basis), 0.0
                r = max(sel, key=lambda r: r["airyOrder"])
                return (r["F2_N"], r["F1_N"], r["tipRotation_deg"]), None, r["wall_s"]
            sys.exit(0 if choose(stored, a.choose, a.max_degree, a.basis) else 2)
        write_rows(rows, os.path.join(a.out, a.name + ".csv"), os.path.join(a.out, a.name + ".png"))
        return
    if a.foam:
        os.makedirs(a.out, exist_ok=True)
        scratch = tempfile.mkdtemp(prefix="ansatzClamp-")
        clamp_map(app, a.max_degree, a.basis, a.airy, a.foam, a.out, scratch)
        shutil.rmtree(scratch, ignore_errors=True)
        return
    if a.choose is not None:
        scratch = tempfile.mkdtemp(prefix="ansatzChoose-")
        chosen = choose(lambda degree, terms: thresholds_of(app, os.path.join(scratch, "choose%d" % degree), terms,
                                                            a.airy), a.choose, a.max_degree, a.basis)
        shutil.rmtree(scratch, ignore_errors=True)
        sys.exit(0 if chosen else 2)
    os.makedirs(a.out, exist_ok=True)
    scratch = tempfile.mkdtemp(prefix="ansatzStudy-")
    rows = []
    variants = [(d, False) for d in range(a.min_degree, a.max_degree + 1)]
    if a.odd_degrees:
        variants = [(d, True) for d in a.odd_degrees]
    elif not a.no_odd:
        variants += [(d, True) for d in (4, 5, 6) if a.min_degree <= d <= a.max_degree]
    suffix = "" if a.basis == "monomial" else "-" + a.basis
    for degree, odd in variants:
        terms = ansatz(degree, odd, a.basis)
        # The Airy order must follow the degree of the Gaussian curvature: a
        # second order where it may matter (even terms, degree >= 5).
        second = a.second_airy or (12 if degree < 8 else 14)
        for airy in ([8] if degree < 5 or odd else [8, second]):
            work = os.path.join(scratch, "d%d%s_a%d" % (degree, "odd" if odd else "", airy))
            write_case(work, terms, airy)
            out, seconds = run(app, work, [])
            row = {"degree": degree, "oddInY": int(odd), "coordinates": len(terms), "airyOrder": airy,
                   "basis": a.basis, "terms": " ".join(t.name for t in terms), "wall_s": round(seconds, 3)}
            if out.returncode != 0:
                row["error"] = (out.stdout + out.stderr).strip().splitlines()[-1][:200]
                print("degree %d%s airy %d: shellEquilibria failed: %s" % (degree, " odd" if odd else "", airy, row["error"]))
                rows.append(row)
                continue
            t = json.load(open(os.path.join(work, "postProcessing", "shellEquilibria", "thresholds.json")))
            row["F2_N"] = t.get("F2")
            row["F1_N"] = t.get("F1")
            q = t["unloaded"]
            row["tipRotation_deg"], row["tipDeflection_m"], row["edgeDeflection_m"] = shape(terms, q)
            row["unloadedStable"] = t.get("unloadedStableEquilibria", 1)
            found = t.get("unloadedStableStatesFound", [q])
            row["unloadedTipRotations_deg"] = " ".join("%.1f" % shape(terms, s)[0] for s in found)
            row["monostableUnloaded"] = t.get("monostableUnloaded")
            row["unloadedMethod"] = t.get("unloadedStatesMethod", "exhaustive (univariate elimination)")
            row["method"] = t["shallowDeadLoad"].get("method", "")
            if len(terms) <= 8:
                out2, s2 = run(app, work, ["-allEquilibria", "(0)"])
                if out2.returncode == 0:
                    h = json.load(open(os.path.join(work, "postProcessing", "shellEquilibria", "allEquilibria.json")))
                    load = h["loads"][0]
                    row["homotopyPaths"] = int(load["paths"]["total"])
                    row["homotopyFinite"] = load["finiteRoots"]
                    row["homotopyReal"] = load["realRoots"]
                    row["homotopy_s"] = round(load["seconds"], 3)
            print("degree %d%s (N = %d), Airy %d: F2 %s N, F1 %s N, unloaded tip rotation %.2f deg, "
                  "%s stable unloaded (%s), %.2f s"
                  % (degree, " + odd" if odd else "", len(terms), airy, row["F2_N"], row["F1_N"],
                     row["tipRotation_deg"], row["unloadedStable"], row["unloadedMethod"][:40], seconds))
            rows.append(row)
    write_rows(rows, os.path.join(a.out, "ansatz%s.csv" % suffix), os.path.join(a.out, "ansatz%s.png" % suffix))
    shutil.rmtree(scratch, ignore_errors=True)


KEYS = ["basis", "degree", "oddInY", "coordinates", "airyOrder", "F2_N", "F1_N", "tipRotation_deg", "tipDeflection_m",
        "edgeDeflection_m", "unloadedStable", "unloadedTipRotations_deg", "monostableUnloaded", "homotopyPaths",
        "homotopyFinite", "homotopyReal", "homotopy_s", "wall_s", "unloadedMethod", "method", "terms", "error"]


def write_rows(rows, csv_path, png_path):
    """The study's CSV, its plot and the markdown table (printed)."""
    with open(csv_path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=KEYS)
        w.writeheader()
        for r in rows:
            w.writerow({k: r.get(k, "") for k in KEYS})
    plot(rows, png_path)
    print("\n| basis | complete degree | odd in y | N | Airy order | F2 (N) | F1 (N) | unloaded tip rotation (deg) |"
          " stable unloaded states (tip rotation, deg) | homotopy paths / finite / real at F = 0 | wall s |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    f = lambda v, s="%.3f": "none" if v in (None, "") else s % v
    for r in rows:
        if "error" in r:
            print("| %s | %d | %s | %d | %d | failed: %s |" % (r.get("basis", "monomial"), r["degree"],
                  "yes" if r["oddInY"] else "no", r["coordinates"], r["airyOrder"], r["error"]))
            continue
        print("| %s | %d | %s | %d | %d | %s | %s | %.2f | %s: %s%s | %s | %.1f |" % (
            r.get("basis", "monomial"), r["degree"], "yes" if r["oddInY"] else "no", r["coordinates"], r["airyOrder"],
            f(r["F2_N"]), f(r["F1_N"]), r["tipRotation_deg"], r["unloadedStable"], r["unloadedTipRotations_deg"],
            " (exhaustive)" if str(r["unloadedMethod"]).startswith("exhaustive") else " (found by Newton)",
            "%d / %d / %d" % (r["homotopyPaths"], r["homotopyFinite"], r["homotopyReal"])
            if r.get("homotopyPaths") not in (None, "") else "-", r["wall_s"]))


def read_rows(path):
    """Rows of an ansatz CSV with their numbers typed (for --merge)."""
    ints = ("degree", "oddInY", "coordinates", "airyOrder", "unloadedStable", "homotopyPaths", "homotopyFinite",
            "homotopyReal")
    floats = ("F2_N", "F1_N", "tipRotation_deg", "tipDeflection_m", "edgeDeflection_m", "homotopy_s", "wall_s")
    rows = []
    for r in csv.DictReader(open(path)):
        r = {k: v for k, v in r.items() if v != ""}
        for k in ints:
            if k in r:
                r[k] = int(r[k])
        for k in floats:
            if k in r:
                r[k] = float(r[k])
        r.setdefault("F2_N", None)
        r.setdefault("F1_N", None)
        r.setdefault("basis", "monomial")
        rows.append(r)
    return rows


def plot(rows, path):
    """F2, F1, the unloaded tip rotation and the cost against N: one line per
    basis and y-parity at Airy order 8 and one at each row's higher order."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    ok = [r for r in rows if "error" not in r]
    fig, ax = plt.subplots(1, 3, figsize=(15, 4.8))
    styles = {"monomial": ("o", "tab:blue"), "legendre": ("s", "tab:red")}
    for basis in sorted({r.get("basis", "monomial") for r in ok}):
        marker, colour = styles.get(basis, ("^", "tab:green"))
        for odd in (False, True):
            for higher in (False, True):
                sel = [r for r in ok if r.get("basis", "monomial") == basis and bool(r["oddInY"]) == odd]
                by_degree = {}
                for r in sel:
                    keep = by_degree.get(r["degree"])
                    if keep is None or (r["airyOrder"] > keep["airyOrder"]) == higher:
                        by_degree[r["degree"]] = r
                sel = [by_degree[d] for d in sorted(by_degree)]
                if not sel or (higher and all(r["airyOrder"] == 8 for r in sel)):
                    continue
                lab = "%s%s, Airy %s" % (basis, " + odd in y" if odd else "", "12-14" if higher else "8")
                style = dict(marker=marker, color=colour, linestyle="--" if higher else "-",
                             alpha=0.6 if odd else 1.0, markerfacecolor="none" if higher else colour)
                n = [r["coordinates"] for r in sel]
                nan = float("nan")
                ax[0].plot(n, [r["F2_N"] if r["F2_N"] is not None else nan for r in sel], label="F2, " + lab, **style)
                ax[0].plot(n, [r["F1_N"] if r["F1_N"] is not None else nan for r in sel], label="F1, " + lab,
                           **dict(style, alpha=0.45))
                ax[1].plot(n, [r["tipRotation_deg"] for r in sel], label=lab, **style)
                ax[2].semilogy(n, [r["wall_s"] for r in sel], label="shellEquilibria, " + lab, **style)
    ax[0].axhline(0.0, color="k", lw=0.6)
    ax[0].set(xlabel="coordinates N", ylabel="tip load (N)",
              title="Bistability thresholds (shallow tip load)\nF1 < 0: the opened state survives unloading")
    ax[1].set(xlabel="coordinates N", ylabel="unloaded tip rotation (deg)", title="Unloaded (curled) shape")
    ax[2].set(xlabel="coordinates N", ylabel="wall time (s, 2 shared cores)", title="Cost of the tip-load study")
    for x in ax:
        x.grid(alpha=0.3)
        x.legend(fontsize=7)
    degrees = sorted({r["degree"] for r in ok})
    fig.suptitle("Polynomial ansatz of complete degree %d..%d (perfect clamp, paper parameters; "
                 "scripts/ansatzStudy.py, cases/aileron shell)" % (degrees[0], degrees[-1]) if degrees else "",
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


if __name__ == "__main__":
    main()
