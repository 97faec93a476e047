// SPDX-License-Identifier: GPL-3.0-or-later
// The tip-load study behind shellEquilibria: every equilibrium over a load
// sweep (shallow dead load, exhaustive), the bistability thresholds at the
// folds, and the same dead force applied at the tip of the large-rotation
// surface traced by continuation, so users see how much the load
// description matters (and as a follower force along the tip normal). Writes
// branches.csv, thresholds.json, largeRotationBranch.csv and
// largeRotationFollowerBranch.csv; knows nothing of OpenFOAM.
#pragma once

#include "equilibria/Continuation.hpp"
#include "equilibria/LoadSweep.hpp"

#include <string>

namespace snapfoam::shell {

struct EquilibriumStudyOptions {
    double firstLoad = 0.0;    ///< N
    double lastLoad = 40.0;    ///< N
    int loadCount = 601;
    double thresholdMaxLoad = 60.0;  ///< search range for F1, F2 (N)
    /// F1, F2 by following the branches (locateBistabilityThresholds); this
    /// many loads for the sweep it falls back to where following fails.
    int thresholdSweepCount = 601;
    double largeRotationMaxLoad = 60.0;  ///< continuation range (N)
    void validate() const;
};

struct EquilibriumStudyResult {
    LoadSweepResult sweep;
    BistabilityThresholds shallow;
    ContinuationResult largeRotation;          ///< dead force along -z at S(Lx, 0)
    ContinuationResult largeRotationFollower;  ///< force along -n(Lx, 0), turning with the tip
    double sweepSeconds = 0, thresholdSeconds = 0, continuationSeconds = 0;
};

EquilibriumStudyResult runEquilibriumStudy(const ShellEnergyModel& model, const EquilibriumStudyOptions& options);

/// F, branch, stable, q..., tipDeflection w(Lx, 0), smallestEigenvalue.
void writeBranchesCsv(const std::string& path, const ShellEnergyModel& model, const EquilibriumStudyResult& r);
/// F, q..., tipHeight S_z(Lx, 0), stable, smallestEigenvalue of a continuation.
void writeContinuationCsv(const std::string& path, const ShellEnergyModel& model, const ContinuationResult& r);
void writeThresholdsJson(const std::string& path, const ShellEnergyModel& model, const EquilibriumStudyResult& r);
/// A few readable lines for the terminal.
std::string summarise(const ShellEnergyModel& model, const EquilibriumStudyResult& r);

}  // namespace snapfoam::shell
