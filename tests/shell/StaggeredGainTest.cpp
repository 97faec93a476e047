// SPDX-License-Identifier: GPL-3.0-or-later
// The staggered iteration's gain (aero/StaggeredGain.hpp): a hand example, and
// what the radius is for: the plain iteration H x_{k+1} = b + A x_k itself
// converges when it is below 1 and diverges (alternating when the dominant
// eigenvalue is negative) when it is above.
#include "aero/StaggeredGain.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cmath>

using namespace snapfoam::shell;

TEST(StaggeredGain, DiagonalHandExample)
{
    // G = diag(-3/2, 1/4): radius 1.5, dominant -1.5 (a flip)
    const StaggeredGain g = staggeredGain(Eigen::Vector2d(2, 4).asDiagonal().toDenseMatrix(),
                                          Eigen::Vector2d(-3, 1).asDiagonal().toDenseMatrix());
    EXPECT_NEAR(g.radius, 1.5, 1e-14);
    EXPECT_NEAR(g.dominant.real(), -1.5, 1e-14);
    EXPECT_NEAR(g.dominant.imag(), 0.0, 1e-14);
}

TEST(StaggeredGain, SingularHessianIsAPole)
{
    Eigen::Matrix2d H;
    H << 1, 2, 2, 4;  // rank 1: the frozen-load limit
    const StaggeredGain g = staggeredGain(H, Eigen::Matrix2d::Identity());
    EXPECT_TRUE(std::isinf(g.radius));
    EXPECT_TRUE(std::isnan(g.dominant.real()));
}

namespace {

// x_n - x* after n plain staggered iterations from x* + e0.
Eigen::Vector3d errorAfter(const Eigen::Matrix3d& H, const Eigen::Matrix3d& A, int n)
{
    const Eigen::Vector3d b(0.3, -1.0, 0.7);
    const Eigen::Vector3d xStar = (H - A).lu().solve(b);  // the coupled state
    Eigen::Vector3d x = xStar + Eigen::Vector3d(1e-3, -2e-3, 1.5e-3);
    for (int k = 0; k < n; ++k) x = H.lu().solve(b + A * x);
    return x - xStar;
}

}  // namespace

TEST(StaggeredGain, RadiusDecidesWhetherThePlainIterationConverges)
{
    // a symmetric positive definite Hess E and a non-symmetric load stiffness
    // that opposes the motion (the weakening load), scaled to either side of 1
    Eigen::Matrix3d H;
    H << 4, 1, 0, 1, 3, 0.5, 0, 0.5, 2;
    Eigen::Matrix3d J;
    J << -2, 0.4, 0.1, 0.3, -1, 0.2, -0.1, 0.2, -0.5;
    const StaggeredGain unit = staggeredGain(H, J);
    ASSERT_GT(unit.radius, 0);
    EXPECT_LT(unit.dominant.real(), 0) << "the weakening load should give a negative dominant eigenvalue";
    const double e0 = errorAfter(H, J, 0).norm();
    for (double target : {0.8, 0.95, 1.05, 1.3}) {
        const Eigen::Matrix3d A = (target / unit.radius) * J;
        const StaggeredGain g = staggeredGain(H, A);
        EXPECT_NEAR(g.radius, target, 1e-12);
        const Eigen::Vector3d e = errorAfter(H, A, 300);
        if (target < 1)
            EXPECT_LT(e.norm() / e0, 1e-4) << "radius " << target << ": the iteration should converge";
        else
            EXPECT_GT(e.norm() / e0, 1e4) << "radius " << target << ": the iteration should diverge";
        // a negative dominant eigenvalue: consecutive errors point opposite ways (the flip)
        const Eigen::Vector3d a = errorAfter(H, A, 20), b = errorAfter(H, A, 21);
        EXPECT_LT(a.dot(b), 0.0) << "radius " << target << ": the iterates should alternate";
    }
}
