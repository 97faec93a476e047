// SPDX-License-Identifier: GPL-3.0-or-later
// What the aeroelastic study needs of the shell alone, for any kinematics
// (N coordinates, clamp, support), and kept between rounds and runs:
//  - the stable unloaded states (findStableUnloadedStates: exhaustive up to
//    homotopyMaxCoordinates, Newton's starts beyond), plus, beyond the
//    exhaustive range, the stable crossings of F = 0 by the traced tip-load
//    path (Newton's starts miss the opened state there: commit 395d55b, the
//    velocity loop does the same);
//  - the opened tip-load states, seeds of the opened branch: exhaustive where
//    the energy is quadratic in all coordinates but one (EquilibriumFinder),
//    else the stable stretches of the tip-load path traced by pseudo-arclength
//    continuation from the most curled unloaded state, other than that state's;
//  - per stored flow solve, seeds of other branches: equilibria of the
//    shell under that solve's forces frozen in direction (exhaustive sweep
//    where it applies, else continuation from every unloaded state and from
//    the frozen equilibrium nearest the solved shape).
// None of it depends on the aerodynamic model, so a round, a later run or a
// thickness factor with the same shell reuses it (shellContinuation keeps it
// in postProcessing/continuation/ under the shell's key). Where a part
// cannot be computed the reason is kept in `notes`, never dropped.
#pragma once

#include "aero/AerodynamicModel.hpp"
#include "core/Json.hpp"
#include "model/ShellEnergyModel.hpp"

#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

namespace snapfoam::shell {

/// A start for a branch: an equilibrium of some load (not yet of the model).
struct AeroSeed {
    Eigen::VectorXd q;       ///< physical coordinates
    double lambda = 0;       ///< the load parameter it belongs to (Pa; for a tip-load state: its F in N)
    std::string what;
};

/// The frozen-direction seeds of one flow solve.
struct FrozenDirectionSeeds {
    std::vector<AeroSeed> seeds;  ///< lambda in Pa (1/2 rho U^2)
    std::string method;
    std::string note;             ///< why there are none or fewer than asked, if so
};

struct AeroShellStates {
    std::string key;                      ///< shellModelKey of the model
    std::vector<Eigen::VectorXd> unloaded;  ///< stable at F = 0, physical
    bool unloadedExhaustive = false;
    std::string unloadedMethod;
    std::vector<AeroSeed> openedTipLoad;  ///< lambda: the tip load F (N)
    std::string openedMethod;
    std::vector<std::string> notes;       ///< what could not be computed, and why
    /// keyed by frozenSeedsKey(sample, lambdaMax)
    std::map<std::string, FrozenDirectionSeeds> frozen;
    double seconds = 0;                   ///< CPU-wall time spent computing the shell part (not the frozen seeds)
};

/// A hash (16 hex digits, FNV-1a 64) of everything the shell states depend
/// on: the kinematics (names, powers, Legendre factors, restraints), the
/// planform, the coordinate scale and every coefficient of the energy
/// polynomial to the last bit. Two models with the same key have the same
/// equilibria.
std::string shellModelKey(const ShellEnergyModel& model);

/// The unloaded states and the opened tip-load seeds (the costly part:
/// about a minute of CPU at N = 9 or 36). Throws ConvergenceError when no
/// stable unloaded state is found.
AeroShellStates computeAeroShellStates(const ShellEnergyModel& model);

/// Key of one solve's frozen-direction seeds: its id, its shape and forces
/// per lambda (to the bit) and the lambda range.
std::string frozenSeedsKey(const AerodynamicSample& sample, double lambdaMax);

/// The seeds of the load lambda c frozen in direction, lambda in [0, lambdaMax].
/// Failures become the note, not an exception.
FrozenDirectionSeeds computeFrozenDirectionSeeds(const ShellEnergyModel& model, const AeroShellStates& states,
                                                 const AerodynamicSample& sample, double lambdaMax,
                                                 double distinctDistance);

/// The cache file's content, and back; InputError naming `what` (the file)
/// when it is not such a record or belongs to another number of coordinates.
json::Json aeroShellStatesJson(const AeroShellStates& s);
AeroShellStates aeroShellStatesFromJson(const json::Json& j, int coordinates, const std::string& what);

}  // namespace snapfoam::shell
