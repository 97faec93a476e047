// SPDX-License-Identifier: GPL-3.0-or-later
#include "equilibria/QuasiStaticStep.hpp"

#include "core/Error.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <nlopt.hpp>
#include <sstream>

namespace snapfoam::shell {

namespace {

struct LoadedEnergy {
    const EnergyPolynomial& energy;  // scaled coordinates
    Eigen::VectorXd forces;          // scaled
    Eigen::VectorXd start;           // scaled

    double evaluate(const Eigen::VectorXd& q, Eigen::VectorXd& g, Eigen::MatrixXd& H) const
    {
        double e;
        energy.evaluate(q, e, g, H);
        g -= forces;
        return e - forces.dot(q - start);
    }
    double relativeGradient(const Eigen::VectorXd& g, const Eigen::MatrixXd& H, const Eigen::VectorXd& q) const
    {
        return g.norm() / (H.norm() * (q.norm() + 1.0) + forces.norm());
    }
};

// Damped Newton; returns iterations used, sets converged / indefinite flags.
int newtonMinimise(const LoadedEnergy& f, Eigen::VectorXd& q, const StepOptions& options, bool& converged,
                   bool& indefinite, double& residual)
{
    const auto n = q.size();
    Eigen::VectorXd g(n), gTrial(n);
    Eigen::MatrixXd H(n, n), HTrial(n, n);
    double value = f.evaluate(q, g, H);
    converged = false;
    for (int it = 0; it < options.maxIterations; ++it) {
        Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(H);
        const double lambdaMin = eig.eigenvalues()[0];
        residual = f.relativeGradient(g, H, q);
        if (residual < options.gradientTolerance && lambdaMin > 0) { converged = true; return it; }
        if (lambdaMin <= 0) indefinite = true;
        // Shift the spectrum so the step is a descent direction (modified Newton).
        const double lambdaMax = std::max(std::abs(eig.eigenvalues()[n - 1]), 1e-300);
        Eigen::VectorXd shifted = eig.eigenvalues();
        for (Eigen::Index i = 0; i < n; ++i) shifted[i] = std::max(std::abs(shifted[i]), 1e-8 * lambdaMax);
        const Eigen::VectorXd step
            = -eig.eigenvectors() * (eig.eigenvectors().transpose() * g).cwiseQuotient(shifted);
        double alpha = 1.0;
        const double slope = g.dot(step);
        bool accepted = false;
        for (int k = 0; k < 60; ++k, alpha *= 0.5) {
            const Eigen::VectorXd trial = q + alpha * step;
            const double v = f.evaluate(trial, gTrial, HTrial);
            if (v <= value + 1e-4 * alpha * slope || std::abs(v - value) <= 1e-15 * std::abs(value)) {
                q = trial;
                value = v;
                g = gTrial;
                H = HTrial;
                accepted = true;
                break;
            }
        }
        if (!accepted) {
            residual = f.relativeGradient(g, H, q);
            converged = residual < options.gradientTolerance && eig.eigenvalues()[0] > 0;
            return it;
        }
    }
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(H);
    residual = f.relativeGradient(g, H, q);
    converged = residual < options.gradientTolerance && eig.eigenvalues()[0] > 0;
    return options.maxIterations;
}

}  // namespace

namespace {
StepResult singleStep(const ShellEnergyModel& model, const Eigen::Ref<const Eigen::VectorXd>& forces,
                      const Eigen::Ref<const Eigen::VectorXd>& previous, const StepOptions& options);
}

StepResult quasiStaticStep(const ShellEnergyModel& model, const Eigen::Ref<const Eigen::VectorXd>& forces,
                           const Eigen::Ref<const Eigen::VectorXd>& previous, const StepOptions& options)
{
    if (options.loadIncrements < 1)
        throw InputError("quasi-static step: loadIncrements must be at least 1");
    if (options.loadIncrements == 1) return singleStep(model, forces, previous, options);
    if (forces.size() != model.size() || previous.size() != model.size())
        throw InputError("quasi-static step: forces and state need " + std::to_string(model.size()) + " coordinates");
    if (!forces.allFinite() || !previous.allFinite())
        throw InputError("quasi-static step: forces or previous state are not finite");
    // The start is an equilibrium of its own gradient: that is the load it carries.
    const Eigen::VectorXd start = model.total().gradient(previous);
    const Eigen::VectorXd scale = model.coordinateScale();
    StepResult total;
    Eigen::VectorXd q = previous;
    const int K = options.loadIncrements;
    for (int k = 1; k <= K; ++k) {
        const Eigen::VectorXd Fk = start + (forces - start) * (static_cast<double>(k) / K);
        const StepResult r = singleStep(model, Fk, q, options);
        total.iterations += r.iterations;
        total.crossedIndefiniteRegion = total.crossedIndefiniteRegion || r.crossedIndefiniteRegion;
        total.snapped = total.snapped || r.snapped;
        q = r.q;
        total.residual = r.residual;
    }
    total.q = q;
    total.converged = true;
    // Snapped only if an increment was: a long path along one branch is not a jump.
    total.distance = (q - previous).cwiseQuotient(scale).norm();
    std::ostringstream msg;
    msg << "converged in " << K << " load increments, " << total.iterations << " iterations, relative gradient "
        << total.residual << ", jump " << total.distance << (total.snapped ? " (snap)" : "");
    total.message = msg.str();
    return total;
}

namespace {

StepResult singleStep(const ShellEnergyModel& model, const Eigen::Ref<const Eigen::VectorXd>& forces,
                      const Eigen::Ref<const Eigen::VectorXd>& previous, const StepOptions& options)
{
    const int n = model.size();
    if (forces.size() != n || previous.size() != n)
        throw InputError("quasi-static step: forces and state need " + std::to_string(n) + " coordinates");
    if (!forces.allFinite()) throw InputError("quasi-static step: generalised forces are not finite");
    if (!previous.allFinite()) throw InputError("quasi-static step: previous state is not finite");

    const Eigen::VectorXd scale = model.coordinateScale();
    const EnergyPolynomial energy = model.total().scaled(scale);
    LoadedEnergy f{energy, forces.cwiseProduct(scale), previous.cwiseQuotient(scale)};
    Eigen::VectorXd q = f.start;
    StepResult out;
    std::ostringstream msg;

    if (options.minimiser == Minimiser::NloptLbfgs) {
        nlopt::opt opt(nlopt::LD_LBFGS, static_cast<unsigned>(n));
        auto objective = [](const std::vector<double>& x, std::vector<double>& grad, void* data) {
            const auto* le = static_cast<const LoadedEnergy*>(data);
            const Eigen::Map<const Eigen::VectorXd> xv(x.data(), static_cast<Eigen::Index>(x.size()));
            Eigen::VectorXd g(xv.size());
            Eigen::MatrixXd H(xv.size(), xv.size());
            const double v = le->evaluate(xv, g, H);
            if (!grad.empty()) Eigen::Map<Eigen::VectorXd>(grad.data(), g.size()) = g;
            return v;
        };
        opt.set_min_objective(objective, &f);
        opt.set_xtol_rel(1e-14);
        opt.set_ftol_rel(1e-16);
        opt.set_maxeval(options.maxIterations * 10);
        std::vector<double> x(q.data(), q.data() + n);
        double value = 0;
        try {
            const nlopt::result r = opt.optimize(x, value);
            msg << "LD_LBFGS result " << static_cast<int>(r);
            q = Eigen::Map<Eigen::VectorXd>(x.data(), n);
        } catch (const nlopt::roundoff_limited&) {
            // Common at machine precision; the Newton polish below decides.
            msg << "LD_LBFGS stopped at roundoff";
            q = Eigen::Map<Eigen::VectorXd>(x.data(), n);
        } catch (const std::exception& e) {
            // L-BFGS gave up (e.g. far from any minimum, where the quartic
            // dominates); Newton continues from the start and says so.
            msg << "LD_LBFGS failed (" << e.what() << "), Newton continued from the start";
        }
        out.iterations = opt.get_numevals();
        msg << " after " << out.iterations << " evaluations; ";
        // L-BFGS never sees the Hessian: check definiteness along the path by
        // the Newton polish's own test at the end, and on a straight segment.
        for (int k = 1; k < 20; ++k) {
            const Eigen::VectorXd mid = f.start + (q - f.start) * (k / 20.0);
            Eigen::VectorXd g(n);
            Eigen::MatrixXd H(n, n);
            f.evaluate(mid, g, H);
            if (Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(H).eigenvalues()[0] <= 0)
                out.crossedIndefiniteRegion = true;
        }
    }
    bool converged = false, indefinite = false;
    double residual = 0;
    out.iterations += newtonMinimise(f, q, options, converged, indefinite, residual);
    out.crossedIndefiniteRegion = out.crossedIndefiniteRegion || indefinite;
    out.residual = residual;
    out.converged = converged;
    out.distance = (q - f.start).norm();
    out.snapped = out.crossedIndefiniteRegion || out.distance > options.snapDistance;
    out.q = q.cwiseProduct(scale);
    msg << (converged ? "converged" : "NOT converged") << " in " << out.iterations << " iterations, relative gradient "
        << residual << ", jump " << out.distance << (out.snapped ? " (snap)" : "");
    out.message = msg.str();
    if (!converged) throw ConvergenceError("quasi-static step: " + out.message);
    return out;
}

}  // namespace

}  // namespace snapfoam::shell
