// SPDX-License-Identifier: GPL-3.0-or-later
#include "coupling/ShellCouplingIteration.hpp"

#include "core/Error.hpp"

#include <cmath>
#include <sstream>
#include <utility>

namespace snapfoam::shell {

void CouplingOptions::validate() const
{
    requirePositive(tolerance, "coupling tolerance");
    if (!(foldAccept > 0.0 && foldAccept < 1.0))
        throw InputError("coupling foldAccept must lie in (0, 1), got " + std::to_string(foldAccept));
    if (!(foldApproach > 0.0 && foldApproach < 1.0))
        throw InputError("coupling foldApproach must lie in (0, 1), got " + std::to_string(foldApproach));
    if (!(divergenceFactor > 1.0) || !std::isfinite(divergenceFactor))
        throw InputError("coupling divergenceFactor must be a finite number above 1, got "
                         + std::to_string(divergenceFactor));
    if (maxApproach < 1) throw InputError("coupling maxApproach must be at least 1, got " + std::to_string(maxApproach));
    if (step.loadIncrements < 1)
        throw InputError("loadIncrements must be at least 1, got " + std::to_string(step.loadIncrements));
}

ShellCouplingIteration::ShellCouplingIteration(const ShellEnergyModel& model,
                                               std::unique_ptr<FixedPointAccelerator> accelerator,
                                               const Eigen::Ref<const Eigen::VectorXd>& q0,
                                               const CouplingOptions& options)
    : model_(model), accelerator_(std::move(accelerator)), options_(options), scale_(model.coordinateScale())
{
    SNAPFOAM_ASSERT(accelerator_ != nullptr, "no accelerator");
    options_.validate();
    if (q0.size() != model.size())
        throw InputError("coupling: the state has " + std::to_string(q0.size()) + " coordinates, the kinematics "
                         + std::to_string(model.size()));
    for (Eigen::Index j = 0; j < q0.size(); ++j) requireFinite(q0[j], "coupling: state coordinate " + std::to_string(j));
    q_ = q0;
    // q0 is the exact equilibrium of the load it carries
    load_ = model_.total().gradient(q_);
}

StepResult ShellCouplingIteration::step(const Eigen::Ref<const Eigen::VectorXd>& target) const
{
    return quasiStaticStep(model_, target, q_, options_.step);
}

double ShellCouplingIteration::scaledNorm(const Eigen::Ref<const Eigen::VectorXd>& dq) const
{
    return dq.cwiseQuotient(scale_).norm();
}

double ShellCouplingIteration::scaledLoadNorm(const Eigen::Ref<const Eigen::VectorXd>& dF) const
{
    // A force times its coordinate's scale: energy-like, O(1) per coordinate
    return dF.cwiseProduct(scale_).norm();
}

double ShellCouplingIteration::residual(const Eigen::Ref<const Eigen::VectorXd>& forces) const
{
    if (forces.size() != q_.size())
        throw InputError("coupling: " + std::to_string(forces.size()) + " generalised forces for "
                         + std::to_string(q_.size()) + " coordinates");
    for (Eigen::Index j = 0; j < forces.size(); ++j)
        requireFinite(forces[j], "coupling: generalised force " + std::to_string(j));
    return scaledNorm(step(forces).q - q_);
}

CouplingUpdate ShellCouplingIteration::update(const Eigen::Ref<const Eigen::VectorXd>& forces)
{
    if (forces.size() != q_.size())
        throw InputError("coupling: " + std::to_string(forces.size()) + " generalised forces for "
                         + std::to_string(q_.size()) + " coordinates");
    for (Eigen::Index j = 0; j < forces.size(); ++j)
        requireFinite(forces[j], "coupling: generalised force " + std::to_string(j));

    CouplingUpdate u;
    u.index = static_cast<int>(history_.size());
    u.state = q_;
    u.forces = forces;
    u.load = load_;
    const StepResult full = step(forces);
    u.fullStep = full.q;
    u.fullStepSnaps = full.snapped;
    u.residual = scaledNorm(full.q - q_);
    u.next = q_;
    u.nextLoad = load_;
    if (u.residual < options_.tolerance) {
        u.converged = true;
        history_.push_back(u);
        return u;
    }
    if (diverging(u.residual)) {
        u.diverged = true;
        history_.push_back(u);
        return u;
    }

    // The accelerator works on the scaled load (O(1) per coordinate)
    const Eigen::VectorXd x = load_.cwiseProduct(scale_);
    const Eigen::VectorXd image = forces.cwiseProduct(scale_);
    Eigen::VectorXd target = accelerator_->next(x, image).cwiseQuotient(scale_);
    u.secantPairs = accelerator_->secantPairs();
    const double proposedLength = scaledLoadNorm(target - load_);

    const double fullLength = scaledLoadNorm(forces - load_);
    StepResult s = target.isApprox(forces, 0.0) ? full : step(target);
    for (int i = 0; i < options_.maxApproach && s.snapped; ++i) {
        const double fraction = s.snapLoadFraction().value_or(0.0);
        const double reach = fraction * scaledLoadNorm(target - load_) / fullLength;
        if (reach <= options_.foldAccept) break;  // at the fold already: the snap
        target = load_ + options_.foldApproach * fraction * (target - load_);
        s = step(target);
        ++u.approaches;
    }
    if (s.snapped) {
        u.snapped = true;
        u.snapLoadFraction = s.snapLoadFraction().value_or(0.0);
        // The history belongs to the old branch
        accelerator_->restart();
    } else if (u.approaches > 0 && proposedLength > 0.0) {
        // Taken short of the fold, along the proposed step: the accelerator
        // goes on from the step actually taken (Aitken's next factor)
        accelerator_->shortenLastStep(scaledLoadNorm(target - load_) / proposedLength);
    }
    u.relaxation = scaledLoadNorm(target - load_) / fullLength;
    u.next = s.q;
    u.nextLoad = target;
    u.moveDistance = scaledNorm(s.q - q_);
    q_ = s.q;
    load_ = target;
    history_.push_back(u);
    return u;
}

bool ShellCouplingIteration::diverging(double residual) const
{
    if (!std::isfinite(residual)) return true;
    if (history_.empty()) return false;
    for (const CouplingUpdate& u : history_)
        if (u.snapped) return false;  // another branch: the first residual says nothing about it
    return residual > 1.0 && residual > options_.divergenceFactor * history_.front().residual;
}

void ShellCouplingIteration::restart()
{
    accelerator_->restart();
}

CouplingUpdate replay(ShellCouplingIteration& iteration, const std::vector<CouplingPass>& passes,
                      double stateTolerance)
{
    if (passes.empty()) throw InputError("coupling replay: no pass to replay");
    if (!iteration.history().empty())
        throw InputError("coupling replay: the iteration has already made "
                         + std::to_string(iteration.history().size()) + " updates (a replay starts afresh)");
    CouplingUpdate last;
    for (std::size_t k = 0; k < passes.size(); ++k) {
        const CouplingPass& p = passes[k];
        if (p.state.size() != iteration.state().size())
            throw InputError("coupling replay: pass " + std::to_string(k) + " has a state of "
                             + std::to_string(p.state.size()) + " coordinates, the kinematics "
                             + std::to_string(iteration.state().size()));
        for (Eigen::Index j = 0; j < p.state.size(); ++j)
            requireFinite(p.state[j], "coupling replay: pass " + std::to_string(k) + " state coordinate "
                                          + std::to_string(j));
        // The forces belong to the recorded state: it must be where the
        // replayed iteration stands, else they would be applied to another
        // shape (a history made with other settings, another shell, or
        // after a change of the code)
        const double d = (p.state - iteration.state()).cwiseQuotient(iteration.scale()).norm();
        if (!(d <= stateTolerance)) {
            std::ostringstream msg;
            msg << "coupling replay: the state of pass " << k << " is at scaled distance " << d
                << " from " << (k == 0 ? "the start state" : "where the update of pass " + std::to_string(k - 1)
                                                                 + " left the shell")
                << " (at most " << stateTolerance
                << "): the history was not made by this iteration (other settings, shell or start?)";
            throw InputError(msg.str());
        }
        last = iteration.update(p.forces);
    }
    return last;
}

}  // namespace snapfoam::shell
