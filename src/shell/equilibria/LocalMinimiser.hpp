// SPDX-License-Identifier: GPL-3.0-or-later
// Local minimisation of the loaded energy E(x) - f.x in scaled coordinates:
// the landing of a snap (from a fold state perturbed along its critical mode
// to the stable equilibrium it falls into). Either Newton with the exact
// Hessian (eigenvalue-shifted where indefinite, Armijo backtracking) or
// NLopt's L-BFGS on the exact gradient followed by that Newton as a polish;
// both end only on a converged, positive definite minimum.
#pragma once

#include "model/EnergyPolynomial.hpp"

#include <Eigen/Core>
#include <string>

namespace snapfoam::shell {

enum class Minimiser {
    Newton,      ///< exact Hessian, eigenvalue-shifted where indefinite, Armijo backtracking
    NloptLbfgs,  ///< NLopt's LD_LBFGS on the exact gradient, then a Newton polish
};

struct MinimiserOptions {
    Minimiser minimiser = Minimiser::Newton;
    double gradientTolerance = 1e-10;  ///< relative gradient, scaled coordinates
    int maxIterations = 500;
};

struct MinimiserResult {
    Eigen::VectorXd x;               ///< scaled coordinates
    int iterations = 0;              ///< Newton iterations plus L-BFGS evaluations
    bool converged = false;          ///< gradient below tolerance and Hessian positive definite
    double residual = 0;             ///< relative gradient at x
    double smallestEigenvalue = 0;   ///< of the Hessian at x
    /// The relative gradient round-off leaves (0: not needed): computed when
    /// Newton has not converged after 30 iterations, and then the tolerance
    /// when larger (many coordinates under a large load).
    double roundoffFloor = 0;
    std::string message;
};

/// Relative size of the gradient of E - f.x: |g - f| / (|H| (|x| + 1) + |f|).
double relativeLoadedGradient(const EnergyPolynomial& scaledEnergy, const Eigen::Ref<const Eigen::VectorXd>& f,
                              const Eigen::Ref<const Eigen::VectorXd>& x);

/// Minimises E(x) - f.x from `start` (all scaled). Never throws for
/// non-convergence: the caller decides, from `converged`, how to report it.
MinimiserResult minimiseLoadedEnergy(const EnergyPolynomial& scaledEnergy, const Eigen::Ref<const Eigen::VectorXd>& f,
                                     const Eigen::Ref<const Eigen::VectorXd>& start, const MinimiserOptions& options);

}  // namespace snapfoam::shell
