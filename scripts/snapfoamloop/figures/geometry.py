# SPDX-License-Identifier: GPL-3.0-or-later
"""The shell's mid-surface S(x, y) for a state q, from the kinematics of
constant/shellProperties (any list of terms, Legendre factors and the root's
coordinates included: snapfoamloop.kinematics), in the two surface models of
src/shell/surface/ShellSurface.hpp:

  shallow:        S = (x, y, w(x, y));
  largeRotation:  theta(x) = w_x(x, 0), p(x) = int_0^x (cos theta, 0, sin theta),
                  S = p(x) + (0, y, w(0, 0)) + (w(x, y) - w(x, 0)) (-sin theta, 0, cos theta).

The centreline integral is a cumulative Simpson rule on a fine grid (plotting
accuracy; the report test checks it against shellSurface's VTK)."""
import math
import os

import numpy as np

from .. import coordinates, foamdict, kinematics


class Shell:
    def __init__(self, props_path):
        d = foamdict.read(props_path)
        e = foamdict.Entries(d, props_path)
        plan = e.sub("planform")
        self.Lx = float(plan["Lx"])
        self.Ly = float(plan["Ly"])
        case = os.path.dirname(os.path.dirname(os.path.abspath(props_path)))
        self.names = coordinates.coordinate_names(case)
        self.terms = kinematics.terms_of(e, self.names)
        surf = d.get("surface", {}) if isinstance(d.get("surface"), dict) else {}
        self.model = str(surf.get("model", "largeRotation"))
        self.raw = d

    def q_of(self, mapping):
        """q in kinematics order from a dict name -> value (a csv row, a JSON q)."""
        return np.array([float(mapping[n]) for n in self.names])

    def wd(self, q, m, n, x, y):
        """d^m/dx^m d^n/dy^n of w (numpy broadcasting)."""
        return kinematics.w_derivative(self.terms, q, m, n, x, y, self.Lx, self.Ly)

    def tip_deflection(self, q):
        """w(Lx, 0) (m), the shallow tip deflection of shellEquilibria."""
        return float(self.wd(q, 0, 0, self.Lx, 0.0))

    def tip_rotation_deg(self, q):
        return math.degrees(float(self.wd(q, 1, 0, self.Lx, 0.0)))

    def _centreline(self, q, x):
        """p(x) of the large-rotation model: (px, pz) at the (sorted) x."""
        fine = np.linspace(0.0, self.Lx, 2001)
        th = self.wd(q, 1, 0, fine, 0.0)
        h = fine[1] - fine[0]
        cx, cz = np.cos(th), np.sin(th)
        # cumulative trapezoid with a Simpson correction is overkill here: 2000
        # panels keep the error below 1e-7 of the length for these curvatures
        px = np.concatenate([[0.0], np.cumsum(0.5 * h * (cx[1:] + cx[:-1]))])
        pz = np.concatenate([[0.0], np.cumsum(0.5 * h * (cz[1:] + cz[:-1]))])
        return np.interp(x, fine, px), np.interp(x, fine, pz)

    def position(self, q, x, y):
        """S(x, y) as three arrays of the broadcast shape of x and y."""
        x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
        if self.model == "shallow":
            return x.copy(), y.copy(), self.wd(q, 0, 0, x, y)
        px, pz = self._centreline(q, x.ravel())
        px, pz = px.reshape(x.shape), pz.reshape(x.shape)
        th = self.wd(q, 1, 0, x, 0.0 * y)
        lift = self.wd(q, 0, 0, x, y) - self.wd(q, 0, 0, x, 0.0 * y)  # the offset w(x, y) - w(x, 0)
        root = float(self.wd(q, 0, 0, 0.0, 0.0))  # an imperfect clamp's root lift
        return px - lift * np.sin(th), y.copy(), pz + root + lift * np.cos(th)

    def grid(self, q, nx=41, ny=21):
        """The whole span: X, Y, Z of shape (ny, nx)."""
        xs = np.linspace(0.0, self.Lx, nx)
        ys = np.linspace(-self.Ly / 2, self.Ly / 2, ny)
        x, y = np.meshgrid(xs, ys)
        return self.position(q, x, y)

    def centreline(self, q, n=121):
        """Side view of the centreline y = 0: (x, z)."""
        X, _, Z = self.position(q, np.linspace(0.0, self.Lx, n), 0.0)
        return X, Z

    def symmetric_in_y(self):
        """True when every term is even in y: y^b P_m(2y/Ly) has the parity of b + m."""
        return all((t.b + t.m) % 2 == 0 for t in self.terms)

    def outline(self, q, n=121):
        """Side view (x, z) of the planform's boundary: free edge y = Ly/2 from
        the clamp to the tip, then the tip edge x = Lx across the span to its
        centre. A shell symmetric in y projects its other half onto that; with
        a term odd in y (a twist variant) the y = -Ly/2 edge and its half of
        the tip are drawn too, after a NaN that breaks the line."""
        def half(sign):
            xs = np.linspace(0.0, self.Lx, n)
            ex, _, ez = self.position(q, xs, sign * self.Ly / 2)
            ys = np.linspace(sign * self.Ly / 2, 0.0, n // 2)
            tx, _, tz = self.position(q, self.Lx + 0 * ys, ys)
            return np.concatenate([ex, tx]), np.concatenate([ez, tz])
        ox, oz = half(1.0)
        if not self.symmetric_in_y():
            mx, mz = half(-1.0)
            ox, oz = np.concatenate([ox, [np.nan], mx]), np.concatenate([oz, [np.nan], mz])
        return ox, oz


def read_vtp_points(path):
    """Points and the material (x, y) of a shellSurface .vtp (ASCII)."""
    import xml.etree.ElementTree as ET
    root = ET.parse(path).getroot()
    piece = root.find(".//Piece")
    pts = np.array(piece.find("Points/DataArray").text.split(), dtype=float).reshape(-1, 3)
    mat = None
    for a in piece.iter("DataArray"):
        if a.get("Name") == "material":
            mat = np.array(a.text.split(), dtype=float).reshape(-1, 2)
    return pts, mat
