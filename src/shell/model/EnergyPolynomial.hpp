// SPDX-License-Identifier: GPL-3.0-or-later
// A polynomial of degree at most four in N coordinates, stored as symmetric
// derivative tensors at q = 0:
//
//   E(q) = c0 + c1.q + 1/2 C2[q,q] + 1/6 C3[q,q,q] + 1/24 C4[q,q,q,q].
//
// The reduced shell energy is exactly such a polynomial (bending quadratic,
// membrane quartic), so energy, gradient, Hessian and the third derivative
// needed by fold solvers are all exact.
//
// Storage: the dense symmetric tensors are the reference (accessors,
// monomials, scaling, the structure checks of the solvers read them), and a
// compact copy is rebuilt from them by every mutating member for the hot
// path evaluate(): the tensors' symmetry is used (only index pairs i <= j of
// the Hessian, k <= l of the contraction): for N <= 8 a dense fixed-size
// code path (36 multiply-adds for the quartic part at N = 3 instead of 81),
// above it the non-zero entries only. N = 3 without cubic terms (the paper's
// shell) has its own kernel, evaluateThree: the same operations in the same
// order (bit for bit the fixed-size path's results), written on pairs of
// doubles, without the generic path's branches and scratch arrays. No
// evaluation allocates on the heap for N <= 32.
#pragma once

#include <Eigen/Core>
#include <array>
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
    /// The same through the generic fixed-size kernel (N <= 8), also where
    /// evaluate() takes a special one (N = 3 without cubic terms): the
    /// reference that kernel must match bit for bit, and its "before" in
    /// bench/benchShellModel.
    void evaluateFixedSize(const Eigen::Ref<const Eigen::VectorXd>& q, double& energy,
                           Eigen::Ref<Eigen::VectorXd> gradient, Eigen::Ref<Eigen::MatrixXd> hessian) const;
    Eigen::VectorXd gradient(const Eigen::Ref<const Eigen::VectorXd>& q) const;
    Eigen::MatrixXd hessian(const Eigen::Ref<const Eigen::VectorXd>& q) const;
    /// T(q, v)_{ik} = d/dq_k (H(q) v)_i: the third derivative contracted with v.
    Eigen::MatrixXd hessianDirectionalDerivative(const Eigen::Ref<const Eigen::VectorXd>& q,
                                                 const Eigen::Ref<const Eigen::VectorXd>& v) const;

    /// Sum over the terms of each gradient component of their absolute
    /// values at q: the scale of the gradient's round-off (unit round-off
    /// times this, times the operations' count), where the terms cancel near
    /// an equilibrium. Builds a copy with absolute coefficients: for the rare
    /// caller that needs the round-off floor, not the hot path.
    Eigen::VectorXd gradientTermMagnitudes(const Eigen::Ref<const Eigen::VectorXd>& q) const;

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

    /// Rebuilds the compact form below from the dense tensors (every member
    /// that changes c2_, c3_ or c4_ calls it; c0_ and c1_ are read directly).
    void pack();
    template <int N>
    void evaluateSmall(const double* q, double& energy, double* g, double* H, Eigen::Index hStride) const;
    /// evaluateSmall<n_> for n_ <= maxSmall; false (nothing done) above.
    bool evaluateFixedSizeKernel(const double* q, double& energy, double* g, double* H, Eigen::Index hStride) const;
    void evaluateSparse(const double* q, double& energy, double* g, double* H, Eigen::Index hStride) const;
    void evaluateThree(const double* q, double& energy, double* g, double* H, Eigen::Index hStride) const;

    int n_;
    double c0_ = 0.0;
    std::vector<double> c1_, c2_, c3_, c4_;
    bool hasCubic_ = false, hasQuartic_ = false;

    // Compact form, over index pairs p = (i <= j) in row order. c2Packed_[p]
    // = C2_ij. For N <= maxSmall, dense: c3Packed_[p N + k] = C3_ijk and
    // c4Packed_[r P + p] = C4_ijkl (+ C4_ijlk for k < l) over pairs r = (k <= l)
    // (stored by columns r, so that all pairs p are summed at once).
    // Above, the non-zero entries of the same rows, compressed: row p spans
    // rowStart_[p] .. rowStart_[p + 1] of column_/value_, its cubic entries
    // (column k) before cubicEnd_[p], its quartic ones (column r) after.
    static constexpr int maxSmall = 8;
    std::vector<double> c2Packed_, c3Packed_, c4Packed_;
    std::vector<int> rowStart_, cubicEnd_, column_;
    std::vector<double> value_;
    // N = 3, quartic, no cubic terms (useThree_): one block for
    // evaluateThree, 0.5 c4Packed_ (the quartic's Hessian coefficients,
    // columns r), then c2Packed_, then 0.5 c2Packed_. In the object, not
    // behind a vector's pointer, which cost the kernel about 20 of its 210
    // instructions.
    bool useThree_ = false;
    std::array<double, 48> three_{};
};

}  // namespace snapfoam::shell
