// SPDX-License-Identifier: GPL-3.0-or-later
// The frozen-load limit of a fold: where the states of the stable stretch
// that ends at the fold stop being minima of the shell under their own load
// frozen (lambda c(q) held fixed as a dead load).
//
// A coupled state grad E(q) = lambda c(q) is stable when every eigenvalue of
// K = Hess E - lambda dc/dq has a positive real part. The same state under its
// own load frozen has the stiffness Hess E alone (a dead load adds none). Where
// Hess E is not positive definite but K is, the state is a saddle of the shell
// under the frozen load, held only by the aerodynamic stiffness -lambda dc/dq.
// Every partitioned scheme (the velocity loops: lagged, fixed point, moving
// mesh) minimises the shell under a frozen load at each update, so it cannot
// follow a stretch past that point and snaps there, not at the coupled fold.
// The difference fold - limit is therefore not an error of the fold (its error
// bar: model, remeshing noise, mesh bias) but a question of the model: whether
// the flow follows the shell while it moves (the time scales of shell and
// flow), which a steady, quasi-static model does not contain.
//
// The stretch is walked from its far end towards the fold; the limit is the
// first loss of positive definiteness of Hess E (smallest eigenvalue, scaled
// coordinates, crossing zero), located between two states by bisection on
// the branch (a probe solves the coupled equilibrium at an intermediate
// lambda) or, where the probe fails, by linear interpolation.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace snapfoam::shell {

/// One state of a stable stretch, with the smallest eigenvalue of Hess E at
/// it (scaled coordinates: positive = a minimum of the frozen load).
struct FrozenLoadState {
    Eigen::VectorXd q;
    double lambda = 0;               ///< Pa
    double velocity = 0;             ///< m/s
    double smallestEigenvalue = 0;   ///< of Hess E(q), scaled
};

struct FrozenLoadLimit {
    /// m/s: where the stretch's states stop being frozen-load minima; empty
    /// where the stretch is a frozen-load minimum up to its fold (or the fold
    /// ends no stable stretch).
    std::optional<double> velocity;
    /// m/s: the fold's velocity minus the limit (a snap-through's is positive
    /// when a loop snaps below the fold, a snap-back's negative when it snaps
    /// back above it); empty with the limit.
    std::optional<double> gap;
    /// limitBeforeFold | minimumUpToFold | saddleAtStretchStart (the stretch's
    /// first state is already a frozen-load saddle: no loop reaches any of it)
    /// | noStableStretch (an unstableFold: no physical event)
    std::string status = "noStableStretch";
    /// bisection on the branch | linear interpolation between branch points
    /// (the probe failed) | at a branch point; empty without a limit
    std::string method;
};

/// The coupled equilibrium at lambda near `guess` and the smallest eigenvalue
/// of Hess E there (scaled), or nothing when it cannot be found.
using FrozenLoadProbe =
    std::function<std::optional<std::pair<Eigen::VectorXd, double>>(double lambda, const Eigen::VectorXd& guess)>;

/// `towardsFold`: the stretch's states from its far end to the fold, the fold
/// itself last (its velocity is the fold's). `velocityOf` maps lambda to U.
/// An empty `probe` interpolates linearly. Throws InputError on fewer than one
/// state or a non-finite eigenvalue.
FrozenLoadLimit frozenLoadLimitAlong(const std::vector<FrozenLoadState>& towardsFold, const FrozenLoadProbe& probe,
                                     const std::function<double(double)>& velocityOf);

/// What the gap means, once, for folds.json and the terminal.
extern const char* const frozenLoadLimitMeaning;

}  // namespace snapfoam::shell
