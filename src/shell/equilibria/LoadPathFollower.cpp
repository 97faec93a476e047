// SPDX-License-Identifier: GPL-3.0-or-later
#include "equilibria/LoadPathFollower.hpp"

#include "core/Error.hpp"
#include "equilibria/BorderedSystem.hpp"
#include "numerics/SymmetricSpectrum.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <sstream>

namespace snapfoam::shell {

namespace {
// Relative residual a start may have (rounding of grad E at a converged
// state is ~1e-15; a state off its branch is off by far more).
constexpr double startTolerance = 1e-8;
}  // namespace

// Unknowns z = (x, u): x = q / scale, u = t L, with L the distance in x the
// start moves per unit t, so that both parts of the arclength are O(1).
class LoadPathFollower::System {
public:
    System(const ShellEnergyModel& model, const Eigen::VectorXd& start, const Eigen::VectorXd& end)
        : energy_(model.total().scaled(model.coordinateScale())), scale_(model.coordinateScale()),
          f0_(start.cwiseProduct(scale_)), d_((end - start).cwiseProduct(scale_)), n_(model.size())
    {
    }
    int n() const { return n_; }
    double L = 1.0;

    double t(const Eigen::VectorXd& z) const { return z[n_] / L; }
    Eigen::VectorXd q(const Eigen::VectorXd& z) const { return z.head(n_).cwiseProduct(scale_); }
    Eigen::VectorXd x(const Eigen::VectorXd& q) const { return q.cwiseQuotient(scale_); }
    const Eigen::VectorXd& loadChange() const { return d_; }

    // R = grad E(x) - f0 - t d and J = [H, -d / L]; returns the relative residual.
    double evaluate(const Eigen::VectorXd& z, Eigen::VectorXd& R, Eigen::MatrixXd& J, Eigen::MatrixXd& H) const
    {
        const Eigen::VectorXd xz = z.head(n_);
        double e;
        Eigen::VectorXd g(n_);
        H.resize(n_, n_);
        energy_.evaluate(xz, e, g, H);
        const Eigen::VectorXd f = f0_ + t(z) * d_;
        R = g - f;
        J.resize(n_, n_ + 1);
        J.leftCols(n_) = H;
        J.col(n_) = -d_ / L;
        return R.norm() / (H.norm() * (xz.norm() + 1.0) + f.norm());
    }
    double residual(const Eigen::VectorXd& z) const
    {
        Eigen::VectorXd R;
        Eigen::MatrixXd J, H;
        return evaluate(z, R, J, H);
    }

    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> spectrum(const Eigen::VectorXd& z) const
    {
        return symmetricSpectrum(energy_.hessian(z.head(n_)), "load path: stability at t = " + std::to_string(t(z)));
    }
    double smallestEigenvalue(const Eigen::VectorXd& z) const { return spectrum(z).eigenvalues()[0]; }

    // Unit tangent of the branch, oriented along `previous`.
    Eigen::VectorXd tangent(const Eigen::VectorXd& z, const Eigen::VectorXd& previous) const
    {
        Eigen::VectorXd R;
        Eigen::MatrixXd J, H;
        evaluate(z, R, J, H);
        const auto tan = unitTangent(J, previous);
        if (!tan) {
            std::ostringstream msg;
            msg << "load path: the tangent of the branch is undefined at t = " << t(z)
                << " (singular extended Jacobian: not a regular point of the branch)";
            throw ConvergenceError(msg.str());
        }
        return *tan;
    }

    // Newton on R(z) = 0, normal.(z - anchor) = offset. Empty on failure.
    std::optional<Eigen::VectorXd> correct(Eigen::VectorXd z, const Eigen::VectorXd& anchor,
                                           const Eigen::VectorXd& normal, double offset, int& iterations) const
    {
        Eigen::VectorXd R;
        Eigen::MatrixXd J, H;
        double previous = 1e300;
        for (iterations = 0; iterations < 15; ++iterations) {
            const double r = evaluate(z, R, J, H);
            const double c = normal.dot(z - anchor) - offset;
            if (r < 1e-13 && std::abs(c) < 1e-13) return z;
            if (iterations > 3 && r > 0.5 * previous) break;  // not converging quadratically
            previous = r;
            const auto dz = borderedNewtonStep(J, normal, R, c);
            if (!dz) return std::nullopt;
            z -= *dz;
        }
        // Rounding may stall Newton just above the strict target; accept a
        // residual that is still small, never a large one.
        if (residual(z) < 1e-11 && std::abs(normal.dot(z - anchor) - offset) < 1e-11) return z;
        return std::nullopt;
    }

    // x' = H^-1 d at a stable start: how far x moves per unit t.
    double distancePerLoad(const Eigen::VectorXd& x0) const
    {
        const Eigen::LDLT<Eigen::MatrixXd> ldlt(energy_.hessian(x0));
        SNAPFOAM_ASSERT(ldlt.info() == Eigen::Success, "LDLT of a positive definite Hessian failed");
        const Eigen::VectorXd dx = ldlt.solve(d_);
        return dx.allFinite() ? dx.norm() : 0.0;
    }

private:
    EnergyPolynomial energy_;
    Eigen::VectorXd scale_, f0_, d_;
    int n_;
};

LoadPathFollower::LoadPathFollower(const ShellEnergyModel& model, const Eigen::Ref<const Eigen::VectorXd>& startForces,
                                   const Eigen::Ref<const Eigen::VectorXd>& endForces, const PathFollowOptions& options)
    : model_(model), start_(startForces), end_(endForces), options_(options)
{
    const int n = model.size();
    if (startForces.size() != n || endForces.size() != n)
        throw InputError("load path: forces need " + std::to_string(n) + " coordinates");
    if (!startForces.allFinite() || !endForces.allFinite()) throw InputError("load path: forces are not finite");
    requirePositive(options.maxLoadStep, "load path maxLoadStep");
    requirePositive(options.maxArcStep, "load path maxArcStep");
    requirePositive(options.minArcStep, "load path minArcStep");
}

Eigen::VectorXd LoadPathFollower::forces(double t) const { return start_ + t * (end_ - start_); }

namespace {

// The critical point between za (stable, tangent ta) and zb (not stable):
// Illinois-modified regula falsi on the smallest eigenvalue along the family
// of planes ta.(z - za) = sigma, always bracketed.
template <class System>
Eigen::VectorXd locateCritical(const System& sys, const Eigen::VectorXd& za, const Eigen::VectorXd& ta,
                               const Eigen::VectorXd& zb, int& iterationsUsed)
{
    double a = 0.0, b = ta.dot(zb - za);
    double fa = sys.smallestEigenvalue(za), fb = sys.smallestEigenvalue(zb);
    if (fb == 0.0) return zb;
    Eigen::VectorXd best = zb, guess = za;
    double bestValue = std::abs(fb);
    const double eigenScale = std::max(std::abs(fa), std::abs(fb)) + sys.spectrum(za).eigenvalues().cwiseAbs().maxCoeff();
    int side = 0;
    for (int it = 0; it < 200; ++it) {
        if (std::abs(b - a) <= 1e-15 * std::max(1.0, std::abs(b))) return best;
        double s = (a * fb - b * fa) / (fb - fa);
        if (!(s > std::min(a, b) && s < std::max(a, b))) s = 0.5 * (a + b);
        int iterations = 0;
        auto z = sys.correct(guess + (s - ta.dot(guess - za)) * ta, za, ta, s, iterations);
        iterationsUsed += iterations;
        if (!z) {  // retry from the bracket's midpoint, on the straight line
            s = 0.5 * (a + b);
            z = sys.correct(za + s * ta, za, ta, s, iterations);
            iterationsUsed += iterations;
            if (!z) break;
        }
        const double f = sys.smallestEigenvalue(*z);
        guess = *z;
        if (std::abs(f) < bestValue) { bestValue = std::abs(f); best = *z; }
        if (std::abs(f) <= 1e-15 * eigenScale) return *z;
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
    std::ostringstream msg;
    msg << "load path: the point where the branch loses stability was not located (near t = " << sys.t(best)
        << ", smallest Hessian eigenvalue " << bestValue << ", relative residual " << sys.residual(best) << ")";
    throw ConvergenceError(msg.str());
}

}  // namespace

PathSegment LoadPathFollower::follow(const Eigen::Ref<const Eigen::VectorXd>& q0, double t0) const
{
    const int n = model_.size();
    if (q0.size() != n) throw InputError("load path: start state needs " + std::to_string(n) + " coordinates");
    if (!q0.allFinite() || !std::isfinite(t0)) throw InputError("load path: start is not finite");
    System sys(model_, start_, end_);
    PathSegment out;
    auto critical = [&](const Eigen::VectorXd& z, bool fold) {
        const auto eig = sys.spectrum(z);
        CriticalPoint c;
        c.t = sys.t(z);
        c.q = sys.q(z);
        c.mode = eig.eigenvectors().col(0);
        c.smallestEigenvalue = eig.eigenvalues()[0];
        c.fold = fold;
        out.q = c.q;
        out.t = c.t;
        out.smallestEigenvalueEnd = c.smallestEigenvalue;
        out.smallestEigenvalueMin = std::min(out.smallestEigenvalueMin, c.smallestEigenvalue);
        out.residual = sys.residual(z);
        out.critical = c;
        return out;
    };

    // The start, made an equilibrium at fixed t0.
    Eigen::VectorXd z(n + 1);
    z.head(n) = sys.x(q0);
    Eigen::VectorXd up = Eigen::VectorXd::Zero(n + 1);
    up[n] = 1.0;
    {
        sys.L = 1.0;
        z[n] = t0;
        // Only polished here, never moved: a start off equilibrium could be
        // corrected onto another branch without anyone noticing.
        const double startResidual = sys.residual(z);
        int it = 0;
        const auto zc = startResidual < startTolerance ? sys.correct(z, z, up, 0.0, it) : std::nullopt;
        out.newtonIterations += it;
        if (!zc) {
            std::ostringstream msg;
            msg << "load path: the start is not an equilibrium of the load at t = " << t0
                << " (relative residual " << startResidual << ", at most " << startTolerance << " accepted)";
            throw InputError(msg.str());
        }
        z = *zc;
    }
    double lambda = sys.smallestEigenvalue(z);
    out.smallestEigenvalueMin = lambda;
    if (!(lambda > 0.0)) return critical(z, false);  // not on a stable branch: documented in the header
    sys.L = std::max(sys.distancePerLoad(z.head(n)), 1e-3);
    z[n] = t0 * sys.L;

    Eigen::VectorXd tan = sys.tangent(z, up);
    double ds = std::min(0.05, options_.maxArcStep);
    // Lands on t = 1 between za and zb (both stable, t(za) < 1 <= t(zb)).
    auto endAtOne = [&](const Eigen::VectorXd& za, const Eigen::VectorXd& zb) {
        const double ta = sys.t(za), tb = sys.t(zb);
        // Linear interpolation to t = 1 (the start itself when it is there already).
        Eigen::VectorXd guess = tb > ta ? Eigen::VectorXd(za + (zb - za) * ((1.0 - ta) / (tb - ta))) : za;
        guess[n] = sys.L;
        int it = 0;
        const auto ze = sys.correct(guess, guess, up, 0.0, it);
        out.newtonIterations += it;
        if (!ze || !(sys.smallestEigenvalue(*ze) > 0.0))
            throw ConvergenceError("load path: Newton at t = 1 did not converge on the stable branch (relative residual "
                                   + std::to_string(sys.residual(ze ? *ze : guess)) + ")");
        out.q = sys.q(*ze);
        out.t = 1.0;
        out.reachedEnd = true;
        out.smallestEigenvalueEnd = sys.smallestEigenvalue(*ze);
        out.smallestEigenvalueMin = std::min(out.smallestEigenvalueMin, out.smallestEigenvalueEnd);
        out.residual = sys.residual(*ze);
        return out;
    };
    if (sys.t(z) >= 1.0) return endAtOne(z, z);

    for (out.steps = 0; out.steps < options_.maxSteps;) {
        // The step in t is capped (a step in arclength alone could be large in t).
        if (std::abs(tan[n]) / sys.L * ds > options_.maxLoadStep) ds = options_.maxLoadStep * sys.L / std::abs(tan[n]);
        int it = 0;
        const Eigen::VectorXd predictor = z + ds * tan;
        auto next = sys.correct(predictor, z, tan, ds, it);
        out.newtonIterations += it;
        // A corrector that wanders far from the predictor, or a tangent that
        // turns sharply, may have jumped to another branch (past a fold
        // without seeing it): such a step is rejected and retried shorter.
        if (next && ((*next - predictor).norm() > 0.5 * ds || sys.tangent(*next, tan).dot(tan) < 0.9)) next.reset();
        if (!next) {
            ds *= 0.5;
            if (ds < options_.minArcStep) {
                std::ostringstream msg;
                msg << "load path: the corrector failed at the minimum step near t = " << sys.t(z)
                    << " (relative residual " << sys.residual(z + ds * tan) << ")";
                throw ConvergenceError(msg.str());
            }
            continue;
        }
        ++out.steps;
        const double lambdaNext = sys.smallestEigenvalue(*next);
        if (!(lambdaNext > 0.0)) {
            const Eigen::VectorXd zc = locateCritical(sys, z, tan, *next, out.newtonIterations);
            if (sys.t(zc) >= 1.0) return endAtOne(z, zc);
            // A fold when t turns back between the stable and the unstable side.
            const bool fold = sys.tangent(*next, tan)[n] < 0.0;
            return critical(zc, fold);
        }
        out.smallestEigenvalueMin = std::min(out.smallestEigenvalueMin, lambdaNext);
        if (sys.t(*next) >= 1.0) return endAtOne(z, *next);
        const Eigen::VectorXd tanNext = sys.tangent(*next, tan);
        if (!(tanNext[n] > 0.0))  // impossible on a stable branch of a dead load (x'(t) = H^-1 dF)
            throw ConvergenceError("load path: t decreased along a stable branch near t = " + std::to_string(sys.t(*next)));
        z = *next;
        tan = tanNext;
        if (it <= 3) ds = std::min(options_.maxArcStep, 1.5 * ds);
    }
    throw ConvergenceError("load path: t = 1 not reached in " + std::to_string(options_.maxSteps)
                           + " continuation steps (stopped at t = " + std::to_string(sys.t(z)) + ")");
}

}  // namespace snapfoam::shell
