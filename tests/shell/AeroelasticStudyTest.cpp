// SPDX-License-Identifier: GPL-3.0-or-later
// The adaptive aeroelastic study against an oracle "flow" whose load is known
// exactly: the study asks for solves, the oracle answers them (optionally with
// noise, like a remeshed flow solve), and the folds the study finds on its
// model must be those of the exact continuation of the oracle's load, within
// the error bars the study states.
#include "aero/AeroelasticStudy.hpp"
#include "core/Error.hpp"
#include "equilibria/Continuation.hpp"
#include "equilibria/Equilibria.hpp"
#include "equilibria/FoldLocator.hpp"
#include "loads/LoadModel.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <sstream>

#include <Eigen/Dense>
#include <cmath>
#include <fstream>
#include <map>
#include <random>

using namespace snapfoam::shell;

namespace {

// c(q) = area x (follower tip load): not conservative, shape-dependent, with a
// curled-branch fold; area sets the folds near 30 m/s (lambda of order 500 Pa).
class OracleFlow final : public LoadModel {
public:
    OracleFlow(const ShellEnergyModel& model, double area) : tip_(model.kinematics(), model.parameters().planform), area_(area) {}
    Eigen::VectorXd forces(const Eigen::Ref<const Eigen::VectorXd>& q) const override { return area_ * tip_.forces(q); }
    Eigen::MatrixXd forceJacobian(const Eigen::Ref<const Eigen::VectorXd>& q) const override
    {
        return area_ * tip_.forceJacobian(q);
    }
    std::string name() const override { return "oracle"; }
    double area() const { return area_; }

private:
    LargeRotationFollowerTipLoad tip_;
    double area_;
};

// c(q) = area s(q) g: the paper's dead tip load g = -dw(Lx,0)/dq, fixed in
// direction, whose size s(q) = 1 + k theta_tip(q) falls as the shell opens
// (theta_tip, the shallow tip rotation, linear in q), as the flow's does on
// the snap test case. Under the load frozen at any state the shell is under a
// dead tip load of F = lambda area s(q), so the frozen-load limit is the dead
// load's own fold (F2, Hess E singular) at lambda = F2 / (area s(q_F2)), while
// the coupled branch goes on past it, held by -lambda dc/dq, to a later fold.
class WeakeningDeadLoad final : public LoadModel {
public:
    WeakeningDeadLoad(const ShellEnergyModel& model, double area, double k)
        : g_(ShallowTipLoad(model.kinematics(), model.parameters().planform).forces(Eigen::VectorXd::Zero(model.size()))),
          theta_(CentrelineQuadrature(model.kinematics(), model.parameters().planform).thetaAtTip), area_(area), k_(k)
    {
    }
    double size(const Eigen::Ref<const Eigen::VectorXd>& q) const { return area_ * (1 + k_ * theta_.dot(q)); }
    Eigen::VectorXd forces(const Eigen::Ref<const Eigen::VectorXd>& q) const override { return size(q) * g_; }
    Eigen::MatrixXd forceJacobian(const Eigen::Ref<const Eigen::VectorXd>&) const override
    {
        return area_ * k_ * g_ * theta_.transpose();
    }
    std::string name() const override { return "weakeningDeadLoad"; }
    const Eigen::VectorXd& direction() const { return g_; }

private:
    Eigen::VectorXd g_, theta_;
    double area_, k_;
};

// k of the weakening oracle (per radian of tip rotation): large enough that the
// coupled folds lie 0.2 and 0.1 m/s beyond the frozen-load limits (0.3 gives 0.03)
constexpr double kWeakening = 1.0;

struct OracleStudy : ::testing::Test {
    ShellEnergyModel model{ShellParameters::paper(), Kinematics::paperAnsatz()};
    OracleFlow flow{model, 0.05};
    const LoadModel* load = &flow;  ///< the oracle the study is run against
    AeroelasticStudyOptions options = [] {
        AeroelasticStudyOptions o;
        o.velocityMax = 45;
        o.solveVelocityMin = 5;
        o.velocityTolerance = 0.05;
        o.maxExploreSamples = 2;
        o.process.lengthScaleMin = 0.25;  // as in the cases' system/continuation
        o.process.lengthScaleMax = 5;
        return o;
    }();

    AerodynamicSample solve(const AeroRequest& r, int index, double noise, std::mt19937& random) const
    {
        AerodynamicSample s;
        s.id = "s" + std::to_string(index);
        s.q = r.q;
        s.velocity = r.velocity;
        s.lambda = 0.5 * options.density * r.velocity * r.velocity;
        std::normal_distribution<double> n(0.0, 1.0);
        s.forces = s.lambda * load->forces(r.q);
        for (Eigen::Index j = 0; j < s.forces.size(); ++j) s.forces[j] *= 1 + noise * n(random);
        s.drag = s.lambda * 0.02 * (1 + 0.3 * std::cos(r.q[0] / 20));
        s.lift = -s.lambda * 0.01;
        s.kind = r.kind;
        return s;
    }

    // Runs rounds until the study asks for nothing more (or the budget ends).
    AeroelasticStudyResult run(double noise, int budget, std::vector<AerodynamicSample>& samples) const
    {
        std::mt19937 random(12345);
        AeroelasticStudyResult r;
        for (int round = 0; round < 60; ++round) {
            r = runAeroelasticStudy(model, samples, options);
            // complete, out of budget, or finished without being complete (nothing more asked)
            if (r.complete || static_cast<int>(samples.size()) >= budget || r.requests.empty()) return r;
            for (const auto& q : r.requests) samples.push_back(solve(q, static_cast<int>(samples.size()), noise, random));
        }
        ADD_FAILURE() << "the study did not finish in 60 rounds; the last:\n" << summariseAeroelasticStudy(r);
        return r;
    }

    // The exact answer: continuation of the oracle's own load from the unloaded state.
    ContinuationResult exact() const
    {
        const Eigen::VectorXd q0 = EquilibriumFinder(model).solve(Eigen::VectorXd::Zero(3)).equilibria[0].q;
        ContinuationOptions o;
        o.lambdaMin = -1e-9;
        o.lambdaMax = 0.5 * options.density * options.velocityMax * options.velocityMax;
        o.lambdaScale = o.lambdaMax / 4;
        return continueEquilibria(model, *load, q0, 0.0, o);
    }
    double velocity(double lambda) const { return std::sqrt(2 * lambda / options.density); }
};

TEST_F(OracleStudy, FirstRoundAsksForTheUnloadedShapeAtTwoVelocities)
{
    const auto r = runAeroelasticStudy(model, {}, options);
    ASSERT_EQ(r.requests.size(), 2u);
    EXPECT_EQ(r.requests[0].kind, "start");
    EXPECT_EQ(r.requests[1].kind, "scaling");
    EXPECT_NEAR((r.requests[0].q - r.requests[1].q).norm(), 0.0, 1e-12);
    EXPECT_GT(r.requests[1].velocity, r.requests[0].velocity);
    EXPECT_FALSE(r.complete);
}

TEST_F(OracleStudy, FoldsOfTheModelAreTheExactFoldsWithoutNoise)
{
    const ContinuationResult truth = exact();
    ASSERT_GE(truth.folds.size(), 1u) << "the oracle must have a fold in range for this test to mean anything";
    std::vector<AerodynamicSample> samples;
    const auto r = run(0.0, 60, samples);
    ASSERT_TRUE(r.complete) << summariseAeroelasticStudy(r);
    ASSERT_GE(r.folds.size(), truth.folds.size()) << summariseAeroelasticStudy(r);
    // Every exact fold is found, to 0.1 m/s and within the stated error bar.
    for (std::size_t k = 0; k < truth.folds.size(); ++k) {
        const double U = velocity(truth.folds[k].lambda);
        double best = 1e300;
        const AeroFold* match = nullptr;
        for (const auto& f : r.folds)
            if (std::abs(f.point.velocity - U) < best) { best = std::abs(f.point.velocity - U); match = &f; }
        ASSERT_NE(match, nullptr);
        EXPECT_LT(best, 0.1) << "exact fold at " << U << " m/s; " << summariseAeroelasticStudy(r);
        EXPECT_LT(best, 3 * match->error.total + 0.02) << "outside its error bar " << match->error.total;
        EXPECT_EQ(match->loadMaximum, truth.foldIsMaximum[k] == 1);
        EXPECT_TRUE(match->verified) << "a noiseless oracle must verify its folds (residual "
                                     << (match->residual ? *match->residual : -1) << ")";
    }
    // Both folds end a stable branch (physical snaps), each lands on the other
    // stable stretch, and the bistable interval is the one between them.
    for (const auto& f : r.folds) {
        EXPECT_TRUE(f.stableBranchEnds) << f.kind << " at " << f.point.velocity;
        EXPECT_EQ(f.landingBranch, 0);
        ASSERT_EQ(f.landing.size(), 3);
        EXPECT_GT((f.landing - f.point.q).cwiseQuotient(model.coordinateScale()).norm(), 0.1);
    }
    ASSERT_TRUE(r.bistableInterval.has_value());
    ASSERT_EQ(r.bistableIntervals.size(), 1u);
    EXPECT_NEAR(r.bistableInterval->first, velocity(truth.folds[1].lambda), 0.1);
    EXPECT_NEAR(r.bistableInterval->second, velocity(truth.folds[0].lambda), 0.1);
    // The frozen-load barrier: positive wherever defined, and on the curled
    // branch (before its fold) it shrinks towards the snap-through: a gust
    // needs less and less energy to throw the shell over.
    int withBarrier = 0;
    std::vector<double> curledBarriers;
    bool beforeFold = true;
    double previousU = -1;
    for (const auto& p : r.branches[0].points) {
        if (p.velocity < previousU) beforeFold = false;
        previousU = p.velocity;
        if (!std::isfinite(p.frozenLoadBarrier)) continue;
        ++withBarrier;
        EXPECT_GT(p.frozenLoadBarrier, 0.0) << "at U = " << p.velocity;
        EXPECT_GE(p.frozenLoadStableStates, 2) << "a barrier needs a second stable state, at U = " << p.velocity;
        if (beforeFold && p.stable) curledBarriers.push_back(p.frozenLoadBarrier);
    }
    ASSERT_GT(curledBarriers.size(), 3u);
    for (std::size_t i = 1; i < curledBarriers.size(); ++i) EXPECT_LT(curledBarriers[i], curledBarriers[i - 1]);
    EXPECT_LT(curledBarriers.back(), 0.02 * curledBarriers.front()) << "the barrier must nearly vanish at the fold";
    std::cout << "[ barrier  ] " << withBarrier << " points; curled branch from " << curledBarriers.front()
              << " J down to " << curledBarriers.back() << " J at the fold\n";
    // The scaling check sees the exact U^2 scaling of the oracle.
    ASSERT_TRUE(r.scalingDifference.has_value());
    EXPECT_LT(*r.scalingDifference, 1e-12);
    // A second study on the same samples asks for nothing: no new solve.
    const auto again = runAeroelasticStudy(model, samples, options);
    EXPECT_TRUE(again.complete);
    EXPECT_EQ(again.folds.size(), r.folds.size());
    std::map<std::string, int> kinds;
    for (const auto& s : samples) ++kinds[s.kind];
    std::cout << "[ oracle   ] " << samples.size() << " solves:";
    for (const auto& [k, n] : kinds) std::cout << ' ' << n << ' ' << k;
    std::cout << "\n" << summariseAeroelasticStudy(r);
}

namespace {

// The study's fold nearest a velocity (null without folds).
const AeroFold* nearestFold(const std::vector<AeroFold>& folds, double U)
{
    const AeroFold* match = nullptr;
    for (const auto& f : folds)
        if (!match || std::abs(f.point.velocity - U) < std::abs(match->point.velocity - U)) match = &f;
    return match;
}

}  // namespace

// The frozen-load limit of each fold against the oracle's exact branch: there
// the smallest eigenvalue of Hess E (physical coordinates: a diagonal scaling
// does not change where it crosses zero) is evaluated along the exact
// continuation of the oracle's own load, and the limit is its first crossing
// from the stretch's far end towards the fold (linear in lambda between the
// exact trace's points), none where it stays positive up to the fold.
TEST_F(OracleStudy, FrozenLoadLimitsAreThoseOfTheExactBranch)
{
    const ContinuationResult truth = exact();
    ASSERT_GE(truth.folds.size(), 2u) << "the oracle has a snap-through and a snap-back";
    const auto smallest = [&](const Eigen::VectorXd& q) {
        return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(model.total().hessian(q)).eigenvalues()[0];
    };
    // exact[k]: the limit of truth fold k, or nothing (walking from the branch
    // point after the previous fold, or the start, to the fold)
    std::vector<std::optional<double>> expected;
    for (std::size_t k = 0; k < 2; ++k) {
        const int from = k == 0 ? 0 : truth.foldAfterPoint[k - 1] + 1;
        const int to = truth.foldAfterPoint[k];
        // fold k ends a stable stretch on its near side for the snap-through
        // (walk from the unloaded state up); the snap-back's stable stretch
        // lies after it (walk from the end of the trace down to it)
        std::vector<std::pair<double, double>> walk;  // (lambda, eigenvalue) from the far end
        if (k == 0)
            for (int i = from; i <= to; ++i) walk.push_back({truth.points[i].lambda, smallest(truth.points[i].q)});
        else
            for (int i = static_cast<int>(truth.points.size()) - 1; i > to; --i)
                walk.push_back({truth.points[i].lambda, smallest(truth.points[i].q)});
        walk.push_back({truth.folds[k].lambda, smallest(truth.folds[k].q)});
        std::optional<double> limit;
        for (std::size_t i = 1; i < walk.size() && !limit; ++i)
            if (walk[i - 1].second > 0 && walk[i].second <= 0) {
                const double t = walk[i - 1].second / (walk[i - 1].second - walk[i].second);
                limit = velocity(walk[i - 1].first + t * (walk[i].first - walk[i - 1].first));
            }
        expected.push_back(limit);
    }
    std::vector<AerodynamicSample> samples;
    const auto r = run(0.0, 60, samples);
    ASSERT_TRUE(r.complete) << summariseAeroelasticStudy(r);
    for (std::size_t k = 0; k < 2; ++k) {
        const double U = velocity(truth.folds[k].lambda);
        const AeroFold* match = nearestFold(r.folds, U);
        ASSERT_NE(match, nullptr);
        const FrozenLoadLimit& l = match->frozenLoad;
        std::cout << "[ frozen   ] " << match->kind << " fold " << match->point.velocity << " m/s (exact " << U
                  << "): frozen-load limit " << (l.velocity ? std::to_string(*l.velocity) : "none") << " (exact "
                  << (expected[k] ? std::to_string(*expected[k]) : "none") << "), " << l.status << ", " << l.method
                  << "\n";
        ASSERT_EQ(l.velocity.has_value(), expected[k].has_value()) << match->kind << ": " << l.status;
        if (!expected[k]) {
            EXPECT_EQ(l.status, "minimumUpToFold");
            continue;
        }
        EXPECT_EQ(l.status, "limitBeforeFold");
        EXPECT_NEAR(*l.velocity, *expected[k], 0.1);
        EXPECT_NEAR(*l.gap, match->point.velocity - *l.velocity, 1e-12);
    }
}

// The weakening dead load, where the answer is known by hand: the frozen-load
// limit of the snap-through is the dead tip load's fold F2 (located exactly by
// Moore-Spence, FoldLocator, from the dead-load path's fold), reached at
// lambda = F2 / (area s(q_F2)); the coupled fold lies above it (the gap), and
// the study's limit must be the hand answer, not its fold. On the opened
// stretch the same holds with the dead load's other fold F1, where the exact
// snap-back state is not a frozen-load minimum; none where it is.
TEST_F(OracleStudy, FrozenLoadLimitOfAWeakeningLoadIsTheDeadLoadFold)
{
    const WeakeningDeadLoad weakening(model, 0.05, kWeakening);
    load = &weakening;
    const ContinuationResult truth = exact();
    ASSERT_GE(truth.folds.size(), 2u) << "the weakening oracle has a snap-through and a snap-back in range";
    // the dead load's folds: its path from the unloaded state, each fold polished by Moore-Spence
    const ShallowTipLoad dead(model.kinematics(), model.parameters().planform);
    ContinuationOptions o;
    o.lambdaMin = -1e-9;
    o.lambdaMax = 60;  // N
    o.lambdaScale = 15;
    const Eigen::VectorXd q0 = EquilibriumFinder(model).solve(Eigen::VectorXd::Zero(3)).equilibria[0].q;
    const ContinuationResult deadPath = continueEquilibria(model, dead, q0, 0.0, o);
    ASSERT_GE(deadPath.folds.size(), 2u) << "the paper's shell has F2 and F1 under a dead tip load";
    const FoldLocator locator(model, weakening.direction());
    const FoldPoint F2 = locator.locate(deadPath.folds[0].q, deadPath.folds[0].lambda);
    const FoldPoint F1 = locator.locate(deadPath.folds[1].q, deadPath.folds[1].lambda);
    const double throughLimit = velocity(F2.load / weakening.size(F2.q));
    const double backLimit = velocity(F1.load / weakening.size(F1.q));
    const auto frozenMinimum = [&](const Eigen::VectorXd& q) {
        return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(model.total().hessian(q)).eigenvalues()[0] > 0;
    };
    std::vector<AerodynamicSample> samples;
    const auto r = run(0.0, 60, samples);
    // finished: every exploring solve spent, every fold verified; frozen-direction
    // seeds of this load far off the branch may stay unexplored (not complete)
    ASSERT_TRUE(r.requests.empty()) << summariseAeroelasticStudy(r);
    for (std::size_t k = 0; k < 2; ++k) {
        const double U = velocity(truth.folds[k].lambda);
        const AeroFold* match = nearestFold(r.folds, U);
        ASSERT_NE(match, nullptr);
        const FrozenLoadLimit& l = match->frozenLoad;
        const bool hasLimit = !frozenMinimum(truth.folds[k].q);
        const double expected = k == 0 ? throughLimit : backLimit;
        std::cout << "[ weakening] " << match->kind << " fold " << match->point.velocity << " +- " << match->error.total
                  << " m/s (exact " << U << "), dead-load fold " << (k == 0 ? F2.load : F1.load) << " N at U = "
                  << expected << " m/s; study's frozen-load limit "
                  << (l.velocity ? std::to_string(*l.velocity) : "none") << " (" << l.status << ", " << l.method
                  << "); exact fold a frozen-load minimum: " << (hasLimit ? "no" : "yes") << "\n";
        EXPECT_EQ(match->kind, k == 0 ? "snapThrough" : "snapBack");
        EXPECT_NEAR(match->point.velocity, U, 0.05);
        EXPECT_TRUE(match->verified);
        ASSERT_EQ(l.velocity.has_value(), hasLimit) << match->kind << ": " << l.status;
        if (!hasLimit) continue;
        EXPECT_NEAR(*l.velocity, expected, 0.02) << match->kind;
        // the gap is real here: the fold itself (or a limit at it) would fail the line above
        EXPECT_GT(std::abs(U - expected), 0.1) << "kWeakening too small for the test to tell limit from fold";
        EXPECT_NEAR(*l.gap, match->point.velocity - *l.velocity, 1e-12);
    }
}

TEST_F(OracleStudy, NoisySolvesGiveFoldsWithinTheirErrorBars)
{
    const ContinuationResult truth = exact();
    ASSERT_GE(truth.folds.size(), 1u);
    const double U = velocity(truth.folds[0].lambda);
    std::vector<AerodynamicSample> samples;
    options.velocityTolerance = 0.2;  // above what 1% noise allows at 30 m/s (0.15 m/s)
    const auto r = run(0.01, 60, samples);  // 1% noise per solve
    ASSERT_GE(r.folds.size(), 1u) << summariseAeroelasticStudy(r);
    const AeroFold& f = r.folds[0];
    EXPECT_GT(f.error.noise, 0.0);
    EXPECT_LT(std::abs(f.point.velocity - U), 3 * f.error.total + 0.05)
        << "fold " << f.point.velocity << " +- " << f.error.total << " against exact " << U;
    EXPECT_LT(f.error.total, 0.05 * U) << "a 1% noise should not give a 5% error bar";
    std::cout << "[ noisy    ] " << samples.size() << " solves\n" << summariseAeroelasticStudy(r);
}

TEST_F(OracleStudy, BadSampleIsAnInputError)
{
    AerodynamicSample s;
    s.id = "bad";
    s.q = Eigen::VectorXd::Zero(2);  // the model has three coordinates
    s.forces = Eigen::VectorXd::Zero(2);
    s.velocity = 10;
    s.lambda = 61.25;
    EXPECT_THROW(runAeroelasticStudy(model, {s}, options), InputError);
    AeroelasticStudyOptions o = options;
    o.solveVelocityMin = 100;  // above Umax
    EXPECT_THROW(runAeroelasticStudy(model, {}, o), InputError);
}

}  // namespace

// branches.csv's marginToFold_m_s: on the stable stretch that ends at a fold,
// the velocity still to go to it; empty on the unstable side and on a branch
// without a fold. Built by hand, so the expected margins are subtractions.
TEST(AeroBranchesCsv, MarginToTheFoldOnTheStableStretch)
{
    const ShellEnergyModel model(ShellParameters::paper(), Kinematics::paperAnsatz());
    AeroelasticStudyResult r;
    for (int id : {0, 1}) {
        AeroBranch b;
        b.id = id;
        for (int i = 0; i < 5; ++i) {
            AeroBranchPoint p;
            p.q = Eigen::Vector3d(i, 0, 0);
            p.velocity = 10.0 + i;
            p.stable = id == 1 || i <= 2;
            p.staggeredGain = 0.5 * i;               // the last column pair, written as given
            p.staggeredGainDominantReal = -0.5 * i;
            b.points.push_back(p);
        }
        r.branches.push_back(b);
    }
    AeroFold f;
    f.branch = 0;
    f.kind = "snapThrough";
    f.segment = 2;
    f.point.velocity = 12.75;
    r.folds.push_back(f);
    const std::string path = ::testing::TempDir() + "branches-margin.csv";
    writeAeroBranchesCsv(path, model, r);
    std::ifstream is(path);
    std::string line;
    const auto fields = [](const std::string& l) {
        std::vector<std::string> out;
        std::stringstream ss(l);
        std::string f;
        while (std::getline(ss, f, ',')) out.push_back(f);
        if (!l.empty() && l.back() == ',') out.push_back("");
        return out;
    };
    std::getline(is, line);
    const auto header = fields(line);
    const auto column = [&](const std::string& name) {
        const auto it = std::find(header.begin(), header.end(), name);
        return it == header.end() ? -1 : static_cast<int>(it - header.begin());
    };
    const int margin = column("marginToFold_m_s"), gain = column("staggeredGain"),
              dominant = column("staggeredGainDominantReal");
    ASSERT_GE(margin, 0);
    ASSERT_GE(gain, 0);
    ASSERT_GE(dominant, 0);
    std::vector<std::string> margins;
    int row = 0;
    while (std::getline(is, line)) {
        const auto f = fields(line);
        ASSERT_EQ(f.size(), header.size()) << line;
        margins.push_back(f[margin]);
        EXPECT_NEAR(std::stod(f[gain]), 0.5 * (row % 5), 1e-12) << line;
        EXPECT_NEAR(std::stod(f[dominant]), -0.5 * (row % 5), 1e-12) << line;
        ++row;
    }
    ASSERT_EQ(margins.size(), 10u);
    const std::vector<double> expected{2.75, 1.75, 0.75};
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(std::stod(margins[i]), expected[i], 1e-12) << i;
    for (int i = 3; i < 10; ++i) EXPECT_EQ(margins[i], "") << i;
}

namespace {

// One branch of seven points, stable at points 3 and 4 only, with folds in
// segments 2 (a lambda minimum) and 4 (a maximum): a stable stretch between
// two folds whose velocities differ by `width`.
AeroelasticStudyResult slivered(double width, double modelError)
{
    AeroelasticStudyResult r;
    AeroBranch b;
    b.id = 0;
    const double U[] = {20.0, 21.0, 21.5, 21.5 + 0.5 * width, 21.5 + width, 21.0, 20.0};
    for (int i = 0; i < 7; ++i) {
        AeroBranchPoint p;
        p.q = Eigen::VectorXd::Constant(3, i);
        p.velocity = U[i];
        p.stable = i == 3 || i == 4;
        b.points.push_back(p);
    }
    r.branches.push_back(b);
    for (int segment : {2, 4}) {
        AeroFold f;
        f.branch = 0;
        f.segment = segment;
        f.point = b.points[static_cast<std::size_t>(segment)];
        f.point.velocity = segment == 2 ? 21.5 : 21.5 + width;
        f.loadMaximum = segment == 4;
        f.stableBranchEnds = true;
        f.kind = f.loadMaximum ? "snapThrough" : "snapBack";
        f.error.model = modelError;
        f.error.noise = 0.01;
        f.error.mesh = 5.0;  // moves both folds alike: not part of the resolution
        r.folds.push_back(f);
    }
    return r;
}

}  // namespace

TEST(AeroelasticStudy, AStableStretchNarrowerThanItsFoldsErrorBarsIsNoSnap)
{
    AeroelasticStudyResult narrow = slivered(0.003, 0.14);
    markUnresolvedStretches(narrow);
    for (const auto& f : narrow.folds) EXPECT_EQ(f.kind, "unresolvedStretch");
    // the stretch's stable segments (points 3 -> 4) are listed
    ASSERT_FALSE(narrow.unresolvedStretchPoints.empty());
    EXPECT_NE(std::find(narrow.unresolvedStretchPoints.begin(), narrow.unresolvedStretchPoints.end(),
                        std::make_pair(0, 4)),
              narrow.unresolvedStretchPoints.end());
    // Wider than the two folds' model and noise bars (2 x 0.14): two snaps,
    // however large the mesh part of the bars.
    AeroelasticStudyResult wide = slivered(0.4, 0.14);
    markUnresolvedStretches(wide);
    EXPECT_EQ(wide.folds[0].kind, "snapBack");
    EXPECT_EQ(wide.folds[1].kind, "snapThrough");
    EXPECT_TRUE(wide.unresolvedStretchPoints.empty());
    // The same narrow stretch with a model good to 1e-3 m/s is resolved.
    AeroelasticStudyResult sharp = slivered(0.003, 1e-4);
    for (auto& f : sharp.folds) f.error.noise = 1e-4;
    markUnresolvedStretches(sharp);
    EXPECT_EQ(sharp.folds[1].kind, "snapThrough");
}
