/*---------------------------------------------------------------------------*\
  snapfoam: reduced shell model of a pre-stressed aileron coupled to OpenFOAM
-------------------------------------------------------------------------------
License
    This file is part of snapfoam, GPL-3.0-or-later (see the repository).

Application
    shellEquilibria

Description
    Every equilibrium of the clamped reduced shell under a tip dead load, its
    stability, and the bistability thresholds F1 (the opened branch appears)
    and F2 (the curled branch ends), located at the folds. Also traces the
    same force applied at the tip of the large-rotation surface.

    Reads constant/shellProperties (see shellModelDictionary.H) and its
    sub-dictionary

    \verbatim
    equilibria
    {
        firstLoad             0;     // N, load sweep written to branches.csv
        lastLoad              40;
        nLoads                601;
        thresholdMaxLoad      60;    // N, search range of F1, F2
        largeRotationMaxLoad  60;    // N, continuation range
    }
    \endverbatim

    Writes postProcessing/shellEquilibria/{branches.csv, thresholds.json,
    largeRotationBranch.csv, largeRotationFollowerBranch.csv, branches.png}.

    With -loadDirection '(c1 c3 c4)' (one value per coordinate, generalised
    forces per unit lambda, SI) it instead studies the dead load lambda c
    frozen in that direction over [lambdaMin, lambdaMax] (-lambdaMax is then
    required): every equilibrium, the stability of each branch, the folds
    (ascending lambda, located exactly) and, with -lambda, the equilibria at
    that lambda. Writes postProcessing/shellEquilibria/frozenLoad.json (keys
    in src/shell/equilibria/FrozenLoadStudy.cpp); the equilibria {}
    sub-dictionary is not needed then.

Usage
    shellEquilibria [-case DIR] [-printEnergy] [-noPlot]
    shellEquilibria [-case DIR] -loadDirection '(c1 c3 c4)' -lambdaMax L
                    [-lambdaMin L0] [-nLoads N] [-lambda value]

\*---------------------------------------------------------------------------*/

#include "argList.H"
#include "Time.H"
#include "IOdictionary.H"
#include "OSspecific.H"

#include "dictionaryReading.H"
#include "shellModelDictionary.H"

#include "equilibria/EquilibriumStudy.hpp"
#include "equilibria/FrozenLoadStudy.hpp"
#include "core/Error.hpp"

#include <cstdlib>
#include <iostream>

using namespace Foam;
namespace sh = ::snapfoam::shell;

int main(int argc, char* argv[])
{
    argList::addNote
    (
        "All equilibria of the reduced shell under a tip load, their stability"
        " and the bistability thresholds F1, F2"
    );
    argList::noParallel();
    argList::addBoolOption("printEnergy", "print the energy polynomial's coefficients");
    argList::addBoolOption("noPlot", "do not run the plotting script");
    argList::addOption("loadDirection", "(c1 c3 c4)", "study the dead load lambda c instead (frozenLoad.json)");
    argList::addOption("lambdaMin", "value", "with -loadDirection: smallest lambda (default 0)");
    argList::addOption("lambdaMax", "value", "with -loadDirection: largest lambda (required)");
    argList::addOption("nLoads", "N", "with -loadDirection: sweep points (default 401)");
    argList::addOption("lambda", "value", "with -loadDirection: also list the equilibria at this lambda");

    #include "setRootCase.H"
    #include "createTime.H"

    const IOdictionary properties =
        shellCoupling::readConstantDictionary(runTime, "shellProperties");
    const shellCoupling::shellModelInputs inputs =
        shellCoupling::readShellModel(properties);

    const fileName outDir = runTime.path()/"postProcessing"/"shellEquilibria";
    if (args.found("loadDirection"))
    {
        const scalarList c(args.lookup("loadDirection")());
        if (c.size() != inputs.kinematics.size())
        {
            FatalErrorInFunction << "-loadDirection has " << c.size() << " values, the kinematics has "
                << inputs.kinematics.size() << " coordinates" << exit(FatalError);
        }
        if (!args.found("lambdaMax"))
        {
            FatalErrorInFunction << "Missing option -lambdaMax (the end of the lambda range)"
                << exit(FatalError);
        }
        sh::FrozenLoadOptions frozen;
        frozen.lambdaMin = args.getOrDefault<scalar>("lambdaMin", 0);
        frozen.lambdaMax = args.get<scalar>("lambdaMax");
        frozen.loadCount = int(args.getOrDefault<label>("nLoads", 401));
        if (args.found("lambda")) frozen.lambda = args.get<scalar>("lambda");
        Eigen::VectorXd direction(c.size());
        forAll(c, j) { direction[j] = c[j]; }
        try
        {
            const sh::ShellEnergyModel model(inputs.parameters, inputs.kinematics, inputs.airyOrder);
            const sh::FrozenLoadResult result = sh::runFrozenLoadStudy(model, direction, frozen);
            mkDir(outDir);
            sh::writeFrozenLoadJson(outDir/"frozenLoad.json", model, frozen, result);
            Info<< sh::summariseFrozenLoad(result).c_str()
                << "Wrote " << outDir/"frozenLoad.json" << nl << "End" << endl;
        }
        catch (const sh::InputError& e)
        {
            FatalErrorInFunction << "Invalid input: " << e.what() << exit(FatalError);
        }
        catch (const sh::ConvergenceError& e)
        {
            FatalErrorInFunction << "Did not converge: " << e.what() << exit(FatalError);
        }
        return 0;
    }

    const dictionary& eqDict = shellCoupling::requireSubDict(properties, "equilibria");
    sh::EquilibriumStudyOptions options;
    options.firstLoad = shellCoupling::readFiniteScalar(eqDict, "firstLoad");
    options.lastLoad = shellCoupling::readFiniteScalar(eqDict, "lastLoad");
    options.loadCount = int(shellCoupling::readPositiveLabel(eqDict, "nLoads"));
    options.thresholdMaxLoad = shellCoupling::readPositiveScalar(eqDict, "thresholdMaxLoad");
    options.largeRotationMaxLoad = shellCoupling::readPositiveScalar(eqDict, "largeRotationMaxLoad");
    // A tip force beyond this is no load of a shell (the energy overflows long
    // before: 1e300 N ended in a floating point exception in the sweep).
    const scalar maxLoad = 1e9;
    for (const word key : {"firstLoad", "lastLoad", "thresholdMaxLoad", "largeRotationMaxLoad"})
    {
        const scalar v = eqDict.get<scalar>(key);
        if (mag(v) > maxLoad)
        {
            FatalIOErrorInFunction(eqDict)
                << "Entry '" << key << "' = " << v << " in " << eqDict.name()
                << ": a tip load of magnitude above " << maxLoad << " N is not a load of this shell"
                << exit(FatalIOError);
        }
    }
    if (options.loadCount > 1000000)
    {
        FatalIOErrorInFunction(eqDict)
            << "Entry 'nLoads' = " << options.loadCount << " in " << eqDict.name()
            << ": at most 1000000 sweep points" << exit(FatalIOError);
    }

    mkDir(outDir);

    try
    {
        options.validate();
        const sh::ShellEnergyModel model(inputs.parameters, inputs.kinematics, inputs.airyOrder);
        if (args.found("printEnergy"))
        {
            std::vector<std::string> names;
            for (const auto& t : model.kinematics().terms()) names.push_back(t.name);
            Info<< "Elastic energy (J), q in SI units:" << endl;
            model.total().print(std::cout, names);
        }
        Info<< "Sweeping " << options.loadCount << " loads in [" << options.firstLoad
            << ", " << options.lastLoad << "] N, Airy order " << inputs.airyOrder
            << ", " << model.size() << " coordinates" << endl;

        const sh::EquilibriumStudyResult result = sh::runEquilibriumStudy(model, options);
        sh::writeBranchesCsv(outDir/"branches.csv", model, result);
        sh::writeContinuationCsv(outDir/"largeRotationBranch.csv", model, result.largeRotation);
        sh::writeContinuationCsv(outDir/"largeRotationFollowerBranch.csv", model, result.largeRotationFollower);
        sh::writeThresholdsJson(outDir/"thresholds.json", model, result);
        if (result.sweep.rejectedRoots > 0)
        {
            WarningInFunction
                << result.sweep.rejectedRoots << " candidate roots failed the"
                << " Newton polish and were not reported" << endl;
        }
        Info<< nl << sh::summarise(model, result).c_str() << endl;
    }
    catch (const sh::InputError& e)
    {
        FatalErrorInFunction << "Invalid input: " << e.what() << exit(FatalError);
    }
    catch (const sh::ConvergenceError& e)
    {
        FatalErrorInFunction << "Did not converge: " << e.what() << exit(FatalError);
    }

    if (!args.found("noPlot"))
    {
        // Debian's python3 carries the matplotlib that Allwmake installs
        // (a python3 earlier on PATH may not); SNAPFOAM_PYTHON overrides.
        const char* python = std::getenv("SNAPFOAM_PYTHON");
        const std::string command =
            std::string("\"") + (python ? python : "/usr/bin/python3") + "\" \""
          + SNAPFOAM_SCRIPTS_DIR + "/plotBranches.py\" \""
          + std::string(outDir) + "\"";
        if (std::system(command.c_str()) != 0)
        {
            FatalErrorInFunction
                << "The plot script failed: " << command.c_str() << nl
                << "(the CSV and JSON results are written; -noPlot skips the plot)"
                << exit(FatalError);
        }
    }

    Info<< "Wrote " << outDir/"branches.csv" << ", thresholds.json, "
        << "largeRotationBranch.csv, largeRotationFollowerBranch.csv, branches.png" << nl << "End" << endl;
    return 0;
}

// ************************************************************************* //
