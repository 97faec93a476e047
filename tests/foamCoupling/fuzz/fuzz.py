#!/usr/bin/python3
# Fuzz of the C++ tools' inputs: mutated constant/shellProperties, mutated shellForces
# entries of controlDict, bad command-line options of shellSurface, shellStep and
# shellEquilibria. Every mutated input must end in an error that names the key, the option
# or the file (OpenFOAM's FOAM FATAL (IO) ERROR, or argList's usage error for an unknown
# option), never a crash (signal, std::terminate, uncaught exception), a hang (timeout) or
# a result (exit 0). Deterministic: the cases are enumerated, then shuffled and sampled with
# a fixed seed. docs/reliability.md ("C++ tools: inputs tried") has the measured run.
# SPDX-License-Identifier: GPL-3.0-or-later
#
#   fuzz.py --apps build/apps --work DIR [--mesh DIR] [--subset quick|full] [--jobs 2]
#           [--seed 1912] [--timeout 30] [--list] [--only NAME] [--report FILE.json]
#
# --mesh: a meshed shellForcesCase (the ctest fixture shellForcesMesh writes
# <build>/tests/foamCoupling/shellForces/mesh); without it the shellForces cases are not
# run and the run fails (unless no shellForces case is selected).
# --subset quick: a stratified sample of 60 cases (QUICK_QUOTA per kind, round-robin over
# classes and tools) for the ctest; full: all of them. Exit status 0 only when every case ended in a named error and
# every baseline (unmutated input) gave a result.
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


def tool_command(tool, apps, directory, extra):
    if tool == "shellSurface":
        return [os.path.join(apps, tool), "-case", directory] + (extra or [])
    if tool == "shellStep":
        # extra None: the default load (a cli case gives every option itself)
        base = ["-forces", "(0 0 0)"] if extra is None else []
        return [os.path.join(apps, tool), "-case", directory, "-noUpdate",
                "-output", os.path.join(directory, "step.json")] + base + (extra or [])
    if tool == "shellEquilibria":
        return [os.path.join(apps, tool), "-case", directory, "-noPlot"] + (extra or [])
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
    # none: the nine found on 2026-12-16 (shellEquilibria lastLoad 1e300, shellStep -forces 1e300,
    # -loadIncrements ten/2.5/1e9, -snapDistance anything, -output /proc/nope) are fixed
}


# Cases of each kind in the quick subset (plus the 4 baselines: 60 in all)
QUICK_QUOTA = {"properties": 24, "forces": 12, "cli": 12, "edge": 4, "pair": 4}


def quick_subset(cases, seed):
    """Every baseline, then per kind (QUICK_QUOTA) a sample round-robin over its classes
    (props.<key>, forces.<key>, cli.<tool>, ...) and tools, in a seeded order."""
    rng = random.Random(seed)
    chosen = [c for c in cases if c.baseline]
    for kind, quota in QUICK_QUOTA.items():
        byClass = {}
        for c in cases:
            if c.kind == kind and c.name not in KNOWN_OPEN:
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
