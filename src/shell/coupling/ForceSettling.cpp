// SPDX-License-Identifier: GPL-3.0-or-later
#include "coupling/ForceSettling.hpp"

#include "core/Error.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace snapfoam::shell {

ForceSettling::ForceSettling(const Eigen::Ref<const Eigen::VectorXd>& scale, int window, double tolerance)
    : scale_(scale), window_(window), tolerance_(tolerance)
{
    if (window < 2) throw InputError("force settling: the window must be at least 2 iterations, got "
                                     + std::to_string(window));
    requirePositive(tolerance, "force settling tolerance");
    if (scale.size() == 0) throw InputError("force settling: no coordinates");
    for (Eigen::Index j = 0; j < scale.size(); ++j)
        if (!std::isfinite(scale[j]) || !(scale[j] > 0))
            throw InputError("force settling: the scale of coordinate " + std::to_string(j)
                             + " is not a positive finite number");
}

void ForceSettling::add(double drag, const Eigen::Ref<const Eigen::VectorXd>& forces)
{
    if (forces.size() != scale_.size())
        throw InputError("force settling: " + std::to_string(forces.size()) + " generalised forces for "
                         + std::to_string(scale_.size()) + " coordinates");
    drag_.push_back(drag);
    forces_.push_back(forces.cwiseProduct(scale_));
    while (static_cast<int>(drag_.size()) > window_) {
        drag_.pop_front();
        forces_.pop_front();
    }
}

void ForceSettling::restart()
{
    drag_.clear();
    forces_.clear();
}

double ForceSettling::dragVariation() const
{
    if (!full()) return -1;
    const auto [lo, hi] = std::minmax_element(drag_.begin(), drag_.end());
    double mean = 0;
    for (double d : drag_) mean += d / static_cast<double>(drag_.size());
    if (*hi == *lo) return 0;
    return mean == 0 ? HUGE_VAL : (*hi - *lo) / std::abs(mean);
}

double ForceSettling::forceVariation() const
{
    if (!full()) return -1;
    Eigen::VectorXd mean = Eigen::VectorXd::Zero(scale_.size());
    for (const Eigen::VectorXd& f : forces_) mean += f / static_cast<double>(forces_.size());
    double diameter = 0;
    for (std::size_t i = 0; i < forces_.size(); ++i)
        for (std::size_t j = i + 1; j < forces_.size(); ++j)
            diameter = std::max(diameter, (forces_[i] - forces_[j]).norm());
    if (diameter == 0) return 0;
    const double size = mean.norm();
    return size == 0 ? HUGE_VAL : diameter / size;
}

bool ForceSettling::settled() const
{
    return full() && dragVariation() < tolerance_ && forceVariation() < tolerance_;
}

}  // namespace snapfoam::shell
