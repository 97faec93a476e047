// SPDX-License-Identifier: GPL-3.0-or-later
// Exact derivatives of the quartic energy against finite differences, on a
// random polynomial and on the shell's own energy.
#include "model/EnergyPolynomial.hpp"
#include "model/ShellEnergyModel.hpp"

#include <gtest/gtest.h>

#include <random>
#include <sstream>

using namespace snapfoam::shell;

namespace {

EnergyPolynomial randomQuartic(int n, unsigned seed)
{
    std::mt19937 rng(seed);
    std::normal_distribution<double> N01;
    EnergyPolynomial p(n);
    Eigen::MatrixXd M(n, n);
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) M(i, j) = N01(rng);
    p.addQuadraticForm(M * M.transpose());
    Eigen::VectorXd a(n);
    for (int i = 0; i < n; ++i) a[i] = N01(rng);
    p.addLinear(a);
    for (int m = 0; m < 4; ++m) {
        Eigen::MatrixXd R(n, n);
        for (int i = 0; i < n; ++i)
            for (int j = 0; j < n; ++j) R(i, j) = N01(rng);
        p.addHalfSquareOfQuadratic(N01(rng), 0.5 * (R + R.transpose()));
    }
    return p;
}

// Central differences of the value, gradient and Hessian.
void expectDerivativesMatchFiniteDifferences(const EnergyPolynomial& p, const Eigen::VectorXd& q, double h,
                                             double tol)
{
    const int n = p.size();
    const Eigen::VectorXd g = p.gradient(q);
    const Eigen::MatrixXd H = p.hessian(q);
    for (int k = 0; k < n; ++k) {
        Eigen::VectorXd e = Eigen::VectorXd::Zero(n);
        e[k] = h;
        const double dE = (p.value(q + e) - p.value(q - e)) / (2 * h);
        EXPECT_NEAR(g[k], dE, tol * (1 + std::abs(g[k]))) << "gradient component " << k;
        const Eigen::VectorXd dg = (p.gradient(q + e) - p.gradient(q - e)) / (2 * h);
        for (int i = 0; i < n; ++i) EXPECT_NEAR(H(i, k), dg[i], tol * (1 + H.col(k).norm())) << "Hessian " << i << k;
    }
}

}  // namespace

TEST(EnergyPolynomial, RandomQuarticDerivativesMatchFiniteDifferences)
{
    for (int n : {1, 3, 5}) {
        const EnergyPolynomial p = randomQuartic(n, 7u + static_cast<unsigned>(n));
        Eigen::VectorXd q = Eigen::VectorXd::LinSpaced(n, -0.7, 0.9);
        expectDerivativesMatchFiniteDifferences(p, q, 1e-5, 1e-7);
    }
}

TEST(EnergyPolynomial, ThirdDerivativeMatchesFiniteDifferenceOfHessian)
{
    const EnergyPolynomial p = randomQuartic(4, 3u);
    const Eigen::VectorXd q = Eigen::VectorXd::LinSpaced(4, -0.5, 0.8);
    const Eigen::VectorXd v = Eigen::VectorXd::LinSpaced(4, 1.0, -2.0);
    const Eigen::MatrixXd T = p.hessianDirectionalDerivative(q, v);
    const double h = 1e-5;
    for (int k = 0; k < 4; ++k) {
        Eigen::VectorXd e = Eigen::VectorXd::Zero(4);
        e[k] = h;
        const Eigen::VectorXd d = (p.hessian(q + e) * v - p.hessian(q - e) * v) / (2 * h);
        for (int i = 0; i < 4; ++i) EXPECT_NEAR(T(i, k), d[i], 1e-6 * (1 + d.norm()));
    }
}

TEST(EnergyPolynomial, MonomialsReproduceTheValue)
{
    const EnergyPolynomial p = randomQuartic(3, 11u);
    const Eigen::Vector3d q(0.3, -1.2, 0.7);
    double sum = 0;
    for (const auto& m : p.monomials(0.0)) {
        double term = m.coefficient;
        for (std::size_t j = 0; j < m.powers.size(); ++j) term *= std::pow(q[static_cast<Eigen::Index>(j)], m.powers[j]);
        sum += term;
    }
    EXPECT_NEAR(sum, p.value(q), 1e-12 * (1 + std::abs(sum)));
    std::ostringstream os;
    p.print(os, {"a", "b", "c"});
    EXPECT_NE(os.str().find("a^2 b^2"), std::string::npos) << os.str();
}

TEST(EnergyPolynomial, ScaledPolynomialIsTheSameFunction)
{
    const EnergyPolynomial p = randomQuartic(3, 5u);
    const Eigen::Vector3d s(2.0, 0.1, 30.0), qs(0.4, -0.2, 0.05);
    const EnergyPolynomial ps = p.scaled(s);
    EXPECT_NEAR(ps.value(qs), p.value(qs.cwiseProduct(s)), 1e-12 * std::abs(p.value(qs.cwiseProduct(s))));
}

TEST(ShellEnergy, GradientAndHessianMatchFiniteDifferencesAtCurledAndFlatStates)
{
    const ShellEnergyModel model(ShellParameters::paper(), Kinematics::paperAnsatz());
    const Eigen::VectorXd scale = model.coordinateScale();
    const EnergyPolynomial scaled = model.total().scaled(scale);
    for (const Eigen::Vector3d& q : {Eigen::Vector3d(13.3, -39.3, -10.4), Eigen::Vector3d(0.1, 0.2, 0.3),
                                    Eigen::Vector3d(-5.0, 30.0, 40.0)})
        expectDerivativesMatchFiniteDifferences(scaled, q.cwiseQuotient(scale), 1e-5, 1e-6);
}
