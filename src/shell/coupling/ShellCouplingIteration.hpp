// SPDX-License-Identifier: GPL-3.0-or-later
// The shell's side of a partitioned steady FSI iteration, without the flow:
// given the generalised forces F the flow exerts on the current shape q_k,
// say how far q_k is from being consistent with them and where the shell
// goes next. The one implementation of the coupled update for both coupling
// schemes that iterate: a flow solver that moves its mesh with the shell
// (apps/shellSimpleFoam, scheme movingMesh) calls update() every few flow
// iterations; the velocity loop's fixed point (scripts/snapfoamloop/
// coupling.py, a fresh mesh per shape) replays its passes through replay()
// below after every flow solve (apps/shellCouplingUpdate).
//
// The load is relaxed, not the shape, so that every state handed to the flow
// is an exact equilibrium of the shell under a load it reached along a load
// path, and snaps are decided by that path (equilibria/QuasiStaticStep.hpp):
//   residual r_k = |G(q_k) - q_k| (scaled coordinates), G(q_k) the
//                  equilibrium reached from q_k under F(q_k);
//   load         L_{k+1} = accelerator(L_k, F(q_k)) on the scaled load
//                  L o scale (FixedPointAccelerator: constant, Aitken or
//                  IQN-ILS); L_0 = grad E(q_0);
//   state        q_{k+1} = the equilibrium reached from q_k along the straight
//                  load path L_k -> L_{k+1}.
// A relaxed path that meets a fold well inside the full step F - L stops
// short of it (foldApproach of the way to the fold) and the flow is asked
// again around that shape; only a fold within foldAccept of the full step
// (the branch cannot carry the flow's load however the step is relaxed) is
// crossed: that is a snap, recorded, and the accelerator restarts on the new
// branch. The accelerator is told how much of its step was taken
// (FixedPointAccelerator::shortenLastStep), so that Aitken's next factor
// starts from the relaxation actually applied (the secant is over the step
// taken). Converged: r_k < tolerance; then no move is proposed.
// Diverged: r_k not finite, or r_k > 1 and r_k > divergenceFactor r_0 with
// no snap since r_0 (r_0 the first residual of this iteration; the driver
// applies the same rule over all of a velocity's movingMesh runs with
// scripts/snapfoamloop/coupling.py DIVERGENCE_FACTOR, the same value:
// tests/foamCoupling/movingMeshTest.py compares them); then no move is
// proposed either. A scaled residual of 1
// is a shape one coordinate scale away from its own equilibrium: no longer
// a coupling that relaxation can still bring in.
#pragma once

#include "coupling/FixedPointAccelerator.hpp"
#include "equilibria/QuasiStaticStep.hpp"
#include "model/ShellEnergyModel.hpp"

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

namespace snapfoam::shell {

struct CouplingOptions {
    double tolerance = 0.05;   ///< on the scaled residual |G(q) - q|
    StepOptions step;          ///< the shell steps (minimiser, loadIncrements)
    double foldAccept = 0.05;  ///< a fold within this fraction of the full step is crossed
    double foldApproach = 0.9; ///< else the step stops at this fraction of the way to it
    int maxApproach = 8;       ///< shortened steps tried per update
    double divergenceFactor = 10;  ///< diverged: residual > 1 and > this x the first, no snap since

    /// Throws InputError naming the bad entry.
    void validate() const;
};

/// What one update did.
struct CouplingUpdate {
    int index = 0;                 ///< 0, 1, ... in the order of the calls
    double residual = 0;           ///< scaled |G(q_k) - q_k|
    bool converged = false;        ///< residual < tolerance: no move
    bool diverged = false;         ///< the divergence rule (above): no move
    bool fullStepSnaps = false;    ///< the unrelaxed step G(q_k) left the branch
    Eigen::VectorXd state;         ///< q_k (the shape the forces belong to)
    Eigen::VectorXd forces;        ///< F(q_k)
    Eigen::VectorXd load;          ///< L_k, the load q_k carries
    Eigen::VectorXd fullStep;      ///< G(q_k)
    Eigen::VectorXd next;          ///< q_{k+1} (q_k when converged)
    Eigen::VectorXd nextLoad;      ///< L_{k+1} (L_k when converged)
    double relaxation = 0;         ///< |L_{k+1} - L_k| / |F - L_k|, scaled
    int secantPairs = 0;           ///< IQN-ILS columns used
    int approaches = 0;            ///< steps shortened before a fold
    bool snapped = false;          ///< the move crossed a fold
    double snapLoadFraction = 0;   ///< where on L_k -> L_{k+1}
    double moveDistance = 0;       ///< scaled |q_{k+1} - q_k|
};

class ShellCouplingIteration {
public:
    /// q0 must be a stable equilibrium of some load (any state is an
    /// equilibrium of its own load grad E(q0)). Throws InputError for bad
    /// options or a state of the wrong size / not finite.
    ShellCouplingIteration(const ShellEnergyModel& model, std::unique_ptr<FixedPointAccelerator> accelerator,
                           const Eigen::Ref<const Eigen::VectorXd>& q0, const CouplingOptions& options = {});

    /// The forces of the flow around state(): the residual, and unless
    /// converged the move (the new state and load become current). Throws
    /// InputError for non-finite forces, ConvergenceError when a shell step
    /// fails (never a silent state).
    CouplingUpdate update(const Eigen::Ref<const Eigen::VectorXd>& forces);

    /// The residual alone (no move, no history): |G(q) - q| scaled.
    double residual(const Eigen::Ref<const Eigen::VectorXd>& forces) const;

    /// Forget the accelerator's history (a remesh, say); state and load stay.
    void restart();

    const Eigen::VectorXd& state() const { return q_; }
    const Eigen::VectorXd& load() const { return load_; }
    const Eigen::VectorXd& scale() const { return scale_; }
    const std::vector<CouplingUpdate>& history() const { return history_; }
    const FixedPointAccelerator& accelerator() const { return *accelerator_; }
    const CouplingOptions& options() const { return options_; }

private:
    StepResult step(const Eigen::Ref<const Eigen::VectorXd>& target) const;
    bool diverging(double residual) const;
    double scaledNorm(const Eigen::Ref<const Eigen::VectorXd>& dq) const;
    double scaledLoadNorm(const Eigen::Ref<const Eigen::VectorXd>& dF) const;

    const ShellEnergyModel& model_;
    std::unique_ptr<FixedPointAccelerator> accelerator_;
    CouplingOptions options_;
    Eigen::VectorXd scale_;
    Eigen::VectorXd q_;
    Eigen::VectorXd load_;
    std::vector<CouplingUpdate> history_;
};

/// One pass of a recorded coupled iteration: the shape the flow was solved
/// around and the generalised forces it gave there.
struct CouplingPass {
    Eigen::VectorXd state;
    Eigen::VectorXd forces;
};

/// The iteration through recorded passes, for a caller that keeps no C++
/// state between its flow solves (the velocity loop's fixed point, through
/// apps/shellCouplingUpdate): update() with each pass's forces in turn and
/// the last update returned. Everything an update depends on (state, load,
/// the accelerator's history, the first residual and the snaps of the
/// divergence rule) follows from the start state, the options and the
/// forces, so the replay is the iteration that made the history, bit for
/// bit. Checked: `iteration` has made no update yet (its start is pass 0's
/// state), and every pass's state is where the replay stands (scaled
/// distance <= stateTolerance); else InputError naming the pass.
CouplingUpdate replay(ShellCouplingIteration& iteration, const std::vector<CouplingPass>& passes,
                      double stateTolerance = 1e-12);

}  // namespace snapfoam::shell
