// SPDX-License-Identifier: GPL-3.0-or-later
// Folds under a dead load frozen in direction: for the tip load's direction
// they are F1 and F2, and scale inversely with the size of c.
#include "core/Error.hpp"
#include "equilibria/FrozenLoadStudy.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

using namespace snapfoam::shell;

namespace {

struct FrozenTipLoad : ::testing::Test {
    ShellEnergyModel model{ShellParameters::paper(), Kinematics::paperAnsatz()};
    Eigen::VectorXd tip = shallowTipLoadDirection(model);
    BistabilityThresholds t = findBistabilityThresholds(model, EquilibriumFinder(model), tip, 60, 301);
};

}  // namespace

TEST_F(FrozenTipLoad, FoldsAreTheTipLoadThresholdsInAscendingOrder)
{
    ASSERT_TRUE(t.snapThrough && t.snapBack);
    for (double size : {1.0, 2.5}) {
        FrozenLoadOptions o;
        o.lambdaMax = 40.0 / size;
        o.loadCount = 201;
        o.lambda = 20.0 / size;  // between F1 and F2: bistable
        const FrozenLoadResult r = runFrozenLoadStudy(model, size * tip, o);
        ASSERT_EQ(r.folds.size(), 2u) << summariseFrozenLoad(r);
        EXPECT_NEAR(r.folds[0].lambda * size, t.snapBack->load, 1e-9 * t.snapBack->load);
        EXPECT_NEAR(r.folds[1].lambda * size, t.snapThrough->load, 1e-9 * t.snapThrough->load);
        EXPECT_FALSE(r.folds[0].loadMaximum);
        EXPECT_TRUE(r.folds[1].loadMaximum);
        EXPECT_EQ(r.branches.size(), 3u);
        int stable = 0;
        for (const auto& e : r.atLambda) stable += e.stable;
        EXPECT_EQ(r.atLambda.size(), 3u);
        EXPECT_EQ(stable, 2);

        const std::string path = ::testing::TempDir() + "frozenLoadTest.json";
        writeFrozenLoadJson(path, model, o, r);
        std::ifstream is(path);
        const nlohmann::json j = nlohmann::json::parse(is);
        EXPECT_EQ(j["foldLoads"][0].get<double>(), r.folds[0].lambda);
        EXPECT_EQ(j["stableAtLambda"].size(), 2u);
        EXPECT_EQ(j["branches"].size(), 3u);
    }
}

TEST_F(FrozenTipLoad, NoFoldInASmallRangeAndBadInputIsNamed)
{
    FrozenLoadOptions o;
    o.lambdaMax = 5.0;
    const FrozenLoadResult r = runFrozenLoadStudy(model, tip, o);
    EXPECT_TRUE(r.folds.empty());
    EXPECT_EQ(r.branches.size(), 1u);
    EXPECT_TRUE(r.atLambda.empty());
    EXPECT_THROW(runFrozenLoadStudy(model, Eigen::VectorXd::Zero(3), o), InputError);
    EXPECT_THROW(runFrozenLoadStudy(model, Eigen::VectorXd::Ones(2), o), InputError);
    o.lambdaMax = 0.0;
    EXPECT_THROW(runFrozenLoadStudy(model, tip, o), InputError);
}
