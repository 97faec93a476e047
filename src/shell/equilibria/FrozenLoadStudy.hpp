// SPDX-License-Identifier: GPL-3.0-or-later
// Equilibria and folds of the shell under a dead load frozen in direction,
//   grad E(q) = lambda c,   c fixed (generalised forces per unit lambda),
// e.g. the aerodynamic generalised forces measured at one shape divided by
// 1/2 rho U^2: "where would the shell snap if the flow kept this pattern".
// Every equilibrium comes from the exhaustive search (EquilibriumFinder), over
// a sweep of lambda joined into branches; each branch end inside the range
// is a fold, located exactly by Moore-Spence (FoldLocator). Two folds closer
// than the sweep spacing can be missed: nLoads sets that spacing.
#pragma once

#include "equilibria/LoadSweep.hpp"

#include <optional>
#include <string>
#include <vector>

namespace snapfoam::shell {

struct FrozenLoadOptions {
    double lambdaMin = 0.0;
    double lambdaMax = 0.0;        ///< required, > lambdaMin
    int loadCount = 401;           ///< sweep points in [lambdaMin, lambdaMax]
    std::optional<double> lambda;  ///< also list the equilibria at this lambda
    void validate() const;
};

struct FrozenLoadFold {
    double lambda = 0;
    Eigen::VectorXd q;         ///< physical coordinates
    bool loadMaximum = false;  ///< the two branches that meet exist below lambda (a snap when loading)
    double residual = 0;       ///< of the Moore-Spence system
};

struct FrozenLoadBranch {
    int id = 0;
    double lambdaFirst = 0, lambdaLast = 0;  ///< range of the sweep it was seen on
    int stablePoints = 0, unstablePoints = 0;
};

struct FrozenLoadResult {
    Eigen::VectorXd direction;
    LoadSweepResult sweep;
    std::vector<FrozenLoadFold> folds;        ///< ascending lambda
    std::vector<FrozenLoadBranch> branches;
    std::vector<Equilibrium> atLambda;        ///< every equilibrium at options.lambda (if asked), stable flagged
};

/// Throws InputError for a zero or non-finite direction or bad options.
FrozenLoadResult runFrozenLoadStudy(const ShellEnergyModel& model, const Eigen::Ref<const Eigen::VectorXd>& direction,
                                    const FrozenLoadOptions& options);

/// frozenLoad.json (keys documented in the implementation).
void writeFrozenLoadJson(const std::string& path, const ShellEnergyModel& model, const FrozenLoadOptions& options,
                         const FrozenLoadResult& r);
/// A few readable lines for the terminal.
std::string summariseFrozenLoad(const FrozenLoadResult& r);

}  // namespace snapfoam::shell
