// SPDX-License-Identifier: GPL-3.0-or-later
// allEquilibria.json: every equilibrium of the shell at chosen tip loads (the
// homotopy's), with every path's fate and the polynomial system itself in
// the scaled coordinates the homotopy solved, so that an independent solver
// (PHCpack: tests/foamCoupling/homotopyCheck.py) can solve the same system.
#pragma once

#include "homotopy/AllEquilibria.hpp"

#include <string>
#include <vector>

namespace snapfoam::shell {

struct LoadedEquilibria {
    double load = 0;                  ///< N (shallow tip dead load)
    Eigen::VectorXd forces;           ///< generalised forces Q at that load
    AllEquilibria result;
};

/// Every equilibrium at each tip load (shallow dead load along -z at (Lx, 0)).
std::vector<LoadedEquilibria> allEquilibriaUnderTipLoads(const ShellEnergyModel& model,
                                                         const std::vector<double>& loads,
                                                         const HomotopyOptions& options = {});

void writeAllEquilibriaJson(const std::string& path, const ShellEnergyModel& model,
                            const std::vector<LoadedEquilibria>& results);

/// A few lines per load for the terminal.
std::string summariseAllEquilibria(const ShellEnergyModel& model, const std::vector<LoadedEquilibria>& results);

}  // namespace snapfoam::shell
