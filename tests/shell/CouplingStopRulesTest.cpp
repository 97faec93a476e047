// SPDX-License-Identifier: GPL-3.0-or-later
// How a coupled solve stops (apps/shellSimpleFoam): the divergence rule of
// ShellCouplingIteration (the velocity loop's fixed-point rule: residual
// above 1 and above 10 times the first, no snap since) on a "flow" that
// makes the coupled map expansive, and the scale-aware force settling
// (ForceSettling) against the per-force test it replaces for many
// coordinates, both computed here from their definitions.
#include "coupling/ForceSettling.hpp"
#include "coupling/ShellCouplingIteration.hpp"
#include "ExpectInputError.hpp"
#include "equilibria/Equilibria.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <iostream>
#include <vector>

using namespace snapfoam::shell;
using snapfoam::shell::testing::expectInputError;

namespace {

struct CouplingDivergenceTest : ::testing::Test {
    ShellEnergyModel model{ShellParameters::paper(), Kinematics::paperAnsatz()};
    Eigen::VectorXd scale = model.coordinateScale();

    Eigen::VectorXd stableUnloaded() const
    {
        for (const auto& e : EquilibriumFinder(model).solve(Eigen::VectorXd::Zero(model.size())).equilibria)
            if (e.stable) return e.q;
        ADD_FAILURE() << "no stable unloaded state";
        return Eigen::VectorXd::Zero(model.size());
    }
};

}  // namespace

// F(q) = grad E(q0) + d + gain (grad E(q) - grad E(q0)). Every state the
// iteration hands out is an exact equilibrium of the load L it carries
// (grad E(q) = L), so in the load the map is affine, F = g0 + d + gain
// (L - g0), whatever the shell's nonlinearity: a constant relaxation w
// multiplies the load error by 1 - w + w gain per update (3 for w = 0.5,
// gain 5; the residual, a state distance, grows by less where the shell
// stiffens). d pushes along the stiffest mode of the unloaded state. The
// rule must stop the iteration exactly when the residual is above 1 and 10
// times the first (and not before), with no move.
TEST_F(CouplingDivergenceTest, AnExpansiveCouplingEndsDivergedByTheFixedPointsRule)
{
    const Eigen::VectorXd q0 = stableUnloaded();
    const Eigen::VectorXd g0 = model.total().gradient(q0);
    const Eigen::MatrixXd Hs = scale.asDiagonal() * model.total().hessian(q0) * scale.asDiagonal();
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(Hs);
    const Eigen::Index top = Hs.rows() - 1;
    const Eigen::VectorXd d = (eig.eigenvalues()(top) * 0.1 * eig.eigenvectors().col(top)).cwiseQuotient(scale);
    const double gain = 5.0;
    const auto flow = [&](const Eigen::VectorXd& q) -> Eigen::VectorXd {
        return g0 + d + gain * (model.total().gradient(q) - g0);
    };
    CouplingOptions options;
    options.tolerance = 1e-3;
    ShellCouplingIteration it(model, makeAccelerator("constant"), q0, options);
    const int cap = 30;
    int k = 0;
    for (; k < cap; ++k) {
        const CouplingUpdate u = it.update(flow(it.state()));
        ASSERT_FALSE(u.snapped) << "update " << k << " snapped: the rule's premise (no snap) does not hold";
        ASSERT_FALSE(u.converged);
        const double first = it.history().front().residual;
        const bool rule = k >= 1 && u.residual > 1.0 && u.residual > 10.0 * first;
        EXPECT_EQ(u.diverged, rule) << "update " << k << ": residual " << u.residual << ", first " << first;
        if (u.diverged) {
            EXPECT_EQ(u.next, u.state) << "a diverged update proposed a move";
            EXPECT_EQ(it.state(), u.state);
            break;
        }
    }
    ASSERT_LT(k, cap) << "the expansive coupling never ended diverged";
    const auto& h = it.history();
    EXPECT_GE(h.size(), 3u);
    // It did grow: after the first (unrelaxed) step, every residual above the last one
    for (std::size_t j = 2; j < h.size(); ++j) EXPECT_GT(h[j].residual, h[j - 1].residual);
}

TEST_F(CouplingDivergenceTest, TheFactorIsCheckedNamingIt)
{
    CouplingOptions options;
    options.divergenceFactor = 1.0;
    expectInputError([&] { options.validate(); }, "divergenceFactor");
}

namespace {

// shellForces' per-force window: (max - min) / max(|mean_k|, 1e-3 max |mean|)
double perForceVariation(const std::vector<Eigen::VectorXd>& window)
{
    const Eigen::Index n = window.front().size();
    Eigen::VectorXd lo = window.front(), hi = window.front(), mean = Eigen::VectorXd::Zero(n);
    for (const auto& f : window) {
        lo = lo.cwiseMin(f);
        hi = hi.cwiseMax(f);
        mean += f / double(window.size());
    }
    const double largest = mean.cwiseAbs().maxCoeff();
    double v = 0;
    for (Eigen::Index k = 0; k < n; ++k)
        v = std::max(v, (hi[k] - lo[k]) / std::max(std::abs(mean[k]), 1e-3 * largest));
    return v;
}

}  // namespace

TEST(ForceSettling, OneCoordinateIsTheRelativeRangeOfItsForce)
{
    const std::vector<double> F{10.0, 10.01, 9.995, 10.004};
    ForceSettling s(Eigen::VectorXd::Constant(1, 0.3), 4, 2e-3);
    for (double f : F) {
        EXPECT_FALSE(s.full());
        s.add(5.0, Eigen::VectorXd::Constant(1, f));
    }
    const double mean = (10.0 + 10.01 + 9.995 + 10.004) / 4;
    EXPECT_NEAR(s.forceVariation(), 0.015 / mean, 1e-12);
    EXPECT_EQ(s.dragVariation(), 0.0);
    EXPECT_TRUE(s.settled());  // 1.5e-3 < 2e-3
    ForceSettling tighter(Eigen::VectorXd::Constant(1, 0.3), 4, 1e-3);
    for (double f : F) tighter.add(5.0, Eigen::VectorXd::Constant(1, f));
    EXPECT_FALSE(tighter.settled());
}

TEST(ForceSettling, ManySmallNoisyForcesDoNotHoldItWhereTheResidualCannotSeeThem)
{
    // One dominant force (steady to 1e-5) and 35 forces of 1/200 of its size
    // (in the scaled norm) that vary by 1% of themselves: shellForces'
    // per-force test says "not settled", the scaled vector test "settled";
    // with the dominant force varying 1% it says "not settled" too.
    const int n = 36, window = 10;
    Eigen::VectorXd scale = Eigen::VectorXd::LinSpaced(n, 0.5, 2.0);
    std::vector<Eigen::VectorXd> raw;
    for (int i = 0; i < window; ++i) {
        Eigen::VectorXd f(n);
        const double wobble = (i % 2 ? 1.0 : -1.0) * 0.005;
        f[0] = 20.0 * (1 + 1e-5 * wobble / 0.005) / scale[0];
        for (int k = 1; k < n; ++k) f[k] = 0.1 * (1 + (k % 2 ? wobble : -wobble)) / scale[k];
        raw.push_back(f);
    }
    ASSERT_GT(perForceVariation(raw), 2e-3) << "premise: the per-force test does not settle";
    ForceSettling s(scale, window, 2e-3);
    for (const auto& f : raw) s.add(3.0, f);
    // The scaled diameter is at most the norm of the scaled ranges
    double bound = 0, size = 0;
    for (int k = 0; k < n; ++k) {
        double lo = raw[0][k], hi = lo, mean = 0;
        for (const auto& f : raw) {
            lo = std::min(lo, f[k]);
            hi = std::max(hi, f[k]);
            mean += f[k] / window;
        }
        bound += std::pow((hi - lo) * scale[k], 2);
        size += std::pow(mean * scale[k], 2);
    }
    EXPECT_LE(s.forceVariation(), std::sqrt(bound / size) * (1 + 1e-12));
    EXPECT_LT(s.forceVariation(), 2e-3);
    EXPECT_TRUE(s.settled());

    // The dominant force varying by 1%: not settled
    ForceSettling t(scale, window, 2e-3);
    for (int i = 0; i < window; ++i) {
        Eigen::VectorXd f = raw[i];
        f[0] *= 1 + (i % 2 ? 0.005 : -0.005);
        t.add(3.0, f);
    }
    EXPECT_GT(t.forceVariation(), 2e-3);
    EXPECT_FALSE(t.settled());
    // A new shape: the window starts again
    t.restart();
    EXPECT_FALSE(t.full());
    EXPECT_EQ(t.forceVariation(), -1);
}

TEST(ForceSettling, TheDragMustSettleToo)
{
    ForceSettling s(Eigen::VectorXd::Ones(2), 3, 2e-3);
    s.add(1.0, Eigen::Vector2d(1, 1));
    s.add(1.01, Eigen::Vector2d(1, 1));
    s.add(1.0, Eigen::Vector2d(1, 1));
    EXPECT_EQ(s.forceVariation(), 0.0);
    EXPECT_NEAR(s.dragVariation(), 0.01 / (3.01 / 3), 1e-12);
    EXPECT_FALSE(s.settled());
}

// A mirrored case (shellForces with mirrorY) reports the forces of terms odd
// in y as exactly 0: in the vector they add nothing to the diameter or the
// mean, so the verdict is that of the other forces alone, whatever their
// scale (the per-force test needed a floor for them).
TEST(ForceSettling, ForcesZeroBySymmetryChangeNothing)
{
    const int window = 4;
    const std::vector<double> even{-2.0e-5, -2.002e-5, -1.999e-5, -2.001e-5};
    ForceSettling alone(Eigen::VectorXd::Constant(1, 10.0), window, 2e-3);
    ForceSettling mirrored(Eigen::Vector3d(10.0, 3e4, 1e-3), window, 2e-3);
    for (double f : even) {
        alone.add(0.012, Eigen::VectorXd::Constant(1, f));
        mirrored.add(0.012, Eigen::Vector3d(f, 0.0, 0.0));
    }
    EXPECT_GT(mirrored.forceVariation(), 0.0);
    EXPECT_NEAR(mirrored.forceVariation(), alone.forceVariation(), 1e-15);
    EXPECT_EQ(mirrored.settled(), alone.settled());
    EXPECT_NEAR(mirrored.forceVariation(), 3e-8 / 2.0005e-5, 1e-12);
    EXPECT_TRUE(mirrored.settled());  // 1.5e-3 < 2e-3
}

TEST(ForceSettling, BadSettingsAreNamed)
{
    expectInputError([] { ForceSettling(Eigen::VectorXd::Ones(2), 1, 2e-3); }, "window");
    expectInputError([] { ForceSettling(Eigen::VectorXd::Ones(2), 10, 0.0); }, "tolerance");
    expectInputError([] { ForceSettling(Eigen::Vector2d(1, 0), 10, 2e-3); }, "scale of coordinate 1");
}
