// SPDX-License-Identifier: GPL-3.0-or-later
// Tip loads of the large-rotation surface against the surface itself
// (ShellSurface, an independent quadrature) and their Jacobians against
// finite differences.
#include "loads/LoadModel.hpp"
#include "surface/ShellSurface.hpp"

#include <gtest/gtest.h>

using namespace snapfoam::shell;

namespace {

const Planform planform{};
const Kinematics kinematics = Kinematics::paperAnsatz();

void expectJacobianMatchesFiniteDifferences(const LoadModel& load, const Eigen::Vector3d& q)
{
    const Eigen::MatrixXd J = load.forceJacobian(q);
    const Eigen::Vector3d h(1e-6, 1e-5, 1e-4);
    for (int k = 0; k < 3; ++k) {
        Eigen::Vector3d e = Eigen::Vector3d::Zero();
        e[k] = h[k];
        const Eigen::VectorXd d = (load.forces(q + e) - load.forces(q - e)) / (2 * h[k]);
        for (int j = 0; j < 3; ++j)
            EXPECT_NEAR(J(j, k), d[j], 1e-6 * (J.cwiseAbs().maxCoeff() + 1e-12)) << load.name() << " " << j << k;
    }
}

}  // namespace

TEST(LoadModel, TipLoadsMatchTheSurfaceAndTheShallowLoadWhenFlat)
{
    const ShellSurface surface(kinematics, planform, SurfaceModel::LargeRotation);
    const LargeRotationTipLoad dead(kinematics, planform);
    const LargeRotationFollowerTipLoad follower(kinematics, planform);
    const ShallowTipLoad shallow(kinematics, planform);
    for (const Eigen::Vector3d& q : {Eigen::Vector3d(13.3, -39.3, -10.4), Eigen::Vector3d(4.0, 10.0, 20.0)}) {
        const Eigen::Matrix3Xd dS = surface.virtualDisplacements(q, planform.Lx, 0.0);
        const Eigen::Vector3d n = surface.frame(q, planform.Lx, 0.0).n;
        const Eigen::VectorXd cd = dead.forces(q), cf = follower.forces(q);
        for (int j = 0; j < 3; ++j) {
            EXPECT_NEAR(cd[j], -dS(2, j), 1e-9 * dS.cwiseAbs().maxCoeff());
            EXPECT_NEAR(cf[j], -n.dot(dS.col(j)), 1e-9 * dS.cwiseAbs().maxCoeff());
        }
        EXPECT_NEAR(dead.tipHeight(q), surface.position(q, planform.Lx, 0.0)[2], 1e-10);
    }
    const Eigen::Vector3d flat = Eigen::Vector3d::Zero();
    EXPECT_LT((dead.forces(flat) - shallow.forces(flat)).norm(), 1e-12);
    EXPECT_LT((follower.forces(flat) - shallow.forces(flat)).norm(), 1e-12);
}

TEST(LoadModel, JacobiansMatchFiniteDifferences)
{
    const LargeRotationTipLoad dead(kinematics, planform);
    const LargeRotationFollowerTipLoad follower(kinematics, planform);
    for (const Eigen::Vector3d& q : {Eigen::Vector3d(13.3, -39.3, -10.4), Eigen::Vector3d(-2.0, 8.0, 25.0)}) {
        expectJacobianMatchesFiniteDifferences(dead, q);
        expectJacobianMatchesFiniteDifferences(follower, q);
    }
    // The dead load is conservative (symmetric Jacobian), the follower is not.
    const Eigen::Vector3d q(13.3, -39.3, -10.4);
    const Eigen::MatrixXd Jd = dead.forceJacobian(q), Jf = follower.forceJacobian(q);
    EXPECT_LT((Jd - Jd.transpose()).norm(), 1e-12 * Jd.norm());
    EXPECT_GT((Jf - Jf.transpose()).norm(), 1e-3 * Jf.norm());
}
