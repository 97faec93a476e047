// SPDX-License-Identifier: GPL-3.0-or-later
#include "equilibria/Continuation.hpp"

#include "core/Error.hpp"
#include "equilibria/BorderedSystem.hpp"
#include "numerics/SymmetricSpectrum.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <optional>

namespace snapfoam::shell {

namespace {

// The residual in scaled unknowns z = (q / scale, lambda / lambdaScale).
class ScaledSystem {
public:
    ScaledSystem(const ShellEnergyModel& model, const LoadModel& load, double lambdaScale)
        : energy_(model.total().scaled(model.coordinateScale())), scale_(model.coordinateScale()),
          load_(load), lambdaScale_(lambdaScale), n_(model.size())
    {
    }
    int size() const { return n_; }

    // R(z) and J = [dR/dx, dR/dmu] (n x (n + 1)).
    void evaluate(const Eigen::VectorXd& z, Eigen::VectorXd& R, Eigen::MatrixXd& J, Eigen::MatrixXd& Rx) const
    {
        const Eigen::VectorXd x = z.head(n_);
        const double lambda = z[n_] * lambdaScale_;
        const Eigen::VectorXd q = x.cwiseProduct(scale_);
        double e;
        Eigen::VectorXd g(n_);
        Eigen::MatrixXd H(n_, n_);
        energy_.evaluate(x, e, g, H);
        const Eigen::VectorXd c = load_.forces(q).cwiseProduct(scale_);
        const Eigen::MatrixXd dc = scale_.asDiagonal() * load_.forceJacobian(q) * scale_.asDiagonal();
        R = g - lambda * c;
        Rx = H - lambda * dc;
        J.resize(n_, n_ + 1);
        J.leftCols(n_) = Rx;
        J.col(n_) = -lambdaScale_ * c;
        residualScale_ = H.norm() * (x.norm() + 1.0) + std::abs(lambda) * c.norm();
    }
    double relative(const Eigen::VectorXd& R) const { return R.norm() / residualScale_; }

    ContinuationPoint point(const Eigen::VectorXd& z) const
    {
        Eigen::VectorXd R;
        Eigen::MatrixXd J, Rx;
        evaluate(z, R, J, Rx);
        ContinuationPoint p;
        p.q = z.head(n_).cwiseProduct(scale_);
        p.lambda = z[n_] * lambdaScale_;
        const Eigen::MatrixXd sym = 0.5 * (Rx + Rx.transpose());
        p.smallestEigenvalue = smallestEigenvalue(sym, "continuation: stability at lambda = " + std::to_string(p.lambda));
        p.stable = p.smallestEigenvalue > 0;
        return p;
    }

    // Unit tangent, oriented along `previous`.
    Eigen::VectorXd tangent(const Eigen::VectorXd& z, const Eigen::VectorXd& previous) const
    {
        Eigen::VectorXd R;
        Eigen::MatrixXd J, Rx;
        evaluate(z, R, J, Rx);
        const auto t = unitTangent(J, previous);
        if (!t)
            throw ConvergenceError("continuation: the tangent is undefined at lambda = "
                                   + std::to_string(z[n_] * lambdaScale_)
                                   + " (singular extended Jacobian: a bifurcation, not a regular point)");
        return *t;
    }

    // Newton on R(z) = 0, normal . (z - anchor) = offset. nullopt on failure.
    std::optional<Eigen::VectorXd> correct(Eigen::VectorXd z, const Eigen::VectorXd& anchor,
                                           const Eigen::VectorXd& normal, double offset, int& iterations) const
    {
        Eigen::VectorXd R;
        Eigen::MatrixXd J, Rx;
        double previous = 1e300;
        for (iterations = 0; iterations < 12; ++iterations) {
            evaluate(z, R, J, Rx);
            const double r = relative(R);
            const double c = normal.dot(z - anchor) - offset;
            if (r < 1e-12 && std::abs(c) < 1e-12) return z;
            if (iterations > 3 && r > 0.5 * previous) return std::nullopt;  // not converging quadratically
            previous = r;
            const auto dz = borderedNewtonStep(J, normal, R, c);
            if (!dz) return std::nullopt;  // the caller shortens the step
            z -= *dz;
        }
        evaluate(z, R, J, Rx);
        if (relative(R) < 1e-10) return z;
        return std::nullopt;
    }

private:
    EnergyPolynomial energy_;
    Eigen::VectorXd scale_;
    const LoadModel& load_;
    double lambdaScale_;
    int n_;
    mutable double residualScale_ = 1.0;
};

// The fold between za (tangent ta, d lambda/ds > 0 side) and zb: root of the
// lambda-component of the tangent along the plane family ta.(z - za) = sigma.
// Throws ConvergenceError (naming the load and the residual) when the root
// is not located: a fold is never reported at an unconverged iterate.
Eigen::VectorXd locateFold(const ScaledSystem& sys, const Eigen::VectorXd& za, const Eigen::VectorXd& ta,
                           const Eigen::VectorXd& zb, double lambdaScale)
{
    const int n = sys.size();
    const double sigmaB = ta.dot(zb - za);
    double a = 0.0, b = sigmaB, fa = ta[n], fb = sys.tangent(zb, ta)[n];
    Eigen::VectorXd best = (std::abs(fa) < std::abs(fb)) ? za : zb;
    double bestValue = std::min(std::abs(fa), std::abs(fb));
    Eigen::VectorXd guess = za;
    int side = 0;
    for (int it = 0; it < 200; ++it) {
        if (bestValue < 1e-13 || std::abs(b - a) <= 1e-14 * std::max(1.0, std::abs(sigmaB))) return best;
        // Illinois-modified regula falsi: superlinear and always bracketed.
        double s = (a * fb - b * fa) / (fb - fa);
        if (!(s > std::min(a, b) && s < std::max(a, b))) s = 0.5 * (a + b);
        int iterations;
        auto z = sys.correct(guess + (s - ta.dot(guess - za)) * ta, za, ta, s, iterations);
        if (!z) {  // once more from the bracket's midpoint, on the straight line
            s = 0.5 * (a + b);
            z = sys.correct(za + s * ta, za, ta, s, iterations);
            if (!z) break;
        }
        const double f = sys.tangent(*z, ta)[n];
        guess = *z;
        if (std::abs(f) < bestValue) { bestValue = std::abs(f); best = *z; }
        if ((f > 0) == (fa > 0)) {
            a = s; fa = f;
            if (side == -1) fb *= 0.5;
            side = -1;
        } else {
            b = s; fb = f;
            if (side == 1) fa *= 0.5;
            side = 1;
        }
    }
    Eigen::VectorXd R;
    Eigen::MatrixXd J, Rx;
    sys.evaluate(best, R, J, Rx);
    throw ConvergenceError("continuation: the fold near lambda = " + std::to_string(best[n] * lambdaScale)
                           + " was not located (d lambda/ds = " + std::to_string(bestValue)
                           + " at the best iterate, bracket [" + std::to_string(a) + ", " + std::to_string(b)
                           + "], relative residual " + std::to_string(sys.relative(R)) + ")");
}

}  // namespace

ContinuationResult continueEquilibria(const ShellEnergyModel& model, const LoadModel& load,
                                      const Eigen::Ref<const Eigen::VectorXd>& q0, double lambda0,
                                      const ContinuationOptions& options)
{
    const int n = model.size();
    if (q0.size() != n) throw InputError("continuation: start state has the wrong number of coordinates");
    if (!q0.allFinite() || !std::isfinite(lambda0)) throw InputError("continuation: start is not finite");
    requirePositive(options.lambdaScale, "continuation lambdaScale");
    requirePositive(options.initialStep, "continuation initialStep");

    const ScaledSystem sys(model, load, options.lambdaScale);
    Eigen::VectorXd z(n + 1);
    z.head(n) = q0.cwiseQuotient(model.coordinateScale());
    z[n] = lambda0 / options.lambdaScale;
    // Make the start an equilibrium (lambda fixed).
    {
        Eigen::VectorXd normal = Eigen::VectorXd::Zero(n + 1);
        normal[n] = 1.0;
        int it;
        const auto zc = sys.correct(z, z, normal, 0.0, it);
        if (!zc) throw ConvergenceError("continuation: the start is not near an equilibrium");
        z = *zc;
    }
    if (options.initialDirection != 1 && options.initialDirection != -1)
        throw InputError("continuation: initialDirection must be +1 or -1");
    Eigen::VectorXd up = Eigen::VectorXd::Zero(n + 1);
    up[n] = options.initialDirection;
    Eigen::VectorXd t = sys.tangent(z, up);

    ContinuationResult out;
    out.points.push_back(sys.point(z));
    if (options.stopAt && options.stopAt(out.points.back())) {
        out.stopReason = "stopAt: the start point";
        return out;
    }
    double ds = options.initialStep;
    for (int step = 0; step < options.maxSteps; ++step) {
        int iterations = 0;
        const Eigen::VectorXd predictor = z + ds * t;
        const auto next = sys.correct(predictor, z, t, ds, iterations);
        if (!next) {
            ++out.rejectedSteps;
            ds *= 0.5;
            if (ds < options.minStep && options.stopOnFailure) {
                out.stopReason = "failed: corrector failed at the minimum step near lambda = "
                                 + std::to_string(z[n] * options.lambdaScale);
                return out;
            }
            if (ds < options.minStep)
                throw ConvergenceError("continuation: corrector failed at the minimum step near lambda = "
                                       + std::to_string(z[n] * options.lambdaScale));
            continue;
        }
        Eigen::VectorXd tNext;
        try {
            tNext = sys.tangent(*next, t);
            if ((t[n] > 0) != (tNext[n] > 0) && out.folds.size() < static_cast<std::size_t>(options.maxFolds)) {
                const Eigen::VectorXd zf = locateFold(sys, z, t, *next, options.lambdaScale);
                out.folds.push_back(sys.point(zf));
                out.foldIsMaximum.push_back(t[n] > 0 ? 1 : 0);
                out.foldAfterPoint.push_back(static_cast<int>(out.points.size()) - 1);
            }
        } catch (const ConvergenceError& e) {
            if (!options.stopOnFailure) throw;
            out.stopReason = std::string("failed: ") + e.what();
            return out;
        }
        z = *next;
        t = tNext;
        out.points.push_back(sys.point(z));
        if (options.stopAt && options.stopAt(out.points.back())) {
            out.stopReason = "stopAt";
            return out;
        }
        if (iterations <= 3) ds = std::min(options.maxStep, 1.5 * ds);
        const double lambda = z[n] * options.lambdaScale;
        if (lambda > options.lambdaMax || lambda < options.lambdaMin) {
            out.stopReason = "load parameter left [" + std::to_string(options.lambdaMin) + ", "
                             + std::to_string(options.lambdaMax) + "]";
            return out;
        }
        if (out.folds.size() >= static_cast<std::size_t>(options.maxFolds)) {
            out.stopReason = "found the requested number of folds";
            return out;
        }
    }
    out.stopReason = "reached the maximum number of steps";
    return out;
}

}  // namespace snapfoam::shell
