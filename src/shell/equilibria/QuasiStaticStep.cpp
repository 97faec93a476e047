// SPDX-License-Identifier: GPL-3.0-or-later
#include "equilibria/QuasiStaticStep.hpp"

#include "core/Error.hpp"
#include "equilibria/LoadPathFollower.hpp"
#include "numerics/SymmetricSpectrum.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <sstream>

namespace snapfoam::shell {

namespace {

// Perturbation of the critical state along its mode, scaled coordinates:
// large enough that the energy's cubic (fold) or quartic (bifurcation) term
// along the mode dominates rounding, small against the O(1) distance to
// the other branch.
constexpr double modePerturbation = 1e-2;

// Where the shell falls from a critical point: the stable minimum reached
// from the side of the mode along which E - F(t_c).x descends.
SnapEvent land(const ShellEnergyModel& model, const EnergyPolynomial& energy, const CriticalPoint& c,
               const Eigen::VectorXd& loadScaled, const StepOptions& options, int& iterations)
{
    const Eigen::VectorXd scale = model.coordinateScale();
    const Eigen::VectorXd x = c.q.cwiseQuotient(scale);
    auto loaded = [&](const Eigen::VectorXd& y) { return energy.value(y) - loadScaled.dot(y); };
    const Eigen::VectorXd plus = x + modePerturbation * c.mode, minus = x - modePerturbation * c.mode;
    const Eigen::VectorXd& from = loaded(plus) < loaded(minus) ? plus : minus;
    MinimiserOptions m;
    m.minimiser = options.minimiser;
    m.gradientTolerance = options.gradientTolerance;
    m.maxIterations = options.maxIterations;
    const MinimiserResult r = minimiseLoadedEnergy(energy, loadScaled, from, m);
    iterations += r.iterations;
    // A landing must be a proper minimum, not the degenerate critical point
    // crept back to: positive definite beyond rounding.
    const double eigenScale = energy.hessian(r.x).norm();
    if (!r.converged || !(r.smallestEigenvalue > 1e-10 * eigenScale)) {
        std::ostringstream msg;
        msg << "quasi-static step: the landing from the critical point at t = " << c.t
            << " is not a converged stable minimum (" << r.message << ")";
        throw ConvergenceError(msg.str());
    }
    SnapEvent e;
    e.loadFraction = c.t;
    e.fold = c.fold;
    e.foldState = c.q;
    e.landing = r.x.cwiseProduct(scale);
    e.landingEigenvalue = r.smallestEigenvalue;
    return e;
}

}  // namespace

StepResult quasiStaticStep(const ShellEnergyModel& model, const Eigen::Ref<const Eigen::VectorXd>& forces,
                           const Eigen::Ref<const Eigen::VectorXd>& previous, const StepOptions& options)
{
    const int n = model.size();
    if (forces.size() != n || previous.size() != n)
        throw InputError("quasi-static step: forces and state need " + std::to_string(n) + " coordinates");
    if (!forces.allFinite()) throw InputError("quasi-static step: generalised forces are not finite");
    if (!previous.allFinite()) throw InputError("quasi-static step: previous state is not finite");
    if (options.loadIncrements < 1)
        throw InputError("quasi-static step: loadIncrements must be at least 1, got "
                         + std::to_string(options.loadIncrements));
    if (options.maxSnaps < 1) throw InputError("quasi-static step: maxSnaps must be at least 1");

    const Eigen::VectorXd scale = model.coordinateScale();
    const EnergyPolynomial energy = model.total().scaled(scale);
    StepResult out;
    // The start is an equilibrium of its own gradient: that is the load it carries.
    out.startForces = model.total().gradient(previous);
    PathFollowOptions path;
    path.maxLoadStep = 1.0 / options.loadIncrements;
    const LoadPathFollower follower(model, out.startForces, forces, path);

    Eigen::VectorXd q = previous;
    double t = 0.0;
    bool first = true;
    for (;;) {
        const PathSegment segment = follower.follow(q, t);
        out.continuationSteps += segment.steps;
        out.iterations += segment.newtonIterations;
        if (first) {
            out.smallestEigenvalueStart
                = smallestEigenvalue(energy.hessian(previous.cwiseQuotient(scale)), "quasi-static step: Hessian at the start");
            out.smallestEigenvalueMin = segment.smallestEigenvalueMin;
            first = false;
        }
        out.smallestEigenvalueMin = std::min(out.smallestEigenvalueMin, segment.smallestEigenvalueMin);
        if (segment.reachedEnd) {
            out.q = segment.q;
            out.smallestEigenvalueEnd = segment.smallestEigenvalueEnd;
            out.residual = segment.residual;
            break;
        }
        SNAPFOAM_ASSERT(segment.critical.has_value(), "a path segment ends at t = 1 or at a critical point");
        if (static_cast<int>(out.snaps.size()) >= options.maxSnaps) {
            std::ostringstream msg;
            msg << "quasi-static step: more than " << options.maxSnaps << " snaps on the load path (the last at t = "
                << segment.critical->t << "); the load path does not settle on a stable branch";
            throw ConvergenceError(msg.str());
        }
        const Eigen::VectorXd load = follower.forces(segment.critical->t).cwiseProduct(scale);
        out.snaps.push_back(land(model, energy, *segment.critical, load, options, out.iterations));
        q = out.snaps.back().landing;
        t = segment.critical->t;
    }
    out.converged = true;
    out.snapped = !out.snaps.empty();
    out.distance = (out.q - previous).cwiseQuotient(scale).norm();
    std::ostringstream msg;
    msg << "converged: followed the load path in " << out.continuationSteps << " continuation steps, "
        << out.iterations << " iterations, relative residual " << out.residual << ", jump " << out.distance;
    for (const auto& s : out.snaps)
        msg << "; snap at load fraction " << s.loadFraction << (s.fold ? " (fold)" : " (stability lost)");
    if (out.snapped) msg << " (snap)";
    out.message = msg.str();
    return out;
}

}  // namespace snapfoam::shell
