/*---------------------------------------------------------------------------*\
  snapfoam: reduced shell model of a pre-stressed aileron coupled to OpenFOAM
-------------------------------------------------------------------------------
License
    This file is part of snapfoam, GPL-3.0-or-later (see the repository).

Application
    shellCouplingUpdate

Description
    The next state of a coupled shell/flow fixed point from its history: the
    velocity loop's fixed point (scripts/snapfoamloop/coupling.py, a fresh
    mesh per shape) calls it after every flow solve, so that its relaxation
    is the one shellSimpleFoam applies inside its flow iterations
    (snapfoam::shell::ShellCouplingIteration: the load relaxed by the
    accelerator constant, aitken or IQN-ILS, a fold approached instead of
    crossed unless it is within reach of the full step, the divergence
    rule), with the same settings read by the same reader
    (Foam::shellCoupling::readFixedPointSettings) from system/velocityLoop.

    The history (-history, JSON written by the driver):
    \verbatim
    {
      "start":  [q0...],                 // the iteration's start state
      "passes": [ {"state": [...],       // x_k, the shape the flow was solved around
                   "forces": [...]}, ...] // F(x_k), the generalised forces there
    }
    \endverbatim
    is replayed from the start (ShellCouplingIteration starts from "start",
    carrying its own load grad E(q0), and takes the passes' forces in turn):
    the update of the last pass is the answer. No C++ state is kept between
    calls: everything an update depends on follows from the start, the
    settings and the forces (snapfoam::shell::replay). Each pass's state must
    be where the replay stands (the driver solved the flow around the state
    this tool handed out last time); a history made otherwise (other
    settings, another shell) is a FatalError naming the pass.

    The record (-output, JSON) of the last pass's update: update (its index),
    residual (scaled |G(x) - x|), converged, diverged (no move for either),
    state, forces, load (L_k), fullStep (G(x_k)), fullStepSnaps, next
    (x_{k+1}, the state to solve the flow around next), nextLoad, relaxation
    (|L_{k+1} - L_k| / |F - L_k|, scaled), secantPairs, approaches (steps
    shortened before a fold), snapped, snapLoadFraction (null when no
    snap), moveDistance, firstResidual, names, scale, settings. A shell step
    that does not converge is a FatalError, never a silent number.

Usage
    shellCouplingUpdate [-case DIR] -history FILE [-output FILE]

\*---------------------------------------------------------------------------*/

#include "argList.H"
#include "Time.H"
#include "IOdictionary.H"

#include "dictionaryReading.H"
#include "fixedPointSettings.H"
#include "shellModelDictionary.H"

#include "core/Error.hpp"
#include "core/Json.hpp"
#include "coupling/ShellCouplingIteration.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

using namespace Foam;
namespace sh = ::snapfoam::shell;

namespace
{

// Beyond these the quartic energy overflows (as shellStep's -forces bound
// and readState's maxStateMagnitude)
constexpr double maxForce = 1e9;

// A vector of n finite numbers, each at most `limit` in magnitude, from
// entry `what` of the history; FatalError naming it otherwise
Eigen::VectorXd readVector
(
    const sh::json::Json& value,
    const std::string& what,
    const label n,
    const double limit,
    const fileName& file
)
{
    if (!value.is_array() || label(value.size()) != n)
    {
        FatalErrorInFunction << file << ": " << what.c_str() << " must be a list of " << n
            << " numbers (the coordinates of constant/shellProperties kinematics), got "
            << value.dump().substr(0, 200).c_str() << exit(FatalError);
    }
    Eigen::VectorXd v(n);
    for (label j = 0; j < n; ++j)
    {
        const sh::json::Json& x = value[j];
        if (!x.is_number() || !std::isfinite(x.get<double>()) || std::abs(x.get<double>()) > limit)
        {
            FatalErrorInFunction << file << ": " << what.c_str() << " value " << j + 1 << " = "
                << x.dump().c_str() << " is not a finite number of magnitude at most " << limit
                << exit(FatalError);
        }
        v[j] = x.get<double>();
    }
    return v;
}

const sh::json::Json& member(const sh::json::Json& object, const std::string& key, const std::string& where,
                             const fileName& file)
{
    if (!object.is_object() || !object.contains(key))
    {
        FatalErrorInFunction << file << ": " << where.c_str() << " has no entry \"" << key.c_str() << "\""
            << exit(FatalError);
    }
    return object[key];
}

} // End anonymous namespace


int main(int argc, char* argv[])
{
    argList::addNote
    (
        "The next state of the coupled shell/flow fixed point from its history"
        " (ShellCouplingIteration, the settings of system/velocityLoop)"
    );
    argList::noParallel();
    argList::addOption("history", "file", "the iteration's start state and passes (JSON)");
    argList::addOption
    (
        "output", "file", "the update's record (default postProcessing/shellCouplingUpdate/update.json)"
    );

    #include "setRootCase.H"
    #include "createTime.H"

    const shellCoupling::shellModelInputs inputs =
        shellCoupling::readShellModel(shellCoupling::readConstantDictionary(runTime, "shellProperties"));
    const label n = inputs.kinematics.size();
    const IOdictionary loopDict
    (
        IOobject("velocityLoop", runTime.system(), runTime, IOobject::MUST_READ, IOobject::NO_WRITE)
    );
    const shellCoupling::fixedPointSettings settings = shellCoupling::readFixedPointSettings(loopDict);

    if (!args.found("history"))
    {
        FatalErrorInFunction << "Missing option -history FILE (the start state and the passes, JSON)"
            << exit(FatalError);
    }
    const fileName historyFile = args.get<fileName>("history");
    sh::json::Json history;
    {
        std::ifstream is(historyFile);
        if (!is)
        {
            FatalErrorInFunction << "-history: cannot read " << historyFile << exit(FatalError);
        }
        try
        {
            history = sh::json::Json::parse(is);
        }
        catch (const std::exception& e)
        {
            FatalErrorInFunction << "-history: " << historyFile << " is not JSON: " << e.what()
                << exit(FatalError);
        }
    }
    const Eigen::VectorXd q0 = readVector
    (
        member(history, "start", "the history", historyFile), "\"start\"", n,
        shellCoupling::maxStateMagnitude, historyFile
    );
    const sh::json::Json& passList = member(history, "passes", "the history", historyFile);
    if (!passList.is_array() || passList.empty())
    {
        FatalErrorInFunction << historyFile << ": \"passes\" must be a non-empty list of"
            << " {\"state\": [...], \"forces\": [...]}" << exit(FatalError);
    }
    std::vector<sh::CouplingPass> passes;
    for (std::size_t k = 0; k < passList.size(); ++k)
    {
        const std::string where = "pass " + std::to_string(k);
        sh::CouplingPass p;
        p.state = readVector
        (
            member(passList[k], "state", where, historyFile), where + " \"state\"", n,
            shellCoupling::maxStateMagnitude, historyFile
        );
        p.forces = readVector
        (
            member(passList[k], "forces", where, historyFile), where + " \"forces\"", n, maxForce, historyFile
        );
        passes.push_back(p);
    }

    namespace js = sh::json;
    js::Json r;
    try
    {
        const sh::ShellEnergyModel model(inputs.parameters, inputs.kinematics, inputs.airyOrder);
        sh::ShellCouplingIteration iteration
        (
            model, sh::makeAccelerator(settings.accelerator, settings.acceleratorOptions), q0, settings.options
        );
        const sh::CouplingUpdate u = sh::replay(iteration, passes);
        js::Json names = js::Json::array();
        for (const auto& t : inputs.kinematics.terms()) names.push_back(t.name);
        r["update"] = u.index;
        r["residual"] = js::number(u.residual);
        r["converged"] = u.converged;
        r["diverged"] = u.diverged;
        r["state"] = js::array(u.state);
        r["forces"] = js::array(u.forces);
        r["load"] = js::array(u.load);
        r["fullStep"] = js::array(u.fullStep);
        r["fullStepSnaps"] = u.fullStepSnaps;
        r["next"] = js::array(u.next);
        r["nextLoad"] = js::array(u.nextLoad);
        r["relaxation"] = js::number(u.relaxation);
        r["secantPairs"] = u.secantPairs;
        r["approaches"] = u.approaches;
        r["snapped"] = u.snapped;
        r["snapLoadFraction"] = u.snapped ? js::number(u.snapLoadFraction) : js::Json(nullptr);
        r["moveDistance"] = js::number(u.moveDistance);
        r["firstResidual"] = js::number(iteration.history().front().residual);
        r["names"] = names;
        r["scale"] = js::array(iteration.scale());
        r["settings"] =
        {
            {"accelerator", settings.accelerator},
            {"initialRelaxation", settings.acceleratorOptions.initialRelaxation},
            {"maxColumns", settings.acceleratorOptions.maxColumns},
            {"tolerance", settings.options.tolerance},
            {"divergenceFactor", settings.options.divergenceFactor},
            {"foldAccept", settings.options.foldAccept},
            {"foldApproach", settings.options.foldApproach},
            {"maxApproach", settings.options.maxApproach},
            {"loadIncrements", settings.options.step.loadIncrements},
            {"minimiser", settings.minimiser}
        };
    }
    catch (const sh::InputError& e)
    {
        FatalErrorInFunction << "Invalid input: " << e.what() << exit(FatalError);
    }
    catch (const sh::ConvergenceError& e)
    {
        FatalErrorInFunction << e.what() << exit(FatalError);
    }

    const fileName output = args.getOrDefault<fileName>
    (
        "output", runTime.path()/"postProcessing"/"shellCouplingUpdate"/"update.json"
    );
    // std::filesystem, not Foam::mkDir, as shellStep (mkDir retries forever)
    {
        std::error_code ec;
        std::filesystem::create_directories(std::string(output.path()), ec);
        if (ec)
        {
            FatalErrorInFunction << "-output: cannot create the folder " << output.path()
                << " (" << ec.message().c_str() << ")" << exit(FatalError);
        }
    }
    try
    {
        js::writeFile(output, r);
    }
    catch (const sh::InputError& e)
    {
        FatalErrorInFunction << e.what() << exit(FatalError);
    }
    Info<< "shellCouplingUpdate: " << settings.accelerator << ", pass " << r["update"].get<int>()
        << ": residual " << r["residual"].dump().c_str() << " (tolerance " << settings.options.tolerance << ")"
        << (r["converged"].get<bool>() ? ", converged" : "") << (r["diverged"].get<bool>() ? ", DIVERGED" : "")
        << (r["snapped"].get<bool>() ? ", snap" : "") << nl << "End" << endl;
    return 0;
}

// ************************************************************************* //
