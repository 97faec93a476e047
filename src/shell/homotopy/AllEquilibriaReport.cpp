// SPDX-License-Identifier: GPL-3.0-or-later
#include "homotopy/AllEquilibriaReport.hpp"

#include "core/Json.hpp"
#include "equilibria/LoadSweep.hpp"
#include "homotopy/GradientSystem.hpp"

#include <sstream>

namespace snapfoam::shell {

std::vector<LoadedEquilibria> allEquilibriaUnderTipLoads(const ShellEnergyModel& model,
                                                         const std::vector<double>& loads,
                                                         const HomotopyOptions& options)
{
    const Eigen::VectorXd direction = shallowTipLoadDirection(model);
    std::vector<LoadedEquilibria> out;
    for (double F : loads) {
        requireFinite(F, "tip load");
        LoadedEquilibria l;
        l.load = F;
        l.forces = F * direction;
        l.result = findAllEquilibria(model, l.forces, options);
        out.push_back(std::move(l));
    }
    return out;
}

void writeAllEquilibriaJson(const std::string& path, const ShellEnergyModel& model,
                            const std::vector<LoadedEquilibria>& results)
{
    using json::Json;
    using json::number;
    const Kinematics& k = model.kinematics();
    const Eigen::VectorXd scale = model.coordinateScale();
    Json names = Json::array();
    for (const auto& t : k.terms()) names.push_back(t.name);
    Json loads = Json::array();
    for (const LoadedEquilibria& l : results) {
        const HomotopyResult& h = l.result.homotopy;
        Json equilibria = Json::array();
        for (const Equilibrium& e : l.result.equilibria) {
            Json q = Json::object();
            for (int j = 0; j < k.size(); ++j) q[k.term(j).name] = number(e.q[j]);
            equilibria.push_back({{"q", q}, {"stable", e.stable},
                                  {"smallestEigenvalue", number(e.smallestEigenvalue)},
                                  {"energy", number(e.energy)}, {"residual", number(e.residual)}});
        }
        // The system the homotopy solved: grad E_s(x) - Q_s, x = q / scale.
        const GradientSystem system(model.total().scaled(scale), l.forces.cwiseProduct(scale));
        Json equations = Json::array();
        for (const auto& equation : system.monomials()) {
            Json terms = Json::array();
            for (const Monomial& m : equation) terms.push_back({{"c", m.coefficient}, {"powers", m.powers}});
            equations.push_back(terms);
        }
        Json roots = Json::array();
        for (const HomotopyRoot& r : h.roots) {
            Json re = Json::array(), im = Json::array();
            for (int j = 0; j < r.x.size(); ++j) {
                re.push_back(r.x[j].real());
                im.push_back(r.x[j].imag());
            }
            roots.push_back({{"re", re}, {"im", im}, {"real", r.real}, {"singular", r.singular},
                             {"multiplicity", r.multiplicity}, {"condition", number(r.condition)}});
        }
        Json failures = Json::array();
        for (const auto& f : h.failures) failures.push_back(f);
        loads.push_back({{"load_N", number(l.load)},
                         {"complete", l.result.complete()},
                         {"paths", {{"total", h.totalDegree}, {"nonsingular", h.nonsingularPaths},
                                    {"singular", h.singularPaths}, {"atInfinity", h.infinitePaths},
                                    {"failed", h.failedPaths}, {"trackedAgain", h.retrackedPaths},
                                    {"completedByConjugation", h.completedByConjugation},
                                    {"failures", failures}}},
                         {"finiteRoots", static_cast<int>(h.roots.size())},
                         {"realRoots", h.realRoots()},
                         {"rejectedRealRoots", l.result.rejected},
                         {"seconds", number(h.seconds)},
                         {"equilibria", equilibria},
                         {"scaledRoots", roots},
                         {"scaledSystem", equations}});
    }
    Json out = {{"description", "every equilibrium of the shell under a shallow tip dead load at (Lx, 0) "
                                "(F > 0 opens the shell), by total-degree homotopy (src/shell/homotopy): "
                                "q in SI units; scaledSystem is grad E - Q in x = q / scale, each equation a "
                                "list of monomials c prod x_j^powers_j; scaledRoots its finite roots"},
                {"coordinates", names},
                {"scale", json::array(scale)},
                {"airyOrder", model.airyOrder()},
                {"loads", loads}};
    json::writeFile(path, out);
}

std::string summariseAllEquilibria(const ShellEnergyModel& model, const std::vector<LoadedEquilibria>& results)
{
    std::ostringstream os;
    for (const LoadedEquilibria& l : results) {
        int stable = 0;
        for (const auto& e : l.result.equilibria) stable += e.stable ? 1 : 0;
        os << "F = " << l.load << " N: " << l.result.equilibria.size() << " real equilibria, " << stable
           << " stable (" << l.result.homotopy.summary() << ", " << l.result.homotopy.seconds << " s)\n";
        for (const auto& e : l.result.equilibria) {
            os << "   " << (e.stable ? "stable  " : "unstable") << " q = (";
            for (int j = 0; j < model.size(); ++j) os << (j ? ", " : "") << e.q[j];
            os << ")\n";
        }
    }
    return os.str();
}

}  // namespace snapfoam::shell
