// SPDX-License-Identifier: GPL-3.0-or-later
// The quasi-static step decides snaps from the equilibrium path: checked
// against the exhaustive equilibria (EquilibriumFinder) and the Moore-Spence
// folds (FoldLocator via findBistabilityThresholds) of the paper's shell
// under the shallow tip load, independently of the number of increments and
// of the landing minimiser.
#include "core/Error.hpp"
#include "equilibria/LoadPathFollower.hpp"
#include "equilibria/LoadSweep.hpp"
#include "equilibria/QuasiStaticStep.hpp"

#include <gtest/gtest.h>

using namespace snapfoam::shell;

namespace {

struct TipLoadedShell : ::testing::Test {
    // The values of cases/aileron/constant/shellProperties are the paper's defaults.
    ShellEnergyModel model{ShellParameters::paper(), Kinematics::paperAnsatz()};
    EquilibriumFinder finder{model};
    Eigen::VectorXd g = shallowTipLoadDirection(model);
    Eigen::VectorXd scale = model.coordinateScale();
    BistabilityThresholds folds = findBistabilityThresholds(model, finder, g, 60, 301);
    double F1 = folds.snapBack->load, F2 = folds.snapThrough->load;
    Eigen::VectorXd unloaded = folds.unloaded.q;

    double distance(const Eigen::VectorXd& a, const Eigen::VectorXd& b) const
    {
        return (a - b).cwiseQuotient(scale).norm();
    }
    // The equilibrium at F of the branch that starts from `from` at F0, by a
    // fine sweep of the exhaustive finder (branches joined by continuity).
    Eigen::VectorXd branchAt(double F0, const Eigen::VectorXd& from, double F) const
    {
        const LoadSweepResult s = sweepLoad(finder, g, std::min(F0, F), std::max(F0, F), 201);
        // The sweep's own end loads (its last one is computed, not exactly F).
        double lowest = 1e300, highest = -1e300;
        for (const auto& p : s.points) { lowest = std::min(lowest, p.load); highest = std::max(highest, p.load); }
        const double startLoad = F0 < F ? lowest : highest, endLoad = F0 < F ? highest : lowest;
        int branch = -1;
        double best = 1e300;
        for (const auto& p : s.points)
            if (p.load == startLoad && distance(p.state.q, from) < best) { best = distance(p.state.q, from); branch = p.branch; }
        EXPECT_LT(best, 1e-6) << "the start is not on a branch of the sweep";
        for (const auto& p : s.points)
            if (p.load == endLoad && p.branch == branch) return p.state.q;
        ADD_FAILURE() << "the branch does not reach F = " << F;
        return from;
    }
    // The stable equilibrium at load F away from `avoid` (the other branch).
    Eigen::VectorXd otherStable(double F, const Eigen::VectorXd& avoid) const
    {
        for (const auto& e : finder.solve(F * g).equilibria)
            if (e.stable && distance(e.q, avoid) > 0.1) return e.q;
        ADD_FAILURE() << "no other stable equilibrium at F = " << F;
        return avoid;
    }
};

}  // namespace

TEST_F(TipLoadedShell, ThresholdsExist)
{
    ASSERT_TRUE(folds.snapThrough && folds.snapBack);
    EXPECT_LT(F1, F2);
}

TEST_F(TipLoadedShell, LoadingBelowTheFoldIsNoSnapAndEndsOnTheCurledBranch)
{
    const double F = 0.95 * F2;
    for (int increments : {1, 5, 20}) {
        StepOptions o;
        o.loadIncrements = increments;
        const StepResult r = quasiStaticStep(model, F * g, unloaded, o);
        EXPECT_TRUE(r.converged);
        EXPECT_FALSE(r.snapped) << r.message;
        EXPECT_FALSE(r.snapLoadFraction());
        EXPECT_GT(r.smallestEigenvalueStart, 0.0);
        EXPECT_GT(r.smallestEigenvalueMin, 0.0);
        EXPECT_LE(r.smallestEigenvalueMin, std::min(r.smallestEigenvalueStart, r.smallestEigenvalueEnd));
        EXPECT_GE(r.continuationSteps, increments);  // the step in t is capped by 1 / increments
        // Exactly the equilibrium at F (Newton-corrected at t = 1).
        EXPECT_LT(distance(r.q, branchAt(0.0, unloaded, F)), 1e-9) << increments << " increments";
        EXPECT_LT((model.total().gradient(r.q) - F * g).cwiseProduct(scale).norm(), 1e-9);
    }
}

TEST_F(TipLoadedShell, LoadingJustPastTheFoldSnapsAtTheFoldWhateverTheIncrements)
{
    const double F = 1.01 * F2;
    const Eigen::VectorXd opened = otherStable(F2, folds.snapThrough->q);
    std::vector<StepResult> results;
    for (int increments : {1, 5, 20}) {
        StepOptions o;
        o.loadIncrements = increments;
        const StepResult r = quasiStaticStep(model, F * g, unloaded, o);
        ASSERT_TRUE(r.snapped) << r.message;
        ASSERT_EQ(r.snaps.size(), 1u);
        const SnapEvent& s = r.snaps[0];
        EXPECT_TRUE(s.fold);
        // F_start = grad E(unloaded) = 0, so the load at the snap is t_c F.
        EXPECT_NEAR(*r.snapLoadFraction() * F, F2, 1e-6 * F2) << increments << " increments";
        EXPECT_LT(distance(s.foldState, folds.snapThrough->q), 1e-5);
        // It lands on the opened branch of the exhaustive search at F2 ...
        EXPECT_LT(distance(s.landing, opened), 1e-7);
        EXPECT_GT(s.landingEigenvalue, 0.0);
        // ... and follows it to F.
        EXPECT_LT(distance(r.q, branchAt(F2, opened, F)), 1e-8);
        EXPECT_LE(r.smallestEigenvalueMin, 1e-9);  // the fold is on the path
        results.push_back(r);
    }
    for (const auto& r : results) {
        EXPECT_NEAR(*r.snapLoadFraction(), *results[0].snapLoadFraction(), 1e-10);
        EXPECT_LT(distance(r.snaps[0].foldState, results[0].snaps[0].foldState), 1e-6);
        EXPECT_LT(distance(r.snaps[0].landing, results[0].snaps[0].landing), 1e-9);
        EXPECT_LT(distance(r.q, results[0].q), 1e-9);
    }
}

TEST_F(TipLoadedShell, BothLandingMinimisersGiveTheSameAnswer)
{
    StepOptions newton, lbfgs;
    lbfgs.minimiser = Minimiser::NloptLbfgs;
    const StepResult a = quasiStaticStep(model, 1.05 * F2 * g, unloaded, newton);
    const StepResult b = quasiStaticStep(model, 1.05 * F2 * g, unloaded, lbfgs);
    ASSERT_TRUE(a.snapped && b.snapped);
    EXPECT_EQ(*a.snapLoadFraction(), *b.snapLoadFraction());  // the path does not depend on the minimiser
    EXPECT_LT(distance(a.snaps[0].landing, b.snaps[0].landing), 1e-9);
    EXPECT_LT(distance(a.q, b.q), 1e-9);
}

TEST_F(TipLoadedShell, UnloadingTheOpenedBranchBelowTheOtherFoldSnapsBack)
{
    const double Fopen = 0.5 * (F1 + F2);
    const Eigen::VectorXd opened = branchAt(F2, otherStable(F2, folds.snapThrough->q), Fopen);
    const Eigen::VectorXd curledAtF1 = otherStable(F1, folds.snapBack->q);
    const double F = 0.98 * F1;
    for (Minimiser m : {Minimiser::Newton, Minimiser::NloptLbfgs}) {
        StepOptions o;
        o.minimiser = m;
        const StepResult r = quasiStaticStep(model, F * g, opened, o);
        ASSERT_TRUE(r.snapped) << r.message;
        ASSERT_EQ(r.snaps.size(), 1u);
        const double t = *r.snapLoadFraction();
        const Eigen::VectorXd loadAtSnap = r.startForces + t * (F * g - r.startForces);
        EXPECT_LT((loadAtSnap - F1 * g).norm(), 1e-6 * F1 * g.norm());
        EXPECT_LT(distance(r.snaps[0].foldState, folds.snapBack->q), 1e-5);
        EXPECT_LT(distance(r.snaps[0].landing, curledAtF1), 1e-7);
        EXPECT_LT(distance(r.q, branchAt(0.0, unloaded, F)), 1e-8);
    }
}

TEST_F(TipLoadedShell, SmallStepOnABranchIsNotASnap)
{
    const Eigen::VectorXd q0 = branchAt(0.0, unloaded, 5.0);
    const StepResult r = quasiStaticStep(model, 5.1 * g, q0);
    EXPECT_FALSE(r.snapped);
    EXPECT_LT(distance(r.q, branchAt(0.0, unloaded, 5.1)), 1e-9);
    // No change of load: no step at all.
    const StepResult same = quasiStaticStep(model, model.total().gradient(q0), q0);
    EXPECT_FALSE(same.snapped);
    EXPECT_LT(distance(same.q, q0), 1e-12);
}

TEST_F(TipLoadedShell, UnstableStartIsASnapAtTheStart)
{
    // The documented behaviour: a start on an unstable branch (here the
    // saddle between the two stable states at F) snaps at t = 0.
    const double F = 0.5 * (F1 + F2);
    const Eigen::VectorXd* saddle = nullptr;
    const EquilibriumSet set = finder.solve(F * g);
    for (const auto& e : set.equilibria)
        if (!e.stable) saddle = &e.q;
    ASSERT_NE(saddle, nullptr);
    const StepResult r = quasiStaticStep(model, F * g, *saddle);
    ASSERT_TRUE(r.snapped);
    EXPECT_EQ(*r.snapLoadFraction(), 0.0);
    EXPECT_LT(r.smallestEigenvalueStart, 0.0);
    EXPECT_GT(r.smallestEigenvalueEnd, 0.0);
    bool onAStableEquilibrium = false;
    for (const auto& e : set.equilibria) onAStableEquilibrium |= e.stable && distance(r.q, e.q) < 1e-8;
    EXPECT_TRUE(onAStableEquilibrium);
}

TEST_F(TipLoadedShell, HysteresisLoopSnapsInTheStepsThatContainTheFolds)
{
    const double dF = 0.5;
    Eigen::VectorXd q = unloaded;
    double up = -1, down = -1;
    const int n = 80;
    for (int k = 1; k <= n; ++k) {
        const StepResult r = quasiStaticStep(model, k * dF * g, q);
        if (r.snapped && up < 0) up = (k - 1) * dF + *r.snapLoadFraction() * dF;
        q = r.q;
    }
    for (int k = n - 1; k >= 0; --k) {
        const StepResult r = quasiStaticStep(model, k * dF * g, q);
        if (r.snapped && down < 0) down = (k + 1) * dF - *r.snapLoadFraction() * dF;
        q = r.q;
    }
    EXPECT_NEAR(up, F2, 1e-6 * F2);
    EXPECT_NEAR(down, F1, 1e-6 * F1);
    EXPECT_LT(distance(q, unloaded), 1e-8);
}

TEST_F(TipLoadedShell, RejectsBadInput)
{
    const Eigen::Vector3d nan(std::nan(""), 0, 0);
    EXPECT_THROW(quasiStaticStep(model, nan, unloaded), InputError);
    EXPECT_THROW(quasiStaticStep(model, Eigen::Vector3d::Zero(), nan), InputError);
    EXPECT_THROW(quasiStaticStep(model, Eigen::Vector2d::Zero(), unloaded), InputError);
    StepOptions o;
    o.loadIncrements = 0;
    EXPECT_THROW(quasiStaticStep(model, g, unloaded, o), InputError);
}

TEST_F(TipLoadedShell, RepeatedSnapsAreFollowedAndCapped)
{
    // From the saddle between the two stable states at F, the shell falls
    // onto one of them at t = 0 (unstable start); loading past F2 and
    // unloading below F1 make one of the two then snap again at a fold.
    const double F = 0.5 * (F1 + F2);
    Eigen::VectorXd saddle;
    for (const auto& e : finder.solve(F * g).equilibria)
        if (!e.stable) saddle = e.q;
    ASSERT_EQ(saddle.size(), 3);
    int twice = 0;
    for (double target : {1.02 * F2, 0.98 * F1}) {
        const StepResult r = quasiStaticStep(model, target * g, saddle);
        ASSERT_GE(r.snaps.size(), 1u);
        EXPECT_EQ(r.snaps[0].loadFraction, 0.0);
        if (r.snaps.size() == 2) {
            ++twice;
            EXPECT_TRUE(r.snaps[1].fold);
            const double foldLoad = F + r.snaps[1].loadFraction * (target - F);
            EXPECT_NEAR(foldLoad, target > F ? F2 : F1, 1e-6 * F2);
            StepOptions once;
            once.maxSnaps = 1;
            EXPECT_THROW(quasiStaticStep(model, target * g, saddle, once), ConvergenceError);
        }
    }
    EXPECT_EQ(twice, 1);
}

TEST_F(TipLoadedShell, PathFollowerStartedAtTheEndReturnsTheEquilibriumThere)
{
    const Eigen::VectorXd q = branchAt(0.0, unloaded, 10.0);
    const LoadPathFollower follower(model, 5.0 * g, 10.0 * g);
    const PathSegment s = follower.follow(q, 1.0);
    EXPECT_TRUE(s.reachedEnd);
    EXPECT_EQ(s.steps, 0);
    EXPECT_LT(distance(s.q, q), 1e-12);
    EXPECT_THROW(follower.follow(q + Eigen::Vector3d(1.0, 0, 0), 0.0), InputError);  // not an equilibrium at t = 0
}
