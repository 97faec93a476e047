// SPDX-License-Identifier: GPL-3.0-or-later
#include "homotopy/GradientSystem.hpp"

#include "core/Error.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <string>

namespace snapfoam::shell {

namespace {
constexpr double kZeroPiece = 1e-13;  // relative to the equation's largest coefficient
}

GradientSystem::GradientSystem(const EnergyPolynomial& energy,
                               const Eigen::Ref<const Eigen::VectorXd>& load)
    : n_(energy.size())
{
    if (load.size() != n_)
        throw InputError("homotopy: the load has " + std::to_string(load.size())
                         + " entries, the energy " + std::to_string(n_) + " coordinates");
    for (int i = 0; i < n_; ++i) requireFinite(load[i], "homotopy load[" + std::to_string(i) + "]");
    const std::size_t n = static_cast<std::size_t>(n_);
    p0_.resize(n_);
    c2_.resize(n_, n_);
    c3_.assign(n * n * n, 0.0);
    c4_.assign(n * n * n * n, 0.0);
    degree_.assign(n, 0);
    for (int i = 0; i < n_; ++i) {
        double m[4] = {0, 0, 0, 0};
        p0_[i] = energy.linear(i) - load[i];
        m[0] = std::abs(p0_[i]);
        for (int j = 0; j < n_; ++j) {
            c2_(i, j) = energy.quadratic(i, j);
            m[1] = std::max(m[1], std::abs(c2_(i, j)));
            for (int k = 0; k < n_; ++k) {
                const double c3 = energy.cubic(i, j, k);
                c3_[(static_cast<std::size_t>(i) * n + j) * n + k] = c3;
                m[2] = std::max(m[2], std::abs(c3));
                for (int l = 0; l < n_; ++l) {
                    const double c4 = energy.quartic(i, j, k, l);
                    c4_[((static_cast<std::size_t>(i) * n + j) * n + k) * n + l] = c4;
                    m[3] = std::max(m[3], std::abs(c4));
                }
            }
        }
        const double largest = *std::max_element(m, m + 4);
        for (int k = 3; k >= 1; --k)
            if (m[k] > kZeroPiece * largest) {
                degree_[static_cast<std::size_t>(i)] = k;
                break;
            }
        if (degree_[static_cast<std::size_t>(i)] == 0)
            throw InputError("homotopy: equilibrium equation " + std::to_string(i)
                             + " does not depend on the coordinates (a coordinate without stiffness)");
    }
}

std::vector<std::vector<Monomial>> GradientSystem::monomials() const
{
    const std::size_t n = static_cast<std::size_t>(n_);
    std::vector<std::vector<Monomial>> out(n);
    for (int i = 0; i < n_; ++i) {
        std::map<std::vector<int>, double> terms;
        std::vector<int> p(n, 0);
        terms[p] += p0_[i];
        for (int j = 0; j < n_; ++j) {
            p.assign(n, 0);
            ++p[j];
            terms[p] += c2_(i, j);
            for (int k = 0; k < n_; ++k) {
                p.assign(n, 0);
                ++p[j];
                ++p[k];
                terms[p] += 0.5 * c3_[(static_cast<std::size_t>(i) * n + j) * n + k];
                for (int l = 0; l < n_; ++l) {
                    std::vector<int> q = p;
                    ++q[l];
                    terms[q] += c4_[((static_cast<std::size_t>(i) * n + j) * n + k) * n + l] / 6.0;
                }
            }
        }
        for (const auto& [powers, c] : terms) {
            int degree = 0;
            for (int e : powers) degree += e;
            if (c != 0.0 && degree <= degree_[static_cast<std::size_t>(i)])
                out[static_cast<std::size_t>(i)].push_back({powers, c});
        }
    }
    return out;
}

double GradientSystem::totalDegree() const
{
    double d = 1.0;
    for (int k : degree_) d *= k;
    return d;
}

void GradientSystem::pieces(const Eigen::Ref<const Eigen::VectorXcd>& x, Eigen::MatrixXcd& P,
                            std::vector<Eigen::MatrixXcd>* G) const
{
    const std::size_t n = static_cast<std::size_t>(n_);
    P.setZero(n_, 4);
    if (G) {
        G->assign(4, Eigen::MatrixXcd::Zero(n_, n_));
    }
    Eigen::MatrixXcd S(n_, n_), T(n_, n_);  // S_ij = C3_ijk x_k, T_ij = C4_ijkl x_k x_l
    for (int i = 0; i < n_; ++i) {
        for (int j = 0; j < n_; ++j) {
            std::complex<double> s = 0.0, t = 0.0;
            const std::size_t ij = static_cast<std::size_t>(i) * n + j;
            for (int k = 0; k < n_; ++k) {
                s += c3_[ij * n + k] * x[k];
                const double* row = &c4_[(ij * n + k) * n];
                std::complex<double> tk = 0.0;
                for (int l = 0; l < n_; ++l) tk += row[l] * x[l];
                t += tk * x[k];
            }
            S(i, j) = s;
            T(i, j) = t;
        }
        P(i, 0) = p0_[i];
        P(i, 1) = c2_.row(i).cast<std::complex<double>>() * x;
        P(i, 2) = 0.5 * (S.row(i) * x)(0);
        P(i, 3) = (T.row(i) * x)(0) / 6.0;
    }
    if (G) {
        (*G)[1] = c2_.cast<std::complex<double>>();
        (*G)[2] = S;
        (*G)[3] = 0.5 * T;
    }
}

void GradientSystem::evaluate(const Eigen::Ref<const Eigen::VectorXcd>& x, Eigen::VectorXcd& F,
                              Eigen::MatrixXcd* J) const
{
    SNAPFOAM_ASSERT(x.size() == n_, "homotopy: wrong size of x");
    Eigen::MatrixXcd P;
    std::vector<Eigen::MatrixXcd> G;
    pieces(x, P, J ? &G : nullptr);
    F = P.rowwise().sum();
    if (J) *J = G[1] + G[2] + G[3];
}

Eigen::MatrixXd GradientSystem::jacobianMagnitude(const Eigen::Ref<const Eigen::VectorXcd>& x) const
{
    Eigen::MatrixXcd P;
    std::vector<Eigen::MatrixXcd> G;
    pieces(x, P, &G);
    return G[1].cwiseAbs() + G[2].cwiseAbs() + G[3].cwiseAbs();
}

void GradientSystem::evaluateHomogeneous(const Eigen::Ref<const Eigen::VectorXcd>& X,
                                         Eigen::VectorXcd& F, Eigen::MatrixXcd* J) const
{
    SNAPFOAM_ASSERT(X.size() == n_ + 1, "homotopy: wrong size of X");
    // x0^0 .. x0^3 by multiplication (a complex power goes through the log,
    // undefined at x0 = 0, which is where the paths at infinity end)
    const std::complex<double> x0 = X[0];
    const std::complex<double> x0p[4] = {1.0, x0, x0 * x0, x0 * x0 * x0};
    Eigen::MatrixXcd P;
    std::vector<Eigen::MatrixXcd> G;
    pieces(X.tail(n_), P, J ? &G : nullptr);
    F.resize(n_);
    if (J) J->setZero(n_, n_ + 1);
    for (int i = 0; i < n_; ++i) {
        const int d = degree_[static_cast<std::size_t>(i)];
        std::complex<double> f = 0.0, df0 = 0.0;
        for (int k = 0; k <= d; ++k) {
            const int e = d - k;  // power of x0
            f += x0p[e] * P(i, k);
            if (e > 0) df0 += double(e) * x0p[e - 1] * P(i, k);
            if (J && k >= 1) J->row(i).tail(n_) += x0p[e] * G[static_cast<std::size_t>(k)].row(i);
        }
        F[i] = f;
        if (J) (*J)(i, 0) = df0;
    }
}

}  // namespace snapfoam::shell
