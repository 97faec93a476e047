// SPDX-License-Identifier: GPL-3.0-or-later
// All equilibria of the shell over a range of one load parameter F (generalised
// forces F g), joined into branches, and the bistability thresholds:
//   F2: the load at which the branch of the unloaded shell ends (snap-through),
//   F1: the load at which the branch it snaps to ends when unloading (snap-back),
// both located at the folds themselves (FoldLocator), not at the sweep's spacing.
#pragma once

#include "equilibria/Equilibria.hpp"
#include "equilibria/FoldLocator.hpp"

#include <optional>
#include <string>
#include <vector>

namespace snapfoam::shell {

struct SweepPoint {
    double load;
    int branch;          ///< id from continuity between consecutive loads
    Equilibrium state;
};

struct LoadSweepResult {
    std::vector<SweepPoint> points;
    int branchCount = 0;
    int rejectedRoots = 0;  ///< summed over all loads (roots whose polish failed)
};

/// Equilibria at `count` loads evenly spaced in [first, last].
LoadSweepResult sweepLoad(const EquilibriumFinder& finder, const Eigen::Ref<const Eigen::VectorXd>& direction,
                          double first, double last, int count);

struct BistabilityThresholds {
    Equilibrium unloaded;         ///< the stable equilibrium at F = 0
    int unloadedStableCount = 0;  ///< 1 for a monostable clamped shell
    std::optional<FoldPoint> snapThrough;  ///< F2 (none if the branch survives to maxLoad)
    std::optional<FoldPoint> snapBack;     ///< F1
    std::string note;             ///< why a threshold is missing, if one is
};

/// Follows the unloaded state up to maxLoad (sweep of `count` loads) and back.
BistabilityThresholds findBistabilityThresholds(const ShellEnergyModel& model, const EquilibriumFinder& finder,
                                                const Eigen::Ref<const Eigen::VectorXd>& direction,
                                                double maxLoad, int count = 401);

/// The same thresholds without a sweep: the stable branch of the unloaded
/// state is followed up (Euler predictor along dq/dF, Newton corrector,
/// steps halved where Newton fails, leaves the stable region or jumps away
/// from the prediction) until it ends, the fold there is located by Newton on
/// the extended system (FoldLocator) and checked to lie within the last
/// failed step; the shell lands on the stable equilibrium of lowest energy
/// just past it (exhaustive solve), whose branch is followed down to its
/// fold the same way. Same F1, F2 as findBistabilityThresholds to Newton's
/// tolerance, at a fraction of the cost. Where following or a check fails,
/// the thresholds come from findBistabilityThresholds with `fallbackCount`
/// loads and the note says why.
BistabilityThresholds locateBistabilityThresholds(const ShellEnergyModel& model, const EquilibriumFinder& finder,
                                                  const Eigen::Ref<const Eigen::VectorXd>& direction,
                                                  double maxLoad, int fallbackCount = 601);

/// Any number of coordinates (no exhaustive solve): follows the stable
/// equilibrium q0 (physical) at load0 along F g towards `end` as
/// locateBistabilityThresholds does, and returns the fold where the branch
/// ends, or none if it is still stable at `end`. Throws InputError for a
/// start that is not a stable equilibrium's neighbourhood or bad sizes,
/// ConvergenceError when the fold does not converge or is not where the
/// branch ends. `steps`: accepted continuation steps.
std::optional<FoldPoint> followStableBranchToFold(const ShellEnergyModel& model,
                                                  const Eigen::Ref<const Eigen::VectorXd>& direction,
                                                  const Eigen::Ref<const Eigen::VectorXd>& q0, double load0,
                                                  double end, int* steps = nullptr);

/// Generalised forces per newton of a dead tip force at (Lx, 0) along -z in
/// the shallow description (F > 0 opens the shell): g_j = -dw(Lx, 0)/dq_j.
/// The fold at which the sweep's branch ends at `end`: from the pair of
/// equilibria that merge there (the nearest state of another branch at the
/// same load) when the sweep saw one, else from `end` alone.
FoldPoint locateFoldAtBranchEnd(const FoldLocator& folds, const EquilibriumFinder& finder,
                                const LoadSweepResult& sweep, const SweepPoint& end);

Eigen::VectorXd shallowTipLoadDirection(const ShellEnergyModel& model);

}  // namespace snapfoam::shell
