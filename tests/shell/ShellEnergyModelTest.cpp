// SPDX-License-Identifier: GPL-3.0-or-later
// The energy coefficients against independent closed forms, the membrane
// sum-of-squares against a direct Ritz solve, and convergence with order.
#include "numerics/GaussLegendre.hpp"
#include "model/ShellEnergyModel.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace snapfoam::shell;

namespace {
const double Lx = 0.33, Ly = 0.15, h1 = 1.0 / 0.064;
}

TEST(GaussLegendre, IntegratesPolynomialsExactly)
{
    const QuadratureRule r = gaussLegendre(5, 0.0, 2.0);
    double s = 0;
    for (std::size_t i = 0; i < r.points.size(); ++i) s += r.weights[i] * std::pow(r.points[i], 9);
    EXPECT_NEAR(s, std::pow(2.0, 10) / 10.0, 1e-11);
}

TEST(ShellEnergy, BendingCoefficientsMatchClosedForms)
{
    // Bending energy 1/2 int kappa.D.kappa: hand-integrated coefficients of the
    // paper ansatz (w_xx = q1 + q3 x + q4 y^2, w_yy = q4 x^2, w_xy = 2 q4 x y).
    const ShellParameters p = ShellParameters::paper();
    const ShellEnergyModel model(p, Kinematics::paperAnsatz());
    const auto& b = model.bending();
    const double D11 = 3.82, nu = 0.851, gamma = 0.858;
    const double A = Lx * Ly;
    // q1^2: 1/2 D11 Lx Ly  -> coefficient of q1^2 in the energy.
    EXPECT_NEAR(0.5 * b.quadratic(0, 0), 0.5 * D11 * A, 1e-12);
    // q1 q3: D11 int x = D11 Lx^2/2 Ly.
    EXPECT_NEAR(b.quadratic(0, 1), D11 * Lx * Lx / 2 * Ly, 1e-12);
    // q3^2: 1/2 D11 Lx^3/3 Ly.
    EXPECT_NEAR(0.5 * b.quadratic(1, 1), 0.5 * D11 * std::pow(Lx, 3) / 3 * Ly, 1e-12);
    // q4^2: 1/2 int [D11 y^4 + 2 D12 x^2 y^2 + D22 x^4 + D66 (4 x y)^2].
    const double iy4 = std::pow(Ly, 5) / 80, iy2 = std::pow(Ly, 3) / 12;
    const double q44 = 0.5 * D11 * (Lx * iy4 + 2 * nu * std::pow(Lx, 3) / 3 * iy2 + std::pow(Lx, 5) / 5 * Ly
                                    + gamma * 16 * std::pow(Lx, 3) / 3 * iy2);
    EXPECT_NEAR(0.5 * b.quadratic(2, 2), q44, 1e-12 * q44);
    // Linear term in q1: - int D12 h_yy = -D11 nu h1 Lx Ly / 2 (h_yy = h1 (1 - x/Lx)).
    EXPECT_NEAR(b.linear(0), -D11 * nu * h1 * Lx * Ly / 2, 1e-12);
    // Constant: 1/2 int [D22 h_yy^2 + D66 (2 h_xy)^2], h_xy = -h1 y / Lx.
    const double c = 0.5 * D11 * (h1 * h1 * Lx / 3 * Ly + gamma * 4 * h1 * h1 / (Lx * Lx) * Lx * iy2);
    EXPECT_NEAR(b.constant(), c, 1e-12 * c);
}

TEST(ShellEnergy, MembranePolynomialEqualsDirectRitzSolve)
{
    const ShellEnergyModel model(ShellParameters::paper(), Kinematics::paperAnsatz(), 8);
    for (const Eigen::Vector3d& q : {Eigen::Vector3d(13.3, -39.3, -10.4), Eigen::Vector3d(-2, 5, 28),
                                    Eigen::Vector3d(0, 0, 0)}) {
        const double direct = model.membraneEnergyBySolve(q);
        EXPECT_NEAR(model.membrane().value(q), direct, 1e-9 * std::abs(direct) + 1e-14);
    }
}

TEST(ShellEnergy, NoMembraneEnergyWhenGaussianCurvatureIsUnchanged)
{
    // A cylindrical natural shape (h2 = h1, K0 = 0) bent cylindrically
    // (q4 = 0, K = 0) stores no membrane energy, and the bending minimum is
    // then at w_xx = nu h1 (D12/D11): q1 = nu h1, q3 = 0.
    ShellParameters p = ShellParameters::paper();
    p.natural.h2 = p.natural.h1;
    const ShellEnergyModel model(p, Kinematics::paperAnsatz());
    const Eigen::Vector3d q(0.851 * h1, 0.0, 0.0);
    EXPECT_NEAR(model.membrane().value(q), 0.0, 1e-14);
    const Eigen::VectorXd g = model.total().gradient(q);
    EXPECT_NEAR(g[0], 0.0, 1e-9);
    EXPECT_NEAR(g[1], 0.0, 1e-9);
}

TEST(ShellEnergy, MembraneEnergyConvergesWithAiryOrder)
{
    const Eigen::Vector3d q(13.3, -39.3, -10.4);
    std::vector<double> U;
    for (int order : {2, 4, 6, 8, 10, 12, 14})
        U.push_back(ShellEnergyModel(ShellParameters::paper(), Kinematics::paperAnsatz(), order)
                        .membraneEnergyBySolve(q));
    const double reference = ShellEnergyModel(ShellParameters::paper(), Kinematics::paperAnsatz(), 20)
                                 .membraneEnergyBySolve(q);
    // Ritz on the complementary energy: the membrane energy increases with
    // the basis and the error falls steadily.
    for (std::size_t i = 1; i < U.size(); ++i) {
        EXPECT_GE(U[i], U[i - 1] * (1 - 1e-12)) << "order index " << i;
        EXPECT_LT(std::abs(U[i] - reference), std::abs(U[i - 1] - reference)) << "order index " << i;
    }
    EXPECT_LT(std::abs(U.back() - reference) / reference, 1e-4);
    EXPECT_GT(std::abs(U.front() - reference) / reference, 1e-3);  // order 2 really is coarse
}

TEST(ShellEnergy, AiryFunctionSatisfiesCompatibilityWeaklyForAFunctionOutsideTheBasis)
{
    // Galerkin residual int t(psi).A^-1.t(Phi) + int psi (K - K0) for a test
    // function psi not in the basis: it vanishes only for the true solution,
    // so it must shrink as the order grows (and a sign error would not).
    const Eigen::Vector3d q(13.3, -39.3, -10.4);
    auto residual = [&](int order) {
        const ShellEnergyModel model(ShellParameters::paper(), Kinematics::paperAnsatz(), order);
        const Eigen::Matrix3d a = model.parameters().stiffness.A.inverse();
        auto psi = [](double x, double y) {
            const double xi = 2 * x / Lx - 1, eta = 2 * y / Ly;
            return std::pow(1 - xi * xi, 2) * std::pow(1 - eta * eta, 2) * std::exp(xi) * std::cos(eta);
        };
        const QuadratureRule rx = gaussLegendre(30, 0, Lx), ry = gaussLegendre(30, -Ly / 2, Ly / 2);
        double r = 0, scale = 0;
        const double h = 1e-4;
        for (std::size_t i = 0; i < rx.points.size(); ++i)
            for (std::size_t j = 0; j < ry.points.size(); ++j) {
                const double x = rx.points[i], y = ry.points[j], w = rx.weights[i] * ry.weights[j];
                const double pxx = (psi(x + h, y) - 2 * psi(x, y) + psi(x - h, y)) / (h * h);
                const double pyy = (psi(x, y + h) - 2 * psi(x, y) + psi(x, y - h)) / (h * h);
                const double pxy = (psi(x + h, y + h) - psi(x + h, y - h) - psi(x - h, y + h) + psi(x - h, y - h))
                                   / (4 * h * h);
                const Eigen::Vector3d tpsi(pyy, pxx, -pxy);
                const Eigen::Vector3d t = model.membraneStress(q, x, y);
                const double source = psi(x, y) * model.gaussianCurvatureChange(q, x, y);
                r += w * (tpsi.dot(a * t) + source);
                scale += w * std::abs(source);
            }
        return std::abs(r) / scale;
    };
    const double r4 = residual(4), r10 = residual(10);
    EXPECT_LT(r10, 0.2 * r4);
    EXPECT_LT(r10, 1e-3);
}
