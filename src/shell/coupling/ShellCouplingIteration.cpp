// SPDX-License-Identifier: GPL-3.0-or-later
#include "coupling/ShellCouplingIteration.hpp"

#include "core/Error.hpp"

#include <cmath>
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

}  // namespace snapfoam::shell
