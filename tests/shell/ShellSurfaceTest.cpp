// SPDX-License-Identifier: GPL-3.0-or-later
// The mid-surface S(x, y; q): analytic tangents, normals and dS/dq against
// central finite differences, the centreline quadrature against closed forms
// and an independent Simpson rule, and the shallow limit of the
// large-rotation model.
#include "core/Error.hpp"
#include "surface/ShellSurface.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

using namespace snapfoam::shell;

namespace {

// Five terms that keep the paper's y-structure (powers 0 and 2 in y).
Kinematics richKinematics()
{
    return Kinematics({{"q1", 2, 0, 0.5},
                       {"q3", 3, 0, 1.0 / 6.0},
                       {"q4", 2, 2, 0.5},
                       {"q5", 4, 0, 1.0 / 24.0},
                       {"q6", 3, 2, 1.0 / 6.0}});
}

// Terms odd in y and of higher y-power, to exercise d w_yy/dy in g_y.
Kinematics oddKinematics()
{
    return Kinematics({{"q1", 2, 0, 0.5},
                       {"t", 2, 1, 0.5},
                       {"u", 2, 4, 1.0 / 24.0},
                       {"v", 3, 3, 1.0 / 36.0},
                       {"q3", 3, 0, 1.0 / 6.0}});
}

// Legendre factors in x and y (P_m(2y/Ly) is nonzero at y = 0, so the
// offset must subtract the term's centreline value), odd and even in y.
Kinematics legendreKinematics()
{
    return Kinematics({{"p0", 2, 0, 0.5, 0, 0},
                       {"p1", 2, 0, 0.5, 1, 0},
                       {"p2", 2, 0, 0.5, 0, 2},
                       {"p3", 2, 0, 0.5, 3, 1},
                       {"p4", 2, 1, 0.5, 2, 2},
                       {"p5", 3, 0, 0.5, 4, 4}},
                      {}, Planform{});
}

Eigen::VectorXd vec(std::vector<double> v) { return Eigen::Map<Eigen::VectorXd>(v.data(), v.size()); }

struct Case {
    std::string name;
    Kinematics kinematics;
    Eigen::VectorXd q;
};

std::vector<Case> cases()
{
    return {
        {"paper near flat", Kinematics::paperAnsatz(), vec({2.0, -3.0, 5.0})},
        {"paper natural", Kinematics::paperAnsatz(), vec({0.0, 0.0, 15.625})},
        {"paper curled", Kinematics::paperAnsatz(), vec({15.0, -20.0, 40.0})},
        {"rich curled", richKinematics(), vec({15.0, -20.0, 40.0, 300.0, -200.0})},
        {"odd terms", oddKinematics(), vec({12.0, 30.0, 4000.0, -900.0, -10.0})},
        // the last term's third derivative in x is large (P_4 of 2x/Lx - 1):
        // a small coefficient keeps the differences' truncation error small
        {"legendre", legendreKinematics(), vec({15.0, -6.0, 8.0, 3.0, 20.0, -0.5})},
    };
}

const std::vector<std::pair<double, double>> kPoints = {
    {0.05, 0.03}, {0.2, -0.06}, {0.33, 0.075}, {0.11, 0.0}, {0.2871, -0.075}};

const Planform kPlanform{};

double maxAbs(const Eigen::MatrixXd& m) { return m.cwiseAbs().maxCoeff(); }

}  // namespace

class SurfaceModels : public ::testing::TestWithParam<SurfaceModel> {};

TEST_P(SurfaceModels, TangentsMatchCentralDifferences)
{
    const double h = 1e-6;
    for (const auto& c : cases()) {
        const ShellSurface surface(c.kinematics, kPlanform, GetParam());
        const SurfaceState s = surface.state(c.q);
        for (auto [x, y] : kPoints) {
            const SurfaceFrame f = s.frame(x, y);
            const Eigen::Vector3d gx = (s.position(x + h, y) - s.position(x - h, y)) / (2 * h);
            const Eigen::Vector3d gy = (s.position(x, y + h) - s.position(x, y - h)) / (2 * h);
            EXPECT_LT(maxAbs(f.gx - gx), 1e-7) << c.name << " at " << x << ", " << y;
            EXPECT_LT(maxAbs(f.gy - gy), 1e-7) << c.name << " at " << x << ", " << y;
            EXPECT_LT(maxAbs(f.S - surface.position(c.q, x, y)), 1e-15) << c.name;
        }
    }
}

TEST_P(SurfaceModels, NormalIsUnitAndMatchesDifferencedTangents)
{
    const double h = 1e-6;
    for (const auto& c : cases()) {
        const SurfaceState s = ShellSurface(c.kinematics, kPlanform, GetParam()).state(c.q);
        for (auto [x, y] : kPoints) {
            const SurfaceFrame f = s.frame(x, y);
            const Eigen::Vector3d gx = (s.position(x + h, y) - s.position(x - h, y)) / (2 * h);
            const Eigen::Vector3d gy = (s.position(x, y + h) - s.position(x, y - h)) / (2 * h);
            const Eigen::Vector3d n = gx.cross(gy).normalized();
            EXPECT_LT(maxAbs(f.n - n), 1e-7) << c.name << " at " << x << ", " << y;
            EXPECT_NEAR(f.n.norm(), 1.0, 1e-14);
            EXPECT_NEAR(f.n.dot(gx), 0.0, 1e-7);
            EXPECT_NEAR(f.n.dot(gy), 0.0, 1e-7);
        }
    }
}

TEST_P(SurfaceModels, VirtualDisplacementsMatchCentralDifferences)
{
    for (const auto& c : cases()) {
        const ShellSurface surface(c.kinematics, kPlanform, GetParam());
        const SurfaceState s = surface.state(c.q);
        for (auto [x, y] : kPoints) {
            const Eigen::Matrix3Xd d = s.virtualDisplacements(x, y);
            ASSERT_EQ(d.cols(), c.kinematics.size());
            for (int j = 0; j < c.kinematics.size(); ++j) {
                const double h = 1e-5 * std::max(1.0, std::abs(c.q[j]));
                Eigen::VectorXd qp = c.q, qm = c.q;
                qp[j] += h;
                qm[j] -= h;
                const Eigen::Vector3d fd =
                    (surface.position(qp, x, y) - surface.position(qm, x, y)) / (2 * h);
                EXPECT_LT(maxAbs(d.col(j) - fd), 1e-8)
                    << c.name << " q_" << j << " at " << x << ", " << y << "\n"
                    << d.col(j).transpose() << "\n" << fd.transpose();
            }
        }
    }
}

INSTANTIATE_TEST_SUITE_P(ShellSurface, SurfaceModels,
                         ::testing::Values(SurfaceModel::Shallow, SurfaceModel::LargeRotation),
                         [](const auto& info) {
                             return info.param == SurfaceModel::Shallow ? "Shallow" : "LargeRotation";
                         });

TEST(ShellSurface, ShallowModelIsTheGraphOfW)
{
    const auto k = richKinematics();
    const Eigen::VectorXd q = vec({15.0, -20.0, 40.0, 300.0, -200.0});
    const ShellSurface surface(k, kPlanform, SurfaceModel::Shallow);
    for (auto [x, y] : kPoints) {
        const Eigen::Vector3d S = surface.position(q, x, y);
        EXPECT_DOUBLE_EQ(S[0], x);
        EXPECT_DOUBLE_EQ(S[1], y);
        EXPECT_NEAR(S[2], k.w(q, x, y), 1e-15);
        EXPECT_LT(maxAbs(surface.virtualDisplacements(q, x, y).row(2).transpose() - k.dwdq(x, y)),
                  1e-15);
    }
}

// theta = q1 x: p = (sin(q1 x)/q1, 0, (1 - cos(q1 x))/q1), and d p / d q1 by hand.
TEST(ShellSurface, CentrelineQuadratureMatchesCircularArc)
{
    const ShellSurface surface(Kinematics::paperAnsatz(), kPlanform, SurfaceModel::LargeRotation);
    for (double q1 : {0.3, 1.0, 15.0, 60.0}) {
        const SurfaceState s = surface.state(vec({q1, 0.0, 0.0}));
        for (double x : {0.001, 0.1, 0.2371, 0.33}) {
            const double a = q1 * x;
            const double oneMinusCos = 2 * std::sin(a / 2) * std::sin(a / 2);  // no cancellation
            const Eigen::Vector3d exact(std::sin(a) / q1, 0.0, oneMinusCos / q1);
            const Eigen::Vector3d dExact(x * std::cos(a) / q1 - std::sin(a) / (q1 * q1), 0.0,
                                         x * std::sin(a) / q1 - oneMinusCos / (q1 * q1));
            EXPECT_LT((s.position(x, 0.0) - exact).norm(), 1e-10 * exact.norm())
                << "q1 = " << q1 << ", x = " << x;
            EXPECT_LT((s.virtualDisplacements(x, 0.0).col(0) - dExact).norm(),
                      1e-10 * dExact.norm())
                << "q1 = " << q1 << ", x = " << x;
            EXPECT_NEAR(s.theta(x), a, 1e-14 * (1 + a));
        }
    }
}

// An independent rule (composite Simpson, 2e5 intervals) for a non-circular
// centreline, theta = q1 x + q3 x^2/2 + q5 x^3/6.
TEST(ShellSurface, CentrelineQuadratureMatchesSimpson)
{
    const Eigen::VectorXd q = vec({15.0, -20.0, 40.0, 300.0, -200.0});
    const SurfaceState s = ShellSurface(richKinematics(), kPlanform, SurfaceModel::LargeRotation).state(q);
    const double L = kPlanform.Lx;
    const int n = 200000;
    const auto theta = [&](double x) { return q[0] * x + q[1] * x * x / 2 + q[3] * x * x * x / 6; };
    double px = 0, pz = 0;
    for (int i = 0; i <= n; ++i) {
        const double x = L * i / n, wgt = (i == 0 || i == n) ? 1 : (i % 2 ? 4 : 2);
        px += wgt * std::cos(theta(x));
        pz += wgt * std::sin(theta(x));
    }
    px *= L / n / 3;
    pz *= L / n / 3;
    const Eigen::Vector3d p = s.centreline(L);
    EXPECT_NEAR(p[0], px, 1e-11);
    EXPECT_NEAR(p[1], 0.0, 0.0);
    EXPECT_NEAR(p[2], pz, 1e-11);
    EXPECT_NEAR(s.theta(L), theta(L), 1e-12);
}

// The centreline is inextensible and the lateral lift is along its normal:
// |g_x| = 1 on y = 0, and at y = 0 the normal is (-sin theta, 0, cos theta).
TEST(ShellSurface, LargeRotationCentrelineIsInextensible)
{
    const SurfaceState s = ShellSurface(Kinematics::paperAnsatz(), kPlanform,
                                        SurfaceModel::LargeRotation)
                               .state(vec({15.0, -20.0, 40.0}));
    for (double x : {0.0, 0.07, 0.19, 0.33}) {
        const SurfaceFrame f = s.frame(x, 0.0);
        EXPECT_NEAR(f.gx.norm(), 1.0, 1e-14);
        const double th = 15.0 * x - 10.0 * x * x;
        EXPECT_NEAR(f.n[0], -std::sin(th), 1e-14);
        EXPECT_NEAR(f.n[2], std::cos(th), 1e-14);
    }
    // Curled well past 90 degrees at the tip: the surface turns back.
    EXPECT_GT(s.theta(kPlanform.Lx), M_PI);
}

// For q = eps q0, the two models differ by O(eps^2) (x-components of the
// rotation), and dS/dq coincide at q = 0 (both are (0, 0, dw/dq_j)), for
// any kinematics: also terms odd in y and of y-power 4.
TEST(ShellSurface, LargeRotationTendsToShallowForSmallStates)
{
    for (const auto& [k, q0] : {std::pair{Kinematics::paperAnsatz(), vec({2.0, -3.0, 5.0})},
                                std::pair{richKinematics(), vec({2.0, -3.0, 5.0, 20.0, -8.0})},
                                // odd in y and y^4: first order only with the offset
                                // w - w(x, 0) (w_yy y^2/2 drops y^1, counts y^4 6 times)
                                std::pair{oddKinematics(), vec({2.0, 3.0, 400.0, -90.0, -1.0})},
                                // (its normal's gap is third order for larger states: small ones)
                                std::pair{legendreKinematics(), vec({0.2, -0.1, 0.15, 0.05, 0.4, -0.6})}}) {
        const ShellSurface shallow(k, kPlanform, SurfaceModel::Shallow);
        const ShellSurface large(k, kPlanform, SurfaceModel::LargeRotation);
        const auto gap = [&](double eps) {
            const Eigen::VectorXd q = eps * q0;
            double d = 0;
            for (auto [x, y] : kPoints) {
                d = std::max(d, (large.position(q, x, y) - shallow.position(q, x, y)).norm());
                d = std::max(d, (large.frame(q, x, y).n - shallow.frame(q, x, y).n).norm());
            }
            return d;
        };
        const double g1 = gap(1e-2), g2 = gap(5e-3), g3 = gap(2.5e-3);
        EXPECT_GT(g1, 0.0);
        EXPECT_NEAR(g1 / g2, 4.0, 0.2);  // second order
        EXPECT_NEAR(g2 / g3, 4.0, 0.1);
        const Eigen::VectorXd zero = Eigen::VectorXd::Zero(k.size());
        for (auto [x, y] : kPoints)
            EXPECT_LT(maxAbs(large.virtualDisplacements(zero, x, y)
                             - shallow.virtualDisplacements(zero, x, y)),
                      1e-15);
    }
}

TEST(ShellSurface, RejectsBadInput)
{
    const ShellSurface surface(Kinematics::paperAnsatz(), kPlanform, SurfaceModel::LargeRotation);
    EXPECT_THROW(surface.state(vec({1.0, 2.0})), InputError);
    EXPECT_THROW(surface.state(vec({1.0, 2.0, 3.0, 4.0})), InputError);
    EXPECT_THROW(surface.state(vec({1.0, std::numeric_limits<double>::quiet_NaN(), 3.0})), InputError);
    EXPECT_THROW(surface.state(vec({1.0, std::numeric_limits<double>::infinity(), 3.0})), InputError);
    EXPECT_THROW(surface.findSelfIntersection(vec({1.0, 2.0, 3.0}), 0, 10), InputError);
    EXPECT_THROW(surface.findSelfIntersection(vec({1.0, 2.0, 3.0}), 10, -1), InputError);
    EXPECT_THROW(ShellSurface(Kinematics::paperAnsatz(), Planform{0.0, 0.15}, SurfaceModel::Shallow),
                 InputError);
    EXPECT_THROW(ShellSurface(Kinematics::paperAnsatz(), Planform{0.33, -1.0}, SurfaceModel::Shallow),
                 InputError);
}

// The unloaded-like curled state is a valid surface; q1 = 60 1/m winds the
// centreline about 3 full turns onto itself, which must be detected.
TEST(ShellSurface, SelfIntersectionOnlyForAbsurdCurl)
{
    const ShellSurface paper(Kinematics::paperAnsatz(), kPlanform, SurfaceModel::LargeRotation);
    EXPECT_FALSE(paper.findSelfIntersection(vec({15.0, -20.0, 40.0}), 100, 40).has_value());
    // q1 = 17 turns by 321 degrees: nearly closed, still valid.
    EXPECT_FALSE(paper.findSelfIntersection(vec({17.0, 0.0, 40.0}), 60, 20).has_value());
    const auto hit = paper.findSelfIntersection(vec({60.0, 0.0, 40.0}), 100, 40);
    ASSERT_TRUE(hit.has_value());
    EXPECT_NE(hit->find("self-intersects"), std::string::npos) << *hit;

    const ShellSurface rich(richKinematics(), kPlanform, SurfaceModel::LargeRotation);
    EXPECT_FALSE(rich.findSelfIntersection(vec({15.0, -20.0, 40.0, 300.0, -200.0}), 80, 30)
                     .has_value());
}
