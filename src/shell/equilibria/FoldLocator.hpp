// SPDX-License-Identifier: GPL-3.0-or-later
// Limit points (folds) of the equilibria of E(q) - F g.q, located exactly by
// Newton on the extended system (Moore-Spence)
//   grad E(q) - F g = 0,   H(q) v = 0,   l.v = 1,
// in the unknowns (q, F, v), with the exact third derivative of the
// polynomial energy. A fold is where a pair of equilibria is born or dies:
// the bistability thresholds F1 and F2 are folds.
#pragma once

#include "equilibria/Equilibria.hpp"
#include "model/ShellEnergyModel.hpp"

#include <Eigen/Core>

namespace snapfoam::shell {

struct FoldPoint {
    Eigen::VectorXd q;      ///< physical coordinates at the fold
    double load = 0;        ///< F at the fold (N for a tip force)
    Eigen::VectorXd mode;   ///< null vector of the Hessian, scaled coordinates, unit length
    int iterations = 0;
    double residual = 0;    ///< relative residual of the extended system
};

class FoldLocator {
public:
    /// g: generalised force per unit load (physical units), e.g. -dw_tip/dq.
    FoldLocator(const ShellEnergyModel& model, const Eigen::Ref<const Eigen::VectorXd>& loadDirection);

    /// Newton from an equilibrium near the fold (q, F); the null-vector guess
    /// is the Hessian's softest mode there. Throws ConvergenceError (with the
    /// residual history) when Newton does not converge.
    FoldPoint locate(const Eigen::Ref<const Eigen::VectorXd>& qGuess, double loadGuess,
                     int maxIterations = 50) const;

    /// Same, with a guess of the Hessian's null vector (scaled coordinates).
    FoldPoint locate(const Eigen::Ref<const Eigen::VectorXd>& qGuess, double loadGuess,
                     const Eigen::Ref<const Eigen::VectorXd>& modeGuess, int maxIterations = 50) const;

    /// From the two equilibria (qA, qB) that merge at the fold, seen at load
    /// F: first Newton on the scalar pair G(s, F) = dG/ds(s, F) = 0 of the
    /// elimination polynomial (robust: two unknowns), then the full extended
    /// system from there. This is the method to use after a sweep: near a fold
    /// the softest mode of the stable state is often not the fold mode.
    FoldPoint locateFromPair(const EquilibriumFinder& finder, const Eigen::Ref<const Eigen::VectorXd>& qA,
                             const Eigen::Ref<const Eigen::VectorXd>& qB, double load) const;

private:
    EnergyPolynomial energy_;  // scaled coordinates
    Eigen::VectorXd scale_, direction_;
};

}  // namespace snapfoam::shell
