// SPDX-License-Identifier: GPL-3.0-or-later
// Failed decompositions are errors that name what failed, never numbers.
#include "core/Error.hpp"
#include "equilibria/LoadSweep.hpp"
#include "equilibria/QuasiStaticStep.hpp"
#include "numerics/SymmetricSpectrum.hpp"

#include <gtest/gtest.h>

#include <limits>

using namespace snapfoam::shell;

TEST(CheckedLinearAlgebra, EigenDecompositionOfANonFiniteMatrixIsNamedError)
{
    Eigen::MatrixXd M = Eigen::MatrixXd::Identity(3, 3);
    EXPECT_DOUBLE_EQ(smallestEigenvalue(M, "identity"), 1.0);
    M(1, 1) = std::numeric_limits<double>::quiet_NaN();
    try {
        smallestEigenvalue(M, "the test matrix");
        FAIL() << "no error for a NaN matrix";
    } catch (const ConvergenceError& e) {
        EXPECT_NE(std::string(e.what()).find("the test matrix"), std::string::npos) << e.what();
    }
}

TEST(CheckedLinearAlgebra, SingularSystemsAreReportedNotSolved)
{
    Eigen::MatrixXd M(2, 2);
    M << 1.0, 2.0, 2.0, 4.0;
    Eigen::VectorXd x;
    EXPECT_FALSE(solveRegular(M, Eigen::Vector2d(1.0, 0.0), x));
    M(1, 1) = 5.0;
    ASSERT_TRUE(solveRegular(M, Eigen::Vector2d(1.0, 0.0), x));
    EXPECT_LT((M * x - Eigen::Vector2d(1.0, 0.0)).norm(), 1e-14);
}

TEST(CheckedLinearAlgebra, OverflowingStateIsAnErrorNotAResult)
{
    // grad E of a state of 1e120 overflows: the step must refuse it.
    const ShellEnergyModel model(ShellParameters::paper(), Kinematics::paperAnsatz());
    const Eigen::Vector3d huge(1e120, -1e120, 1e120);
    bool named = false;  // an InputError or a ConvergenceError; anything else (or nothing) fails
    try {
        quasiStaticStep(model, Eigen::Vector3d::Zero(), huge);
    } catch (const InputError&) {
        named = true;
    } catch (const ConvergenceError&) {
        named = true;
    }
    EXPECT_TRUE(named);
}
