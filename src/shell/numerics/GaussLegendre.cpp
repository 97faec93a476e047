// SPDX-License-Identifier: GPL-3.0-or-later
#include "numerics/GaussLegendre.hpp"

#include "core/Error.hpp"

#include <cmath>

namespace snapfoam::shell {

namespace {

// P_n(t) and P_n'(t) by the Bonnet recurrence.
void legendreAndSlope(int n, double t, double& p, double& dp)
{
    double p0 = 1.0, p1 = t;
    for (int k = 2; k <= n; ++k) {
        const double p2 = ((2.0 * k - 1.0) * t * p1 - (k - 1.0) * p0) / k;
        p0 = p1;
        p1 = p2;
    }
    p = p1;
    dp = n * (t * p1 - p0) / (t * t - 1.0);
}

}  // namespace

QuadratureRule gaussLegendre(int n)
{
    if (n < 1) throw InputError("Gauss-Legendre rule needs at least one point, got " + std::to_string(n));
    QuadratureRule rule;
    rule.points.resize(static_cast<std::size_t>(n));
    rule.weights.resize(static_cast<std::size_t>(n));
    for (int i = 0; i < (n + 1) / 2; ++i) {
        // Chebyshev-like first guess, then Newton on P_n.
        double t = std::cos(M_PI * (i + 0.75) / (n + 0.5));
        double p = 0, dp = 0;
        for (int iter = 0; iter < 100; ++iter) {
            legendreAndSlope(n, t, p, dp);
            const double dt = p / dp;
            t -= dt;
            if (std::abs(dt) < 1e-16) break;
        }
        legendreAndSlope(n, t, p, dp);  // the slope at the converged node, for the weight
        const double w = 2.0 / ((1.0 - t * t) * dp * dp);
        rule.points[static_cast<std::size_t>(i)] = -t;
        rule.points[static_cast<std::size_t>(n - 1 - i)] = t;
        rule.weights[static_cast<std::size_t>(i)] = w;
        rule.weights[static_cast<std::size_t>(n - 1 - i)] = w;
    }
    if (n % 2 == 1) rule.points[static_cast<std::size_t>(n / 2)] = 0.0;
    return rule;
}

QuadratureRule gaussLegendre(int n, double a, double b)
{
    QuadratureRule rule = gaussLegendre(n);
    const double half = 0.5 * (b - a), mid = 0.5 * (a + b);
    for (std::size_t i = 0; i < rule.points.size(); ++i) {
        rule.points[i] = mid + half * rule.points[i];
        rule.weights[i] *= half;
    }
    return rule;
}

void legendreWithDerivatives(int order, double t, std::vector<double>& P,
                             std::vector<double>& dP, std::vector<double>& d2P)
{
    SNAPFOAM_ASSERT(order >= 0, "negative Legendre order");
    const auto n = static_cast<std::size_t>(order + 1);
    P.assign(n, 0.0);
    dP.assign(n, 0.0);
    d2P.assign(n, 0.0);
    P[0] = 1.0;
    if (order == 0) return;
    P[1] = t;
    dP[1] = 1.0;
    // Differentiated Bonnet recurrence: k P_k = (2k-1)(t P_{k-1}) - (k-1) P_{k-2}.
    for (std::size_t k = 2; k < n; ++k) {
        const double a = 2.0 * k - 1.0, b = k - 1.0, c = static_cast<double>(k);
        P[k] = (a * t * P[k - 1] - b * P[k - 2]) / c;
        dP[k] = (a * (P[k - 1] + t * dP[k - 1]) - b * dP[k - 2]) / c;
        d2P[k] = (a * (2.0 * dP[k - 1] + t * d2P[k - 1]) - b * d2P[k - 2]) / c;
    }
}

}  // namespace snapfoam::shell
