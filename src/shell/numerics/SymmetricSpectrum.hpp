// SPDX-License-Identifier: GPL-3.0-or-later
// Checked linear algebra for the solvers: an eigen-decomposition or a
// factorisation that fails (NaN input, no convergence, singular matrix) is
// a ConvergenceError naming what was being decomposed, never a silent
// garbage number flowing on into a stability verdict or a Newton step.
#pragma once

#include "core/Error.hpp"

#include <Eigen/Dense>
#include <string>

namespace snapfoam::shell {

/// Eigenvalues (ascending) and vectors of a symmetric matrix; throws
/// ConvergenceError naming `what` when Eigen's solver fails.
inline Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> symmetricSpectrum(const Eigen::Ref<const Eigen::MatrixXd>& M,
                                                                       const std::string& what,
                                                                       bool vectors = true)
{
    if (!M.allFinite()) throw ConvergenceError(what + ": the matrix has non-finite entries");
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(M, vectors ? Eigen::ComputeEigenvectors : Eigen::EigenvaluesOnly);
    if (eig.info() != Eigen::Success) throw ConvergenceError(what + ": the symmetric eigensolver did not converge");
    return eig;
}

/// The smallest eigenvalue of a symmetric matrix (checked as above).
inline double smallestEigenvalue(const Eigen::Ref<const Eigen::MatrixXd>& M, const std::string& what)
{
    return symmetricSpectrum(M, what, false).eigenvalues()[0];
}

/// Solution of M x = b by full-pivot LU, or nothing when M is singular to
/// working precision or the result is not finite (the caller decides what
/// that means: a shorter step, or an error naming the problem).
inline bool solveRegular(const Eigen::Ref<const Eigen::MatrixXd>& M, const Eigen::Ref<const Eigen::VectorXd>& b,
                         Eigen::VectorXd& x)
{
    const Eigen::FullPivLU<Eigen::MatrixXd> lu(M);
    if (!lu.isInvertible()) return false;
    x = lu.solve(b);
    return x.allFinite();
}

}  // namespace snapfoam::shell
