// SPDX-License-Identifier: GPL-3.0-or-later
// The quasi-static step under the tip dead load reproduces the thresholds of
// the exhaustive fold computation, with either minimiser.
#include "core/Error.hpp"
#include "equilibria/LoadSweep.hpp"
#include "equilibria/QuasiStaticStep.hpp"

#include <gtest/gtest.h>

using namespace snapfoam::shell;

namespace {

struct Hysteresis {
    double snapUp = -1, snapDown = -1;
};

Hysteresis stepLoop(const ShellEnergyModel& model, Minimiser minimiser, double dF)
{
    StepOptions o;
    o.minimiser = minimiser;
    const Eigen::VectorXd g = shallowTipLoadDirection(model);
    Eigen::VectorXd q = EquilibriumFinder(model).solve(Eigen::VectorXd::Zero(3)).equilibria[0].q;
    Hysteresis h;
    const int n = static_cast<int>(std::round(40.0 / dF));
    for (int k = 1; k <= n; ++k) {
        const StepResult r = quasiStaticStep(model, k * dF * g, q, o);
        if (r.snapped && h.snapUp < 0) h.snapUp = k * dF;
        q = r.q;
    }
    for (int k = n - 1; k >= 0; --k) {
        const StepResult r = quasiStaticStep(model, k * dF * g, q, o);
        if (r.snapped && h.snapDown < 0) h.snapDown = k * dF;
        q = r.q;
    }
    return h;
}

}  // namespace

TEST(QuasiStaticStep, TipLoadLoopSnapsAtTheFolds)
{
    const ShellEnergyModel model(ShellParameters::paper(), Kinematics::paperAnsatz());
    const auto t = findBistabilityThresholds(model, EquilibriumFinder(model), shallowTipLoadDirection(model), 60, 301);
    ASSERT_TRUE(t.snapThrough && t.snapBack);
    const double dF = 0.1;
    for (Minimiser m : {Minimiser::Newton, Minimiser::NloptLbfgs}) {
        const Hysteresis h = stepLoop(model, m, dF);
        // The first step past a fold is the snap.
        EXPECT_GT(h.snapUp, t.snapThrough->load);
        EXPECT_LE(h.snapUp, t.snapThrough->load + dF + 1e-9);
        EXPECT_LT(h.snapDown, t.snapBack->load);
        EXPECT_GE(h.snapDown, t.snapBack->load - dF - 1e-9);
    }
}

TEST(QuasiStaticStep, SmallStepOnABranchIsNotASnap)
{
    const ShellEnergyModel model(ShellParameters::paper(), Kinematics::paperAnsatz());
    const Eigen::VectorXd g = shallowTipLoadDirection(model);
    const EquilibriumFinder finder(model);
    const Eigen::VectorXd q0 = finder.solve(5.0 * g).equilibria[0].q;
    const StepResult r = quasiStaticStep(model, 5.1 * g, q0);
    EXPECT_TRUE(r.converged);
    EXPECT_FALSE(r.snapped);
    const Eigen::VectorXd exact = finder.solve(5.1 * g).equilibria[0].q;
    EXPECT_LT((r.q - exact).cwiseQuotient(model.coordinateScale()).norm(), 1e-8);
}

TEST(QuasiStaticStep, StartFarFromAnyEquilibriumConverges)
{
    const ShellEnergyModel model(ShellParameters::paper(), Kinematics::paperAnsatz());
    const Eigen::Vector3d far(200.0, -500.0, 300.0);
    for (Minimiser m : {Minimiser::Newton, Minimiser::NloptLbfgs}) {
        StepOptions o;
        o.minimiser = m;
        const StepResult r = quasiStaticStep(model, Eigen::VectorXd::Zero(3), far, o);
        EXPECT_TRUE(r.converged) << r.message;
        const Eigen::VectorXd unloaded = EquilibriumFinder(model).solve(Eigen::VectorXd::Zero(3)).equilibria[0].q;
        EXPECT_LT((r.q - unloaded).cwiseQuotient(model.coordinateScale()).norm(), 1e-6);
    }
}

TEST(QuasiStaticStep, RejectsNonFiniteInput)
{
    const ShellEnergyModel model(ShellParameters::paper(), Kinematics::paperAnsatz());
    const Eigen::Vector3d nan(std::nan(""), 0, 0);
    EXPECT_THROW(quasiStaticStep(model, nan, Eigen::Vector3d::Zero()), InputError);
    EXPECT_THROW(quasiStaticStep(model, Eigen::Vector3d::Zero(), nan), InputError);
    EXPECT_THROW(quasiStaticStep(model, Eigen::Vector2d::Zero(), Eigen::Vector3d::Zero()), InputError);
}

TEST(QuasiStaticStep, LoadIncrementsFlagOnlyRealSnaps)
{
    // With the change of load applied in increments, a long step along one
    // branch is not a snap, while a step across a fold is, whatever its size.
    const ShellEnergyModel model(ShellParameters::paper(), Kinematics::paperAnsatz());
    const Eigen::VectorXd g = shallowTipLoadDirection(model);
    const EquilibriumFinder finder(model);
    const auto t = findBistabilityThresholds(model, finder, g, 60, 301);
    ASSERT_TRUE(t.snapThrough && t.snapBack);
    StepOptions o;
    o.loadIncrements = 20;
    const Eigen::VectorXd q0 = finder.solve(Eigen::VectorXd::Zero(3)).equilibria[0].q;
    const StepResult along = quasiStaticStep(model, 0.9 * t.snapThrough->load * g, q0, o);
    EXPECT_FALSE(along.snapped) << along.message;
    const StepResult across = quasiStaticStep(model, 1.02 * t.snapThrough->load * g, q0, o);
    EXPECT_TRUE(across.snapped) << across.message;
    // The increments end on the branch the exhaustive search gives.
    const auto set = finder.solve(0.9 * t.snapThrough->load * g);
    EXPECT_LT((along.q - set.equilibria[0].q).cwiseQuotient(model.coordinateScale()).norm(), 1e-8);
    o.loadIncrements = 0;
    EXPECT_THROW(quasiStaticStep(model, g, q0, o), InputError);
}
