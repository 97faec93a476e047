// SPDX-License-Identifier: GPL-3.0-or-later
// Gauss-Legendre rules on [-1, 1]: an n-point rule integrates polynomials of
// degree 2n - 1 exactly, which is how every energy coefficient of the reduced
// model is computed without approximation.
#pragma once

#include <vector>

namespace snapfoam::shell {

struct QuadratureRule {
    std::vector<double> points;
    std::vector<double> weights;
};

/// n-point rule on [-1, 1] (Newton on the Legendre recurrence; nodes to
/// machine precision). Throws InputError for n < 1.
QuadratureRule gaussLegendre(int n);

/// The same rule mapped to [a, b].
QuadratureRule gaussLegendre(int n, double a, double b);

/// Legendre polynomials P_0..P_order at t and their first two derivatives.
void legendreWithDerivatives(int order, double t, std::vector<double>& P,
                             std::vector<double>& dP, std::vector<double>& d2P);

}  // namespace snapfoam::shell
