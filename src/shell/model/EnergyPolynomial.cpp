// SPDX-License-Identifier: GPL-3.0-or-later
#include "model/EnergyPolynomial.hpp"

#include "core/Error.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <ostream>

namespace snapfoam::shell {

EnergyPolynomial::EnergyPolynomial(int numberOfCoordinates)
    : n_(numberOfCoordinates)
{
    SNAPFOAM_ASSERT(n_ >= 0, "negative number of coordinates");
    const auto n = static_cast<std::size_t>(n_);
    c1_.assign(n, 0.0);
    c2_.assign(n * n, 0.0);
    c3_.assign(n * n * n, 0.0);
    c4_.assign(n * n * n * n, 0.0);
}

void EnergyPolynomial::addQuadraticForm(const Eigen::Ref<const Eigen::MatrixXd>& M)
{
    SNAPFOAM_ASSERT(M.rows() == n_ && M.cols() == n_, "quadratic form has the wrong size");
    for (int i = 0; i < n_; ++i)
        for (int j = 0; j < n_; ++j) c2_[idx(i, j)] += 0.5 * (M(i, j) + M(j, i));
}

void EnergyPolynomial::addLinear(const Eigen::Ref<const Eigen::VectorXd>& a)
{
    SNAPFOAM_ASSERT(a.size() == n_, "linear term has the wrong size");
    for (int i = 0; i < n_; ++i) c1_[idx(i)] += a[i];
}

void EnergyPolynomial::addHalfSquareOfQuadratic(double alpha, const Eigen::Ref<const Eigen::MatrixXd>& R)
{
    SNAPFOAM_ASSERT(R.rows() == n_ && R.cols() == n_, "quadratic has the wrong size");
    // 1/2 (alpha + q.Rq)^2 = alpha^2/2 + alpha q.Rq + 1/2 (q.Rq)^2; the
    // symmetric fourth derivative of 1/2 (q.Rq)^2 is 4 (R_ij R_kl + R_ik R_jl + R_il R_jk).
    c0_ += 0.5 * alpha * alpha;
    for (int i = 0; i < n_; ++i)
        for (int j = 0; j < n_; ++j) c2_[idx(i, j)] += alpha * (R(i, j) + R(j, i));
    for (int i = 0; i < n_; ++i)
        for (int j = 0; j < n_; ++j)
            for (int k = 0; k < n_; ++k)
                for (int l = 0; l < n_; ++l)
                    c4_[idx(i, j, k, l)] += 4.0 * (R(i, j) * R(k, l) + R(i, k) * R(j, l) + R(i, l) * R(j, k));
    hasQuartic_ = true;
}

EnergyPolynomial& EnergyPolynomial::operator+=(const EnergyPolynomial& other)
{
    SNAPFOAM_ASSERT(other.n_ == n_, "adding polynomials of different sizes");
    c0_ += other.c0_;
    for (std::size_t i = 0; i < c1_.size(); ++i) c1_[i] += other.c1_[i];
    for (std::size_t i = 0; i < c2_.size(); ++i) c2_[i] += other.c2_[i];
    for (std::size_t i = 0; i < c3_.size(); ++i) c3_[i] += other.c3_[i];
    for (std::size_t i = 0; i < c4_.size(); ++i) c4_[i] += other.c4_[i];
    hasCubic_ = hasCubic_ || other.hasCubic_;
    hasQuartic_ = hasQuartic_ || other.hasQuartic_;
    return *this;
}

void EnergyPolynomial::evaluate(const Eigen::Ref<const Eigen::VectorXd>& q, double& energy,
                                Eigen::Ref<Eigen::VectorXd> g, Eigen::Ref<Eigen::MatrixXd> H) const
{
    SNAPFOAM_ASSERT(q.size() == n_ && g.size() == n_ && H.rows() == n_ && H.cols() == n_,
                    "evaluate: argument sizes do not match the polynomial");
    const int n = n_;
    // Contract the tensors with q from the last index inwards:
    // A_ij = 1/2 C4_ijkl q_k q_l + C3_ijk q_k gives the Hessian's nonlinear part.
    double e = c0_;
    for (int i = 0; i < n; ++i) {
        double gi = c1_[idx(i)];
        e += c1_[idx(i)] * q[i];
        for (int j = 0; j < n; ++j) {
            double c4qq = 0.0, c3q = 0.0;
            if (hasQuartic_) {
                for (int k = 0; k < n; ++k) {
                    const double* row = &c4_[idx(i, j, k, 0)];
                    double s = 0.0;
                    for (int l = 0; l < n; ++l) s += row[l] * q[l];
                    c4qq += s * q[k];
                }
            }
            if (hasCubic_)
                for (int k = 0; k < n; ++k) c3q += c3_[idx(i, j, k)] * q[k];
            const double c2 = c2_[idx(i, j)];
            H(i, j) = c2 + c3q + 0.5 * c4qq;
            gi += (c2 + 0.5 * c3q + c4qq / 6.0) * q[j];
            e += (0.5 * c2 + c3q / 6.0 + c4qq / 24.0) * q[i] * q[j];
        }
        g[i] = gi;
    }
    energy = e;
}

double EnergyPolynomial::value(const Eigen::Ref<const Eigen::VectorXd>& q) const
{
    double e;
    Eigen::VectorXd g(n_);
    Eigen::MatrixXd H(n_, n_);
    evaluate(q, e, g, H);
    return e;
}

Eigen::VectorXd EnergyPolynomial::gradient(const Eigen::Ref<const Eigen::VectorXd>& q) const
{
    double e;
    Eigen::VectorXd g(n_);
    Eigen::MatrixXd H(n_, n_);
    evaluate(q, e, g, H);
    return g;
}

Eigen::MatrixXd EnergyPolynomial::hessian(const Eigen::Ref<const Eigen::VectorXd>& q) const
{
    double e;
    Eigen::VectorXd g(n_);
    Eigen::MatrixXd H(n_, n_);
    evaluate(q, e, g, H);
    return H;
}

Eigen::MatrixXd EnergyPolynomial::hessianDirectionalDerivative(const Eigen::Ref<const Eigen::VectorXd>& q,
                                                               const Eigen::Ref<const Eigen::VectorXd>& v) const
{
    SNAPFOAM_ASSERT(q.size() == n_ && v.size() == n_, "sizes do not match the polynomial");
    Eigen::MatrixXd T = Eigen::MatrixXd::Zero(n_, n_);
    for (int i = 0; i < n_; ++i)
        for (int k = 0; k < n_; ++k) {
            double s = 0.0;
            for (int j = 0; j < n_; ++j) {
                double c = c3_[idx(i, j, k)];
                for (int l = 0; l < n_; ++l) c += c4_[idx(i, j, k, l)] * q[l];
                s += c * v[j];
            }
            T(i, k) = s;
        }
    return T;
}

EnergyPolynomial EnergyPolynomial::scaled(const Eigen::Ref<const Eigen::VectorXd>& s) const
{
    SNAPFOAM_ASSERT(s.size() == n_, "scale has the wrong size");
    EnergyPolynomial p(*this);
    for (int i = 0; i < n_; ++i) {
        p.c1_[idx(i)] *= s[i];
        for (int j = 0; j < n_; ++j) {
            p.c2_[idx(i, j)] *= s[i] * s[j];
            for (int k = 0; k < n_; ++k) {
                p.c3_[idx(i, j, k)] *= s[i] * s[j] * s[k];
                for (int l = 0; l < n_; ++l) p.c4_[idx(i, j, k, l)] *= s[i] * s[j] * s[k] * s[l];
            }
        }
    }
    return p;
}

namespace {

double factorial(int n)
{
    double f = 1.0;
    for (int i = 2; i <= n; ++i) f *= i;
    return f;
}

// Coefficient of prod q^powers in 1/d! T[q,...,q] for a symmetric tensor:
// the number of index orderings d!/prod(powers!) times T at one ordering / d!.
double monomialCoefficient(const std::vector<int>& powers, double tensorEntry)
{
    double denom = 1.0;
    for (int p : powers) denom *= factorial(p);
    return tensorEntry / denom;
}

}  // namespace

std::vector<Monomial> EnergyPolynomial::monomials(double relativeTolerance) const
{
    std::vector<Monomial> out;
    const auto n = static_cast<std::size_t>(n_);
    auto emit = [&](const std::vector<int>& indices, double entry, double scale) {
        std::vector<int> powers(n, 0);
        for (int i : indices) ++powers[static_cast<std::size_t>(i)];
        const double c = monomialCoefficient(powers, entry);
        if (std::abs(c) > relativeTolerance * scale && c != 0.0) out.push_back({powers, c});
    };
    auto maxAbs = [](const std::vector<double>& v) {
        double m = 0;
        for (double x : v) m = std::max(m, std::abs(x));
        return m;
    };
    if (c0_ != 0.0) out.push_back({std::vector<int>(n, 0), c0_});
    const double s1 = maxAbs(c1_), s2 = maxAbs(c2_), s3 = maxAbs(c3_), s4 = maxAbs(c4_);
    for (int i = 0; i < n_; ++i) emit({i}, c1_[idx(i)], s1);
    for (int i = 0; i < n_; ++i)
        for (int j = i; j < n_; ++j) emit({i, j}, c2_[idx(i, j)], s2);
    for (int i = 0; i < n_; ++i)
        for (int j = i; j < n_; ++j)
            for (int k = j; k < n_; ++k) emit({i, j, k}, c3_[idx(i, j, k)], s3);
    for (int i = 0; i < n_; ++i)
        for (int j = i; j < n_; ++j)
            for (int k = j; k < n_; ++k)
                for (int l = k; l < n_; ++l) emit({i, j, k, l}, c4_[idx(i, j, k, l)], s4);
    return out;
}

void EnergyPolynomial::print(std::ostream& os, const std::vector<std::string>& names) const
{
    SNAPFOAM_ASSERT(static_cast<int>(names.size()) == n_, "one name per coordinate");
    for (const auto& m : monomials()) {
        os << std::setw(24) << std::setprecision(16) << std::scientific << m.coefficient;
        bool any = false;
        for (std::size_t j = 0; j < m.powers.size(); ++j) {
            if (m.powers[j] == 0) continue;
            os << ' ' << names[j];
            if (m.powers[j] > 1) os << '^' << m.powers[j];
            any = true;
        }
        if (!any) os << " (constant)";
        os << '\n';
    }
}

}  // namespace snapfoam::shell
