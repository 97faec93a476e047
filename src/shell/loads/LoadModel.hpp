// SPDX-License-Identifier: GPL-3.0-or-later
// A load that scales with one parameter lambda: generalised forces
// Q(q, lambda) = lambda c(q). A tip force gives lambda = F; the flow gives
// lambda = 1/2 rho U^2 with c(q) the pressure coefficient field's generalised
// forces at shape q. Continuation and stepping only see this interface.
#pragma once

#include "model/Kinematics.hpp"
#include "model/ShellParameters.hpp"

#include <Eigen/Core>
#include <string>

namespace snapfoam::shell {

class LoadModel {
public:
    virtual ~LoadModel() = default;
    /// c(q): generalised forces per unit load parameter.
    virtual Eigen::VectorXd forces(const Eigen::Ref<const Eigen::VectorXd>& q) const = 0;
    /// dc/dq (rows: forces, columns: coordinates).
    virtual Eigen::MatrixXd forceJacobian(const Eigen::Ref<const Eigen::VectorXd>& q) const = 0;
    virtual std::string name() const = 0;
};

/// Dead force along -z at (Lx, 0) in the shallow description: c = -dw(Lx,0)/dq,
/// independent of q, so the equilibrium problem stays polynomial.
class ShallowTipLoad final : public LoadModel {
public:
    ShallowTipLoad(const Kinematics& kinematics, const Planform& planform);
    Eigen::VectorXd forces(const Eigen::Ref<const Eigen::VectorXd>& q) const override;
    Eigen::MatrixXd forceJacobian(const Eigen::Ref<const Eigen::VectorXd>& q) const override;
    std::string name() const override { return "shallowDeadLoad"; }

private:
    Eigen::VectorXd c_;
};

/// The centreline rotation theta(s) = sum_j q_j theta_j(s), theta_j = dw_j/dx (s, 0),
/// sampled at composite Gauss-Legendre nodes (32 panels of 12 points: sin and cos of a
/// rotation of a few radians integrate to rounding).
struct CentrelineQuadrature {
    CentrelineQuadrature(const Kinematics& kinematics, const Planform& planform);
    Eigen::MatrixXd thetaBasis;  ///< nodes x coordinates
    Eigen::VectorXd weights;
    Eigen::VectorXd thetaAtTip;  ///< theta_j(Lx)
};

/// Dead force along -z at the tip S(Lx, 0) of the large-rotation surface:
/// c_j = -dS_z(Lx, 0)/dq_j with S_z(Lx, 0) = integral_0^Lx sin(theta(s)) ds
/// and theta linear in q, so c and its Jacobian are integrals of cos/sin theta
/// (composite Gauss-Legendre, converged to rounding for the rotations we see).
class LargeRotationTipLoad final : public LoadModel {
public:
    LargeRotationTipLoad(const Kinematics& kinematics, const Planform& planform);
    Eigen::VectorXd forces(const Eigen::Ref<const Eigen::VectorXd>& q) const override;
    Eigen::MatrixXd forceJacobian(const Eigen::Ref<const Eigen::VectorXd>& q) const override;
    std::string name() const override { return "largeRotationDeadLoad"; }
    /// Height S_z(Lx, 0) of the loaded point.
    double tipHeight(const Eigen::Ref<const Eigen::VectorXd>& q) const;

private:
    CentrelineQuadrature quad_;
};

/// Follower force at the tip of the large-rotation surface, along -n(Lx, 0)
/// (equal to the dead load when the shell is flat, turning with the tip):
/// c_j = -n.dS/dq_j = -integral cos(theta(s) - theta(Lx)) theta_j(s) ds.
/// Not conservative: its Jacobian is not symmetric, so the stability the
/// continuation reports (symmetric part of dR/dq) is only indicative; the
/// folds (limit points) are exact.
class LargeRotationFollowerTipLoad final : public LoadModel {
public:
    LargeRotationFollowerTipLoad(const Kinematics& kinematics, const Planform& planform);
    Eigen::VectorXd forces(const Eigen::Ref<const Eigen::VectorXd>& q) const override;
    Eigen::MatrixXd forceJacobian(const Eigen::Ref<const Eigen::VectorXd>& q) const override;
    std::string name() const override { return "largeRotationFollowerLoad"; }

private:
    CentrelineQuadrature quad_;
};

}  // namespace snapfoam::shell
