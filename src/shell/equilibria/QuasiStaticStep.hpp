// SPDX-License-Identifier: GPL-3.0-or-later
// One quasi-static step of the paper's scheme: with generalised forces Q held
// at their value for the previous state q_n, find the next equilibrium
//   q_{n+1} = argmin  E(q) - Q.(q - q_n),   starting from q_n.
// A step that has to cross a region where the loaded Hessian is indefinite,
// or lands far from q_n, is a snap (a jump to another branch) and is flagged.
#pragma once

#include "model/ShellEnergyModel.hpp"

#include <Eigen/Core>
#include <string>

namespace snapfoam::shell {

enum class Minimiser {
    Newton,      ///< exact Hessian, eigenvalue-shifted where indefinite, Armijo backtracking
    NloptLbfgs,  ///< NLopt's LD_LBFGS on the exact gradient, then a Newton polish
};

struct StepOptions {
    Minimiser minimiser = Minimiser::Newton;
    double gradientTolerance = 1e-10;  ///< relative, in scaled coordinates
    int maxIterations = 500;
    double snapDistance = 0.5;         ///< scaled-coordinate jump that counts as a snap
    /// Apply the change of load in this many increments, from the load the
    /// start is in equilibrium with (grad E(q_n)) to the given one, each
    /// solved from the last. One increment minimises at once; with several,
    /// an increment that must cross an indefinite region is a fold of the
    /// path followed, not an artefact of a long Newton step: the snap test
    /// the coupled loop uses.
    int loadIncrements = 1;
};

struct StepResult {
    Eigen::VectorXd q;
    int iterations = 0;
    bool converged = false;
    bool snapped = false;
    bool crossedIndefiniteRegion = false;
    double distance = 0;   ///< |q_{n+1} - q_n| in scaled coordinates
    double residual = 0;   ///< relative gradient at the end
    std::string message;   ///< what happened, for logs
};

/// Throws ConvergenceError when the minimiser fails (never returns a
/// non-converged state as if it were one). With loadIncrements > 1 the
/// flags and iteration counts are summed over the increments.
StepResult quasiStaticStep(const ShellEnergyModel& model, const Eigen::Ref<const Eigen::VectorXd>& forces,
                           const Eigen::Ref<const Eigen::VectorXd>& previous, const StepOptions& options = {});

}  // namespace snapfoam::shell
