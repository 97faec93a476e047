// SPDX-License-Identifier: GPL-3.0-or-later
// Every isolated solution of a polynomial system F(x) = 0 (a GradientSystem)
// by total-degree homotopy continuation, with every path accounted for.
//
// Start system G_i = x_i^d_i - x0^d_i, whose prod d_i solutions (roots of
// unity) are known; homotopy H(X, t) = (1 - t) gamma G^h(X) + t F^h(X) in
// projective coordinates X = (x0, x) on a random affine patch a.X = 1, with
// a random complex gamma (the "gamma trick": for all but finitely many gamma
// the paths are nonsingular for t in [0, 1), so none meet or turn back;
// Sommese and Wampler, The Numerical Solution of Systems of Polynomials,
// 2005, ch. 7-8). Paths are tracked by an RK4 predictor and a Newton
// corrector with adaptive steps, up to t = 1 - endgameStart; then
//  * |x0| / |X| < infinityTolerance: the path goes to infinity (the Bezout
//    number overcounts the finite solutions; such paths are counted, not lost);
//  * otherwise x = X[1:] / x0 is refined by Newton on F itself: a quadratic
//    convergence with a well-conditioned Jacobian makes it a nonsingular
//    root; a slow one a singular root (a multiple root such as a fold's, met
//    by several paths: reported once with its multiplicity, to the accuracy
//    the endgame reaches, about endgameStart^(1 / multiplicity)).
// Completeness checks: two paths must never end at the same nonsingular
// root (that is path jumping); such paths are tracked again with smaller
// steps and a tighter corrector, up to `retries` times. A path that still
// fails, or still jumps, is counted as failed and the result is incomplete:
// callers must not claim "every equilibrium" then.
#pragma once

#include "homotopy/GradientSystem.hpp"

#include <Eigen/Core>
#include <string>
#include <vector>

namespace snapfoam::shell {

struct HomotopyOptions {
    double maxPaths = 2e5;            ///< refuse larger total degrees (InputError)
    unsigned seed = 20261216;         ///< gamma and the patch (deterministic runs)
    double initialStep = 0.01;        ///< in t
    double maxStep = 0.05;
    double minStep = 1e-13;
    double correctorTolerance = 1e-9; ///< |dX| / |X| of the Newton corrector
    int correctorIterations = 3;
    double endgameStart = 1e-10;      ///< track up to t = 1 - endgameStart
    double infinityTolerance = 1e-7;  ///< |x0| / |X| below: at infinity
    double realTolerance = 1e-8;      ///< |Im x| / (1 + |x|) below: real (1e-5 for a singular root)
    /// Condition number of dF/dx (relative to its terms) above which a root
    /// is singular: two roots closer than about 1/singularCondition (relative)
    /// are one multiple root to double precision, and are reported as one.
    double singularCondition = 1e7;
    int retries = 2;
    void validate() const;
};

struct HomotopyRoot {
    Eigen::VectorXcd x;
    bool real = false;
    bool singular = false;
    int multiplicity = 1;             ///< paths that ended here
    double residual = 0;              ///< |F(x)| / (1 + |F scale|) after Newton
    double condition = 0;             ///< of dF/dx at x
};

struct HomotopyResult {
    double totalDegree = 0;           ///< paths started
    int nonsingularPaths = 0, singularPaths = 0, infinitePaths = 0, failedPaths = 0;
    int retrackedPaths = 0;           ///< tracked again (path jumping or a failed step)
    /// Non-real roots whose complex conjugate no path reached: the system is
    /// real, so the conjugate is a root too; it is added (Newton-polished) and
    /// one path counted at infinity is taken to have been lost to it. A path
    /// lost to a real root cannot be detected this way (tests compare the
    /// real roots with PHCpack's).
    int completedByConjugation = 0;
    std::vector<HomotopyRoot> roots;  ///< distinct finite roots
    std::vector<std::string> failures;  ///< why each failed path failed
    double seconds = 0;
    bool complete() const { return failedPaths == 0; }
    int realRoots() const;
    /// One line: paths, finite (real), singular, at infinity, failed.
    std::string summary() const;
};

/// Throws InputError when the total degree exceeds options.maxPaths.
HomotopyResult solveByTotalDegreeHomotopy(const GradientSystem& system,
                                         const HomotopyOptions& options = {});

}  // namespace snapfoam::shell
