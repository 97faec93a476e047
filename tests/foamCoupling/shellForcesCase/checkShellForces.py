#!/usr/bin/env python3
# Checks of a shellForces run (tests/foamCoupling/shellForces.cmake).
# SPDX-License-Identifier: GPL-3.0-or-later
#
#   checkShellForces.py run <case>          one run: forces match, mapping, result.json, sign
#   checkShellForces.py compare <a> <b>     two runs (serial, -np 2) agree
#   checkShellForces.py mirror <half> <full> mirrorY: whole-shell values from the half case
#   checkShellForces.py mismatch <case>     the mapping failure's result.json (counts, keys)
#   checkShellForces.py tolerated <case>    unmapped faces below the limit: reported, included
#   checkShellForces.py legendre <case> <serial>  36 Legendre coordinates on the serial case's
#                                           shape: converged by the scaled test (5) where the
#                                           per-force test is not, the same forces as serial
#
# The convergence test (5, in every run check) is recomputed here from its
# definition (ForceSettling, src/shell/coupling/ForceSettling.hpp) on the
# lines of shellForces.dat: over the last `window` lines the drag's
# (max - min)/|mean| and the scaled diameter max_ij |(F_i - F_j) o s| /
# |mean(F) o s| of the generalised forces, s the coordinate scale (for the
# monomial terms of these cases recomputed too, from its definition in
# ShellEnergyModel::coordinateScale); converged at a line <=> both below the
# tolerance (or the residual floor, which the .dat does not show).
#
# Sign of F_q1: q1 > 0 curls the shell (centreline angle theta = q1 x turns
# the tip up and back, towards the oncoming flow). The flow along +x pushes
# the upstream-facing concave side downstream, against dS/dq1 (which moves
# the curled part back and up), so F_q1 = sum f . dS/dq1 < 0: the drag opens
# (uncurls) the shell.
import json
import math
import os
import re
import sys

FORCE_TOLERANCE = 1e-8      # shellForces vs forces, same run, relative
AGREEMENT = 2e-3            # serial vs parallel: the convergence tolerance
RECOMPUTED = 1e-9           # the variations recomputed from 16-digit .dat lines


def fail(message):
    print("FAIL: " + message)
    sys.exit(1)


def dat_rows(path):
    """Columns of a .dat file as lists of strings, comments skipped."""
    rows = []
    with open(path) as f:
        for line in f:
            if line.startswith("#") or not line.strip():
                continue
            rows.append(line)
    return rows


def shell_forces(case):
    base = os.path.join(case, "postProcessing", "shellForces")
    rows = {}
    for line in dat_rows(os.path.join(base, "0", "shellForces.dat")):
        v = line.split()
        rows[int(v[0])] = [float(x) for x in v[1:]]
    with open(os.path.join(base, "result.json")) as f:
        result = json.load(f)
    return rows, result


def builtin_forces(case):
    """Pressure force per iteration from OpenFOAM's forces function object."""
    rows = {}
    number = r"([-+0-9.eE]+)"
    vec = r"\(\s*" + number + r"\s+" + number + r"\s+" + number + r"\s*\)"
    pattern = re.compile(r"^\s*" + number + r"\s+" + vec + r"\s+" + vec)
    for line in dat_rows(os.path.join(case, "postProcessing", "forces", "0", "force.dat")):
        m = pattern.match(line)
        if not m:
            fail("cannot parse force.dat line: " + line)
        g = [float(x) for x in m.groups()]
        rows[int(round(g[0]))] = g[4:7]   # time, total(3), pressure(3)
    return rows


def check_run(case, mirrored=False):
    rows, result = shell_forces(case)
    if result["mirrorY"] != mirrored:
        fail("mirrorY is %s in result.json" % result["mirrorY"])
    forces = builtin_forces(case)
    nF = len(result["generalisedForces"])

    # (1) total pressure force against the built-in forces, every iteration
    common = sorted(set(rows) & set(forces))
    if len(common) < 10:
        fail("only %d iterations in both shellForces.dat and force.dat" % len(common))
    worst = 0.0
    for it in common:
        drag, lift, side = rows[it][0:3]
        mine = (drag, side, lift)
        ref = forces[it]
        if mirrored:
            # whole shell = 2 x the half; the side force cancels
            if side != 0:
                fail("mirrorY: side force %g is not 0" % side)
            ref = (2 * ref[0], 0.0, 2 * ref[2])
        norm = math.sqrt(sum(r * r for r in ref))
        err = math.sqrt(sum((a - b) ** 2 for a, b in zip(mine, ref))) / norm
        worst = max(worst, err)
    print("(1) shellForces vs forces over %d iterations: max relative difference %.3g"
          % (len(common), worst))
    if worst > FORCE_TOLERANCE:
        fail("total pressure force differs from forces by %.3g > %g" % (worst, FORCE_TOLERANCE))

    # (2) every face mapped within tolerance, at every iteration and in the result
    m = result["mapping"]
    for it, v in rows.items():
        faces, outside, far, maxDistance = v[3 + nF:7 + nF]
        if faces != m["faces"] or outside != 0 or far != 0:
            fail("iteration %d: faces %g, outside planform %g, far %g" % (it, faces, outside, far))
    if m["faces"] <= 0 or m["outsidePlanform"] != 0 or m["farFromSurface"] != 0:
        fail("mapping diagnostics " + json.dumps(m))
    if m["unmapped"] != 0 or m["unmappedFraction"] != 0 or m["unmappedForceFraction"] != 0 \
            or m["unmappedForce"] != [0, 0, 0] or m["policy"] != "include" \
            or m["maxUnmappedFraction"] != 1e-3:
        fail("unmapped-face keys " + json.dumps(m))
    for it, v in rows.items():
        if v[7 + nF] != 0 or v[8 + nF] != 0:
            fail("iteration %d: unmapped %g, fraction %g" % (it, v[7 + nF], v[8 + nF]))
    if not m["maxDistance"] < m["distanceTolerance"]:
        fail("max distance %g >= tolerance %g" % (m["maxDistance"], m["distanceTolerance"]))
    print("(2) mapping: %d faces, none outside the planform, none farther than %g m (max %.3g m)"
          % (m["faces"], m["distanceTolerance"], m["maxDistance"]))

    # (3) result.json: converged, finite, the sign of F_q1
    if result["converged"] is not True:
        fail("not converged: " + json.dumps(result))
    values = [result["drag"], result["lift"], result["side"]] + \
        [g["value"] for g in result["generalisedForces"]]
    if not all(isinstance(x, (int, float)) and math.isfinite(x) for x in values):
        fail("non-finite values in result.json: %s" % values)
    names = [g["name"] for g in result["generalisedForces"]]
    if names != [q["name"] for q in result["q"]] or names[0] != "q1":
        fail("coordinate names " + str(names))
    if not result["drag"] > 0:
        fail("drag %g is not positive" % result["drag"])
    F1 = result["generalisedForces"][0]["value"]
    if not F1 < 0:
        fail("F_q1 = %g: expected < 0 (the drag opens the curled shell, q1 > 0 curls)" % F1)
    last = rows[max(rows)]
    if abs(last[0] - result["drag"]) > 1e-12 * abs(result["drag"]) or last[-1] != 1:
        fail("last line of shellForces.dat does not match result.json")
    print("(3) converged (%s) after %d iterations, variation %.3g < %g; drag %.6g N, lift %.6g N, "
          "side %.3g N; F = %s; F_q1 < 0 (opening)"
          % (result["convergedBy"], result["iterations"], result["windowVariation"],
             result["tolerance"], result["drag"], result["lift"], result["side"],
             ", ".join("%s %.6g" % (g["name"], g["value"]) for g in result["generalisedForces"])))
    print("    timing: projector %.3g s, coordinate scale %.3g s, mapping and sums %.3g s per execute"
          % (result["timing"]["projectorSeconds"], result["timing"]["coordinateScaleSeconds"],
             result["timing"]["mappingSecondsPerExecute"]))
    check_convergence(case, rows, result)


def monomial_scale(case, names):
    """coordinateScale of monomial terms c x^a y^b (ShellEnergyModel.cpp): 1 / the
    largest slope per unit q (w_x at the corner, else w_y, else w / Lx)."""
    with open(os.path.join(case, "constant", "shellProperties")) as f:
        text = f.read()
    number = r"([-+0-9.eE]+)"
    planform = re.search(r"planform\s*\{\s*Lx\s+" + number + r";\s*Ly\s+" + number + ";", text)
    Lx, half = float(planform.group(1)), 0.5 * float(planform.group(2))
    scale = []
    for name in names:
        m = re.search(r"\b" + name + r"\s*\{([^}]*)\}", text)
        entries = dict(re.findall(r"(\w+)\s+([^;\s]+)\s*;", m.group(1)))
        if "xLegendre" in entries or "yLegendre" in entries:
            return None     # a Legendre term's scale needs the bending energy
        a, b, c = int(entries["xPower"]), int(entries["yPower"]), abs(float(entries["coefficient"]))
        slope = (c * a * Lx ** (a - 1) * half ** b if a > 0
                 else c * b * half ** (b - 1) if b > 0 else c / Lx)
        scale.append(1 / slope)
    return scale


def settling(lines, scale):
    """ForceSettling's two variations over lines [(drag, [F...]), ...]."""
    drags = [d for d, _ in lines]
    mean = sum(drags) / len(drags)
    hi, lo = max(drags), min(drags)
    drag = 0.0 if hi == lo else (math.inf if mean == 0 else (hi - lo) / abs(mean))
    scaled = [[f * s for f, s in zip(F, scale)] for _, F in lines]
    meanF = [sum(col) / len(scaled) for col in zip(*scaled)]
    diameter = max(math.dist(u, v) for u in scaled for v in scaled)
    size = math.sqrt(sum(x * x for x in meanF))
    force = 0.0 if diameter == 0 else (math.inf if size == 0 else diameter / size)
    return drag, force


def check_convergence(case, rows, result):
    """(5) the convergence test recomputed from the .dat lines (see the top)."""
    nF = len(result["generalisedForces"])
    names = [g["name"] for g in result["generalisedForces"]]
    scale = [s["value"] for s in result["coordinateScale"]]
    if [s["name"] for s in result["coordinateScale"]] != names or not all(s > 0 for s in scale):
        fail("coordinateScale " + json.dumps(result["coordinateScale"]))
    mine = monomial_scale(case, names)
    if mine is not None and max(abs(a - b) / b for a, b in zip(scale, mine)) > 1e-12:
        fail("coordinateScale %s, from its definition %s" % (scale, mine))
    window, tolerance = result["window"], result["tolerance"]
    its = sorted(rows)
    if its != list(range(its[0], its[0] + len(its))):
        fail("shellForces.dat misses iterations (writeInterval 1 expected)")
    for k, it in enumerate(its):
        v = rows[it]
        reported, flag = v[9 + nF], v[10 + nF]
        if k + 1 < window:
            if reported != -1 or flag != 0:
                fail("iteration %d: variation %g, converged %g before the window is full"
                     % (it, reported, flag))
            continue
        lines = [(rows[j][0], rows[j][3:3 + nF]) for j in its[k + 1 - window:k + 1]]
        drag, force = settling(lines, scale)
        if abs(reported - max(drag, force)) > RECOMPUTED * max(drag, force, tolerance):
            fail("iteration %d: variation %.9g, recomputed max(drag %.9g, scaled forces %.9g)"
                 % (it, reported, drag, force))
        settled = k + 1 >= result["minIterations"] and max(drag, force) < tolerance
        if flag == 0 and settled:
            fail("iteration %d: settled (drag %.3g, scaled forces %.3g < %g) but not converged"
                 % (it, drag, force, tolerance))
        if flag == 1 and not settled and result["convergedBy"] != "residuals":
            fail("iteration %d: converged by %s with drag %.3g, scaled forces %.3g (tolerance %g)"
                 % (it, result["convergedBy"], drag, force, tolerance))
    if len(its) < window:
        fail("%d lines, fewer than the window %d" % (len(its), window))
    if result["convergedBy"] == "window":
        if abs(result["dragVariation"] - drag) > RECOMPUTED * tolerance or \
                abs(result["forceVariation"] - force) > RECOMPUTED * tolerance or \
                result["windowVariation"] != max(result["dragVariation"], result["forceVariation"]):
            fail("result.json variations %s, %s, %s; recomputed drag %.9g, forces %.9g"
                 % (result["windowVariation"], result["dragVariation"], result["forceVariation"],
                    drag, force))
    # What the per-force test (before) would have said over the same last window
    means = [sum(F[j] for _, F in lines) / window for j in range(nF)]
    largest = max(abs(m) for m in means)
    per_force = max((max(F[j] for _, F in lines) - min(F[j] for _, F in lines))
                    / max(abs(means[j]), 1e-3 * largest) for j in range(nF))
    print("(5) convergence test recomputed on %d lines (scale %s%s): last window drag %.3g, "
          "scaled forces %.3g (tolerance %g), converged by %s; the per-force test would say %.3g"
          % (len(its), ", ".join("%.6g" % x for x in scale[:6]) + (", ..." if len(scale) > 6 else ""),
             ", checked from its definition" if mine is not None else "", drag, force, tolerance,
             result["convergedBy"], per_force))


def compare(a, b):
    rowsA, resA = shell_forces(a)
    rowsB, resB = shell_forces(b)
    if resB["processors"] < 2:
        fail(b + " did not run in parallel")
    if not (resA["converged"] and resB["converged"]):
        fail("both runs must converge")
    if resA["mapping"]["faces"] != resB["mapping"]["faces"]:
        fail("face counts differ: %d vs %d" % (resA["mapping"]["faces"], resB["mapping"]["faces"]))

    def rel(x, y, scale):
        return abs(x - y) / scale

    # The final results, to the convergence tolerance
    worst = rel(resA["drag"], resB["drag"], abs(resA["drag"]))
    worst = max(worst, rel(resA["lift"], resB["lift"], abs(resA["lift"])))
    scaleF = max(abs(g["value"]) for g in resA["generalisedForces"])
    for ga, gb in zip(resA["generalisedForces"], resB["generalisedForces"]):
        worst = max(worst, rel(ga["value"], gb["value"], max(abs(ga["value"]), 1e-3 * scaleF)))
    # and the same iteration of both histories, which differ only by the linear solvers
    it = min(max(rowsA), max(rowsB))
    same = max(rel(x, y, max(abs(x), 1e-12)) for x, y in
               zip(rowsA[it][0:2] + rowsA[it][3:4], rowsB[it][0:2] + rowsB[it][3:4]))
    print("(4) serial vs -np 2: final results within %.3g (drag %.9g vs %.9g N, %d vs %d "
          "iterations); drag, lift, F_q1 at iteration %d within %.3g"
          % (worst, resA["drag"], resB["drag"], resA["iterations"], resB["iterations"], it, same))
    if worst > AGREEMENT or same > AGREEMENT:
        fail("serial and parallel differ by more than %g" % AGREEMENT)


def mirror(half, full):
    check_run(half, mirrored=True)
    _, resH = shell_forces(half)
    _, resF = shell_forces(full)
    if resH["mapping"]["faces"] * 2 != resF["mapping"]["faces"]:
        print("    note: %d half faces vs %d whole" % (resH["mapping"]["faces"], resF["mapping"]["faces"]))
    # Different meshes (snappyHexMesh of half the domain): agree to the mesh, not round-off
    worst = max(abs(resH[k] - resF[k]) / abs(resF[k]) for k in ("drag", "lift"))
    for gh, gf in zip(resH["generalisedForces"], resF["generalisedForces"]):
        if gh["name"] == "q1":
            worst = max(worst, abs(gh["value"] - gf["value"]) / abs(gf["value"]))
    print("(mirror) half case x 2 vs whole case: drag, lift, F_q1 within %.3g" % worst)
    if worst > 5e-3:
        fail("mirrored half differs from the whole shell by %.3g > 5e-3" % worst)


def mismatch(case):
    """A run stopped by the mapping check: result.json says why, with the counts."""
    with open(os.path.join(case, "postProcessing", "shellForces", "result.json")) as f:
        text = f.read()
    # Strict JSON (no NaN/Infinity tokens)
    result = json.loads(text, parse_constant=lambda c: fail("non-JSON constant " + c))
    m = result["mapping"]
    if result["writtenAt"] != "mappingFailure" or result["converged"] is not False:
        fail("writtenAt %s, converged %s" % (result["writtenAt"], result["converged"]))
    if "do not map onto the shell surface" not in result.get("error", ""):
        fail("no error message in result.json")
    if not (m["unmapped"] > m["maxUnmappedFraction"] * m["faces"] and m["farFromSurface"] > 0):
        fail("counts " + json.dumps(m))
    if abs(m["unmappedFraction"] - m["unmapped"] / m["faces"]) > 1e-12:
        fail("unmappedFraction " + json.dumps(m))
    # The share of sum |f| is in (0, 1]; the net share may exceed 1 (forces cancel)
    if not (isinstance(m["unmappedAbsForceFraction"], float)
            and 0 < m["unmappedAbsForceFraction"] <= 1 + 1e-12):
        fail("unmappedAbsForceFraction " + json.dumps(m))
    if not (isinstance(m["unmappedForceFraction"], float) and m["unmappedForceFraction"] > 0):
        fail("unmappedForceFraction " + json.dumps(m))
    if len(m["unmappedForce"]) != 3:
        fail("unmappedForce " + json.dumps(m))
    print("(7) mapping failure: %d of %d faces unmapped (%d far, %d outside), %.3g of the force "
          "(sum |f| %.3g); limit %g" % (m["unmapped"], m["faces"], m["farFromSurface"],
                                       m["outsidePlanform"], m["unmappedForceFraction"],
                                       m["unmappedAbsForceFraction"], m["maxUnmappedFraction"]))


def legendre(case, serial):
    """(9) 36 coordinates at the serial case's shape (p0_0 is its q1 x^2/2, the rest 0)."""
    rows, result = shell_forces(case)
    nF = len(result["generalisedForces"])
    if nF != 36:
        fail("%d generalised forces, not 36" % nF)
    # Every line of the .dat is a comment or a full data line (a list of more than 10 numbers
    # in the header, q or the scale, once spread over lines)
    with open(os.path.join(case, "postProcessing", "shellForces", "0", "shellForces.dat")) as f:
        bad = [l for l in f if not l.startswith("#") and l.strip() and len(l.split()) != 11 + nF + 1]
    if bad:
        fail("shellForces.dat: %d lines neither comment nor data, e.g. %r" % (len(bad), bad[0]))
    if result["convergedBy"] != "window":
        fail("converged %s by %r: the scaled test did not settle 36 forces" % (result["converged"],
                                                                                result["convergedBy"]))
    check_convergence(case, rows, result)
    window = result["window"]
    last = [rows[i][3:3 + nF] for i in sorted(rows)[-window:]]
    means = [sum(F[j] for F in last) / window for j in range(nF)]
    largest = max(abs(m) for m in means)
    per_force = max((max(F[j] for F in last) - min(F[j] for F in last)) / max(abs(means[j]), 1e-3 * largest)
                    for j in range(nF))
    if not per_force > result["tolerance"]:
        fail("premise: the per-force test settles too (%.3g < %g): the case no longer tells the tests "
             "apart" % (per_force, result["tolerance"]))
    # The same shape, the same faces: the forces of the three-coordinate run
    _, ref = shell_forces(serial)
    same = max(abs(result[k] - ref[k]) / abs(ref[k]) for k in ("drag", "lift"))
    same = max(same, abs(result["generalisedForces"][0]["value"] - ref["generalisedForces"][0]["value"])
               / abs(ref["generalisedForces"][0]["value"]))
    if result["iterations"] == ref["iterations"] and same > 1e-9:
        fail("drag, lift, F_p0_0 differ from the serial run's drag, lift, F_q1 by %.3g" % same)
    print("(9) 36 Legendre coordinates: converged (window) after %d iterations (serial, 3 terms: %d), "
          "the per-force test at %.3g there; drag, lift, F_p0_0 = serial's within %.3g; coordinate "
          "scale built in %.3g s" % (result["iterations"], ref["iterations"], per_force, same,
                                    result["timing"]["coordinateScaleSeconds"]))


def tolerated(case):
    """Unmapped faces below maxUnmappedFraction: included, reported every iteration."""
    rows, result = shell_forces(case)
    m = result["mapping"]
    nF = len(result["generalisedForces"])
    if result["writtenAt"] == "mappingFailure" or m["maxUnmappedFraction"] != 1:
        fail("writtenAt %s, maxUnmappedFraction %s" % (result["writtenAt"], m["maxUnmappedFraction"]))
    if not (0 < m["unmapped"] <= m["faces"] and m["farFromSurface"] > 0):
        fail("counts " + json.dumps(m))
    if m["unmapped"] < max(m["farFromSurface"], m["outsidePlanform"]) or \
            m["unmapped"] > m["farFromSurface"] + m["outsidePlanform"]:
        fail("unmapped is not the union of far and outside: " + json.dumps(m))
    for it, v in rows.items():
        if v[7 + nF] != m["unmapped"] or not v[8 + nF] > 0:
            fail("iteration %d: unmapped %g, force fraction %g" % (it, v[7 + nF], v[8 + nF]))
    # Included: the generalised forces are not those of the mapped faces alone, and the
    # total force is still the built-in one (all faces)
    forces = builtin_forces(case)
    it = max(set(rows) & set(forces))
    drag, lift, side = rows[it][0:3]
    ref = forces[it]
    err = math.sqrt((drag - ref[0]) ** 2 + (side - ref[1]) ** 2 + (lift - ref[2]) ** 2) / \
        math.sqrt(sum(r * r for r in ref))
    if err > FORCE_TOLERANCE:
        fail("total force differs from forces by %.3g" % err)
    print("(8) tolerated: %d of %d faces unmapped (%d far, %d outside), included; %.3g of the "
          "force; total force = forces to %.3g" % (m["unmapped"], m["faces"], m["farFromSurface"],
                                                   m["outsidePlanform"], m["unmappedForceFraction"], err))


if __name__ == "__main__":
    if len(sys.argv) == 3 and sys.argv[1] == "run":
        check_run(sys.argv[2])
    elif len(sys.argv) == 4 and sys.argv[1] == "mirror":
        mirror(sys.argv[2], sys.argv[3])
    elif len(sys.argv) == 3 and sys.argv[1] == "mismatch":
        mismatch(sys.argv[2])
    elif len(sys.argv) == 3 and sys.argv[1] == "tolerated":
        tolerated(sys.argv[2])
    elif len(sys.argv) == 4 and sys.argv[1] == "legendre":
        legendre(sys.argv[2], sys.argv[3])
    elif len(sys.argv) == 4 and sys.argv[1] == "compare":
        compare(sys.argv[2], sys.argv[3])
    else:
        fail("usage: checkShellForces.py run <case> | compare <serial> <parallel> | mirror <half> <full> | mismatch <case> | tolerated <case> | legendre <case> <serial>")
    print("OK")
