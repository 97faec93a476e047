// SPDX-License-Identifier: GPL-3.0-or-later
// The fixed-point accelerators of the coupling (coupling/FixedPointAccelerator.hpp)
// on maps whose fixed point is known independently: affine maps H(x) = A x + b
// (x* = (I - A)^{-1} b) whose plain iteration diverges, and a nonlinear
// perturbation of them whose fixed point is found by Newton's method with the
// analytic Jacobian. The constant relaxation is checked against the spectral
// radius of its iteration matrix I + w (A - I), IQN-ILS against the exact
// secant property on linear maps (the fixed point in at most n + 1 steps once
// n independent differences are known).
#include "ExpectInputError.hpp"
#include "core/Error.hpp"
#include "coupling/FixedPointAccelerator.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <functional>
#include <random>

using namespace snapfoam::shell;
using snapfoam::shell::testing::expectInputError;

namespace {

using Map = std::function<Eigen::VectorXd(const Eigen::VectorXd&)>;

// A random orthogonal basis (fixed seed) for the given eigenvalues: A = Q diag(l) Q^T.
Eigen::MatrixXd symmetricWithEigenvalues(const Eigen::VectorXd& eigenvalues, unsigned seed)
{
    const Eigen::Index n = eigenvalues.size();
    std::mt19937 gen(seed);
    std::normal_distribution<double> normal(0.0, 1.0);
    Eigen::MatrixXd M(n, n);
    for (Eigen::Index i = 0; i < n; ++i)
        for (Eigen::Index j = 0; j < n; ++j) M(i, j) = normal(gen);
    const Eigen::MatrixXd Q = Eigen::HouseholderQR<Eigen::MatrixXd>(M).householderQ();
    return Q * eigenvalues.asDiagonal() * Q.transpose();
}

Eigen::VectorXd randomVector(Eigen::Index n, unsigned seed)
{
    std::mt19937 gen(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    Eigen::VectorXd v(n);
    for (Eigen::Index i = 0; i < n; ++i) v[i] = u(gen);
    return v;
}

struct Affine {
    Eigen::MatrixXd A;
    Eigen::VectorXd b, fixedPoint;
    explicit Affine(const Eigen::VectorXd& eigenvalues, unsigned seed = 7)
        : A(symmetricWithEigenvalues(eigenvalues, seed)), b(randomVector(eigenvalues.size(), seed + 1))
    {
        const Eigen::Index n = b.size();
        fixedPoint = (Eigen::MatrixXd::Identity(n, n) - A).fullPivLu().solve(b);
    }
    Map map() const
    {
        return [this](const Eigen::VectorXd& x) -> Eigen::VectorXd { return A * x + b; };
    }
};

Eigen::VectorXd eigenvalues3() { return (Eigen::VectorXd(3) << -1.5, 0.3, 0.8).finished(); }
Eigen::VectorXd eigenvalues6() { return (Eigen::VectorXd(6) << -1.5, 0.3, 0.8, -0.9, 0.5, -0.2).finished(); }

// Steps x_{k+1} = acc.next(x_k, H(x_k)) from x0 until |x - x*| < tol |x*|;
// returns the number of calls to next(), or -1 after maxSteps.
int stepsToConverge(FixedPointAccelerator& acc, const Map& H, const Eigen::VectorXd& x0,
                    const Eigen::VectorXd& xStar, double tol, int maxSteps)
{
    Eigen::VectorXd x = x0;
    for (int k = 1; k <= maxSteps; ++k) {
        x = acc.next(x, H(x));
        if (!x.allFinite()) return -1;
        if ((x - xStar).norm() < tol * xStar.norm()) return k;
    }
    return -1;
}

double spectralRadius(const Eigen::MatrixXd& M)
{
    return Eigen::EigenSolver<Eigen::MatrixXd>(M, false).eigenvalues().cwiseAbs().maxCoeff();
}


}  // namespace

TEST(FixedPointAccelerator, PlainIterationOfTheTestMapsDiverges)
{
    // The premise of the linear tests: w = 1 (plain iteration) has spectral radius 1.5.
    for (const Eigen::VectorXd& l : {eigenvalues3(), eigenvalues6()}) {
        const Affine a(l);
        EXPECT_NEAR(spectralRadius(a.A), 1.5, 1e-12);
        AcceleratorOptions o;
        o.initialRelaxation = 1.0;
        auto plain = makeAccelerator("constant", o);
        EXPECT_EQ(stepsToConverge(*plain, a.map(), Eigen::VectorXd::Zero(l.size()), a.fixedPoint, 1e-9, 500), -1);
    }
}

TEST(FixedPointAccelerator, IqnIlsSolvesLinearMapsWithinNPlusTwoSteps)
{
    for (const Eigen::VectorXd& l : {eigenvalues3(), eigenvalues6()}) {
        const Affine a(l);
        const int n = static_cast<int>(l.size());
        auto acc = makeAccelerator("IQN-ILS");
        const int steps = stepsToConverge(*acc, a.map(), Eigen::VectorXd::Zero(n), a.fixedPoint, 1e-9, 100);
        std::printf("[ measured ] IQN-ILS, linear, n = %d: %d steps\n", n, steps);
        ASSERT_GT(steps, 0);
        EXPECT_LE(steps, n + 2);
    }
}

TEST(FixedPointAccelerator, AitkenConvergesOnLinearMaps)
{
    for (const Eigen::VectorXd& l : {eigenvalues3(), eigenvalues6()}) {
        const Affine a(l);
        const int n = static_cast<int>(l.size());
        auto acc = makeAccelerator("aitken");
        const int steps = stepsToConverge(*acc, a.map(), Eigen::VectorXd::Zero(n), a.fixedPoint, 1e-9, 2000);
        std::printf("[ measured ] aitken, linear, n = %d: %d steps\n", n, steps);
        ASSERT_GT(steps, 0);
        EXPECT_LE(steps, 130);  // measured 115 (n = 3) and 114 (n = 6)
    }
}

TEST(FixedPointAccelerator, ConstantRelaxationFollowsItsSpectralRadius)
{
    for (const Eigen::VectorXd& l : {eigenvalues3(), eigenvalues6()}) {
        const Affine a(l);
        const Eigen::Index n = l.size();
        const double w = 0.5;
        const Eigen::MatrixXd M = Eigen::MatrixXd::Identity(n, n) + w * (a.A - Eigen::MatrixXd::Identity(n, n));
        const double rho = spectralRadius(M);
        std::printf("[ measured ] constant w = 0.5, n = %d: spectral radius %.6f\n", int(n), rho);
        ASSERT_LT(rho, 1.0);  // so it must converge
        auto acc = makeAccelerator("constant");
        Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
        const double e0 = (x - a.fixedPoint).norm();
        double e = e0, ratio = 0;
        int k = 0;
        // M is symmetric: |e_k| <= rho^k |e_0| exactly (up to rounding).
        while (e > 1e-9 * a.fixedPoint.norm() && k < 10000) {
            x = acc->next(x, a.A * x + a.b);
            ++k;
            const double ek = (x - a.fixedPoint).norm();
            EXPECT_LE(ek, std::pow(rho, k) * e0 * (1 + 1e-12) + 1e-15) << "step " << k;
            ratio = ek / e;
            e = ek;
        }
        std::printf("[ measured ] constant w = 0.5, n = %d: %d steps\n", int(n), k);
        EXPECT_LT(e, 1e-9 * a.fixedPoint.norm());
        // The error's contraction per step tends to rho (dominant eigenvector).
        EXPECT_NEAR(ratio, rho, 1e-3);
        // and the number of steps is what rho predicts, within the transient.
        const double predicted = std::log(1e-9 * a.fixedPoint.norm() / e0) / std::log(rho);
        EXPECT_LE(k, std::ceil(predicted) + 1);
    }
}

namespace {

// H(x) = A x + 0.1 sin(x) + b and its fixed point by Newton with the
// analytic Jacobian of H(x) - x: A + 0.1 diag(cos x) - I.
struct Nonlinear {
    Affine affine;
    Eigen::VectorXd fixedPoint;
    explicit Nonlinear(const Eigen::VectorXd& eigenvalues) : affine(eigenvalues)
    {
        const Eigen::Index n = eigenvalues.size();
        Eigen::VectorXd x = affine.fixedPoint;
        for (int it = 0; it < 50; ++it) {
            const Eigen::VectorXd F = map()(x) - x;
            if (F.norm() < 1e-15 * (1 + x.norm())) break;
            const Eigen::MatrixXd J = affine.A + 0.1 * Eigen::MatrixXd(x.array().cos().matrix().asDiagonal())
                                      - Eigen::MatrixXd::Identity(n, n);
            x -= J.fullPivLu().solve(F);
        }
        fixedPoint = x;
    }
    Map map() const
    {
        return [this](const Eigen::VectorXd& x) -> Eigen::VectorXd {
            return affine.A * x + 0.1 * x.array().sin().matrix() + affine.b;
        };
    }
};

}  // namespace

TEST(FixedPointAccelerator, NonlinearMapConvergesToTheNewtonFixedPoint)
{
    for (const Eigen::VectorXd& l : {eigenvalues3(), eigenvalues6()}) {
        const Nonlinear m(l);
        const int n = static_cast<int>(l.size());
        ASSERT_LT((m.map()(m.fixedPoint) - m.fixedPoint).norm(), 1e-13);
        for (const std::string method : {"IQN-ILS", "aitken"}) {
            auto acc = makeAccelerator(method);
            const int steps = stepsToConverge(*acc, m.map(), Eigen::VectorXd::Zero(n), m.fixedPoint, 1e-9, 2000);
            std::printf("[ measured ] %s, nonlinear, n = %d: %d steps\n", method.c_str(), n, steps);
            ASSERT_GT(steps, 0) << method;
            // measured: IQN-ILS 10 (n = 3) and 13 (n = 6), aitken 131 and 104
            EXPECT_LE(steps, method == "IQN-ILS" ? 16 : 150) << method;
        }
    }
}

TEST(FixedPointAccelerator, RestartTakesTheInitialRelaxationStepAgain)
{
    const Affine a(eigenvalues6());
    AcceleratorOptions o;
    o.initialRelaxation = 0.3;
    for (const std::string method : {"constant", "aitken", "IQN-ILS"}) {
        auto acc = makeAccelerator(method, o);
        Eigen::VectorXd x = Eigen::VectorXd::Zero(6);
        for (int k = 0; k < 4; ++k) x = acc->next(x, a.A * x + a.b);
        acc->restart();
        EXPECT_EQ(acc->secantPairs(), 0) << method;
        EXPECT_EQ(acc->lastRelaxation(), 0.0) << method;
        const Eigen::VectorXd h = a.A * x + a.b;
        const Eigen::VectorXd expected = x + 0.3 * (h - x);
        const Eigen::VectorXd got = acc->next(x, h);
        for (Eigen::Index i = 0; i < 6; ++i) EXPECT_EQ(got[i], expected[i]) << method << " entry " << i;
        EXPECT_NEAR(acc->lastRelaxation(), 0.3, 1e-14) << method;
        EXPECT_EQ(acc->secantPairs(), 0) << method;
        // The history really is gone: one pair after the next step, not five.
        acc->next(got, a.A * got + a.b);
        EXPECT_EQ(acc->secantPairs(), method == "IQN-ILS" ? 1 : 0) << method;
        // and a new dimension is accepted after a restart.
        acc->restart();
        EXPECT_NO_THROW(acc->next(Eigen::VectorXd::Ones(3), Eigen::VectorXd::Zero(3))) << method;
    }
}

TEST(FixedPointAccelerator, BadInputIsAnInputErrorNamingTheCulprit)
{
    for (const std::string method : {"constant", "aitken", "IQN-ILS"}) {
        auto acc = makeAccelerator(method);
        EXPECT_EQ(acc->name(), method);
        Eigen::VectorXd x = Eigen::VectorXd::Ones(4), h = Eigen::VectorXd::Zero(4);
        Eigen::VectorXd bad = x;
        bad[2] = std::nan("");
        expectInputError([&] { acc->next(bad, h); }, "load x");
        expectInputError([&] { acc->next(x, bad); }, "image");
        bad[2] = INFINITY;
        expectInputError([&] { acc->next(x, bad); }, "entry 2");
        // A dimension change between calls (no restart) is a programmer error.
        acc->next(x, h);
        EXPECT_THROW(acc->next(Eigen::VectorXd::Ones(5), Eigen::VectorXd::Zero(5)), std::logic_error) << method;
        EXPECT_THROW(acc->next(Eigen::VectorXd::Ones(4), Eigen::VectorXd::Zero(3)), std::logic_error) << method;
    }
    auto withOption = [](const std::function<void(AcceleratorOptions&)>& set) {
        AcceleratorOptions o;
        set(o);
        return o;
    };
    const std::vector<std::pair<AcceleratorOptions, std::string>> badOptions = {
        {withOption([](AcceleratorOptions& o) { o.initialRelaxation = 0; }), "initialRelaxation"},
        {withOption([](AcceleratorOptions& o) { o.initialRelaxation = 1.5; }), "initialRelaxation"},
        {withOption([](AcceleratorOptions& o) { o.initialRelaxation = std::nan(""); }), "initialRelaxation"},
        {withOption([](AcceleratorOptions& o) { o.minRelaxation = 0.8, o.maxRelaxation = 0.4; }), "minRelaxation"},
        {withOption([](AcceleratorOptions& o) { o.minRelaxation = 0; }), "minRelaxation"},
        {withOption([](AcceleratorOptions& o) { o.maxRelaxation = INFINITY; }), "maxRelaxation"},
        {withOption([](AcceleratorOptions& o) { o.maxColumns = 0; }), "maxColumns"},
        {withOption([](AcceleratorOptions& o) { o.filter = -1e-3; }), "filter"},
    };
    for (const auto& [o, entry] : badOptions) {
        expectInputError([&] { o.validate(); }, entry);
        for (const std::string method : {"constant", "aitken", "IQN-ILS"})
            expectInputError([&] { makeAccelerator(method, o); }, entry);
    }
    EXPECT_NO_THROW(AcceleratorOptions{}.validate());
    for (const std::string name : {"Aitken", "iqn-ils", "", "broyden"}) {
        expectInputError([&] { makeAccelerator(name); }, "constant, aitken, IQN-ILS");
        expectInputError([&] { makeAccelerator(name); }, "'" + name + "'");
    }
}

TEST(FixedPointAccelerator, ReportsTheRelaxationAndSecantPairsUsed)
{
    const Affine a(eigenvalues6());
    const Eigen::Index n = 6;
    AcceleratorOptions o;
    o.initialRelaxation = 0.4;

    {  // constant: always w0
        auto acc = makeAccelerator("constant", o);
        Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
        for (int k = 0; k < 5; ++k) {
            x = acc->next(x, a.A * x + a.b);
            EXPECT_NEAR(acc->lastRelaxation(), 0.4, 1e-14);
            EXPECT_EQ(acc->secantPairs(), 0);
        }
        // a zero residual reports 0
        acc->next(a.fixedPoint, a.fixedPoint);
        EXPECT_EQ(acc->lastRelaxation(), 0.0);
    }
    {  // aitken: w0, then the clamped Irons-Tuck factor computed here
        auto acc = makeAccelerator("aitken", o);
        Eigen::VectorXd x = Eigen::VectorXd::Zero(n), rPrev;
        double w = 0.4;
        for (int k = 0; k < 8; ++k) {
            const Eigen::VectorXd h = a.A * x + a.b, r = h - x;
            if (k > 0) {
                const Eigen::VectorXd dr = r - rPrev;
                w = std::clamp(-w * rPrev.dot(dr) / dr.squaredNorm(), o.minRelaxation, o.maxRelaxation);
            }
            const Eigen::VectorXd next = acc->next(x, h);
            EXPECT_NEAR(acc->lastRelaxation(), w, 1e-12) << "step " << k;
            EXPECT_LT((next - (x + w * r)).norm(), 1e-12 * (1 + x.norm())) << "step " << k;
            EXPECT_EQ(acc->secantPairs(), 0);
            rPrev = r;
            x = next;
        }
        // identical residuals keep the previous factor
        // (dyadic entries, so that (y + r) - y == r exactly)
        const Eigen::VectorXd y = Eigen::VectorXd::Ones(n), r = Eigen::VectorXd::LinSpaced(n, 0.125, 0.75);
        acc->restart();
        acc->next(y, y + r);
        acc->next(2 * y, 2 * y + r);
        EXPECT_NEAR(acc->lastRelaxation(), 0.4, 1e-14);
    }
    {  // IQN-ILS: one pair more per step, up to min(maxColumns, n)
        for (int maxColumns : {2, 8}) {
            AcceleratorOptions q = o;
            q.maxColumns = maxColumns;
            auto acc = makeAccelerator("IQN-ILS", q);
            Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
            for (int k = 0; k < 6; ++k) {  // converges at step n + 1 = 7; stop before
                const Eigen::VectorXd h = a.A * x + a.b;
                const Eigen::VectorXd next = acc->next(x, h);
                EXPECT_EQ(acc->secantPairs(), std::min(k, std::min<int>(maxColumns, n))) << "step " << k;
                EXPECT_NEAR(acc->lastRelaxation(), (next - x).norm() / (h - x).norm(), 1e-12);
                if (k == 0) {
                    EXPECT_NEAR(acc->lastRelaxation(), 0.4, 1e-14);
                }
                x = next;
            }
        }
    }
    {  // IQN-ILS filter: an iteration confined to one direction (A diagonal,
       // b along e0) has parallel residual differences; the second is dropped.
        Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n);
        A.diagonal() = eigenvalues6();
        Eigen::VectorXd b = Eigen::VectorXd::Zero(n);
        b[0] = 1.0;
        auto acc = makeAccelerator("IQN-ILS", o);
        Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
        for (int k = 0; k < 5; ++k) {
            x = acc->next(x, A * x + b);
            EXPECT_LE(acc->secantPairs(), 1) << "step " << k;
        }
        EXPECT_NEAR(x[0], 1.0 / (1.0 - A(0, 0)), 1e-14);
    }
}
