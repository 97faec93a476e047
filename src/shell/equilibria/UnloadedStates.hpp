// SPDX-License-Identifier: GPL-3.0-or-later
// The stable equilibria of the shell without load, for any kinematics: every
// one of them where the energy has the structure the exhaustive search needs,
// or else, up to homotopyMaxCoordinates coordinates, by the total-degree
// homotopy (src/shell/homotopy: 3^N paths, 6561 for N = 8, every one
// accounted for); beyond that, or when a path is not accounted for, Newton
// minimisation from q = 0, from the stable states of a smaller ansatz (its
// terms even in y, or its first 8 terms; found the same way) and from the
// stable states of the
// same shell perfectly clamped (the terms with a power of x >= 2, the root's
// coordinates at 0): an imperfect clamp keeps the perfect clamp's states
// nearby, and adds the straight one a soft root can hold.
#pragma once

#include "model/ShellEnergyModel.hpp"

#include <Eigen/Core>
#include <string>
#include <vector>

namespace snapfoam::shell {

/// Largest N for which the unloaded states are found by homotopy.
constexpr int homotopyMaxCoordinates = 8;

struct UnloadedStates {
    std::vector<Eigen::VectorXd> states;  ///< distinct, stable; physical coordinates
    bool exhaustive = false;              ///< every equilibrium was found (not only those Newton reached)
    std::string method;
};

/// Whether two stable states of model are one: within 5e-2 in the scaled
/// coordinates (relative) and of equal energy to 1e-8 (relative). A richer
/// ansatz's minima are flat (its monomials are nearly dependent on [0, Lx]),
/// so minimisations from different starts stop at visibly different points
/// of one valley to the gradient tolerance.
bool sameStableState(const ShellEnergyModel& model, const Eigen::Ref<const Eigen::VectorXd>& a,
                     const Eigen::Ref<const Eigen::VectorXd>& b);

/// Throws ConvergenceError when no stable state is found.
UnloadedStates findStableUnloadedStates(const ShellEnergyModel& model);

}  // namespace snapfoam::shell
