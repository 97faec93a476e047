// SPDX-License-Identifier: GPL-3.0-or-later
// Total-degree homotopy (src/shell/homotopy): the polynomial system's
// derivatives and homogenisation, every path accounted for on systems whose
// solutions are known (all real, some at infinity, a double root), and the
// equilibria of the paper's shell equal to the exact univariate elimination
// (EquilibriumFinder) at loads across the bistable range, within 1e-6 of its
// folds, and at 10 F2 and negative loads.
#include "core/Error.hpp"
#include "equilibria/Equilibria.hpp"
#include "equilibria/LoadSweep.hpp"
#include "homotopy/AllEquilibria.hpp"
#include "homotopy/GradientSystem.hpp"
#include "homotopy/TotalDegreeHomotopy.hpp"
#include "model/ShellEnergyModel.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <complex>
#include <cstdint>
#include <iostream>

using namespace snapfoam::shell;
using cd = std::complex<double>;

namespace {

// E = sum_i (x_i^4 / 4 - x_i^2 / 2) + eps * coupling: grad = x^3 - x (+ ...).
EnergyPolynomial separableDoubleWell(int n, double coupling)
{
    EnergyPolynomial e(n);
    Eigen::MatrixXd M = -Eigen::MatrixXd::Identity(n, n);
    for (int i = 0; i + 1 < n; ++i) M(i, i + 1) = M(i + 1, i) = coupling;
    e.addQuadraticForm(M);
    // x_i^4 / 4 = 1/2 (0 + q^T R q)^2 with R = e_i e_i^T / sqrt(2)
    for (int i = 0; i < n; ++i) {
        Eigen::MatrixXd R = Eigen::MatrixXd::Zero(n, n);
        R(i, i) = 1.0 / std::sqrt(2.0);
        e.addHalfSquareOfQuadratic(0.0, R);
    }
    return e;
}

Eigen::VectorXcd randomComplex(int n, int seed)
{
    Eigen::VectorXcd z(n);
    for (int i = 0; i < n; ++i)
        z[i] = cd(std::sin(1.3 * (i + seed)), std::cos(0.7 * (i + 2 * seed)));
    return z;
}

}  // namespace

TEST(GradientSystem, JacobianMatchesComplexFiniteDifferencesAndHomogenisationIsConsistent)
{
    const ShellEnergyModel model(ShellParameters::paper(), Kinematics::paperAnsatz());
    const EnergyPolynomial e = model.total().scaled(model.coordinateScale());
    const Eigen::Vector3d Q(0.3, -0.2, 0.1);
    const GradientSystem f(e, Q);
    EXPECT_EQ(f.degrees(), (std::vector<int>{3, 3, 3}));
    EXPECT_EQ(f.totalDegree(), 27.0);
    const Eigen::VectorXcd x = randomComplex(3, 1);
    Eigen::VectorXcd F, Fp, Fm;
    Eigen::MatrixXcd J, dummy;
    f.evaluate(x, F, &J);
    // F equals grad E - Q in real arithmetic at a real point
    const Eigen::VectorXd xr = x.real();
    Eigen::VectorXcd Fr;
    f.evaluate(xr.cast<cd>(), Fr, nullptr);
    EXPECT_LT((Fr.real() - (e.gradient(xr) - Q)).norm(), 1e-12 * e.gradient(xr).norm());
    EXPECT_LT(Fr.imag().norm(), 1e-15);
    const double h = 1e-6;
    for (int j = 0; j < 3; ++j) {
        Eigen::VectorXcd xp = x, xm = x;
        xp[j] += h;
        xm[j] -= h;
        f.evaluate(xp, Fp, nullptr);
        f.evaluate(xm, Fm, nullptr);
        EXPECT_LT(((Fp - Fm) / (2 * h) - J.col(j)).norm(), 1e-6 * (1 + J.norm())) << j;
    }
    // F^h(1, x) = F(x); F^h(s X) = s^d F^h(X); Euler: dF^h/dX . X = d F^h
    Eigen::VectorXcd X(4);
    X << 1.0, x;
    Eigen::VectorXcd Fh, Fs;
    Eigen::MatrixXcd Jh;
    f.evaluateHomogeneous(X, Fh, &Jh);
    EXPECT_LT((Fh - F).norm(), 1e-12 * (1 + F.norm()));
    X = randomComplex(4, 3);
    f.evaluateHomogeneous(X, Fh, &Jh);
    const cd s(0.4, 1.1);
    f.evaluateHomogeneous(s * X, Fs, nullptr);
    EXPECT_LT((Fs - std::pow(s, 3) * Fh).norm(), 1e-12 * (1 + Fh.norm()));
    EXPECT_LT((Jh * X - 3.0 * Fh).norm(), 1e-12 * (1 + Fh.norm()));
    for (int j = 0; j < 4; ++j) {
        Eigen::VectorXcd Xp = X, Xm = X;
        Xp[j] += h;
        Xm[j] -= h;
        f.evaluateHomogeneous(Xp, Fp, nullptr);
        f.evaluateHomogeneous(Xm, Fm, nullptr);
        EXPECT_LT(((Fp - Fm) / (2 * h) - Jh.col(j)).norm(), 1e-6 * (1 + Jh.norm())) << j;
    }
}

TEST(GradientSystem, LinearEquationKeepsDegreeOneAndConstantOneIsRefused)
{
    // Two double wells and a spring: equation 5 x_2 - Q_2 = 0 has degree 1,
    // so 3 x 3 x 1 paths, not 27.
    EnergyPolynomial e(3);
    Eigen::MatrixXd M = Eigen::MatrixXd::Zero(3, 3);
    M(0, 0) = M(1, 1) = -1.0;
    M(2, 2) = 5.0;
    e.addQuadraticForm(M);
    for (int i = 0; i < 2; ++i) {
        Eigen::MatrixXd R = Eigen::MatrixXd::Zero(3, 3);
        R(i, i) = 1.0 / std::sqrt(2.0);
        e.addHalfSquareOfQuadratic(0.0, R);
    }
    const GradientSystem f(e, Eigen::Vector3d(0.1, 0.0, 1.0));
    EXPECT_EQ(f.degrees(), (std::vector<int>{3, 3, 1}));
    const HomotopyResult r = solveByTotalDegreeHomotopy(f);
    EXPECT_EQ(r.totalDegree, 9.0);
    EXPECT_TRUE(r.complete()) << r.summary();
    EXPECT_EQ(r.realRoots(), 9) << r.summary();
    for (const auto& root : r.roots) EXPECT_NEAR(root.x[2].real(), 0.2, 1e-12);

    EnergyPolynomial zeroRow(3);  // x_2 has no stiffness at all
    zeroRow.addQuadraticForm(Eigen::Vector3d(1.0, 1.0, 0.0).asDiagonal().toDenseMatrix());
    EXPECT_THROW(GradientSystem(zeroRow, Eigen::Vector3d::Zero()), InputError);
    const EnergyPolynomial two = separableDoubleWell(2, 0.0);
    EXPECT_THROW(GradientSystem(two, Eigen::Vector3d::Zero()), InputError);  // wrong size
    EXPECT_THROW(GradientSystem(two, Eigen::Vector2d(1.0, NAN)), InputError);
}

// grad = x^3 - x (+ small coupling): all 3^N solutions real and nonsingular;
// 2^N of them minima.
TEST(TotalDegreeHomotopy, FindsAllRealSolutionsOfCoupledDoubleWells)
{
    for (int n : {1, 2, 4, 5}) {
        const EnergyPolynomial e = separableDoubleWell(n, 0.05);
        const HomotopyResult r = solveByTotalDegreeHomotopy(GradientSystem(e, Eigen::VectorXd::Zero(n)));
        EXPECT_TRUE(r.complete()) << r.summary();
        EXPECT_EQ(r.infinitePaths, 0) << r.summary();
        EXPECT_EQ(r.realRoots(), static_cast<int>(std::pow(3, n))) << r.summary();
        int minima = 0;
        for (const auto& root : r.roots) {
            ASSERT_TRUE(root.real);
            Eigen::VectorXd x = root.x.real();
            EXPECT_LT((e.gradient(x)).norm(), 1e-10);
            minima += Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(e.hessian(x)).eigenvalues()[0] > 0 ? 1 : 0;
        }
        EXPECT_EQ(minima, 1 << n) << n;
    }
}

// E = 1/2 (x^2 + y^2) + 1/2 x^2 y^2 - a x - b y: x (1 + y^2) = a and
// y (1 + x^2) = b. Eliminating x leaves a quintic in y, so 5 of the 9 paths
// end at finite roots and 4 at infinity: every one accounted for.
TEST(TotalDegreeHomotopy, CountsPathsToInfinity)
{
    EnergyPolynomial e(2);
    e.addQuadraticForm(Eigen::Matrix2d::Identity());
    // 1/2 x^2 y^2 = 1/2 (q^T R q)^2 with R = [[0, 1/2], [1/2, 0]]
    Eigen::Matrix2d R;
    R << 0.0, 0.5, 0.5, 0.0;
    e.addHalfSquareOfQuadratic(0.0, R);
    const Eigen::Vector2d Q(0.7, -1.3);
    const HomotopyResult r = solveByTotalDegreeHomotopy(GradientSystem(e, Q));
    EXPECT_TRUE(r.complete()) << r.summary();
    EXPECT_EQ(r.totalDegree, 9.0);
    EXPECT_EQ(r.nonsingularPaths, 5) << r.summary();
    EXPECT_EQ(r.infinitePaths, 4) << r.summary();
    EXPECT_EQ(r.roots.size(), 5u);
    for (const auto& root : r.roots) {
        const cd x = root.x[0], y = root.x[1];
        EXPECT_LT(std::abs(x * (1.0 + y * y) - Q[0]), 1e-11);
        EXPECT_LT(std::abs(y * (1.0 + x * x) - Q[1]), 1e-11);
    }
}

// x^3 - x - c = 0 (one coordinate) at c = 2 / (3 sqrt 3): the fold's double
// root x = -1/sqrt 3 is met by two paths and reported once, singular, with
// multiplicity 2, next to the simple root 2/sqrt 3.
TEST(TotalDegreeHomotopy, ReportsADoubleRootOnceWithItsMultiplicity)
{
    const EnergyPolynomial e = separableDoubleWell(1, 0.0);
    const double c = 2.0 / (3.0 * std::sqrt(3.0));
    const HomotopyResult r = solveByTotalDegreeHomotopy(GradientSystem(e, Eigen::VectorXd::Constant(1, c)));
    EXPECT_TRUE(r.complete()) << r.summary();
    EXPECT_EQ(r.singularPaths, 2) << r.summary();
    EXPECT_EQ(r.nonsingularPaths, 1) << r.summary();
    ASSERT_EQ(r.roots.size(), 2u) << r.summary();
    for (const auto& root : r.roots) {
        if (root.singular) {
            EXPECT_EQ(root.multiplicity, 2);
            EXPECT_NEAR(root.x[0].real(), -1.0 / std::sqrt(3.0), 1e-4);
        } else {
            EXPECT_NEAR(root.x[0].real(), 2.0 / std::sqrt(3.0), 1e-12);
        }
    }
}

TEST(TotalDegreeHomotopy, RefusesTooManyPathsAndBadOptions)
{
    const EnergyPolynomial e = separableDoubleWell(4, 0.0);
    HomotopyOptions o;
    o.maxPaths = 80;  // 81 needed
    EXPECT_THROW(solveByTotalDegreeHomotopy(GradientSystem(e, Eigen::VectorXd::Zero(4)), o), InputError);
    HomotopyOptions bad;
    bad.minStep = 1.0;
    EXPECT_THROW(bad.validate(), InputError);
    bad = HomotopyOptions{};
    bad.endgameStart = NAN;
    EXPECT_THROW(bad.validate(), InputError);
}

namespace {

// Every equilibrium of the paper model at tip load F, both ways.
void expectSameEquilibria(const ShellEnergyModel& model, const EquilibriumFinder& finder, double F)
{
    const Eigen::VectorXd Q = F * shallowTipLoadDirection(model);
    const EquilibriumSet exact = finder.solve(Q);
    const AllEquilibria all = findAllEquilibria(model, Q);
    ASSERT_TRUE(all.complete()) << "F = " << F << ": " << all.homotopy.summary();
    ASSERT_EQ(all.equilibria.size(), exact.equilibria.size())
        << "F = " << F << ": " << all.homotopy.summary();
    const Eigen::VectorXd scale = model.coordinateScale();
    for (const Equilibrium& a : exact.equilibria) {
        bool found = false;
        for (const Equilibrium& b : all.equilibria) {
            if ((a.q - b.q).cwiseQuotient(scale).norm() > 1e-7) continue;
            found = true;
            EXPECT_EQ(a.stable, b.stable) << "F = " << F;
            EXPECT_NEAR(a.energy, b.energy, 1e-9 * (1 + std::abs(a.energy)));
        }
        EXPECT_TRUE(found) << "F = " << F << ": equilibrium q = " << a.q.transpose()
                           << " of the elimination not found by the homotopy";
    }
}

}  // namespace

TEST(AllEquilibria, PaperShellEqualsTheExactEliminationAcrossTheLoads)
{
    const ShellEnergyModel model(ShellParameters::paper(), Kinematics::paperAnsatz());
    const EquilibriumFinder finder(model);
    for (double F : {0.0, 5.0, 14.0, 17.5, 20.0, 25.0, 30.0, -10.0, 258.7}) expectSameEquilibria(model, finder, F);
    const AllEquilibria unloaded = findAllEquilibria(model, Eigen::Vector3d::Zero());
    int stable = 0;
    for (const auto& e : unloaded.equilibria) stable += e.stable ? 1 : 0;
    EXPECT_EQ(stable, 1) << "the clamped paper shell is monostable without load";
    EXPECT_EQ(unloaded.homotopy.totalDegree, 27.0);
}

// Hard case: within 1e-6 N of both folds the pairs of equilibria that are
// about to merge are 1e-3 apart; the homotopy resolves them as the
// elimination does (3 equilibria inside the bistable range, 1 outside).
TEST(AllEquilibria, PaperShellWithinAMicronewtonOfTheFolds)
{
    const ShellEnergyModel model(ShellParameters::paper(), Kinematics::paperAnsatz());
    const EquilibriumFinder finder(model);
    const BistabilityThresholds t =
        findBistabilityThresholds(model, finder, shallowTipLoadDirection(model), 60.0, 601);
    ASSERT_TRUE(t.snapThrough && t.snapBack);
    for (double F : {t.snapThrough->load - 1e-6, t.snapThrough->load + 1e-6, t.snapBack->load - 1e-6,
                     t.snapBack->load + 1e-6})
        expectSameEquilibria(model, finder, F);
}

namespace {

// The paper's terms plus the next ones of a polynomial ansatz (clamped:
// powers of x >= 2), even in y and, with `odd`, a twist odd in y.
Kinematics richerAnsatz(int n, bool odd)
{
    std::vector<PolynomialTerm> t = {{"q1", 2, 0, 0.5}, {"q3", 3, 0, 1.0 / 6}, {"q4", 2, 2, 0.5},
                                     {"q5", 4, 0, 1.0 / 24}, {"q6", 3, 2, 1.0 / 6}, {"q7", 2, 4, 1.0 / 24}};
    t.resize(static_cast<std::size_t>(n - (odd ? 1 : 0)));
    if (odd) t.push_back({"t", 2, 1, 0.5});
    return Kinematics(t);
}

}  // namespace

// No exact method to compare with beyond three coordinates: every equilibrium
// that plain Newton reaches from 300 random starts must be one the homotopy
// found (a miss fails), and the unloaded shell keeps its single stable state.
// The independent solver PHCpack checks the counts (tests/foamCoupling/homotopyCheck.py).
TEST(AllEquilibria, RicherAnsatzContainsEveryEquilibriumNewtonReaches)
{
    for (auto [n, odd] : {std::pair{5, false}, std::pair{5, true}}) {
        const ShellEnergyModel model(ShellParameters::paper(), richerAnsatz(n, odd));
        const Eigen::VectorXd Q = 20.0 * shallowTipLoadDirection(model);
        const AllEquilibria all = findAllEquilibria(model, Q);
        ASSERT_TRUE(all.complete()) << all.homotopy.summary();
        EXPECT_EQ(all.homotopy.totalDegree, std::pow(3.0, n));
        const Eigen::VectorXd scale = model.coordinateScale();
        const EnergyPolynomial e = model.total().scaled(scale);
        const Eigen::VectorXd Qs = Q.cwiseProduct(scale);
        int reached = 0;
        std::uint64_t state = 12345;
        const auto uniform = [&] {
            state = state * 6364136223846793005ULL + 1442695040888963407ULL;
            return double(state >> 11) / double(1ULL << 53) * 2.0 - 1.0;
        };
        for (int start = 0; start < 300; ++start) {
            Eigen::VectorXd x(n);
            for (int j = 0; j < n; ++j) x[j] = 3.0 * uniform();
            bool converged = false;
            for (int it = 0; it < 60 && !converged; ++it) {
                const Eigen::VectorXd step = e.hessian(x).fullPivLu().solve(e.gradient(x) - Qs);
                if (!step.allFinite()) break;
                x -= step;
                converged = step.norm() < 1e-12 * (1 + x.norm());
            }
            if (!converged || x.norm() > 1e3) continue;
            ++reached;
            bool found = false;
            for (const Equilibrium& eq : all.equilibria)
                found = found || (eq.q.cwiseQuotient(scale) - x).norm() < 1e-6 * (1 + x.norm());
            EXPECT_TRUE(found) << "n = " << n << ": Newton reached x = " << x.transpose()
                               << ", not among the homotopy's " << all.equilibria.size() << " ("
                               << all.homotopy.summary() << ")";
        }
        EXPECT_GT(reached, 30) << n;
        const AllEquilibria unloaded = findAllEquilibria(model, Eigen::VectorXd::Zero(n));
        ASSERT_TRUE(unloaded.complete()) << unloaded.homotopy.summary();
        int stable = 0;
        for (const auto& eq : unloaded.equilibria) stable += eq.stable ? 1 : 0;
        EXPECT_GE(stable, 1);
        std::cout << "n = " << n << (odd ? " (with twist)" : "") << ": loaded " << all.homotopy.summary()
                  << ", " << all.homotopy.seconds << " s; unloaded " << stable << " stable of "
                  << unloaded.equilibria.size() << " real\n";
    }
}
