// SPDX-License-Identifier: GPL-3.0-or-later
#include "aero/AeroShellStates.hpp"

#include "core/Error.hpp"
#include "core/Format.hpp"
#include "equilibria/Continuation.hpp"
#include "equilibria/Equilibria.hpp"
#include "equilibria/FrozenLoadStudy.hpp"
#include "equilibria/LoadSweep.hpp"
#include "equilibria/LocalMinimiser.hpp"
#include "equilibria/UnloadedStates.hpp"
#include "loads/LoadModel.hpp"

#include <Eigen/Dense>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <iomanip>
#include <map>
#include <optional>
#include <sstream>

namespace snapfoam::shell {

namespace {

// FNV-1a 64: a stable, dependency-free hash (a cache key, not a checksum
// against tampering).
class Hash {
public:
    void bytes(const void* p, std::size_t n)
    {
        const auto* b = static_cast<const unsigned char*>(p);
        for (std::size_t i = 0; i < n; ++i) h_ = (h_ ^ b[i]) * 0x100000001b3ULL;
    }
    void add(double v) { bytes(&v, sizeof v); }
    void add(int v) { bytes(&v, sizeof v); }
    void add(const std::string& s) { add(static_cast<int>(s.size())); bytes(s.data(), s.size()); }
    void add(const Eigen::VectorXd& v)
    {
        add(static_cast<int>(v.size()));
        for (Eigen::Index i = 0; i < v.size(); ++i) add(v[i]);
    }
    std::string hex() const
    {
        std::ostringstream os;
        os << std::hex << std::setw(16) << std::setfill('0') << h_;
        return os.str();
    }

private:
    std::uint64_t h_ = 0xcbf29ce484222325ULL;
};

std::string fmt(double v) { return formatNumber(v); }

double tipRotation(const ShellEnergyModel& model, const Eigen::VectorXd& q)
{
    const Kinematics& k = model.kinematics();
    const double Lx = model.parameters().planform.Lx;
    double t = 0;
    for (int j = 0; j < k.size(); ++j) t += q[j] * k.termAt(j, Lx, 0.0).wx;
    return t;
}

// A dead load lambda c with c fixed: the load of a flow solve frozen in direction.
class FrozenLoad final : public LoadModel {
public:
    explicit FrozenLoad(Eigen::VectorXd c) : c_(std::move(c)) {}
    Eigen::VectorXd forces(const Eigen::Ref<const Eigen::VectorXd>&) const override { return c_; }
    Eigen::MatrixXd forceJacobian(const Eigen::Ref<const Eigen::VectorXd>&) const override
    {
        return Eigen::MatrixXd::Zero(c_.size(), c_.size());
    }
    std::string name() const override { return "frozenDirection"; }

private:
    Eigen::VectorXd c_;
};

// The points of a trace split at its folds: stretch k lies between fold k - 1 and fold k.
std::vector<std::vector<const ContinuationPoint*>> stretchesOf(const ContinuationResult& r)
{
    std::vector<std::vector<const ContinuationPoint*>> out(1);
    std::size_t fold = 0;
    for (std::size_t i = 0; i < r.points.size(); ++i) {
        out.back().push_back(&r.points[i]);
        while (fold < r.foldAfterPoint.size() && r.foldAfterPoint[fold] == static_cast<int>(i)) {
            out.emplace_back();
            ++fold;
        }
    }
    while (!out.empty() && out.back().empty()) out.pop_back();
    return out;
}

// A continuation that retries with shorter steps where a fold is not located
// or the corrector fails (as shellEquilibria's tip-load study does).
ContinuationResult traceWithRetries(const ShellEnergyModel& model, const LoadModel& load, const Eigen::VectorXd& q0,
                                    double lambda0, ContinuationOptions o)
{
    for (int attempt = 0;; ++attempt) {
        try {
            return continueEquilibria(model, load, q0, lambda0, o);
        } catch (const ConvergenceError&) {
            if (attempt == 3) throw;
            o.initialStep *= 0.25;
            o.maxStep *= 0.25;
        }
    }
}

// Opened tip-load seeds for any kinematics: the shallow tip dead load traced
// from the most curled unloaded state through its folds; every mostly stable
// stretch but the first (the curled one) gives three seeds (near both ends
// and in the middle); a stable crossing of F = 0 is an unloaded state.
void tipLoadPathSeeds(const ShellEnergyModel& model, AeroShellStates& s)
{
    const Eigen::VectorXd scale = model.coordinateScale();
    Eigen::VectorXd q0 = s.unloaded.front();
    for (const auto& q : s.unloaded)
        if (tipRotation(model, q) > tipRotation(model, q0)) q0 = q;
    const ShallowTipLoad tip(model.kinematics(), model.parameters().planform);
    ContinuationOptions c;
    constexpr double maxLoad = 200;  // N, as the exhaustive thresholds' search range
    c.lambdaMin = -maxLoad;          // an opened branch that survives unloading ends at F1 < 0
    c.lambdaMax = maxLoad;
    c.lambdaScale = 10.0;
    c.maxSteps = 40000;
    c.maxFolds = 20;
    const ContinuationResult path = traceWithRetries(model, tip, q0, 0.0, c);
    const auto stretches = stretchesOf(path);
    // The curled stretch covers [0, F2] (to the end of the range without a
    // fold); the opened states are those that coexist with it: stable points
    // of the other stretches at loads in that range (as the exhaustive seeds,
    // between F1 and F2), not the far stretches of large loads.
    double curledHi = 0;
    for (const auto* p : stretches.front()) curledHi = std::max(curledHi, p->lambda);
    int opened = 0;
    for (std::size_t k = 1; k < stretches.size(); ++k) {
        std::vector<const ContinuationPoint*> stable;
        int inRange = 0;
        for (const auto* p : stretches[k]) {
            if (!(p->lambda >= 0 && p->lambda <= curledHi)) continue;
            ++inRange;
            if (p->stable) stable.push_back(p);
        }
        if (stable.size() < 3 || 2 * static_cast<int>(stable.size()) <= inRange) continue;
        ++opened;
        for (const double at : {0.05, 0.5, 0.95}) {
            const ContinuationPoint& p = *stable[static_cast<std::size_t>(at * static_cast<double>(stable.size() - 1))];
            s.openedTipLoad.push_back({p.q, p.lambda,
                                       "the opened tip-load state at F = " + fmt(p.lambda) + " N (stretch "
                                           + std::to_string(k) + " of the traced tip-load path)"});
        }
    }
    s.openedMethod = "the shallow tip dead load traced by continuation from the most curled unloaded state to +-"
                     + fmt(maxLoad) + " N (" + std::to_string(path.points.size()) + " points, "
                     + std::to_string(path.folds.size()) + " folds, stopped: " + path.stopReason + "): "
                     + std::to_string(opened) + " stable stretch(es) other than the curled one within the curled "
                       "one's load range [0, " + fmt(curledHi) + "] N, 3 seeds each";
    if (opened == 0)
        s.notes.push_back("no opened tip-load seeds: the traced tip-load path has no stable stretch besides the curled "
                          "one at loads in [0, " + fmt(curledHi) + "] N (" + path.stopReason + ")");
    // Stable crossings of F = 0: unloaded states Newton's starts may miss.
    if (s.unloadedExhaustive) return;
    const EnergyPolynomial scaled = model.total().scaled(scale);
    int added = 0;
    for (std::size_t i = 1; i < path.points.size(); ++i) {
        const ContinuationPoint& a = path.points[i - 1];
        const ContinuationPoint& b = path.points[i];
        if ((a.lambda > 0) == (b.lambda > 0) || !(a.stable && b.stable) || a.lambda == b.lambda) continue;
        const double w = a.lambda / (a.lambda - b.lambda);
        const Eigen::VectorXd guess = (a.q + w * (b.q - a.q)).cwiseQuotient(scale);
        const MinimiserResult m =
            minimiseLoadedEnergy(scaled, Eigen::VectorXd::Zero(model.size()), guess, MinimiserOptions{});
        if (!m.converged) {
            s.notes.push_back("a stable crossing of F = 0 by the tip-load path near F-step " + std::to_string(i)
                              + " did not converge to a minimum (residual " + fmt(m.residual) + "): not added");
            continue;
        }
        const Eigen::VectorXd q = scale.asDiagonal() * m.x;
        bool known = false;
        for (const auto& o : s.unloaded) known = known || sameStableState(model, o, q);
        if (known) continue;
        s.unloaded.push_back(q);
        ++added;
    }
    if (added)
        s.unloadedMethod += "; and " + std::to_string(added)
                            + " more where the traced tip-load path crosses F = 0 on a stable stretch";
}

// The exhaustive opened tip-load seeds (the paper-structured energy): the
// stable states other than the curled one at 1.02 F1, between, and 0.98 F2.
void exhaustiveTipLoadSeeds(const ShellEnergyModel& model, const EquilibriumFinder& finder, AeroShellStates& s)
{
    const Eigen::VectorXd tip = shallowTipLoadDirection(model);
    const BistabilityThresholds t = findBistabilityThresholds(model, finder, tip, 200.0, 401);
    s.openedMethod = "exhaustive (every equilibrium of the tip load at 1.02 F1, (F1 + F2) / 2 and 0.98 F2)";
    if (!(t.snapBack && t.snapThrough)) {
        s.notes.push_back("no opened tip-load seeds: the tip load has no F1 and F2 within 200 N (" + t.note + ")");
        return;
    }
    const double F1 = t.snapBack->load, F2 = t.snapThrough->load;
    for (const double F : {1.02 * F1, 0.5 * (F1 + F2), 0.98 * F2}) {
        const EquilibriumSet set = finder.solve(F * tip);
        double curled = -1e300;
        for (const auto& o : set.equilibria)
            if (o.stable) curled = std::max(curled, tipRotation(model, o.q));
        for (const auto& e : set.equilibria) {
            if (!e.stable || tipRotation(model, e.q) >= curled) continue;
            s.openedTipLoad.push_back({e.q, F, "the opened tip-load state at F = " + fmt(F) + " N"});
        }
    }
}

}  // namespace

std::string shellModelKey(const ShellEnergyModel& model)
{
    Hash h;
    h.add(std::string("aeroShellStates v2"));
    const Kinematics& k = model.kinematics();
    for (const auto& t : k.terms()) {
        h.add(t.name);
        h.add(t.xPower), h.add(t.yPower), h.add(t.coefficient), h.add(t.xLegendre), h.add(t.yLegendre);
    }
    h.add(model.parameters().planform.Lx);
    h.add(model.parameters().planform.Ly);
    h.add(model.coordinateScale());
    // The energy itself: the laminate, the natural shape, the restraints and
    // the Airy order all enter only through its coefficients.
    for (const Monomial& m : model.total().monomials(0.0)) {
        for (int p : m.powers) h.add(p);
        h.add(m.coefficient);
    }
    return h.hex();
}

AeroShellStates computeAeroShellStates(const ShellEnergyModel& model)
{
    const auto t0 = std::chrono::steady_clock::now();
    AeroShellStates s;
    s.key = shellModelKey(model);
    const UnloadedStates u = findStableUnloadedStates(model);
    s.unloaded = u.states;
    s.unloadedExhaustive = u.exhaustive;
    s.unloadedMethod = u.method;
    std::optional<EquilibriumFinder> finder;
    try {
        finder.emplace(model);
    } catch (const InputError&) {
        // not quadratic in all coordinates but one: the traced path instead
    }
    try {
        if (finder) exhaustiveTipLoadSeeds(model, *finder, s);
        else tipLoadPathSeeds(model, s);
    } catch (const std::exception& e) {
        s.notes.push_back(std::string("no opened tip-load seeds: ") + e.what());
    }
    s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return s;
}

std::string frozenSeedsKey(const AerodynamicSample& sample, double lambdaMax)
{
    Hash h;
    h.add(sample.id);
    h.add(sample.q);
    h.add(Eigen::VectorXd(sample.forces / sample.lambda));
    h.add(lambdaMax);
    return sample.id + "-" + h.hex();
}

FrozenDirectionSeeds computeFrozenDirectionSeeds(const ShellEnergyModel& model, const AeroShellStates& states,
                                                 const AerodynamicSample& sample, double lambdaMax,
                                                 double distinctDistance)
{
    FrozenDirectionSeeds out;
    const Eigen::VectorXd c = sample.forces / sample.lambda;
    const Eigen::VectorXd scale = model.coordinateScale();
    const std::string whose = sample.id + "'s load frozen in direction";
    std::optional<EquilibriumFinder> finder;
    try {
        finder.emplace(model);
    } catch (const InputError&) {
    }
    if (finder) {
        // Every equilibrium over a sweep (exhaustive), one seed per branch.
        out.method = "exhaustive sweep (61 loads)";
        try {
            FrozenLoadOptions fo;
            fo.lambdaMin = 0;
            fo.lambdaMax = lambdaMax;
            fo.loadCount = 61;
            const FrozenLoadResult frozen = runFrozenLoadStudy(model, c, fo);
            std::map<int, std::vector<const SweepPoint*>> byBranch;
            for (const auto& p : frozen.sweep.points) byBranch[p.branch].push_back(&p);
            for (const auto& [id, points] : byBranch) {
                const SweepPoint& mid = *points[points.size() / 2];
                out.seeds.push_back({mid.state.q, mid.load, "an equilibrium of " + whose});
            }
        } catch (const std::exception& e) {
            out.note = std::string("no frozen-direction seeds from ") + sample.id + ": " + e.what();
        }
        return out;
    }
    // Any N: the frozen-direction path traced through its folds from every
    // unloaded state, and from the frozen equilibrium nearest the solved shape
    // (at the lambda that best holds it), which may lie on a branch not
    // connected to any unloaded state; one seed per stretch between folds.
    out.method = "continuation from the unloaded states and from the solved shape (not exhaustive)";
    const FrozenLoad load(c);
    ContinuationOptions o;
    o.lambdaScale = lambdaMax / 4;
    o.lambdaMin = -1e-9 * lambdaMax;
    o.lambdaMax = lambdaMax;
    o.initialStep = 0.02;
    o.maxStep = 0.08;
    // Bounded: at 36 coordinates a trace is ~1 ms a step, and this runs for
    // every solve (once: the seeds are kept with the shell states).
    o.maxSteps = 2000;
    o.maxFolds = 6;
    o.stopOnFailure = true;
    std::vector<std::string> failures;
    std::vector<Eigen::VectorXd> taken;
    std::vector<ContinuationResult> traces;
    auto addSeeds = [&](const ContinuationResult& r, const std::string& from) {
        if (r.stopReason.rfind("failed: ", 0) == 0) failures.push_back(from + ": " + r.stopReason);
        for (const auto& stretch : stretchesOf(r)) {
            const ContinuationPoint* mid = stretch[stretch.size() / 2];
            bool known = false;
            for (const auto& q : taken) known = known || (q - mid->q).cwiseQuotient(scale).norm() < distinctDistance;
            if (known) continue;
            taken.push_back(mid->q);
            out.seeds.push_back({mid->q, mid->lambda, "an equilibrium of " + whose + " (traced from " + from + ")"});
        }
    };
    for (std::size_t k = 0; k < states.unloaded.size(); ++k) {
        const std::string from = "unloaded state " + std::to_string(k);
        try {
            traces.push_back(continueEquilibria(model, load, states.unloaded[k], 0.0, o));
            addSeeds(traces.back(), from);
        } catch (const std::exception& e) {
            failures.push_back(from + ": " + e.what());
        }
    }
    // The frozen equilibrium near the solved shape: Newton on grad E(q) = lambda c
    // with lambda the least-squares holding value at the shape.
    const EnergyPolynomial energy = model.total().scaled(scale);
    const Eigen::VectorXd cs = c.cwiseProduct(scale);
    Eigen::VectorXd x = sample.q.cwiseQuotient(scale);
    const Eigen::VectorXd g = energy.gradient(x);
    const double lambda = g.dot(cs) / std::max(cs.squaredNorm(), 1e-300);
    if (!(lambda > 0 && lambda < lambdaMax)) {
        // the flow at this shape pushes the other way, or beyond the range: no such equilibrium
    } else {
        bool converged = false;
        const Eigen::VectorXd x0 = x;
        for (int it = 0; it < 40 && !converged; ++it) {
            const Eigen::VectorXd R = energy.gradient(x) - lambda * cs;
            if (!R.allFinite()) break;
            if (R.norm() < 1e-10 * (lambda * cs.norm() + 1e-300)) { converged = true; break; }
            const Eigen::VectorXd dx = energy.hessian(x).fullPivLu().solve(R);
            if (!dx.allFinite()) break;
            x -= std::min(1.0, 0.5 / std::max(dx.norm(), 1e-300)) * dx;
            if ((x - x0).norm() > 4 * (1 + x0.norm())) break;  // wandered off: no equilibrium near the shape
        }
        if (converged) {
            const Eigen::VectorXd q = scale.asDiagonal() * x;
            for (int direction : {+1, -1}) {
                ContinuationOptions od = o;
                od.initialDirection = direction;
                const std::string from = "the frozen equilibrium nearest " + sample.id + "'s shape ("
                                         + (direction > 0 ? "increasing" : "decreasing") + " lambda)";
                try {
                    traces.push_back(continueEquilibria(model, load, q, lambda, od));
                    addSeeds(traces.back(), from);
                } catch (const std::exception& e) {
                    failures.push_back(from + ": " + e.what());
                }
            }
        } else {
            failures.push_back("Newton from " + sample.id + "'s shape at its holding lambda did not converge");
        }
    }
    if (!failures.empty()) {
        out.note = "frozen-direction seeds from " + sample.id + " incomplete: ";
        for (std::size_t i = 0; i < failures.size(); ++i) out.note += (i ? "; " : "") + failures[i];
    }
    return out;
}

namespace {

json::Json seedJson(const AeroSeed& s)
{
    return {{"q", json::array(s.q)}, {"lambda", json::number(s.lambda)}, {"what", s.what}};
}

Eigen::VectorXd vectorFrom(const json::Json& j, int n, const std::string& what)
{
    const auto v = j.get<std::vector<double>>();
    if (static_cast<int>(v.size()) != n)
        throw InputError(what + ": a state with " + std::to_string(v.size()) + " coordinates, the kinematics has "
                         + std::to_string(n));
    return Eigen::Map<const Eigen::VectorXd>(v.data(), n);
}

AeroSeed seedFrom(const json::Json& j, int n, const std::string& what)
{
    return {vectorFrom(j.at("q"), n, what), j.at("lambda").get<double>(), j.at("what").get<std::string>()};
}

}  // namespace

json::Json aeroShellStatesJson(const AeroShellStates& s)
{
    json::Json j;
    j["description"] = "shape-only states of the aeroelastic study for one shell model (src/shell/aero/"
                       "AeroShellStates.hpp); recomputed when the key differs";
    j["key"] = s.key;
    j["unloaded"] = json::Json::array();
    for (const auto& q : s.unloaded) j["unloaded"].push_back(json::array(q));
    j["unloadedExhaustive"] = s.unloadedExhaustive;
    j["unloadedMethod"] = s.unloadedMethod;
    j["openedTipLoad"] = json::Json::array();
    for (const auto& o : s.openedTipLoad) j["openedTipLoad"].push_back(seedJson(o));
    j["openedMethod"] = s.openedMethod;
    j["notes"] = s.notes;
    j["seconds"] = s.seconds;
    j["frozen"] = json::Json::object();
    for (const auto& [key, f] : s.frozen) {
        json::Json e;
        e["method"] = f.method;
        e["note"] = f.note;
        e["seeds"] = json::Json::array();
        for (const auto& seed : f.seeds) e["seeds"].push_back(seedJson(seed));
        j["frozen"][key] = e;
    }
    return j;
}

AeroShellStates aeroShellStatesFromJson(const json::Json& j, int coordinates, const std::string& what)
{
    AeroShellStates s;
    try {
        s.key = j.at("key").get<std::string>();
        for (const auto& q : j.at("unloaded")) s.unloaded.push_back(vectorFrom(q, coordinates, what));
        if (s.unloaded.empty()) throw InputError(what + ": no unloaded state");
        s.unloadedExhaustive = j.at("unloadedExhaustive").get<bool>();
        s.unloadedMethod = j.at("unloadedMethod").get<std::string>();
        for (const auto& o : j.at("openedTipLoad")) s.openedTipLoad.push_back(seedFrom(o, coordinates, what));
        s.openedMethod = j.at("openedMethod").get<std::string>();
        s.notes = j.at("notes").get<std::vector<std::string>>();
        s.seconds = j.at("seconds").get<double>();
        for (const auto& [key, e] : j.at("frozen").items()) {
            FrozenDirectionSeeds f;
            f.method = e.at("method").get<std::string>();
            f.note = e.at("note").get<std::string>();
            for (const auto& seed : e.at("seeds")) f.seeds.push_back(seedFrom(seed, coordinates, what));
            s.frozen[key] = f;
        }
    } catch (const json::Json::exception& e) {
        throw InputError(what + ": not a record of the shell states (" + e.what() + ")");
    }
    for (const auto& q : s.unloaded)
        if (!q.allFinite()) throw InputError(what + ": a non-finite unloaded state");
    return s;
}

}  // namespace snapfoam::shell
