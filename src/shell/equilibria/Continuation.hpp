// SPDX-License-Identifier: GPL-3.0-or-later
// Pseudo-arclength continuation of the equilibria of E(q) - lambda c(q).q
// (for a conservative c) i.e. of  R(q, lambda) = grad E(q) - lambda c(q) = 0,
// through folds, for any LoadModel. Folds are where d lambda/ds changes sign;
// each is located by a bracketed root search on that tangent component, which
// needs only R and its Jacobian (so it works for flow loads as well).
#pragma once

#include "loads/LoadModel.hpp"
#include "model/ShellEnergyModel.hpp"

#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

namespace snapfoam::shell {

struct ContinuationPoint;

struct ContinuationOptions {
    double lambdaMin = -1e300, lambdaMax = 1e300;  ///< stop when leaving this range
    double initialStep = 0.05;   ///< arclength in scaled coordinates (q / scale, lambda / lambdaScale)
    double maxStep = 0.2;
    double minStep = 1e-8;
    int maxSteps = 5000;
    double lambdaScale = 1.0;    ///< typical size of lambda (e.g. 10 N) so both unknowns are O(1)
    int maxFolds = 10;           ///< stop after this many folds
    int initialDirection = +1;   ///< +1: start towards increasing lambda, -1: decreasing
    /// Optional: true stops the trace after this point (e.g. it left the region
    /// where the load model is trusted); the point is kept, stopReason says so.
    std::function<bool(const ContinuationPoint&)> stopAt;
    /// true: a failure after the start (corrector at the minimum step, a fold
    /// not located) ends the trace with the points so far and stopReason
    /// "failed: <why>" instead of throwing; no fold is ever reported unlocated.
    bool stopOnFailure = false;
};

struct ContinuationPoint {
    Eigen::VectorXd q;
    double lambda = 0;
    double smallestEigenvalue = 0;  ///< of the symmetric part of dR/dq, scaled coordinates
    bool stable = false;
};

struct ContinuationResult {
    std::vector<ContinuationPoint> points;
    std::vector<ContinuationPoint> folds;   ///< in the order met
    std::vector<int> foldIsMaximum;         ///< 1 where lambda peaks (a snap when loading), 0 where it dips
    std::vector<int> foldAfterPoint;        ///< each fold lies between points[i] and points[i + 1]
    int rejectedSteps = 0;
    std::string stopReason;
};

/// Traces from an equilibrium (q0, lambda0), initially towards increasing lambda
/// (decreasing with initialDirection = -1).
/// Throws ConvergenceError when the corrector fails at the minimum step.
ContinuationResult continueEquilibria(const ShellEnergyModel& model, const LoadModel& load,
                                      const Eigen::Ref<const Eigen::VectorXd>& q0, double lambda0,
                                      const ContinuationOptions& options = {});

}  // namespace snapfoam::shell
