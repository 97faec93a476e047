/*---------------------------------------------------------------------------*\
  snapfoam: reduced shell model of a pre-stressed aileron coupled to OpenFOAM
-------------------------------------------------------------------------------
License
    This file is part of snapfoam, GPL-3.0-or-later (see the repository).

Application
    shellStep

Description
    One quasi-static step of the shell (the paper's scheme, snaps decided by
    the equilibrium path): the generalised forces move from the load the
    current state q_n carries (grad E(q_n)) to the given F along a straight
    segment F(t), t in [0, 1], and the shell follows its equilibrium branch
    by pseudo-arclength continuation. Reaching t = 1 on a stable branch is no
    snap; losing stability at t_c < 1 (a fold) is the snap: the shell lands
    on the stable minimum below the fold state (by -minimiser) and follows
    that branch on to t = 1 (see src/shell/equilibria/QuasiStaticStep.hpp).
    Reads constant/shellProperties and the state q_n (constant/shellState,
    entry q), writes the new state there (unless -noUpdate) and a JSON record
    of the step (keys listed in writeRecord below). A step that does not
    converge is a FatalError, never a silent number.

    -loadIncrements N (an integer in [1, 10000]) caps the continuation step in
    t at 1/N (the result does not depend on it). -snapDistance was removed
    (snaps are decided by the load path): giving it is an error that says so.
    -forces values must be finite and at most 1e9 in magnitude.

Usage
    shellStep [-case DIR] -forces '(F1 F3 F4)' [-minimiser newton|lbfgs]
              [-output FILE] [-noUpdate] [-loadIncrements N]

\*---------------------------------------------------------------------------*/

#include "argList.H"
#include "Time.H"
#include "IOdictionary.H"
#include "IStringStream.H"
#include "OSspecific.H"

#include "dictionaryReading.H"
#include "shellModelDictionary.H"

#include "core/Error.hpp"
#include "core/Json.hpp"
#include "equilibria/QuasiStaticStep.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

using namespace Foam;
namespace sh = ::snapfoam::shell;

namespace
{

std::string full(double v)
{
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return buf;
}

// Atomic (write then rename), so an interrupted run never leaves half a state.
void writeState(const fileName& path, const Eigen::VectorXd& q)
{
    const fileName tmp = path + ".tmp";
    {
        std::ofstream os(tmp);
        os  << "FoamFile { version 2.0; format ascii; class dictionary; object shellState; }\n"
            << "// written by shellStep\nq (";
        for (Eigen::Index j = 0; j < q.size(); ++j) os << (j ? " " : "") << full(q[j]);
        os  << ");\n";
        if (!os) FatalErrorInFunction << "cannot write " << tmp << exit(FatalError);
    }
    if (std::rename(tmp.c_str(), path.c_str()) != 0)
    {
        FatalErrorInFunction << "cannot move " << tmp << " to " << path << exit(FatalError);
    }
}

// The step record. Keys: converged, snapped, snapLoadFraction (t_c of the
// first snap, null when none), foldState, landing (q at the first snap's
// critical point and where it landed, null when none), snaps (every snap:
// loadFraction, fold, foldState, landing, landingSmallestEigenvalue),
// smallestEigenvalueStart, smallestEigenvalueEnd, smallestEigenvalueMin
// (Hessian, scaled coordinates, along the path), continuationSteps,
// iterations, jump (|q - qPrevious| scaled), residual, names, qPrevious, q,
// scale, forces, startForces, loadIncrements, minimiser, message.
// Non-finite numbers are written as null.
sh::json::Json stepRecord
(
    const sh::StepResult& step,
    const sh::Kinematics& kinematics,
    const Eigen::VectorXd& qn,
    const Eigen::VectorXd& scale,
    const Eigen::VectorXd& forces,
    const sh::StepOptions& options,
    const std::string& minimiser
)
{
    namespace js = sh::json;
    js::Json names = js::Json::array();
    for (const auto& t : kinematics.terms()) names.push_back(t.name);
    js::Json snaps = js::Json::array();
    for (const auto& s : step.snaps)
    {
        snaps.push_back
        ({
            {"loadFraction", js::number(s.loadFraction)},
            {"fold", s.fold},
            {"foldState", js::array(s.foldState)},
            {"landing", js::array(s.landing)},
            {"landingSmallestEigenvalue", js::number(s.landingEigenvalue)}
        });
    }
    const bool any = !step.snaps.empty();
    js::Json r;
    r["converged"] = step.converged;
    r["snapped"] = step.snapped;
    r["snapLoadFraction"] = any ? js::number(step.snaps.front().loadFraction) : js::Json(nullptr);
    r["foldState"] = any ? js::array(step.snaps.front().foldState) : js::Json(nullptr);
    r["landing"] = any ? js::array(step.snaps.front().landing) : js::Json(nullptr);
    r["snaps"] = snaps;
    r["smallestEigenvalueStart"] = js::number(step.smallestEigenvalueStart);
    r["smallestEigenvalueEnd"] = js::number(step.smallestEigenvalueEnd);
    r["smallestEigenvalueMin"] = js::number(step.smallestEigenvalueMin);
    r["continuationSteps"] = step.continuationSteps;
    r["iterations"] = step.iterations;
    r["jump"] = js::number(step.distance);
    r["residual"] = js::number(step.residual);
    r["names"] = names;
    r["qPrevious"] = js::array(qn);
    r["q"] = js::array(step.q);
    r["scale"] = js::array(scale);
    r["forces"] = js::array(forces);
    r["startForces"] = js::array(step.startForces);
    r["loadIncrements"] = options.loadIncrements;
    r["minimiser"] = minimiser;
    r["message"] = step.message;
    return r;
}

// A strictly positive integer option, at most `maximum`, or `fallback` when
// absent; anything else is an error naming the option (readOptionLabel).
label positiveCount(const argList& args, const word& name, const label fallback, const label maximum)
{
    return args.found(name) ? shellCoupling::readOptionLabel(args, name, 1, maximum) : fallback;
}

} // End anonymous namespace




int main(int argc, char* argv[])
{
    argList::addNote("One quasi-static step of the reduced shell under given generalised forces");
    argList::noParallel();
    argList::addOption("forces", "(F1 F3 F4)", "generalised forces, kinematics order (SI)");
    argList::addOption("minimiser", "newton|lbfgs", "local minimiser (default newton)");
    argList::addOption("output", "file", "step record (default postProcessing/shellStep/step.json)");
    argList::addOption("snapDistance", "value", "removed (an error): snaps are decided by the load path");
    argList::addOption("loadIncrements", "N", "largest continuation step in t is 1/N (default: StepOptions, src/shell/equilibria/QuasiStaticStep.hpp; the result does not depend on it)");
    argList::addBoolOption("noUpdate", "do not overwrite constant/shellState");

    #include "setRootCase.H"
    #include "createTime.H"

    const shellCoupling::shellModelInputs inputs =
        shellCoupling::readShellModel(shellCoupling::readConstantDictionary(runTime, "shellProperties"));
    const label n = inputs.kinematics.size();
    const scalarList q0 = shellCoupling::readState(shellCoupling::readConstantDictionary(runTime, "shellState"), "q", n);

    if (!args.found("forces"))
    {
        FatalErrorInFunction << "Missing option -forces '(...)' (" << n
            << " generalised forces)" << exit(FatalError);
    }
    const scalarList F(args.lookup("forces")());
    if (F.size() != n)
    {
        FatalErrorInFunction << "-forces has " << F.size() << " values, the kinematics has "
            << n << " coordinates" << exit(FatalError);
    }

    sh::StepOptions options;
    const word minimiser = args.getOrDefault<word>("minimiser", "newton");
    if (minimiser == "lbfgs") options.minimiser = sh::Minimiser::NloptLbfgs;
    else if (minimiser != "newton")
    {
        FatalErrorInFunction << "Unknown -minimiser " << minimiser << " (newton|lbfgs)" << exit(FatalError);
    }
    if (args.found("snapDistance"))
    {
        // Removed, not ignored: a value that silently does nothing would let
        // a user believe it still decides the snaps.
        FatalErrorInFunction
            << "-snapDistance was removed: a snap is decided by the equilibrium path"
            << " (the branch ending at a fold or losing stability before the load is"
            << " reached), not by a distance; drop the option" << exit(FatalError);
    }
    // One default, the library's (StepOptions), not a second one here.
    options.loadIncrements = int(positiveCount(args, "loadIncrements", options.loadIncrements, 10000));
    for (label j = 0; j < n; ++j)
    {
        // Beyond this the quartic energy overflows (1e300 ended in a floating
        // point exception); no generalised force of a shell comes near it.
        if (!std::isfinite(F[j]) || mag(F[j]) > 1e9)
        {
            FatalErrorInFunction << "-forces: value " << j + 1 << " = " << F[j]
                << " is not a finite generalised force of magnitude at most 1e9" << exit(FatalError);
        }
    }

    Eigen::VectorXd qn(n), forces(n);
    for (label j = 0; j < n; ++j) { qn[j] = q0[j]; forces[j] = F[j]; }

    sh::StepResult step;
    Eigen::VectorXd scale;
    try
    {
        const sh::ShellEnergyModel model(inputs.parameters, inputs.kinematics, inputs.airyOrder);
        scale = model.coordinateScale();
        step = sh::quasiStaticStep(model, forces, qn, options);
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
        "output", runTime.path()/"postProcessing"/"shellStep"/"step.json"
    );
    // std::filesystem, not Foam::mkDir: mkDir retries a directory it cannot
    // create forever (seen with -output /proc/nope/step.json).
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
        sh::json::writeFile
        (
            output,
            stepRecord(step, inputs.kinematics, qn, scale, forces, options, minimiser)
        );
    }
    catch (const sh::InputError& e)
    {
        FatalErrorInFunction << e.what() << exit(FatalError);
    }
    if (!args.found("noUpdate"))
    {
        writeState(runTime.path()/runTime.constant()/"shellState", step.q);
    }
    Info<< "shellStep: " << step.message.c_str() << nl << "q = (";
    for (label j = 0; j < n; ++j) Info<< (j ? " " : "") << step.q[j];
    Info<< ")" << nl << "End" << endl;
    return 0;
}

// ************************************************************************* //
