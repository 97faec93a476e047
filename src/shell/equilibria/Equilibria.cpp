// SPDX-License-Identifier: GPL-3.0-or-later
#include "equilibria/Equilibria.hpp"

#include "core/Error.hpp"
#include "numerics/SymmetricSpectrum.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace snapfoam::shell {

namespace {

using Poly = UnivariatePolynomial;
using PolyMatrix = std::vector<std::vector<Poly>>;

// Determinant and adjugate of a small matrix of polynomials by cofactors.
Poly determinant(const PolyMatrix& M)
{
    const std::size_t n = M.size();
    if (n == 0) return Poly({1.0});
    if (n == 1) return M[0][0];
    if (n == 2) return M[0][0] * M[1][1] - M[0][1] * M[1][0];
    Poly det;
    for (std::size_t j = 0; j < n; ++j) {
        PolyMatrix minor;
        for (std::size_t r = 1; r < n; ++r) {
            std::vector<Poly> row;
            for (std::size_t c = 0; c < n; ++c)
                if (c != j) row.push_back(M[r][c]);
            minor.push_back(row);
        }
        const Poly term = M[0][j] * determinant(minor);
        det = (j % 2 == 0) ? det + term : det - term;
    }
    return det;
}

PolyMatrix adjugate(const PolyMatrix& M)
{
    const std::size_t n = M.size();
    PolyMatrix adj(n, std::vector<Poly>(n));
    if (n == 1) { adj[0][0] = Poly({1.0}); return adj; }
    for (std::size_t i = 0; i < n; ++i)
        for (std::size_t j = 0; j < n; ++j) {
            PolyMatrix minor;
            for (std::size_t r = 0; r < n; ++r) {
                if (r == i) continue;
                std::vector<Poly> row;
                for (std::size_t c = 0; c < n; ++c)
                    if (c != j) row.push_back(M[r][c]);
                minor.push_back(row);
            }
            const Poly cof = determinant(minor);
            adj[j][i] = ((i + j) % 2 == 0) ? cof : cof * -1.0;  // transpose of cofactors
        }
    return adj;
}

}  // namespace

EquilibriumFinder::EquilibriumFinder(const ShellEnergyModel& model)
    : energy_(model.total().scaled(model.coordinateScale())), scale_(model.coordinateScale()), n_(model.size())
{
    // Find the coordinate s in which the energy may be of any degree while
    // being at most quadratic in the others: no cubic or quartic tensor entry
    // may carry three or more indices other than s.
    double largest = 0.0;
    for (int i = 0; i < n_; ++i)
        for (int j = 0; j < n_; ++j)
            for (int k = 0; k < n_; ++k) {
                largest = std::max(largest, std::abs(energy_.cubic(i, j, k)));
                for (int l = 0; l < n_; ++l) largest = std::max(largest, std::abs(energy_.quartic(i, j, k, l)));
            }
    const double tol = 1e-12 * largest;
    s_ = -1;
    for (int s = 0; s < n_ && s_ < 0; ++s) {
        bool ok = true;
        for (int i = 0; i < n_ && ok; ++i)
            for (int j = 0; j < n_ && ok; ++j)
                for (int k = 0; k < n_ && ok; ++k) {
                    const int others3 = (i != s) + (j != s) + (k != s);
                    if (others3 >= 3 && std::abs(energy_.cubic(i, j, k)) > tol) ok = false;
                    for (int l = 0; l < n_ && ok; ++l)
                        if (others3 + (l != s) >= 3 && std::abs(energy_.quartic(i, j, k, l)) > tol) ok = false;
                }
        if (ok) s_ = s;
    }
    if (s_ < 0)
        throw InputError("the energy of this kinematics is not quadratic in all coordinates but one, so the "
                         "exhaustive equilibrium search does not apply; use the continuation solver instead");
    for (int i = 0; i < n_; ++i)
        if (i != s_) others_.push_back(i);

    // Coefficient polynomials in s (see the header): counting the orderings
    // of each index pattern in the symmetric tensors.
    const int s = s_;
    e_ = Poly({energy_.constant(), energy_.linear(s), 0.5 * energy_.quadratic(s, s),
               energy_.cubic(s, s, s) / 6.0, energy_.quartic(s, s, s, s) / 24.0});
    const std::size_t m = others_.size();
    f_.assign(m, Poly());
    P_.assign(m, std::vector<Poly>(m));
    for (std::size_t a = 0; a < m; ++a) {
        const int i = others_[a];
        f_[a] = Poly({energy_.linear(i), energy_.quadratic(i, s), 0.5 * energy_.cubic(i, s, s),
                      energy_.quartic(i, s, s, s) / 6.0});
        for (std::size_t b = 0; b < m; ++b) {
            const int j = others_[b];
            P_[a][b] = Poly({energy_.quadratic(i, j), energy_.cubic(i, j, s), 0.5 * energy_.quartic(i, j, s, s)});
        }
    }

    // Load-independent parts of G (see eliminationPolynomial for the algebra).
    const Poly d = determinant(P_);
    const PolyMatrix adj = adjugate(P_);
    PolyMatrix dP(m, std::vector<Poly>(m));
    for (std::size_t a = 0; a < m; ++a)
        for (std::size_t b = 0; b < m; ++b) dP[a][b] = P_[a][b].derivative();
    std::vector<Poly> df(m), u0(m);
    for (std::size_t a = 0; a < m; ++a) {
        df[a] = f_[a].derivative();
        for (std::size_t b = 0; b < m; ++b) u0[a] = u0[a] + adj[a][b] * f_[b];
    }
    // bilinear(x, y) = x.P'.y for polynomial vectors
    auto bilinear = [&](const std::vector<Poly>& x, const std::vector<Poly>& y) {
        Poly r;
        for (std::size_t a = 0; a < m; ++a)
            for (std::size_t b = 0; b < m; ++b) r = r + x[a] * dP[a][b] * y[b];
        return r;
    };
    auto column = [&](std::size_t b) {
        std::vector<Poly> col(m);
        for (std::size_t a = 0; a < m; ++a) col[a] = adj[a][b];
        return col;
    };
    Poly dfu0;
    for (std::size_t a = 0; a < m; ++a) dfu0 = dfu0 + df[a] * u0[a];
    K0_ = d * d * e_.derivative() - d * dfu0 + bilinear(u0, u0) * 0.5;
    Ks_ = d * d * -1.0;
    K1_.assign(m, Poly());
    K2_.assign(m, std::vector<Poly>(m));
    for (std::size_t b = 0; b < m; ++b) {
        const std::vector<Poly> Ab = column(b);
        Poly dfA;
        for (std::size_t a = 0; a < m; ++a) dfA = dfA + df[a] * Ab[a];
        K1_[b] = d * dfA - bilinear(Ab, u0);
        for (std::size_t c = 0; c < m; ++c) K2_[b][c] = bilinear(Ab, column(c)) * 0.5;
    }
}

UnivariatePolynomial EquilibriumFinder::eliminationPolynomial(const Eigen::Ref<const Eigen::VectorXd>& Q) const
{
    SNAPFOAM_ASSERT(Q.size() == n_, "load has the wrong size");
    // The load shifts the linear terms (E - Q.q): f -> f - Q_p, e' -> e' - Q_s.
    // With u = adj(P)(f - Q_p) and p = -u/d, d^2 dE/ds = d^2 e' - d f'.u + 1/2 u.P'.u,
    // which expands to the precomputed K polynomials.
    const Eigen::VectorXd Qs = Q.cwiseProduct(scale_);
    std::vector<double> g = K0_.coefficients();
    auto accumulate = [&g](const Poly& p, double w) {
        const auto& c = p.coefficients();
        if (g.size() < c.size()) g.resize(c.size(), 0.0);
        for (std::size_t i = 0; i < c.size(); ++i) g[i] += w * c[i];
    };
    accumulate(Ks_, Qs[s_]);
    const std::size_t m = others_.size();
    for (std::size_t a = 0; a < m; ++a) {
        const double qa = Qs[others_[a]];
        if (qa == 0.0) continue;
        accumulate(K1_[a], qa);
        for (std::size_t b = 0; b < m; ++b) accumulate(K2_[a][b], qa * Qs[others_[b]]);
    }
    return Poly(std::move(g)).trimmed(1e-15);
}

double equilibriumResidual(const EnergyPolynomial& energy, const Eigen::VectorXd& qs, const Eigen::VectorXd& Qs)
{
    const int n = energy.size();
    double e;
    Eigen::VectorXd g(n);
    Eigen::MatrixXd H(n, n);
    energy.evaluate(qs, e, g, H);
    // Relative to the size of the terms that cancel at equilibrium.
    double linear = 0.0;
    for (int i = 0; i < n; ++i) linear += energy.linear(i) * energy.linear(i);
    const double size = H.norm() * qs.norm() + Qs.norm() + std::sqrt(linear) + 1e-300;
    return (g - Qs).norm() / size;
}

double polishEquilibrium(const EnergyPolynomial& energy, Eigen::VectorXd& qs, const Eigen::VectorXd& Qs,
                         int maxIterations)
{
    const int n = energy.size();
    double e;
    Eigen::VectorXd g(n);
    Eigen::MatrixXd H(n, n);
    double best = equilibriumResidual(energy, qs, Qs);
    for (int it = 0; it < maxIterations && best > 1e-15; ++it) {
        energy.evaluate(qs, e, g, H);
        Eigen::VectorXd step;
        // A singular Hessian (at a fold) stops the polish; its residual then decides.
        if (!solveRegular(H, g - Qs, step)) break;
        const Eigen::VectorXd trial = qs - step;
        const double r = equilibriumResidual(energy, trial, Qs);
        if (!(r < best)) break;  // Newton no longer improving: at rounding level
        qs = trial;
        best = r;
    }
    return best;
}

double EquilibriumFinder::relativeResidual(const Eigen::VectorXd& qs, const Eigen::VectorXd& Qs) const
{
    return equilibriumResidual(energy_, qs, Qs);
}

double EquilibriumFinder::polish(Eigen::VectorXd& q, const Eigen::Ref<const Eigen::VectorXd>& Q,
                                 int maxIterations) const
{
    Eigen::VectorXd qs = q.cwiseQuotient(scale_);
    const double best = polishEquilibrium(energy_, qs, Q.cwiseProduct(scale_), maxIterations);
    q = qs.cwiseProduct(scale_);
    return best;
}

Equilibrium EquilibriumFinder::classify(const Eigen::VectorXd& qs, const Eigen::VectorXd& Qs) const
{
    Equilibrium eq;
    double e;
    Eigen::VectorXd g(n_);
    Eigen::MatrixXd H(n_, n_);
    energy_.evaluate(qs, e, g, H);
    eq.q = qs.cwiseProduct(scale_);
    eq.energy = e - Qs.dot(qs);
    eq.smallestEigenvalue = smallestEigenvalue(H, "stability of an equilibrium");
    eq.stable = eq.smallestEigenvalue > 0.0;
    eq.residual = relativeResidual(qs, Qs);
    return eq;
}

EquilibriumSet EquilibriumFinder::solve(const Eigen::Ref<const Eigen::VectorXd>& Q) const
{
    SNAPFOAM_ASSERT(Q.size() == n_, "load has the wrong size");
    for (Eigen::Index i = 0; i < Q.size(); ++i) requireFinite(Q[i], "generalised force " + std::to_string(i));
    const Eigen::VectorXd Qs = Q.cwiseProduct(scale_);
    EquilibriumSet out;
    const std::vector<double> roots = realRoots(eliminationPolynomial(Q));
    out.candidates = static_cast<int>(roots.size());
    const std::size_t m = others_.size();
    for (double s : roots) {
        Eigen::MatrixXd P(m, m);
        Eigen::VectorXd f(m);
        for (std::size_t a = 0; a < m; ++a) {
            f[static_cast<Eigen::Index>(a)] = f_[a](s) - Qs[others_[a]];
            for (std::size_t b = 0; b < m; ++b) P(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(b)) = P_[a][b](s);
        }
        // The elimination rests on P(s) being positive definite; if it is not
        // at a root, the other coordinates are not determined by s.
        const Eigen::LLT<Eigen::MatrixXd> llt(P);
        if (llt.info() != Eigen::Success)
            throw ConvergenceError("exhaustive equilibrium search: the matrix of the eliminated coordinates is not "
                                   "positive definite at the root s = " + std::to_string(s)
                                   + " (Cholesky failed), so the elimination does not apply there");
        const Eigen::VectorXd p = -llt.solve(f);
        Eigen::VectorXd qs(n_);
        qs[s_] = s;
        for (std::size_t a = 0; a < m; ++a) qs[others_[a]] = p[static_cast<Eigen::Index>(a)];
        Eigen::VectorXd q = qs.cwiseProduct(scale_);
        const double r = polish(q, Q);
        if (!(r <= residualTolerance)) { ++out.rejected; continue; }
        Equilibrium eq = classify(q.cwiseQuotient(scale_), Qs);
        // Two roots may polish onto one equilibrium next to a fold.
        bool duplicate = false;
        for (const auto& other : out.equilibria)
            if ((other.q - eq.q).cwiseQuotient(scale_).norm() < 1e-7 * (1.0 + eq.q.cwiseQuotient(scale_).norm()))
                duplicate = true;
        if (!duplicate) out.equilibria.push_back(eq);
    }
    return out;
}

}  // namespace snapfoam::shell
