// SPDX-License-Identifier: GPL-3.0-or-later
// JSON written through nlohmann::json: valid, numbers round-trip, strings
// escaped, non-finite numbers null.
#include "core/Json.hpp"
#include "equilibria/EquilibriumStudy.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <limits>

using namespace snapfoam::shell;

namespace {

nlohmann::json readBack(const std::string& path)
{
    std::ifstream is(path);
    return nlohmann::json::parse(is);  // throws on invalid JSON
}

}  // namespace

TEST(JsonOutput, NonFiniteNumbersAreNullAndStringsAreEscaped)
{
    json::Json j;
    j["nan"] = json::number(std::numeric_limits<double>::quiet_NaN());
    j["inf"] = json::number(std::numeric_limits<double>::infinity());
    j["third"] = json::number(1.0 / 3.0);
    j["v"] = json::array(Eigen::Vector2d(0.1, -std::numeric_limits<double>::infinity()));
    j["message"] = "a \"quoted\" word\nand a new line";
    const std::string path = ::testing::TempDir() + "jsonOutputTest.json";
    json::writeFile(path, j);
    const nlohmann::json r = readBack(path);
    EXPECT_TRUE(r["nan"].is_null());
    EXPECT_TRUE(r["inf"].is_null());
    EXPECT_EQ(r["third"].get<double>(), 1.0 / 3.0);  // round-trip, bit for bit
    EXPECT_EQ(r["v"][0].get<double>(), 0.1);
    EXPECT_TRUE(r["v"][1].is_null());
    EXPECT_EQ(r["message"].get<std::string>(), "a \"quoted\" word\nand a new line");
    std::remove(path.c_str());
    EXPECT_THROW(json::writeFile("/nonexistent-directory/x.json", j), InputError);
}

TEST(JsonOutput, ThresholdsFileHasTheKeysAndExactFolds)
{
    const ShellEnergyModel model(ShellParameters::paper(), Kinematics::paperAnsatz());
    EquilibriumStudyOptions o;
    o.loadCount = 21;
    o.thresholdSweepCount = 201;
    o.largeRotationMaxLoad = 40;
    const EquilibriumStudyResult r = runEquilibriumStudy(model, o);
    const std::string path = ::testing::TempDir() + "thresholdsTest.json";
    writeThresholdsJson(path, model, r);
    const nlohmann::json t = readBack(path);
    std::remove(path.c_str());
    ASSERT_TRUE(r.shallow.snapThrough && r.shallow.snapBack);
    EXPECT_EQ(t["F2"].get<double>(), r.shallow.snapThrough->load);
    EXPECT_EQ(t["F1"].get<double>(), r.shallow.snapBack->load);
    EXPECT_EQ(t["unloaded"]["q4"].get<double>(), r.shallow.unloaded.q[2]);
    EXPECT_TRUE(t["monostableUnloaded"].get<bool>());
    for (const char* key : {"description", "unloadedStableEquilibria", "shallowDeadLoad", "largeRotationDeadLoad",
                            "largeRotationFollowerLoad", "model", "timing_s"})
        EXPECT_TRUE(t.contains(key)) << key;
    EXPECT_EQ(t["shallowDeadLoad"]["snapThroughFold"]["load"].get<double>(), r.shallow.snapThrough->load);
    // The dead load on the large-rotation surface has no fold: null thresholds.
    EXPECT_TRUE(t["largeRotationDeadLoad"]["F2"].is_null());
    EXPECT_TRUE(t["largeRotationDeadLoad"]["folds"].empty());
    EXPECT_FALSE(t["largeRotationFollowerLoad"]["F2"].is_null());
}
