// SPDX-License-Identifier: GPL-3.0-or-later
#include "equilibria/LocalMinimiser.hpp"

#include "numerics/SymmetricSpectrum.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <nlopt.hpp>
#include <sstream>
#include <vector>

namespace snapfoam::shell {

namespace {

struct LoadedEnergy {
    const EnergyPolynomial& energy;
    const Eigen::VectorXd f;

    double evaluate(const Eigen::VectorXd& x, Eigen::VectorXd& g, Eigen::MatrixXd& H) const
    {
        double e;
        energy.evaluate(x, e, g, H);
        g -= f;
        return e - f.dot(x);
    }
    double relativeGradient(const Eigen::VectorXd& g, const Eigen::MatrixXd& H, const Eigen::VectorXd& x) const
    {
        return g.norm() / (H.norm() * (x.norm() + 1.0) + f.norm());
    }
    /// The relative gradient that round-off alone can leave at x: the
    /// classical bound of a floating-point sum, (terms - 1) unit round-offs
    /// times the summed absolute terms (energy and load), with the number of
    /// terms of one gradient component of a quartic in N coordinates, about
    /// N^3/6 + N^2 + N + 1. Many coordinates under a large load cancel terms
    /// far larger than the gradient, and Newton then stalls above a fixed
    /// tolerance (36 coordinates: at 1.4e-10 against 1e-10).
    double relativeRoundoff(const Eigen::MatrixXd& H, const Eigen::VectorXd& x) const
    {
        const double n = static_cast<double>(x.size());
        const double count = n * n * n / 6.0 + n * n + n + 1.0;
        const Eigen::VectorXd terms = energy.gradientTermMagnitudes(x) + f.cwiseAbs();
        return count * std::numeric_limits<double>::epsilon() * terms.norm()
               / (H.norm() * (x.norm() + 1.0) + f.norm());
    }
};

// Iterations before the round-off floor is computed (it costs a copy of the
// polynomial): a well-conditioned minimisation converges long before.
constexpr int kRoundoffCheckAfter = 30;

double endEigenvalue(const Eigen::MatrixXd& H)
{
    return smallestEigenvalue(H, "local minimiser: Hessian at the end");
}

// Damped Newton on the spectrum-shifted Hessian (a descent direction even
// where the energy is not convex, so it can leave a fold or a saddle).
void newton(const LoadedEnergy& le, const MinimiserOptions& options, MinimiserResult& out)
{
    Eigen::VectorXd& x = out.x;
    const auto n = x.size();
    Eigen::VectorXd g(n), gTrial(n);
    Eigen::MatrixXd H(n, n), HTrial(n, n);
    double value = le.evaluate(x, g, H);
    double tolerance = options.gradientTolerance;
    for (int it = 0; it < options.maxIterations; ++it, ++out.iterations) {
        const auto eig = symmetricSpectrum(H, "local minimiser: Hessian at an iterate");
        out.residual = le.relativeGradient(g, H, x);
        out.smallestEigenvalue = eig.eigenvalues()[0];
        if (it == kRoundoffCheckAfter && out.residual >= tolerance) {
            // Stalled above the tolerance: where round-off is the floor, the
            // floor is the tolerance (said in the result, never silent).
            out.roundoffFloor = le.relativeRoundoff(H, x);
            tolerance = std::max(tolerance, out.roundoffFloor);
        }
        if (out.residual < tolerance && out.smallestEigenvalue > 0) { out.converged = true; return; }
        const double lambdaMax = std::max(std::abs(eig.eigenvalues()[n - 1]), 1e-300);
        Eigen::VectorXd shifted = eig.eigenvalues();
        for (Eigen::Index i = 0; i < n; ++i) shifted[i] = std::max(std::abs(shifted[i]), 1e-8 * lambdaMax);
        const Eigen::VectorXd step
            = -eig.eigenvectors() * (eig.eigenvectors().transpose() * g).cwiseQuotient(shifted);
        const double slope = g.dot(step);
        bool accepted = false;
        double alpha = 1.0;
        // Near a minimum the decrease Armijo asks for falls below the
        // round-off of the energy's value (a sum of terms far larger than it,
        // under a large load): there a step is taken when the value is level
        // to that round-off and the gradient shrinks. (Accepting any level
        // step stalled Newton: 470 zero-length steps at a relative gradient
        // of 3e-9, 36 coordinates under 256 times the 5 m/s flow load.)
        // (the size of the terms: the value, the load's work and x.H.x)
        const double level = 1e-12 * (std::abs(value) + std::abs(le.f.dot(x)) + std::abs(x.dot(H * x)));
        const double gNorm = g.norm();
        for (int k = 0; k < 60 && !accepted; ++k, alpha *= 0.5) {
            const Eigen::VectorXd trial = x + alpha * step;
            const double v = le.evaluate(trial, gTrial, HTrial);
            if (v <= value + 1e-4 * alpha * slope || (std::abs(v - value) <= level && gTrial.norm() < gNorm)) {
                x = trial;
                value = v;
                g = gTrial;
                H = HTrial;
                accepted = true;
            }
        }
        if (!accepted) break;  // at rounding level: the test below decides
    }
    out.residual = le.relativeGradient(g, H, x);
    out.smallestEigenvalue = endEigenvalue(H);
    out.converged = out.residual < tolerance && out.smallestEigenvalue > 0;
}

void lbfgs(const LoadedEnergy& le, const MinimiserOptions& options, MinimiserResult& out, std::ostringstream& msg)
{
    const auto n = static_cast<unsigned>(out.x.size());
    nlopt::opt opt(nlopt::LD_LBFGS, n);
    auto objective = [](const std::vector<double>& xs, std::vector<double>& grad, void* data) {
        const auto* e = static_cast<const LoadedEnergy*>(data);
        const Eigen::Map<const Eigen::VectorXd> xv(xs.data(), static_cast<Eigen::Index>(xs.size()));
        Eigen::VectorXd g(xv.size());
        Eigen::MatrixXd H(xv.size(), xv.size());
        const double v = e->evaluate(xv, g, H);
        if (!grad.empty()) Eigen::Map<Eigen::VectorXd>(grad.data(), g.size()) = g;
        return v;
    };
    opt.set_min_objective(objective, const_cast<LoadedEnergy*>(&le));
    opt.set_xtol_rel(1e-14);
    opt.set_ftol_rel(1e-16);
    opt.set_maxeval(options.maxIterations * 10);
    std::vector<double> xs(out.x.data(), out.x.data() + n);
    double value = 0;
    try {
        const nlopt::result r = opt.optimize(xs, value);
        msg << "LD_LBFGS result " << static_cast<int>(r);
        out.x = Eigen::Map<Eigen::VectorXd>(xs.data(), n);
    } catch (const nlopt::roundoff_limited&) {
        // Common at machine precision; the Newton polish decides.
        msg << "LD_LBFGS stopped at roundoff";
        out.x = Eigen::Map<Eigen::VectorXd>(xs.data(), n);
    } catch (const std::exception& e) {
        // L-BFGS gave up (far from any minimum the quartic dominates):
        // Newton continues from the start, and the message says so.
        msg << "LD_LBFGS failed (" << e.what() << "), Newton continued from the start";
    }
    out.iterations += opt.get_numevals();
    msg << " after " << opt.get_numevals() << " evaluations; ";
}

}  // namespace

double relativeLoadedGradient(const EnergyPolynomial& scaledEnergy, const Eigen::Ref<const Eigen::VectorXd>& f,
                              const Eigen::Ref<const Eigen::VectorXd>& x)
{
    const LoadedEnergy le{scaledEnergy, f};
    Eigen::VectorXd g(x.size());
    Eigen::MatrixXd H(x.size(), x.size());
    le.evaluate(x, g, H);
    return le.relativeGradient(g, H, x);
}

MinimiserResult minimiseLoadedEnergy(const EnergyPolynomial& scaledEnergy, const Eigen::Ref<const Eigen::VectorXd>& f,
                                     const Eigen::Ref<const Eigen::VectorXd>& start, const MinimiserOptions& options)
{
    const LoadedEnergy le{scaledEnergy, f};
    MinimiserResult out;
    out.x = start;
    std::ostringstream msg;
    if (options.minimiser == Minimiser::NloptLbfgs) lbfgs(le, options, out, msg);
    newton(le, options, out);
    msg << (out.converged ? "converged" : "NOT converged") << " after " << out.iterations
        << " iterations, relative gradient " << out.residual << ", smallest Hessian eigenvalue "
        << out.smallestEigenvalue;
    if (out.roundoffFloor > options.gradientTolerance)
        msg << " (tolerance " << options.gradientTolerance << " raised to the round-off floor "
            << out.roundoffFloor << ")";
    out.message = msg.str();
    return out;
}

}  // namespace snapfoam::shell
