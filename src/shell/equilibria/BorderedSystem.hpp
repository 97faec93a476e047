// SPDX-License-Identifier: GPL-3.0-or-later
// The bordered system of pseudo-arclength continuation,
//   [ J ; b^T ] x = rhs,
// with J the n x (n + 1) Jacobian of the residual R(z) = 0 in the unknowns
// z = (state, load parameter) and b a border row: the previous tangent for
// the tangent (rhs = e_{n+1}), the step's normal for a Newton correction
// (rhs = (R, c)). One solver for both continuations (Continuation.cpp and
// LoadPathFollower.cpp); each names its own failure.
#pragma once

#include <Eigen/Dense>
#include <optional>

namespace snapfoam::shell {

/// x, or empty when the bordered matrix is singular or x is not finite.
inline std::optional<Eigen::VectorXd> solveBordered(const Eigen::MatrixXd& J, const Eigen::VectorXd& border,
                                                    const Eigen::VectorXd& rhs)
{
    const Eigen::Index n = J.rows();
    Eigen::MatrixXd A(n + 1, n + 1);
    A.topRows(n) = J;
    A.row(n) = border.transpose();
    const Eigen::FullPivLU<Eigen::MatrixXd> lu(A);
    if (!lu.isInvertible()) return std::nullopt;
    Eigen::VectorXd x = lu.solve(rhs);
    if (!x.allFinite()) return std::nullopt;
    return x;
}

/// The unit tangent of the branch, oriented along `previous`; empty at a
/// point that is not regular (singular extended Jacobian).
inline std::optional<Eigen::VectorXd> unitTangent(const Eigen::MatrixXd& J, const Eigen::VectorXd& previous)
{
    Eigen::VectorXd e = Eigen::VectorXd::Zero(J.rows() + 1);
    e[J.rows()] = 1.0;
    auto t = solveBordered(J, previous, e);
    if (!t || t->norm() == 0.0) return std::nullopt;
    t->normalize();
    if (t->dot(previous) < 0) *t = -*t;
    return t;
}

/// The Newton correction dz of R(z) = 0, normal.(z - anchor) = offset, from
/// the residual R and the constraint's value c (z <- z - dz); empty when
/// the system is singular.
inline std::optional<Eigen::VectorXd> borderedNewtonStep(const Eigen::MatrixXd& J, const Eigen::VectorXd& normal,
                                                         const Eigen::VectorXd& R, double c)
{
    Eigen::VectorXd rhs(R.size() + 1);
    rhs.head(R.size()) = R;
    rhs[R.size()] = c;
    return solveBordered(J, normal, rhs);
}

}  // namespace snapfoam::shell
