// SPDX-License-Identifier: GPL-3.0-or-later
#include "aero/StaggeredGain.hpp"

#include "core/Error.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include <cmath>
#include <limits>

namespace snapfoam::shell {

StaggeredGain staggeredGain(const Eigen::Ref<const Eigen::MatrixXd>& hessian,
                            const Eigen::Ref<const Eigen::MatrixXd>& aeroStiffness)
{
    SNAPFOAM_ASSERT(hessian.rows() == hessian.cols() && aeroStiffness.rows() == hessian.rows()
                        && aeroStiffness.cols() == hessian.cols(),
                    "staggeredGain: Hess E and lambda dc/dq must be square and of one size");
    StaggeredGain out;
    const Eigen::FullPivLU<Eigen::MatrixXd> lu(hessian);
    if (!lu.isInvertible()) {
        // at the frozen-load limit itself: the iteration's gain has a pole there
        out.radius = std::numeric_limits<double>::infinity();
        out.dominant = {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()};
        return out;
    }
    const Eigen::MatrixXd G = lu.solve(aeroStiffness);
    const Eigen::EigenSolver<Eigen::MatrixXd> eig(G, false);
    if (eig.info() != Eigen::Success) throw ConvergenceError("staggeredGain: the eigenvalues of (Hess E)^-1 lambda dc/dq did not converge");
    Eigen::Index k = 0;
    eig.eigenvalues().cwiseAbs().maxCoeff(&k);
    out.dominant = eig.eigenvalues()[k];
    out.radius = std::abs(out.dominant);
    return out;
}

}  // namespace snapfoam::shell
