// SPDX-License-Identifier: GPL-3.0-or-later
#include "equilibria/UnloadedStates.hpp"

#include "core/Error.hpp"
#include "equilibria/Equilibria.hpp"
#include "equilibria/LocalMinimiser.hpp"
#include "homotopy/AllEquilibria.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

namespace snapfoam::shell {

namespace {

// The stable states of the perfectly clamped shell, embedded in the full coordinates.
std::vector<Eigen::VectorXd> perfectClampStates(const ShellEnergyModel& model)
{
    const Kinematics& k = model.kinematics();
    std::vector<PolynomialTerm> clamped;
    std::vector<int> index;
    for (int j = 0; j < model.size(); ++j)
        if (k.term(j).xPower >= 2) {
            clamped.push_back(k.term(j));
            index.push_back(j);
        }
    std::vector<Eigen::VectorXd> out;
    if (clamped.empty()) return out;
    try {
        ShellParameters perfect = model.parameters();
        const ShellEnergyModel m(perfect, Kinematics(clamped, {}, k.legendreDomain()), model.airyOrder());
        for (const Equilibrium& e : EquilibriumFinder(m).solve(Eigen::VectorXd::Zero(m.size())).equilibria) {
            if (!e.stable) continue;
            Eigen::VectorXd q = Eigen::VectorXd::Zero(model.size());
            for (std::size_t i = 0; i < index.size(); ++i) q[index[i]] = e.q[static_cast<Eigen::Index>(i)];
            out.push_back(q);
        }
    } catch (const InputError&) {
        // the clamped part alone lacks the structure too: q = 0 is the only start
    }
    return out;
}

// Embeds the states of the sub-ansatz `sub` (a subset of the terms, matched
// by their shape) into the coordinates of `full` (other terms at 0).
Eigen::VectorXd embed(const Kinematics& full, const Kinematics& sub, const Eigen::VectorXd& qSub)
{
    Eigen::VectorXd q = Eigen::VectorXd::Zero(full.size());
    for (int i = 0; i < sub.size(); ++i)
        for (int j = 0; j < full.size(); ++j)
            if (full.term(j).sameShape(sub.term(i)))
                q[j] = qSub[i];
    return q;
}

// Starts from a smaller ansatz whose states are found exhaustively or from
// its own starts (recursively): the terms even in y when there are odd ones
// (the symmetric states are equilibria of the full ansatz too, stable or
// not), else the first homotopyMaxCoordinates terms (the list is ordered by
// degree in practice, so these are its low-order part).
std::vector<Eigen::VectorXd> subAnsatzStates(const ShellEnergyModel& model)
{
    const Kinematics& k = model.kinematics();
    std::vector<PolynomialTerm> terms;
    bool odd = false;
    for (const auto& t : k.terms()) odd = odd || t.oddInY();
    if (odd) {
        for (const auto& t : k.terms())
            if (!t.oddInY()) terms.push_back(t);
    } else if (k.size() > homotopyMaxCoordinates) {
        terms.assign(k.terms().begin(), k.terms().begin() + homotopyMaxCoordinates);
    }
    std::vector<Eigen::VectorXd> out;
    if (terms.empty() || static_cast<int>(terms.size()) == k.size()) return out;
    try {
        // the plain terms: withRoot would add the root's coordinates again
        const Kinematics sub(terms, k.restraints(), k.legendreDomain());
        const ShellEnergyModel m(model.parameters(), sub, model.airyOrder());
        for (const auto& q : findStableUnloadedStates(m).states) out.push_back(embed(k, sub, q));
    } catch (const std::exception&) {
        // no valid or solvable sub-ansatz: the other starts remain
    }
    return out;
}

}  // namespace

bool sameStableState(const ShellEnergyModel& model, const Eigen::Ref<const Eigen::VectorXd>& a,
                     const Eigen::Ref<const Eigen::VectorXd>& b)
{
    const Eigen::VectorXd scale = model.coordinateScale();
    const Eigen::VectorXd as = a.cwiseQuotient(scale), bs = b.cwiseQuotient(scale);
    if (!((as - bs).norm() < 5e-2 * (1 + std::max(as.norm(), bs.norm())))) return false;
    const double ea = model.total().value(a), eb = model.total().value(b);
    return std::abs(ea - eb) <= 1e-8 * std::max(std::abs(ea), std::abs(eb)) + 1e-14;
}

UnloadedStates findStableUnloadedStates(const ShellEnergyModel& model)
{
    UnloadedStates out;
    const int n = model.size();
    try {
        const EquilibriumFinder finder(model);
        for (const auto& e : finder.solve(Eigen::VectorXd::Zero(n)).equilibria)
            if (e.stable) out.states.push_back(e.q);
        out.exhaustive = true;
        out.method = "exhaustive (univariate elimination)";
    } catch (const InputError&) {
        // Every equilibrium by the total-degree homotopy when its 3^N paths
        // are affordable (N <= homotopyMaxCoordinates) and all are accounted for.
        if (model.size() <= homotopyMaxCoordinates) {
            const AllEquilibria all = findAllEquilibria(model, Eigen::VectorXd::Zero(n));
            if (all.complete()) {
                for (const auto& e : all.equilibria)
                    if (e.stable) out.states.push_back(e.q);
                out.exhaustive = true;
                out.method = "exhaustive (total-degree homotopy: " + all.homotopy.summary() + ")";
                if (!out.states.empty()) return out;
            }
        }
        out.exhaustive = false;
        out.states.clear();
        const Eigen::VectorXd scale = model.coordinateScale();
        const EnergyPolynomial scaled = model.total().scaled(scale);
        std::vector<Eigen::VectorXd> starts{Eigen::VectorXd::Zero(n)};
        for (const auto& q : perfectClampStates(model)) starts.push_back(q);
        for (const auto& q : subAnsatzStates(model)) starts.push_back(q);
        const auto minimise = [&](const Eigen::VectorXd& startScaled) {
            MinimiserResult m =
                minimiseLoadedEnergy(scaled, Eigen::VectorXd::Zero(n), startScaled, MinimiserOptions{});
            if (m.converged || !(m.residual < 1e-8) || !(m.smallestEigenvalue < 0)) return m;
            // Stopped at a saddle (e.g. a symmetric state unstable to a twist
            // term): leave it both ways along the most negative mode.
            const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(scaled.hessian(m.x));
            const Eigen::VectorXd mode = eig.eigenvectors().col(0);
            for (double sign : {1.0, -1.0}) {
                const MinimiserResult e = minimiseLoadedEnergy(scaled, Eigen::VectorXd::Zero(n),
                                                               m.x + sign * 0.05 * (1 + m.x.norm()) * mode,
                                                               MinimiserOptions{});
                if (e.converged) return e;
            }
            return m;
        };
        for (const auto& start : starts) {
            const MinimiserResult m = minimise(start.cwiseQuotient(scale));
            if (!m.converged) continue;
            const Eigen::VectorXd q = scale.asDiagonal() * m.x;
            bool known = false;
            for (const auto& o : out.states) known = known || sameStableState(model, o, q);
            if (!known) out.states.push_back(q);
        }
        out.method = "Newton from q = 0, the perfect clamp's and a sub-ansatz's stable states (not exhaustive)";
    }
    if (out.states.empty())
        throw ConvergenceError("no stable unloaded equilibrium found (" + out.method + ")");
    return out;
}

}  // namespace snapfoam::shell
