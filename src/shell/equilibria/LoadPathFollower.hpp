// SPDX-License-Identifier: GPL-3.0-or-later
// The equilibrium branch under a load that moves along a straight segment,
//   grad E(q) = F(t) = F_start + t (F_end - F_start),   t in [0, 1],
// followed by pseudo-arclength continuation in (q, t) while the Hessian stays
// positive definite. It stops either at t = 1 exactly (Newton-corrected
// there, not at the last continuation step) or where the smallest Hessian
// eigenvalue reaches zero: a fold (dt/ds changes sign) or a bifurcation,
// located by a bracketed root of that eigenvalue along the branch. On a
// stable branch of a dead load t increases monotonically (x'(t) = H^-1 dF),
// so everything before that point is the quasi-static path itself.
#pragma once

#include "model/ShellEnergyModel.hpp"

#include <Eigen/Core>
#include <optional>

namespace snapfoam::shell {

struct PathFollowOptions {
    double maxLoadStep = 0.05;  ///< largest continuation step in t (the result does not depend on it)
    double maxArcStep = 0.2;    ///< largest arclength step, scaled coordinates
    double minArcStep = 1e-10;
    int maxSteps = 20000;
};

/// Where the branch stops being stable.
struct CriticalPoint {
    double t = 0;                    ///< load fraction
    Eigen::VectorXd q;               ///< physical coordinates
    Eigen::VectorXd mode;            ///< eigenvector of the vanishing eigenvalue, scaled coordinates, unit
    double smallestEigenvalue = 0;   ///< there (zero to rounding, or negative for an unstable start)
    bool fold = false;               ///< dt/ds changes sign there (else: a bifurcation or an unstable start)
};

struct PathSegment {
    Eigen::VectorXd q;               ///< physical: at t = 1 when reachedEnd, else the critical state
    double t = 0;
    bool reachedEnd = false;
    std::optional<CriticalPoint> critical;
    int steps = 0;                   ///< accepted continuation steps
    int newtonIterations = 0;        ///< corrector iterations, summed
    double smallestEigenvalueMin = 0;  ///< minimum over the points visited
    double smallestEigenvalueEnd = 0;
    double residual = 0;             ///< relative residual of the final point
};

class LoadPathFollower {
public:
    /// Forces in physical units (N for a tip force).
    LoadPathFollower(const ShellEnergyModel& model, const Eigen::Ref<const Eigen::VectorXd>& startForces,
                     const Eigen::Ref<const Eigen::VectorXd>& endForces, const PathFollowOptions& options = {});

    /// From an equilibrium q0 at F(t0) (relative residual at most 1e-8,
    /// else InputError; polished by Newton at fixed t0) towards t = 1. A start whose
    /// Hessian is not positive definite returns at once with critical set
    /// (t = t0, fold = false): it is not on a stable branch. Throws
    /// ConvergenceError when the corrector fails at the smallest step.
    PathSegment follow(const Eigen::Ref<const Eigen::VectorXd>& q0, double t0) const;

    /// F(t), physical units.
    Eigen::VectorXd forces(double t) const;

private:
    class System;
    const ShellEnergyModel& model_;
    Eigen::VectorXd start_, end_;
    PathFollowOptions options_;
};

}  // namespace snapfoam::shell
