// SPDX-License-Identifier: GPL-3.0-or-later
// Have the flow's forces settled at one shape? The test of the shellForces
// function object (a fixed-shape solve's convergence) and of the coupled
// solver (apps/shellSimpleFoam, before it calls a state consistent), with
// the same scale: over the last `window` flow iterations at the same shape
//   drag      (max - min) / |mean|                          < tolerance, and
//   forces    max_{i,j} |(F_i - F_j) o scale| / |mean F o scale| < tolerance,
// F_i the generalised forces of iteration i, `o scale` the product with the
// coordinates' scale: the energy-like load norm in which the coupling
// iteration relaxes the load and whose image is the scaled state residual
// (ShellCouplingIteration::scaledLoadNorm).
//
// Why not every force on its own (shellForces' window before: each F_k
// within tolerance of its own mean, floored at 1e-3 of the largest): the residual
// sees a force through its scaled size, and a force that is small in that
// norm moves the state by little however noisy it is relative to itself.
// With many coordinates (36 Legendre terms) several such forces kept
// varying by 0.25-0.65% of themselves while the coupled residual stayed
// below its tolerance for 28 updates, and the solve ended capped. With one
// coordinate both tests are the same (the diameter of a set of numbers is
// max - min); with a few of similar scaled size they differ by at most the
// square root of their number (the vector test the looser).
#pragma once

#include <Eigen/Core>
#include <deque>

namespace snapfoam::shell {

class ForceSettling {
public:
    /// Throws InputError for a window below 2, a tolerance not positive or
    /// a scale not positive and finite.
    ForceSettling(const Eigen::Ref<const Eigen::VectorXd>& scale, int window, double tolerance);

    /// The forces of one more flow iteration at the current shape.
    void add(double drag, const Eigen::Ref<const Eigen::VectorXd>& forces);

    /// The shape changed: the window starts again.
    void restart();

    bool full() const { return static_cast<int>(drag_.size()) >= window_; }

    /// Over the full window (-1 before): (max - min) / |mean| of the drag.
    double dragVariation() const;

    /// Over the full window (-1 before): the scaled diameter of the forces
    /// relative to their scaled mean (above).
    double forceVariation() const;

    bool settled() const;

private:
    Eigen::VectorXd scale_;
    int window_;
    double tolerance_;
    std::deque<double> drag_;
    std::deque<Eigen::VectorXd> forces_;
};

}  // namespace snapfoam::shell
