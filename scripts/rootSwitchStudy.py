#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""The root switches of constant/shellProperties over their plausible ranges
(docs/model.md): F1, F2 and the unloaded shape against the stiffness of a
compliant support (support { rotationalStiffness }) and of an imperfect clamp
(clamp { rootDisplacementStiffness; rootSlopeStiffness }), each by a run of
shellEquilibria -noPlot on a scratch copy of cases/aileron's shellProperties
(the case itself is not touched). Also the support stiffness that the paper's
3 degrees of support rotation near the snap implies, from the moment of the
loop's stored drag and lift about the clamp axis (an estimate, named as such).

Usage: scripts/rootSwitchStudy.py [--out docs/model] [--build build]
       (source scripts/environment.sh first: shellEquilibria is an OpenFOAM app)
Writes OUT/support.csv, OUT/clamp.csv, OUT/support.png, OUT/clamp.png and
prints the markdown tables of docs/model.md.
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

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CASE = os.path.join(ROOT, "cases", "aileron")
LX, LY = 0.33, 0.15


def scratch_shell_case(work, edit):
    """A fresh case WORK for shellEquilibria: cases/aileron's controlDict and its
    shellProperties passed through edit(text) -> text (the case is not touched)."""
    if os.path.exists(work):
        shutil.rmtree(work)
    os.makedirs(os.path.join(work, "constant"))
    os.makedirs(os.path.join(work, "system"))
    shutil.copy(os.path.join(CASE, "system", "controlDict"), os.path.join(work, "system"))
    text = open(os.path.join(CASE, "constant", "shellProperties")).read()
    open(os.path.join(work, "constant", "shellProperties"), "w").write(edit(text))


def run_case(work, switches, extra=None, result="thresholds.json"):
    """thresholds.json (or `result`) of shellEquilibria on a copy of the aileron's shellProperties plus `switches`."""
    scratch_shell_case(work, lambda text: re.sub(r"^membrane", switches + "\nmembrane", text, count=1, flags=re.M))
    out = subprocess.run([APP, "-case", work, "-noPlot"] + (extra or []), capture_output=True, text=True)
    if out.returncode != 0:
        sys.exit("shellEquilibria failed for %r:\n%s%s" % (switches, out.stdout[-3000:], out.stderr[-3000:]))
    with open(os.path.join(work, "postProcessing", "shellEquilibria", result)) as f:
        return json.load(f)


def fold_load(t, key):
    v = t.get(key)
    return v if v is None else float(v)


def tip_rotation(q):
    """theta(Lx) = w_x(Lx, 0): q1 Lx + q3 Lx^2/2 + phi (qc, qs, q4 vanish on y = 0)."""
    return q["q1"] * LX + q["q3"] * LX ** 2 / 2 + q.get("phi", 0.0)


def lr_folds(t, key):
    return [f["load"] for f in t[key]["folds"]]


def fmt(v, spec="%.3f"):
    return "none" if v is None else spec % v


# ---------------------------------------------------------------------------
# the large-rotation centreline of the paper's terms (for the moment arms)

def centreline(q1, q3, n=400):
    xs, zs, x, z = [0.0], [0.0], 0.0, 0.0
    h = LX / n
    for i in range(n):
        s = (i + 0.5) * h
        th = q1 * s + q3 * s * s / 2
        x += h * math.cos(th)
        z += h * math.sin(th)
        xs.append(x)
        zs.append(z)
    return xs, zs


def moment_estimates(loop_csv):
    """Per loop step: F_phi = sum(-z f_x + x f_z) with drag (f_x) and lift (f_z)
    placed at the centre of the shell's (x, z) extent (estimate), and the
    range over all placements inside that extent."""
    rows = []
    if not os.path.exists(loop_csv):
        return rows
    for r in csv.DictReader(open(loop_csv)):
        if r["direction"] != "up" or not r["drag_N"]:
            continue
        xs, zs = centreline(float(r["q1"]), float(r["q3"]))
        # the transverse lift w_yy y^2/2 moves points off the centreline by at most |q4| Lx^2 Ly^2/8
        lift = abs(float(r["q4"])) * LX ** 2 * LY ** 2 / 8
        x0, x1 = min(xs) - lift, max(xs) + lift
        z0, z1 = min(zs) - lift, max(zs) + lift
        D, L = float(r["drag_N"]), float(r["lift_N"])
        corners = [-z * D + x * L for x in (x0, x1) for z in (z0, z1)]
        centre = -0.5 * (z0 + z1) * D + 0.5 * (x0 + x1) * L
        rows.append(dict(U=float(r["U_m_s"]), drag=D, lift=L, x=(x0, x1), z=(z0, z1),
                         Fphi=centre, lo=min(corners), hi=max(corners)))
    return rows


def main():
    global APP
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "model"))
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    args = ap.parse_args()
    APP = os.path.join(args.build, "apps", "shellEquilibria")
    os.makedirs(args.out, exist_ok=True)
    tmp = tempfile.mkdtemp(prefix="rootSwitchStudy.")
    work = os.path.join(tmp, "case")

    perfect = run_case(work, "")
    ref = dict(F1=perfect["F1"], F2=perfect["F2"], theta=math.degrees(tip_rotation(perfect["unloaded"])),
               lrFollower=lr_folds(perfect, "largeRotationFollowerLoad"))

    # ---------------- compliant support
    support = []
    for k in [1, 3, 10, 30, 100, 300, 1000]:
        t = run_case(work, "support { rotationalStiffness %g; }" % k)
        fold = t["shallowDeadLoad"]["snapThroughFold"]
        lr = t["largeRotationDeadLoad"]
        support.append(dict(k=k, F1=t["F1"], F2=t["F2"],
                            phiAtF2=math.degrees(fold["q"]["phi"]) if fold else None,
                            theta=math.degrees(tip_rotation(t["unloaded"])),
                            lrDeadFolds=lr_folds(t, "largeRotationDeadLoad"),
                            lrDeadMax=lr["maxLoadTraced"],
                            lrFollower=lr_folds(t, "largeRotationFollowerLoad")))
    with open(os.path.join(args.out, "support.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["k_phi_N_m_per_rad", "F1_N", "F2_N", "phi_at_F2_deg", "unloaded_tip_rotation_deg",
                    "largeRotationDeadLoad_folds_N", "largeRotationFollowerLoad_folds_N"])
        for r in support:
            w.writerow([r["k"], r["F1"], r["F2"], r["phiAtF2"], r["theta"],
                        " ".join("%.4f" % x for x in r["lrDeadFolds"]),
                        " ".join("%.4f" % x for x in r["lrFollower"])])

    print("### Compliant support: tip load\n")
    print("| k_phi (N m/rad) | F1 (N) | F2 (N) | phi at F2 (deg) | unloaded tip rotation (deg) "
          "| large-rotation dead load: folds | follower load: folds (N) |")
    print("|---|---|---|---|---|---|---|")
    for r in support:
        print("| %g | %.3f | %.3f | %.1f | %.1f | %s | %s |" % (
            r["k"], r["F1"], r["F2"], r["phiAtF2"], r["theta"],
            ", ".join("%.2f" % x for x in r["lrDeadFolds"]) or "none to %.0f N" % r["lrDeadMax"],
            ", ".join("%.3f" % x for x in r["lrFollower"])))
    print("| rigid (no switch) | %.3f | %.3f | 0 | %.1f | none | %s |\n" % (
        ref["F1"], ref["F2"], ref["theta"], ", ".join("%.3f" % x for x in ref["lrFollower"])))

    moments = moment_estimates(os.path.join(CASE, "postProcessing", "loop", "loop.csv"))
    if moments:
        print("### Support: moment of the flow about the clamp axis (estimate from loop.csv)\n")
        print("| U (m/s) | drag (N) | lift (N) | x extent (m) | z extent (m) | F_phi estimate (N m) "
              "| range (N m) | k_phi for 3 deg (N m/rad) |")
        print("|---|---|---|---|---|---|---|---|")
        for m in moments:
            print("| %g | %.2f | %.2f | %.3f..%.3f | %.3f..%.3f | %.2f | %.2f..%.2f | %.0f (%.0f..%.0f) |" % (
                m["U"], m["drag"], m["lift"], m["x"][0], m["x"][1], m["z"][0], m["z"][1], m["Fphi"],
                m["lo"], m["hi"], abs(m["Fphi"]) / math.radians(3),
                min(abs(m["lo"]), abs(m["hi"])) / math.radians(3) if m["lo"] * m["hi"] > 0 else 0.0,
                max(abs(m["lo"]), abs(m["hi"])) / math.radians(3)))
        print()

    # Frozen-direction estimate with the support: the stored forces of a loop
    # step per unit 1/2 rho U^2, plus the estimated F_phi (centre and both
    # ends of its range): the curled branch's end velocity against k_phi.
    frozen = []
    rho = 1.225
    loop_csv = os.path.join(CASE, "postProcessing", "loop", "loop.csv")
    if os.path.exists(loop_csv):
        rows = {float(r["U_m_s"]): r for r in csv.DictReader(open(loop_csv)) if r["direction"] == "up"}
        for U in (25.0, 30.0):
            if U not in rows:
                continue
            r = rows[U]
            lam = 0.5 * rho * U * U
            c = [float(r["F_q1"]) / lam, float(r["F_q3"]) / lam, float(r["F_q4"]) / lam]
            m = [x for x in moments if x["U"] == U][0]
            t = run_case(work, "", ["-loadDirection", "(%s)" % " ".join("%.17g" % x for x in c),
                                    "-lambdaMax", "4000"], "frozenLoad.json")
            # the curled branch's end: the load maximum of largest tip rotation
            def curled_end(folds):
                ends = [f for f in folds if f["loadMaximum"]]
                return max(ends, key=lambda f: f["q"][0] * LX + f["q"][1] * LX ** 2 / 2) if ends else None
            b = curled_end(t["folds"])
            base = [b["lambda"]] if b else []
            for k in (10, 100, 1000):
                for label, Fphi in (("centre", m["Fphi"]), ("low", m["lo"]), ("high", m["hi"])):
                    t = run_case(work, "support { rotationalStiffness %g; }" % k,
                                 ["-loadDirection", "(%s %.17g)" % (" ".join("%.17g" % x for x in c), Fphi / lam),
                                  "-lambdaMax", "4000"], "frozenLoad.json")
                    e = curled_end(t["folds"])
                    frozen.append(dict(U=U, k=k, label=label, Fphi=Fphi,
                                       Ufold=math.sqrt(2 * e["lambda"] / rho) if e else None,
                                       phi=math.degrees(e["q"][3]) if e else None,
                                       Ubase=math.sqrt(2 * base[0] / rho) if base else None))
    if frozen:
        print("### Support: frozen-direction estimate of the curled branch's end\n")
        print("| forces of the step at U (m/s) | k_phi (N m/rad) | F_phi placement | F_phi (N m) at U "
              "| branch end (m/s) | rigid support (m/s) | phi there (deg) |")
        print("|---|---|---|---|---|---|---|")
        for f in frozen:
            print("| %g | %g | %s | %.2f | %s | %s | %s |" % (f["U"], f["k"], f["label"], f["Fphi"], fmt(f["Ufold"], "%.2f"),
                                                        fmt(f["Ubase"], "%.2f"), fmt(f["phi"], "%.1f")))
        print()

    # ---------------- imperfect clamp
    clamp = []
    def clamp_row(label, value, switches):
        t = run_case(work, switches)
        q = t["unloaded"]
        opened = [s for s in t.get("unloadedStableStatesFound", []) if abs(tip_rotation(s) - tip_rotation(q)) > 1e-6]
        clamp.append(dict(sweep=label, value=value, F1=fold_load(t, "F1"), F2=fold_load(t, "F2"),
                          theta=math.degrees(tip_rotation(q)), qc=q.get("qc"), qs=q.get("qs"),
                          rootSlopeEdge=math.degrees(q.get("qs", 0.0) * (LY / 2) ** 2 / 2),
                          states=t.get("unloadedStableEquilibria"),
                          openedTheta=math.degrees(tip_rotation(opened[0])) if opened else None,
                          openedQc=opened[0].get("qc") if opened else None,
                          openedSlope=math.degrees(opened[0].get("qs", 0.0) * (LY / 2) ** 2 / 2) if opened else None,
                          follower=lr_folds(t, "largeRotationFollowerLoad")))
    for ks in [1e1, 3e1, 1e2, 3e2, 1e3, 3e3, 1e4, 1e5, 1e6]:
        clamp_row("rootSlopeStiffness (N/rad), root displacement rigid", ks,
                  "clamp { rootSlopeStiffness %g; }" % ks)
    for kw in [1e4, 1e5, 1e6, 1e7, 1e8, 1e9]:
        clamp_row("rootDisplacementStiffness (Pa), root slope rigid", kw,
                  "clamp { rootDisplacementStiffness %g; }" % kw)
    # a foam foundation of modulus k = 2 E_f / t_f (N/m^3) over a clamped depth
    # Lc = 30 mm: k_w = k Lc, k_s = k Lc^3 / 12
    Lc = 0.03
    for k in [1e8, 3e8, 1e9, 3e9, 1e10, 1e11]:
        clamp_row("foam foundation k = 2 E_f/t_f (N/m^3), Lc = 30 mm", k,
                  "clamp { rootDisplacementStiffness %g; rootSlopeStiffness %g; }" % (k * Lc, k * Lc ** 3 / 12))
    with open(os.path.join(args.out, "clamp.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["sweep", "value", "F1_N", "F2_N", "unloaded_tip_rotation_deg", "unloaded_qc_1_m",
                    "unloaded_qs_1_m2", "unloaded_root_slope_at_edge_deg", "unloaded_stable_states_found",
                    "opened_unloaded_tip_rotation_deg", "follower_folds_N"])
        for r in clamp:
            w.writerow([r["sweep"], r["value"], r["F1"], r["F2"], r["theta"], r["qc"], r["qs"], r["rootSlopeEdge"],
                        r["states"], r["openedTheta"], " ".join("%.4f" % x for x in r["follower"])])
    sweeps = []
    for r in clamp:
        if r["sweep"] not in sweeps:
            sweeps.append(r["sweep"])
    for s in sweeps:
        print("### Imperfect clamp: %s\n" % s)
        print("| value | F1 (N) | F2 (N) | unloaded tip rotation (deg) | qc (1/m) | root slope at y = Ly/2 (deg) "
              "| stable unloaded states found | the other one: tip rotation (deg), qc (1/m), root slope at Ly/2 (deg) "
              "| follower folds (N) |")
        print("|---|---|---|---|---|---|---|---|---|")
        for r in clamp:
            if r["sweep"] != s:
                continue
            print("| %g | %s | %s | %.1f | %s | %s | %s | %s | %s |" % (
                r["value"], fmt(r["F1"]), fmt(r["F2"]), r["theta"], fmt(r["qc"], "%.3f"),
                fmt(r["rootSlopeEdge"] if r["qs"] is not None else None, "%.2f"), r["states"],
                "none" if r["openedTheta"] is None else "%.1f, %s, %s" % (
                    r["openedTheta"], fmt(r["openedQc"], "%.2f"),
                    fmt(r["openedSlope"] if r["qs"] is not None else None, "%.2f")), ", ".join("%.2f" % x for x in r["follower"]) or "none"))
        print()
    print("Perfect clamp: F1 = %.3f N, F2 = %.3f N, unloaded tip rotation %.1f deg\n" % (ref["F1"], ref["F2"], ref["theta"]))

    # ---------------- plots
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib missing: no plots", file=sys.stderr)
        shutil.rmtree(tmp)
        return
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
    ks = [r["k"] for r in support]
    ax[0].semilogx(ks, [r["F2"] for r in support], "o-", label="F2 (shallow dead load)")
    ax[0].semilogx(ks, [r["F1"] for r in support], "s-", label="F1 (shallow dead load)")
    ax[0].semilogx(ks, [r["lrFollower"][0] if r["lrFollower"] else float("nan") for r in support], "^--",
                   label="F2 (large-rotation follower load)")
    ax[0].axhline(ref["F2"], color="grey", ls=":", lw=1)
    ax[0].axhline(ref["F1"], color="grey", ls=":", lw=1)
    ax[0].set_xlabel("support stiffness k_phi (N m/rad)")
    ax[0].set_ylabel("tip-load threshold (N)")
    ax[0].set_title("Compliant support: thresholds\n(dotted: rigid support)")
    ax[0].legend(fontsize=8)
    ax[1].loglog(ks, [abs(r["phiAtF2"]) for r in support], "o-", label="|phi| at F2 (tip load)")
    ax[1].axhline(3.0, color="C3", ls="--", lw=1, label="paper: about 3 deg near the snap")
    if moments:
        for m in moments:
            if 24.9 <= m["U"] <= 30.1:
                ax[1].loglog(ks, [math.degrees(abs(m["Fphi"]) / k) for k in ks], ":", lw=1,
                             label="|phi| = |F_phi|/k_phi, flow at %g m/s (estimate)" % m["U"])
    ax[1].set_xlabel("support stiffness k_phi (N m/rad)")
    ax[1].set_ylabel("support rotation (deg)")
    ax[1].set_title("Compliant support: rotation of the support")
    ax[1].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(args.out, "support.png"), dpi=120)

    fig, ax = plt.subplots(1, len(sweeps), figsize=(5 * len(sweeps), 4.4))
    for a, s in zip(ax, sweeps):
        rows = [r for r in clamp if r["sweep"] == s]
        v = [r["value"] for r in rows]
        a.semilogx(v, [r["F2"] if r["F2"] is not None else float("nan") for r in rows], "o-", label="F2")
        a.semilogx(v, [r["F1"] if r["F1"] is not None else float("nan") for r in rows], "s-", label="F1")
        a.axhline(ref["F2"], color="grey", ls=":", lw=1)
        a.axhline(ref["F1"], color="grey", ls=":", lw=1)
        a.axhline(0.0, color="k", lw=0.5)
        a.set_xlabel(s, fontsize=8)
        a.set_ylabel("shallow tip dead load threshold (N)")
        b = a.twinx()
        b.semilogx(v, [r["theta"] for r in rows], "k^--", lw=0.8, label="unloaded tip rotation")
        b.set_ylabel("unloaded tip rotation (deg)")
        a.set_title("Imperfect clamp (dotted: perfect clamp;\nF1 missing: none down to -60 N)", fontsize=9)
        a.legend(loc="lower right", fontsize=8)
        b.legend(loc="center right", fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(args.out, "clamp.png"), dpi=120)
    shutil.rmtree(tmp)
    print("Wrote %s/{support,clamp}.{csv,png}" % args.out)


if __name__ == "__main__":
    main()
