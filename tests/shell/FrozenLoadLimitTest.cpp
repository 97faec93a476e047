// SPDX-License-Identifier: GPL-3.0-or-later
// The frozen-load limit of a fold (aero/FrozenLoadLimit.hpp) on stretches
// whose answer is known by construction: the smallest eigenvalue of Hess E
// is a given function of the velocity, so the limit is where it crosses zero.
#include "aero/FrozenLoadLimit.hpp"
#include "core/Error.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace snapfoam::shell;

namespace {

constexpr double rho = 1.225;
double lambdaOf(double U) { return 0.5 * rho * U * U; }
double velocityOf(double lambda) { return std::sqrt(2 * lambda / rho); }

// Branch points at the given velocities (the fold's last), each with the
// eigenvalue eig(U) and a made-up shape that moves with U.
std::vector<FrozenLoadState> stretch(const std::vector<double>& velocities, const std::function<double(double)>& eig)
{
    std::vector<FrozenLoadState> out;
    for (double U : velocities) out.push_back({Eigen::Vector2d(U, -U), lambdaOf(U), U, eig(U)});
    return out;
}

// The probe of an exact branch: the state at lambda and eig at its velocity.
FrozenLoadProbe exactProbe(const std::function<double(double)>& eig)
{
    return [eig](double lambda, const Eigen::VectorXd&) -> std::optional<std::pair<Eigen::VectorXd, double>> {
        const double U = velocityOf(lambda);
        return std::make_pair(Eigen::VectorXd(Eigen::Vector2d(U, -U)), eig(U));
    };
}

}  // namespace

// A snap-through stretch 2.0 -> 2.96 m/s whose states are frozen-load saddles
// from 2.7 m/s on (eig = 2.7 - U, not linear in lambda): bisection on the
// branch finds 2.7 to 1e-4 m/s between branch points 0.1 m/s apart, and the
// gap is the fold minus it.
TEST(FrozenLoadLimit, BisectionFindsTheCrossingBeforeASnapThrough)
{
    const auto eig = [](double U) { return 2.7 - U; };
    const auto s = stretch({2.0, 2.1, 2.2, 2.3, 2.4, 2.5, 2.6, 2.65, 2.75, 2.85, 2.96}, eig);
    const FrozenLoadLimit l = frozenLoadLimitAlong(s, exactProbe(eig), velocityOf);
    EXPECT_EQ(l.status, "limitBeforeFold");
    EXPECT_EQ(l.method, "bisection on the branch");
    ASSERT_TRUE(l.velocity && l.gap);
    EXPECT_NEAR(*l.velocity, 2.7, 1e-4);
    EXPECT_NEAR(*l.gap, 2.96 - 2.7, 1e-4);
}

// Without a probe (or where it fails) the crossing is interpolated linearly
// in lambda between the branch points: exact when eig is linear in lambda.
TEST(FrozenLoadLimit, InterpolatesWhereTheProbeFails)
{
    const double limit = 2.7;
    const auto eig = [&](double U) { return lambdaOf(limit) - lambdaOf(U); };
    const auto s = stretch({2.0, 2.5, 2.8, 2.96}, eig);
    const FrozenLoadProbe failing = [](double, const Eigen::VectorXd&) {
        return std::optional<std::pair<Eigen::VectorXd, double>>();
    };
    for (const FrozenLoadProbe& probe : {FrozenLoadProbe(), failing}) {
        const FrozenLoadLimit l = frozenLoadLimitAlong(s, probe, velocityOf);
        EXPECT_EQ(l.method, "linear interpolation between branch points");
        ASSERT_TRUE(l.velocity);
        EXPECT_NEAR(*l.velocity, limit, 1e-12);
    }
    // a wrong interpolation (in U instead of lambda) would be off by this much: the test can tell
    EXPECT_GT(std::abs(2.5 + (2.8 - 2.5) * eig(2.5) / (eig(2.5) - eig(2.8)) - limit), 1e-3);
}

// A snap-back stretch walked from high to low velocity: the limit lies above
// the fold, so the gap (fold - limit) is negative.
TEST(FrozenLoadLimit, SnapBackGapIsNegative)
{
    const auto eig = [](double U) { return U - 1.9; };
    const auto s = stretch({3.0, 2.5, 2.0, 1.8, 1.7}, eig);
    const FrozenLoadLimit l = frozenLoadLimitAlong(s, exactProbe(eig), velocityOf);
    ASSERT_TRUE(l.velocity && l.gap);
    EXPECT_NEAR(*l.velocity, 1.9, 1e-4);
    EXPECT_NEAR(*l.gap, 1.7 - 1.9, 1e-4);
}

// A stretch that is a frozen-load minimum up to and at its fold has no limit
// (a loop snaps at the fold itself); one whose first state is already a
// saddle has it there.
TEST(FrozenLoadLimit, NoLimitOnAMinimumUpToTheFoldAndTheStartWhenNoneIsAMinimum)
{
    const auto positive = stretch({3.0, 2.5, 2.0, 1.7}, [](double U) { return U; });
    const FrozenLoadLimit none = frozenLoadLimitAlong(positive, {}, velocityOf);
    EXPECT_EQ(none.status, "minimumUpToFold");
    EXPECT_FALSE(none.velocity);
    EXPECT_FALSE(none.gap);
    // only the fold itself is a saddle: the limit lies between the last point and the fold
    auto last = positive;
    last.back().smallestEigenvalue = -1;
    const FrozenLoadLimit atEnd = frozenLoadLimitAlong(last, {}, velocityOf);
    EXPECT_EQ(atEnd.status, "limitBeforeFold");
    ASSERT_TRUE(atEnd.velocity);
    EXPECT_LT(*atEnd.velocity, 2.0);
    EXPECT_GT(*atEnd.velocity, 1.7);
    const auto negative = stretch({2.0, 2.5, 2.9}, [](double) { return -1.0; });
    const FrozenLoadLimit start = frozenLoadLimitAlong(negative, {}, velocityOf);
    EXPECT_EQ(start.status, "saddleAtStretchStart");
    ASSERT_TRUE(start.velocity && start.gap);
    EXPECT_DOUBLE_EQ(*start.velocity, 2.0);
    EXPECT_DOUBLE_EQ(*start.gap, 0.9);
}

TEST(FrozenLoadLimit, RefusesAnEmptyStretchAndANonFiniteEigenvalue)
{
    EXPECT_THROW(frozenLoadLimitAlong({}, {}, velocityOf), InputError);
    auto s = stretch({2.0, 2.5}, [](double) { return 1.0; });
    s[0].smallestEigenvalue = std::nan("");
    EXPECT_THROW(frozenLoadLimitAlong(s, {}, velocityOf), InputError);
}
