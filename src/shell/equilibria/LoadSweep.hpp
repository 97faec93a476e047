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

/// Generalised forces per newton of a dead tip force at (Lx, 0) along -z in
/// the shallow description (F > 0 opens the shell): g_j = -dw(Lx, 0)/dq_j.
/// The fold at which the sweep's branch ends at `end`: from the pair of
/// equilibria that merge there (the nearest state of another branch at the
/// same load) when the sweep saw one, else from `end` alone.
FoldPoint locateFoldAtBranchEnd(const FoldLocator& folds, const EquilibriumFinder& finder,
                                const LoadSweepResult& sweep, const SweepPoint& end);

Eigen::VectorXd shallowTipLoadDirection(const ShellEnergyModel& model);

}  // namespace snapfoam::shell
