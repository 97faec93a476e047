/*---------------------------------------------------------------------------*\
  snapfoam: reduced shell model of a pre-stressed aileron coupled to OpenFOAM
-------------------------------------------------------------------------------
License
    This file is part of snapfoam, GPL-3.0-or-later (see the repository).

Application
    shellStep

Description
    One quasi-static step of the shell (the paper's scheme): with the
    generalised forces F held at their value for the current state q_n,

        q_{n+1} = argmin  E(q) - F.(q - q_n)

    from q_n, by Newton with the exact Hessian (or NLopt's L-BFGS). Reads
    constant/shellProperties and the state q_n (constant/shellState, entry q),
    writes the new state there (unless -noUpdate) and a JSON record of the
    step: iterations, convergence, the jump, whether it was a snap (the loaded
    Hessian lost definiteness on the way, or the jump exceeded snapDistance).
    A step that does not converge is a FatalError, never a silent number.

Usage
    shellStep [-case DIR] -forces '(F1 F3 F4)' [-minimiser newton|lbfgs]
              [-output FILE] [-noUpdate] [-loadIncrements N] [-snapDistance D]

\*---------------------------------------------------------------------------*/

#include "argList.H"
#include "Time.H"
#include "IOdictionary.H"
#include "IStringStream.H"
#include "OSspecific.H"

#include "dictionaryReading.H"
#include "shellModelDictionary.H"

#include "core/Error.hpp"
#include "equilibria/QuasiStaticStep.hpp"

#include <cstdio>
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

} // End anonymous namespace


int main(int argc, char* argv[])
{
    argList::addNote("One quasi-static step of the reduced shell under given generalised forces");
    argList::noParallel();
    argList::addOption("forces", "(F1 F3 F4)", "generalised forces, kinematics order (SI)");
    argList::addOption("minimiser", "newton|lbfgs", "local minimiser (default newton)");
    argList::addOption("output", "file", "step record (default postProcessing/shellStep/step.json)");
    argList::addOption("snapDistance", "value", "scaled jump that counts as a snap (default 0.5)");
    argList::addOption("loadIncrements", "N", "apply the change of load in N increments (default 20; see src/shell/equilibria/QuasiStaticStep.hpp)");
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
    options.snapDistance = args.getOrDefault<scalar>("snapDistance", 0.5);
    // Increments make the snap test a property of the load path, not of how
    // far one Newton step happens to wander (see src/shell/equilibria/QuasiStaticStep.hpp).
    options.loadIncrements = int(args.getOrDefault<label>("loadIncrements", 20));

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
    mkDir(output.path());
    {
        std::ofstream os(output);
        os << "{\"converged\": " << (step.converged ? "true" : "false")
           << ", \"snapped\": " << (step.snapped ? "true" : "false")
           << ", \"crossedIndefiniteRegion\": " << (step.crossedIndefiniteRegion ? "true" : "false")
           << ", \"iterations\": " << step.iterations
           << ", \"jump\": " << full(step.distance)
           << ", \"residual\": " << full(step.residual) << ", \"names\": [";
        for (label j = 0; j < n; ++j) os << (j ? ", " : "") << '"' << inputs.kinematics.term(j).name << '"';
        os << "], \"qPrevious\": [";
        for (label j = 0; j < n; ++j) os << (j ? ", " : "") << full(qn[j]);
        os << "], \"q\": [";
        for (label j = 0; j < n; ++j) os << (j ? ", " : "") << full(step.q[j]);
        os << "], \"scale\": [";
        for (label j = 0; j < n; ++j) os << (j ? ", " : "") << full(scale[j]);
        os << "], \"forces\": [";
        for (label j = 0; j < n; ++j) os << (j ? ", " : "") << full(forces[j]);
        os << "], \"message\": \"" << step.message << "\"}\n";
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
