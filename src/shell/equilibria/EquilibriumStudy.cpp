// SPDX-License-Identifier: GPL-3.0-or-later
#include "equilibria/EquilibriumStudy.hpp"

#include "core/Error.hpp"
#include "core/Json.hpp"

#include <chrono>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>

namespace snapfoam::shell {

namespace {

double secondsSince(std::chrono::steady_clock::time_point t0)
{
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::ofstream openForWriting(const std::string& path)
{
    std::ofstream os(path);
    if (!os) throw InputError("cannot write " + path);
    os << std::setprecision(12);
    return os;
}

using json::Json;

// A state as {name: value} in kinematics order.
Json stateJson(const Kinematics& k, const Eigen::VectorXd& q)
{
    Json o = Json::object();
    for (int j = 0; j < k.size(); ++j) o[k.term(j).name] = json::number(q[j]);
    return o;
}

Json foldJson(const Kinematics& k, const std::optional<FoldPoint>& f)
{
    if (!f) return nullptr;
    return Json{{"load", json::number(f->load)},
                {"q", stateJson(k, f->q)},
                {"newtonIterations", f->iterations},
                {"residual", json::number(f->residual)}};
}

}  // namespace

void EquilibriumStudyOptions::validate() const
{
    requireFinite(firstLoad, "firstLoad");
    requireFinite(lastLoad, "lastLoad");
    if (!(lastLoad > firstLoad)) throw InputError("lastLoad must exceed firstLoad");
    if (loadCount < 2) throw InputError("nLoads must be at least 2");
    requirePositive(thresholdMaxLoad, "thresholdMaxLoad");
    if (thresholdSweepCount < 11) throw InputError("thresholdSweepCount must be at least 11");
    requirePositive(largeRotationMaxLoad, "largeRotationMaxLoad");
}

EquilibriumStudyResult runEquilibriumStudy(const ShellEnergyModel& model, const EquilibriumStudyOptions& options)
{
    options.validate();
    EquilibriumStudyResult r;
    const EquilibriumFinder finder(model);
    const Eigen::VectorXd tip = shallowTipLoadDirection(model);

    auto t0 = std::chrono::steady_clock::now();
    r.sweep = sweepLoad(finder, tip, options.firstLoad, options.lastLoad, options.loadCount);
    r.sweepSeconds = secondsSince(t0);

    t0 = std::chrono::steady_clock::now();
    r.shallow = locateBistabilityThresholds(model, finder, tip, options.thresholdMaxLoad, options.thresholdSweepCount);
    r.thresholdSeconds = secondsSince(t0);

    t0 = std::chrono::steady_clock::now();
    const LargeRotationTipLoad load(model.kinematics(), model.parameters().planform);
    ContinuationOptions c;
    c.lambdaMin = -1e-9;
    c.lambdaMax = options.largeRotationMaxLoad;
    c.lambdaScale = 10.0;
    r.largeRotation = continueEquilibria(model, load, r.shallow.unloaded.q, 0.0, c);
    const LargeRotationFollowerTipLoad follower(model.kinematics(), model.parameters().planform);
    r.largeRotationFollower = continueEquilibria(model, follower, r.shallow.unloaded.q, 0.0, c);
    r.continuationSeconds = secondsSince(t0);
    return r;
}

void writeBranchesCsv(const std::string& path, const ShellEnergyModel& model, const EquilibriumStudyResult& r)
{
    std::ofstream os = openForWriting(path);
    const Kinematics& k = model.kinematics();
    os << "F_N,branch,stable";
    for (const auto& t : k.terms()) os << ',' << t.name;
    os << ",tipDeflection_m,smallestEigenvalue_J\n";
    const double Lx = model.parameters().planform.Lx;
    for (const auto& p : r.sweep.points) {
        os << p.load << ',' << p.branch << ',' << (p.state.stable ? 1 : 0);
        for (int j = 0; j < k.size(); ++j) os << ',' << p.state.q[j];
        os << ',' << k.w(p.state.q, Lx, 0.0) << ',' << p.state.smallestEigenvalue << '\n';
    }
}

void writeContinuationCsv(const std::string& path, const ShellEnergyModel& model, const ContinuationResult& r)
{
    std::ofstream os = openForWriting(path);
    const Kinematics& k = model.kinematics();
    const LargeRotationTipLoad height(k, model.parameters().planform);
    os << "F_N";
    for (const auto& t : k.terms()) os << ',' << t.name;
    os << ",tipHeight_m,stable,smallestEigenvalue_J\n";
    for (const auto& p : r.points) {
        os << p.lambda;
        for (int j = 0; j < k.size(); ++j) os << ',' << p.q[j];
        os << ',' << height.tipHeight(p.q) << ',' << (p.stable ? 1 : 0) << ',' << p.smallestEigenvalue << '\n';
    }
}

namespace {

// One continuation's thresholds: the first fold met when loading (a load
// maximum) is the snap-through, the next load minimum the snap-back.
Json continuationJson(const Kinematics& k, const ContinuationResult& lr, const std::string& method)
{
    Json F2 = nullptr, F1 = nullptr;
    for (std::size_t i = 0; i < lr.folds.size(); ++i) {
        if (lr.foldIsMaximum[i] && F2.is_null()) F2 = json::number(lr.folds[i].lambda);
        else if (!lr.foldIsMaximum[i] && !F2.is_null() && F1.is_null()) F1 = json::number(lr.folds[i].lambda);
    }
    Json folds = Json::array();
    for (std::size_t i = 0; i < lr.folds.size(); ++i)
        folds.push_back({{"load", json::number(lr.folds[i].lambda)},
                         {"q", stateJson(k, lr.folds[i].q)},
                         {"loadMaximum", lr.foldIsMaximum[i] != 0}});
    return Json{{"method", method},
                {"F1", F1},
                {"F2", F2},
                {"folds", folds},
                {"maxLoadTraced", json::number(lr.points.empty() ? 0.0 : lr.points.back().lambda)},
                {"stopReason", lr.stopReason}};
}

}  // namespace

// Keys as before the move to nlohmann::json; numbers are now written
// round-trip and non-finite ones as null (F1, F2 and the folds are null
// when they do not exist).
void writeThresholdsJson(const std::string& path, const ShellEnergyModel& model, const EquilibriumStudyResult& r)
{
    const Kinematics& k = model.kinematics();
    const auto& s = r.shallow;
    const auto F = [](const std::optional<FoldPoint>& f) { return f ? json::number(f->load) : Json(nullptr); };
    Json t;
    t["description"] = "tip dead load at (Lx, 0), F > 0 opens the shell; loads in N, q in SI units";
    t["F1"] = F(s.snapBack);
    t["F2"] = F(s.snapThrough);
    t["unloaded"] = stateJson(k, s.unloaded.q);
    t["unloadedStableEquilibria"] = s.unloadedStableCount;
    t["monostableUnloaded"] = s.unloadedStableCount == 1;
    t["shallowDeadLoad"] = Json{{"method", "stable branches followed to their ends (Newton), folds by Newton on the extended system, landing exhaustive"},
                                {"F1", F(s.snapBack)},
                                {"F2", F(s.snapThrough)},
                                {"snapBackFold", foldJson(k, s.snapBack)},
                                {"snapThroughFold", foldJson(k, s.snapThrough)},
                                {"note", s.note}};
    t["largeRotationDeadLoad"] = continuationJson(
        k, r.largeRotation,
        "force fixed along -z at S(Lx, 0) of the large-rotation surface, pseudo-arclength continuation");
    t["largeRotationFollowerLoad"] = continuationJson(
        k, r.largeRotationFollower,
        "force along -n(Lx, 0), turning with the tip of the large-rotation surface (non-conservative; "
        "folds exact, stability from the symmetric part only)");
    t["model"] = Json{{"airyOrder", model.airyOrder()}, {"coordinates", k.size()}};
    t["timing_s"] = Json{{"sweep", json::number(r.sweepSeconds)},
                         {"thresholds", json::number(r.thresholdSeconds)},
                         {"largeRotationContinuation", json::number(r.continuationSeconds)}};
    json::writeFile(path, t);
}

std::string summarise(const ShellEnergyModel& model, const EquilibriumStudyResult& r)
{
    std::ostringstream os;
    os << std::setprecision(6);
    const Kinematics& k = model.kinematics();
    const auto& s = r.shallow;
    os << "Unloaded clamped shell: " << (s.unloadedStableCount == 1 ? "monostable" : "NOT monostable") << ", q = (";
    for (int j = 0; j < k.size(); ++j) os << (j ? ", " : "") << k.term(j).name << " " << s.unloaded.q[j];
    os << ")\n";
    os << "Shallow tip dead load:\n";
    os << "  F2 (snap-through, curled branch ends) = "
       << (s.snapThrough ? std::to_string(s.snapThrough->load) + " N" : "none") << '\n';
    os << "  F1 (snap-back, opened branch ends)    = "
       << (s.snapBack ? std::to_string(s.snapBack->load) + " N" : "none") << '\n';
    if (!s.note.empty()) os << "  note: " << s.note << '\n';
    os << "  sweep: " << r.sweep.points.size() << " equilibria on " << r.sweep.branchCount << " branches";
    if (r.sweep.rejectedRoots) os << " (" << r.sweep.rejectedRoots << " roots REJECTED by the polish)";
    os << ", " << r.sweepSeconds * 1e3 << " ms\n";
    os << "Large-rotation tip dead load (continuation to " << (r.largeRotation.points.empty() ? 0.0 : r.largeRotation.points.back().lambda)
       << " N): " << r.largeRotation.folds.size() << " fold(s)";
    for (std::size_t i = 0; i < r.largeRotation.folds.size(); ++i) os << (i ? ", " : " at ") << r.largeRotation.folds[i].lambda << " N";
    if (r.largeRotation.folds.empty()) os << ": no snap-through under this load description";
    os << '\n';
    os << "Large-rotation tip follower load (along -n): " << r.largeRotationFollower.folds.size() << " fold(s)";
    for (std::size_t i = 0; i < r.largeRotationFollower.folds.size(); ++i)
        os << (i ? ", " : " at ") << r.largeRotationFollower.folds[i].lambda << " N";
    os << '\n';
    return os.str();
}

}  // namespace snapfoam::shell
