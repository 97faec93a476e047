// SPDX-License-Identifier: GPL-3.0-or-later
#include "homotopy/AllEquilibria.hpp"

#include "core/Error.hpp"
#include "numerics/SymmetricSpectrum.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace snapfoam::shell {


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
        const double residual = polishEquilibrium(energy, qs, Qs);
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
