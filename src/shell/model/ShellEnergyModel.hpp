// SPDX-License-Identifier: GPL-3.0-or-later
// The reduced elastic energy of the clamped shell as an exact polynomial in
// the Lagrangian coordinates q (any number of them, see Kinematics).
//
// Bending: 1/2 integral kappa.D.kappa with the CLT curvature vector
//   kappa = (k_xx - h_xx, k_yy - h_yy, 2 (k_xy - h_xy)), quadratic in q.
// Membrane: Airy stress function Phi (t_x = Phi_yy, t_y = Phi_xx,
//   t_xy = -Phi_xy) minimising the complementary energy
//   1/2 integral t.A^-1.t + integral Phi (K - K0),
//   whose stationarity is the compatibility equation driven by the change of
//   Gaussian curvature. All four edges are traction-free in the membrane
//   problem (Phi = dPhi/dn = 0 on the boundary); the clamp enters only through
//   the kinematics. Ritz basis: Phi = (1 - xi^2)^2 (1 - eta^2)^2 P_m(xi) P_n(eta),
//   Legendre polynomials up to `airyOrder` in each direction (well conditioned).
//   K - K0 is quadratic in q, so with M the Ritz matrix and b(q) the load,
//   U_m = 1/2 b^T M^-1 b = 1/2 |L^-1 b(q)|^2 is a sum of squares of quadratics:
//   an exact quartic, whatever the order.
// Root restraints (Kinematics.hpp, RootRestraints; docs/model.md): the
//   springs of a compliant support and of an imperfect clamp, a quadratic
//   form (exact closed-form integrals over the root line), in restraint().
//   The perfect clamp adds nothing: total() is then bending + membrane, bit
//   for bit what it was before the switches existed.
// Every integral is a polynomial one, done by Gauss-Legendre rules exact for it.
#pragma once

#include "model/EnergyPolynomial.hpp"
#include "model/Kinematics.hpp"
#include "model/ShellParameters.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <Eigen/Core>
#include <vector>

namespace snapfoam::shell {

class ShellEnergyModel {
public:
    /// Throws InputError for invalid parameters or airyOrder outside [0, 30].
    ShellEnergyModel(const ShellParameters& parameters, const Kinematics& kinematics,
                     int airyOrder = defaultAiryOrder);

    static constexpr int defaultAiryOrder = 8;

    const ShellParameters& parameters() const { return parameters_; }
    const Kinematics& kinematics() const { return kinematics_; }
    int airyOrder() const { return airyOrder_; }
    int size() const { return kinematics_.size(); }

    const EnergyPolynomial& total() const { return total_; }
    const EnergyPolynomial& bending() const { return bending_; }
    const EnergyPolynomial& membrane() const { return membrane_; }
    /// The springs of the root restraints (zero for the perfect clamp):
    /// 1/2 k_phi phi^2 + 1/2 k_w int w(0,y)^2 dy + 1/2 k_s int (w_x(0,y) - phi)^2 dy.
    const EnergyPolynomial& restraint() const { return restraint_; }

    /// A natural size of each coordinate: q_j times it is the tip rotation
    /// the term alone would give (a dimensionless O(1) number; for a term
    /// with Legendre factors, the tip rotation of the uniform curvature of
    /// equal bending energy). Solvers work in q / scale.
    Eigen::VectorXd coordinateScale() const;

    /// Membrane energy by solving the Ritz system at q (not through the
    /// polynomial): an independent check of the sum-of-squares expansion.
    double membraneEnergyBySolve(const Eigen::Ref<const Eigen::VectorXd>& q) const;
    /// Ritz coefficients of the Airy function at q.
    Eigen::VectorXd airyCoefficients(const Eigen::Ref<const Eigen::VectorXd>& q) const;
    /// Membrane stress resultants (t_x, t_y, t_xy) in N/m at (x, y) for state q.
    Eigen::Vector3d membraneStress(const Eigen::Ref<const Eigen::VectorXd>& q, double x, double y) const;

    /// Gaussian curvature K(q) - K0 at (x, y): the source of the membrane problem.
    double gaussianCurvatureChange(const Eigen::Ref<const Eigen::VectorXd>& q, double x, double y) const;

private:
    void buildBending();
    void buildMembrane();
    void buildRestraint();
    // Stress resultants (Phi_yy, Phi_xx, -Phi_xy) of every Airy basis function at (x, y).
    Eigen::Matrix3Xd airyStresses(double x, double y) const;
    Eigen::VectorXd airyLoad(const Eigen::Ref<const Eigen::VectorXd>& q) const;

    ShellParameters parameters_;
    Kinematics kinematics_;
    int airyOrder_;
    EnergyPolynomial bending_, membrane_, restraint_, total_;
    Eigen::MatrixXd ritzMatrix_;
    Eigen::LLT<Eigen::MatrixXd> ritzFactor_;
    std::vector<Eigen::MatrixXd> loadQuadratic_;  // B_i: b_i = q.B_i.q - beta_i
    Eigen::VectorXd loadConstant_;                // beta_i
};

}  // namespace snapfoam::shell
