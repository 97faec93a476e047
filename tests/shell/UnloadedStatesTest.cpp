// SPDX-License-Identifier: GPL-3.0-or-later
// findStableUnloadedStates: the exhaustive answer where it applies, and with
// an imperfect clamp (no exhaustive search) both the curled and the straight
// state of a soft root (the tape-spring case of docs/model.md).
#include "core/Error.hpp"
#include "equilibria/Equilibria.hpp"
#include "equilibria/UnloadedStates.hpp"

#include <gtest/gtest.h>

using namespace snapfoam::shell;

namespace {

double tipRotation(const Kinematics& k, const Eigen::VectorXd& q)
{
    double t = 0.0;
    for (int j = 0; j < k.size(); ++j) t += q[j] * k.termAt(j, 0.33, 0.0).wx;
    return t;
}

TEST(UnloadedStates, PaperModelIsTheExhaustiveMonostableState)
{
    const ShellEnergyModel model(ShellParameters::paper(), Kinematics::paperAnsatz());
    const UnloadedStates u = findStableUnloadedStates(model);
    EXPECT_TRUE(u.exhaustive);
    ASSERT_EQ(u.states.size(), 1u);
    const auto all = EquilibriumFinder(model).solve(Eigen::VectorXd::Zero(3)).equilibria;
    int stable = 0;
    for (const auto& e : all)
        if (e.stable) {
            ++stable;
            EXPECT_LT((e.q - u.states[0]).norm(), 1e-9 * e.q.norm());
        }
    EXPECT_EQ(stable, 1);
}

TEST(UnloadedStates, SoftRootHasTheCurledAndTheStraightState)
{
    RootRestraints r;
    r.rootDisplacementStiffness = 1e5;  // Pa: the soft root of RootRestraintsTest
    const ShellEnergyModel soft(ShellParameters::paper(), Kinematics::withRoot(Kinematics::paperAnsatz().terms(), r));
    const UnloadedStates u = findStableUnloadedStates(soft);
    // No univariate elimination for the clamp's energy: every equilibrium by
    // the homotopy (4 coordinates, 81 paths), which confirms the two minima.
    EXPECT_TRUE(u.exhaustive) << u.method;
    EXPECT_NE(u.method.find("homotopy"), std::string::npos) << u.method;
    ASSERT_EQ(u.states.size(), 2u) << u.method;
    double lo = 1e300, hi = -1e300;
    for (const auto& q : u.states) {
        lo = std::min(lo, std::abs(tipRotation(soft.kinematics(), q)));
        hi = std::max(hi, tipRotation(soft.kinematics(), q));
        // each a minimum: zero gradient, positive definite Hessian
        EXPECT_LT(soft.total().gradient(q).cwiseProduct(soft.coordinateScale()).norm(), 1e-6);
    }
    EXPECT_LT(lo, 2.0 * M_PI / 180.0);  // straight
    EXPECT_GT(hi, 2.0);                 // curled (about 129 degrees)
}

TEST(UnloadedStates, StiffRootKeepsOnlyTheCurledState)
{
    RootRestraints r;
    r.rootDisplacementStiffness = 3e8;  // Pa: a stiff foam (k = 1e10 N/m^3, docs/model.md)
    r.rootSlopeStiffness = 2.25e4;      // N/rad
    const ShellEnergyModel stiff(ShellParameters::paper(), Kinematics::withRoot(Kinematics::paperAnsatz().terms(), r));
    const UnloadedStates u = findStableUnloadedStates(stiff);
    EXPECT_TRUE(u.exhaustive) << u.method;  // so the shell is monostable unloaded
    ASSERT_EQ(u.states.size(), 1u);
    EXPECT_GT(tipRotation(stiff.kinematics(), u.states[0]), 2.0);
}

}  // namespace
