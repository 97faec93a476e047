// SPDX-License-Identifier: GPL-3.0-or-later
// The adaptive aeroelastic study for kinematics other than the paper's three
// coordinates: a 6-coordinate Legendre ansatz and the paper's terms on a soft
// root (clamp option, 4 coordinates), where neither the unloaded states nor
// the seeds nor the barrier can come from the exhaustive search. An oracle
// "flow" with a known load answers the study's requests; the folds and
// branches the study finds are checked against an independent computation:
// a quasi-static velocity sweep up and down in small steps, each state
// relaxed by implicit-Euler pseudo-time stepping of dq/dt = -(grad E - lambda c)
// (which settles on a state stable in the study's sense: every eigenvalue of
// K with a positive real part), snaps seen as jumps of the state.
// Also: complete is false while seeds are unexplored or a verification failed.
#include "aero/AeroShellStates.hpp"
#include "aero/AeroelasticStudy.hpp"
#include "core/Error.hpp"
#include "homotopy/AllEquilibria.hpp"
#include "loads/LoadModel.hpp"

#include <gtest/gtest.h>

#include <map>

#include <Eigen/Dense>
#include <cfenv>
#include <cmath>
#include <iostream>
#include <optional>

using namespace snapfoam::shell;

namespace {

const Planform kPlanform{};

// The complete degree-d Legendre family, even in y (docs/model.md 7.1; as
// in LegendreKinematicsTest): x^2 P_n(2x/Lx - 1) P_m(2y/Ly), n + m <= d - 2.
std::vector<PolynomialTerm> legendreFamily(int d)
{
    std::vector<PolynomialTerm> t;
    for (int deg = 2; deg <= d; ++deg)
        for (int m = 0; m <= deg - 2; m += 2) {
            const int n = deg - 2 - m;
            t.push_back({"p" + std::to_string(n) + "_" + std::to_string(m), 2, 0, 0.5, n, m});
        }
    return t;
}

// c(q) = area x (follower tip load): not conservative, shape-dependent.
class OracleFlow final : public LoadModel {
public:
    OracleFlow(const ShellEnergyModel& model, double area) : tip_(model.kinematics(), model.parameters().planform), area_(area) {}
    Eigen::VectorXd forces(const Eigen::Ref<const Eigen::VectorXd>& q) const override { return area_ * tip_.forces(q); }
    Eigen::MatrixXd forceJacobian(const Eigen::Ref<const Eigen::VectorXd>& q) const override
    {
        return area_ * tip_.forceJacobian(q);
    }
    std::string name() const override { return "oracle"; }

private:
    LargeRotationFollowerTipLoad tip_;
    double area_;
};

AeroelasticStudyOptions studyOptions()
{
    AeroelasticStudyOptions o;
    o.velocityMax = 45;
    o.solveVelocityMin = 5;
    o.velocityTolerance = 0.05;
    o.maxExploreSamples = 4;
    o.process.lengthScaleMin = 0.25;
    o.process.lengthScaleMax = 5;
    return o;
}

struct Oracle {
    ShellEnergyModel model;
    OracleFlow flow;
    AeroelasticStudyOptions options = studyOptions();

    Oracle(ShellEnergyModel m, double area) : model(std::move(m)), flow(model, area) {}

    double lambdaOf(double U) const { return 0.5 * options.density * U * U; }

    AerodynamicSample solve(const AeroRequest& r, int index) const
    {
        AerodynamicSample s;
        s.id = "s" + std::to_string(index);
        s.q = r.q;
        s.velocity = r.velocity;
        s.lambda = lambdaOf(r.velocity);
        s.forces = s.lambda * flow.forces(r.q);
        s.drag = s.lambda * 0.02;
        s.lift = -s.lambda * 0.01;
        s.kind = r.kind;
        return s;
    }

    // Rounds until complete or nothing is asked (the shell states computed once
    // and reused, as shellContinuation's cache does). Floating point
    // exceptions trap, as under OpenFOAM's FOAM_SIGFPE in shellContinuation
    // (an overflow there is a crash, not a NaN).
    AeroelasticStudyResult run(std::vector<AerodynamicSample>& samples, AeroShellStates& states, int budget) const
    {
        struct Trap {
            Trap() { feenableexcept(FE_DIVBYZERO | FE_INVALID | FE_OVERFLOW); }
            ~Trap() { fedisableexcept(FE_DIVBYZERO | FE_INVALID | FE_OVERFLOW); }
        } trap;
        for (int round = 0; round < 80; ++round) {
            AeroelasticStudyResult r = runAeroelasticStudy(model, samples, options, states);
            if (r.complete || r.requests.empty() || static_cast<int>(samples.size()) >= budget) return r;
            for (const auto& q : r.requests) samples.push_back(solve(q, static_cast<int>(samples.size())));
        }
        ADD_FAILURE() << "the study did not finish in 80 rounds";
        return {};
    }

    // Relaxes q at lambda: implicit Euler on dx/dt = -R(x) in scaled
    // coordinates (pseudo-time step growing as it settles); nullopt when it
    // does not settle.
    std::optional<Eigen::VectorXd> relax(Eigen::VectorXd q, double lambda) const
    {
        const Eigen::VectorXd s = model.coordinateScale();
        const EnergyPolynomial E = model.total().scaled(s);
        auto residual = [&](const Eigen::VectorXd& x) {
            return Eigen::VectorXd(E.gradient(x) - lambda * flow.forces(x.cwiseProduct(s)).cwiseProduct(s));
        };
        auto jacobian = [&](const Eigen::VectorXd& x) {
            return Eigen::MatrixXd(E.hessian(x) - lambda * s.asDiagonal() * flow.forceJacobian(x.cwiseProduct(s))
                                                      * s.asDiagonal());
        };
        Eigen::VectorXd x = q.cwiseQuotient(s);
        double h = 1e-3 / std::max(E.hessian(x).norm(), 1e-300);
        for (int step = 0; step < 4000; ++step) {
            const Eigen::VectorXd R = residual(x);
            const double size = E.hessian(x).norm() * (x.norm() + 1);
            if (R.norm() < 1e-10 * size) return x.cwiseProduct(s);
            // x1 = x - h R(x1): Newton on G(y) = y - x + h R(y)
            Eigen::VectorXd y = x;
            bool ok = false;
            for (int it = 0; it < 20; ++it) {
                const Eigen::VectorXd G = y - x + h * residual(y);
                if (G.norm() < 1e-12 * (1 + y.norm())) { ok = true; break; }
                const Eigen::MatrixXd J = Eigen::MatrixXd::Identity(x.size(), x.size()) + h * jacobian(y);
                y -= J.fullPivLu().solve(G);
                if (!y.allFinite()) break;
            }
            if (ok && (y - x).norm() < 0.2 * (1 + x.norm())) {
                x = y;
                h *= 2;
            } else {
                h *= 0.25;
            }
        }
        return std::nullopt;
    }

    // The quasi-static sweep from q0 over velocities (m/s, in order): the
    // relaxed states and, where the state jumps (scaled distance > jump), the
    // bracket of the snap.
    struct Sweep {
        std::vector<double> U;
        std::vector<Eigen::VectorXd> q;
        std::vector<std::pair<double, double>> snaps;
    };
    Sweep sweep(Eigen::VectorXd q, const std::vector<double>& velocities) const
    {
        Sweep out;
        const Eigen::VectorXd s = model.coordinateScale();
        for (const double U : velocities) {
            const auto r = relax(q, lambdaOf(U));
            if (!r) {
                ADD_FAILURE() << "the relaxation did not settle at U = " << U;
                break;
            }
            if (!out.q.empty() && (*r - out.q.back()).cwiseQuotient(s).norm() > 0.3)
                out.snaps.emplace_back(out.U.back(), U);
            out.U.push_back(U);
            out.q.push_back(*r);
            q = *r;
        }
        return out;
    }
};

std::vector<double> grid(double from, double to, double step)
{
    std::vector<double> v;
    const int n = static_cast<int>(std::round(std::abs(to - from) / step));
    for (int i = 0; i <= n; ++i) v.push_back(from + (to > from ? 1 : -1) * step * i);
    return v;
}

double tipRotation(const ShellEnergyModel& m, const Eigen::VectorXd& q)
{
    double t = 0;
    for (int j = 0; j < m.size(); ++j) t += q[j] * m.kinematics().termAt(j, m.parameters().planform.Lx, 0).wx;
    return t;
}

// A stable point of the study's diagram at U near q (scaled distance), on
// a stable stretch that covers U.
double distanceToStableDiagram(const AeroelasticStudyResult& r, const ShellEnergyModel& m, double U,
                               const Eigen::VectorXd& q)
{
    const Eigen::VectorXd s = m.coordinateScale();
    double best = 1e300;
    for (const auto& b : r.branches)
        for (std::size_t i = 0; i + 1 < b.points.size(); ++i) {
            const auto &a = b.points[i], &c = b.points[i + 1];
            if (!(a.stable && c.stable) || a.velocity == c.velocity) continue;
            if (!(std::min(a.velocity, c.velocity) <= U && U <= std::max(a.velocity, c.velocity))) continue;
            const double t = (U - a.velocity) / (c.velocity - a.velocity);
            best = std::min(best, (a.q + t * (c.q - a.q) - q).cwiseQuotient(s).norm());
        }
    return best;
}

// The study on the oracle against the sweeps: from the most curled unloaded
// state up to Umax (the snap-through: its first jump), then back down to 0
// from where it landed.
// solves (when given): the number of solves the study took.
void checkAgainstSweeps(const Oracle& o, const char* what, int budget, std::size_t* solves = nullptr)
{
    std::vector<AerodynamicSample> samples;
    AeroShellStates states = computeAeroShellStates(o.model);
    const AeroelasticStudyResult r = o.run(samples, states, budget);
    if (solves) *solves = samples.size();
    const std::string summary = summariseAeroelasticStudy(r);
    std::cout << "[ " << what << " ] " << samples.size() << " solves\n" << summary;
    ASSERT_TRUE(r.complete) << summary;
    EXPECT_TRUE(r.unexploredSeeds.empty());
    EXPECT_NE(r.barrierMethod.find("frozen-load path"), std::string::npos)
        << "this energy has no exhaustive search: " << r.barrierMethod;

    Eigen::VectorXd curled = states.unloaded.front();
    for (const auto& q : states.unloaded)
        if (tipRotation(o.model, q) > tipRotation(o.model, curled)) curled = q;
    const double Umax = o.options.velocityMax, step = 0.1;
    const auto up = o.sweep(curled, grid(0, Umax, step));
    ASSERT_FALSE(up.snaps.empty()) << what << ": the oracle must snap through below Umax for this test to mean anything";
    const auto [before, after] = up.snaps.front();
    // The study's snap-through: the lowest snapThrough fold, inside the sweep's bracket.
    const AeroFold* through = nullptr;
    for (const auto& f : r.folds)
        if (f.kind == "snapThrough" && (!through || f.point.velocity < through->point.velocity)) through = &f;
    ASSERT_NE(through, nullptr) << summary;
    EXPECT_GT(through->point.velocity, before - 0.05) << "sweep bracket [" << before << ", " << after << "]";
    EXPECT_LT(through->point.velocity, after + 0.05) << "sweep bracket [" << before << ", " << after << "]";
    std::size_t curledIndex = 0;
    for (std::size_t k = 0; k < r.unloaded.size(); ++k)
        if ((r.unloaded[k] - curled).norm() == 0) curledIndex = k;
    const AeroBranch& curledBranch = r.branches[static_cast<std::size_t>(through->branch)];
    EXPECT_EQ(curledBranch.origin, "branch of unloaded state " + std::to_string(curledIndex))
        << "the snap-through ends the branch of the most curled unloaded state";
    EXPECT_TRUE(through->verified) << summary;
    // It lands where the sweep landed: a stable state of another stretch of the diagram.
    EXPECT_GE(through->landingBranch, 0) << summary;
    std::size_t landed = 0;
    while (landed < up.U.size() && up.U[landed] < after - 1e-9) ++landed;
    ASSERT_LT(landed, up.q.size());
    EXPECT_LT(distanceToStableDiagram(r, o.model, up.U[landed], up.q[landed]), 0.05)
        << "the state the sweep lands on at " << up.U[landed] << " m/s is not a stable state of the diagram";
    // Every state of the sweeps before the snap and on the way back down is on the
    // diagram's stable branches (to the continuation's and the model's accuracy).
    const auto down = o.sweep(up.q.back(), grid(Umax, 0, step));
    for (std::size_t i = 0; i < up.U.size(); i += 20)
        EXPECT_LT(distanceToStableDiagram(r, o.model, up.U[i], up.q[i]), 0.05) << "up, U = " << up.U[i];
    for (std::size_t i = 0; i + 1 < down.U.size(); i += 20)
        EXPECT_LT(distanceToStableDiagram(r, o.model, down.U[i], down.q[i]), 0.05) << "down, U = " << down.U[i];
    // Snap-backs: the study has one on a stable stretch exactly where the
    // sweep down jumps (none here: the opened branch holds to U = 0).
    int snapBacks = 0;
    for (const auto& f : r.folds) snapBacks += f.kind == "snapBack";
    EXPECT_EQ(snapBacks, static_cast<int>(down.snaps.size())) << summary;
    // The opened unloaded state the sweep ends on is one of the study's, and
    // the shell is bistable from 0 to the snap-through.
    bool found = false;
    for (const auto& q : r.unloaded)
        found = found || (q - down.q.back()).cwiseQuotient(o.model.coordinateScale()).norm() < 1e-3;
    EXPECT_TRUE(found) << "the sweep down ends on an unloaded state the study does not have";
    ASSERT_TRUE(r.bistableInterval.has_value()) << summary;
    EXPECT_LT(r.bistableInterval->first, 0.1);
    EXPECT_NEAR(r.bistableInterval->second, through->point.velocity, 0.1);
    // The barrier of the frozen load on the curled branch: positive where found.
    int barriers = 0;
    for (const auto& p : curledBranch.points)
        if (std::isfinite(p.frozenLoadBarrier)) {
            ++barriers;
            EXPECT_GT(p.frozenLoadBarrier, 0.0) << "U = " << p.velocity;
        }
    EXPECT_GT(barriers, 0) << r.barrierMethod;
    if (o.model.size() <= 4) {
        // Few coordinates: the barrier against every equilibrium of the same
        // frozen load (total-degree homotopy, 81 paths for 4 coordinates). The
        // frozen load is lambda c(q) of the study's model of c, recovered from
        // the branch point's equilibrium: grad E(q) = lambda c(q) = Q.
        int compared = 0;
        for (const auto& p : curledBranch.points) {
            if (!std::isfinite(p.frozenLoadBarrier) || compared >= 3) continue;
            const Eigen::VectorXd Q = o.model.total().gradient(p.q);
            const AllEquilibria all = findAllEquilibria(o.model, Q);
            if (!all.complete()) continue;
            const double here = o.model.total().value(p.q) - Q.dot(p.q);
            double lowest = 1e300;
            for (const auto& e : all.equilibria)
                if (!e.stable) lowest = std::min(lowest, o.model.total().value(e.q) - Q.dot(e.q));
            EXPECT_NEAR(p.frozenLoadBarrier, lowest - here, 1e-6 * std::abs(lowest - here) + 1e-9)
                << "at U = " << p.velocity;
            ++compared;
        }
        EXPECT_GT(compared, 0);
    }
}

Oracle legendre()
{
    Oracle o(ShellEnergyModel(ShellParameters::paper(), Kinematics(legendreFamily(5), {}, kPlanform)), 0.05);
    o.options.velocityMax = 32;  // past the snap-through (about 24.4 m/s), below a steep stretch near 37 m/s
    return o;
}

Oracle softRoot()
{
    RootRestraints root;
    root.rootDisplacementStiffness = 1e5;  // Pa: curled and straight unloaded states (UnloadedStatesTest)
    Oracle o(ShellEnergyModel(ShellParameters::paper(), Kinematics::withRoot(Kinematics::paperAnsatz().terms(), root)),
             0.05);
    o.options.velocityMax = 32;
    return o;
}

// The soft root's study run to completion on the oracle: the samples, the
// shell-states cache and the result (bound by name in the tests below).
struct CompletedSoftRootStudy {
    Oracle o = softRoot();
    std::vector<AerodynamicSample> samples;
    AeroShellStates states = computeAeroShellStates(o.model);
    AeroelasticStudyResult done = o.run(samples, states, 120);
};

TEST(AeroelasticStudyAnyN, SixLegendreCoordinatesMatchTheQuasiStaticSweep) { checkAgainstSweeps(legendre(), "legendre 6", 120); }

TEST(AeroelasticStudyAnyN, SoftRootMatchesTheQuasiStaticSweep) { checkAgainstSweeps(softRoot(), "soft root", 120); }

// Extend solves placed ahead of the first untrusted point (extendLookahead):
// the same branches and folds as the quasi-static sweep, for fewer solves on
// a smooth load in six coordinates (44 against 31 when written).
TEST(AeroelasticStudyAnyN, ExtendLookaheadMatchesTheSweepForFewerSolves)
{
    std::size_t atThePoint = 0, looking = 0;
    checkAgainstSweeps(legendre(), "legendre 6, lookahead 0", 120, &atThePoint);
    Oracle ahead = legendre();
    ahead.options.extendLookahead = 0.5;
    checkAgainstSweeps(ahead, "legendre 6, lookahead 0.5", 120, &looking);
    EXPECT_LT(looking, atThePoint);
    AeroelasticStudyOptions bad = ahead.options;
    bad.extendLookahead = -0.1;
    EXPECT_THROW(bad.validate(), InputError);
}

// complete is false while a seed is unexplored, while a verification fails,
// and while a target has no verify solve close enough to it; each listed.
TEST(AeroelasticStudyAnyN, IncompleteWithUnexploredSeedsOrFailedVerification)
{
    CompletedSoftRootStudy study;
    auto& [o, samples, states, done] = study;
    ASSERT_TRUE(done.complete) << summariseAeroelasticStudy(done);
    ASSERT_FALSE(done.verifications.empty());

    AeroelasticStudyOptions strict = o.options;
    strict.verifyTolerance = 1e-9;  // below any solve's residual (the model's error)
    const auto failed = runAeroelasticStudy(o.model, samples, strict, states);
    EXPECT_FALSE(failed.complete);
    std::size_t byVerify = 0;  // extend solves that verified a target are not counted failed (next test)
    for (const auto& v : done.verifications) byVerify += v.sampleKind == "verify";
    ASSERT_GT(byVerify, 0u);
    EXPECT_EQ(failed.failedVerifications.size(), byVerify);
    for (const auto& r : failed.requests)
        EXPECT_EQ(r.kind, "verify") << "a failed verification is reported, not asked again; only the targets an "
                                       "extend solve had verified are asked";
    EXPECT_EQ(failed.requests.size(), done.verifications.size() - byVerify);

    AeroelasticStudyOptions far = o.options;
    far.verifyMatchDistance = 1e-14;  // no verify solve is at its target any more
    far.requestVerification = false;
    const auto unmatched = runAeroelasticStudy(o.model, samples, far, states);
    EXPECT_TRUE(unmatched.requests.empty());
    EXPECT_FALSE(unmatched.complete);
    EXPECT_TRUE(unmatched.covered) << "sampled and explored, only not verified";
    EXPECT_FALSE(unmatched.unverifiedTargets.empty());

    // No exploration budget: the opened tip-load and flat seeds stay unexplored.
    Oracle noBudget = softRoot();
    noBudget.options.maxExploreSamples = 0;
    std::vector<AerodynamicSample> fewer;
    const AeroelasticStudyResult r = noBudget.run(fewer, states, 120);
    EXPECT_TRUE(r.requests.empty()) << summariseAeroelasticStudy(r);
    EXPECT_FALSE(r.unexploredSeeds.empty()) << summariseAeroelasticStudy(r);
    EXPECT_FALSE(r.complete);
    EXPECT_FALSE(r.covered);
    bool named = false;
    for (const auto& why : r.incomplete) named = named || why.find("unexplored") != std::string::npos;
    EXPECT_TRUE(named);
}

// Any stored solve at a target verifies it when it meets the tolerance: the
// same solves relabelled "extend" verify the same targets; a verify solve that
// fails still decides its target; a failing extend solve is not counted for
// or against a target (it is asked again as a verify solve).
TEST(AeroelasticStudyAnyN, StoredSolvesOfAnyKindVerifyTheirTargets)
{
    CompletedSoftRootStudy study;
    auto& [o, samples, states, done] = study;
    ASSERT_TRUE(done.complete) << summariseAeroelasticStudy(done);
    std::map<std::string, std::string> kindOf;
    for (const auto& s : samples) kindOf[s.id] = s.kind;
    int byVerify = 0;
    for (const auto& v : done.verifications) {
        EXPECT_EQ(v.sampleKind, kindOf[v.sample]) << v.target;
        byVerify += v.sampleKind == "verify";
    }
    ASSERT_GT(byVerify, 0) << "the oracle study asks at least one verify solve";

    std::vector<AerodynamicSample> relabelled = samples;
    for (auto& s : relabelled)
        if (s.kind == "verify") s.kind = "extend";
    const auto reused = runAeroelasticStudy(o.model, relabelled, o.options, states);
    EXPECT_TRUE(reused.complete) << summariseAeroelasticStudy(reused);
    ASSERT_EQ(reused.verifications.size(), done.verifications.size());
    for (std::size_t k = 0; k < done.verifications.size(); ++k) {
        // the nearest passing solve: the old verify solve or one still nearer
        EXPECT_LE(reused.verifications[k].distance, done.verifications[k].distance) << done.verifications[k].target;
        EXPECT_EQ(reused.verifications[k].sampleKind, "extend") << done.verifications[k].target;
        EXPECT_TRUE(reused.verifications[k].passed);
    }

    AeroelasticStudyOptions strict = o.options;
    strict.verifyTolerance = 1e-9;  // below any solve's residual
    const auto failedVerify = runAeroelasticStudy(o.model, samples, strict, states);
    EXPECT_EQ(static_cast<int>(failedVerify.failedVerifications.size()), byVerify);
    const auto failedExtend = runAeroelasticStudy(o.model, relabelled, strict, states);
    EXPECT_TRUE(failedExtend.failedVerifications.empty()) << summariseAeroelasticStudy(failedExtend);
    EXPECT_EQ(failedExtend.unverifiedTargets.size(), done.verifications.size());
    int asked = 0;
    for (const auto& r : failedExtend.requests) asked += r.kind == "verify";
    // one solve for targets at one shape (see the next test)
    EXPECT_GT(asked, 0);
    EXPECT_LE(asked, static_cast<int>(done.verifications.size()));
    EXPECT_FALSE(failedExtend.complete);
}

// Without its verify solves the study asks one solve per shape, not per target:
// two targets at one shape (two folds close together, a fold and the branch
// part it lies in) share it, and once the asked solves are in, every target is
// verified.
TEST(AeroelasticStudyAnyN, OneVerifySolveServesTargetsAtOneShape)
{
    CompletedSoftRootStudy study;
    auto& [o, samples, states, done] = study;
    ASSERT_TRUE(done.complete) << summariseAeroelasticStudy(done);
    std::vector<AerodynamicSample> unverified;
    for (const auto& s : samples)
        if (s.kind != "verify") unverified.push_back(s);
    AeroelasticStudyOptions exact = o.options;
    exact.verifyTolerance = 1e-9;  // no extend solve verifies: every target must be asked for
    const auto asking = runAeroelasticStudy(o.model, unverified, exact, states);
    int asked = 0;
    for (const auto& r : asking.requests) asked += r.kind == "verify";
    EXPECT_EQ(asking.unverifiedTargets.size(), done.verifications.size());
    ASSERT_GT(asked, 0);
    EXPECT_LT(asked, static_cast<int>(asking.unverifiedTargets.size()))
        << "the soft root's fold lies in a branch part: one solve for both";
    for (const auto& r : asking.requests)
        if (r.kind == "verify") unverified.push_back(o.solve(r, static_cast<int>(unverified.size())));
    const auto verified = runAeroelasticStudy(o.model, unverified, o.options, states);
    EXPECT_TRUE(verified.unverifiedTargets.empty()) << summariseAeroelasticStudy(verified);
    EXPECT_TRUE(verified.failedVerifications.empty()) << summariseAeroelasticStudy(verified);
}

// The cache record: the states read back are the states written, and a
// record of another model is refused by the study.
TEST(AeroelasticStudyAnyN, ShellStatesRoundTripAndKey)
{
    const Oracle o = softRoot();
    AeroShellStates s = computeAeroShellStates(o.model);
    const AeroShellStates back = aeroShellStatesFromJson(
        json::Json::parse(aeroShellStatesJson(s).dump()), o.model.size(), "test record");
    EXPECT_EQ(back.key, s.key);
    ASSERT_EQ(back.unloaded.size(), s.unloaded.size());
    for (std::size_t i = 0; i < s.unloaded.size(); ++i) EXPECT_EQ(back.unloaded[i], s.unloaded[i]);
    ASSERT_EQ(back.openedTipLoad.size(), s.openedTipLoad.size());
    EXPECT_THROW(aeroShellStatesFromJson(json::Json::parse(aeroShellStatesJson(s).dump()), o.model.size() + 1, "x"),
                 InputError);
    // a thicker laminate is another model: another key, refused
    ShellParameters thick = ShellParameters::paper();
    thick.stiffness.D *= 1.1 * 1.1 * 1.1;
    const ShellEnergyModel other(thick, o.model.kinematics());
    EXPECT_NE(shellModelKey(other), s.key);
    EXPECT_THROW(runAeroelasticStudy(other, {}, o.options, s), InputError);
    EXPECT_EQ(shellModelKey(o.model), s.key) << "the key must not depend on anything but the model";
}

}  // namespace
