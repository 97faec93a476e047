// SPDX-License-Identifier: GPL-3.0-or-later
#include "equilibria/LoadSweep.hpp"

#include "core/Error.hpp"
#include "loads/LoadModel.hpp"

#include <algorithm>
#include <limits>

namespace snapfoam::shell {

Eigen::VectorXd shallowTipLoadDirection(const ShellEnergyModel& model)
{
    // One definition of the paper's tip load: the load model's (constant) forces.
    return ShallowTipLoad(model.kinematics(), model.parameters().planform).forces(Eigen::VectorXd::Zero(model.size()));
}

LoadSweepResult sweepLoad(const EquilibriumFinder& finder, const Eigen::Ref<const Eigen::VectorXd>& direction,
                          double first, double last, int count)
{
    requireFinite(first, "first load of the sweep");
    requireFinite(last, "last load of the sweep");
    if (count < 2) throw InputError("a load sweep needs at least 2 loads, got " + std::to_string(count));
    if (!(last > first)) throw InputError("the last load of the sweep must exceed the first");
    LoadSweepResult out;
    const Eigen::VectorXd& scale = finder.scale();
    // Branch bookkeeping: the last scaled state of every branch alive at the previous load.
    std::vector<std::pair<int, Eigen::VectorXd>> alive;
    for (int k = 0; k < count; ++k) {
        const double F = first + (last - first) * k / (count - 1);
        const EquilibriumSet set = finder.solve(F * direction);
        out.rejectedRoots += set.rejected;
        const std::size_t m = set.equilibria.size();
        std::vector<int> ids(m, -1);
        // Greedy matching, nearest pairs first: a pair of equilibria born at a
        // fold is far from every existing branch and gets new ids.
        std::vector<std::tuple<double, std::size_t, std::size_t>> pairs;
        for (std::size_t i = 0; i < m; ++i)
            for (std::size_t a = 0; a < alive.size(); ++a)
                pairs.emplace_back((set.equilibria[i].q.cwiseQuotient(scale) - alive[a].second).norm(), i, a);
        std::sort(pairs.begin(), pairs.end());
        std::vector<bool> usedAlive(alive.size(), false);
        int matched = 0;
        const int maxMatches = static_cast<int>(std::min(m, alive.size()));
        for (const auto& [d, i, a] : pairs) {
            if (matched == maxMatches) break;
            if (ids[i] >= 0 || usedAlive[a]) continue;
            ids[i] = alive[a].first;
            usedAlive[a] = true;
            ++matched;
        }
        std::vector<std::pair<int, Eigen::VectorXd>> next;
        for (std::size_t i = 0; i < m; ++i) {
            if (ids[i] < 0) ids[i] = out.branchCount++;
            next.emplace_back(ids[i], set.equilibria[i].q.cwiseQuotient(scale));
            out.points.push_back({F, ids[i], set.equilibria[i]});
        }
        alive = std::move(next);
    }
    return out;
}

namespace {

// The state of branch `id` with the largest (or smallest) load.
const SweepPoint* branchEnd(const LoadSweepResult& sweep, int id, bool largestLoad)
{
    const SweepPoint* best = nullptr;
    for (const auto& p : sweep.points)
        if (p.branch == id && (!best || (largestLoad ? p.load > best->load : p.load < best->load))) best = &p;
    return best;
}

// The equilibrium of another branch at the same load, nearest to `end`:
// the partner it merges with at the fold.
const SweepPoint* foldPartner(const LoadSweepResult& sweep, const SweepPoint& end, const Eigen::VectorXd& scale)
{
    const SweepPoint* best = nullptr;
    double bestDistance = std::numeric_limits<double>::infinity();
    for (const auto& p : sweep.points) {
        if (p.load != end.load || p.branch == end.branch) continue;
        const double d = (p.state.q - end.state.q).cwiseQuotient(scale).norm();
        if (d < bestDistance) { bestDistance = d; best = &p; }
    }
    return best;
}

}  // namespace

FoldPoint locateFoldAtBranchEnd(const FoldLocator& folds, const EquilibriumFinder& finder,
                                const LoadSweepResult& sweep, const SweepPoint& end)
{
    const SweepPoint* partner = foldPartner(sweep, end, finder.scale());
    if (!partner) return folds.locate(end.state.q, end.load);
    return folds.locateFromPair(finder, end.state.q, partner->state.q, end.load);
}

BistabilityThresholds findBistabilityThresholds(const ShellEnergyModel& model, const EquilibriumFinder& finder,
                                                const Eigen::Ref<const Eigen::VectorXd>& direction,
                                                double maxLoad, int count)
{
    requirePositive(maxLoad, "maximum load of the threshold search");
    BistabilityThresholds out;
    const EquilibriumSet unloaded = finder.solve(Eigen::VectorXd::Zero(model.size()));
    for (const auto& e : unloaded.equilibria)
        if (e.stable) {
            if (out.unloadedStableCount == 0) out.unloaded = e;
            ++out.unloadedStableCount;
        }
    if (out.unloadedStableCount == 0) throw ConvergenceError("the unloaded shell has no stable equilibrium");

    const LoadSweepResult sweep = sweepLoad(finder, direction, 0.0, maxLoad, count);
    int first = -1;
    double bestDistance = std::numeric_limits<double>::infinity();
    for (const auto& p : sweep.points)
        if (p.load == 0.0) {
            const double d = (p.state.q - out.unloaded.q).cwiseQuotient(finder.scale()).norm();
            if (d < bestDistance) { bestDistance = d; first = p.branch; }
        }
    const FoldLocator folds(model, direction);
    const SweepPoint* top = branchEnd(sweep, first, true);
    if (!top || top->load >= maxLoad) {
        out.note = "the branch of the unloaded shell is still stable at the largest load searched ("
                   + std::to_string(maxLoad) + "): no snap-through below it";
        return out;
    }
    out.snapThrough = locateFoldAtBranchEnd(folds, finder, sweep, *top);

    // Where the shell lands: the stable equilibrium at the first load past the
    // fold (lowest energy if there are several).
    const double step = maxLoad / (count - 1);
    const SweepPoint* landing = nullptr;
    for (const auto& p : sweep.points)
        if (p.load > top->load && p.load <= top->load + 1.5 * step && p.state.stable
            && (!landing || p.state.energy < landing->state.energy))
            landing = &p;
    if (!landing) {
        out.note = "no stable equilibrium just past the snap-through load";
        return out;
    }
    const SweepPoint* bottom = branchEnd(sweep, landing->branch, false);
    if (bottom->load <= 0.0) {
        out.note = "the snapped branch stays stable down to zero load: no snap-back";
        return out;
    }
    out.snapBack = locateFoldAtBranchEnd(folds, finder, sweep, *bottom);
    return out;
}

}  // namespace snapfoam::shell
