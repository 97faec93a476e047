// SPDX-License-Identifier: GPL-3.0-or-later
#include "LoadModel.hpp"

#include "Error.hpp"
#include "GaussLegendre.hpp"

#include <cmath>

namespace snapfoam::shell {

ShallowTipLoad::ShallowTipLoad(const Kinematics& kinematics, const Planform& planform)
    : c_(-kinematics.dwdq(planform.Lx, 0.0))
{
}

Eigen::VectorXd ShallowTipLoad::forces(const Eigen::Ref<const Eigen::VectorXd>& q) const
{
    SNAPFOAM_ASSERT(q.size() == c_.size(), "state has the wrong size");
    return c_;
}

Eigen::MatrixXd ShallowTipLoad::forceJacobian(const Eigen::Ref<const Eigen::VectorXd>& q) const
{
    SNAPFOAM_ASSERT(q.size() == c_.size(), "state has the wrong size");
    return Eigen::MatrixXd::Zero(c_.size(), c_.size());
}

LargeRotationTipLoad::LargeRotationTipLoad(const Kinematics& kinematics, const Planform& planform)
{
    requirePositive(planform.Lx, "Lx");
    // 32 panels of 12 points: exact for polynomials of degree 23 per panel,
    // and sin/cos of a rotation of a few radians converge to rounding.
    const int panels = 32, points = 12;
    const QuadratureRule unit = gaussLegendre(points);
    const int n = kinematics.size();
    thetaBasis_.resize(panels * points, n);
    weights_.resize(panels * points);
    const double h = planform.Lx / panels;
    for (int p = 0; p < panels; ++p)
        for (int k = 0; k < points; ++k) {
            const int row = p * points + k;
            const double s = h * (p + 0.5 * (unit.points[static_cast<std::size_t>(k)] + 1.0));
            weights_[row] = 0.5 * h * unit.weights[static_cast<std::size_t>(k)];
            for (int j = 0; j < n; ++j) thetaBasis_(row, j) = kinematics.termAt(j, s, 0.0).wx;
        }
}

double LargeRotationTipLoad::tipHeight(const Eigen::Ref<const Eigen::VectorXd>& q) const
{
    const Eigen::VectorXd theta = thetaBasis_ * q;
    return weights_.dot(theta.array().sin().matrix());
}

Eigen::VectorXd LargeRotationTipLoad::forces(const Eigen::Ref<const Eigen::VectorXd>& q) const
{
    SNAPFOAM_ASSERT(q.size() == thetaBasis_.cols(), "state has the wrong size");
    const Eigen::VectorXd theta = thetaBasis_ * q;
    // dS_z/dq_j = int cos(theta) theta_j ds
    return -(thetaBasis_.transpose() * (weights_.array() * theta.array().cos()).matrix());
}

Eigen::MatrixXd LargeRotationTipLoad::forceJacobian(const Eigen::Ref<const Eigen::VectorXd>& q) const
{
    SNAPFOAM_ASSERT(q.size() == thetaBasis_.cols(), "state has the wrong size");
    const Eigen::VectorXd theta = thetaBasis_ * q;
    // d^2 S_z/dq_j dq_k = -int sin(theta) theta_j theta_k ds
    const Eigen::VectorXd w = (weights_.array() * theta.array().sin()).matrix();
    return thetaBasis_.transpose() * w.asDiagonal() * thetaBasis_;
}

}  // namespace snapfoam::shell
