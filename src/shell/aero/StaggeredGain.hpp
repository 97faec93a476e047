// SPDX-License-Identifier: GPL-3.0-or-later
// Whether the staggered iteration (the paper's lagged scheme, or any
// unrelaxed fixed point shape -> flow -> shape) converges at a coupled state.
//
// The staggered iteration solves the shell under the forces of the previous
// shape: grad E(q_{k+1}) = lambda c(q_k). Linearised at a coupled state
// q* (grad E(q*) = lambda c(q*)), its error obeys
//     Hess E dq_{k+1} = lambda dc/dq dq_k,   so   dq_{k+1} = G dq_k,
//     G = lambda (Hess E)^-1 dc/dq,
// and it converges to q* only if the spectral radius of G is below 1. The
// coupled stiffness is K = Hess E - lambda dc/dq = Hess E (I - G): the
// coupled fold (K singular) is an eigenvalue 1 of G, the frozen-load limit
// (Hess E singular, FrozenLoadLimit.hpp) a pole of G. Where the flow's load
// weakens as the shell gives way (dc/dq opposing the motion) the dominant
// eigenvalue is negative, and the iterates alternate about q* with a growing
// amplitude once it passes -1: a flip of the iteration, not of the shell,
// which can throw a lagged loop over the frozen-load fold before the shell's
// own fold or limit. A loop taking one staggered step per velocity (lagSnaps
// follow) sees it as oscillations about the branch and an early snap.
// Relaxation (Aitken, IQN-ILS, the moving mesh's) exists to converge where
// the radius is above 1.
#pragma once

#include <Eigen/Core>

#include <complex>

namespace snapfoam::shell {

struct StaggeredGain {
    /// Spectral radius of G; +infinity where Hess E is singular.
    double radius = 0;
    /// The eigenvalue of G of largest modulus (NaN where Hess E is singular):
    /// negative real part = alternating iterates (a flip past -1).
    std::complex<double> dominant;
};

/// G = (Hess E)^-1 A with A = lambda dc/dq, both in the same (scaled)
/// coordinates; throws ConvergenceError when the eigenvalues do not converge.
StaggeredGain staggeredGain(const Eigen::Ref<const Eigen::MatrixXd>& hessian,
                            const Eigen::Ref<const Eigen::MatrixXd>& aeroStiffness);

}  // namespace snapfoam::shell
