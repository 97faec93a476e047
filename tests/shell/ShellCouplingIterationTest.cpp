// SPDX-License-Identifier: GPL-3.0-or-later
// The shell side of the partitioned steady FSI iteration (ShellCouplingIteration)
// against an analytic "flow": the generalised forces F(q) = lambda c(q) of a
// follower tip force (it turns with the tip, so the load depends on the shape
// the way a drag pattern does, and is not conservative). The coupled fixed
// point q*, grad E(q*) = F(q*), is computed here independently: a load
// continuation in lambda with Newton on grad E(q) - lambda c(q) = 0 and a
// central-difference Jacobian of c. The snap check uses the paper's shallow
// dead tip load beyond its snap-through fold F2 (as QuasiStaticStepTest).
#include "coupling/ShellCouplingIteration.hpp"
#include "ExpectInputError.hpp"
#include "core/Error.hpp"
#include "equilibria/LoadSweep.hpp"
#include "equilibria/QuasiStaticStep.hpp"
#include "loads/LoadModel.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <functional>
#include <iostream>
#include <limits>
#include <map>
#include <string>

using namespace snapfoam::shell;

namespace {

struct ShellCouplingIterationTest : ::testing::Test {
    // The paper's shell (cases/aileron/constant/shellProperties defaults).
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
    double distance(const Eigen::VectorXd& a, const Eigen::VectorXd& b) const
    {
        return (a - b).cwiseQuotient(scale).norm();
    }
    double loadNorm(const Eigen::VectorXd& F) const { return F.cwiseProduct(scale).norm(); }
    double smallestEigenvalue(const Eigen::VectorXd& q) const
    {
        // Hessian of E in scaled coordinates, D H D.
        const Eigen::MatrixXd H = scale.asDiagonal() * model.total().hessian(q) * scale.asDiagonal();
        return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(H).eigenvalues()(0);
    }
    // Central-difference Jacobian of c (steps relative to each coordinate's scale).
    Eigen::MatrixXd fdJacobian(const Eigen::VectorXd& q) const
    {
        const Eigen::Index n = q.size();
        Eigen::MatrixXd J(n, n);
        for (Eigen::Index j = 0; j < n; ++j) {
            const double h = 1e-5 * scale[j];
            Eigen::VectorXd p = q, m = q;
            p[j] += h;
            m[j] -= h;
            J.col(j) = (follower.forces(p) - follower.forces(m)) / (2 * h);
        }
        return J;
    }
    // The coupled equilibrium grad E(q) = lambda c(q) on the branch of the
    // unloaded shell: continuation in lambda, Newton at every step.
    Eigen::VectorXd coupledFixedPoint(double lambda, int steps = 40) const
    {
        Eigen::VectorXd q = unloaded;
        for (int k = 1; k <= steps; ++k) {
            const double l = lambda * k / steps;
            bool done = false;
            for (int it = 0; it < 50 && !done; ++it) {
                const Eigen::VectorXd R = model.total().gradient(q) - l * follower.forces(q);
                const Eigen::MatrixXd J = model.total().hessian(q) - l * fdJacobian(q);
                const Eigen::VectorXd dq = J.partialPivLu().solve(-R);
                q += dq;
                done = dq.cwiseQuotient(scale).norm() < 1e-13;
            }
            EXPECT_TRUE(done) << "Newton did not converge at lambda = " << l;
        }
        EXPECT_LT(loadNorm(model.total().gradient(q) - lambda * follower.forces(q)),
                  1e-10 * loadNorm(lambda * follower.forces(q)));
        return q;
    }
    // |(I - dG/dq)^-1| in scaled coordinates at q*: G(q) the equilibrium of
    // F(q), dG/dq = H^-1 lambda dc/dq. The distance to q* of a state with
    // fixed-point residual r is about this times r.
    double errorAmplification(double lambda, const Eigen::VectorXd& q) const
    {
        const Eigen::MatrixXd J = model.total().hessian(q).partialPivLu().solve(lambda * fdJacobian(q));
        const Eigen::MatrixXd Js = scale.cwiseInverse().asDiagonal() * J * scale.asDiagonal();
        const Eigen::MatrixXd M = (Eigen::MatrixXd::Identity(q.size(), q.size()) - Js).inverse();
        return Eigen::JacobiSVD<Eigen::MatrixXd>(M).singularValues()(0);
    }

    CouplingOptions tight() const
    {
        CouplingOptions o;
        o.tolerance = 1e-6;
        return o;
    }

    // Runs updates with F = flow(state()) until converged or `cap` updates.
    int iterate(ShellCouplingIteration& it, const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& flow,
                int cap) const
    {
        for (int k = 0; k < cap; ++k)
            if (it.update(flow(it.state())).converged) return k + 1;
        return -1;
    }
};

}  // namespace

// The fold of the follower-load branch of the unloaded shell is near
// lambda = 26 N (the continuation above stops converging there); the coupled
// tests stay well below it, so no snap is involved.
constexpr double lambdaCoupled = 18.0;

TEST_F(ShellCouplingIterationTest, ConvergesToTheCoupledEquilibriumWithEveryAccelerator)
{
    const Eigen::VectorXd qStar = coupledFixedPoint(lambdaCoupled);
    ASSERT_GT(smallestEigenvalue(qStar), 0.0);
    ASSERT_GT(distance(qStar, unloaded), 1.0) << "the load must move the shell for this to mean anything";
    const double amplification = errorAmplification(lambdaCoupled, qStar);
    const auto flow = [&](const Eigen::VectorXd& q) -> Eigen::VectorXd { return lambdaCoupled * follower.forces(q); };
    const CouplingOptions options = tight();
    std::map<std::string, int> counts;
    for (const std::string name : {"constant", "aitken", "IQN-ILS"}) {
        ShellCouplingIteration it(model, makeAccelerator(name), unloaded, options);
        const int n = iterate(it, flow, 200);
        ASSERT_GT(n, 0) << name << " did not converge in 200 updates";
        counts[name] = n;
        const CouplingUpdate& last = it.history().back();
        EXPECT_TRUE(last.converged);
        EXPECT_LT(last.residual, options.tolerance);
        for (std::size_t k = 0; k + 1 < it.history().size(); ++k)
            EXPECT_FALSE(it.history()[k].converged) << name << ": iteration went on after convergence";
        for (const auto& u : it.history()) EXPECT_FALSE(u.snapped) << name << " update " << u.index;
        // |q - q*| <~ |(I - dG/dq)^-1| |G(q) - q|; a factor 2 for the linearisation.
        EXPECT_LT(distance(it.state(), qStar), 2 * amplification * options.tolerance + 1e-9)
            << name << " after " << n << " updates";
        // The load it carries is the flow's load at its shape, to the same order.
        EXPECT_LT(loadNorm(it.load() - flow(it.state())), 1e-5 * loadNorm(flow(it.state()))) << name;
        std::cout << "[ ShellCouplingIteration ] " << name << ": " << n << " updates\n";
    }
    // The quasi-Newton method needs fewer flow evaluations than a fixed 0.5 relaxation.
    EXPECT_LT(counts["IQN-ILS"], counts["constant"]);
}

TEST_F(ShellCouplingIterationTest, HandsOutExactStableEquilibriaOfTheRelaxedLoad)
{
    const auto flow = [&](const Eigen::VectorXd& q) -> Eigen::VectorXd { return lambdaCoupled * follower.forces(q); };
    for (const std::string name : {"constant", "aitken", "IQN-ILS"}) {
        ShellCouplingIteration it(model, makeAccelerator(name), unloaded, tight());
        ASSERT_GT(iterate(it, flow, 200), 0) << name;
        ASSERT_GE(it.history().size(), 3u) << name;
        Eigen::VectorXd previousNext = unloaded;
        for (const auto& u : it.history()) {
            // The chain: each update starts where the last one left the shell.
            EXPECT_LT(distance(u.state, previousNext), 1e-15) << name << " update " << u.index;
            previousNext = u.next;
            EXPECT_LT(loadNorm(u.forces - flow(u.state)), 1e-14 * loadNorm(u.forces));
            // An exact equilibrium of the relaxed load, and a stable one.
            EXPECT_LT(loadNorm(model.total().gradient(u.next) - u.nextLoad), 1e-8 * loadNorm(u.nextLoad))
                << name << " update " << u.index;
            EXPECT_GT(smallestEigenvalue(u.next), 0.0) << name << " update " << u.index;
            // The full step is the equilibrium of F(q_k) itself, and the residual its distance.
            EXPECT_LT(loadNorm(model.total().gradient(u.fullStep) - u.forces), 1e-8 * loadNorm(u.forces));
            EXPECT_NEAR(u.residual, distance(u.fullStep, u.state), 1e-12 * (1 + u.residual));
            EXPECT_NEAR(u.moveDistance, distance(u.next, u.state), 1e-12 * (1 + u.moveDistance));
            if (!u.converged) {
                EXPECT_GT(u.relaxation, 0.0);
                EXPECT_GT(distance(u.next, u.state), 0.0);
            }
        }
        // The first move of every method is the initial relaxation 0.5 of the load.
        const CouplingUpdate& first = it.history().front();
        EXPECT_NEAR(first.relaxation, 0.5, 1e-12) << name;
        const Eigen::VectorXd L0 = model.total().gradient(unloaded);
        EXPECT_LT(loadNorm(first.nextLoad - (L0 + 0.5 * (first.forces - L0))), 1e-12 * loadNorm(first.forces)) << name;
    }
}

TEST_F(ShellCouplingIterationTest, ConsistentForcesAreConvergedAndDoNotMove)
{
    // A loaded start: the curled-branch state under a follower load.
    const Eigen::VectorXd q0 = coupledFixedPoint(10.0, 20);
    const Eigen::VectorXd F0 = model.total().gradient(q0);
    for (const std::string name : {"constant", "aitken", "IQN-ILS"}) {
        ShellCouplingIteration it(model, makeAccelerator(name), q0, tight());
        EXPECT_EQ(it.state(), q0);
        EXPECT_LT(loadNorm(it.load() - F0), 1e-15 * loadNorm(F0));
        EXPECT_LT(it.residual(F0), 1e-10);
        for (int k = 0; k < 3; ++k) {
            const CouplingUpdate u = it.update(F0);
            EXPECT_TRUE(u.converged) << name;
            EXPECT_LT(u.residual, 1e-10) << name;
            EXPECT_EQ(u.next, q0) << name;
            EXPECT_EQ(u.nextLoad, it.load()) << name;
            EXPECT_FALSE(u.snapped);
            EXPECT_EQ(u.moveDistance, 0.0);
            EXPECT_EQ(it.state(), q0) << name;
        }
        EXPECT_EQ(it.history().size(), 3u);
    }
}

TEST_F(ShellCouplingIterationTest, SnapsOnlyWhenTheBranchCannotCarryTheLoad)
{
    const Eigen::VectorXd g = shallowTipLoadDirection(model);
    const BistabilityThresholds folds = findBistabilityThresholds(model, finder, g, 60, 301);
    ASSERT_TRUE(folds.snapThrough && folds.snapBack);
    const double F2 = folds.snapThrough->load;
    // A dead load 5 % beyond the snap-through fold, whatever the shape.
    const Eigen::VectorXd F = 1.05 * F2 * g;
    const double gg = g.squaredNorm();
    ASSERT_LT(distance(folds.unloaded.q, unloaded), 1e-8);

    // With the constant 0.5 relaxation the load approaches F geometrically
    // (0, 0.525, 0.79, 0.92, 0.98 F2, ...): the step that would reach 1.017 F2
    // meets the fold half way along, well inside the full step, so it is
    // shortened (an approach) before the fold is reached within foldAccept.
    ShellCouplingIteration it(model, makeAccelerator("constant"), unloaded, tight());
    const int n = iterate(it, [&](const Eigen::VectorXd&) -> Eigen::VectorXd { return F; }, 200);
    ASSERT_GT(n, 0) << "no convergence in 200 updates";
    int snaps = 0, approachesBeforeSnap = 0;
    for (const auto& u : it.history()) {
        EXPECT_LT(loadNorm(model.total().gradient(u.next) - u.nextLoad), 1e-8 * loadNorm(u.nextLoad));
        EXPECT_GT(smallestEigenvalue(u.next), 0.0) << "update " << u.index;
        // The loads stay on the line of g.
        const double x = u.nextLoad.dot(g) / gg;
        EXPECT_LT(loadNorm(u.nextLoad - x * g), 1e-10 * loadNorm(F));
        if (u.converged) continue;
        // Constant relaxation: the full step from the start of the iteration leaves the branch.
        if (snaps == 0) {
            EXPECT_TRUE(u.fullStepSnaps) << "update " << u.index;
            approachesBeforeSnap += u.approaches;
        }
        if (u.snapped) {
            ++snaps;
            // Crossed only within foldAccept of the full step (or with the approaches used up).
            const double reach = u.snapLoadFraction * u.relaxation;
            EXPECT_TRUE(reach <= it.options().foldAccept || u.approaches == it.options().maxApproach)
                << "update " << u.index << " crossed a fold at " << reach << " of the full step";
            // The load at the snap is F2.
            const double x0 = model.total().gradient(u.state).dot(g) / gg;
            EXPECT_NEAR(x0 + u.snapLoadFraction * (x - x0), F2, 1e-6 * F2);
            EXPECT_GT(u.moveDistance, 0.1) << "a snap lands on the other branch";
        } else if (snaps == 0) {
            // Before the snap every load the shell carries is below the fold.
            EXPECT_LT(x, F2) << "update " << u.index;
        }
    }
    EXPECT_EQ(snaps, 1);
    EXPECT_GT(approachesBeforeSnap, 0);

    // The same by hand, in units of F2 along g (a = 1.05 the target, the fold at 1):
    // x_{k+1} = x_k + (a - x_k) / 2 while that stays below the fold; the first
    // relaxed step past it meets it at fraction (1 - x_k) / ((a - x_k) / 2) of
    // itself, i.e. at (1 - x_k) / (a - x_k) of the full step: more than
    // foldAccept, so the load goes foldApproach of the way to the fold
    // instead; the next relaxed step meets the fold within foldAccept of the
    // full step and snaps.
    const double a = 1.05, accept = it.options().foldAccept, approach = it.options().foldApproach;
    double xk = 0;
    int k = 0;
    bool approached = false;
    for (; k < static_cast<int>(it.history().size()); ++k) {
        const CouplingUpdate& u = it.history()[static_cast<std::size_t>(k)];
        double expected = xk + 0.5 * (a - xk);
        bool snapHere = false;
        int approachesHere = 0;
        if (expected > 1) {
            if ((1 - xk) / (a - xk) > accept) {
                expected = xk + approach * (1 - xk);
                approachesHere = 1;
                approached = true;
            } else {
                snapHere = true;
            }
        }
        EXPECT_NEAR(u.nextLoad.dot(g) / gg / F2, expected, 1e-6) << "update " << k;
        EXPECT_EQ(u.approaches, approachesHere) << "update " << k;
        EXPECT_EQ(u.snapped, snapHere) << "update " << k;
        if (snapHere) {
            EXPECT_NEAR(u.snapLoadFraction, (1 - xk) / (expected - xk), 1e-5);
            break;
        }
        xk = expected;
    }
    EXPECT_TRUE(approached);
    EXPECT_EQ(k, 5) << "the hand sequence 0.525, 0.7875, 0.919, 0.984, 0.998 (approach), 1.024 (snap)";
    // It ends on the opened branch at F: the quasi-static step straight from
    // the start to F, and a stable equilibrium of F other than the curled one.
    const StepResult straight = quasiStaticStep(model, F, unloaded);
    ASSERT_TRUE(straight.snapped);
    // Both on the opened branch at F: their distance is the final residual.
    EXPECT_LT(distance(it.state(), straight.q), it.options().tolerance + 1e-9);
    int stable = 0;
    double nearest = 1e300;
    for (const auto& e : finder.solve(F).equilibria)
        if (e.stable) {
            ++stable;
            nearest = std::min(nearest, distance(e.q, it.state()));
        }
    EXPECT_EQ(stable, 1) << "beyond F2 the opened branch is the only stable one";
    EXPECT_LT(nearest, it.options().tolerance + 1e-9);
    std::cout << "[ ShellCouplingIteration ] snap (constant): " << n << " updates, " << approachesBeforeSnap
              << " approaches before the snap\n";

    // IQN-ILS on the same constant load: its secant history belongs to the
    // curled branch and is forgotten at the snap (the accelerator is restarted).
    ShellCouplingIteration qn(model, makeAccelerator("IQN-ILS"), unloaded, tight());
    int qnSnaps = 0, pairsBeforeSnap = 0, qnApproaches = 0, m = 0;
    for (; m < 200; ++m) {
        const CouplingUpdate u = qn.update(F);
        if (u.converged) break;
        if (qnSnaps == 0) {
            pairsBeforeSnap = std::max(pairsBeforeSnap, u.secantPairs);
            qnApproaches += u.approaches;
        }
        if (u.snapped) {
            ++qnSnaps;
            EXPECT_EQ(qn.accelerator().secantPairs(), 0) << "the secant history survived the snap";
            EXPECT_EQ(qn.accelerator().lastRelaxation(), 0.0) << "the accelerator was not restarted";
        }
    }
    ASSERT_LT(m, 200);
    EXPECT_EQ(qnSnaps, 1);
    EXPECT_GT(pairsBeforeSnap, 0);
    EXPECT_LT(distance(qn.state(), straight.q), qn.options().tolerance + 1e-9);
    EXPECT_GT(qnApproaches, 0);
    std::cout << "[ ShellCouplingIteration ] snap (IQN-ILS): " << m + 1 << " updates, " << qnApproaches
              << " approaches before the snap\n";
}

TEST_F(ShellCouplingIterationTest, RejectsBadInput)
{
    using snapfoam::shell::testing::expectInputError;
    const auto make = [&](const CouplingOptions& o) {
        ShellCouplingIteration(model, makeAccelerator("aitken"), unloaded, o);
    };
    for (double t : {0.0, -1e-3, std::nan("")}) {
        CouplingOptions o;
        o.tolerance = t;
        expectInputError([&] { make(o); }, "tolerance");
    }
    for (double a : {0.0, 1.0, -0.1, 1.5, std::nan("")}) {
        CouplingOptions o;
        o.foldAccept = a;
        expectInputError([&] { make(o); }, "foldAccept");
        CouplingOptions p;
        p.foldApproach = a;
        expectInputError([&] { make(p); }, "foldApproach");
    }
    {
        CouplingOptions o;
        o.maxApproach = 0;
        expectInputError([&] { make(o); }, "maxApproach");
    }
    {
        CouplingOptions o;
        o.step.loadIncrements = 0;
        expectInputError([&] { make(o); }, "loadIncrements");
    }
    EXPECT_NO_THROW(make(CouplingOptions{}));
    // States: wrong size, not finite.
    EXPECT_THROW(ShellCouplingIteration(model, makeAccelerator("constant"), Eigen::Vector2d::Zero()), InputError);
    EXPECT_THROW(ShellCouplingIteration(model, makeAccelerator("constant"), Eigen::VectorXd::Zero(4)), InputError);
    Eigen::VectorXd bad = unloaded;
    bad[1] = std::numeric_limits<double>::infinity();
    EXPECT_THROW(ShellCouplingIteration(model, makeAccelerator("constant"), bad), InputError);
    bad[1] = std::nan("");
    EXPECT_THROW(ShellCouplingIteration(model, makeAccelerator("constant"), bad), InputError);

    // Forces: wrong size, NaN; nothing recorded and nothing moved.
    ShellCouplingIteration it(model, makeAccelerator("IQN-ILS"), unloaded);
    const Eigen::VectorXd F = 10.0 * follower.forces(unloaded);
    EXPECT_THROW(it.update(Eigen::Vector2d(F[0], F[1])), InputError);
    EXPECT_THROW(it.update(Eigen::VectorXd::Zero(4)), InputError);
    EXPECT_THROW(it.residual(Eigen::Vector2d(F[0], F[1])), InputError);
    for (Eigen::Index j = 0; j < F.size(); ++j) {
        Eigen::VectorXd nan = F;
        nan[j] = std::nan("");
        EXPECT_THROW(it.update(nan), InputError) << "entry " << j;
        EXPECT_THROW(it.residual(nan), InputError) << "entry " << j;
    }
    EXPECT_TRUE(it.history().empty());
    EXPECT_EQ(it.state(), unloaded);
    // Still usable afterwards.
    EXPECT_FALSE(it.update(F).converged);
    EXPECT_EQ(it.history().size(), 1u);
}

TEST_F(ShellCouplingIterationTest, HistoryHasOneEntryPerUpdateInOrder)
{
    ShellCouplingIteration it(model, makeAccelerator("aitken"), unloaded, tight());
    const auto flow = [&](const Eigen::VectorXd& q) -> Eigen::VectorXd { return lambdaCoupled * follower.forces(q); };
    std::vector<CouplingUpdate> returned;
    for (int k = 0; k < 6; ++k) {
        const double r = it.residual(flow(it.state()));  // no move, no history
        EXPECT_EQ(it.history().size(), static_cast<std::size_t>(k));
        returned.push_back(it.update(flow(it.state())));
        EXPECT_DOUBLE_EQ(returned.back().residual, r);
        ASSERT_EQ(it.history().size(), static_cast<std::size_t>(k + 1));
    }
    it.update(model.total().gradient(it.state()));  // a converged update is recorded too
    ASSERT_EQ(it.history().size(), 7u);
    EXPECT_TRUE(it.history().back().converged);
    for (std::size_t k = 0; k < it.history().size(); ++k) {
        EXPECT_EQ(it.history()[k].index, static_cast<int>(k));
        if (k < returned.size()) {
            EXPECT_EQ(it.history()[k].next, returned[k].next);
            EXPECT_EQ(it.history()[k].residual, returned[k].residual);
        }
    }
    // restart() forgets the accelerator, not the history nor the state.
    const Eigen::VectorXd q = it.state();
    it.restart();
    EXPECT_EQ(it.history().size(), 7u);
    EXPECT_EQ(it.state(), q);
}
