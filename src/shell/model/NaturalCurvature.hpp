// SPDX-License-Identifier: GPL-3.0-or-later
// Curvatures of the natural (stress-free, before clamping) shape
// w0 = y^2/2 (h1 + (h2 - h1) x / Lx) and its Gaussian curvature.
#pragma once

#include "model/ShellParameters.hpp"

namespace snapfoam::shell {

struct CurvatureTriple {
    double xx, yy, xy;  ///< w_xx, w_yy, w_xy (tensor twist, not engineering)
};

inline CurvatureTriple naturalCurvature(const ShellParameters& p, double x, double y)
{
    const double slope = (p.natural.h2 - p.natural.h1) / p.planform.Lx;
    return {0.0, p.natural.h1 + slope * x, slope * y};
}

inline double naturalGaussianCurvature(const ShellParameters& p, double x, double y)
{
    const CurvatureTriple h = naturalCurvature(p, x, y);
    return h.xx * h.yy - h.xy * h.xy;
}

}  // namespace snapfoam::shell
