// SPDX-License-Identifier: GPL-3.0-or-later
// Every equilibrium of the shell under constant generalised forces Q (a dead
// load), grad E(q) = Q, for ANY kinematics: the total-degree homotopy finds
// every isolated complex solution of the cubic equilibrium equations; the
// real ones are polished by Newton in real arithmetic and classified by the
// Hessian's smallest eigenvalue exactly as EquilibriumFinder does.
//
// EquilibriumFinder (univariate elimination) is exhaustive and cheaper, but
// only for energies quadratic in all coordinates but one (the paper's
// ansatz); this one needs nothing of the kind, at a cost of prod d_i paths
// (27 for three coordinates, 3^N in general). The result says whether every
// path was accounted for; an incomplete one must not be reported as "every
// equilibrium".
#pragma once

#include "equilibria/Equilibria.hpp"
#include "homotopy/TotalDegreeHomotopy.hpp"
#include "model/ShellEnergyModel.hpp"

namespace snapfoam::shell {

struct AllEquilibria {
    std::vector<Equilibrium> equilibria;  ///< real, sorted by the first coordinate
    HomotopyResult homotopy;              ///< every path, in scaled coordinates
    int rejected = 0;  ///< real roots whose real polish missed the residual tolerance
    bool complete() const { return homotopy.complete() && rejected == 0; }
};

/// Q in physical units (N m per unit q, as LoadModel::forces times lambda).
/// Throws InputError for a wrong size or a non-finite Q, or a total degree
/// beyond options.maxPaths.
AllEquilibria findAllEquilibria(const ShellEnergyModel& model, const Eigen::Ref<const Eigen::VectorXd>& Q,
                                const HomotopyOptions& options = {});

}  // namespace snapfoam::shell
