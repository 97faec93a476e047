// SPDX-License-Identifier: GPL-3.0-or-later
#include "equilibria/LoadSweep.hpp"

#include "core/Error.hpp"
#include "equilibria/LocalMinimiser.hpp"
#include "loads/LoadModel.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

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

namespace {

// The unloaded stable state (the start of the loading path).
// Checked against a local minimisation from q = 0: the energy is bounded
// below, so a minimum exists, and the one Newton reaches must be among the
// exhaustive search's equilibria (a very wide planform once lost its stable
// roots in the elimination: a ConvergenceError saying so, not a wrong answer).
void findUnloaded(const EquilibriumFinder& finder, int n, BistabilityThresholds& out)
{
    const EquilibriumSet unloaded = finder.solve(Eigen::VectorXd::Zero(n));
    for (const auto& e : unloaded.equilibria)
        if (e.stable) {
            if (out.unloadedStableCount == 0) out.unloaded = e;
            ++out.unloadedStableCount;
        }
    const Eigen::VectorXd& scale = finder.scale();
    const MinimiserResult m = minimiseLoadedEnergy(finder.scaledEnergy(), Eigen::VectorXd::Zero(n),
                                                   Eigen::VectorXd::Zero(n), MinimiserOptions{});
    // The minimiser's own tolerance is loose on badly scaled energies (a stiff
    // support spring): polish its state as the search does before comparing.
    Eigen::VectorXd qm = m.x.cwiseProduct(scale);
    if (m.converged && finder.polish(qm, Eigen::VectorXd::Zero(n)) <= EquilibriumFinder::residualTolerance) {
        bool found = false;
        for (const auto& e : unloaded.equilibria)
            if ((e.q - qm).cwiseQuotient(scale).norm() <= 1e-6 * (1.0 + qm.cwiseQuotient(scale).norm())) found = true;
        if (!found) {
            std::ostringstream q;
            q << qm.transpose();
            throw ConvergenceError("the exhaustive equilibrium search missed a stable equilibrium of the unloaded "
                                   "shell that a local minimisation from q = 0 converged to (q = " + q.str() + "; "
                                   + std::to_string(unloaded.candidates) + " real roots of the elimination "
                                   "polynomial): its roots are lost for this shell, so the thresholds are not computed");
        }
    }
    if (out.unloadedStableCount == 0) throw ConvergenceError("the unloaded shell has no stable equilibrium");
}

// The thresholds read off `sweep` (loads 0 .. maxLoad, `count` of them):
// the branch of the unloaded state, its end, the landing branch and its end,
// each end's fold by Newton. With `brackets`, each fold must lie between
// its branch end and the next load of the sweep; the first that does not is
// described in *why (and the thresholds are incomplete).
void thresholdsFromSweep(const ShellEnergyModel& model, const EquilibriumFinder& finder,
                         const Eigen::Ref<const Eigen::VectorXd>& direction, const LoadSweepResult& sweep,
                         double maxLoad, int count, BistabilityThresholds& out, std::string* why)
{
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
        return;
    }
    const double step = maxLoad / (count - 1);
    // A fold belongs between the end of its branch and the next load; a
    // relative slack of 1e-9 of the step for Newton's last digits.
    auto inBracket = [&](double F, double from, double to) {
        const double slack = 1e-9 * step;
        return F >= std::min(from, to) - slack && F <= std::max(from, to) + slack;
    };
    out.snapThrough = locateFoldAtBranchEnd(folds, finder, sweep, *top);
    if (why && !inBracket(out.snapThrough->load, top->load, top->load + step)) {
        *why = "the snap-through fold located at F = " + std::to_string(out.snapThrough->load)
               + " is not between the end of its branch on the sweep (" + std::to_string(top->load)
               + ") and the next load";
        out.snapThrough.reset();
        return;
    }

    // Where the shell lands: the stable equilibrium at the first load past the
    // fold (lowest energy if there are several).
    const SweepPoint* landing = nullptr;
    for (const auto& p : sweep.points)
        if (p.load > top->load && p.load <= top->load + 1.5 * step && p.state.stable
            && (!landing || p.state.energy < landing->state.energy))
            landing = &p;
    if (!landing) {
        out.note = "no stable equilibrium just past the snap-through load";
        return;
    }
    const SweepPoint* bottom = branchEnd(sweep, landing->branch, false);
    if (bottom->load <= 0.0) {
        out.note = "the snapped branch stays stable down to zero load: no snap-back";
        return;
    }
    out.snapBack = locateFoldAtBranchEnd(folds, finder, sweep, *bottom);
    if (why && !inBracket(out.snapBack->load, bottom->load - step, bottom->load)) {
        *why = "the snap-back fold located at F = " + std::to_string(out.snapBack->load)
               + " is not between the end of its branch on the sweep (" + std::to_string(bottom->load)
               + ") and the load before it";
        out.snapBack.reset();
    }
}

}  // namespace

BistabilityThresholds findBistabilityThresholds(const ShellEnergyModel& model, const EquilibriumFinder& finder,
                                                const Eigen::Ref<const Eigen::VectorXd>& direction,
                                                double maxLoad, int count)
{
    requirePositive(maxLoad, "maximum load of the threshold search");
    BistabilityThresholds out;
    findUnloaded(finder, model.size(), out);
    const LoadSweepResult sweep = sweepLoad(finder, direction, 0.0, maxLoad, count);
    thresholdsFromSweep(model, finder, direction, sweep, maxLoad, count, out, nullptr);
    return out;
}

namespace {

// Natural-parameter continuation of a stable equilibrium of E(q) - F g.q (scaled
// coordinates) from (q, F) towards `end`: Euler predictor along dq/dF = H^-1 g,
// Newton corrector, and a step accepted only if Newton converged close to the
// prediction (within half the predicted move: no jump to another branch) at a
// positive definite Hessian (still the stable branch). Rejected steps halve;
// the branch is taken to end (at a fold) when the step falls below minStep.
struct BranchEnd {
    Eigen::VectorXd q;       // scaled, last accepted state
    double load = 0;         // its load
    double failedStep = 0;   // the last step that failed (the fold lies within it)
    bool reachedEnd = false;
    int steps = 0;
};

BranchEnd followStableBranch(const EnergyPolynomial& E, const Eigen::VectorXd& gs, Eigen::VectorXd q, double F,
                             double end, double initialStep, double minStep)
{
    const int n = E.size();
    const double direction = end > F ? 1.0 : -1.0;
    double e;
    Eigen::VectorXd grad(n), t(n), x(n);
    Eigen::MatrixXd H(n, n);
    Eigen::LLT<Eigen::MatrixXd> llt(n);
    double c1 = 0.0;
    for (int i = 0; i < n; ++i) c1 += E.linear(i) * E.linear(i);
    c1 = std::sqrt(c1);
    // Newton at load L from x; true when converged (relative residual 1e-12)
    // at a positive definite Hessian, whose factor llt then holds.
    auto correct = [&](Eigen::VectorXd& y, double L) {
        for (int it = 0; it < 12; ++it) {
            E.evaluate(y, e, grad, H);
            llt.compute(H);
            if (llt.info() != Eigen::Success) return false;  // left the stable region
            const Eigen::VectorXd r = grad - L * gs;
            const double size = H.norm() * y.norm() + std::abs(L) * gs.norm() + c1 + 1e-300;
            if (r.norm() <= 1e-12 * size) return true;
            y -= llt.solve(r);
        }
        return false;
    };
    if (!correct(q, F))
        throw ConvergenceError("branch following: no stable equilibrium near the start at F = " + std::to_string(F)
                               + " (Newton did not converge to a state with a positive definite Hessian)");
    double h = initialStep;
    BranchEnd out;
    while (true) {
        if (direction * (end - F) <= 0.0) {
            out.reachedEnd = true;
            break;
        }
        const double step = std::min(h, std::abs(end - F));
        const double F1 = F + direction * step;
        t = llt.solve(gs);  // dq/dF at the accepted state
        const Eigen::VectorXd predicted = q + (direction * step) * t;
        x = predicted;
        const bool accept = correct(x, F1)
                            && (x - predicted).norm() <= 0.5 * (predicted - q).norm() + 1e-12 * (1.0 + q.norm());
        if (accept) {
            q = x;
            F = F1;
            ++out.steps;
            h = std::min(2.0 * step, initialStep);
            continue;
        }
        // Restore the factor of the accepted state for the next predictor.
        E.evaluate(q, e, grad, H);
        llt.compute(H);
        out.failedStep = step;
        if (step <= minStep) break;
        h = 0.5 * step;
    }
    out.q = q;
    out.load = F;
    return out;
}

// The fold at the end of a followed branch, checked to lie within the last
// failed step (beyond the last accepted state).
FoldPoint foldAtEnd(const FoldLocator& folds, const BranchEnd& b, const Eigen::VectorXd& scale, double direction,
                    double minStep, const std::string& what)
{
    const FoldPoint f = folds.locate(b.q.cwiseProduct(scale), b.load);
    const double beyond = direction * (f.load - b.load);
    if (!(beyond >= -minStep && beyond <= 2.0 * b.failedStep + minStep))
        throw ConvergenceError("the " + what + " fold located at F = " + std::to_string(f.load)
                               + " is not where the followed branch ends (F = " + std::to_string(b.load)
                               + ", last failed step " + std::to_string(b.failedStep) + ")");
    return f;
}

}  // namespace

BistabilityThresholds locateBistabilityThresholds(const ShellEnergyModel& model, const EquilibriumFinder& finder,
                                                  const Eigen::Ref<const Eigen::VectorXd>& direction,
                                                  double maxLoad, int fallbackCount)
{
    requirePositive(maxLoad, "maximum load of the threshold search");
    if (fallbackCount < 2)
        throw InputError("the fallback sweep of the thresholds needs at least 2 loads, got "
                         + std::to_string(fallbackCount));
    if (direction.size() != model.size()) throw InputError("load direction has the wrong number of coordinates");
    BistabilityThresholds out;
    findUnloaded(finder, model.size(), out);
    const Eigen::VectorXd& scale = finder.scale();
    const EnergyPolynomial& E = finder.scaledEnergy();
    const Eigen::VectorXd gs = direction.cwiseProduct(scale);
    const FoldLocator folds(model, direction);
    const double initialStep = maxLoad / 30.0, minStep = 1e-6 * maxLoad;
    std::string failure;
    try {
        // Up the branch of the unloaded state to its end (F2) or maxLoad.
        const BranchEnd up = followStableBranch(E, gs, out.unloaded.q.cwiseQuotient(scale), 0.0, maxLoad,
                                                initialStep, minStep);
        if (up.reachedEnd) {
            out.note = "the branch of the unloaded shell is still stable at the largest load searched ("
                       + std::to_string(maxLoad) + "): no snap-through below it";
            return out;
        }
        const FoldPoint F2 = foldAtEnd(folds, up, scale, 1.0, minStep, "snap-through");
        out.snapThrough = F2;

        // Where the shell lands: the stable equilibrium of lowest energy just past the fold.
        const double past = F2.load + 10.0 * minStep;
        const EquilibriumSet landingSet = finder.solve(past * direction);
        const Equilibrium* landing = nullptr;
        for (const auto& eq : landingSet.equilibria)
            if (eq.stable && (eq.q - F2.q).cwiseQuotient(scale).norm() > 1e-3 * (1.0 + F2.q.cwiseQuotient(scale).norm())
                && (!landing || eq.energy < landing->energy))
                landing = &eq;
        if (!landing) {
            out.note = "no stable equilibrium just past the snap-through load";
            return out;
        }
        // Down the branch it lands on, to its end (F1) or zero load.
        const BranchEnd down = followStableBranch(E, gs, landing->q.cwiseQuotient(scale), past, 0.0,
                                                  initialStep, minStep);
        if (down.reachedEnd) {
            out.note = "the snapped branch stays stable down to zero load: no snap-back";
            return out;
        }
        out.snapBack = foldAtEnd(folds, down, scale, -1.0, minStep, "snap-back");
        return out;
    } catch (const ConvergenceError& e) {
        failure = e.what();
    }
    // Following a branch failed: the dense sweep decides, and the note says why.
    BistabilityThresholds dense = findBistabilityThresholds(model, finder, direction, maxLoad, fallbackCount);
    dense.note = (dense.note.empty() ? "" : dense.note + "; ") + "thresholds from a sweep of "
                 + std::to_string(fallbackCount) + " loads (following the branch failed: " + failure + ")";
    return dense;
}

std::optional<FoldPoint> followStableBranchToFold(const ShellEnergyModel& model,
                                                  const Eigen::Ref<const Eigen::VectorXd>& direction,
                                                  const Eigen::Ref<const Eigen::VectorXd>& q0, double load0,
                                                  double end, int* steps)
{
    if (direction.size() != model.size() || q0.size() != model.size())
        throw InputError("branch following: the load direction and the state need one entry per coordinate");
    requireFinite(load0, "start load of the branch");
    requireFinite(end, "end load of the branch");
    if (end == load0) throw InputError("branch following: the end load equals the start load");
    const Eigen::VectorXd scale = model.coordinateScale();
    const EnergyPolynomial E = model.total().scaled(scale);
    const double range = std::abs(end - load0);
    const BranchEnd b = followStableBranch(E, direction.cwiseProduct(scale), q0.cwiseQuotient(scale), load0, end,
                                           range / 30.0, 1e-6 * range);
    if (steps) *steps = b.steps;
    if (b.reachedEnd) return std::nullopt;
    return foldAtEnd(FoldLocator(model, direction), b, scale, end > load0 ? 1.0 : -1.0, 1e-6 * range, "branch-end");
}

}  // namespace snapfoam::shell
