// SPDX-License-Identifier: GPL-3.0-or-later
// One coupled update for both coupling schemes (issue 9): the velocity loop's
// fixed point keeps no C++ state between its flow solves and replays its
// passes through ShellCouplingIteration (replay(), apps/shellCouplingUpdate),
// while shellSimpleFoam calls update() live. Checked here: the replay of a
// recorded history hands out the same next loads and states as the live
// iteration that made it, bit for bit, for every accelerator and through
// fold approaches and a snap; a history that is not the iteration's is
// refused naming the pass; and Aitken's factor after a step shortened before
// a fold starts from the relaxation actually applied (Irons & Tuck's secant
// over the step taken), computed here by hand from the recorded residuals.
#include "coupling/FixedPointAccelerator.hpp"
#include "coupling/ShellCouplingIteration.hpp"
#include "ExpectInputError.hpp"
#include "core/Error.hpp"
#include "equilibria/LoadSweep.hpp"
#include "loads/LoadModel.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <functional>
#include <iostream>
#include <string>
#include <vector>

using namespace snapfoam::shell;
using snapfoam::shell::testing::expectInputError;

namespace {

using Flow = std::function<Eigen::VectorXd(const Eigen::VectorXd&)>;

struct CouplingReplayTest : ::testing::Test {
    // The paper's shell, as ShellCouplingIterationTest
    ShellEnergyModel model{ShellParameters::paper(), Kinematics::paperAnsatz()};
    EquilibriumFinder finder{model};
    Eigen::VectorXd scale = model.coordinateScale();
    LargeRotationFollowerTipLoad follower{model.kinematics(), model.parameters().planform};
    Eigen::VectorXd unloaded = stableUnloaded();

    Eigen::VectorXd stableUnloaded() const
    {
        for (const auto& e : finder.solve(Eigen::VectorXd::Zero(model.size())).equilibria)
            if (e.stable) return e.q;
        ADD_FAILURE() << "no stable unloaded state";
        return Eigen::VectorXd::Zero(model.size());
    }
    CouplingOptions tight() const
    {
        CouplingOptions o;
        o.tolerance = 1e-6;
        return o;
    }
    // The live iteration (shellSimpleFoam's way): update() with F = flow(state)
    // until converged or `cap` updates; the passes it was given.
    std::vector<CouplingPass> live(ShellCouplingIteration& it, const Flow& flow, int cap) const
    {
        std::vector<CouplingPass> passes;
        for (int k = 0; k < cap; ++k) {
            passes.push_back({it.state(), flow(it.state())});
            if (it.update(passes.back().forces).converged) break;
        }
        return passes;
    }
    // A dead load 5 % beyond the snap-through fold of the shallow tip load
    // (ShellCouplingIterationTest: constant relaxation approaches the fold
    // once, then snaps), and a follower tip load beyond its fold near 26 N.
    Flow deadBeyondFold() const
    {
        const Eigen::VectorXd g = shallowTipLoadDirection(model);
        const BistabilityThresholds folds = findBistabilityThresholds(model, finder, g, 60, 301);
        EXPECT_TRUE(folds.snapThrough.has_value());
        const Eigen::VectorXd F = 1.05 * (folds.snapThrough ? folds.snapThrough->load : 0.0) * g;
        return [F](const Eigen::VectorXd&) -> Eigen::VectorXd { return F; };
    }
    Flow followerBeyondFold() const
    {
        return [this](const Eigen::VectorXd& q) -> Eigen::VectorXd { return 30.0 * follower.forces(q); };
    }
};

void expectSameUpdate(const CouplingUpdate& a, const CouplingUpdate& b, const std::string& what)
{
    EXPECT_EQ(a.index, b.index) << what;
    EXPECT_EQ(a.state, b.state) << what;
    EXPECT_EQ(a.load, b.load) << what;
    EXPECT_EQ(a.nextLoad, b.nextLoad) << what;
    EXPECT_EQ(a.next, b.next) << what;
    EXPECT_EQ(a.fullStep, b.fullStep) << what;
    EXPECT_EQ(a.residual, b.residual) << what;
    EXPECT_EQ(a.relaxation, b.relaxation) << what;
    EXPECT_EQ(a.converged, b.converged) << what;
    EXPECT_EQ(a.diverged, b.diverged) << what;
    EXPECT_EQ(a.snapped, b.snapped) << what;
    EXPECT_EQ(a.approaches, b.approaches) << what;
    EXPECT_EQ(a.secantPairs, b.secantPairs) << what;
}

}  // namespace

TEST_F(CouplingReplayTest, ReplayHandsOutTheLiveIterationsNextLoadsThroughFoldApproaches)
{
    int approachesSeen = 0, snapsSeen = 0;
    for (const auto& [flowName, flow] : {std::pair<std::string, Flow>{"dead", deadBeyondFold()},
                                         std::pair<std::string, Flow>{"follower", followerBeyondFold()}}) {
        for (const std::string name : {"constant", "aitken", "IQN-ILS"}) {
            ShellCouplingIteration it(model, makeAccelerator(name), unloaded, tight());
            const std::vector<CouplingPass> passes = live(it, flow, 60);
            ASSERT_EQ(passes.size(), it.history().size());
            int approaches = 0;
            for (const auto& u : it.history()) {
                approaches += u.approaches;
                snapsSeen += u.snapped;
            }
            approachesSeen += approaches;
            // Every prefix of the history, replayed by a fresh iteration (one
            // call of the fixed point's tool per flow solve): its last update is
            // the live one
            for (std::size_t m = 1; m <= passes.size(); ++m) {
                ShellCouplingIteration fresh(model, makeAccelerator(name), unloaded, tight());
                const CouplingUpdate u = replay(fresh, {passes.begin(), passes.begin() + static_cast<long>(m)});
                expectSameUpdate(u, it.history()[m - 1], flowName + " " + name + " pass " + std::to_string(m - 1));
            }
            std::cout << "[ CouplingReplay ] " << flowName << " load, " << name << ": " << passes.size()
                      << " passes replayed, " << approaches << " fold approaches\n";
        }
    }
    // The histories must include what makes the update stateful
    EXPECT_GT(approachesSeen, 0) << "no fold approach in any history";
    EXPECT_GT(snapsSeen, 0) << "no snap in any history";
}

TEST_F(CouplingReplayTest, AitkenAfterAFoldApproachStartsFromTheRelaxationApplied)
{
    // Irons & Tuck over the step taken: w_k = -w_{k-1} r_{k-1}.(r_k - r_{k-1}) / |r_k - r_{k-1}|^2,
    // r_k = (F_k - L_k) o scale, w_{k-1} the relaxation the load was actually moved by
    // A follower load beyond the fold for the first two passes (the second,
    // Aitken's first secant step, meets the fold well inside itself and
    // stops short of it), then one below it (the flow's load falls, as when
    // it is solved around the deflected shape): the step after the approach
    // is a plain Aitken step
    ShellCouplingIteration it(model, makeAccelerator("aitken"), unloaded, tight());
    int calls = 0;
    live(it, [&](const Eigen::VectorXd& q) -> Eigen::VectorXd {
        return (calls++ < 2 ? 30.0 : 18.0) * follower.forces(q);
    }, 60);
    const auto& h = it.history();
    int checked = 0;
    for (std::size_t k = 0; k + 1 < h.size(); ++k) {
        const CouplingUpdate &a = h[k], &b = h[k + 1];
        if (a.snapped || a.converged || b.converged || b.approaches > 0 || b.snapped) continue;
        const Eigen::VectorXd ra = (a.forces - a.load).cwiseProduct(scale);
        const Eigen::VectorXd rb = (b.forces - b.load).cwiseProduct(scale);
        const Eigen::VectorXd dr = rb - ra;
        const double w = std::clamp(-a.relaxation * ra.dot(dr) / dr.squaredNorm(), 0.05, 1.0);
        EXPECT_NEAR(b.relaxation, w, 1e-7 * w) << "update " << b.index << (a.approaches ? " after a fold approach" : "");
        if (a.approaches > 0) {
            ++checked;
            std::cout << "[ CouplingReplay ] aitken after the fold approach of update " << a.index << ": factor " << w
                      << " from the relaxation " << a.relaxation << " applied\n";
        }
    }
    EXPECT_GT(checked, 0) << "no Aitken step after a fold approach in this history";
}

TEST(FixedPointAcceleratorShortening, AitkenUsesTheShortenedFactorIqnIlsIsUnaffected)
{
    // An affine map H(x) = A x + b, the first step proposed with w0 = 0.5 and
    // taken to 0.4 of itself (w = 0.2); the next factor by hand
    Eigen::Matrix2d A;
    A << 0.3, -0.8, 0.5, -1.7;
    const Eigen::Vector2d b(1.0, -2.0);
    const auto H = [&](const Eigen::VectorXd& x) -> Eigen::VectorXd { return A * x + b; };
    const Eigen::VectorXd x0 = Eigen::Vector2d(0.2, 0.1);
    const double s = 0.4;

    auto aitken = makeAccelerator("aitken");
    const Eigen::VectorXd proposed = aitken->next(x0, H(x0));
    const Eigen::VectorXd r0 = H(x0) - x0;
    EXPECT_LT((proposed - (x0 + 0.5 * r0)).norm(), 1e-15);
    const Eigen::VectorXd x1 = x0 + s * (proposed - x0);
    aitken->shortenLastStep(s);
    EXPECT_NEAR(aitken->lastRelaxation(), 0.5 * s, 1e-15);
    const Eigen::VectorXd r1 = H(x1) - x1;
    const Eigen::VectorXd dr = r1 - r0;
    const double w1 = -(0.5 * s) * r0.dot(dr) / dr.squaredNorm();
    const double unshortened = -0.5 * r0.dot(dr) / dr.squaredNorm();
    ASSERT_GT(w1, 0.05);
    ASSERT_LT(w1, 1.0);  // unclamped, so the test tells the two apart
    ASSERT_GT(std::abs(std::min(unshortened, 1.0) - w1), 0.05);
    const Eigen::VectorXd x2 = aitken->next(x1, H(x1));
    EXPECT_LT((x2 - (x1 + w1 * r1)).norm(), 1e-14) << "Aitken's factor " << (x2 - x1).norm() / r1.norm()
                                                     << ", expected " << w1;

    // IQN-ILS and constant relaxation: their steps depend on the loads given,
    // not on how the caller reached them
    for (const std::string name : {"IQN-ILS", "constant"}) {
        auto told = makeAccelerator(name), untold = makeAccelerator(name);
        const Eigen::VectorXd p = told->next(x0, H(x0));
        untold->next(x0, H(x0));
        const Eigen::VectorXd y1 = x0 + s * (p - x0);
        told->shortenLastStep(s);
        EXPECT_EQ(told->next(y1, H(y1)), untold->next(y1, H(y1))) << name;
    }

    // A factor outside (0, 1], or before any step, is a programmer error
    EXPECT_THROW(makeAccelerator("aitken")->shortenLastStep(0.5), std::logic_error);
    EXPECT_THROW(aitken->shortenLastStep(0.0), std::logic_error);
    EXPECT_THROW(aitken->shortenLastStep(1.5), std::logic_error);
}

TEST_F(CouplingReplayTest, RefusesAHistoryThatIsNotTheIterations)
{
    ShellCouplingIteration it(model, makeAccelerator("aitken"), unloaded, tight());
    std::vector<CouplingPass> passes = live(it, followerBeyondFold(), 5);
    ASSERT_EQ(passes.size(), 5u);
    const auto fresh = [&] { return ShellCouplingIteration(model, makeAccelerator("aitken"), unloaded, tight()); };
    {
        ShellCouplingIteration f = fresh();
        EXPECT_NO_THROW(replay(f, passes));
    }
    // A state that is not where the update before it left the shell
    std::vector<CouplingPass> moved = passes;
    moved[2].state[0] += 1e-6 * scale[0];
    expectInputError([&] { ShellCouplingIteration f = fresh(); replay(f, moved); }, "state of pass 2");
    // Another start
    moved = passes;
    moved[0].state[1] += 1e-3 * scale[1];
    expectInputError([&] { ShellCouplingIteration f = fresh(); replay(f, moved); }, "the start state");
    // Another setting (the first relaxation): the states no longer follow
    CouplingOptions loose = tight();
    AcceleratorOptions other;
    other.initialRelaxation = 0.6;
    expectInputError([&] {
        ShellCouplingIteration f(model, makeAccelerator("aitken", other), unloaded, loose);
        replay(f, passes);
    }, "state of pass 1");
    // Nothing to replay; an iteration that has moved already
    expectInputError([&] { ShellCouplingIteration f = fresh(); replay(f, {}); }, "no pass");
    expectInputError([&] { replay(it, passes); }, "already made 5 updates");
    // Wrong size, not finite
    moved = passes;
    moved[1].state = Eigen::VectorXd::Zero(2);
    expectInputError([&] { ShellCouplingIteration f = fresh(); replay(f, moved); }, "pass 1");
    moved = passes;
    moved[3].state[0] = std::nan("");
    expectInputError([&] { ShellCouplingIteration f = fresh(); replay(f, moved); }, "pass 3");
}
