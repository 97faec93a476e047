// SPDX-License-Identifier: GPL-3.0-or-later
// One quasi-static step of the paper's scheme: the generalised forces move
// from F_start = grad E(q_n), the load the previous state q_n is in
// equilibrium with, to the given F along F(t) = F_start + t (F - F_start),
// t in [0, 1], and the shell follows its equilibrium branch
// (equilibria/LoadPathFollower.hpp). Whether the step is a snap is decided
// by that path, not by the size of a Newton step:
//   - t reaches 1 on a stable branch: no snap, the result is the
//     equilibrium at F itself;
//   - the branch loses stability at t_c < 1 (a fold, or a bifurcation): a
//     snap. From the critical state, perturbed along the critical mode to the
//     side where the energy descends, E - F(t_c).q is minimised to the stable
//     equilibrium the shell lands on (the `minimiser` option), and the branch
//     is followed on from there to t = 1; further snaps are handled the same
//     way, up to maxSnaps.
// A start whose Hessian is not positive definite is not on a stable branch
// (it is an equilibrium of its own load, but an unstable one): the step
// treats it as a snap at t_c = 0 from q_n itself. The result never depends on
// loadIncrements, which only caps the continuation step in t.
#pragma once

#include "equilibria/LocalMinimiser.hpp"
#include "model/ShellEnergyModel.hpp"

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

namespace snapfoam::shell {

struct StepOptions {
    Minimiser minimiser = Minimiser::Newton;  ///< for the landing of a snap
    double gradientTolerance = 1e-10;         ///< relative, in scaled coordinates (landing)
    int maxIterations = 500;                  ///< of the landing minimiser
    /// The continuation step in t is at most 1 / loadIncrements (accuracy of
    /// the path following only; the answer does not depend on it).
    int loadIncrements = 20;
    int maxSnaps = 8;  ///< more snaps within one step is an error
};

/// One loss of stability on the load path and where the shell lands.
struct SnapEvent {
    double loadFraction = 0;      ///< t_c
    bool fold = false;            ///< a fold of the branch (else a bifurcation or an unstable start)
    Eigen::VectorXd foldState;    ///< physical coordinates at t_c
    Eigen::VectorXd landing;      ///< the stable minimum of E - F(t_c).q it falls to
    double landingEigenvalue = 0; ///< smallest Hessian eigenvalue there (scaled, > 0)
};

struct StepResult {
    Eigen::VectorXd q;                ///< the equilibrium at t = 1
    Eigen::VectorXd startForces;      ///< grad E(q_n), physical units
    bool converged = false;           ///< always true when returned (failures throw)
    bool snapped = false;
    std::vector<SnapEvent> snaps;     ///< in the order met
    std::optional<double> snapLoadFraction() const
    {
        return snaps.empty() ? std::nullopt : std::optional<double>(snaps.front().loadFraction);
    }
    double smallestEigenvalueStart = 0;  ///< Hessian, scaled coordinates, at q_n
    double smallestEigenvalueEnd = 0;    ///< at the result
    double smallestEigenvalueMin = 0;    ///< along the followed path (critical points included)
    int continuationSteps = 0;
    int iterations = 0;               ///< corrector + landing minimiser iterations
    double distance = 0;              ///< |q_{n+1} - q_n| in scaled coordinates
    double residual = 0;              ///< relative residual of the result
    std::string message;              ///< what happened, for logs
};

/// Throws InputError for malformed input and ConvergenceError when the path
/// cannot be followed, a landing is not a converged stable minimum, or
/// there are more than maxSnaps snaps (never returns a non-converged state).
StepResult quasiStaticStep(const ShellEnergyModel& model, const Eigen::Ref<const Eigen::VectorXd>& forces,
                           const Eigen::Ref<const Eigen::VectorXd>& previous, const StepOptions& options = {});

}  // namespace snapfoam::shell
