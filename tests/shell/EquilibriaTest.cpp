// SPDX-License-Identifier: GPL-3.0-or-later
// The exhaustive equilibrium search, the folds and the thresholds, checked
// against independent computations (multi-start Newton, counts across folds).
#include "equilibria/Equilibria.hpp"
#include "core/Error.hpp"
#include "equilibria/LoadSweep.hpp"
#include "numerics/UnivariatePolynomial.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

using namespace snapfoam::shell;

namespace {

struct PaperShell : ::testing::Test {
    ShellEnergyModel model{ShellParameters::paper(), Kinematics::paperAnsatz()};
    EquilibriumFinder finder{model};
    Eigen::VectorXd tip = shallowTipLoadDirection(model);
};

// Independent: damped Newton on grad E = Q from many random starts.
std::vector<Eigen::VectorXd> multiStartEquilibria(const ShellEnergyModel& model, const Eigen::VectorXd& Q,
                                                  int starts)
{
    std::mt19937 rng(42);
    std::uniform_real_distribution<double> U(-8.0, 8.0);
    const Eigen::VectorXd scale = model.coordinateScale();
    const EnergyPolynomial e = model.total().scaled(scale);
    const Eigen::VectorXd Qs = Q.cwiseProduct(scale);
    std::vector<Eigen::VectorXd> found;
    for (int k = 0; k < starts; ++k) {
        Eigen::VectorXd q(3);
        for (int i = 0; i < 3; ++i) q[i] = U(rng);
        bool ok = false;
        for (int it = 0; it < 200; ++it) {
            const Eigen::VectorXd r = e.gradient(q) - Qs;
            if (r.norm() < 1e-11) { ok = true; break; }
            Eigen::VectorXd step = e.hessian(q).fullPivLu().solve(r);
            if (step.norm() > 1.0) step *= 1.0 / step.norm();
            q -= step;
        }
        if (!ok) continue;
        bool known = false;
        for (const auto& f : found) known = known || (f - q).norm() < 1e-6;
        if (!known) found.push_back(q);
    }
    for (auto& f : found) f = f.cwiseProduct(scale);
    return found;
}

}  // namespace

TEST(RealRoots, FindsSimpleClusteredAndDoubleRoots)
{
    // (t - 1)(t - 1.001)(t + 2)(t - 3)^2 (t^2 + 1)
    UnivariatePolynomial p({1.0});
    for (double r : {1.0, 1.001, -2.0, 3.0, 3.0}) p = p * UnivariatePolynomial({-r, 1.0});
    p = p * UnivariatePolynomial({1.0, 0.0, 1.0});
    const std::vector<double> roots = realRoots(p);
    ASSERT_EQ(roots.size(), 4u);
    EXPECT_NEAR(roots[0], -2.0, 1e-12);
    EXPECT_NEAR(roots[1], 1.0, 1e-10);
    EXPECT_NEAR(roots[2], 1.001, 1e-10);
    EXPECT_NEAR(roots[3], 3.0, 1e-6);  // double root: sqrt(eps) accuracy
    EXPECT_TRUE(realRoots(UnivariatePolynomial({1.0, 0.0, 1.0})).empty());
}

TEST_F(PaperShell, EliminationUsesTheLastCoordinateAndGivesAnEleventhDegreePolynomial)
{
    EXPECT_EQ(finder.eliminatedCoordinate(), 2);  // q4
    EXPECT_EQ(finder.eliminationPolynomial(Eigen::VectorXd::Zero(3)).degree(), 11);
}

TEST_F(PaperShell, UnloadedClampedShellIsMonostableAndCurled)
{
    const EquilibriumSet set = finder.solve(Eigen::VectorXd::Zero(3));
    int stable = 0;
    for (const auto& e : set.equilibria) stable += e.stable;
    EXPECT_EQ(stable, 1);
    const Equilibrium& e = set.equilibria[0];
    EXPECT_TRUE(e.stable);
    // Curled: positive root curvature, tip rotation above 90 degrees.
    EXPECT_GT(e.q[0], 0.0);
    const double tipRotation = e.q[0] * 0.33 + e.q[1] * 0.33 * 0.33 / 2;
    EXPECT_GT(tipRotation, M_PI / 2);
    EXPECT_LT(model.total().gradient(e.q).cwiseProduct(model.coordinateScale()).norm(), 1e-10);
}

TEST_F(PaperShell, EverySolutionFoundByMultiStartNewtonIsFoundExhaustively)
{
    for (double F : {0.0, 20.0, 40.0}) {
        const EquilibriumSet set = finder.solve(F * tip);
        const auto brute = multiStartEquilibria(model, F * tip, 300);
        EXPECT_EQ(set.equilibria.size(), brute.size()) << "F = " << F;
        for (const auto& b : brute) {
            double best = 1e300;
            for (const auto& e : set.equilibria) best = std::min(best, (e.q - b).cwiseQuotient(model.coordinateScale()).norm());
            EXPECT_LT(best, 1e-6) << "F = " << F;
        }
    }
}

TEST_F(PaperShell, ThresholdsAreFoldsWithFOneBelowFTwo)
{
    const BistabilityThresholds t = findBistabilityThresholds(model, finder, tip, 60.0, 301);
    ASSERT_TRUE(t.snapThrough.has_value()) << t.note;
    ASSERT_TRUE(t.snapBack.has_value()) << t.note;
    const double F1 = t.snapBack->load, F2 = t.snapThrough->load;
    EXPECT_LT(F1, F2);
    EXPECT_GT(F1, 0.0);
    // At each fold the Hessian is singular ...
    for (const FoldPoint& f : {*t.snapThrough, *t.snapBack}) {
        const Eigen::MatrixXd H = model.total().scaled(model.coordinateScale()).hessian(f.q.cwiseQuotient(model.coordinateScale()));
        const Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(H).eigenvalues();
        EXPECT_LT(ev.cwiseAbs().minCoeff(), 1e-8 * ev.cwiseAbs().maxCoeff());
    }
    // ... and the number of equilibria changes across it, at 1e-6 N.
    auto count = [&](double F) { return finder.solve(F * tip).equilibria.size(); };
    EXPECT_EQ(count(F1 - 1e-6), 1u);
    EXPECT_EQ(count(F1 + 1e-6), 3u);
    EXPECT_EQ(count(F2 - 1e-6), 3u);
    EXPECT_EQ(count(F2 + 1e-6), 1u);
}

TEST_F(PaperShell, SweepTracksThreeBranchesAndLabelsStability)
{
    const LoadSweepResult sweep = sweepLoad(finder, tip, 0.0, 40.0, 201);
    EXPECT_EQ(sweep.branchCount, 3);
    EXPECT_EQ(sweep.rejectedRoots, 0);
    for (const auto& p : sweep.points)
        if (p.branch == 1) {
            EXPECT_FALSE(p.state.stable);  // the middle (saddle) branch
        }
}

TEST(EquilibriaHardCases, FlatPlateHasNoBistability)
{
    ShellParameters p = ShellParameters::paper();
    p.natural.h1 = 1e-6;  // h1 -> 0
    const ShellEnergyModel model(p, Kinematics::paperAnsatz());
    const EquilibriumFinder finder(model);
    const Eigen::VectorXd tip = shallowTipLoadDirection(model);
    for (double F : {0.0, 5.0, 20.0, 60.0}) {
        int stable = 0;
        for (const auto& e : finder.solve(F * tip).equilibria) stable += e.stable;
        EXPECT_EQ(stable, 1) << "F = " << F;
    }
    const BistabilityThresholds t = findBistabilityThresholds(model, finder, tip, 60.0, 121);
    EXPECT_FALSE(t.snapThrough.has_value());
    EXPECT_FALSE(t.note.empty());
}

TEST_F(PaperShell, VeryLargeAndNegativeLoadsGiveConvergedEquilibria)
{
    for (double F : {-200.0, -20.0, 1e3, 1e5}) {
        const EquilibriumSet set = finder.solve(F * tip);
        ASSERT_FALSE(set.equilibria.empty()) << "F = " << F;
        EXPECT_EQ(set.rejected, 0) << "F = " << F;
        for (const auto& e : set.equilibria) EXPECT_LT(e.residual, EquilibriumFinder::residualTolerance);
    }
}

TEST(EquilibriaHardCases, HighAiryOrderGivesTheSameThresholds)
{
    const ShellEnergyModel m8(ShellParameters::paper(), Kinematics::paperAnsatz(), 8);
    const ShellEnergyModel m20(ShellParameters::paper(), Kinematics::paperAnsatz(), 20);
    const auto t8 = findBistabilityThresholds(m8, EquilibriumFinder(m8), shallowTipLoadDirection(m8), 60, 201);
    const auto t20 = findBistabilityThresholds(m20, EquilibriumFinder(m20), shallowTipLoadDirection(m20), 60, 201);
    ASSERT_TRUE(t8.snapThrough && t20.snapThrough && t8.snapBack && t20.snapBack);
    EXPECT_NEAR(t8.snapThrough->load, t20.snapThrough->load, 1e-3 * t20.snapThrough->load);
    EXPECT_NEAR(t8.snapBack->load, t20.snapBack->load, 1e-3 * t20.snapBack->load);
}

TEST(EquilibriaHardCases, KinematicsWithoutTheEliminationStructureIsRejectedClearly)
{
    // Two y-dependent terms make the energy quartic in two coordinates.
    const Kinematics k({{"q1", 2, 0, 0.5}, {"q4", 2, 2, 0.5}, {"q6", 3, 2, 1.0 / 6}});
    const ShellEnergyModel model(ShellParameters::paper(), k);
    try {
        EquilibriumFinder f(model);
        FAIL() << "expected an InputError";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("not quadratic"), std::string::npos) << e.what();
    }
}
