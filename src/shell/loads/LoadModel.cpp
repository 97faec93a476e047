// SPDX-License-Identifier: GPL-3.0-or-later
#include "loads/LoadModel.hpp"

#include "core/Error.hpp"
#include "numerics/GaussLegendre.hpp"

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

CentrelineQuadrature::CentrelineQuadrature(const Kinematics& kinematics, const Planform& planform)
{
    requirePositive(planform.Lx, "Lx");
    const int panels = 32, points = 12;
    const QuadratureRule unit = gaussLegendre(points);
    const int n = kinematics.size();
    thetaBasis.resize(panels * points, n);
    weights.resize(panels * points);
    thetaAtTip.resize(n);
    const double h = planform.Lx / panels;
    for (int p = 0; p < panels; ++p)
        for (int k = 0; k < points; ++k) {
            const int row = p * points + k;
            const double s = h * (p + 0.5 * (unit.points[static_cast<std::size_t>(k)] + 1.0));
            weights[row] = 0.5 * h * unit.weights[static_cast<std::size_t>(k)];
            for (int j = 0; j < n; ++j) thetaBasis(row, j) = kinematics.termAt(j, s, 0.0).wx;
        }
    for (int j = 0; j < n; ++j) thetaAtTip[j] = kinematics.termAt(j, planform.Lx, 0.0).wx;
}

LargeRotationTipLoad::LargeRotationTipLoad(const Kinematics& kinematics, const Planform& planform)
    : quad_(kinematics, planform)
{
}

double LargeRotationTipLoad::tipHeight(const Eigen::Ref<const Eigen::VectorXd>& q) const
{
    const Eigen::VectorXd theta = quad_.thetaBasis * q;
    return quad_.weights.dot(theta.array().sin().matrix());
}

Eigen::VectorXd LargeRotationTipLoad::forces(const Eigen::Ref<const Eigen::VectorXd>& q) const
{
    SNAPFOAM_ASSERT(q.size() == quad_.thetaBasis.cols(), "state has the wrong size");
    const Eigen::VectorXd theta = quad_.thetaBasis * q;
    // dS_z/dq_j = int cos(theta) theta_j ds
    return -(quad_.thetaBasis.transpose() * (quad_.weights.array() * theta.array().cos()).matrix());
}

Eigen::MatrixXd LargeRotationTipLoad::forceJacobian(const Eigen::Ref<const Eigen::VectorXd>& q) const
{
    SNAPFOAM_ASSERT(q.size() == quad_.thetaBasis.cols(), "state has the wrong size");
    const Eigen::VectorXd theta = quad_.thetaBasis * q;
    // d^2 S_z/dq_j dq_k = -int sin(theta) theta_j theta_k ds
    const Eigen::VectorXd w = (quad_.weights.array() * theta.array().sin()).matrix();
    return quad_.thetaBasis.transpose() * w.asDiagonal() * quad_.thetaBasis;
}

LargeRotationFollowerTipLoad::LargeRotationFollowerTipLoad(const Kinematics& kinematics, const Planform& planform)
    : quad_(kinematics, planform)
{
}

Eigen::VectorXd LargeRotationFollowerTipLoad::forces(const Eigen::Ref<const Eigen::VectorXd>& q) const
{
    SNAPFOAM_ASSERT(q.size() == quad_.thetaBasis.cols(), "state has the wrong size");
    // n(Lx) = (-sin theta_L, 0, cos theta_L), dp(Lx)/dq_j = int (-sin theta, 0, cos theta) theta_j ds
    const double thetaL = quad_.thetaAtTip.dot(q);
    const Eigen::ArrayXd relative = (quad_.thetaBasis * q).array() - thetaL;
    return -(quad_.thetaBasis.transpose() * (quad_.weights.array() * relative.cos()).matrix());
}

Eigen::MatrixXd LargeRotationFollowerTipLoad::forceJacobian(const Eigen::Ref<const Eigen::VectorXd>& q) const
{
    SNAPFOAM_ASSERT(q.size() == quad_.thetaBasis.cols(), "state has the wrong size");
    // dc_j/dq_k = int sin(theta - theta_L) (theta_k - theta_k(Lx)) theta_j ds
    const double thetaL = quad_.thetaAtTip.dot(q);
    const Eigen::ArrayXd relative = (quad_.thetaBasis * q).array() - thetaL;
    const Eigen::VectorXd w = (quad_.weights.array() * relative.sin()).matrix();
    const Eigen::MatrixXd shifted = quad_.thetaBasis.rowwise() - quad_.thetaAtTip.transpose();
    return quad_.thetaBasis.transpose() * w.asDiagonal() * shifted;
}

}  // namespace snapfoam::shell
