// SPDX-License-Identifier: GPL-3.0-or-later
// The pseudo-arclength continuation and its folds, against independent
// computations: the Moore-Spence folds of the exhaustive search for the
// shallow tip load, and for the follower load (not conservative, so not
// covered by FoldLocator) a Moore-Spence Newton written here with a
// finite-difference Jacobian, started from a natural-parameter path.
#include "core/Error.hpp"
#include "equilibria/Continuation.hpp"
#include "equilibria/LoadSweep.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>

using namespace snapfoam::shell;

namespace {

struct PaperShellContinuation : ::testing::Test {
    ShellEnergyModel model{ShellParameters::paper(), Kinematics::paperAnsatz()};
    Eigen::VectorXd scale = model.coordinateScale();
    EnergyPolynomial energy = model.total().scaled(scale);
    Eigen::VectorXd unloaded = EquilibriumFinder(model).solve(Eigen::VectorXd::Zero(3)).equilibria[0].q;

    ContinuationResult trace(const LoadModel& load, double lambdaMax) const
    {
        ContinuationOptions o;
        o.lambdaMin = -1e-9;
        o.lambdaMax = lambdaMax;
        o.lambdaScale = 10.0;
        return continueEquilibria(model, load, unloaded, 0.0, o);
    }

    // R(x, lambda) = grad E - lambda c and its x-Jacobian, scaled coordinates.
    Eigen::VectorXd residual(const LoadModel& load, const Eigen::VectorXd& x, double lambda) const
    {
        return energy.gradient(x) - lambda * load.forces(x.cwiseProduct(scale)).cwiseProduct(scale);
    }
    Eigen::MatrixXd jacobian(const LoadModel& load, const Eigen::VectorXd& x, double lambda) const
    {
        return energy.hessian(x)
               - lambda * scale.asDiagonal() * load.forceJacobian(x.cwiseProduct(scale)) * scale.asDiagonal();
    }

    // Independent fold: natural-parameter steps in lambda (Newton at fixed
    // lambda) until the branch ends, then Newton on the extended system
    // R = 0, J v = 0, l.v = 1 with a central-difference Jacobian.
    std::pair<double, Eigen::VectorXd> independentFold(const LoadModel& load, double dLambda) const
    {
        const int n = model.size();
        Eigen::VectorXd x = unloaded.cwiseQuotient(scale);
        double lambda = 0.0;
        // The step is halved whenever Newton fails, so the last point is
        // within 1e-4 of the fold's load and the null vector guess is good.
        for (int k = 0; k < 10000 && dLambda > 1e-4; ++k) {
            Eigen::VectorXd y = x;
            bool ok = false;
            for (int it = 0; it < 30 && !ok; ++it) {
                const Eigen::VectorXd r = residual(load, y, lambda + dLambda);
                ok = r.norm() < 1e-12;
                y -= jacobian(load, y, lambda + dLambda).fullPivLu().solve(r);
            }
            // Past the fold Newton fails or jumps to another branch.
            if (!ok || (y - x).norm() > 0.1) { dLambda *= 0.5; continue; }
            x = y;
            lambda += dLambda;
        }
        const Eigen::JacobiSVD<Eigen::MatrixXd> svd(jacobian(load, x, lambda), Eigen::ComputeFullV);
        Eigen::VectorXd v = svd.matrixV().col(n - 1);
        const Eigen::VectorXd l = v;
        auto extended = [&](const Eigen::VectorXd& z) {
            Eigen::VectorXd F(2 * n + 1);
            const Eigen::VectorXd xz = z.head(n), vz = z.tail(n);
            F.head(n) = residual(load, xz, z[n]);
            F.segment(n, n) = jacobian(load, xz, z[n]) * vz;
            F[2 * n] = l.dot(vz) - 1.0;
            return F;
        };
        Eigen::VectorXd z(2 * n + 1);
        z << x, lambda, v;
        for (int it = 0; it < 50; ++it) {
            const Eigen::VectorXd F = extended(z);
            if (F.norm() < 1e-12) break;
            Eigen::MatrixXd D(2 * n + 1, 2 * n + 1);
            for (int j = 0; j < 2 * n + 1; ++j) {
                const double h = 1e-6 * std::max(1.0, std::abs(z[j]));
                Eigen::VectorXd zp = z, zm = z;
                zp[j] += h;
                zm[j] -= h;
                D.col(j) = (extended(zp) - extended(zm)) / (2 * h);
            }
            z -= D.fullPivLu().solve(F);
        }
        EXPECT_LT(extended(z).norm(), 1e-10) << "the independent fold did not converge";
        return {z[n], z.head(n).cwiseProduct(scale)};
    }
};

}  // namespace

TEST_F(PaperShellContinuation, ShallowTipLoadFoldsAreTheMooreSpenceFolds)
{
    const EquilibriumFinder finder(model);
    const auto t = findBistabilityThresholds(model, finder, shallowTipLoadDirection(model), 60, 301);
    ASSERT_TRUE(t.snapThrough && t.snapBack);
    const ContinuationResult r = trace(ShallowTipLoad(model.kinematics(), model.parameters().planform), 60.0);
    ASSERT_GE(r.folds.size(), 2u) << r.stopReason;
    EXPECT_EQ(r.foldIsMaximum[0], 1);  // loading: the curled branch ends (snap-through)
    EXPECT_EQ(r.foldIsMaximum[1], 0);  // the opened branch's end (snap-back)
    // Two methods that share only the energy polynomial: a bracketed root of
    // d lambda/ds here, Newton on the extended system there; both converge
    // to ~1e-13, so 1e-8 is a loose bound on their agreement.
    EXPECT_NEAR(r.folds[0].lambda, t.snapThrough->load, 1e-8 * t.snapThrough->load);
    EXPECT_NEAR(r.folds[1].lambda, t.snapBack->load, 1e-8 * t.snapBack->load);
    EXPECT_LT((r.folds[0].q - t.snapThrough->q).cwiseQuotient(scale).norm(), 1e-5);
    EXPECT_LT((r.folds[1].q - t.snapBack->q).cwiseQuotient(scale).norm(), 1e-5);
    EXPECT_NEAR(r.folds[0].smallestEigenvalue, 0.0, 1e-8);
}

TEST_F(PaperShellContinuation, FollowerTipLoadFoldMatchesAnExtendedSystemNewton)
{
    const LargeRotationFollowerTipLoad load(model.kinematics(), model.parameters().planform);
    const ContinuationResult r = trace(load, 60.0);
    ASSERT_GE(r.folds.size(), 1u) << r.stopReason;
    EXPECT_EQ(r.foldIsMaximum[0], 1);
    const auto [lambda, q] = independentFold(load, 0.5);
    // The finite-difference Jacobian only slows Newton down; the residual
    // (analytic J v) is driven to 1e-12, so the fold agrees to ~1e-10.
    EXPECT_NEAR(r.folds[0].lambda, lambda, 1e-8 * lambda);
    EXPECT_LT((r.folds[0].q - q).cwiseQuotient(scale).norm(), 1e-5);
}

TEST_F(PaperShellContinuation, LargeRotationDeadLoadHasNoFoldUpTo60N)
{
    const ContinuationResult r = trace(LargeRotationTipLoad(model.kinematics(), model.parameters().planform), 60.0);
    EXPECT_TRUE(r.folds.empty());
    EXPECT_GT(r.points.back().lambda, 60.0);  // traced to the end of the range, not stopped early
    EXPECT_NE(r.stopReason.find("left"), std::string::npos) << r.stopReason;
    for (const auto& p : r.points) EXPECT_TRUE(p.stable) << "at lambda = " << p.lambda;
}

TEST_F(PaperShellContinuation, TinyLoadRangeHasNoFold)
{
    const ContinuationResult r = trace(ShallowTipLoad(model.kinematics(), model.parameters().planform), 0.5);
    EXPECT_TRUE(r.folds.empty());
    EXPECT_GT(r.points.back().lambda, 0.5);
    // The shallow tip load is linear in q: the path matches the exhaustive search.
    const Eigen::VectorXd g = shallowTipLoadDirection(model);
    const EquilibriumSet set = EquilibriumFinder(model).solve(r.points.back().lambda * g);
    double best = 1e300;
    for (const auto& e : set.equilibria) best = std::min(best, (e.q - r.points.back().q).cwiseQuotient(scale).norm());
    EXPECT_LT(best, 1e-9);
}

TEST_F(PaperShellContinuation, StartFarFromEquilibriumIsAnError)
{
    const ShallowTipLoad load(model.kinematics(), model.parameters().planform);
    EXPECT_THROW(continueEquilibria(model, load, Eigen::Vector3d(1e4, -1e4, 1e6), 0.0), ConvergenceError);
    EXPECT_THROW(continueEquilibria(model, load, Eigen::Vector2d::Zero(), 0.0), InputError);
}

// A fold that cannot be located is an error, never a fold at the last iterate.
// The tip load is poisoned (NaN forces) in a thin slab of q1 around its first
// fold, narrower than the distance to the two trace points that bracket it:
// the trace reaches the same bracket, every corrector inside the slab fails,
// and the locator must throw (or, with stopOnFailure, end the trace with the
// reason and no fold).
namespace {
class PoisonedTipLoad final : public LoadModel {
public:
    PoisonedTipLoad(const ShellEnergyModel& m, double centre, double halfWidth)
        : tip_(m.kinematics(), m.parameters().planform), centre_(centre), halfWidth_(halfWidth) {}
    Eigen::VectorXd forces(const Eigen::Ref<const Eigen::VectorXd>& q) const override
    {
        Eigen::VectorXd c = tip_.forces(q);
        if (std::abs(q[0] - centre_) < halfWidth_) c.setConstant(std::nan(""));
        return c;
    }
    Eigen::MatrixXd forceJacobian(const Eigen::Ref<const Eigen::VectorXd>& q) const override
    {
        return tip_.forceJacobian(q);
    }
    std::string name() const override { return "poisonedTipLoad"; }

private:
    ShallowTipLoad tip_;
    double centre_, halfWidth_;
};
}  // namespace

TEST_F(PaperShellContinuation, AFoldThatCannotBeLocatedIsAnError)
{
    const ContinuationResult clean = trace(ShallowTipLoad(model.kinematics(), model.parameters().planform), 60.0);
    ASSERT_GE(clean.folds.size(), 1u) << clean.stopReason;
    const int i = clean.foldAfterPoint[0];
    const double f1 = clean.folds[0].q[0];
    const double gap = std::min(std::abs(clean.points[i].q[0] - f1), std::abs(clean.points[i + 1].q[0] - f1));
    ASSERT_GT(gap, 0.0);
    const PoisonedTipLoad poisoned(model, f1, 0.5 * gap);
    try {
        const ContinuationResult r = trace(poisoned, 60.0);
        ADD_FAILURE() << "a fold was reported although it could not be located: " << r.folds.size() << " folds, "
                      << r.stopReason;
    } catch (const ConvergenceError& e) {
        EXPECT_NE(std::string(e.what()).find("was not located"), std::string::npos) << e.what();
    }
    ContinuationOptions o;
    o.lambdaMin = -1e-9;
    o.lambdaMax = 60.0;
    o.lambdaScale = 10.0;
    o.stopOnFailure = true;
    const ContinuationResult r = continueEquilibria(model, poisoned, unloaded, 0.0, o);
    EXPECT_TRUE(r.folds.empty());
    EXPECT_EQ(r.stopReason.rfind("failed:", 0), 0u) << r.stopReason;
    EXPECT_NE(r.stopReason.find("was not located"), std::string::npos) << r.stopReason;
}
