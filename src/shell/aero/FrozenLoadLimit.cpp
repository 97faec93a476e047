// SPDX-License-Identifier: GPL-3.0-or-later
#include "aero/FrozenLoadLimit.hpp"

#include "core/Error.hpp"

#include <cmath>
#include <string>

namespace snapfoam::shell {

const char* const frozenLoadLimitMeaning =
    "frozenLoadLimit_m_s: on the stable stretch that ends at the fold, the velocity at which its states stop being "
    "minima of the shell under their own load frozen (Hess E loses positive definiteness; only the aerodynamic "
    "stiffness -lambda dc/dq holds them beyond it). A scheme that minimises the shell under a frozen load at every "
    "update (every velocity loop) snaps there, not at the fold. frozenLoadGap_m_s = fold - limit is NOT in "
    "errorBar_m_s (model, remeshing noise, mesh bias): which of the two a real shell follows depends on whether the "
    "flow follows the shell while it moves (the time scales of shell and flow), a question of the model that this "
    "steady, quasi-static one does not answer. Null where the stretch is a frozen-load minimum up to its fold.";

namespace {

bool minimum(double smallestEigenvalue) { return smallestEigenvalue > 0; }

}  // namespace

FrozenLoadLimit frozenLoadLimitAlong(const std::vector<FrozenLoadState>& towardsFold, const FrozenLoadProbe& probe,
                                     const std::function<double(double)>& velocityOf)
{
    if (towardsFold.empty()) throw InputError("frozen-load limit: no state on the stretch");
    for (const auto& s : towardsFold)
        if (!std::isfinite(s.smallestEigenvalue))
            throw InputError("frozen-load limit: a non-finite eigenvalue of Hess E at U = " + std::to_string(s.velocity)
                             + " m/s");
    FrozenLoadLimit out;
    const double foldVelocity = towardsFold.back().velocity;
    std::size_t first = 0;  // the first frozen-load saddle from the far end
    while (first < towardsFold.size() && minimum(towardsFold[first].smallestEigenvalue)) ++first;
    if (first == towardsFold.size()) {
        out.status = "minimumUpToFold";
        return out;
    }
    const auto finish = [&](double U) {
        out.velocity = U;
        out.gap = foldVelocity - U;
        return out;
    };
    if (first == 0) {
        out.status = "saddleAtStretchStart";
        out.method = "at a branch point";
        return finish(towardsFold[0].velocity);
    }
    out.status = "limitBeforeFold";
    // Between the last minimum a and the first saddle b: lambda is monotone
    // there (a stable stretch has no fold inside it), so bisect in lambda.
    FrozenLoadState a = towardsFold[first - 1], b = towardsFold[first];
    const auto interpolated = [&] {
        const double t = a.smallestEigenvalue / (a.smallestEigenvalue - b.smallestEigenvalue);
        return velocityOf(a.lambda + t * (b.lambda - a.lambda));
    };
    out.method = "linear interpolation between branch points";
    if (!probe || a.lambda == b.lambda) return finish(interpolated());
    const FrozenLoadState a0 = a, b0 = b;
    bool probed = false;
    for (int it = 0; it < 40 && std::abs(velocityOf(a.lambda) - velocityOf(b.lambda)) > 1e-5; ++it) {
        const double lambda = 0.5 * (a.lambda + b.lambda);
        const auto found = probe(lambda, 0.5 * (a.q + b.q));
        if (!found || !std::isfinite(found->second)) {
            // the probe failed: interpolate between the branch points instead
            a = a0;
            b = b0;
            probed = false;
            break;
        }
        probed = true;
        FrozenLoadState m{found->first, lambda, velocityOf(lambda), found->second};
        (minimum(m.smallestEigenvalue) ? a : b) = m;
    }
    if (probed) out.method = "bisection on the branch";
    return finish(interpolated());
}

}  // namespace snapfoam::shell
