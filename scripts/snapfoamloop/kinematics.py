# SPDX-License-Identifier: GPL-3.0-or-later
"""The shell's kinematics terms in Python, as the C++ model has them
(src/shell/model/Kinematics.hpp): w = sum_j q_j c_j x^a y^b P_n(2x/Lx - 1) P_m(2y/Ly),
the Legendre factors optional (xLegendre n, yLegendre m; absent: the monomial),
then the root's coordinates the switches add (phi x, qc y^2/2, qs x y^2/2; see
coordinates.ROOT_COORDINATES). One evaluation for every script that needs w
from q (figures, tip rotation, the ansatz study), so that none assumes
monomials or three coordinates."""
import math
from collections import namedtuple

import numpy as np
from numpy.polynomial import legendre as npleg

from . import foamdict

Term = namedtuple("Term", "name a b c n m")
Term.__new__.__defaults__ = (0, 0)

# the terms Kinematics::withRoot appends, by the coordinate's name
ROOT_TERMS = {"phi": (1, 0, 1.0), "qc": (0, 2, 0.5), "qs": (1, 2, 0.5)}


def describe(t):
    s = "x^%d y^%d" % (t.a, t.b)
    if t.n:
        s += " P_%d(2x/Lx-1)" % t.n
    if t.m:
        s += " P_%d(2y/Ly)" % t.m
    return s


def terms_of(entries, names=None):
    """The Terms of shellProperties' Entries (kinematics {} in order, then the
    root coordinates among `names`, the case's coordinate names)."""
    out = [Term(name, int(t["xPower"]), int(t["yPower"]), float(t["coefficient"]),
                int(t.get("xLegendre", 0)), int(t.get("yLegendre", 0)))
           for name, t in entries.sub("kinematics").items()]
    return terms_of_list(out, names or [])


def terms_of_list(terms, names):
    """`terms` (kinematics {} as Terms) with the root coordinates among `names` appended."""
    out = list(terms)
    for name in names:
        if name in ROOT_TERMS and all(t.name != name for t in out):
            a, b, c = ROOT_TERMS[name]
            out.append(Term(name, a, b, c))
    return out


def _factor(power, degree, k, u, scale, shift):
    """d^k/du^k of u^power P_degree(scale u + shift), k <= 2 (numpy)."""
    u = np.asarray(u, dtype=float)

    def mono(i):  # d^i/du^i u^power
        if i > power:
            return np.zeros_like(u)
        return math.factorial(power) / math.factorial(power - i) * u ** (power - i)

    if degree == 0:
        return mono(k)
    basis = npleg.Legendre.basis(degree)
    s = scale * u + shift
    P = [basis(s), scale * basis.deriv(1)(s), scale ** 2 * basis.deriv(2)(s)]
    if k == 0:
        return mono(0) * P[0]
    if k == 1:
        return mono(1) * P[0] + mono(0) * P[1]
    if k == 2:
        return mono(2) * P[0] + 2 * mono(1) * P[1] + mono(0) * P[2]
    raise ValueError("derivatives of a Legendre term to second order only")


def derivative(t, mx, ny, x, y, Lx, Ly):
    """d^mx/dx^mx d^ny/dy^ny of term t at (x, y) (numpy broadcasting)."""
    return t.c * _factor(t.a, t.n, mx, x, 2.0 / Lx, -1.0) * _factor(t.b, t.m, ny, y, 2.0 / Ly, 0.0)


def w_derivative(terms, q, mx, ny, x, y, Lx, Ly):
    """d^mx/dx^mx d^ny/dy^ny of w = sum_j q_j term_j."""
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    out = np.zeros(np.broadcast(x, y).shape)
    for qj, t in zip(q, terms):
        out = out + qj * derivative(t, mx, ny, x, y, Lx, Ly)
    return out


def read(props_path, names=None):
    """(terms, Lx, Ly) of a shellProperties file."""
    e = foamdict.Entries(foamdict.read(props_path), props_path)
    plan = e.sub("planform")
    return terms_of(e, names), float(plan["Lx"]), float(plan["Ly"])
