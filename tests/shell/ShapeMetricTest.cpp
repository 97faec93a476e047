// SPDX-License-Identifier: GPL-3.0-or-later
// The distance between shell shapes the model of c(q) works in (aero/ShapeMetric.hpp):
// the surfaceSlope metric against an independent evaluation (a midpoint grid of
// central differences of Kinematics::w), a hand value, its independence of the
// basis the same surfaces are written in, and the aerodynamic model's Jacobian
// in it against finite differences.
#include "aero/AerodynamicModel.hpp"
#include "aero/ShapeMetric.hpp"
#include "core/Error.hpp"
#include "loads/LoadModel.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace snapfoam::shell;

namespace {

const Planform planform{};

// 3 / (Lx Ly) int int |grad dw|^2 + dw^2 / Lx^2, by the midpoint rule on a
// fine grid with central differences of w: nothing shared with the metric's
// Gauss rule and term derivatives.
double bruteForceDistance(const Kinematics& k, const Eigen::VectorXd& dq)
{
    const int nx = 300, ny = 150;
    const double hx = planform.Lx / nx, hy = planform.Ly / ny, e = 1e-6;
    double sum = 0;
    for (int i = 0; i < nx; ++i)
        for (int j = 0; j < ny; ++j) {
            const double x = (i + 0.5) * hx, y = -0.5 * planform.Ly + (j + 0.5) * hy;
            const double w = k.w(dq, x, y);
            const double wx = (k.w(dq, x + e, y) - k.w(dq, x - e, y)) / (2 * e);
            const double wy = (k.w(dq, x, y + e) - k.w(dq, x, y - e)) / (2 * e);
            sum += (wx * wx + wy * wy + w * w / (planform.Lx * planform.Lx)) * hx * hy;
        }
    return std::sqrt(3.0 * sum / (planform.Lx * planform.Ly));
}

// The complete degree-d Legendre family, even in y (docs/model.md 7.1).
std::vector<PolynomialTerm> legendreFamily(int d)
{
    std::vector<PolynomialTerm> t;
    for (int deg = 2; deg <= d; ++deg)
        for (int m = 0; m <= deg - 2; m += 2)
            t.push_back({"p" + std::to_string(deg - 2 - m) + "_" + std::to_string(m), 2, 0, 0.5, deg - 2 - m, m});
    return t;
}

Eigen::VectorXd randomVector(int n, unsigned seed, double size)
{
    std::mt19937 random(seed);
    std::normal_distribution<double> g(0.0, size);
    Eigen::VectorXd v(n);
    for (int j = 0; j < n; ++j) v[j] = g(random);
    return v;
}

}  // namespace

TEST(ShapeMetric, UniformCurvatureTurningTheTipByARadianIsAtDistanceOnePointZeroSeven)
{
    // w = q1 x^2 / 2 with q1 Lx = 1 rad: 3 (<w_x^2> + <w^2>/Lx^2) = 3 (1/3 + 1/20).
    const ShapeMetric m = ShapeMetric::surfaceSlope(Kinematics::paperAnsatz(), planform);
    const Eigen::Vector3d dq(1.0 / planform.Lx, 0, 0);
    EXPECT_NEAR(m.distance(dq, Eigen::Vector3d::Zero()), std::sqrt(1.15), 1e-12);
}

TEST(ShapeMetric, SurfaceSlopeMatchesAnIndependentQuadrature)
{
    const Kinematics paper = Kinematics::paperAnsatz();
    const ShapeMetric m = ShapeMetric::surfaceSlope(paper, planform);
    for (unsigned seed = 1; seed <= 3; ++seed) {
        const Eigen::VectorXd dq = randomVector(3, seed, 10.0);
        const double brute = bruteForceDistance(paper, dq);
        EXPECT_NEAR(m.distance(dq, Eigen::VectorXd::Zero(3)), brute, 1e-4 * brute) << "seed " << seed;
    }
    const Kinematics legendre(legendreFamily(6), {}, planform);
    const ShapeMetric ml = ShapeMetric::surfaceSlope(legendre, planform);
    const Eigen::VectorXd dq = randomVector(legendre.size(), 7, 3.0);
    const double brute = bruteForceDistance(legendre, dq);
    EXPECT_NEAR(ml.distance(dq, Eigen::VectorXd::Zero(legendre.size())), brute, 1e-4 * brute);
}

TEST(ShapeMetric, SurfaceSlopeDoesNotDependOnTheBasis)
{
    // The paper's x^2/2 term is the Legendre family's p0_0 (x^2/2 P_0 P_0): a
    // surface written in both bases has one distance; the diagonal
    // coordinateScale metric of 12 Legendre terms would count it differently.
    const Kinematics legendre(legendreFamily(5), {}, planform);
    const ShapeMetric ml = ShapeMetric::surfaceSlope(legendre, planform);
    const ShapeMetric mp = ShapeMetric::surfaceSlope(Kinematics::paperAnsatz(), planform);
    ASSERT_EQ(legendre.term(0).name, "p0_0");
    Eigen::VectorXd ql = Eigen::VectorXd::Zero(legendre.size());
    ql[0] = 2.5;
    const Eigen::Vector3d qp(2.5, 0, 0);
    EXPECT_NEAR(ml.distance(ql, 0 * ql), mp.distance(qp, 0 * qp), 1e-12);
    // A coordinate's coefficient is only its unit: doubling it halves q.
    std::vector<PolynomialTerm> doubled = Kinematics::paperAnsatz().terms();
    for (auto& t : doubled) t.coefficient *= 2;
    const ShapeMetric md = ShapeMetric::surfaceSlope(Kinematics(doubled), planform);
    const Eigen::Vector3d q(3.0, -7.0, 11.0);
    EXPECT_NEAR(md.distance(0.5 * q, Eigen::Vector3d::Zero()), mp.distance(q, Eigen::Vector3d::Zero()), 1e-12);
}

TEST(ShapeMetric, NamesAndBadInput)
{
    const Kinematics paper = Kinematics::paperAnsatz();
    const Eigen::Vector3d scale(1, 2, 4);
    EXPECT_EQ(ShapeMetric::named("surfaceSlope", paper, planform, scale).name(), "surfaceSlope");
    const ShapeMetric d = ShapeMetric::named("coordinateScale", paper, planform, scale);
    EXPECT_NEAR(d.distance(Eigen::Vector3d(1, 2, 4), Eigen::Vector3d::Zero()), std::sqrt(3.0), 1e-15);
    EXPECT_THROW(ShapeMetric::named("euclidean", paper, planform, scale), InputError);
    EXPECT_THROW(ShapeMetric::coordinateScale(Eigen::Vector3d(1, 0, 1)), InputError);
    EXPECT_THROW(ShapeMetric::surfaceSlope(paper, Planform{-0.33, 0.15}), InputError);
}

TEST(ShapeMetric, AerodynamicModelJacobianInTheSurfaceMetricMatchesFiniteDifferences)
{
    const Kinematics paper = Kinematics::paperAnsatz();
    const LargeRotationTipLoad truth(paper, planform);
    const Eigen::Vector3d scale(1.0 / planform.Lx, 2.0 / (planform.Lx * planform.Lx),
                                8.0 / (planform.Lx * planform.Ly * planform.Ly));
    std::vector<AerodynamicSample> samples;
    std::mt19937 random(11);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int i = 0; i < 15; ++i) {
        AerodynamicSample s;
        s.id = "s" + std::to_string(i);
        s.q = Eigen::Vector3d(13.3 + 5 * u(random), -39.3 + 20 * u(random), -10.4 + 30 * u(random));
        s.velocity = 20;
        s.lambda = 0.5 * 1.2 * 400;
        s.forces = s.lambda * truth.forces(s.q);
        s.drag = s.lambda * 0.01;
        s.lift = s.lambda * 0.02 * u(random);
        samples.push_back(s);
    }
    const AerodynamicModel model(samples, scale, ShapeMetric::surfaceSlope(paper, planform));
    EXPECT_EQ(model.metric().name(), "surfaceSlope");
    const Eigen::Vector3d q(12.0, -30.0, 5.0);
    const Eigen::MatrixXd J = model.forceJacobian(q);
    for (int k = 0; k < 3; ++k) {
        Eigen::Vector3d e = Eigen::Vector3d::Zero();
        e[k] = 1e-4 * scale[k];
        const Eigen::VectorXd d = (model.forces(q + e) - model.forces(q - e)) / (2 * e[k]);
        for (int j = 0; j < 3; ++j) EXPECT_NEAR(J(j, k), d[j], 1e-6 * J.cwiseAbs().maxCoeff()) << j << k;
    }
    // The model's trust distance is the metric's.
    double nearest = 1e300;
    for (const auto& s : samples) nearest = std::min(nearest, model.metric().distance(q, s.q));
    EXPECT_NEAR(model.distanceToNearestSample(q), nearest, 1e-12 * nearest);
}
