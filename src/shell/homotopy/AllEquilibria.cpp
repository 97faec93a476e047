// SPDX-License-Identifier: GPL-3.0-or-later
#include "homotopy/AllEquilibria.hpp"

#include "core/Error.hpp"
#include "numerics/SymmetricSpectrum.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace snapfoam::shell {

namespace {

// |grad E - Q| relative to the size of the terms that cancel (as EquilibriumFinder).
double relativeResidual(const EnergyPolynomial& energy, const Eigen::VectorXd& qs, const Eigen::VectorXd& Qs)
{
    double e;
    Eigen::VectorXd g(qs.size());
    Eigen::MatrixXd H(qs.size(), qs.size());
    energy.evaluate(qs, e, g, H);
    double linear = 0.0;
    for (int i = 0; i < energy.size(); ++i) linear += energy.linear(i) * energy.linear(i);
    const double size = H.norm() * qs.norm() + Qs.norm() + std::sqrt(linear) + 1e-300;
    return (g - Qs).norm() / size;
}

// Newton in real arithmetic; returns the residual reached.
double polish(const EnergyPolynomial& energy, Eigen::VectorXd& qs, const Eigen::VectorXd& Qs)
{
    double best = relativeResidual(energy, qs, Qs);
    const int n = energy.size();
    for (int it = 0; it < 20 && best > 1e-15; ++it) {
        double e;
        Eigen::VectorXd g(n), step;
        Eigen::MatrixXd H(n, n);
        energy.evaluate(qs, e, g, H);
        if (!solveRegular(H, g - Qs, step)) break;
        const Eigen::VectorXd trial = qs - step;
        const double r = relativeResidual(energy, trial, Qs);
        if (!(r < best)) break;
        qs = trial;
        best = r;
    }
    return best;
}

}  // namespace

AllEquilibria findAllEquilibria(const ShellEnergyModel& model, const Eigen::Ref<const Eigen::VectorXd>& Q,
                                const HomotopyOptions& options)
{
    const int n = model.size();
    if (Q.size() != n)
        throw InputError("findAllEquilibria: the load has " + std::to_string(Q.size())
                         + " entries, the kinematics " + std::to_string(n) + " coordinates");
    for (int i = 0; i < n; ++i) requireFinite(Q[i], "generalised force " + std::to_string(i));
    const Eigen::VectorXd scale = model.coordinateScale();
    const EnergyPolynomial energy = model.total().scaled(scale);
    const Eigen::VectorXd Qs = Q.cwiseProduct(scale);

    AllEquilibria out;
    out.homotopy = solveByTotalDegreeHomotopy(GradientSystem(energy, Qs), options);
    for (const HomotopyRoot& root : out.homotopy.roots) {
        if (!root.real) continue;
        Eigen::VectorXd qs = root.x.real();
        const double residual = polish(energy, qs, Qs);
        if (!(residual <= EquilibriumFinder::residualTolerance)) {
            // A singular root (a fold's double root) polishes only to the
            // square root of the precision: keep it, flagged by its residual,
            // when it is near the tolerance; otherwise it is a rejected root.
            if (!(root.singular && residual <= 1e-6)) {
                ++out.rejected;
                continue;
            }
        }
        double e;
        Eigen::VectorXd g(n);
        Eigen::MatrixXd H(n, n);
        energy.evaluate(qs, e, g, H);
        Equilibrium eq;
        eq.q = qs.cwiseProduct(scale);
        eq.energy = e - Qs.dot(qs);
        eq.smallestEigenvalue = smallestEigenvalue(H, "stability of an equilibrium");
        eq.stable = eq.smallestEigenvalue > 0.0;
        eq.residual = residual;
        out.equilibria.push_back(eq);
    }
    std::sort(out.equilibria.begin(), out.equilibria.end(),
              [](const Equilibrium& a, const Equilibrium& b) { return a.q[0] < b.q[0]; });
    return out;
}

}  // namespace snapfoam::shell
