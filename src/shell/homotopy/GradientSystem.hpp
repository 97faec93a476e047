// SPDX-License-Identifier: GPL-3.0-or-later
// The equilibrium equations of a quartic energy under constant generalised
// forces, grad E(x) - Q = 0, as a system of N polynomials of degree <= 3,
// evaluated in complex arithmetic (for homotopy continuation) and in its
// homogenised form in projective coordinates X = (x0, x), where paths whose
// affine solution runs off to infinity stay bounded.
//
// Equation i splits into homogeneous pieces P_k,i of degree k = 0..3:
//   P0 = c1_i - Q_i,  P1 = C2_ij x_j,  P2 = 1/2 C3_ijk x_j x_k,
//   P3 = 1/6 C4_ijkl x_j x_k x_l,
// and its degree d_i is the highest piece that is not zero (relative to the
// equation's largest coefficient, 1e-13: round-off of symmetric quadrature
// is far below, any physical term far above). Homogenised:
//   F^h_i(x0, x) = sum_k x0^(d_i - k) P_k,i(x).
// A linear equation (a spring coordinate such as the support rotation) keeps
// degree 1, so the total degree prod d_i counts no spurious paths for it.
#pragma once

#include "model/EnergyPolynomial.hpp"

#include <Eigen/Core>
#include <complex>
#include <vector>

namespace snapfoam::shell {

class GradientSystem {
public:
    /// energy and load in the same (e.g. scaled) coordinates. Throws
    /// InputError for a size mismatch, a non-finite load, or an equation that
    /// does not depend on x at all (degree 0).
    GradientSystem(const EnergyPolynomial& energy, const Eigen::Ref<const Eigen::VectorXd>& load);

    int size() const { return n_; }
    /// d_i of every equation.
    const std::vector<int>& degrees() const { return degree_; }
    /// prod d_i: the number of paths of a total-degree homotopy.
    double totalDegree() const;

    /// Equation i as monomials (coefficient, powers of x_0..x_N-1), zero
    /// coefficients dropped: the system as another solver reads it.
    std::vector<std::vector<Monomial>> monomials() const;
    /// F(x) and, if J is given, dF/dx (N x N: the Hessian of E).
    void evaluate(const Eigen::Ref<const Eigen::VectorXcd>& x, Eigen::VectorXcd& F,
                  Eigen::MatrixXcd* J) const;
    /// Entry-wise |dP1/dx| + |dP2/dx| + |dP3/dx| at x: the size of the terms
    /// that sum to the Jacobian, against which a near-zero singular value of
    /// dF/dx means a singular root (a 1 x 1 Jacobian has condition number 1).
    Eigen::MatrixXd jacobianMagnitude(const Eigen::Ref<const Eigen::VectorXcd>& x) const;
    /// F^h(X) for X = (x0, x) and, if J is given, dF^h/dX (N x (N + 1),
    /// column 0 the derivative by x0).
    void evaluateHomogeneous(const Eigen::Ref<const Eigen::VectorXcd>& X, Eigen::VectorXcd& F,
                             Eigen::MatrixXcd* J) const;

private:
    // Pieces P_k,i at x and their gradients G_k (row i: dP_k,i/dx).
    void pieces(const Eigen::Ref<const Eigen::VectorXcd>& x, Eigen::MatrixXcd& P,
                std::vector<Eigen::MatrixXcd>* G) const;

    int n_ = 0;
    Eigen::VectorXd p0_;
    Eigen::MatrixXd c2_;
    std::vector<double> c3_, c4_;  // dense, (i j k) and (i j k l) row-major
    std::vector<int> degree_;
};

}  // namespace snapfoam::shell
