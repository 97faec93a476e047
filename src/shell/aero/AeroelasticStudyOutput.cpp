// SPDX-License-Identifier: GPL-3.0-or-later
// What an aeroelastic study writes (postProcessing/continuation/): branches.csv,
// folds.json, requests.json and the terminal summary. Kept apart from the
// study itself (AeroelasticStudy.cpp), which only computes.
#include "aero/AeroelasticStudy.hpp"

#include "core/Error.hpp"
#include "core/Format.hpp"
#include "core/Json.hpp"

#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>

namespace snapfoam::shell {

namespace {

std::string fmt(double v, int digits = 4) { return formatNumber(v, digits); }

}  // namespace

void writeAeroBranchesCsv(const std::string& path, const ShellEnergyModel& model, const AeroelasticStudyResult& r)
{
    std::ofstream os(path);
    if (!os) throw InputError("cannot write " + path);
    os << "branch,point,lambda,U";
    for (const auto& t : model.kinematics().terms()) os << ',' << t.name;
    os << ",drag,lift,dragSd,liftSd,tipRotation_deg,stable,smallestRealPart,complexPair,modelError,"
          "frozenLoadBarrier_J,frozenLoadStableStates,frozenLoadSmallestEigenvalue,marginToFold_m_s,"
          "staggeredGain,staggeredGainDominantReal\n";
    os << std::setprecision(10);
    for (const auto& b : r.branches) {
        // How close a snap is along the branch: for each point of a stable stretch
        // that ends at a fold, the velocity still to go to it (snap-through: the
        // fold's U minus the point's; snap-back: the point's minus the fold's);
        // empty where the stretch ends without a fold.
        std::vector<double> margin(b.points.size(), std::numeric_limits<double>::quiet_NaN());
        const auto n = static_cast<int>(b.points.size());
        for (const auto& f : r.folds) {
            if (f.branch != b.id || f.kind == "unstableFold" || f.kind == "unresolvedStretch") continue;
            const double sign = f.kind == "snapThrough" ? 1.0 : -1.0;
            for (int i = f.segment; i >= 0 && i < n && b.points[i].stable; --i)
                margin[i] = sign * (f.point.velocity - b.points[i].velocity);
            for (int i = f.segment + 1; i >= 0 && i < n && b.points[i].stable; ++i)
                margin[i] = sign * (f.point.velocity - b.points[i].velocity);
        }
        for (std::size_t i = 0; i < b.points.size(); ++i) {
            const auto& p = b.points[i];
            os << b.id << ',' << i << ',' << p.lambda << ',' << p.velocity;
            for (Eigen::Index j = 0; j < p.q.size(); ++j) os << ',' << p.q[j];
            os << ',' << p.drag << ',' << p.lift << ',' << p.dragSd << ',' << p.liftSd << ',' << p.tipRotationDeg << ','
               << (p.stable ? 1 : 0) << ',' << p.smallestRealPart << ',' << (p.complexPair ? 1 : 0) << ','
               << p.modelError << ',';
            if (std::isfinite(p.frozenLoadBarrier)) os << p.frozenLoadBarrier;
            os << ',' << p.frozenLoadStableStates << ',';
            if (std::isfinite(p.frozenLoadSmallestEigenvalue)) os << p.frozenLoadSmallestEigenvalue;
            os << ',';
            if (std::isfinite(margin[i])) os << margin[i];
            os << ',';
            if (!std::isnan(p.staggeredGain)) os << p.staggeredGain;  // inf at a frozen-load limit
            os << ',';
            if (std::isfinite(p.staggeredGainDominantReal)) os << p.staggeredGainDominantReal;
            os << '\n';
        }
    }
    if (!os) throw InputError("error while writing " + path);
}

namespace {

json::Json pointJson(const AeroBranchPoint& p)
{
    json::Json j;
    j["U"] = json::number(p.velocity);
    j["lambda"] = json::number(p.lambda);
    j["q"] = json::array(p.q);
    j["drag"] = json::number(p.drag);
    j["lift"] = json::number(p.lift);
    j["tipRotation_deg"] = json::number(p.tipRotationDeg);
    j["stable"] = p.stable;
    j["smallestRealPart"] = json::number(p.smallestRealPart);
    j["complexPair"] = p.complexPair;
    j["modelError"] = json::number(p.modelError);
    j["frozenLoadBarrier_J"] = json::number(p.frozenLoadBarrier);
    j["frozenLoadStableStates"] = p.frozenLoadStableStates;
    j["frozenLoadSmallestEigenvalue"] = json::number(p.frozenLoadSmallestEigenvalue);
    j["staggeredGain"] = json::number(p.staggeredGain);
    j["staggeredGainDominantReal"] = json::number(p.staggeredGainDominantReal);
    return j;
}

json::Json optionalNumber(const std::optional<double>& v) { return v ? json::number(*v) : json::Json(nullptr); }

// The frozen-load fields of one fold (FrozenLoadLimit.hpp; the meaning is
// written once, as folds.json frozenLoadLimitMeaning).
void addFrozenLoadLimit(json::Json& k, const AeroFold& f)
{
    const FrozenLoadLimit& l = f.frozenLoad;
    k["frozenLoadLimit_m_s"] = optionalNumber(l.velocity);
    k["frozenLoadGap_m_s"] = optionalNumber(l.gap);
    k["frozenLoadLimitStatus"] = l.status;
    k["frozenLoadLimitMethod"] = l.method;
    // errorBar_m_s never contains the gap (a model question, not an error of
    // the fold): false wherever there is a gap; and whether it is larger
    // than the bar, i.e. whether the two answers differ beyond the bar
    k["errorBarContainsFrozenLoadGap"] = l.gap ? json::Json(false) : json::Json(nullptr);
    k["frozenLoadGapExceedsErrorBar"] = l.gap ? json::Json(std::abs(*l.gap) > f.error.total) : json::Json(nullptr);
}

json::Json requestJson(const AeroRequest& q)
{
    json::Json j;
    j["q"] = json::array(q.q);
    j["U"] = json::number(q.velocity);
    j["kind"] = q.kind;
    j["reason"] = q.reason;
    return j;
}

}  // namespace

void writeAeroFoldsJson(const std::string& path, const ShellEnergyModel& model, const AeroelasticStudyOptions& options,
                        const AeroelasticStudyResult& r)
{
    json::Json j;
    j["complete"] = r.complete;
    j["covered"] = r.covered;
    j["incomplete"] = r.incomplete;
    j["coordinates"] = json::Json::array();
    for (const auto& t : model.kinematics().terms()) j["coordinates"].push_back(t.name);
    j["stability"] = "stable: every eigenvalue of K = Hess E - lambda dc/dq has a positive real part (no divergence; "
                     "flutter of a complex pair needs mass and damping, not modelled)";
    j["folds"] = json::Json::array();
    for (const auto& f : r.folds) {
        json::Json k = pointJson(f.point);
        k["branch"] = f.branch;
        k["kind"] = f.kind;
        k["loadMaximum"] = f.loadMaximum;
        k["stableBranchEnds"] = f.stableBranchEnds;
        k["stableUntil_m_s"] = json::number(f.stableUntil);
        k["complexPairBeforeFold"] = f.complexPairBeforeFold;
        k["landingBranch"] = f.landingBranch;
        k["landing"] = f.landing.size() ? json::array(f.landing) : json::Json(nullptr);
        k["errorBar_m_s"] = {{"model", json::number(f.error.model)}, {"noise", json::number(f.error.noise)},
                             {"mesh", json::number(f.error.mesh)}, {"total", json::number(f.error.total)}};
        k["U_meshCorrected"] = json::number(f.velocityMeshCorrected);
        k["verified"] = f.verified;
        k["residual"] = f.residual ? json::number(*f.residual) : json::Json(nullptr);
        k["verificationSample"] = f.verificationSample;
        addFrozenLoadLimit(k, f);
        j["folds"].push_back(k);
    }
    auto firstOf = [&](const std::string& kind) -> const AeroFold* {
        const AeroFold* best = nullptr;
        for (const auto& f : r.folds) {
            if (f.kind != kind) continue;
            // the first snap-through when loading (lowest), the last snap-back when unloading (highest)
            if (!best || (kind == "snapThrough" ? f.point.velocity < best->point.velocity
                                                : f.point.velocity > best->point.velocity))
                best = &f;
        }
        return best;
    };
    for (const std::string kind : {"snapThrough", "snapBack"}) {
        const AeroFold* f = firstOf(kind);
        j[kind + "_m_s"] = f ? json::number(f->point.velocity) : json::Json(nullptr);
        // beside each snap, the limit of the loops and the gap to it
        j[kind + "FrozenLoadLimit_m_s"] = f ? optionalNumber(f->frozenLoad.velocity) : json::Json(nullptr);
        j[kind + "FrozenLoadGap_m_s"] = f ? optionalNumber(f->frozenLoad.gap) : json::Json(nullptr);
    }
    j["frozenLoadLimitMeaning"] = frozenLoadLimitMeaning;
    j["bistableInterval_m_s"] = r.bistableInterval
                                    ? json::Json::array({r.bistableInterval->first, r.bistableInterval->second})
                                    : json::Json(nullptr);
    j["bistableIntervals_m_s"] = json::Json::array();
    for (const auto& [a, b] : r.bistableIntervals) j["bistableIntervals_m_s"].push_back({a, b});
    j["branches"] = json::Json::array();
    for (const auto& b : r.branches) {
        double lo = 1e300, hi = -1e300;
        for (const auto& p : b.points) { lo = std::min(lo, p.velocity); hi = std::max(hi, p.velocity); }
        // this branch's own events: null where it has none
        // (what: the fold's velocity, or its frozen-load limit or gap, one entry per fold)
        auto onBranch = [&](const std::string& kind, const char* what = "U") -> json::Json {
            json::Json out = json::Json::array();
            for (const auto& f : r.folds) {
                if (f.branch != b.id || f.kind != kind) continue;
                const std::string w = what;
                out.push_back(w == "U" ? json::number(f.point.velocity)
                              : w == "limit" ? optionalNumber(f.frozenLoad.velocity) : optionalNumber(f.frozenLoad.gap));
            }
            return out.empty() ? json::Json(nullptr) : out;
        };
        j["branches"].push_back({{"id", b.id}, {"origin", b.origin}, {"points", b.points.size()},
                                 {"U_range", {json::number(lo), json::number(hi)}}, {"stopReason", b.stopReason},
                                 {"needsSamples", b.needsSamples}, {"snapThrough_m_s", onBranch("snapThrough")},
                                 {"snapBack_m_s", onBranch("snapBack")},
                                 {"snapThroughFrozenLoadLimit_m_s", onBranch("snapThrough", "limit")},
                                 {"snapThroughFrozenLoadGap_m_s", onBranch("snapThrough", "gap")},
                                 {"snapBackFrozenLoadLimit_m_s", onBranch("snapBack", "limit")},
                                 {"snapBackFrozenLoadGap_m_s", onBranch("snapBack", "gap")}});
    }
    j["verifications"] = json::Json::array();
    for (const auto& v : r.verifications)
        j["verifications"].push_back({{"target", v.target}, {"sample", v.sample}, {"sampleKind", v.sampleKind}, {"U", v.velocity},
                                      {"distance", v.distance}, {"residual", v.residual}, {"passed", v.passed}});
    j["solves"] = json::Json::array();
    for (const auto& v : r.solveResiduals)
        j["solves"].push_back({{"sample", v.sample}, {"kind", v.kind}, {"U", v.velocity}, {"residual", v.residual},
                               {"forces", json::array(v.forces)}, {"holdingVelocity", json::number(v.holdingVelocity)},
                               {"misalignment", v.misalignment}});
    j["verifyTolerance"] = options.verifyTolerance;
    j["modelTolerance"] = options.modelTolerance;
    j["velocityTolerance_m_s"] = options.velocityTolerance;
    j["trustRadius"] = options.trustRadius;
    j["extendLookahead"] = options.extendLookahead;
    j["shapeMetric"] = options.shapeMetric;
    j["fitWeights"] = options.fitWeights;
    j["meshForceBias"] = options.meshForceBias;
    j["meshForceBiasUncertainty"] = options.meshForceBiasUncertainty;
    j["flowSolves"] = r.samples;
    j["scalingDifference"] = r.scalingDifference ? json::number(*r.scalingDifference) : json::Json(nullptr);
    j["model"] = {{"lengthScale", r.hyperparameters.lengthScale},
                  {"signalVariance", r.hyperparameters.signalVariance},
                  {"linearVariance", r.hyperparameters.linearVariance},
                  {"noiseVariance", r.hyperparameters.noiseVariance},
                  {"forcesNoise", r.forcesNoise.size() ? json::array(r.forcesNoise) : json::Json::array()}};
    j["pendingRequests"] = r.requests.size();
    j["unexploredSeeds"] = json::Json::array();
    for (const auto& u : r.unexploredSeeds)
        j["unexploredSeeds"].push_back({{"q", json::array(u.q)}, {"U", json::number(u.velocity)}, {"what", u.what}});
    j["failedVerifications"] = r.failedVerifications;
    j["unverifiedTargets"] = r.unverifiedTargets;
    j["unloaded"] = json::Json::array();
    for (const auto& q : r.unloaded) j["unloaded"].push_back(json::array(q));
    j["unloadedExhaustive"] = r.unloadedExhaustive;
    j["unloadedMethod"] = r.unloadedMethod;
    j["frozenLoadBarrierMethod"] = r.barrierMethod;
    j["roundSeconds"] = json::Json::object();
    for (const auto& [what, t] : r.seconds) j["roundSeconds"][what] = t;
    j["notes"] = r.notes;
    json::writeFile(path, j);
}

void writeAeroRequestsJson(const std::string& path, const AeroelasticStudyResult& r)
{
    json::Json j;
    j["complete"] = r.complete;
    j["incomplete"] = r.incomplete;
    j["requests"] = json::Json::array();
    for (const auto& q : r.requests) j["requests"].push_back(requestJson(q));
    json::writeFile(path, j);
}

std::string summariseAeroelasticStudy(const AeroelasticStudyResult& r)
{
    std::ostringstream os;
    os << std::setprecision(4);
    os << r.samples << " flow solves, " << r.branches.size() << " branches, " << r.folds.size() << " folds\n";
    for (const auto& b : r.branches)
        os << "  branch " << b.id << " (" << b.origin << "): " << b.points.size() << " points, " << b.stopReason << "\n";
    for (const auto& f : r.folds)
        os << "  " << f.kind << " on branch " << f.branch << " at U = " << f.point.velocity << " +- " << f.error.total
           << " m/s (mesh-corrected " << f.velocityMeshCorrected << "), "
           << (f.residual ? (f.verified ? "verified" : "verification FAILED") : "not verified yet")
           << (f.landingBranch >= 0 ? ", lands on branch " + std::to_string(f.landingBranch) : std::string())
           << (f.complexPairBeforeFold ? ", stable only up to " + fmt(f.stableUntil) + " m/s (a complex pair of K)"
                                       : std::string())
           << (f.frozenLoad.velocity ? "; frozen-load limit " + fmt(*f.frozenLoad.velocity) + " m/s (a loop snaps there; "
                                           "gap " + fmt(*f.frozenLoad.gap, 3) + " m/s, not in the error bar)"
               : f.frozenLoad.status == "minimumUpToFold" ? "; a frozen-load minimum up to the fold" : "")
           << "\n";
    for (const auto& [a, b] : r.bistableIntervals) os << "  bistable between " << a << " and " << b << " m/s\n";
    for (const auto& n : r.notes) os << "  note: " << n << "\n";
    for (const auto& v : r.failedVerifications) os << "  verification FAILED: " << v << "\n";
    for (const auto& u : r.unexploredSeeds)
        os << "  unexplored seed: " << u.what << " (U = " << u.velocity << " m/s)\n";
    if (!r.seconds.empty()) {
        os << "  round (s):";
        for (const auto& [what, t] : r.seconds) os << ' ' << what << ' ' << t;
        os << "\n";
    }
    if (r.complete) os << "complete\n";
    else {
        os << "NOT complete (" << r.requests.size() << " flow solves requested)";
        for (std::size_t i = 0; i < r.incomplete.size(); ++i) os << (i ? "; " : ": ") << r.incomplete[i];
        os << "\n";
    }
    return os.str();
}

}  // namespace snapfoam::shell
