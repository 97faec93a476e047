// SPDX-License-Identifier: GPL-3.0-or-later
// Kinematics terms with Legendre factors, x^a y^b P_n(2x/Lx - 1) P_m(2y/Ly):
// the derivatives against central differences, the functions against their
// monomial expansions, the energy of a Legendre ansatz equal to the energy of
// the monomial ansatz spanning the same functions (in other coordinates), the
// conditioning they exist for, and the input they refuse.
#include "ExpectInputError.hpp"
#include "core/Error.hpp"
#include "model/ShellEnergyModel.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <random>
#include <vector>

using namespace snapfoam::shell;
using snapfoam::shell::testing::expectInputError;

namespace {

const Planform kPlanform{};  // 0.33 x 0.15 m

// The complete degree-d family: x^2 P_n(2x/Lx - 1) P_m(2y/Ly), n + m <= d - 2,
// m even (and odd when `odd`); the same span as the monomials x^a y^b,
// a >= 2, a + b <= d, b even (odd), of docs/model.md section 7. Degree 3
// also has x^2 y^2 (the paper's three terms).
std::vector<PolynomialTerm> legendreFamily(int d, bool odd = false)
{
    std::vector<PolynomialTerm> t;
    if (d < 4) t.push_back({"p0_2", 2, 0, 0.5, 0, 2});
    for (int deg = 2; deg <= d; ++deg)
        for (int m = 0; m <= deg - 2; ++m) {
            if (m % 2 == 1 && !odd) continue;
            const int n = deg - 2 - m;
            t.push_back({"p" + std::to_string(n) + "_" + std::to_string(m), 2, 0, 0.5, n, m});
        }
    return t;
}

std::vector<PolynomialTerm> monomialFamily(int d, bool odd = false)
{
    std::vector<PolynomialTerm> t;
    if (d < 4) t.push_back({"q2_2", 2, 2, 0.5});
    for (int deg = 2; deg <= d; ++deg)
        for (int b = 0; b <= deg - 2; ++b) {
            if (b % 2 == 1 && !odd) continue;
            const int a = deg - b;
            t.push_back({"q" + std::to_string(a) + "_" + std::to_string(b), a, b,
                         1.0 / std::tgamma(a + 1.0) / (b >= 2 ? std::tgamma(b + 1.0) / 2 : 1.0)});
        }
    return t;
}

// T with w_mono(T p) = w_leg(p) everywhere: least squares on w at enough
// points (both span the same polynomials, so the fit is exact).
Eigen::MatrixXd coordinateMap(const Kinematics& mono, const Kinematics& leg)
{
    std::vector<Eigen::VectorXd> rowsM, rowsL;
    for (int i = 0; i <= 16; ++i)
        for (int k = 0; k <= 12; ++k) {
            const double x = kPlanform.Lx * i / 16.0, y = kPlanform.Ly * (k / 12.0 - 0.5);
            rowsM.push_back(mono.dwdq(x, y));
            rowsL.push_back(leg.dwdq(x, y));
        }
    Eigen::MatrixXd M(rowsM.size(), mono.size()), L(rowsL.size(), leg.size());
    for (std::size_t r = 0; r < rowsM.size(); ++r) M.row(r) = rowsM[r], L.row(r) = rowsL[r];
    const Eigen::MatrixXd T = M.colPivHouseholderQr().solve(L);
    EXPECT_LT((M * T - L).norm(), 1e-12 * L.norm()) << "the two ansaetze do not span the same functions";
    return T;
}

double conditionNumber(const Eigen::MatrixXd& H)
{
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(H);
    return eig.eigenvalues().cwiseAbs().maxCoeff() / eig.eigenvalues().cwiseAbs().minCoeff();
}

}  // namespace

TEST(LegendreKinematics, DerivativesMatchCentralDifferences)
{
    const Kinematics k(legendreFamily(7, true), {}, kPlanform);
    const double h = 1e-5;
    for (auto [x, y] : {std::pair{0.05, 0.03}, {0.2, -0.06}, {0.33, 0.075}, {0.11, 0.0}, {0.0, -0.075}})
        for (int j = 0; j < k.size(); ++j) {
            const auto w = [&](double u, double v) { return k.termAt(j, u, v).w; };
            const TermDerivatives d = k.termAt(j, x, y);
            // P_5(2y/Ly) turns fast: the differences' own error is h^2 w_yyy/6
            const double scale =
                1.0 + std::abs(d.w) + std::abs(d.wx) + std::abs(d.wy) + std::abs(d.wxx) + std::abs(d.wyy);
            EXPECT_NEAR(d.wx, (w(x + h, y) - w(x - h, y)) / (2 * h), 1e-6 * scale) << k.term(j).name;
            EXPECT_NEAR(d.wy, (w(x, y + h) - w(x, y - h)) / (2 * h), 1e-6 * scale) << k.term(j).name;
            EXPECT_NEAR(d.wxx, (w(x + h, y) - 2 * d.w + w(x - h, y)) / (h * h), 1e-4 * scale) << k.term(j).name;
            EXPECT_NEAR(d.wyy, (w(x, y + h) - 2 * d.w + w(x, y - h)) / (h * h), 1e-4 * scale) << k.term(j).name;
            EXPECT_NEAR(d.wxy, (w(x + h, y + h) - w(x + h, y - h) - w(x - h, y + h) + w(x - h, y - h)) / (4 * h * h),
                        1e-4 * scale) << k.term(j).name;
            // derivative(m, n) is the same evaluation as termAt
            EXPECT_EQ(k.derivative(j, 0, 0, x, y), d.w);
            EXPECT_EQ(k.derivative(j, 1, 0, x, y), d.wx);
            EXPECT_EQ(k.derivative(j, 0, 1, x, y), d.wy);
            EXPECT_EQ(k.derivative(j, 2, 0, x, y), d.wxx);
            EXPECT_EQ(k.derivative(j, 0, 2, x, y), d.wyy);
            EXPECT_EQ(k.derivative(j, 1, 1, x, y), d.wxy);
        }
}

TEST(LegendreKinematics, FactorsAreTheLegendrePolynomialsOfTheScaledCoordinates)
{
    const double Lx = kPlanform.Lx, Ly = kPlanform.Ly;
    const Kinematics k({{"a", 2, 0, 0.5, 1, 0}, {"b", 2, 0, 1.0, 0, 2}, {"c", 3, 1, 2.0, 3, 3}}, {}, kPlanform);
    for (auto [x, y] : {std::pair{0.05, 0.03}, {0.2, -0.06}, {0.33, 0.075}}) {
        const double s = 2 * x / Lx - 1, e = 2 * y / Ly;
        EXPECT_NEAR(k.termAt(0, x, y).w, 0.5 * x * x * s, 1e-16);
        EXPECT_NEAR(k.termAt(1, x, y).w, x * x * 0.5 * (3 * e * e - 1), 1e-16);
        EXPECT_NEAR(k.termAt(2, x, y).w, 2.0 * x * x * x * y * 0.5 * (5 * s * s * s - 3 * s) * 0.5 * (5 * e * e * e - 3 * e),
                    1e-16);
    }
    EXPECT_FALSE(k.term(1).oddInY());
    EXPECT_FALSE(k.term(2).oddInY());  // y^1 P_3(eta): even
    EXPECT_TRUE(PolynomialTerm({"t", 2, 0, 1.0, 0, 1}).oddInY());
    // the curvature bound of the surface's panels holds along the centreline
    for (int j = 0; j < k.size(); ++j)
        for (int i = 0; i <= 200; ++i)
            EXPECT_LE(std::abs(k.derivative(j, 2, 0, Lx * i / 200.0, 0.0)), k.centrelineCurvatureBound(j, Lx));
}

// The paper's three functions in Legendre coordinates, and the complete degree
// 5 and 7 families: the energy, its gradient and Hessian are the monomial
// model's at the mapped state (q = T p), to round-off. This is what makes the
// Legendre ansatz the same physics, with better-conditioned coordinates.
TEST(LegendreKinematics, EnergyIsTheMonomialEnergyInOtherCoordinates)
{
    const ShellParameters parameters;
    std::mt19937 rng(11);
    std::normal_distribution<double> N01;
    for (int d : {3, 5, 7}) {
        const Kinematics mono(d == 3 ? Kinematics::paperAnsatz() : Kinematics(monomialFamily(d)));
        const Kinematics leg(legendreFamily(d), {}, kPlanform);
        ASSERT_EQ(mono.size(), leg.size());
        const ShellEnergyModel em(parameters, mono), el(parameters, leg);
        const Eigen::MatrixXd T = coordinateMap(mono, leg);
        // the monomial model's own round-off at q = T p grows with its
        // conditioning (BetterConditionedThanTheMonomials): 1e-10 to degree 5,
        // 1e-8 at degree 7 (measured 1.5e-9)
        const double tol = d <= 5 ? 1e-10 : 1e-8;
        for (int trial = 0; trial < 4; ++trial) {
            // states of the size of the curled shell: curvatures of order 20 1/m
            Eigen::VectorXd p(leg.size());
            for (int i = 0; i < p.size(); ++i) p[i] = 20.0 * N01(rng) / (1 + leg.term(i).xLegendre);
            const Eigen::VectorXd q = T * p;
            const double E = em.total().value(q);
            EXPECT_NEAR(el.total().value(p), E, tol * std::abs(E)) << "degree " << d;
            const Eigen::VectorXd g = T.transpose() * em.total().gradient(q);
            EXPECT_LT((el.total().gradient(p) - g).norm(), tol * g.norm()) << "degree " << d;
            const Eigen::MatrixXd H = T.transpose() * em.total().hessian(q) * T;
            EXPECT_LT((el.total().hessian(p) - H).norm(), tol * H.norm()) << "degree " << d;
        }
    }
}

// What the factors are for: the bending stiffness (the Hessian's constant
// part) in the solvers' scaled coordinates is far better conditioned in the
// Legendre family than in the monomials, and the gap grows with the degree.
TEST(LegendreKinematics, BetterConditionedThanTheMonomials)
{
    const ShellParameters parameters;
    double previousRatio = 1.0;
    for (int d : {6, 9}) {
        const ShellEnergyModel em(parameters, Kinematics(monomialFamily(d)), 4);
        const ShellEnergyModel el(parameters, Kinematics(legendreFamily(d), {}, kPlanform), 4);
        const Eigen::VectorXd zero = Eigen::VectorXd::Zero(em.size());
        const double cm = conditionNumber(em.bending().scaled(em.coordinateScale()).hessian(zero));
        const double cl = conditionNumber(el.bending().scaled(el.coordinateScale()).hessian(zero));
        std::cout << "degree " << d << ": condition of the scaled bending Hessian, monomial " << cm
                  << ", Legendre " << cl << "\n";
        EXPECT_GT(cm / cl, 10.0 * previousRatio) << "degree " << d;
        previousRatio = cm / cl;
    }
}

TEST(LegendreKinematics, RefusesWhatIsNotAUniqueClampedAnsatz)
{
    const std::vector<PolynomialTerm> paper = Kinematics::paperAnsatz().terms();
    // x^2 P_1(2x/Lx - 1) = 2 x^3/Lx - x^2: a combination of q1 and q3
    auto dependent = paper;
    dependent.push_back({"p", 2, 0, 1.0, 1, 0});
    expectInputError([&] { Kinematics(dependent, {}, kPlanform); }, "'p'");
    expectInputError([&] { Kinematics(dependent, {}, kPlanform); }, "linear combination");
    // the same shape twice
    expectInputError([&] { Kinematics({{"a", 2, 0, 1.0, 2, 0}, {"b", 2, 0, 3.0, 2, 0}}, {}, kPlanform); },
                     "'b'");
    // no planform to scale the factor
    expectInputError([] { Kinematics({{"a", 2, 0, 1.0, 2, 0}}); }, "planform");
    // a Legendre factor on the root's monomials
    RootRestraints clamp;
    clamp.rootDisplacementStiffness = 3e7;
    expectInputError([&] { Kinematics({{"a", 0, 2, 1.0, 1, 0}}, clamp, kPlanform); }, "clamped terms only");
    expectInputError([&] { Kinematics({{"a", 2, 0, 1.0, -1, 0}}, {}, kPlanform); }, "Legendre degrees");
    // a model on another planform than the factors' scale
    ShellParameters other;
    other.planform.Lx = 0.4;
    const Kinematics k({{"a", 2, 0, 1.0, 2, 0}}, {}, kPlanform);
    expectInputError([&] { ShellEnergyModel(other, k); }, "Legendre factors are scaled by the planform");
    // monomials alone need no planform, and keep their old checks
    EXPECT_NO_THROW(Kinematics::paperAnsatz());
    expectInputError([] { Kinematics({{"a", 2, 0, 1.0}, {"b", 2, 0, 2.0}}); }, "appears twice");
}
