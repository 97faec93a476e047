// SPDX-License-Identifier: GPL-3.0-or-later
// A polynomial of degree at most four in N coordinates, stored as symmetric
// derivative tensors at q = 0:
//
//   E(q) = c0 + c1.q + 1/2 C2[q,q] + 1/6 C3[q,q,q] + 1/24 C4[q,q,q,q].
//
// The reduced shell energy is exactly such a polynomial (bending quadratic,
// membrane quartic), so energy, gradient, Hessian and the third derivative
// needed by fold solvers are all exact. Dense tensors: N is small (3 for the
// paper's ansatz) and dense loops beat any sparse bookkeeping there.
#pragma once

#include <Eigen/Core>
#include <iosfwd>
#include <string>
#include <vector>

namespace snapfoam::shell {

/// One monomial coefficient * prod_j q_j^powers[j].
struct Monomial {
    std::vector<int> powers;
    double coefficient;
};

class EnergyPolynomial {
public:
    explicit EnergyPolynomial(int numberOfCoordinates = 0);

    int size() const { return n_; }

    // Tensor entries (the caller keeps them symmetric; addTo* helpers do).
    double& constant() { return c0_; }
    double constant() const { return c0_; }
    double& linear(int i) { return c1_[idx(i)]; }
    double linear(int i) const { return c1_[idx(i)]; }
    double quadratic(int i, int j) const { return c2_[idx(i, j)]; }
    double cubic(int i, int j, int k) const { return c3_[idx(i, j, k)]; }
    double quartic(int i, int j, int k, int l) const { return c4_[idx(i, j, k, l)]; }

    /// Adds 1/2 q^T M q (M symmetric).
    void addQuadraticForm(const Eigen::Ref<const Eigen::MatrixXd>& M);
    /// Adds a.q.
    void addLinear(const Eigen::Ref<const Eigen::VectorXd>& a);
    /// Adds 1/2 (alpha + q^T R q)^2 for symmetric R: one square of the
    /// membrane energy in its sum-of-squares form.
    void addHalfSquareOfQuadratic(double alpha, const Eigen::Ref<const Eigen::MatrixXd>& R);
    EnergyPolynomial& operator+=(const EnergyPolynomial& other);

    double value(const Eigen::Ref<const Eigen::VectorXd>& q) const;
    /// Energy, gradient and Hessian in one pass (the hot path of every solver).
    void evaluate(const Eigen::Ref<const Eigen::VectorXd>& q, double& energy,
                  Eigen::Ref<Eigen::VectorXd> gradient, Eigen::Ref<Eigen::MatrixXd> hessian) const;
    Eigen::VectorXd gradient(const Eigen::Ref<const Eigen::VectorXd>& q) const;
    Eigen::MatrixXd hessian(const Eigen::Ref<const Eigen::VectorXd>& q) const;
    /// T(q, v)_{ik} = d/dq_k (H(q) v)_i: the third derivative contracted with v.
    Eigen::MatrixXd hessianDirectionalDerivative(const Eigen::Ref<const Eigen::VectorXd>& q,
                                                 const Eigen::Ref<const Eigen::VectorXd>& v) const;

    /// The same function of the scaled coordinates qs, q = diag(scale) qs.
    EnergyPolynomial scaled(const Eigen::Ref<const Eigen::VectorXd>& scale) const;

    /// Monomial coefficients (powers summing to 0..4), zero ones dropped
    /// relative to the largest of its degree.
    std::vector<Monomial> monomials(double relativeTolerance = 1e-14) const;
    /// Human-readable listing, one monomial per line.
    void print(std::ostream& os, const std::vector<std::string>& names) const;

    bool hasCubicTerms() const { return hasCubic_; }
    bool hasQuarticTerms() const { return hasQuartic_; }

private:
    std::size_t idx(int i) const { return static_cast<std::size_t>(i); }
    std::size_t idx(int i, int j) const { return static_cast<std::size_t>(i * n_ + j); }
    std::size_t idx(int i, int j, int k) const { return static_cast<std::size_t>((i * n_ + j) * n_ + k); }
    std::size_t idx(int i, int j, int k, int l) const
    {
        return static_cast<std::size_t>(((i * n_ + j) * n_ + k) * n_ + l);
    }

    int n_;
    double c0_ = 0.0;
    std::vector<double> c1_, c2_, c3_, c4_;
    bool hasCubic_ = false, hasQuartic_ = false;
};

}  // namespace snapfoam::shell
