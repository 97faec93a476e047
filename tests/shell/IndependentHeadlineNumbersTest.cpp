// SPDX-License-Identifier: GPL-3.0-or-later
// The headline numbers (unloaded state, F1, F2) pinned from outside the
// code: nothing here uses the library's energy polynomial, elimination,
// fold solvers or quadrature. Only the input numbers (ShellParameters) and
// the answers under test come from the library.
//
// (a) BruteForceShell: the Foppl-von Karman energy of the paper's ansatz
//     w = q1 x^2/2 + q3 x^3/6 + q4 x^2 y^2/2 evaluated at each q by plain
//     tensor Gauss quadrature (Golub-Welsch nodes) of the bending energy and
//     a fresh Airy Ritz solve in a Chebyshev basis (the code uses Legendre:
//     the same space, so at equal order the same Ritz solution, through
//     different arithmetic). Gradient and Hessian by finite differences of
//     energy values, equilibria by damped Newton from many starts, folds by
//     bisection on the load between "the branch exists" and "it does not".
// (b) The flat-plate limit h1 = h2 = 0: the tip-loaded plate is linear for
//     small loads, q = K^-1 F g with K the bending stiffness of the ansatz in
//     closed form (integrals of monomials over the planform, by hand).
#include "equilibria/LoadSweep.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <vector>

using namespace snapfoam::shell;

namespace {

// Gauss-Legendre nodes and weights on [-1, 1] by Golub-Welsch.
void gaussRule(int n, Eigen::VectorXd& nodes, Eigen::VectorXd& weights)
{
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(n, n);
    for (int k = 1; k < n; ++k) J(k, k - 1) = J(k - 1, k) = k / std::sqrt(4.0 * k * k - 1.0);
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(J);
    nodes = eig.eigenvalues();
    weights = 2.0 * eig.eigenvectors().row(0).transpose().array().square();
}

// (1 - t^2)^2 T_m(t) and two derivatives, m = 0..order (Chebyshev T_m).
void boundaryChebyshev(int order, double t, Eigen::VectorXd& f, Eigen::VectorXd& f1, Eigen::VectorXd& f2)
{
    const int n = order + 1;
    Eigen::VectorXd T(n), dT(n), d2T(n);
    T[0] = 1.0; dT[0] = 0.0; d2T[0] = 0.0;
    if (n > 1) { T[1] = t; dT[1] = 1.0; d2T[1] = 0.0; }
    for (int m = 1; m + 1 < n; ++m) {
        T[m + 1] = 2 * t * T[m] - T[m - 1];
        dT[m + 1] = 2 * T[m] + 2 * t * dT[m] - dT[m - 1];
        d2T[m + 1] = 4 * dT[m] + 2 * t * d2T[m] - d2T[m - 1];
    }
    const double b = (1 - t * t) * (1 - t * t), db = -4 * t * (1 - t * t), d2b = -4 + 12 * t * t;
    f = b * T;
    f1 = db * T + b * dT;
    f2 = d2b * T + 2 * db * dT + b * d2T;
}

class BruteForceShell {
public:
    BruteForceShell(const ShellParameters& p, int airyOrder) : p_(p)
    {
        const double Lx = p.planform.Lx, Ly = p.planform.Ly;
        const int nb = (airyOrder + 1) * (airyOrder + 1);
        // Exact: the Ritz integrand has degree 2 airyOrder + 8 per direction,
        // the load (basis times K) airyOrder + 7, the bending 4.
        const int nq = airyOrder + 6;
        Eigen::VectorXd t, w;
        gaussRule(nq, t, w);
        const double sx = 2.0 / Lx, sy = 2.0 / Ly;
        const Eigen::Matrix3d compliance = p.stiffness.A.inverse();
        Eigen::MatrixXd M = Eigen::MatrixXd::Zero(nb, nb);
        phi_.resize(nq * nq, nb);
        for (int a = 0; a < nq; ++a)
            for (int b = 0; b < nq; ++b) {
                Eigen::VectorXd fx, fx1, fx2, fy, fy1, fy2;
                boundaryChebyshev(airyOrder, t[a], fx, fx1, fx2);
                boundaryChebyshev(airyOrder, t[b], fy, fy1, fy2);
                const int row = a * nq + b;
                Point pt;
                pt.x = 0.5 * Lx * (t[a] + 1.0);
                pt.y = 0.5 * Ly * t[b];
                pt.weight = w[a] * w[b] * 0.25 * Lx * Ly;
                points_.push_back(pt);
                Eigen::Matrix3Xd stress(3, nb);  // (Phi_yy, Phi_xx, -Phi_xy) of each basis function
                for (int m = 0; m <= airyOrder; ++m)
                    for (int n = 0; n <= airyOrder; ++n) {
                        const int i = m * (airyOrder + 1) + n;
                        phi_(row, i) = fx[m] * fy[n];
                        stress(0, i) = sy * sy * fx[m] * fy2[n];
                        stress(1, i) = sx * sx * fx2[m] * fy[n];
                        stress(2, i) = -sx * sy * fx1[m] * fy1[n];
                    }
                M += pt.weight * stress.transpose() * compliance * stress;
            }
        const Eigen::LLT<Eigen::MatrixXd> ritz(M);
        EXPECT_EQ(ritz.info(), Eigen::Success);
        // K - K0 of the ansatz, by hand: w_xx = q1 + q3 x + q4 y^2, w_yy = q4 x^2,
        // w_xy = 2 q4 x y and the natural h_xx = 0, h_yy = h1 + s x, h_xy = s y give
        //   K - K0 = q1 q4 x^2 + q3 q4 x^3 - 3 q4^2 x^2 y^2 + s^2 y^2,
        // so the Ritz load b(q) = sum_k m_k(q) B_k with monomials m = (q1 q4, q3 q4, q4^2, 1)
        // and U_m = 1/2 b.M^-1.b = 1/2 m.G.m with G_kl = B_k.M^-1.B_l.
        const double slope = (p.natural.h2 - p.natural.h1) / Lx;
        Eigen::MatrixXd B = Eigen::MatrixXd::Zero(nb, 4);
        for (std::size_t k = 0; k < points_.size(); ++k) {
            const double x = points_[k].x, y = points_[k].y, w = points_[k].weight;
            const Eigen::Vector4d source(x * x, x * x * x, -3 * x * x * y * y, slope * slope * y * y);
            B += w * phi_.row(static_cast<Eigen::Index>(k)).transpose() * source.transpose();
        }
        gram_ = B.transpose() * ritz.solve(B);
    }

    double energy(const Eigen::Vector3d& q) const
    {
        const double Lx = p_.planform.Lx;
        const Eigen::Matrix3d& D = p_.stiffness.D;
        const double h1 = p_.natural.h1, slope = (p_.natural.h2 - p_.natural.h1) / Lx;
        double bending = 0.0;
        for (const auto& pt : points_) {
            const double x = pt.x, y = pt.y;
            const double wxx = q[0] + q[1] * x + q[2] * y * y, wyy = q[2] * x * x, wxy = 2 * q[2] * x * y;
            const double hxx = 0.0, hyy = h1 + slope * x, hxy = slope * y;
            const Eigen::Vector3d kappa(wxx - hxx, wyy - hyy, 2 * (wxy - hxy));
            bending += 0.5 * pt.weight * kappa.dot(D * kappa);
        }
        const Eigen::Vector4d m(q[0] * q[2], q[1] * q[2], q[2] * q[2], 1.0);
        return bending + 0.5 * m.dot(gram_ * m);
    }

    // The energy is a quartic in q (K is quadratic in q): the five-point
    // stencil is exact for it, so only rounding (eps E / h) remains.
    Eigen::Vector3d gradient(const Eigen::Vector3d& q) const
    {
        Eigen::Vector3d g;
        for (int j = 0; j < 3; ++j) {
            const double h = step(j);
            auto at = [&](double s) { Eigen::Vector3d r = q; r[j] += s * h; return energy(r); };
            g[j] = (at(-2) - 8 * at(-1) + 8 * at(1) - at(2)) / (12 * h);
        }
        return g;
    }
    // The same stencil on the (cubic) gradient: exact as well. An inexact
    // Hessian would do for Newton's rate, but not next to a fold, where the
    // smallest eigenvalue is what decides whether Newton converges at all.
    Eigen::Matrix3d hessian(const Eigen::Vector3d& q) const
    {
        Eigen::Matrix3d H;
        for (int j = 0; j < 3; ++j) {
            const double h = step(j);
            auto at = [&](double s) { Eigen::Vector3d r = q; r[j] += s * h; return gradient(r); };
            H.col(j) = (at(-2) - 8 * at(-1) + 8 * at(1) - at(2)) / (12 * h);
        }
        return 0.5 * (H + H.transpose());
    }
    // Natural size of each coordinate: 1 / (largest slope it gives).
    double scale(int j) const
    {
        const double Lx = p_.planform.Lx, b = 0.5 * p_.planform.Ly;
        const double slope[3] = {Lx, Lx * Lx / 2, Lx * b * b};
        return 1.0 / slope[j];
    }
    // Tip load direction: -dw(Lx, 0)/dq.
    Eigen::Vector3d tip() const
    {
        const double Lx = p_.planform.Lx;
        return {-Lx * Lx / 2, -Lx * Lx * Lx / 6, 0.0};
    }

private:
    double step(int j) const { return 0.05 * scale(j); }
    struct Point { double x, y, weight; };
    ShellParameters p_;
    std::vector<Point> points_;
    Eigen::MatrixXd phi_;
    Eigen::Matrix4d gram_;
};

struct Solution {
    bool converged = false;
    Eigen::Vector3d q;
    double det = 0, smallest = 0;
};

// Damped Newton on grad E = F tip from q0; steps limited to `maxStep` in
// scaled coordinates, at most `reach` away from q0 (so it cannot wander to
// another branch and call that a solution).
Solution newton(const BruteForceShell& s, double F, Eigen::Vector3d q, double maxStep, double reach)
{
    const Eigen::Vector3d scale(s.scale(0), s.scale(1), s.scale(2));
    const Eigen::Vector3d q0 = q;
    Solution out;
    for (int it = 0; it < 100; ++it) {
        const Eigen::Vector3d R = s.gradient(q) - F * s.tip();
        const Eigen::Matrix3d H = s.hessian(q);
        // Residual in scaled units (J): tolerance far above the FD rounding (~1e-13).
        if (R.cwiseProduct(scale).norm() < 1e-10 * std::max(1.0, (F * s.tip()).cwiseProduct(scale).norm())) {
            out.converged = (q - q0).cwiseQuotient(scale).norm() <= reach;
            out.q = q;
            const Eigen::Matrix3d Hs = scale.asDiagonal() * H * scale.asDiagonal();
            out.det = Hs.determinant();
            out.smallest = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(Hs).eigenvalues()[0];
            return out;
        }
        Eigen::Vector3d dx = -(scale.asDiagonal() * H * scale.asDiagonal()).fullPivLu().solve(R.cwiseProduct(scale));
        if (!dx.allFinite()) return out;
        if (dx.norm() > maxStep) dx *= maxStep / dx.norm();
        q += dx.cwiseProduct(scale);
        if ((q - q0).cwiseQuotient(scale).norm() > reach) return out;
    }
    return out;
}

// Stable equilibria at load F from a grid of starts.
std::vector<Eigen::Vector3d> stableEquilibria(const BruteForceShell& s, double F)
{
    std::vector<Eigen::Vector3d> found;
    const Eigen::Vector3d scale(s.scale(0), s.scale(1), s.scale(2));
    for (double a : {-4.0, -1.5, 1.5, 4.0})
        for (double b : {-4.0, -1.5, 1.5, 4.0})
            for (double c : {-0.06, 0.0, 0.06}) {
                const Solution r = newton(s, F, Eigen::Vector3d(a, b, c).cwiseProduct(scale), 0.2, 1e9);
                if (!r.converged || !(r.smallest > 0)) continue;
                bool known = false;
                for (const auto& f : found) known = known || (f - r.q).cwiseQuotient(scale).norm() < 1e-6;
                if (!known) found.push_back(r.q);
            }
    return found;
}

// The load where the branch through (F0, q0) ends, followed in the direction
// of dF: march while the stable branch continues, then bisect on "a solution
// near the last one exists" (monotone in F: the pair of solutions meeting at
// the fold exists on one side only).
double foldLoad(const BruteForceShell& s, double F0, Eigen::Vector3d q0, double dF)
{
    double lo = F0, hi = F0;
    Eigen::Vector3d qLo = q0;
    for (int k = 0; k < 200; ++k) {
        const Solution r = newton(s, lo + dF, qLo, 0.1, 0.5);
        if (!r.converged || !(r.smallest > 0)) { hi = lo + dF; break; }
        lo += dF;
        qLo = r.q;
    }
    EXPECT_NE(lo, hi) << "the branch did not end";
    while (std::abs(hi - lo) > 1e-10 * std::abs(lo)) {
        const double mid = 0.5 * (lo + hi);
        const Solution r = newton(s, mid, qLo, 0.1, 0.5);
        if (r.converged) { lo = mid; qLo = r.q; } else hi = mid;
    }
    return 0.5 * (lo + hi);
}

// Measured agreement, in the XML report (--gtest_output=xml).
void record(const char* name, double value)
{
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3e", value);
    ::testing::Test::RecordProperty(name, buf);
}

}  // namespace

TEST(IndependentHeadlineNumbers, UnloadedStateAndFoldsFromABruteForceEnergy)
{
    const ShellParameters p = ShellParameters::paper();  // = cases/aileron/constant/shellProperties
    const BruteForceShell brute(p, 8);
    const ShellEnergyModel model(p, Kinematics::paperAnsatz(), 8);
    const Eigen::Vector3d scale(brute.scale(0), brute.scale(1), brute.scale(2));

    // The energies agree pointwise (same Ritz space, different bases and
    // quadrature): a direct check before any solver is involved.
    for (const Eigen::Vector3d& q : {Eigen::Vector3d(13.3, -39.3, -10.4), Eigen::Vector3d(-2.3, 4.4, 28.3)})
        EXPECT_NEAR(brute.energy(q), model.total().value(q), 1e-10 * std::abs(brute.energy(q)));

    const std::vector<Eigen::Vector3d> unloaded = stableEquilibria(brute, 0.0);
    ASSERT_EQ(unloaded.size(), 1u) << "the unloaded clamped shell is monostable";
    const BistabilityThresholds t
        = findBistabilityThresholds(model, EquilibriumFinder(model), shallowTipLoadDirection(model), 60, 301);
    ASSERT_TRUE(t.snapThrough && t.snapBack);
    // Newton stops at a scaled residual of 1e-10 with a Hessian of O(1):
    // the state is good to ~1e-10 in scaled coordinates.
    EXPECT_LT((unloaded[0] - t.unloaded.q).cwiseQuotient(scale).norm(), 1e-8);
    record("unloadedScaledDifference", (unloaded[0] - t.unloaded.q).cwiseQuotient(scale).norm());

    // F2: the curled branch from the unloaded state ends. The bisection
    // stops at 1e-10 relative; near the fold the residual test of the
    // existence predicate (1e-10, scaled) shifts the end by less than that
    // times |dR/dF| ~ O(1): 1e-8 relative is a safe bound.
    const double F2 = foldLoad(brute, 0.0, unloaded[0], 0.5);
    EXPECT_NEAR(t.snapThrough->load, F2, 1e-8 * F2);
    record("F2bruteForce", F2);
    record("F2relativeDifference", std::abs(t.snapThrough->load - F2) / F2);
    // F1: the opened branch, from its only stable state at 40 N, unloaded.
    const std::vector<Eigen::Vector3d> opened = stableEquilibria(brute, 40.0);
    ASSERT_EQ(opened.size(), 1u);
    const double F1 = foldLoad(brute, 40.0, opened[0], -0.5);
    EXPECT_NEAR(t.snapBack->load, F1, 1e-8 * F1);
    record("F1bruteForce", F1);
    record("F1relativeDifference", std::abs(t.snapBack->load - F1) / F1);
    EXPECT_LT(F1, F2);
}

TEST(IndependentHeadlineNumbers, DiscretisationOfTheAiryFunctionMovesTheUnloadedStateLittle)
{
    // Brute force at Airy order 14 against the code at its default order 8:
    // the Ritz error, not an implementation difference. Measured 1.5e-5 in
    // scaled coordinates (1.5e-5 rad of tip rotation): 1e-4 is a bound on
    // the discretisation error of the default order, not a rounding margin.
    const ShellParameters p = ShellParameters::paper();
    const BruteForceShell brute(p, 14);
    const ShellEnergyModel model(p, Kinematics::paperAnsatz(), 8);
    const Eigen::Vector3d scale(brute.scale(0), brute.scale(1), brute.scale(2));
    const Eigen::VectorXd code = EquilibriumFinder(model).solve(Eigen::VectorXd::Zero(3)).equilibria[0].q;
    const Solution r = newton(brute, 0.0, code, 0.2, 1.0);
    ASSERT_TRUE(r.converged);
    ASSERT_GT(r.smallest, 0.0);
    const double difference = (r.q - code).cwiseQuotient(scale).norm();
    record("unloadedOrder14VsOrder8Scaled", difference);
    EXPECT_LT(difference, 1e-4);
}

TEST(IndependentHeadlineNumbers, FlatPlateUnderASmallTipLoadIsTheClosedFormLinearSolution)
{
    ShellParameters p = ShellParameters::paper();
    p.natural.h1 = 0.0;  // flat natural shape: no pre-stress, no membrane energy at q = 0
    p.natural.h2 = 0.0;
    const ShellEnergyModel model(p, Kinematics::paperAnsatz());
    const double L = p.planform.Lx, b = 0.5 * p.planform.Ly;
    const Eigen::Matrix3d& D = p.stiffness.D;
    // I(m, n) = integral of x^m y^n over [0, L] x [-b, b] (n even).
    auto I = [&](int m, int n) { return std::pow(L, m + 1) / (m + 1) * 2 * std::pow(b, n + 1) / (n + 1); };
    // Curvatures (w_xx, w_yy, 2 w_xy): q1 -> (1, 0, 0), q3 -> (x, 0, 0), q4 -> (y^2, x^2, 4xy).
    const double D11 = D(0, 0), D12 = D(0, 1), D22 = D(1, 1), D66 = D(2, 2);
    Eigen::Matrix3d K;
    K(0, 0) = D11 * I(0, 0);
    K(0, 1) = D11 * I(1, 0);
    K(1, 1) = D11 * I(2, 0);
    K(0, 2) = D11 * I(0, 2) + D12 * I(2, 0);
    K(1, 2) = D11 * I(1, 2) + D12 * I(3, 0);
    K(2, 2) = D11 * I(0, 4) + 2 * D12 * I(2, 2) + D22 * I(4, 0) + 16 * D66 * I(2, 2);
    K(1, 0) = K(0, 1);
    K(2, 0) = K(0, 2);
    K(2, 1) = K(1, 2);
    // The code's Hessian at the flat state is exactly this stiffness.
    const Eigen::Matrix3d H = model.total().hessian(Eigen::Vector3d::Zero());
    EXPECT_LT((H - K).norm(), 1e-12 * K.norm());

    // At F = 1e-6 N the tip deflection is ~5e-9 m; the membrane term the
    // linear solution leaves out is of relative size (A11/D11) w^2 ~ 3e-10.
    const double F = 1e-6;
    const Eigen::Vector3d g(-L * L / 2, -L * L * L / 6, 0.0);
    const Eigen::Vector3d linear = K.ldlt().solve(F * g);
    const EquilibriumSet set = EquilibriumFinder(model).solve(F * g);
    ASSERT_EQ(set.equilibria.size(), 1u);
    const Eigen::VectorXd q = set.equilibria[0].q;
    EXPECT_LT((q - linear).norm(), 1e-7 * linear.norm()) << q.transpose() << " vs " << linear.transpose();
}
