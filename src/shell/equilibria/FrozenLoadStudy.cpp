// SPDX-License-Identifier: GPL-3.0-or-later
#include "equilibria/FrozenLoadStudy.hpp"

#include "core/Error.hpp"
#include "core/Json.hpp"

#include <algorithm>
#include <map>
#include <sstream>

namespace snapfoam::shell {

void FrozenLoadOptions::validate() const
{
    requireFinite(lambdaMin, "lambdaMin");
    requireFinite(lambdaMax, "lambdaMax");
    if (!(lambdaMax > lambdaMin))
        throw InputError("lambdaMax (" + std::to_string(lambdaMax) + ") must exceed lambdaMin ("
                         + std::to_string(lambdaMin) + ")");
    if (loadCount < 3) throw InputError("nLoads must be at least 3, got " + std::to_string(loadCount));
    if (lambda) requireFinite(*lambda, "lambda");
}

FrozenLoadResult runFrozenLoadStudy(const ShellEnergyModel& model, const Eigen::Ref<const Eigen::VectorXd>& direction,
                                    const FrozenLoadOptions& options)
{
    options.validate();
    if (direction.size() != model.size())
        throw InputError("the load direction has " + std::to_string(direction.size()) + " components, the kinematics "
                         + std::to_string(model.size()) + " coordinates");
    if (!direction.allFinite() || direction.norm() == 0.0)
        throw InputError("the load direction must be finite and non-zero");
    FrozenLoadResult r;
    r.direction = direction;
    const EquilibriumFinder finder(model);
    const FoldLocator locator(model, direction);
    const Eigen::VectorXd& scale = finder.scale();
    r.sweep = sweepLoad(finder, direction, options.lambdaMin, options.lambdaMax, options.loadCount);

    // Branch extents and stability.
    std::map<int, FrozenLoadBranch> branches;
    std::map<int, std::pair<const SweepPoint*, const SweepPoint*>> ends;  // lowest, highest load
    for (const auto& p : r.sweep.points) {
        auto [it, fresh] = branches.try_emplace(p.branch);
        FrozenLoadBranch& b = it->second;
        if (fresh) { b.id = p.branch; b.lambdaFirst = b.lambdaLast = p.load; ends[p.branch] = {&p, &p}; }
        b.lambdaFirst = std::min(b.lambdaFirst, p.load);
        b.lambdaLast = std::max(b.lambdaLast, p.load);
        (p.state.stable ? b.stablePoints : b.unstablePoints) += 1;
        auto& e = ends[p.branch];
        if (p.load < e.first->load) e.first = &p;
        if (p.load > e.second->load) e.second = &p;
    }
    for (const auto& [id, b] : branches) r.branches.push_back(b);

    // Every branch end strictly inside the sweep is a fold; each fold ends two
    // branches, so it is found twice and kept once.
    const double first = r.sweep.points.front().load, last = r.sweep.points.back().load;
    for (const auto& [id, e] : ends) {
        for (const SweepPoint* end : {e.first, e.second}) {
            const bool atLow = end == e.first;
            if ((atLow && end->load <= first) || (!atLow && end->load >= last)) continue;
            const FoldPoint f = locateFoldAtBranchEnd(locator, finder, r.sweep, *end);
            bool known = false;
            for (const auto& k : r.folds)
                known = known
                        || (std::abs(k.lambda - f.load) <= 1e-9 * std::max(1.0, std::abs(f.load))
                            && (k.q - f.q).cwiseQuotient(scale).norm() < 1e-5);
            if (known) continue;
            FrozenLoadFold fold;
            fold.lambda = f.load;
            fold.q = f.q;
            fold.loadMaximum = !atLow;  // the branch ends at its largest load
            fold.residual = f.residual;
            r.folds.push_back(fold);
        }
    }
    std::sort(r.folds.begin(), r.folds.end(), [](const auto& a, const auto& b) { return a.lambda < b.lambda; });
    if (options.lambda) r.atLambda = finder.solve(*options.lambda * direction).equilibria;
    return r;
}

// frozenLoad.json: description, names, direction (c), lambdaRange [min, max],
// nLoads, folds [{lambda, q, loadMaximum, residual}] ascending, foldLoads
// [lambda...], branches [{id, lambdaFirst, lambdaLast, stable (true, false,
// or null when its points disagree), stablePoints, unstablePoints}],
// lambda (null unless asked), equilibriaAtLambda [{q, stable,
// smallestEigenvalue, energy}], stableAtLambda [q...], rejectedRoots.
// States are arrays in kinematics order (names). Non-finite numbers: null.
void writeFrozenLoadJson(const std::string& path, const ShellEnergyModel& model, const FrozenLoadOptions& options,
                         const FrozenLoadResult& r)
{
    using json::Json;
    Json names = Json::array();
    for (const auto& t : model.kinematics().terms()) names.push_back(t.name);
    Json folds = Json::array(), foldLoads = Json::array();
    for (const auto& f : r.folds) {
        folds.push_back({{"lambda", json::number(f.lambda)},
                         {"q", json::array(f.q)},
                         {"loadMaximum", f.loadMaximum},
                         {"residual", json::number(f.residual)}});
        foldLoads.push_back(json::number(f.lambda));
    }
    Json branches = Json::array();
    for (const auto& b : r.branches) {
        Json stable = nullptr;
        if (b.unstablePoints == 0) stable = true;
        else if (b.stablePoints == 0) stable = false;
        branches.push_back({{"id", b.id},
                            {"lambdaFirst", json::number(b.lambdaFirst)},
                            {"lambdaLast", json::number(b.lambdaLast)},
                            {"stable", stable},
                            {"stablePoints", b.stablePoints},
                            {"unstablePoints", b.unstablePoints}});
    }
    Json at = Json::array(), stableAt = Json::array();
    for (const auto& e : r.atLambda) {
        at.push_back({{"q", json::array(e.q)},
                      {"stable", e.stable},
                      {"smallestEigenvalue", json::number(e.smallestEigenvalue)},
                      {"energy", json::number(e.energy)}});
        if (e.stable) stableAt.push_back(json::array(e.q));
    }
    Json j;
    j["description"] = "dead load lambda c frozen in direction (c: generalised forces per unit lambda, SI); "
                       "every equilibrium by the exhaustive search, folds by Moore-Spence";
    j["names"] = names;
    j["direction"] = json::array(r.direction);
    j["lambdaRange"] = Json::array({json::number(options.lambdaMin), json::number(options.lambdaMax)});
    j["nLoads"] = options.loadCount;
    j["foldLoads"] = foldLoads;
    j["folds"] = folds;
    j["branches"] = branches;
    j["lambda"] = options.lambda ? json::number(*options.lambda) : Json(nullptr);
    j["equilibriaAtLambda"] = at;
    j["stableAtLambda"] = stableAt;
    j["rejectedRoots"] = r.sweep.rejectedRoots;
    json::writeFile(path, j);
}

std::string summariseFrozenLoad(const FrozenLoadResult& r)
{
    std::ostringstream os;
    os.precision(8);
    os << "Dead load lambda c, c = (";
    for (Eigen::Index j = 0; j < r.direction.size(); ++j) os << (j ? " " : "") << r.direction[j];
    os << "): " << r.branches.size() << " branch(es), " << r.folds.size() << " fold(s)";
    for (std::size_t i = 0; i < r.folds.size(); ++i)
        os << (i ? ", " : " at lambda = ") << r.folds[i].lambda << (r.folds[i].loadMaximum ? " (max)" : " (min)");
    os << '\n';
    if (!r.atLambda.empty()) {
        int stable = 0;
        for (const auto& e : r.atLambda) stable += e.stable;
        os << "  at the requested lambda: " << r.atLambda.size() << " equilibria, " << stable << " stable\n";
    }
    return os.str();
}

}  // namespace snapfoam::shell
