#!/usr/bin/python3
# Fuzz of the C++ tools' inputs: mutated constant/shellProperties (with its support {} and
# clamp {} switches and the kinematics' Legendre factors), mutated shellForces entries of
# controlDict, bad command-line options of shellSurface, shellStep and shellEquilibria
# (its -loadDirection, -allEquilibria and -unloadedStates studies too), shellContinuation's
# system/continuation, flow-solve store and options, and shellSimpleFoam's system/shellCoupling,
# constant/dynamicMeshDict, 0/pointDisplacement, function objects and states. Every mutated
# input must end in an error that names the key, the option or the file (OpenFOAM's FOAM
# FATAL (IO) ERROR, or argList's usage error for an unknown option), never a crash (signal,
# std::terminate, uncaught exception), a hang (timeout) or a result (exit 0). Deterministic:
# the cases are enumerated, then shuffled and sampled with a fixed seed. docs/reliability.md
# ("C++ tools: inputs tried") has the measured run.
# SPDX-License-Identifier: GPL-3.0-or-later
#
#   fuzz.py --apps build/apps --work DIR [--mesh DIR] [--subset quick|full] [--jobs 2]
#           [--seed 1912] [--timeout 30] [--list] [--only NAME] [--report FILE.json]
#
# --mesh: a meshed shellForcesCase (the ctest fixture shellForcesMesh writes
# <build>/tests/foamCoupling/shellForces/mesh); the shellForces and shellSimpleFoam cases
# run on copies of it; without it they are not run and the run fails (unless none of them
# is selected).
# --subset quick: every baseline and ALWAYS_QUICK case, and a stratified sample (QUICK_QUOTA
# per kind, round-robin over classes and tools), about 100 cases, for the ctest; full: all
# of them. Exit status 0 only when every case ended in a named error and every baseline
# (unmutated input) gave a result.
import argparse
import json
import os
import random
import re
import shutil
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor

SEED = 1912

# ---------------------------------------------------------------------------------------
# The base inputs: a valid case for every tool (the loopCase shell: small, soft, quick)

HEADER = """FoamFile
{
    version     2.0;
    format      ascii;
    class       dictionary;
    object      %s;
}
"""

BASE_PROPERTIES = [
    ("planform", [("Lx", "0.1"), ("Ly", "0.05")]),
    ("naturalShape", [("h1", "8"), ("h2", "0")]),
    ("stiffness", [("model", "normalised"), ("A11", "4.59e7"), ("D11", "0.03"),
                   ("nu", "0.851"), ("beta", "1"), ("gamma", "0.858")]),
    ("kinematics", [
        ("q1", [("xPower", "2"), ("yPower", "0"), ("coefficient", "0.5")]),
        ("q3", [("xPower", "3"), ("yPower", "0"), ("coefficient", "0.16666666666666667")]),
        ("q4", [("xPower", "2"), ("yPower", "2"), ("coefficient", "0.5")]),
    ]),
    ("membrane", [("airyOrder", "8")]),
    ("surface", [("model", "largeRotation"), ("nx", "40"), ("ny", "16"),
                 ("curvatureGrading", "0.5"), ("mirrorY", "no"), ("thickness", "0"),
                 ("halfYOverlap", "0.002")]),
    ("equilibria", [("firstLoad", "0"), ("lastLoad", "0.2"), ("nLoads", "5"),
                    ("thresholdMaxLoad", "1"), ("largeRotationMaxLoad", "1")]),
]

LAMINATE = [("model", "laminate"), ("E1", "1.3e11"), ("E2", "9e9"), ("G12", "5e9"),
            ("nu12", "0.3"), ("plyThickness", "1.25e-4"), ("stacking", "(45 -45 -45 45)")]

BASE_STATE = "(6.78 -64.9 -75.5)"

# Valid variants of the base (baselines and edges): the root's switches add the
# coordinates phi, qc, qs (Kinematics::withRoot); a Legendre factor on a fourth term
VARIANTS = [
    ("support+clamp", lambda e: (e.append(("support", [("rotationalStiffness", "100")])),
                                 e.append(("clamp", [("rootDisplacementStiffness", "1e6"),
                                                     ("rootSlopeStiffness", "100")]))),
     "(6.78 -64.9 -75.5 0 0 0)"),
    ("legendre", lambda e: m_add(("kinematics",), "p5", [("xPower", "2"), ("yPower", "1"), ("coefficient", "1"),
                                                        ("xLegendre", "2")])(e),
     "(6.78 -64.9 -75.5 0)"),
]

CONTROL_DICT = """application     none;
startFrom       startTime;
startTime       0;
stopAt          endTime;
endTime         1;
deltaT          1;
writeControl    timeStep;
writeInterval   1;
"""

# The shellForces entry of tests/foamCoupling/shellForcesCase (the meshed fixture)
BASE_FORCES = [
    ("type", "shellForces"), ("patches", "(shell shell_slave)"), ("rho", "rhoInf"),
    ("rhoInf", "1.225"), ("stateFile", '"constant/shellState"'),
    ("shellProperties", '"constant/shellProperties"'), ("distanceTolerance", "1.25e-3"),
    ("window", "15"), ("tolerance", "2e-3"), ("minIterations", "20"),
    ("residualFloor", "1e-6"), ("stopOnConvergence", "yes"), ("writeInterval", "1"),
]


def render(entries, indent=0):
    """OpenFOAM dictionary text of [(key, value | entries)]; value None: the raw key line."""
    pad = " " * indent
    out = []
    for key, value in entries:
        if isinstance(value, list):
            out.append("%s%s\n%s{\n%s%s}\n" % (pad, key, pad, render(value, indent + 4), pad))
        elif value is None:
            out.append("%s%s\n" % (pad, key))
        else:
            out.append("%s%s %s;\n" % (pad, key, value))
    return "".join(out)


def copy_entries(entries):
    return [(k, copy_entries(v) if isinstance(v, list) else v) for k, v in entries]


def find(entries, path):
    """The (list, index) of the entry at path (a tuple of keys)."""
    for i, (k, v) in enumerate(entries):
        if k == path[0]:
            if len(path) == 1:
                return entries, i
            return find(v, path[1:])
    raise KeyError(path)


# ---------------------------------------------------------------------------------------
# Mutations. Each returns a new entries list; `expect` is the list of words of which one
# must appear in the error (the key, the option or the file).

def m_delete(path):
    def f(e):
        lst, i = find(e, path)
        del lst[i]
    return f


def m_set(path, value):
    def f(e):
        lst, i = find(e, path)
        lst[i] = (lst[i][0], copy_entries(value) if isinstance(value, list) else value)
    return f


def m_add(path, key, value):
    def f(e):
        lst, i = find(e, path) if path else (None, None)
        target = lst[i][1] if path else e
        target.append((key, copy_entries(value) if isinstance(value, list) else value))
    return f


def m_clear(path):
    def f(e):
        lst, i = find(e, path)
        lst[i] = (lst[i][0], [])
    return f


def m_many(*fs):
    def f(e):
        for g in fs:
            g(e)
    return f


# Value classes for a number entry
NUMBER_CLASSES = [
    ("missing", None), ("word", "abc"), ("nan", "nan"), ("inf", "inf"), ("-inf", "-inf"),
    ("list", "(1 2)"), ("two", "1 2"), ("empty", ""), ("subdict", "{ a 1; }"),
]
POSITIVE_CLASSES = [("zero", "0"), ("negative", "-1"), ("huge", "1e300")]
LABEL_CLASSES = [("zero", "0"), ("negative", "-3"), ("fraction", "2.5"), ("huge", "1e12")]


def value_mutations(path, classes):
    out = []
    for name, value in classes:
        if value is None:
            out.append((name, m_delete(path)))
        elif value.startswith("{"):
            out.append((name, m_set(path, [("a", "1")])))
        else:
            out.append((name, m_set(path, value)))
    return out


MODEL_TOOLS = ("shellSurface", "shellStep", "shellEquilibria")


def properties_cases():
    """(name, mutation, expect words, tools)"""
    cases = []

    def add(name, mutation, expect, tools=MODEL_TOOLS):
        cases.append((name, mutation, expect, tools))

    # Whole sub-dictionaries
    for sub in ("planform", "naturalShape", "stiffness", "kinematics", "membrane"):
        add("props.%s.missing" % sub, m_delete((sub,)), [sub])
        add("props.%s.scalar" % sub, m_set((sub,), "1"), [sub])
    add("props.surface.missing", m_delete(("surface",)), ["surface"], ("shellSurface", "shellForces"))
    add("props.equilibria.missing", m_delete(("equilibria",)), ["equilibria"], ("shellEquilibria",))

    # Number entries of the model
    positive = [("planform", "Lx"), ("planform", "Ly"), ("stiffness", "A11"),
                ("stiffness", "D11"), ("stiffness", "beta"), ("stiffness", "gamma")]
    finite = [("naturalShape", "h1"), ("naturalShape", "h2"), ("stiffness", "nu")]
    for path in positive:
        for cls, mut in value_mutations(path, NUMBER_CLASSES + POSITIVE_CLASSES):
            if cls == "huge":
                continue   # below: huge values of a valid kind are physics, not syntax
            add("props.%s.%s" % (path[-1], cls), mut, [path[-1]])
    for path in finite:
        for cls, mut in value_mutations(path, NUMBER_CLASSES):
            add("props.%s.%s" % (path[-1], cls), mut, [path[-1]])
    # Huge sizes: a planform of 1e300 m, a stiffness of 1e300
    for path in [("planform", "Lx"), ("planform", "Ly"), ("stiffness", "A11"), ("stiffness", "D11"),
                 ("naturalShape", "h1")]:
        add("props.%s.huge" % path[-1], m_set(path, "1e300"), [path[-1]])
    add("props.Lx.tiny", m_set(("planform", "Lx"), "1e-300"), ["Lx"])

    # Stiffness that is not positive definite
    add("props.stiffness.nuAboveSqrtBeta", m_set(("stiffness", "nu"), "1.2"), ["nu", "beta"])
    add("props.stiffness.nuEqualsSqrtBeta", m_many(m_set(("stiffness", "nu"), "0.5"),
                                                  m_set(("stiffness", "beta"), "0.25")), ["nu", "beta"])
    add("props.stiffness.nuNegativeLarge", m_set(("stiffness", "nu"), "-1.5"), ["nu", "beta"])
    add("props.stiffness.model.unknown", m_set(("stiffness", "model"), "isotropic"), ["model"])
    add("props.stiffness.model.number", m_set(("stiffness", "model"), "3"), ["model"])
    add("props.stiffness.model.missing", m_delete(("stiffness", "model")), ["model"])

    # Laminate: each ply constant, the stacking
    def laminate(*fs):
        return m_many(m_set(("stiffness",), copy_entries(LAMINATE)), *fs)
    for key in ("E1", "E2", "G12", "plyThickness"):
        add("props.laminate.%s.zero" % key, laminate(m_set(("stiffness", key), "0")), [key])
        add("props.laminate.%s.missing" % key, laminate(m_delete(("stiffness", key))), [key])
        add("props.laminate.%s.nan" % key, laminate(m_set(("stiffness", key), "nan")), [key])
    add("props.laminate.nu12.huge", laminate(m_set(("stiffness", "nu12"), "5")), ["nu12", "ply"])
    add("props.laminate.nu12.word", laminate(m_set(("stiffness", "nu12"), "x")), ["nu12"])
    add("props.laminate.stacking.empty", laminate(m_set(("stiffness", "stacking"), "()")), ["stacking"])
    add("props.laminate.stacking.unbalanced",
        laminate(m_set(("stiffness", "stacking"), "(0 90)")), ["stacking", "laminate", "B"])
    add("props.laminate.stacking.words", laminate(m_set(("stiffness", "stacking"), "(a b)")), ["stacking"])
    add("props.laminate.stacking.nan", laminate(m_set(("stiffness", "stacking"), "(nan 45)")), ["stacking"])
    add("props.laminate.stacking.scalar", laminate(m_set(("stiffness", "stacking"), "45")), ["stacking"])
    add("props.laminate.stacking.missing", laminate(m_delete(("stiffness", "stacking"))), ["stacking"])

    # Kinematics
    K = "kinematics"
    add("props.kinematics.empty", m_clear((K,)), ["kinematics"])
    add("props.kinematics.xPower1", m_set((K, "q1", "xPower"), "1"), ["xPower", "q1"])
    add("props.kinematics.xPower0", m_set((K, "q3", "xPower"), "0"), ["xPower", "q3"])
    add("props.kinematics.xPowerNegative", m_set((K, "q1", "xPower"), "-2"), ["xPower"])
    add("props.kinematics.xPowerFraction", m_set((K, "q1", "xPower"), "2.5"), ["xPower"])
    add("props.kinematics.xPowerHuge", m_set((K, "q1", "xPower"), "1000"), ["xPower"])
    add("props.kinematics.xPowerOverflow", m_set((K, "q1", "xPower"), "1e30"), ["xPower"])
    add("props.kinematics.yPowerNegative", m_set((K, "q4", "yPower"), "-1"), ["yPower"])
    add("props.kinematics.yPowerHuge", m_set((K, "q4", "yPower"), "100000"), ["yPower"])
    add("props.kinematics.yPowerWord", m_set((K, "q4", "yPower"), "two"), ["yPower"])
    add("props.kinematics.coefficientZero", m_set((K, "q1", "coefficient"), "0"), ["coefficient", "q1"])
    add("props.kinematics.coefficientNan", m_set((K, "q1", "coefficient"), "nan"), ["coefficient"])
    add("props.kinematics.coefficientInf", m_set((K, "q3", "coefficient"), "inf"), ["coefficient"])
    add("props.kinematics.coefficientMissing", m_delete((K, "q3", "coefficient")), ["coefficient"])
    add("props.kinematics.xPowerMissing", m_delete((K, "q3", "xPower")), ["xPower"])
    add("props.kinematics.duplicateMonomial",
        m_add((K,), "q5", [("xPower", "2"), ("yPower", "0"), ("coefficient", "1")]), ["q5", "twice"])
    add("props.kinematics.termNotDict", m_set((K, "q3"), "1"), ["q3"])
    # Legendre factors: the degree read like a power; a factor that makes a
    # term a combination of the others (x^2 P_1(2x/Lx - 1) of q1 and q3) is named
    add("props.kinematics.xLegendreNegative",
        m_add((K,), "p5", [("xPower", "2"), ("yPower", "0"), ("coefficient", "1"), ("xLegendre", "-1")]),
        ["xLegendre"])
    add("props.kinematics.yLegendreFraction",
        m_add((K,), "p5", [("xPower", "2"), ("yPower", "0"), ("coefficient", "1"), ("yLegendre", "2.5")]),
        ["yLegendre"])
    add("props.kinematics.xLegendreHuge",
        m_add((K,), "p5", [("xPower", "2"), ("yPower", "0"), ("coefficient", "1"), ("xLegendre", "1000")]),
        ["xLegendre"])
    add("props.kinematics.legendreDependent",
        m_add((K,), "p5", [("xPower", "2"), ("yPower", "0"), ("coefficient", "1"), ("xLegendre", "1")]),
        ["p5", "linear combination"])
    add("props.kinematics.legendreOnRoot",
        m_add((K,), "p5", [("xPower", "1"), ("yPower", "0"), ("coefficient", "1"), ("xLegendre", "2")]),
        ["p5", "power of x"])
    add("props.kinematics.termEmpty", m_set((K, "q3"), []), ["xPower", "q3"])

    # Legendre factors: every value class of the two degrees
    def legendre_term(key, value):
        return m_add((K,), "p5", [("xPower", "2"), ("yPower", "1"), ("coefficient", "1"), (key, value)])
    for key in ("xLegendre", "yLegendre"):
        for cls, value in (("word", "two"), ("nan", "nan"), ("inf", "inf"), ("list", "(1 2)"),
                           ("empty", ""), ("overflow", "1e30"), ("31", "31"), ("negativeZeroPoint5", "-0.5")):
            add("props.%s.%s" % (key, cls), legendre_term(key, value), [key])
        add("props.%s.subdict" % key,
            m_add((K,), "p5", [("xPower", "2"), ("yPower", "1"), ("coefficient", "1"), (key, [("a", "1")])]),
            [key])
    # y P_1(2y/Ly) is y times a multiple of y: x^2 y P_1 is x^2 y^2 (q4) again
    add("props.kinematics.yLegendreDependent",
        m_add((K,), "p5", [("xPower", "2"), ("yPower", "1"), ("coefficient", "1"), ("yLegendre", "1")]),
        ["p5", "linear combination"])
    add("props.kinematics.legendreOnSlope",
        m_many(m_add((), "clamp", [("rootSlopeStiffness", "100")]),
               m_add((K,), "p5", [("xPower", "1"), ("yPower", "0"), ("coefficient", "1"), ("yLegendre", "2")])),
        ["p5", "power of x"])

    # Root restraints: support { rotationalStiffness } and clamp { rootDisplacementStiffness;
    # rootSlopeStiffness } (absent: the perfect clamp)
    def with_support(*fs):
        return m_many(m_add((), "support", [("rotationalStiffness", "100")]), *fs)

    def with_clamp(*fs):
        return m_many(m_add((), "clamp", [("rootDisplacementStiffness", "1e6"), ("rootSlopeStiffness", "100")]), *fs)
    STIFF = NUMBER_CLASSES + [("zero", "0"), ("negative", "-1"), ("above1e15", "1e16"), ("huge", "1e300")]
    for cls, mut in value_mutations(("support", "rotationalStiffness"), STIFF):
        add("props.support.rotationalStiffness.%s" % cls, with_support(mut), ["rotationalStiffness", "support"])
    for key in ("rootDisplacementStiffness", "rootSlopeStiffness"):
        for cls, mut in value_mutations(("clamp", key), STIFF[1:]):   # missing: below (one alone is valid)
            add("props.clamp.%s.%s" % (key, cls), with_clamp(mut), [key])
    add("props.support.scalar", m_add((), "support", "100"), ["support"])
    add("props.support.list", m_add((), "support", "(100)"), ["support"])
    add("props.support.unknownEntry", with_support(m_add(("support",), "stiffness", "5")), ["stiffness", "support"])
    add("props.support.typo", m_add((), "support", [("rotationalStifness", "100")]),
        ["rotationalStifness", "rotationalStiffness"])
    add("props.clamp.scalar", m_add((), "clamp", "1e6"), ["clamp"])
    add("props.clamp.empty", m_add((), "clamp", []), ["clamp", "rootDisplacementStiffness"])
    add("props.clamp.unknownEntry", with_clamp(m_add(("clamp",), "rotationalStiffness", "5")),
        ["rotationalStiffness", "clamp"])
    add("props.clamp.bothMissing", with_clamp(m_delete(("clamp", "rootDisplacementStiffness")),
                                              m_delete(("clamp", "rootSlopeStiffness"))),
        ["clamp", "rootDisplacementStiffness"])
    # The root coordinates the switches add (phi x, qc y^2, qs x y^2) against the user's terms
    add("props.support.termTwice", with_support(m_add((K,), "r1", [("xPower", "1"), ("yPower", "0"),
                                                                   ("coefficient", "1")])), ["r1", "twice"])
    add("props.support.nameTaken", with_support(m_add((K,), "phi", [("xPower", "4"), ("yPower", "0"),
                                                                    ("coefficient", "1")])), ["phi", "twice"])
    add("props.clamp.termTwice", with_clamp(m_add((K,), "r1", [("xPower", "0"), ("yPower", "2"),
                                                               ("coefficient", "1")])), ["r1", "twice"])
    add("props.clamp.nameTaken", with_clamp(m_add((K,), "qs", [("xPower", "4"), ("yPower", "0"),
                                                               ("coefficient", "1")])), ["qs", "twice"])
    add("props.clamp.displacementOnly.slopeTerm",
        m_many(m_add((), "clamp", [("rootDisplacementStiffness", "1e6")]),
               m_add((K,), "r1", [("xPower", "1"), ("yPower", "1"), ("coefficient", "1")])),
        ["r1", "rootSlopeStiffness"])
    add("props.kinematics.rootTermWithoutSwitch",
        m_add((K,), "r1", [("xPower", "0"), ("yPower", "0"), ("coefficient", "1")]),
        ["r1", "rootDisplacementStiffness"])

    # Membrane
    for cls, value in (("zero", None), ("negative", "-1"), ("fraction", "8.5"), ("huge", "1000"),
                       ("overflow", "1e30"), ("word", "eight"), ("nan", "nan")):
        if value is None:
            continue
        add("props.airyOrder.%s" % cls, m_set(("membrane", "airyOrder"), value), ["airyOrder"])
    add("props.airyOrder.missing", m_delete(("membrane", "airyOrder")), ["airyOrder"])
    add("props.airyOrder.31", m_set(("membrane", "airyOrder"), "31"), ["airyOrder"])

    # Surface (shellSurface and shellForces read it)
    S = ("shellSurface", "shellForces")
    for cls, value in (("unknown", "curved"), ("number", "2"), ("missing", None)):
        add("props.surface.model.%s" % cls,
            m_delete(("surface", "model")) if value is None else m_set(("surface", "model"), value),
            ["model"], S)
    for key in ("nx", "ny"):
        for cls, mut in value_mutations(("surface", key), NUMBER_CLASSES[:3] + LABEL_CLASSES):
            add("props.surface.%s.%s" % (key, cls), mut, [key], S if cls in ("zero", "word") else ("shellSurface",))
    add("props.surface.gridHuge", m_many(m_set(("surface", "nx"), "100000"), m_set(("surface", "ny"), "100000")),
        ["nx", "ny"], ("shellSurface",))
    for cls, value in (("one", "1"), ("negative", "-0.1"), ("nan", "nan"), ("missing", None)):
        add("props.surface.curvatureGrading.%s" % cls,
            m_delete(("surface", "curvatureGrading")) if value is None
            else m_set(("surface", "curvatureGrading"), value), ["curvatureGrading"], ("shellSurface",))
    for cls, value in (("word", "maybe"), ("number", "2"), ("missing", None), ("list", "(yes)")):
        add("props.surface.mirrorY.%s" % cls,
            m_delete(("surface", "mirrorY")) if value is None else m_set(("surface", "mirrorY"), value),
            ["mirrorY"], S)
    for cls, value in (("negative", "-0.001"), ("nan", "nan"), ("word", "thin")):
        add("props.surface.thickness.%s" % cls, m_set(("surface", "thickness"), value), ["thickness"],
            ("shellSurface",))
    add("props.surface.thicknessWithMirror",
        m_many(m_set(("surface", "thickness"), "0.001"), m_set(("surface", "mirrorY"), "yes")),
        ["thickness", "mirrorY"], ("shellSurface",))
    for cls, value in (("zero", "0"), ("halfSpan", "0.025"), ("negative", "-1"), ("nan", "nan")):
        add("props.surface.halfYOverlap.%s" % cls, m_set(("surface", "halfYOverlap"), value),
            ["halfYOverlap"], ("shellSurface",))

    # Equilibria (shellEquilibria only)
    E = ("shellEquilibria",)
    for key in ("firstLoad", "lastLoad"):
        for cls, mut in value_mutations(("equilibria", key), NUMBER_CLASSES[:5]):
            add("props.equilibria.%s.%s" % (key, cls), mut, [key], E)
    for cls, mut in value_mutations(("equilibria", "nLoads"), NUMBER_CLASSES[:3] + LABEL_CLASSES):
        add("props.equilibria.nLoads.%s" % cls, mut, ["nLoads"], E)
    for key in ("thresholdMaxLoad", "largeRotationMaxLoad"):
        for cls, value in (("zero", "0"), ("negative", "-1"), ("nan", "nan"), ("missing", None)):
            add("props.equilibria.%s.%s" % (key, cls),
                m_delete(("equilibria", key)) if value is None else m_set(("equilibria", key), value), [key], E)
    add("props.equilibria.lastBelowFirst", m_set(("equilibria", "lastLoad"), "-1"), ["lastLoad", "firstLoad", "load"], E)
    add("props.equilibria.huge", m_set(("equilibria", "lastLoad"), "1e300"), ["lastLoad"], E)
    return cases


def forces_cases():
    """Mutations of the shellForces entry: (name, mutation, expect) run by simpleFoam."""
    cases = []

    def add(name, mutation, expect):
        cases.append((name, mutation, expect))

    add("forces.patches.missing", m_delete(("patches",)), ["patches"])
    add("forces.patches.unknown", m_set(("patches",), "(wing)"), ["patches"])
    add("forces.patches.empty", m_set(("patches",), "()"), ["patches"])
    add("forces.patches.number", m_set(("patches",), "3"), ["patches"])
    add("forces.patches.notSheet", m_set(("patches",), "(inlet)"), ["distanceTolerance", "maxUnmappedFraction"])
    add("forces.rho.wrong", m_set(("rho",), "rho"), ["rho"])
    add("forces.rho.number", m_set(("rho",), "1.2"), ["rho"])
    for cls, mut in value_mutations(("rhoInf",), NUMBER_CLASSES[:5] + POSITIVE_CLASSES[:2]):
        add("forces.rhoInf.%s" % cls, mut, ["rhoInf"])
    for key in ("distanceTolerance", "tolerance"):
        for cls, mut in value_mutations((key,), NUMBER_CLASSES[:4] + POSITIVE_CLASSES[:2]):
            add("forces.%s.%s" % (key, cls), mut, [key])
    for cls, value in (("zero", "0"), ("negative", "-1e-4"), ("nan", "nan")):
        add("forces.planformTolerance.%s" % cls, m_add((), "planformTolerance", value), ["planformTolerance"])
    for cls, value in (("negative", "-0.1"), ("aboveOne", "2"), ("nan", "nan"), ("word", "none")):
        add("forces.maxUnmappedFraction.%s" % cls, m_add((), "maxUnmappedFraction", value), ["maxUnmappedFraction"])
    for cls, value in (("zero", "0"), ("one", "1"), ("negative", "-5"), ("fraction", "1.5"),
                       ("word", "ten"), ("missing", None), ("huge", "1e12")):
        add("forces.window.%s" % cls, m_delete(("window",)) if value is None else m_set(("window",), value), ["window"])
    for cls, value in (("negative", "-1"), ("fraction", "2.5"), ("nan", "nan")):
        add("forces.minIterations.%s" % cls, m_set(("minIterations",), value), ["minIterations"])
    for cls, value in (("negative", "-1e-6"), ("nan", "nan"), ("word", "off")):
        add("forces.residualFloor.%s" % cls, m_set(("residualFloor",), value), ["residualFloor"])
    for cls, value in (("word", "maybe"), ("number", "3"), ("missing", None)):
        add("forces.stopOnConvergence.%s" % cls,
            m_delete(("stopOnConvergence",)) if value is None else m_set(("stopOnConvergence",), value),
            ["stopOnConvergence"])
    for cls, value in (("zero", "0"), ("negative", "-1"), ("fraction", "0.5")):
        add("forces.writeInterval.%s" % cls, m_set(("writeInterval",), value), ["writeInterval"])
    add("forces.stateFile.missingFile", m_set(("stateFile",), '"constant/noSuchState"'), ["stateFile", "noSuchState"])
    add("forces.shellProperties.missingFile", m_set(("shellProperties",), '"constant/noSuchProperties"'),
        ["shellProperties", "noSuchProperties"])
    add("forces.stateEntry.unknown", m_add((), "stateEntry", "qq"), ["qq"])
    add("forces.p.unknown", m_add((), "p", "pressure"), ["pressure"])
    add("forces.U.unknown", m_add((), "U", "velocity"), ["velocity"])
    add("forces.moved.mirrorY", m_add((), "mirrorY", "yes"), ["mirrorY"])
    add("forces.moved.surfaceModel", m_add((), "surfaceModel", "shallow"), ["surfaceModel"])
    return cases


def cli_cases():
    """(name, tool, extra args, expect, setup) with setup a function of the case dir or None."""
    cases = []

    def add(name, tool, args, expect, setup=None):
        cases.append((name, tool, args, expect, setup))

    for cls, value in (("short", "(1 2)"), ("long", "(1 2 3 4)"), ("empty", "()"), ("nan", "(nan 0 0)"),
                       ("inf", "(1 inf 0)"), ("words", "(a b c)"), ("unclosed", "(1 2 3"),
                       ("scalar", "5"), ("huge", "(1e300 0 0)"), ("blank", "")):
        add("cli.shellSurface.q.%s" % cls, "shellSurface", ["-q", value], ["-q", "q"])
    add("cli.shellSurface.qAndUnloaded", "shellSurface", ["-q", "(1 0 0)", "-unloaded"], ["-q", "-unloaded"])
    add("cli.shellSurface.unknownOption", "shellSurface", ["-frobnicate"], ["frobnicate"])
    add("cli.shellSurface.qNoValue", "shellSurface", ["-q"], ["q"])
    add("cli.shellSurface.halfYWithMirrorNo", "shellSurface", ["-halfY"], ["-halfY", "mirrorY"])
    add("cli.shellSurface.stateMissing", "shellSurface", [], ["shellState"],
        lambda d: os.remove(os.path.join(d, "constant", "shellState")))
    add("cli.shellSurface.stateShort", "shellSurface", [], ["q", "shellState"],
        lambda d: write(os.path.join(d, "constant", "shellState"), HEADER % "shellState" + "q (1 2);\n"))
    add("cli.shellSurface.stateNan", "shellSurface", [], ["q", "shellState"],
        lambda d: write(os.path.join(d, "constant", "shellState"), HEADER % "shellState" + "q (nan 0 0);\n"))
    add("cli.shellSurface.stateNoEntry", "shellSurface", [], ["q", "shellState"],
        lambda d: write(os.path.join(d, "constant", "shellState"), HEADER % "shellState" + "x (1 0 0);\n"))
    add("cli.shellSurface.propertiesMissing", "shellSurface", [], ["shellProperties"],
        lambda d: os.remove(os.path.join(d, "constant", "shellProperties")))
    add("cli.shellSurface.propertiesSyntax", "shellSurface", [], ["shellProperties"],
        lambda d: write(os.path.join(d, "constant", "shellProperties"), HEADER % "shellProperties" + "planform { Lx 0.1;\n"))
    add("cli.shellSurface.caseMissing", "shellSurface", ["-case", "/nonexistent/case"], ["nonexistent"])

    for cls, value in (("short", "(1 2)"), ("long", "(1 2 3 4)"), ("empty", "()"), ("nan", "(nan 0 0)"),
                       ("inf", "(0 -inf 0)"), ("words", "(a b c)"), ("unclosed", "(0 0 0"),
                       ("scalar", "0"), ("huge", "(1e300 0 0)"), ("blank", "")):
        add("cli.shellStep.forces.%s" % cls, "shellStep", ["-forces", value], ["forces"])
    add("cli.shellStep.forces.missing", "shellStep", [], ["forces"])
    add("cli.shellStep.minimiser.unknown", "shellStep", ["-forces", "(0 0 0)", "-minimiser", "simplex"], ["minimiser"])
    for cls, value in (("zero", "0"), ("negative", "-3"), ("word", "ten"), ("huge", "1000000000"), ("fraction", "2.5")):
        add("cli.shellStep.loadIncrements.%s" % cls, "shellStep", ["-forces", "(0 0 0)", "-loadIncrements", value],
            ["loadIncrements"])
    for cls, value in (("nan", "nan"), ("negative", "-1"), ("word", "far")):
        add("cli.shellStep.snapDistance.%s" % cls, "shellStep", ["-forces", "(0 0 0)", "-snapDistance", value],
            ["snapDistance"])
    add("cli.shellStep.output.unwritable", "shellStep", ["-forces", "(0 0 0)", "-output", "/proc/nope/step.json"],
        ["output", "/proc/nope"])
    add("cli.shellStep.unknownOption", "shellStep", ["-forces", "(0 0 0)", "-fast"], ["fast"])
    add("cli.shellStep.stateMissing", "shellStep", ["-forces", "(0 0 0)"], ["shellState"],
        lambda d: os.remove(os.path.join(d, "constant", "shellState")))
    add("cli.shellStep.stateShort", "shellStep", ["-forces", "(0 0 0)"], ["q", "shellState"],
        lambda d: write(os.path.join(d, "constant", "shellState"), HEADER % "shellState" + "q (1 2);\n"))
    add("cli.shellStep.stateInf", "shellStep", ["-forces", "(0 0 0)"], ["q", "shellState"],
        lambda d: write(os.path.join(d, "constant", "shellState"), HEADER % "shellState" + "q (inf 0 0);\n"))
    add("cli.shellStep.stateHuge", "shellStep", ["-forces", "(0 0 0)"], ["q", "shellState"],
        lambda d: write(os.path.join(d, "constant", "shellState"), HEADER % "shellState" + "q (1e300 0 0);\n"))
    add("cli.shellStep.propertiesMissing", "shellStep", ["-forces", "(0 0 0)"], ["shellProperties"],
        lambda d: os.remove(os.path.join(d, "constant", "shellProperties")))

    add("cli.shellEquilibria.unknownOption", "shellEquilibria", ["-plot"], ["plot"])
    # argList's message is "Expected 0 arguments but found 1" (it does not echo the word)
    add("cli.shellEquilibria.extraArgument", "shellEquilibria", ["stray"], ["stray", "arguments"])
    add("cli.shellEquilibria.propertiesMissing", "shellEquilibria", [], ["shellProperties"],
        lambda d: os.remove(os.path.join(d, "constant", "shellProperties")))
    add("cli.shellEquilibria.propertiesEmpty", "shellEquilibria", [], ["planform", "shellProperties"],
        lambda d: write(os.path.join(d, "constant", "shellProperties"), HEADER % "shellProperties"))
    add("cli.shellEquilibria.controlDictMissing", "shellEquilibria", [], ["controlDict"],
        lambda d: os.remove(os.path.join(d, "system", "controlDict")))

    # The other studies of shellEquilibria: the dead load lambda c (-loadDirection with
    # -lambdaMin/-lambdaMax/-nLoads/-lambda), every equilibrium at tip loads (-allEquilibria),
    # the stable unloaded states (-unloadedStates)
    LD = ["-loadDirection", "(1 0 0)"]
    for cls, value in (("short", "(1 0)"), ("long", "(1 0 0 0)"), ("empty", "()"), ("nan", "(nan 0 0)"),
                       ("inf", "(inf 0 0)"), ("words", "(a b c)"), ("unclosed", "(1 0 0"), ("scalar", "1"),
                       ("huge", "(1e300 0 0)"), ("zero", "(0 0 0)"), ("blank", "")):
        add("cli.shellEquilibria.loadDirection.%s" % cls, "shellEquilibria",
            ["-loadDirection", value, "-lambdaMax", "0.1", "-nLoads", "11"], ["loadDirection", "load direction"])
    add("cli.shellEquilibria.lambdaMax.missing", "shellEquilibria", LD, ["lambdaMax"])
    for cls, value in (("nan", "nan"), ("inf", "inf"), ("-inf", "-inf"), ("word", "big"), ("blank", ""),
                       ("huge", "1e300"), ("negative", "-1"), ("zero", "0"), ("list", "(1 2)")):
        add("cli.shellEquilibria.lambdaMax.%s" % cls, "shellEquilibria", LD + ["-lambdaMax", value, "-nLoads", "11"],
            ["lambdaMax"])
    for cls, value in (("nan", "nan"), ("word", "low"), ("aboveMax", "0.2"), ("-huge", "-1e300")):
        add("cli.shellEquilibria.lambdaMin.%s" % cls, "shellEquilibria",
            LD + ["-lambdaMin", value, "-lambdaMax", "0.1", "-nLoads", "11"], ["lambdaMin"])
    for cls, value in (("zero", "0"), ("negative", "-1"), ("two", "2"), ("fraction", "2.5"), ("word", "many"),
                       ("huge", "1000000000"), ("overflow", "1e12"), ("blank", "")):
        add("cli.shellEquilibria.nLoads.%s" % cls, "shellEquilibria", LD + ["-lambdaMax", "0.1", "-nLoads", value],
            ["nLoads"])
    for cls, value in (("nan", "nan"), ("inf", "inf"), ("word", "half"), ("huge", "1e300")):
        add("cli.shellEquilibria.lambda.%s" % cls, "shellEquilibria",
            LD + ["-lambdaMax", "0.1", "-nLoads", "11", "-lambda", value], ["lambda"])
    # An option of one study given to another is refused, not ignored
    for opt, value in (("lambdaMax", "0.1"), ("lambdaMin", "0"), ("nLoads", "11"), ("lambda", "0.05")):
        add("cli.shellEquilibria.%s.withoutLoadDirection" % opt, "shellEquilibria", ["-" + opt, value],
            [opt, "loadDirection"])
    add("cli.shellEquilibria.studies.allAndUnloaded", "shellEquilibria",
        ["-allEquilibria", "(0.05)", "-unloadedStates"], ["allEquilibria", "unloadedStates"])
    add("cli.shellEquilibria.studies.loadDirectionAndAll", "shellEquilibria",
        LD + ["-lambdaMax", "0.1", "-allEquilibria", "(0.05)"], ["allEquilibria", "loadDirection"])
    add("cli.shellEquilibria.studies.loadDirectionAndUnloaded", "shellEquilibria",
        LD + ["-lambdaMax", "0.1", "-unloadedStates"], ["unloadedStates", "loadDirection"])
    for cls, value in (("empty", "()"), ("nan", "(nan)"), ("inf", "(0.1 inf)"), ("words", "(a)"),
                       ("unclosed", "(0.1"), ("scalar", "0.1"), ("huge", "(1e300)"), ("blank", ""),
                       ("tooMany", "(" + " ".join(["0.01"] * 2000) + ")")):
        add("cli.shellEquilibria.allEquilibria.%s" % cls, "shellEquilibria", ["-allEquilibria", value],
            ["allEquilibria"])
    add("cli.shellEquilibria.unloadedStates.value", "shellEquilibria", ["-unloadedStates", "yes"],
        ["yes", "arguments"])
    add("cli.shellEquilibria.unloadedStates.propertiesMissing", "shellEquilibria", ["-unloadedStates"],
        ["shellProperties"], lambda d: os.remove(os.path.join(d, "constant", "shellProperties")))
    add("cli.shellEquilibria.allEquilibria.propertiesMissing", "shellEquilibria", ["-allEquilibria", "(0.1)"],
        ["shellProperties"], lambda d: os.remove(os.path.join(d, "constant", "shellProperties")))
    return cases


# ---------------------------------------------------------------------------------------
# shellContinuation: system/continuation, the flow-solve store and the options, on the
# aileron's shell and its stored solves (tests/foamCoupling/aileronStore, 0.1 s a run)

HERE = os.path.dirname(os.path.abspath(__file__))
STORE = os.path.join(HERE, "..", "aileronStore", "solves.json")

# system/continuation of cases/aileron (the entries shellContinuation reads)
BASE_CONTINUATION = [
    ("Umax", "60"), ("solveVelocityMin", "10"), ("modelTolerance", "0.2"), ("velocityTolerance", "0.5"),
    ("shapeMetric", "coordinateScale"), ("fitWeights", "uniform"),
    ("trustRadius", "0.5"), ("extendLookahead", "0"), ("lengthScaleMin", "0.25"), ("lengthScaleMax", "5"), ("verifyTolerance", "0.05"),
    ("verifyPointsPerBranch", "3"), ("maxExploreSamples", "6"), ("meshForceBias", "0.07"),
    ("meshForceBiasUncertainty", "0.03"), ("noiseFraction", "-1"),
]


def continuation_properties():
    """The aileron's shellProperties (the model the stored solves were made with)."""
    props = copy_entries(BASE_PROPERTIES)
    for path, value in ((("planform", "Lx"), "0.33"), (("planform", "Ly"), "0.15"),
                        (("naturalShape", "h1"), "15.625"), (("stiffness", "D11"), "3.82")):
        m_set(path, value)(props)
    return props


def continuation_case(directory, props=None, study=None, store=True):
    shell_case(directory, continuation_properties() if props is None else props)
    write(os.path.join(directory, "system", "continuation"),
          HEADER % "continuation" + render(BASE_CONTINUATION if study is None else study))
    if store:
        os.makedirs(os.path.join(directory, "postProcessing", "aeroStore"))
        shutil.copy(STORE, os.path.join(directory, "postProcessing", "aeroStore", "solves.json"))


def edit_store(fn):
    """A setup that rewrites the case's store: fn(the parsed JSON) returns the new JSON
    object, or a string written as it is."""
    def setup(d):
        path = os.path.join(d, "postProcessing", "aeroStore", "solves.json")
        with open(path) as f:
            data = json.load(f)
        new = fn(data)
        write(path, new if isinstance(new, str) else json.dumps(new))
    return setup


DELETE = object()   # set_sample: remove the key


def set_sample(index, key, value):
    def fn(data):
        if value is DELETE:
            del data["samples"][index][key]
        else:
            data["samples"][index][key] = value
        return data
    return fn


def continuation_cases():
    """(name, mutation of the study entries or None, extra args, expect, setup(d) or None)"""
    cases = []

    def add(name, mutation, args, expect, setup=None):
        cases.append((name, mutation, args, expect, setup))

    positive = ("Umax", "solveVelocityMin", "modelTolerance", "velocityTolerance", "trustRadius",
                "lengthScaleMin", "lengthScaleMax", "verifyTolerance")
    for key in positive:
        for cls, mut in value_mutations((key,), NUMBER_CLASSES + POSITIVE_CLASSES):
            add("cont.%s.%s" % (key, cls), mut, [], [key])
    for key in ("verifyPointsPerBranch", "maxExploreSamples"):
        for cls, mut in value_mutations((key,), NUMBER_CLASSES[:6] + LABEL_CLASSES[1:]):
            add("cont.%s.%s" % (key, cls), mut, [], [key])
    for key in ("meshForceBias", "meshForceBiasUncertainty", "noiseFraction", "extendLookahead"):
        for cls, mut in value_mutations((key,), NUMBER_CLASSES + [("huge", "1e300")]):
            add("cont.%s.%s" % (key, cls), mut, [], [key])
    # Values of a valid type that contradict another entry or the physics
    add("cont.solveVelocityMin.aboveUmax", m_set(("solveVelocityMin",), "70"), [], ["solveVelocityMin", "Umax"])
    add("cont.lengthScale.minAboveMax", m_set(("lengthScaleMin",), "10"), [], ["lengthScaleMin", "lengthScaleMax"])
    add("cont.meshForceBias.belowMinusOne", m_set(("meshForceBias",), "-2"), [], ["meshForceBias"])
    add("cont.meshForceBiasUncertainty.negative", m_set(("meshForceBiasUncertainty",), "-0.03"), [],
        ["meshForceBiasUncertainty"])
    add("cont.extendLookahead.negative", m_set(("extendLookahead",), "-0.5"), [], ["extendLookahead"])
    add("cont.noiseFraction.aboveOne", m_set(("noiseFraction",), "5"), [], ["noiseFraction"])
    add("cont.Umax.above150", m_set(("Umax",), "1e4"), [], ["Umax"])
    add("cont.verifyPointsPerBranch.million", m_set(("verifyPointsPerBranch",), "1000000"), [],
        ["verifyPointsPerBranch"])
    add("cont.maxExploreSamples.billion", m_set(("maxExploreSamples",), "1000000000"), [], ["maxExploreSamples"])
    add("cont.shapeMetric.unknown", m_set(("shapeMetric",), "euclidean"), [], ["shapeMetric"])
    add("cont.fitWeights.unknown", m_set(("fitWeights",), "heavy"), [], ["fitWeights"])
    add("cont.file.missing", None, [], ["continuation"],
        lambda d: os.remove(os.path.join(d, "system", "continuation")))
    add("cont.file.empty", None, [], ["Umax", "continuation"],
        lambda d: write(os.path.join(d, "system", "continuation"), HEADER % "continuation"))
    add("cont.file.syntax", None, [], ["continuation"],
        lambda d: write(os.path.join(d, "system", "continuation"), HEADER % "continuation" + "Umax 60\n{"))
    add("cont.file.directory", None, [], ["continuation"],
        lambda d: (os.remove(os.path.join(d, "system", "continuation")),
                   os.mkdir(os.path.join(d, "system", "continuation"))))
    add("cont.shellProperties.missing", None, [], ["shellProperties"],
        lambda d: os.remove(os.path.join(d, "constant", "shellProperties")))

    # The store
    STORE_WORDS = ["solves.json", "store"]
    add("cont.store.missingFile", None, ["-store", "/nonexistent/solves.json"], ["/nonexistent/solves.json", "store"])
    add("cont.store.directory", None, ["-store", "/tmp"], ["/tmp", "store"])
    add("cont.store.notJson", None, [], STORE_WORDS, edit_store(lambda j: "{ samples: [1, 2"))
    add("cont.store.empty", None, [], STORE_WORDS, edit_store(lambda j: ""))
    add("cont.store.binary", None, [], STORE_WORDS, edit_store(lambda j: "\x00\x01\x02\xff"))
    add("cont.store.noSamples", None, [], STORE_WORDS + ["samples"], edit_store(lambda j: {"format": j["format"]}))
    add("cont.store.samplesNotList", None, [], STORE_WORDS + ["samples"], edit_store(lambda j: {"samples": 5}))
    add("cont.store.sampleNotObject", None, [], STORE_WORDS + ["s0001", "Sample"],
        edit_store(lambda j: dict(j, samples=[1] + j["samples"])))
    for key in ("q", "forces", "U", "lambda", "rho", "meshKey", "drag", "lift"):
        add("cont.store.sample.%s.missing" % key, None, [], ["s0003", key], edit_store(set_sample(2, key, DELETE)))
        add("cont.store.sample.%s.string" % key, None, [], ["s0003", key], edit_store(set_sample(2, key, "x")))
    for key in ("U", "lambda", "rho", "drag", "lift"):
        add("cont.store.sample.%s.null" % key, None, [], ["s0003", key], edit_store(set_sample(2, key, None)))
        add("cont.store.sample.%s.list" % key, None, [], ["s0003", key], edit_store(set_sample(2, key, [])))
        add("cont.store.sample.%s.huge" % key, None, [], ["s0003", key], edit_store(set_sample(2, key, 1e300)))
    for key, value in (("q", [1, 2]), ("forces", [1, 2, 3, 4]), ("q", [1e300, 0, 0]), ("forces", [0, 0, 1e300]),
                       ("q", ["a", 0, 0])):
        add("cont.store.sample.%s=%s" % (key, json.dumps(value).replace(" ", "")), None, [], ["s0003", key],
            edit_store(set_sample(2, key, value)))
    add("cont.store.sample.negativeU", None, [], ["s0003", "U"], edit_store(set_sample(2, "U", -20.0)))
    add("cont.store.sample.zeroRho", None, [], ["s0003", "rho"], edit_store(set_sample(2, "rho", 0.0)))
    add("cont.store.sample.lambdaDisagrees", None, [], ["s0003", "lambda"], edit_store(set_sample(2, "lambda", 1.0)))
    add("cont.store.rhoDisagrees", None, [], STORE_WORDS + ["rho"], edit_store(set_sample(2, "rho", 1.0)))
    add("cont.store.twoMeshKeys", None, [], ["meshKey"], edit_store(set_sample(2, "meshKey", "other")))
    add("cont.store.infForces", None, [], ["s0003", "forces"],
        edit_store(lambda j: json.dumps(set_sample(2, "forces", [float("inf"), 0, 0])(j))))
    add("cont.store.nanQ", None, [], ["s0003", "q"],
        edit_store(lambda j: json.dumps(set_sample(2, "q", [float("nan"), 0, 0])(j))))
    add("cont.meshKey.unknown", None, ["-meshKey", "noSuchKey"], ["noSuchKey", "meshKey"])

    # The options
    for cls, value in (("empty", "()"), ("zero", "(0)"), ("negative", "(1 -1)"), ("nan", "(nan)"),
                       ("inf", "(inf)"), ("words", "(a)"), ("unclosed", "(1"), ("scalar", "1"),
                       ("huge", "(1e300)"), ("blank", "")):
        add("cont.cli.thicknessFactors.%s" % cls, None, ["-thicknessFactors", value], ["thicknessFactors"])
    for cls, value in (("short", "(1 2)"), ("long", "(1 2 3 4)"), ("nan", "(nan 0 0)"), ("inf", "(inf 0 0)"),
                       ("words", "(a b c)"), ("huge", "(1e300 0 0)"), ("blank", "")):
        add("cont.cli.probe.%s" % cls, None, ["-probe", value, "-probeU", "20"], ["probe"])
    add("cont.cli.probe.noProbeU", None, ["-probe", "(13 -39 -10)"], ["probeU"])
    for cls, value in (("nan", "nan"), ("inf", "inf"), ("negative", "-20"), ("word", "fast"), ("huge", "1e300"),
                       ("blank", "")):
        add("cont.cli.probeU.%s" % cls, None, ["-probe", "(13 -39 -10)", "-probeU", value], ["probeU"])
    add("cont.cli.probeU.withoutProbe", None, ["-probeU", "20"], ["probeU", "probe"])
    add("cont.cli.unknownOption", None, ["-fast"], ["fast"])
    add("cont.cli.extraArgument", None, ["stray"], ["stray", "arguments"])
    return cases


# ---------------------------------------------------------------------------------------
# shellSimpleFoam (the coupled solver): system/shellCoupling, constant/dynamicMeshDict,
# 0/pointDisplacement, the shellForces function object, the states; on a copy of the
# meshed shellForcesCase (about 1.5 s for the 20 iterations of the baseline)

BASE_COUPLING = [
    ("accelerator", "aitken"), ("initialRelaxation", "0.5"), ("maxColumns", "8"), ("fixedPointTolerance", "0.05"),
    ("loadIncrements", "5"), ("minimiser", "newton"), ("couplingInterval", "5"), ("firstCoupling", "5"),
    ("maxCouplings", "3"), ("maxIterations", "20"),
]

BASE_DYNAMIC = [
    ("dynamicFvMesh", "dynamicMotionSolverFvMesh"), ("motionSolverLibs", '("libfvMotionSolvers.so")'),
    ("motionSolver", "displacementLaplacian"),
    ("displacementLaplacianCoeffs", [("diffusivity", "quadratic inverseDistance (shell shell_slave)")]),
]

BASE_POINT_DISPLACEMENT = [
    ("dimensions", "[0 1 0 0 0 0 0]"), ("internalField", "uniform (0 0 0)"),
    ("boundaryField", [('"shell.*"', [("type", "fixedValue"), ("value", "uniform (0 0 0)")]),
                       ('"(inlet|outlet|sides)"', [("type", "fixedValue"), ("value", "uniform (0 0 0)")])]),
]


def simple_foam_case(directory, mesh, props=None, coupling=None, dynamic=None, displacement=None, forces=None):
    """The meshed shellForcesCase with the coupled solver's files (polyMesh linked: the
    solver writes its moved points into the time folders, never into constant/)."""
    forces_case_dir(directory, mesh, copy_entries(BASE_FORCES) if forces is None else forces,
                    forces_properties(mesh) if props is None else props)
    write(os.path.join(directory, "system", "shellCoupling"),
          HEADER % "shellCoupling" + render(BASE_COUPLING if coupling is None else coupling))
    write(os.path.join(directory, "constant", "dynamicMeshDict"),
          HEADER % "dynamicMeshDict" + render(BASE_DYNAMIC if dynamic is None else dynamic))
    write(os.path.join(directory, "0", "pointDisplacement"),
          (HEADER % "pointDisplacement").replace("dictionary", "pointVectorField")
          + render(BASE_POINT_DISPLACEMENT if displacement is None else displacement))
    # the mesh motion's solver
    path = os.path.join(directory, "system", "fvSolution")
    with open(path) as f:
        text = f.read()
    text = text.replace("solvers\n{", "solvers\n{\n    cellDisplacement { solver GAMG; smoother GaussSeidel; "
                        "tolerance 1e-8; relTol 0; }\n", 1)
    write(path, text)


def replace_in(rel, pattern, replacement):
    def setup(d):
        path = os.path.join(d, rel)
        with open(path) as f:
            text = f.read()
        new, n = re.subn(pattern, replacement, text, count=1, flags=re.M)
        if n != 1:
            raise RuntimeError("fuzz: /%s/ not in %s" % (pattern, path))
        write(path, new)
    return setup


def simple_foam_cases():
    """(name, file mutated: 'coupling' | 'dynamic' | 'displacement' | None, mutation, expect, setup)"""
    cases = []

    def add(name, which, mutation, expect, setup=None):
        if which == "dynamic":
            expect = expect + ["dynamicMeshDict"]   # OpenFOAM's motion solver names the file
        cases.append((name, which, mutation, expect, setup))

    for key in ("initialRelaxation", "fixedPointTolerance"):
        for cls, mut in value_mutations((key,), NUMBER_CLASSES + POSITIVE_CLASSES):
            add("sf.coupling.%s.%s" % (key, cls), "coupling", mut, [key])
    for key in ("maxColumns", "loadIncrements", "couplingInterval", "firstCoupling", "maxCouplings", "maxIterations"):
        for cls, mut in value_mutations((key,), NUMBER_CLASSES[:6] + LABEL_CLASSES):
            add("sf.coupling.%s.%s" % (key, cls), "coupling", mut, [key])
    for key, words in (("accelerator", ("Aitken", "iqn", "3", "(aitken)")), ("minimiser", ("bfgs", "Newton", "1"))):
        add("sf.coupling.%s.missing" % key, "coupling", m_delete((key,)), [key])
        for v in words:
            add("sf.coupling.%s=%s" % (key, v), "coupling", m_set((key,), v), [key])
    add("sf.coupling.initialRelaxation.aboveOne", "coupling", m_set(("initialRelaxation",), "1.5"),
        ["initialRelaxation"])
    add("sf.coupling.firstCoupling.aboveMaxIterations", "coupling", m_set(("firstCoupling",), "50"),
        ["firstCoupling", "maxIterations"])
    add("sf.coupling.loadIncrements.aboveCap", "coupling", m_set(("loadIncrements",), "100000"), ["loadIncrements"])
    add("sf.coupling.fixedPointTolerance.aboveTen", "coupling", m_set(("fixedPointTolerance",), "100"),
        ["fixedPointTolerance"])
    # (no unknown-entry case: shellCoupling #includes system/velocityLoop, whose entries it does not read)
    add("sf.coupling.missingFile", None, None, ["shellCoupling"],
        lambda d: os.remove(os.path.join(d, "system", "shellCoupling")))
    add("sf.coupling.emptyFile", None, None, ["accelerator", "shellCoupling"],
        lambda d: write(os.path.join(d, "system", "shellCoupling"), HEADER % "shellCoupling"))

    # The mesh motion
    add("sf.dynamic.missingFile", None, None, ["dynamicMeshDict"],
        lambda d: os.remove(os.path.join(d, "constant", "dynamicMeshDict")))
    add("sf.dynamic.static", "dynamic", m_set(("dynamicFvMesh",), "staticFvMesh"),
        ["dynamicFvMesh", "staticFvMesh", "displacement motion solver"])
    add("sf.dynamic.unknownMesh", "dynamic", m_set(("dynamicFvMesh",), "wobblyFvMesh"), ["wobblyFvMesh"])
    add("sf.dynamic.unknownSolver", "dynamic", m_set(("motionSolver",), "teleport"), ["teleport"])
    add("sf.dynamic.velocitySolver", "dynamic", m_set(("motionSolver",), "velocityLaplacian"),
        ["velocityLaplacian", "displacement motion solver", "pointMotionU", "cellMotionU"])
    add("sf.dynamic.solverMissing", "dynamic", m_delete(("motionSolver",)), ["motionSolver"])
    add("sf.dynamic.coeffsMissing", "dynamic", m_delete(("displacementLaplacianCoeffs",)),
        ["displacementLaplacianCoeffs"])
    add("sf.dynamic.diffusivityUnknown", "dynamic",
        m_set(("displacementLaplacianCoeffs", "diffusivity"), "magic"), ["magic", "diffusivity"])
    add("sf.dynamic.diffusivityPatch", "dynamic",
        m_set(("displacementLaplacianCoeffs", "diffusivity"), "inverseDistance (wing)"), ["wing"])
    add("sf.pointDisplacement.missingFile", None, None, ["pointDisplacement"],
        lambda d: os.remove(os.path.join(d, "0", "pointDisplacement")))
    add("sf.pointDisplacement.sheetSlip", "displacement",
        m_set(("boundaryField", '"shell.*"'), [("type", "slip")]), ["pointDisplacement", "fixedValue"])
    add("sf.pointDisplacement.sheetMissing", "displacement", m_delete(("boundaryField", '"shell.*"')),
        ["pointDisplacement", "shell"])
    add("sf.pointDisplacement.typeUnknown", "displacement",
        m_set(("boundaryField", '"shell.*"'), [("type", "glue")]), ["glue"])
    add("sf.pointDisplacement.dimensions", "displacement", m_set(("dimensions",), "[0 0 0 0 0 0 0]"),
        ["dimensions", "pointDisplacement"])

    # The function object and the states
    add("sf.controlDict.noShellForces", None, None, ["shellForces"],
        replace_in("system/controlDict", r'^\s*#include "shellForcesDict"\s*$', ""))
    add("sf.controlDict.twoShellForces", None, None, ["shellForces"],
        replace_in("system/controlDict", r'^(\s*#include "shellForcesDict"\s*)$',
                   '\\1\n    second { $shellForces; }'))
    add("sf.shellState.missing", None, None, ["shellState"],
        lambda d: os.remove(os.path.join(d, "constant", "shellState")))
    for cls, value in (("short", "(1 2)"), ("nan", "(nan 0 0)"), ("huge", "(1e300 0 0)")):
        add("sf.shellState.%s" % cls, None, None, ["q", "shellState"],
            lambda d, value=value: write(os.path.join(d, "constant", "shellState"),
                                         HEADER % "shellState" + "q %s;\n" % value))
        add("sf.shellMeshState.%s" % cls, None, None, ["q", "shellMeshState"],
            lambda d, value=value: write(os.path.join(d, "constant", "shellMeshState"),
                                         HEADER % "shellMeshState" + "q %s;\n" % value))
    add("sf.snappyHexMeshDict.missing", None, None, ["snappyHexMeshDict"],
        lambda d: os.remove(os.path.join(d, "system", "snappyHexMeshDict")))
    add("sf.snappyHexMeshDict.noQuality", None, None, ["meshQualityControls"],
        replace_in("system/snappyHexMeshDict", r"^meshQualityControls\b", "meshQualityControlz"))
    return cases


# ---------------------------------------------------------------------------------------
# Running

# (the banner's "trapFpe: Floating point exception trapping enabled" is not one)
CRASH = re.compile(r"Segmentation fault|terminate called|Aborted|core dumped|printStack|"
                   r"sigSegv::sigHandler|sigFpe::sigHandler|Floating point exception(?! trapping)|"
                   r"std::bad_alloc|what\(\):|Assertion .* failed|CGAL ERROR", re.I)
# argList's own usage errors (unknown option, missing value) are not FOAM FATAL
ARGLIST_ERROR = re.compile(r"^(Error|Usage):|unknown option|Invalid option|expected .* argument|"
                           r"expected \d+ arguments?|Wrong number of arguments", re.I | re.M)


def write(path, text):
    with open(path, "w") as f:
        f.write(text)


def shell_case(directory, props, state=BASE_STATE, control=CONTROL_DICT):
    os.makedirs(os.path.join(directory, "constant"))
    os.makedirs(os.path.join(directory, "system"))
    write(os.path.join(directory, "system", "controlDict"), HEADER % "controlDict" + control)
    write(os.path.join(directory, "constant", "shellProperties"), HEADER % "shellProperties" + render(props))
    write(os.path.join(directory, "constant", "shellState"), HEADER % "shellState" + "q %s;\n" % state)


def zero_forces(directory):
    """A zero load with one value per coordinate of the case's state (3 when unreadable)."""
    try:
        with open(os.path.join(directory, "constant", "shellState")) as f:
            n = len(re.search(r"\bq\s*\(([^)]*)\)", f.read()).group(1).split())
    except (OSError, AttributeError):
        n = 3
    return "(%s)" % " ".join(["0"] * n)


def tool_command(tool, apps, directory, extra):
    if tool == "shellSurface":
        return [os.path.join(apps, tool), "-case", directory] + (extra or [])
    if tool == "shellStep":
        # extra None: the default load (a cli case gives every option itself)
        base = ["-forces", zero_forces(directory)] if extra is None else []
        return [os.path.join(apps, tool), "-case", directory, "-noUpdate",
                "-output", os.path.join(directory, "step.json")] + base + (extra or [])
    if tool == "shellEquilibria":
        return [os.path.join(apps, tool), "-case", directory, "-noPlot"] + (extra or [])
    if tool in ("shellContinuation", "shellSimpleFoam"):
        return [os.path.join(apps, tool), "-case", directory] + (extra or [])
    raise ValueError(tool)


def classify(rc, out, expect, timed_out):
    """named | unnamed | crash | hang | result"""
    if timed_out:
        return "hang"
    if rc < 0 or rc >= 128 or CRASH.search(out):
        return "crash"
    if rc == 0:
        return "result"
    fatal = out.find("FOAM FATAL")
    text = out[fatal:] if fatal >= 0 else (out if ARGLIST_ERROR.search(out) else "")
    for word in expect:
        if re.search(r"(?<![A-Za-z0-9])" + re.escape(word) + r"(?![A-Za-z0-9])", text):
            return "named"
    return "unnamed"


def run_one(command, cwd, timeout, env):
    t0 = time.time()
    try:
        p = subprocess.run(command, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                           timeout=timeout, env=env)
        return p.returncode, p.stdout.decode("utf-8", "replace"), False, time.time() - t0
    except subprocess.TimeoutExpired as e:
        out = (e.stdout or b"").decode("utf-8", "replace")
        return -9, out, True, time.time() - t0


class Case:
    def __init__(self, name, kind, tool, expect, prepare, extra=None, baseline=False):
        self.name, self.kind, self.tool, self.expect = name, kind, tool, expect
        self.prepare, self.extra, self.baseline = prepare, extra, baseline

    @property
    def klass(self):
        """The class a case is counted in: props.<key>, forces.<key>, cli.<tool>, edge, pair."""
        if self.kind in ("edge", "pair", "baseline"):
            return self.kind
        parts = self.name.split("@")[0].split(".")
        return ".".join(parts[:2])


def forces_case_dir(directory, mesh, forces_entries, props):
    """A copy of the meshed shellForcesCase (polyMesh linked) with the given entries."""
    for sub in ("0", "system", "constant"):
        os.makedirs(os.path.join(directory, sub))
    for name in os.listdir(os.path.join(mesh, "0")):
        shutil.copy(os.path.join(mesh, "0", name), os.path.join(directory, "0", name))
    for name in os.listdir(os.path.join(mesh, "system")):
        src = os.path.join(mesh, "system", name)
        if os.path.isfile(src):
            shutil.copy(src, os.path.join(directory, "system", name))
    for name in os.listdir(os.path.join(mesh, "constant")):
        src = os.path.join(mesh, "constant", name)
        if name == "polyMesh":
            os.symlink(os.path.abspath(src), os.path.join(directory, "constant", name))
        elif os.path.isfile(src):
            shutil.copy(src, os.path.join(directory, "constant", name))
    # Three iterations: the baseline gives a (not converged) result, fast
    cd = os.path.join(directory, "system", "controlDict")
    with open(cd) as f:
        text = f.read()
    text = re.sub(r"\nendTime\s+\d+;", "\nendTime         3;", text)
    write(cd, text)
    write(os.path.join(directory, "system", "shellForcesDict"),
          HEADER % "shellForcesDict" + render([("shellForces", forces_entries)]))
    if props is not None:
        write(os.path.join(directory, "constant", "shellProperties"),
              HEADER % "shellProperties" + render(props))


def forces_properties(mesh):
    """The meshed case's own shellProperties as entries (its planform, natural shape, state)."""
    props = copy_entries(BASE_PROPERTIES)
    m_set(("planform", "Lx"), "0.1")(props)
    m_set(("naturalShape", "h1"), "15.625")(props)
    m_set(("stiffness", "D11"), "3.82")(props)
    m_set(("surface", "ny"), "20")(props)
    return props


def build_cases(args):
    cases = []
    # Baselines: the unmutated inputs give a result with every tool
    for tool in MODEL_TOOLS:
        cases.append(Case("baseline." + tool, "baseline", tool, [],
                          lambda d: shell_case(d, copy_entries(BASE_PROPERTIES)), baseline=True))
    cases.append(Case("baseline.shellForces", "baseline", "shellForces", [],
                      ("forces", copy_entries(BASE_FORCES), None), baseline=True))
    # ... with the root's switches and a Legendre factor (more coordinates, so longer states)
    for variant, mutation, state in VARIANTS:
        for tool in MODEL_TOOLS:
            def prepare(d, mutation=mutation, state=state):
                props = copy_entries(BASE_PROPERTIES)
                mutation(props)
                shell_case(d, props, state=state)
            cases.append(Case("baseline.%s@%s" % (variant, tool), "baseline", tool, [], prepare, baseline=True))
    # ... the other studies of shellEquilibria, shellContinuation, shellSimpleFoam
    for study, extra in (("loadDirection", ["-loadDirection", "(1 0 0)", "-lambdaMax", "0.1", "-nLoads", "11",
                                            "-lambda", "0.05"]),
                         ("allEquilibria", ["-allEquilibria", "(0 0.05)"]), ("unloadedStates", ["-unloadedStates"])):
        cases.append(Case("baseline.shellEquilibria.%s" % study, "baseline", "shellEquilibria", [],
                          lambda d: shell_case(d, copy_entries(BASE_PROPERTIES)), extra, baseline=True))
    for study, extra in (("study", []), ("probe", ["-probe", "(13 -39 -10)", "-probeU", "20"]),
                         ("thicknessFactors", ["-thicknessFactors", "(0.9 1)"])):
        cases.append(Case("baseline.shellContinuation.%s" % study, "baseline", "shellContinuation", [],
                          lambda d: continuation_case(d), extra, baseline=True))
    cases.append(Case("baseline.shellSimpleFoam", "baseline", "shellSimpleFoam", [],
                      lambda d: simple_foam_case(d, args.mesh), baseline=True))

    # shellSimpleFoam at the limits its reader now enforces (each inclusive), with the
    # diffusivity's patches as a regular expression: still a result
    def limits_case(d):
        coupling, dynamic = copy_entries(BASE_COUPLING), copy_entries(BASE_DYNAMIC)
        m_set(("fixedPointTolerance",), "10")(coupling)
        m_set(("firstCoupling",), "19")(coupling)   # maxIterations 20: one update, at iteration 20
        m_set(("displacementLaplacianCoeffs", "diffusivity"), 'quadratic inverseDistance ("shell.*")')(dynamic)
        simple_foam_case(d, args.mesh, coupling=coupling, dynamic=dynamic)
    cases.append(Case("baseline.shellSimpleFoam.limits", "baseline", "shellSimpleFoam", [], limits_case,
                      baseline=True))

    for name, mutation, expect, tools in properties_cases():
        for tool in tools:
            if tool == "shellForces":
                props = forces_properties(args.mesh)
                mutation(props)
                cases.append(Case(name + "@" + tool, "properties", tool, expect,
                                  ("forces", copy_entries(BASE_FORCES), props)))
            else:
                def prepare(d, mutation=mutation):
                    props = copy_entries(BASE_PROPERTIES)
                    mutation(props)
                    shell_case(d, props)
                cases.append(Case(name + "@" + tool, "properties", tool, expect, prepare))
    # A sample of the model mutations through shellForces as well (it reads the same model)
    rng = random.Random(args.seed)
    model = [c for c in properties_cases() if c[3] == MODEL_TOOLS]
    for name, mutation, expect, _ in rng.sample(model, min(15, len(model))):
        props = forces_properties(args.mesh)
        mutation(props)
        cases.append(Case(name + "@shellForces", "properties", "shellForces", expect,
                          ("forces", copy_entries(BASE_FORCES), props)))

    for name, mutation, expect in forces_cases():
        entries = copy_entries(BASE_FORCES)
        mutation(entries)
        cases.append(Case(name, "forces", "shellForces", expect, ("forces", entries, None)))

    # shellContinuation: its own inputs, and a sample of the model's mutations
    for name, mutation, extra, expect, setup in continuation_cases():
        def prepare(d, mutation=mutation, setup=setup):
            study = copy_entries(BASE_CONTINUATION)
            if mutation:
                mutation(study)
            continuation_case(d, study=study)
            if setup:
                setup(d)
        cases.append(Case(name, "continuation", "shellContinuation", expect, prepare, extra))
    for name, mutation, expect, _ in rng.sample(model, min(20, len(model))):
        def prepare(d, mutation=mutation):
            props = continuation_properties()
            mutation(props)
            continuation_case(d, props=props)
        cases.append(Case(name + "@shellContinuation", "properties", "shellContinuation", expect, prepare))

    # shellSimpleFoam: its own inputs, the surface's (it reads them as shellForces does),
    # and samples of the model's and the function object's mutations
    for name, which, mutation, expect, setup in simple_foam_cases():
        def prepare(d, which=which, mutation=mutation, setup=setup):
            files = dict(coupling=copy_entries(BASE_COUPLING), dynamic=copy_entries(BASE_DYNAMIC),
                         displacement=copy_entries(BASE_POINT_DISPLACEMENT))
            if which:
                mutation(files[which])
            simple_foam_case(d, args.mesh, **files)
            if setup:
                setup(d)
        cases.append(Case(name, "simpleFoam", "shellSimpleFoam", expect, prepare))
    surface = [c for c in properties_cases() if "shellForces" in c[3]]
    for name, mutation, expect, _ in surface + rng.sample(model, min(20, len(model))):
        def prepare(d, mutation=mutation):
            props = forces_properties(args.mesh)
            mutation(props)
            simple_foam_case(d, args.mesh, props=props)
        cases.append(Case(name + "@shellSimpleFoam", "properties", "shellSimpleFoam", expect, prepare))
    for name, mutation, expect in rng.sample(forces_cases(), 12):
        def prepare(d, mutation=mutation):
            entries = copy_entries(BASE_FORCES)
            mutation(entries)
            simple_foam_case(d, args.mesh, forces=entries)
        cases.append(Case(name + "@shellSimpleFoam", "forces", "shellSimpleFoam", expect, prepare))

    # Edges: every bounded magnitude at its limit (shellModelDictionary.H, "Ranges"): a
    # valid input, which may give a result or a named error, never a crash or a hang
    edges = [(("planform", "Lx"), "1e3"), (("planform", "Ly"), "1e3"), (("naturalShape", "h1"), "1e6"),
             (("naturalShape", "h2"), "-1e6"), (("stiffness", "A11"), "1e20"), (("stiffness", "D11"), "1e20"),
             (("stiffness", "D11"), "1e-20"), (("stiffness", "gamma"), "1e6"), (("stiffness", "beta"), "1e6"),
             (("kinematics", "q1", "coefficient"), "1e6"), (("kinematics", "q4", "coefficient"), "-1e-6"),
             (("kinematics", "q3", "xPower"), "30"), (("kinematics", "q4", "yPower"), "30"),
             (("membrane", "airyOrder"), "30"), (("membrane", "airyOrder"), "0")]
    for path, value in edges:
        for tool in MODEL_TOOLS:
            def prepare(d, path=path, value=value):
                props = copy_entries(BASE_PROPERTIES)
                m_set(path, value)(props)
                shell_case(d, props)
            cases.append(Case("edge.%s=%s@%s" % (path[-1] if path[-1] != "coefficient" else path[-2] + "c",
                                                 value, tool), "edge", tool, [path[-1]], prepare))
    # ... and the root's stiffnesses at their limits, with the switches' longer state
    for key, value in (("rotationalStiffness", "1e15"), ("rotationalStiffness", "1e-300"),
                       ("rootDisplacementStiffness", "1e15"), ("rootDisplacementStiffness", "1e-300"),
                       ("rootSlopeStiffness", "1e15"), ("rootSlopeStiffness", "1e-300")):
        sub = "support" if key == "rotationalStiffness" else "clamp"
        for tool in MODEL_TOOLS:
            def prepare(d, sub=sub, key=key, value=value):
                props = copy_entries(BASE_PROPERTIES)
                VARIANTS[0][1](props)
                m_set((sub, key), value)(props)
                shell_case(d, props, state=VARIANTS[0][2])
            cases.append(Case("edge.%s=%s@%s" % (key, value, tool), "edge", tool, [key], prepare))
    for value in ("1e8", "-1e8"):
        for tool in ("shellSurface", "shellStep"):
            cases.append(Case("edge.state=%s@%s" % (value, tool), "edge", tool, ["q", "shellState"],
                              lambda d, value=value: shell_case(d, copy_entries(BASE_PROPERTIES),
                                                                state="(%s 0 0)" % value)))

    for name, tool, extra, expect, setup in cli_cases():
        def prepare(d, setup=setup):
            props = copy_entries(BASE_PROPERTIES)
            shell_case(d, props)
            if setup:
                setup(d)
        cases.append(Case(name, "cli", tool, expect, prepare, extra))

    # Random pairs of model mutations (two faults at once: either may be named)
    pairs = [c for c in properties_cases() if c[3] == MODEL_TOOLS]
    for k in range(args.pairs):
        (n1, m1, e1, _), (n2, m2, e2, _) = rng.sample(pairs, 2)
        tool = MODEL_TOOLS[k % 3]

        def prepare(d, m1=m1, m2=m2):
            props = copy_entries(BASE_PROPERTIES)
            for m in (m1, m2):
                try:
                    m(props)
                except KeyError:
                    pass   # the other removed what this one changes
            shell_case(d, props)
        name = "pair.%s+%s@%s" % (n1.split(".", 1)[1], n2.split(".", 1)[1], tool)
        if name not in {c.name for c in cases}:
            cases.append(Case(name, "pair", tool, e1 + e2, prepare))
    return cases


# Problems found in files this fuzz's owner does not own (apps/shellStep,
# apps/shellEquilibria, src/shell): reported in docs/reliability.md, run by the full fuzz
# (printed as OPEN, not counted as failures unless --strict), left out of the quick ctest.
KNOWN_OPEN = {
    # (the nine found on 2026-12-16 in shellEquilibria and shellStep are fixed, and so are the
    # six found the same day in apps/shellSimpleFoam: see ALWAYS_QUICK)
}


# Cases of each kind in the quick subset (plus the 4 baselines: 60 in all)
QUICK_QUOTA = {"properties": 20, "forces": 10, "cli": 14, "edge": 4, "pair": 4, "continuation": 10,
               "simpleFoam": 6}


# Cases that found a fault since fixed (each failed before its fix): always in the quick subset
ALWAYS_QUICK = (
    "cli.shellEquilibria.lambdaMax.nan",                  # floating point exception in argList's reader
    "cli.shellEquilibria.lambdaMax.huge",                 # floating point exception in the sweep
    "cli.shellEquilibria.nLoads.huge",                    # 1e9 sweep points: no end
    "cli.shellEquilibria.allEquilibria.tooMany",          # 2000 homotopies: no end
    "cli.shellEquilibria.lambdaMax.withoutLoadDirection",  # ignored: the tip-load study's result
    "cli.shellEquilibria.studies.allAndUnloaded",         # one study ignored
    "cont.store.sampleNotObject",                         # std::terminate (nlohmann type_error)
    "cont.store.sample.drag.huge",                        # floating point exception
    "cont.store.missingFile",                             # -store of no file: a study of no solves
    "cont.meshKey.unknown",                               # a key of no solve: a study of no solves
    "cont.cli.probeU.nan",                                # floating point exception
    "cont.Umax.huge",                                     # floating point exception
    "props.support.unknownEntry@shellEquilibria",         # an unknown entry of support {} ignored
    "sf.coupling.fixedPointTolerance.huge",               # 1e300: the first update 'converged'
    "sf.coupling.fixedPointTolerance.aboveTen",           # 100 (the driver's bound 10): a result
    "sf.coupling.firstCoupling.aboveMaxIterations",       # no shell update at all, exit 0
    "sf.coupling.loadIncrements.aboveCap",                # the step failed later, no key named
    "sf.dynamic.diffusivityPatch",                        # inverseDistance (wing) ignored: a result
    "sf.pointDisplacement.dimensions",                    # [0 0 0 0 0 0 0] accepted: a result
)


def quick_subset(cases, seed):
    """Every baseline and ALWAYS_QUICK case, then per kind (QUICK_QUOTA) a sample round-robin
    over its classes (props.<key>, forces.<key>, cli.<tool>, ...) and tools, in a seeded order."""
    rng = random.Random(seed)
    chosen = [c for c in cases if c.baseline or c.name in ALWAYS_QUICK]
    missing = set(ALWAYS_QUICK) - {c.name for c in chosen}
    if missing:
        raise RuntimeError("fuzz: ALWAYS_QUICK names no case " + ", ".join(sorted(missing)))
    for kind, quota in QUICK_QUOTA.items():
        byClass = {}
        for c in cases:
            if c.kind == kind and c.name not in KNOWN_OPEN and c.name not in ALWAYS_QUICK:
                key = (c.klass, c.tool) if kind != "cli" else (c.name.split(".")[2], c.tool)
                byClass.setdefault(key, []).append(c)
        groups = [sorted(byClass[k], key=lambda c: c.name) for k in sorted(byClass)]
        for g in groups:
            rng.shuffle(g)
        rng.shuffle(groups)
        taken, i = 0, 0
        while taken < quota and any(groups):
            g = groups[i % len(groups)]
            if g:
                chosen.append(g.pop())
                taken += 1
            i += 1
    return chosen


def execute(case, args, env):
    directory = os.path.join(args.work, re.sub(r"[^A-Za-z0-9_.@+-]", "_", case.name))
    shutil.rmtree(directory, ignore_errors=True)
    if case.tool == "shellForces":
        if not args.mesh:
            return dict(name=case.name, tool=case.tool, outcome="skipped", seconds=0,
                        detail="no --mesh given")
        _, entries, props = case.prepare
        forces_case_dir(directory, args.mesh, entries, props)
        command = ["simpleFoam", "-case", directory]
    elif case.tool == "shellSimpleFoam" and not args.mesh:
        return dict(name=case.name, tool=case.tool, outcome="skipped", seconds=0, detail="no --mesh given")
    else:
        os.makedirs(os.path.dirname(directory), exist_ok=True)
        case.prepare(directory)
        command = tool_command(case.tool, args.apps, directory, case.extra)
    env = dict(env, PWD=directory)   # OpenFOAM warns when PWD is not the cwd
    rc, out, timed_out, seconds = run_one(command, directory, args.timeout, env)
    write(os.path.join(directory, "log.fuzz"), " ".join(command) + "\n" + out)
    if case.baseline:
        outcome = "result" if rc == 0 and not timed_out else classify(rc, out, ["?"], timed_out)
        ok = outcome == "result"
    elif case.kind == "edge":
        # A valid input: a result, or a clean error (the model's own, e.g. "no stable
        # equilibrium", "self-intersects", need not name a key), never a crash or a hang
        outcome = classify(rc, out, case.expect, timed_out)
        ok = outcome in ("result", "named", "unnamed")
    else:
        outcome = classify(rc, out, case.expect, timed_out)
        ok = outcome == "named"
    fatal = out.find("FOAM FATAL")
    detail = out[fatal:fatal + 400] if fatal >= 0 else out[-400:]
    known = None
    if not ok and case.name in KNOWN_OPEN:
        known = KNOWN_OPEN[case.name]
        ok = not args.strict
    return dict(name=case.name, tool=case.tool, klass=case.klass, outcome=outcome, ok=ok, rc=rc,
                known=known,
                seconds=round(seconds, 3), expect=case.expect, detail=" ".join(detail.split()),
                log=os.path.join(directory, "log.fuzz"))


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--apps", required=True, help="folder of shellSurface, shellStep, shellEquilibria")
    ap.add_argument("--work", required=True)
    ap.add_argument("--mesh", help="a meshed shellForcesCase (shellForces.mesh fixture)")
    ap.add_argument("--subset", choices=("quick", "full"), default="quick")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--seed", type=int, default=SEED)
    ap.add_argument("--pairs", type=int, default=60, help="random pairs of model mutations")
    ap.add_argument("--timeout", type=float, default=30)
    ap.add_argument("--list", action="store_true")
    ap.add_argument("--only", help="run the cases whose name contains this")
    ap.add_argument("--report", help="write every outcome to this JSON file")
    ap.add_argument("--strict", action="store_true", help="count the KNOWN_OPEN cases as failures")
    args = ap.parse_args()
    args.work = os.path.abspath(args.work)
    args.apps = os.path.abspath(args.apps)
    if args.mesh:
        args.mesh = os.path.abspath(args.mesh)

    cases = build_cases(args)
    names = [c.name for c in cases]
    if len(names) != len(set(names)):
        dup = sorted({n for n in names if names.count(n) > 1})
        sys.exit("fuzz: duplicate case names " + ", ".join(dup))
    if args.only:
        cases = [c for c in cases if args.only in c.name]
    elif args.subset == "quick":
        cases = quick_subset(cases, args.seed)
    if args.list:
        for c in cases:
            print(c.name, c.tool, c.expect)
        print("%d cases" % len(cases))
        return 0

    env = dict(os.environ)
    env.setdefault("WM_PROJECT_DIR", "/usr/share/openfoam")
    env["FOAM_SIGFPE"] = "true"   # a floating point exception is a crash, not a NaN
    os.makedirs(args.work, exist_ok=True)
    t0 = time.time()
    def guarded(case):
        try:
            return execute(case, args, env)
        except Exception as e:   # a bug of the fuzzer is a failure too, with its case
            return dict(name=case.name, tool=case.tool, klass=case.klass, outcome="fuzzError",
                        ok=False, detail="%s: %s" % (type(e).__name__, e))

    with ThreadPoolExecutor(max_workers=args.jobs) as pool:
        results = list(pool.map(guarded, cases))
    wall = time.time() - t0

    counts = {}
    for r in results:
        counts.setdefault(r["outcome"], 0)
        counts[r["outcome"]] += 1
    bad = [r for r in results if not r.get("ok")]
    for r in results:
        if r.get("known"):
            print("OPEN %-60s %-16s %-8s %s" % (r["name"], r["tool"], r["outcome"], r["known"]))
    for r in bad:
        print("FAIL %-60s %-16s %-8s expected %s\n     %s\n     log %s"
              % (r["name"], r["tool"], r["outcome"], r.get("expect"), r.get("detail", "")[:300],
                 r.get("log", "")))
    byTool = {}
    for r in results:
        t = byTool.setdefault(r["tool"], {})
        t[r["outcome"]] = t.get(r["outcome"], 0) + 1
    byClass = {}
    for r in results:
        k = byClass.setdefault(r.get("klass", "?"), {})
        k[r["outcome"]] = k.get(r["outcome"], 0) + 1
    print("fuzz (%s, seed %d): %d cases in %.1f s: %s; %d open (not owned), %d failures" % (
        args.subset if not args.only else "only " + args.only, args.seed, len(results), wall,
        ", ".join("%s %d" % kv for kv in sorted(counts.items())),
        sum(1 for r in results if r.get("known")), len(bad)))
    for tool in sorted(byTool):
        print("    %-16s %s" % (tool, ", ".join("%s %d" % kv for kv in sorted(byTool[tool].items()))))
    if args.report:
        with open(args.report, "w") as f:
            json.dump(dict(seed=args.seed, subset=args.subset, seconds=wall, counts=counts,
                           byTool=byTool, byClass=byClass, results=results), f, indent=1)
    print("fuzz: %s" % ("OK" if not bad else "FAILED (%d)" % len(bad)))
    return 0 if not bad else 1


if __name__ == "__main__":
    sys.exit(main())
