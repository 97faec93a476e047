// SPDX-License-Identifier: GPL-3.0-or-later
// Every bad input of the shell library is rejected with its own message, and
// lamination theory against a hand-computed laminate.
#include "ExpectInputError.hpp"
#include "core/Error.hpp"
#include "model/Kinematics.hpp"
#include "model/ShellEnergyModel.hpp"
#include "model/ShellParameters.hpp"

#include <gtest/gtest.h>

#include <functional>

using namespace snapfoam::shell;

namespace {

using snapfoam::shell::testing::expectInputError;

ShellParameters with(const std::function<void(ShellParameters&)>& change)
{
    ShellParameters p = ShellParameters::paper();
    change(p);
    return p;
}

const PlyProperties carbon{130e9, 9e9, 5e9, 0.3};

}  // namespace

TEST(InputValidation, ShellParametersNameTheirProblem)
{
    expectInputError([] { with([](auto& p) { p.planform.Lx = -0.33; }).validate(); }, "Lx must be positive");
    expectInputError([] { with([](auto& p) { p.planform.Ly = 0.0; }).validate(); }, "Ly must be positive");
    expectInputError([] { with([](auto& p) { p.natural.h1 = std::nan(""); }).validate(); }, "h1 must be a finite");
    expectInputError([] { with([](auto& p) { p.natural.h2 = INFINITY; }).validate(); }, "h2 must be a finite");
    expectInputError([] { with([](auto& p) { p.stiffness.D(2, 2) = -1; }).validate(); }, "D must be positive definite");
    expectInputError([] { with([](auto& p) { p.stiffness.A(0, 1) = 5e7; }).validate(); }, "A must be symmetric");
    expectInputError([] { Stiffness::fromNormalised(-1, 3.82, 0.851, 1, 0.858); }, "A11 must be positive");
    expectInputError([] { Stiffness::fromNormalised(4.59e7, 3.82, 1.2, 1, 0.858); }, "not positive definite");
    expectInputError([] { Stiffness::fromNormalised(4.59e7, 3.82, 0.851, 1, 0.0); }, "gamma must be positive");
}

TEST(InputValidation, KinematicsAndModelOptions)
{
    expectInputError([] { Kinematics({}); }, "empty");
    expectInputError([] { Kinematics({{"q", 1, 0, 1.0}}); }, "clamp");
    expectInputError([] { Kinematics({{"a", 2, 0, 1.0}, {"b", 2, 0, 2.0}}); }, "appears twice");
    expectInputError([] { Kinematics({{"a", 2, 0, 1.0}, {"a", 3, 0, 2.0}}); }, "named twice");
    expectInputError([] { Kinematics({{"a", 2, 0, 0.0}}); }, "coefficient is zero");
    expectInputError([] { ShellEnergyModel(ShellParameters::paper(), Kinematics::paperAnsatz(), -1); }, "airyOrder");
}

TEST(InputValidation, LaminateInputs)
{
    expectInputError([] { laminateStiffness(carbon, 0.0, {45, -45}); }, "ply thickness must be positive");
    expectInputError([] { laminateStiffness(carbon, 1e-4, {}); }, "stacking sequence is empty");
    expectInputError([] { laminateStiffness({-1, 9e9, 5e9, 0.3}, 1e-4, {0}); }, "ply E1 must be positive");
    expectInputError([] { laminateStiffness(carbon, 1e-4, {0, std::nan("")}); }, "ply angle 2");
    // [0/90] is not symmetric: B != 0 is refused.
    expectInputError([] { stiffnessFromLaminate(carbon, 1.25e-4, {0, 90}); }, "B != 0");
}

TEST(Laminate, PlusMinusFortyFiveMatchesHandComputation)
{
    // Hand computation for a ply at +-45: with Q11, Q22, Q12, Q66 of the ply,
    // Qbar11 = Qbar22 = (Q11 + Q22 + 2 Q12 + 4 Q66)/4,
    // Qbar12 = (Q11 + Q22 + 2 Q12 - 4 Q66)/4, Qbar66 = (Q11 + Q22 - 2 Q12)/4,
    // Qbar16 = Qbar26 = +-(Q11 - Q22)/4.
    const double nu21 = carbon.nu12 * carbon.E2 / carbon.E1, den = 1 - carbon.nu12 * nu21;
    const double Q11 = carbon.E1 / den, Q22 = carbon.E2 / den, Q12 = carbon.nu12 * carbon.E2 / den, Q66 = carbon.G12;
    const double t = 1.25e-4;
    const Laminate lam = laminateStiffness(carbon, t, {45, -45, -45, 45});
    const double T = 4 * t;
    EXPECT_NEAR(lam.A(0, 0), T * (Q11 + Q22 + 2 * Q12 + 4 * Q66) / 4, 1e-6 * lam.A(0, 0));
    EXPECT_NEAR(lam.A(0, 1), T * (Q11 + Q22 + 2 * Q12 - 4 * Q66) / 4, 1e-6 * lam.A(0, 0));
    EXPECT_NEAR(lam.A(2, 2), T * (Q11 + Q22 - 2 * Q12) / 4, 1e-6 * lam.A(0, 0));
    EXPECT_NEAR(lam.A(0, 2), 0.0, 1e-9 * lam.A(0, 0));  // balanced
    EXPECT_NEAR(lam.B.cwiseAbs().maxCoeff(), 0.0, 1e-9 * lam.A(0, 0) * T);  // symmetric
    // D16 of [45/-45/-45/45]: (Q11 - Q22)/4 * (2/3)((T/2)^3 - (T/4)^3)... from the two outer plies.
    const double z1 = T / 4, z2 = T / 2;
    const double D16 = (Q11 - Q22) / 4 * 2 * (z2 * z2 * z2 - z1 * z1 * z1) / 3
                       - (Q11 - Q22) / 4 * 2 * (z1 * z1 * z1) / 3;
    EXPECT_NEAR(lam.D(0, 2), D16, 1e-6 * std::abs(D16));
}

TEST(Laminate, PaperStackHasNoCouplingAndTheNormalisedForm)
{
    const Stiffness s = stiffnessFromLaminate(carbon, 1.25e-4, {-45, 45, 45, -45, 45, -45, -45, 45});
    // A/A11 == D/D11 for an antisymmetric-balanced stack of one material.
    const Eigen::Matrix3d a = s.A / s.A(0, 0), d = s.D / s.D(0, 0);
    EXPECT_LT((a - d).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_NEAR(a(0, 2), 0.0, 1e-12);
    EXPECT_NEAR(d(1, 2), 0.0, 1e-12);
    EXPECT_NEAR(a(1, 1), 1.0, 1e-12);  // beta = 1 at +-45
}
