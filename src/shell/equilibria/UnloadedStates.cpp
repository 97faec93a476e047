// SPDX-License-Identifier: GPL-3.0-or-later
#include "equilibria/UnloadedStates.hpp"

#include "core/Error.hpp"
#include "equilibria/Equilibria.hpp"
#include "equilibria/LocalMinimiser.hpp"
#include "homotopy/AllEquilibria.hpp"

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
        const ShellEnergyModel m(perfect, Kinematics(clamped), model.airyOrder());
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

}  // namespace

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
        for (const auto& start : starts) {
            const MinimiserResult m =
                minimiseLoadedEnergy(scaled, Eigen::VectorXd::Zero(n), start.cwiseQuotient(scale), MinimiserOptions{});
            if (!m.converged) continue;
            const Eigen::VectorXd q = scale.asDiagonal() * m.x;
            bool known = false;
            for (const auto& o : out.states)
                known = known || (o - q).cwiseQuotient(scale).norm() < 1e-4 * (1 + q.cwiseQuotient(scale).norm());
            if (!known) out.states.push_back(q);
        }
        out.method = "Newton from q = 0 and from the perfect clamp's stable states (not exhaustive)";
    }
    if (out.states.empty())
        throw ConvergenceError("no stable unloaded equilibrium found (" + out.method + ")");
    return out;
}

}  // namespace snapfoam::shell
