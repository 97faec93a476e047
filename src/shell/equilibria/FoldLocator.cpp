// SPDX-License-Identifier: GPL-3.0-or-later
#include "equilibria/FoldLocator.hpp"

#include "core/Error.hpp"
#include "numerics/SymmetricSpectrum.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <sstream>

namespace snapfoam::shell {

FoldLocator::FoldLocator(const ShellEnergyModel& model, const Eigen::Ref<const Eigen::VectorXd>& g)
    : energy_(model.total().scaled(model.coordinateScale())), scale_(model.coordinateScale()),
      direction_(g.cwiseProduct(model.coordinateScale()))
{
    if (g.size() != model.size()) throw InputError("load direction has the wrong number of coordinates");
    if (!g.allFinite() || g.norm() == 0.0) throw InputError("load direction must be finite and non-zero");
}

FoldPoint FoldLocator::locate(const Eigen::Ref<const Eigen::VectorXd>& qGuess, double loadGuess,
                              int maxIterations) const
{
    const int n = energy_.size();
    const Eigen::VectorXd q = qGuess.cwiseQuotient(scale_);
    double e;
    Eigen::VectorXd g(n);
    Eigen::MatrixXd H(n, n);
    energy_.evaluate(q, e, g, H);
    // The eigenvector whose eigenvalue is nearest zero.
    const auto eig = symmetricSpectrum(H, "fold location (softest mode of the guess)");
    Eigen::Index k;
    eig.eigenvalues().cwiseAbs().minCoeff(&k);
    return locate(qGuess, loadGuess, eig.eigenvectors().col(k), maxIterations);
}

FoldPoint FoldLocator::locate(const Eigen::Ref<const Eigen::VectorXd>& qGuess, double loadGuess,
                              const Eigen::Ref<const Eigen::VectorXd>& modeGuess, int maxIterations) const
{
    const int n = energy_.size();
    SNAPFOAM_ASSERT(modeGuess.size() == n && qGuess.size() == n, "fold guess has the wrong size");
    Eigen::VectorXd q = qGuess.cwiseQuotient(scale_);
    double F = loadGuess;
    double e;
    Eigen::VectorXd g(n);
    Eigen::MatrixXd H(n, n);
    Eigen::VectorXd v = modeGuess.normalized();
    const Eigen::VectorXd l = v;  // normalisation l.v = 1 keeps v away from 0

    std::ostringstream history;
    FoldPoint out;
    for (int it = 0; it <= maxIterations; ++it) {
        energy_.evaluate(q, e, g, H);
        Eigen::VectorXd R(2 * n + 1);
        R.head(n) = g - F * direction_;
        R.segment(n, n) = H * v;
        R[2 * n] = l.dot(v) - 1.0;
        const double size = H.norm() * (q.norm() + 1.0) + std::abs(F) * direction_.norm();
        const double residual = std::max(R.head(n).norm() / size, R.tail(n + 1).norm() / (H.norm() + 1.0));
        history << ' ' << residual;
        if (residual < 1e-13 || (it == maxIterations && residual < 1e-10)) {
            out.q = q.cwiseProduct(scale_);
            out.load = F;
            out.mode = v.normalized();
            out.iterations = it;
            out.residual = residual;
            return out;
        }
        if (it == maxIterations) break;
        Eigen::MatrixXd J = Eigen::MatrixXd::Zero(2 * n + 1, 2 * n + 1);
        J.block(0, 0, n, n) = H;
        J.block(0, n, n, 1) = -direction_;
        J.block(n, 0, n, n) = energy_.hessianDirectionalDerivative(q, v);
        J.block(n, n + 1, n, n) = H;
        J.block(2 * n, n + 1, 1, n) = l.transpose();
        Eigen::VectorXd dz;
        if (!solveRegular(J, R, dz)) {  // a singular extended system: not a simple fold
            history << " (singular extended Jacobian)";
            break;
        }
        q -= dz.head(n);
        F -= dz[n];
        v -= dz.tail(n);
    }
    throw ConvergenceError("fold location did not converge from F = " + std::to_string(loadGuess)
                           + "; residual history:" + history.str());
}

FoldPoint FoldLocator::locateFromPair(const EquilibriumFinder& finder, const Eigen::Ref<const Eigen::VectorXd>& qA,
                                      const Eigen::Ref<const Eigen::VectorXd>& qB, double load) const
{
    const int s = finder.eliminatedCoordinate();
    const Eigen::VectorXd g = direction_.cwiseQuotient(scale_);
    // G is quadratic in F, so central differences in F are exact up to rounding.
    auto G = [&](double F) { return finder.eliminationPolynomial(F * g); };
    double t = 0.5 * (qA[s] + qB[s]) / scale_[s];
    double F = load;
    bool converged = false;
    std::ostringstream history;
    for (int it = 0; it < 60 && !converged; ++it) {
        const double h = 1e-3 * std::max(1.0, std::abs(F));
        const UnivariatePolynomial G0 = G(F), Gp = G(F + h), Gm = G(F - h);
        const UnivariatePolynomial d0 = G0.derivative(), dp = Gp.derivative(), dm = Gm.derivative();
        const double r1 = G0(t), r2 = d0(t);
        Eigen::Matrix2d J;
        J << d0(t), (Gp(t) - Gm(t)) / (2 * h), d0.derivative()(t), (dp(t) - dm(t)) / (2 * h);
        history << " (" << t << ", " << F << ")";
        Eigen::VectorXd dz;
        if (!solveRegular(J, Eigen::Vector2d(r1, r2), dz)) {
            history << " singular Jacobian";
            break;
        }
        t -= dz[0];
        F -= dz[1];
        converged = std::abs(dz[0]) < 1e-13 * std::max(1.0, std::abs(t)) && std::abs(dz[1]) < 1e-13 * std::max(1.0, std::abs(F));
    }
    if (!converged)
        throw ConvergenceError("fold on the elimination curve did not converge from F = " + std::to_string(load)
                               + "; (s, F) history:" + history.str());
    // The equilibrium at the fold: the root of G nearest t, polished.
    const EquilibriumSet set = finder.solve(F * g);
    const Equilibrium* best = nullptr;
    for (const auto& eq : set.equilibria)
        if (!best || std::abs(eq.q[s] / scale_[s] - t) < std::abs(best->q[s] / scale_[s] - t)) best = &eq;
    Eigen::VectorXd q0;
    if (best && std::abs(best->q[s] / scale_[s] - t) < 1e-3 * std::max(1.0, std::abs(t))) {
        q0 = best->q;
    } else {
        // Rounding can hide the double root; take the midpoint of the pair.
        q0 = 0.5 * (qA + qB);
    }
    return locate(q0, F);
}

}  // namespace snapfoam::shell
