// SPDX-License-Identifier: GPL-3.0-or-later
// Hard cases of the shell core (issue 11), each checked against something
// independent of the path under test: a closed form (the flat plate), the
// other threshold path (the dense sweep), the homotopy (every equilibrium),
// the exhaustive elimination, or a clear InputError/ConvergenceError naming
// the reason. Loads within 1e-6 of a fold, 10 F2 and negative loads for the
// all-equilibria solver are in HomotopyTest.cpp.
#include "ExpectInputError.hpp"
#include "equilibria/LoadSweep.hpp"
#include "equilibria/LocalMinimiser.hpp"
#include "homotopy/AllEquilibria.hpp"
#include "model/EnergyPolynomial.hpp"
#include "model/ShellEnergyModel.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <string>

using namespace snapfoam::shell;
using snapfoam::shell::testing::expectInputError;

namespace {

EnergyPolynomial randomQuartic(int n, unsigned seed)
{
    std::mt19937 rng(seed);
    std::normal_distribution<double> N01;
    EnergyPolynomial p(n);
    Eigen::MatrixXd M = Eigen::MatrixXd::NullaryExpr(n, n, [&] { return N01(rng); });
    p.addQuadraticForm(M * M.transpose());
    p.addLinear(Eigen::VectorXd::NullaryExpr(n, [&] { return N01(rng); }));
    for (int m = 0; m < 3; ++m) {
        Eigen::MatrixXd R = Eigen::MatrixXd::NullaryExpr(n, n, [&] { return N01(rng); });
        // Some exact zeros, as in the shell's energy (the packed form skips them).
        for (int i = 0; i < n; ++i) R(i, (i * 7 + m) % n) = 0.0;
        p.addHalfSquareOfQuadratic(N01(rng), 0.5 * (R + R.transpose()));
    }
    return p;
}

// E, g, H straight from the dense tensors (the definition in the header).
// With `magnitudes`, the same sums of the terms' absolute values (every
// coefficient and coordinate taken positive): the scale of the round-off.
void denseDefinition(const EnergyPolynomial& p, const Eigen::VectorXd& qIn, double& e, Eigen::VectorXd& g,
                     Eigen::MatrixXd& H, bool magnitudes = false)
{
    const int n = p.size();
    const auto term = [&](double v) { return magnitudes ? std::abs(v) : v; };
    const Eigen::VectorXd q = magnitudes ? Eigen::VectorXd(qIn.cwiseAbs()) : qIn;
    e = term(p.constant());
    g = Eigen::VectorXd::Zero(n);
    H = Eigen::MatrixXd::Zero(n, n);
    for (int i = 0; i < n; ++i) {
        e += term(p.linear(i)) * q[i];
        g[i] += term(p.linear(i));
        for (int j = 0; j < n; ++j) {
            e += 0.5 * term(p.quadratic(i, j)) * q[i] * q[j];
            g[i] += term(p.quadratic(i, j)) * q[j];
            H(i, j) += term(p.quadratic(i, j));
            for (int k = 0; k < n; ++k)
                for (int l = 0; l < n; ++l) {
                    const double c = term(p.quartic(i, j, k, l));
                    e += c * q[i] * q[j] * q[k] * q[l] / 24.0;
                    g[i] += c * q[j] * q[k] * q[l] / 6.0;
                    H(i, j) += 0.5 * c * q[k] * q[l];
                }
        }
    }
}

// The stable equilibrium of `set` nearest q (scaled distance), or null.
const Equilibrium* nearestStable(const std::vector<Equilibrium>& set, const Eigen::VectorXd& q,
                                 const Eigen::VectorXd& scale)
{
    const Equilibrium* best = nullptr;
    for (const auto& e : set)
        if (e.stable && (!best || (e.q - q).cwiseQuotient(scale).norm() < (best->q - q).cwiseQuotient(scale).norm()))
            best = &e;
    return best;
}

double scaledDistance(const Eigen::VectorXd& a, const Eigen::VectorXd& b, const Eigen::VectorXd& scale)
{
    return (a - b).cwiseQuotient(scale).norm() / (1.0 + b.cwiseQuotient(scale).norm());
}

struct BothPaths {
    BistabilityThresholds fast, dense;
};

BothPaths thresholdsBothWays(const ShellEnergyModel& model, double maxLoad)
{
    const EquilibriumFinder finder(model);
    const Eigen::VectorXd tip = shallowTipLoadDirection(model);
    return {locateBistabilityThresholds(model, finder, tip, maxLoad),
            findBistabilityThresholds(model, finder, tip, maxLoad, 601)};
}

void expectSameThresholds(const BothPaths& t, double tolerance)
{
    ASSERT_EQ(t.fast.snapThrough.has_value(), t.dense.snapThrough.has_value()) << t.fast.note << " | " << t.dense.note;
    ASSERT_EQ(t.fast.snapBack.has_value(), t.dense.snapBack.has_value()) << t.fast.note << " | " << t.dense.note;
    if (t.fast.snapThrough) {
        EXPECT_NEAR(t.fast.snapThrough->load, t.dense.snapThrough->load, tolerance);
    }
    if (t.fast.snapBack) {
        EXPECT_NEAR(t.fast.snapBack->load, t.dense.snapBack->load, tolerance);
    }
    EXPECT_EQ(t.fast.unloadedStableCount, t.dense.unloadedStableCount);
    EXPECT_EQ(t.fast.note, t.dense.note);
}

ShellParameters planformWithRatio(double LxOverLy)
{
    ShellParameters p = ShellParameters::paper();
    const double area = p.planform.Lx * p.planform.Ly;
    p.planform.Lx = std::sqrt(area * LxOverLy);
    p.planform.Ly = std::sqrt(area / LxOverLy);
    return p;
}

}  // namespace

// The packed evaluation (fixed-size code to 8 coordinates, compressed
// non-zeros above, heap scratch above 32) against the tensors' definition.
TEST(HardCases, PackedEvaluationEqualsTheDenseDefinitionAtEverySize)
{
    for (int n : {1, 2, 3, 8, 9, 12, 33}) {
        const EnergyPolynomial p = randomQuartic(n, 100u + static_cast<unsigned>(n));
        const Eigen::VectorXd q = Eigen::VectorXd::LinSpaced(n, -0.8, 0.6);
        double e, eRef;
        Eigen::VectorXd g(n), gRef;
        Eigen::MatrixXd H(n, n), HRef;
        p.evaluate(q, e, g, H);
        denseDefinition(p, q, eRef, gRef, HRef);
        EXPECT_NEAR(e, eRef, 1e-12 * (1.0 + std::abs(eRef))) << "n = " << n;
        EXPECT_LE((g - gRef).norm(), 1e-12 * (1.0 + gRef.norm())) << "n = " << n;
        EXPECT_LE((H - HRef).norm(), 1e-12 * (1.0 + HRef.norm())) << "n = " << n;
        EXPECT_EQ((H - H.transpose()).norm(), 0.0) << "n = " << n;
        // Into a block of a larger matrix (outer stride != n).
        Eigen::MatrixXd big = Eigen::MatrixXd::Constant(n + 3, n + 2, 7.0);
        Eigen::VectorXd gb(n);
        p.evaluate(q, e, gb, big.block(1, 1, n, n));
        EXPECT_EQ((big.block(1, 1, n, n) - H).norm(), 0.0) << "n = " << n;
        EXPECT_EQ(big(0, 0), 7.0);
        EXPECT_EQ(big(n + 2, n + 1), 7.0);
    }
}

// N = 3 without cubic terms (the paper's shell) has its own kernel; it must
// be the definition up to round-off, entry by entry: within (m + 32) eps of
// the sum of the absolute values of the m terms of the dense definition (the
// first-order bound of summing m terms, 5 roundings in each term's product,
// and fewer than 27 along the kernel's path, whose partial sums are bounded
// by the same magnitudes). The test above allows 1e-12 (1 + |value|), which
// is loose for small entries and says nothing at an equilibrium, where the
// gradient's terms cancel (the shell's unloaded state below).
TEST(HardCases, ThreeCoordinateKernelIsTheDenseDefinitionToRoundOff)
{
    const ShellEnergyModel model(ShellParameters::paper(), Kinematics::paperAnsatz());
    const Eigen::VectorXd scale = model.coordinateScale();
    const EquilibriumFinder finder(model);
    const BistabilityThresholds t = locateBistabilityThresholds(model, finder, shallowTipLoadDirection(model), 60.0);
    ASSERT_TRUE(t.snapThrough.has_value()) << t.note;
    struct Case {
        EnergyPolynomial p;
        Eigen::VectorXd q;
        std::string name;
    };
    std::vector<Case> cases;
    const EnergyPolynomial shellScaled = model.total().scaled(scale);
    for (const Eigen::Vector3d& qs : {Eigen::Vector3d(13.3, -39.3, -10.4), Eigen::Vector3d(0.1, 0.2, 0.3),
                                      Eigen::Vector3d(-5.0, 30.0, 40.0), Eigen::Vector3d(-1e3, 2e-3, 7.0)}) {
        cases.push_back({model.total(), qs.cwiseProduct(scale), "shell"});
        cases.push_back({shellScaled, qs, "shell, scaled"});
    }
    cases.push_back({model.total(), t.unloaded.q, "shell, unloaded equilibrium"});
    cases.push_back({model.total(), t.snapThrough->q, "shell, at F2 (no load term)"});
    for (unsigned seed : {1u, 2u, 3u}) {
        const EnergyPolynomial p = randomQuartic(3, 200u + seed);
        cases.push_back({p, Eigen::Vector3d(0.9, -1.7, 0.4) * std::pow(10.0, static_cast<double>(seed) - 2.0),
                         "random quartic " + std::to_string(seed)});
    }
    constexpr double eps = std::numeric_limits<double>::epsilon();
    const int n = 3;
    const double mE = n * n * n * n + n * n + n + 1, mG = n * n * n + n + 1, mH = n * n + 1;
    for (const Case& c : cases) {
        ASSERT_TRUE(c.p.hasQuarticTerms() && !c.p.hasCubicTerms()) << c.name;
        double e, eRef, eMag;
        Eigen::VectorXd g(n), gRef, gMag;
        Eigen::MatrixXd H(n, n), HRef, HMag;
        c.p.evaluate(c.q, e, g, H);
        denseDefinition(c.p, c.q, eRef, gRef, HRef);
        denseDefinition(c.p, c.q, eMag, gMag, HMag, true);
        EXPECT_LE(std::abs(e - eRef), (mE + 32) * eps * eMag) << c.name;
        for (int i = 0; i < n; ++i) {
            EXPECT_LE(std::abs(g[i] - gRef[i]), (mG + 32) * eps * gMag[i]) << c.name << ", g" << i;
            for (int j = 0; j < n; ++j)
                EXPECT_LE(std::abs(H(i, j) - HRef(i, j)), (mH + 32) * eps * HMag(i, j))
                    << c.name << ", H" << i << j;
        }
        EXPECT_EQ((H - H.transpose()).norm(), 0.0) << c.name;
        // the N = 3 kernel does the generic fixed-size kernel's operations in its order: the same bits
        double eFixed;
        Eigen::VectorXd gFixed(n);
        Eigen::MatrixXd HFixed(n, n);
        c.p.evaluateFixedSize(c.q, eFixed, gFixed, HFixed);
        EXPECT_EQ(e, eFixed) << c.name;
        EXPECT_TRUE(g == gFixed) << c.name << ": " << (g - gFixed).transpose();
        EXPECT_TRUE(H == HFixed) << c.name;
    }
}

// h1 -> 0: the flat plate. Its bending energy is a closed-form quadratic
// (moments of x and y over the planform), the membrane energy quartic, so a
// small tip load gives q = F K^-1 g to first order; no bistability, both
// threshold paths say so, and one stable equilibrium at every load.
TEST(HardCases, FlatPlateMatchesTheClosedFormAndHasNoThresholds)
{
    ShellParameters p = ShellParameters::paper();
    p.natural.h1 = 0.0;
    p.natural.h2 = 0.0;
    const ShellEnergyModel model(p, Kinematics::paperAnsatz());
    const double L = p.planform.Lx, b = p.planform.Ly;
    const Eigen::Matrix3d& D = p.stiffness.D;
    auto X = [&](int m) { return std::pow(L, m + 1) / (m + 1); };
    auto Y = [&](int n) { return 2.0 * std::pow(0.5 * b, n + 1) / (n + 1); };
    // w = q1 x^2/2 + q3 x^3/6 + q4 x^2 y^2/2: k_xx = q1 + q3 x + q4 y^2,
    // k_yy = q4 x^2, 2 k_xy = 4 q4 x y; E = 1/2 int kappa.D.kappa (D13 = D23 = 0).
    Eigen::Matrix3d K;
    K(0, 0) = D(0, 0) * X(0) * Y(0);
    K(0, 1) = D(0, 0) * X(1) * Y(0);
    K(1, 1) = D(0, 0) * X(2) * Y(0);
    K(0, 2) = D(0, 0) * X(0) * Y(2) + D(0, 1) * X(2) * Y(0);
    K(1, 2) = D(0, 0) * X(1) * Y(2) + D(0, 1) * X(3) * Y(0);
    K(2, 2) = D(0, 0) * X(0) * Y(4) + 2.0 * D(0, 1) * X(2) * Y(2) + D(1, 1) * X(4) * Y(0)
              + 16.0 * D(2, 2) * X(2) * Y(2);
    K(1, 0) = K(0, 1);
    K(2, 0) = K(0, 2);
    K(2, 1) = K(1, 2);
    ASSERT_EQ(D(0, 2), 0.0);
    for (int i = 0; i < 3; ++i) {
        EXPECT_NEAR(model.total().linear(i), 0.0, 1e-14);
        for (int j = 0; j < 3; ++j)
            EXPECT_NEAR(model.total().quadratic(i, j), K(i, j), 1e-12 * K.norm()) << i << j;
    }
    const Eigen::VectorXd tip = shallowTipLoadDirection(model);
    EXPECT_NEAR(tip[0], -L * L / 2, 1e-15);
    EXPECT_NEAR(tip[1], -L * L * L / 6, 1e-15);
    const EquilibriumFinder finder(model);
    const double F = 1e-3;
    const EquilibriumSet small = finder.solve(F * tip);
    ASSERT_EQ(small.equilibria.size(), 1u);
    const Eigen::Vector3d linear = K.ldlt().solve(F * tip);
    EXPECT_LE((small.equilibria[0].q - linear).norm(), 1e-6 * linear.norm());

    for (double h1 : {0.0, 1e-6}) {
        ShellParameters ph = p;
        ph.natural.h1 = h1;
        const ShellEnergyModel m(ph, Kinematics::paperAnsatz());
        const BothPaths t = thresholdsBothWays(m, 60.0);
        EXPECT_FALSE(t.fast.snapThrough) << "h1 = " << h1;
        EXPECT_FALSE(t.fast.snapBack) << "h1 = " << h1;
        EXPECT_NE(t.fast.note.find("no snap-through"), std::string::npos) << t.fast.note;
        EXPECT_EQ(t.fast.unloadedStableCount, 1);
        expectSameThresholds(t, 1e-9);
        const EquilibriumFinder fh(m);
        for (double load : {-60.0, -6.0, 6.0, 60.0}) {
            const EquilibriumSet s = fh.solve(load * shallowTipLoadDirection(m));
            ASSERT_EQ(s.equilibria.size(), 1u) << "h1 = " << h1 << ", F = " << load;
            EXPECT_TRUE(s.equilibria[0].stable);
        }
    }
    // The homotopy (another method) sees the same single real equilibrium.
    const AllEquilibria all = findAllEquilibria(model, 20.0 * tip);
    ASSERT_EQ(all.equilibria.size(), 1u);
    EXPECT_LE(scaledDistance(all.equilibria[0].q, finder.solve(20.0 * tip).equilibria[0].q, model.coordinateScale()),
              1e-8);
}

// Lx/Ly = 20 and 1/20 at the paper's area: the same thresholds (or their
// absence) by both paths, and the exhaustive search's unloaded stable
// states are the homotopy's. The very wide shell (Ly = 20 Lx at the paper's
// Lx, a natural depth of metres) makes the elimination lose its stable
// roots: the threshold search then fails naming it, or (once fixed) finds
// the homotopy's stable states.
TEST(HardCases, VeryLongAndVeryWidePlanforms)
{
    for (double ratio : {20.0, 1.0 / 20.0}) {
        const ShellEnergyModel model(planformWithRatio(ratio), Kinematics::paperAnsatz());
        const BothPaths t = thresholdsBothWays(model, 600.0);
        expectSameThresholds(t, 1e-8);
        const AllEquilibria all = findAllEquilibria(model, Eigen::Vector3d::Zero());
        const EquilibriumSet set = EquilibriumFinder(model).solve(Eigen::Vector3d::Zero());
        int stable = 0;
        for (const auto& e : all.equilibria) {
            if (!e.stable) continue;
            ++stable;
            const Equilibrium* mine = nearestStable(set.equilibria, e.q, model.coordinateScale());
            ASSERT_NE(mine, nullptr) << "Lx/Ly = " << ratio;
            EXPECT_LE(scaledDistance(mine->q, e.q, model.coordinateScale()), 1e-8) << "Lx/Ly = " << ratio;
        }
        EXPECT_EQ(stable, t.fast.unloadedStableCount) << "Lx/Ly = " << ratio;
    }
    ShellParameters wide = ShellParameters::paper();
    wide.planform.Ly = 20.0 * wide.planform.Lx;
    const ShellEnergyModel model(wide, Kinematics::paperAnsatz());
    const AllEquilibria all = findAllEquilibria(model, Eigen::Vector3d::Zero());
    try {
        const BistabilityThresholds t =
            locateBistabilityThresholds(model, EquilibriumFinder(model), shallowTipLoadDirection(model), 60.0);
        const Equilibrium* ref = nearestStable(all.equilibria, t.unloaded.q, model.coordinateScale());
        ASSERT_NE(ref, nullptr);
        EXPECT_LE(scaledDistance(t.unloaded.q, ref->q, model.coordinateScale()), 1e-8);
    } catch (const ConvergenceError& e) {
        EXPECT_NE(std::string(e.what()).find("missed a stable equilibrium"), std::string::npos) << e.what();
    }
}

// Airy order 20 (441 Ritz functions): F1, F2 within 3e-5 relative of the
// default order 8 (docs/benchmarks.md, accuracy against cost), and both
// threshold paths agree there.
TEST(HardCases, HighAiryOrderGivesTheSameThresholds)
{
    const ShellEnergyModel m8(ShellParameters::paper(), Kinematics::paperAnsatz(), 8);
    const ShellEnergyModel m20(ShellParameters::paper(), Kinematics::paperAnsatz(), 20);
    const BothPaths t8 = thresholdsBothWays(m8, 60.0), t20 = thresholdsBothWays(m20, 60.0);
    expectSameThresholds(t8, 1e-9);
    expectSameThresholds(t20, 1e-9);
    ASSERT_TRUE(t20.fast.snapThrough && t20.fast.snapBack && t8.fast.snapThrough && t8.fast.snapBack);
    EXPECT_NEAR(t20.fast.snapThrough->load, t8.fast.snapThrough->load, 3e-5 * t8.fast.snapThrough->load);
    EXPECT_NEAR(t20.fast.snapBack->load, t8.fast.snapBack->load, 3e-5 * t8.fast.snapBack->load);
    // The values themselves are pinned from outside the code by
    // IndependentHeadlineNumbersTest (a brute-force energy); here only the
    // agreement between Airy orders counts.
    // Not the same number twice: order 20 does move the folds.
    EXPECT_GT(std::abs(t20.fast.snapThrough->load - t8.fast.snapThrough->load), 1e-6);
}

// The local minimiser from starts far from any equilibrium (up to 1e12 in
// scaled coordinates, both signs): a converged result must be a true minimum
// that the exhaustive search also finds at that load; otherwise it must say
// it did not converge. Never a silent number.
TEST(HardCases, LocalMinimiserFromFarStartsConvergesOrSaysSo)
{
    const ShellEnergyModel model(ShellParameters::paper(), Kinematics::paperAnsatz());
    const EquilibriumFinder finder(model);
    const Eigen::VectorXd scale = model.coordinateScale(), tip = shallowTipLoadDirection(model);
    const EnergyPolynomial E = model.total().scaled(scale);
    int converged = 0, runs = 0;
    for (double F : {0.0, 10.0, 20.0, -50.0}) {
        const EquilibriumSet set = finder.solve(F * tip);
        const Eigen::VectorXd f = F * tip.cwiseProduct(scale);
        for (double far : {1e2, 1e6, 1e12})
            for (const Eigen::Vector3d& dir : {Eigen::Vector3d(1, -1, 1), Eigen::Vector3d(-1, 1, -1), Eigen::Vector3d(0, 0, 1)})
                for (Minimiser how : {Minimiser::Newton, Minimiser::NloptLbfgs}) {
                    MinimiserOptions o;
                    o.minimiser = how;
                    const MinimiserResult r = minimiseLoadedEnergy(E, f, far * dir, o);
                    ++runs;
                    if (!r.converged) {
                        EXPECT_FALSE(r.message.empty());
                        continue;
                    }
                    ++converged;
                    ASSERT_TRUE(r.x.allFinite());
                    EXPECT_GT(r.smallestEigenvalue, 0.0);
                    EXPECT_LE(relativeLoadedGradient(E, f, r.x), o.gradientTolerance);
                    const Eigen::VectorXd q = r.x.cwiseProduct(scale);
                    const Equilibrium* match = nearestStable(set.equilibria, q, scale);
                    ASSERT_NE(match, nullptr) << "F = " << F;
                    EXPECT_LE(scaledDistance(q, match->q, scale), 1e-7) << "F = " << F << ", start " << far;
                }
    }
    EXPECT_GT(converged, runs / 2) << "the far starts mostly fail: the minimiser is no longer robust";
}

// Loads to 10 F2 and negative loads for the sweep and threshold paths: every
// root polished, 3 equilibria strictly between F1 and F2 and 1 elsewhere (the
// folds' own count), the same folds from a 10 F2 search range, no fold on
// the negative side (the branch followed from the unloaded state stays
// stable to -10 F2, as the sweep has one equilibrium there), and the
// branch followed down from 10 F2 ends at F1.
TEST(HardCases, LoadsToTenTimesF2AndNegative)
{
    const ShellEnergyModel model(ShellParameters::paper(), Kinematics::paperAnsatz());
    const EquilibriumFinder finder(model);
    const Eigen::VectorXd tip = shallowTipLoadDirection(model);
    const BistabilityThresholds t = locateBistabilityThresholds(model, finder, tip, 60.0);
    ASSERT_TRUE(t.snapThrough && t.snapBack);
    const double F1 = t.snapBack->load, F2 = t.snapThrough->load;

    const LoadSweepResult sweep = sweepLoad(finder, tip, -10.0 * F2, 10.0 * F2, 201);
    EXPECT_EQ(sweep.rejectedRoots, 0);
    std::map<double, int> count;
    for (const auto& p : sweep.points) {
        ++count[p.load];
        EXPECT_LE(p.state.residual, EquilibriumFinder::residualTolerance);
    }
    ASSERT_EQ(count.size(), 201u);
    for (const auto& [F, c] : count) {
        if (std::abs(F - F1) < 1e-3 || std::abs(F - F2) < 1e-3) continue;
        EXPECT_EQ(c, (F > F1 && F < F2) ? 3 : 1) << "F = " << F;
    }

    const BothPaths wide = thresholdsBothWays(model, 10.0 * F2);
    expectSameThresholds(wide, 1e-9);
    ASSERT_TRUE(wide.fast.snapThrough && wide.fast.snapBack);
    EXPECT_NEAR(wide.fast.snapThrough->load, F2, 1e-9);
    EXPECT_NEAR(wide.fast.snapBack->load, F1, 1e-9);

    int steps = 0;
    EXPECT_FALSE(followStableBranchToFold(model, tip, t.unloaded.q, 0.0, -10.0 * F2, &steps));
    EXPECT_GT(steps, 0);
    const auto up = followStableBranchToFold(model, tip, t.unloaded.q, 0.0, 10.0 * F2);
    ASSERT_TRUE(up);
    EXPECT_NEAR(up->load, F2, 1e-9);
    const EquilibriumSet top = finder.solve(10.0 * F2 * tip);
    ASSERT_EQ(top.equilibria.size(), 1u);
    const auto down = followStableBranchToFold(model, tip, top.equilibria[0].q, 10.0 * F2, 0.0);
    ASSERT_TRUE(down);
    EXPECT_NEAR(down->load, F1, 1e-9);
}

// Bad requests fail with the reason: an unstable or far start for branch
// following, a non-positive or non-finite search range, wrong sizes.
TEST(HardCases, BranchFollowingAndThresholdsRefuseBadInput)
{
    const ShellEnergyModel model(ShellParameters::paper(), Kinematics::paperAnsatz());
    const EquilibriumFinder finder(model);
    const Eigen::VectorXd tip = shallowTipLoadDirection(model);
    // The saddle between the two stable states at 20 N.
    const EquilibriumSet set = finder.solve(20.0 * tip);
    ASSERT_EQ(set.equilibria.size(), 3u);
    const Equilibrium* saddle = nullptr;
    for (const auto& e : set.equilibria)
        if (!e.stable) saddle = &e;
    ASSERT_NE(saddle, nullptr);
    try {
        followStableBranchToFold(model, tip, saddle->q, 20.0, 60.0);
        ADD_FAILURE() << "followed a branch from a saddle";
    } catch (const ConvergenceError& e) {
        EXPECT_NE(std::string(e.what()).find("no stable equilibrium near the start"), std::string::npos) << e.what();
    }
    // Far from any equilibrium: Newton either fails (an error saying so) or
    // reaches the curled state, whose branch then ends at F2.
    try {
        const auto f = followStableBranchToFold(model, tip, 1e4 * Eigen::Vector3d(1, -1, 1), 0.0, 60.0);
        ASSERT_TRUE(f);
        // The same fold as the threshold search from the unloaded state.
        const auto reference = locateBistabilityThresholds(model, finder, tip, 60.0).snapThrough;
        ASSERT_TRUE(reference);
        EXPECT_NEAR(f->load, reference->load, 1e-9 * reference->load);
    } catch (const ConvergenceError& e) {
        EXPECT_NE(std::string(e.what()).find("no stable equilibrium near the start"), std::string::npos) << e.what();
    }
    expectInputError([&] { locateBistabilityThresholds(model, finder, tip, -1.0); }, "maximum load");
    expectInputError([&] { locateBistabilityThresholds(model, finder, tip, std::nan("")); }, "maximum load");
    expectInputError([&] { locateBistabilityThresholds(model, finder, tip, 60.0, 1); }, "at least 2 loads");
    expectInputError([&] { locateBistabilityThresholds(model, finder, Eigen::Vector2d(1, 1), 60.0); },
                     "wrong number of coordinates");
    expectInputError([&] { followStableBranchToFold(model, tip, Eigen::Vector2d(1, 1), 0.0, 60.0); },
                     "one entry per coordinate");
    expectInputError([&] { followStableBranchToFold(model, tip, Eigen::Vector3d::Zero(), 5.0, 5.0); },
                     "equals the start load");
    expectInputError([&] { followStableBranchToFold(model, tip, Eigen::Vector3d::Zero(), 0.0, INFINITY); },
                     "end load");
}

// Near a minimum far from the origin the energy's value is a sum of terms far
// larger than the decrease a Newton step makes, so Armijo's test sees only
// round-off. Newton must still converge on the gradient (it stalled before:
// zero-length steps at a relative gradient of 3e-9 with 36 coordinates under
// a large flow load). A quadratic with its minimum at 3e4: the value's terms
// are 1e10, the decrease from 1e-5 away 1e-8.
TEST(HardCases, NewtonConvergesWhereTheValueIsAtItsRoundOff)
{
    const Eigen::Vector3d A(1.0, 10.0, 100.0), xStar(3e4, -2e4, 1e4);
    EnergyPolynomial E(3);
    E.addQuadraticForm(A.asDiagonal().toDenseMatrix());
    E.addLinear(-A.cwiseProduct(xStar));
    E.constant() = 0.5 * xStar.dot(A.cwiseProduct(xStar));
    const Eigen::Vector3d start = xStar + Eigen::Vector3d(1e-5, -1e-5, 1e-5);
    MinimiserOptions o;
    ASSERT_GT(relativeLoadedGradient(E, Eigen::Vector3d::Zero(), start), o.gradientTolerance);
    const MinimiserResult r = minimiseLoadedEnergy(E, Eigen::Vector3d::Zero(), start, o);
    EXPECT_TRUE(r.converged) << r.message;
    EXPECT_LT(r.iterations, 10) << r.message;
    EXPECT_LT((r.x - xStar).norm(), 1e-9 * xStar.norm());
}

// A tolerance below what double precision can reach: Newton stalls at the
// gradient's round-off, and after 30 iterations the tolerance becomes that
// floor (the classical bound of the gradient's sums), said in the message; a
// state away from the minimum is still refused.
TEST(HardCases, NewtonStopsAtTheGradientsRoundOffFloorAndSaysSo)
{
    Eigen::Matrix3d A;
    A << 1.0, 0.3, 0.0, 0.3, 10.0, 2.0, 0.0, 2.0, 100.0;
    const Eigen::Vector3d xStar(3.1234567, -2.7182818, 1.4142136);
    EnergyPolynomial E(3);
    E.addQuadraticForm(A);
    E.addLinear(-A * xStar);
    // and a quartic 1/2 (|x|^2 - |xStar|^2)^2, stationary at xStar (which
    // stays the minimum), so that no step lands on it exactly
    E.addHalfSquareOfQuadratic(-xStar.squaredNorm(), Eigen::Matrix3d::Identity());
    MinimiserOptions o;
    o.gradientTolerance = 1e-30;
    const MinimiserResult r = minimiseLoadedEnergy(E, Eigen::Vector3d::Zero(), Eigen::Vector3d(0.5, 0.5, 0.5), o);
    EXPECT_TRUE(r.converged) << r.message;
    EXPECT_GT(r.roundoffFloor, o.gradientTolerance);
    EXPECT_LT(r.roundoffFloor, 1e-13);  // a few unit round-offs for three coordinates
    EXPECT_NE(r.message.find("round-off floor"), std::string::npos) << r.message;
    EXPECT_LT((r.x - xStar).norm(), 1e-12 * xStar.norm());
    // the floor never excuses a state that is not a minimum: one iteration allowed
    o.maxIterations = 1;
    const MinimiserResult early = minimiseLoadedEnergy(E, Eigen::Vector3d::Zero(), Eigen::Vector3d(0.5, 0.5, 0.5), o);
    EXPECT_FALSE(early.converged) << early.message;
}
