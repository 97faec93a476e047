/*---------------------------------------------------------------------------*\
  snapfoam: reduced shell model of a pre-stressed aileron coupled to OpenFOAM
-------------------------------------------------------------------------------
License
    This file is part of snapfoam, GPL-3.0-or-later (see the repository).

Application
    shellSimpleFoam

Group
    grpIncompressibleSolvers

Description
    Steady incompressible turbulent flow (the SIMPLE iterations of
    simpleFoam, its UEqn.H and pEqn.H) with the reduced shell coupled
    inside: one coupled solve per velocity, the mesh moving with the shell.

    Every couplingInterval iterations the generalised forces on the baffle
    (the shellForces function object of system/controlDict, handed over with
    setCoupled) move the shell towards its equilibrium under them
    (snapfoam::shell::ShellCouplingIteration: the load relaxed by the
    accelerator of system/velocityLoop, constant, aitken or IQN-ILS; snaps
    decided by the load path), the sheet's points follow the new surface
    (each mapped once to its material point, Foam::shellCoupling::
    shellMeshMotion) and the mesh follows by the motion solver of
    constant/dynamicMeshDict; the face fluxes are re-evaluated on the moved
    mesh (a steady solve: the mesh motion is a change of geometry, not a
    flux). The run ends
      converged     the coupled residual |G(q) - q| (scaled) is below the
                    tolerance with the forces settled at that shape (below), or
      remesh        a motion makes a mesh worse than snappyHexMesh may leave
                    a fresh one (below): the mesh is moved back to the last
                    good shape, the fields written, and the state to remesh
                    at recorded (a driver remeshes, maps the fields and runs
                    again), or
      diverged      the coupled residual is above 1 and above 10 times the
                    first of this run with no snap in between (the velocity
                    loop's fixed-point rule, ShellCouplingIteration): a
                    failure, which the driver reports and stops on, or
      capped        maxCouplings shell updates without convergence, or
      iterationCap  maxIterations flow iterations.

    Forces settled: shellForces' settled() (its window test, or its
    residualFloor), or, judged here over the same window and tolerance
    (controlDict functions shellForces window, tolerance), the drag and the
    generalised forces as one vector in the scaled load norm of the coupling
    (snapfoam::shell::ForceSettling: their scaled diameter relative to their
    scaled mean). That is what the residual sees: a force small in that norm
    moves the state little however noisy it is relative to itself, and with
    36 coordinates a per-force test held consistent states (residual below
    tolerance) until maxCouplings. shellForces' window test is now the same
    ForceSettling with the same scale (one meaning of "settled" for fixed-
    shape and coupled solves), so the solver's own differs from it only
    before shellForces' minIterations (counted over the run, not per shape)
    and is kept as the record's "scaledForceVariation".

    Mesh quality: a motion is accepted when every cell stays valid for a
    finite-volume solve and no face is beyond the limits of system/
    snappyHexMeshDict meshQualityControls (the limits snappyHexMesh meshed
    the fresh mesh to: one source) unless it was beyond them in the mesh
    this run started from. Fresh snappyHexMesh meshes meet those limits
    (measured: no face beyond them in any of the 217 fresh meshes of the
    stored moving-mesh runs, aileron and test cases; all 1874 checkMesh
    logs of the driver's fresh meshes say "Mesh OK"), and a run started on
    a moved mesh inherits only the faces its own accepted motions were
    allowed, so by induction no moved mesh has a face beyond the limits
    that its fresh mesh had not: the moved mesh is never worse, by the
    case's own criterion, than snappyHexMesh's. (Before, a motion was
    accepted on valid cells and non-orthogonality alone; the reused meshes
    of the benchmarked aileron loop then carried up to 11 such faces from
    velocity to velocity, and 32 of its 69 accepted motions failed
    checkMesh on one face's skewness of 4.06.) The
    verdict of the checkMesh utility is reported with every motion; with
    maxInternalSkewness and maxBoundarySkewness at most checkMesh's 4 (as
    in cases/aileron and the test cases) the rule implies it.
    Whatever the end, postProcessing/shellCoupling/coupling.json holds the
    record (settings, every update: iteration, residual, relaxation, forces,
    states, mesh motion and quality) and shellForces' result.json the same
    record under "coupling"; both are rewritten after every update. Only
    "converged" is a consistent state.

    The mesh: constant/polyMesh is the mesh made for the shape
    constant/shellMeshState (entry q; absent: the start state), the start
    state is constant/shellState; a start state that differs from the mesh's
    shape is reached by a first motion (the next velocity of a loop starts
    from the previous one's mesh and fields, rescaled to this velocity by
    the driver: apps/shellScaleFields). The tolerance, accelerator,
    relaxation, minimiser and load increments are the velocity loop's
    (system/shellCoupling includes system/velocityLoop: one source, read by
    the same reader as the fixed point's apps/shellCouplingUpdate).

Usage
    shellSimpleFoam [-case DIR] [-parallel]

    system/shellCoupling:
    \verbatim
    #include "velocityLoop"     // fixedPointTolerance initialRelaxation
                                // loadIncrements minimiser
                                // accelerator (constant | aitken | IQN-ILS)
                                // maxColumns (IQN-ILS secant pairs)
    couplingInterval 20;        // flow iterations between shell updates
    firstCoupling    20;        // iterations before the first update
                                // from a uniform start flow
    firstCouplingWarmStart 5;   // from a start flow that is a solution
                                // (optional; default firstCoupling)
    maxCouplings     30;        // shell updates, at most
    maxIterations    1500;      // flow iterations, at most
    \endverbatim

\*---------------------------------------------------------------------------*/

// The shell library (CGAL, boost) before fvCFD.H's `using namespace Foam`,
// whose sqrt would make boost's calls ambiguous
#include "core/Error.hpp"
#include "core/Json.hpp"
#include "coupling/ForceSettling.hpp"
#include "coupling/ShellCouplingIteration.hpp"
#include "shellForces.H"
#include "shellMeshMotion.H"
#include "dictionaryReading.H"
#include "shellModelDictionary.H"
#include "fixedPointSettings.H"

#include "fvCFD.H"
#include "timeControlFunctionObject.H"
#include "dynamicFvMesh.H"
#include "singlePhaseTransportModel.H"
#include "turbulentTransportModel.H"
#include "simpleControl.H"
#include "fvOptions.H"

#include <chrono>
#include <cstdio>
#include <memory>

namespace sh = ::snapfoam::shell;

namespace
{

// The shell update's settings are the fixed point's (fixedPointSettings,
// one reader for both schemes), the rest this solver's
struct couplingSettings : Foam::shellCoupling::fixedPointSettings
{
    Foam::label couplingInterval = 20;
    Foam::label firstCoupling = 40;          // a uniform start flow
    Foam::label firstCouplingWarmStart = 40; // a start flow that is a solution
    Foam::label maxCouplings = 30;
    Foam::label maxIterations = 1500;
};

couplingSettings readCouplingSettings(const Foam::dictionary& dict)
{
    using namespace Foam;
    using namespace Foam::shellCoupling;
    couplingSettings s;
    static_cast<fixedPointSettings&>(s) = readFixedPointSettings(dict);
    s.couplingInterval = readPositiveLabel(dict, "couplingInterval");
    s.firstCoupling = readPositiveLabel(dict, "firstCoupling");
    // Optional: a case that does not say keeps one value for both starts
    s.firstCouplingWarmStart = dict.found("firstCouplingWarmStart")
        ? readPositiveLabel(dict, "firstCouplingWarmStart") : s.firstCoupling;
    s.maxCouplings = readPositiveLabel(dict, "maxCouplings");
    s.maxIterations = readPositiveLabel(dict, "maxIterations");
    // The first update comes at iteration firstCoupling + 1 (the first sets
    // the coupling up): at or beyond maxIterations the solve would end
    // without a single shell update
    for (const auto& entry : {std::make_pair("firstCoupling", s.firstCoupling),
                              std::make_pair("firstCouplingWarmStart", s.firstCouplingWarmStart)})
    {
        if (entry.second >= s.maxIterations)
        {
            FatalIOErrorInFunction(dict)
                << "Entry '" << entry.first << "' " << entry.second << " in dictionary " << dict.name()
                << " is not below 'maxIterations' " << s.maxIterations
                << ": the solve would end without a shell update" << nl << exit(FatalIOError);
        }
    }
    return s;
}

Eigen::VectorXd toEigen(const Foam::scalarList& v)
{
    Eigen::VectorXd e(v.size());
    forAll(v, j) e[j] = v[j];
    return e;
}

Foam::scalarList toFoam(const Eigen::VectorXd& v)
{
    Foam::scalarList f(label(v.size()));
    forAll(f, j) f[j] = v[j];
    return f;
}

Foam::functionObjects::shellForces& findShellForces(Foam::Time& runTime)
{
    using namespace Foam;
    functionObjects::shellForces* found = nullptr;
    functionObjectList& list = runTime.functionObjects();
    forAll(list, i)
    {
        if (auto* p = dynamic_cast<functionObjects::shellForces*>(&list[i]))
        {
            if (found)
            {
                FatalErrorInFunction
                    << "system/controlDict has two shellForces function objects: the"
                    << " coupled solver needs exactly one" << exit(FatalError);
            }
            found = p;
        }
    }
    if (!found)
    {
        FatalErrorInFunction
            << "system/controlDict functions has no shellForces function object"
            << " (type shellForces; libs (\"libsnapfoamFoamCoupling.so\")): the"
            << " coupled solver takes the generalised forces from it" << exit(FatalError);
    }
    return *found;
}

// Atomic (write, rename): a reader sees the old record or the new one
void writeRecord(const Foam::fileName& dir, const sh::json::Json& record)
{
    if (!Foam::Pstream::master()) return;
    Foam::mkDir(dir);
    const std::string path = dir/"coupling.json";
    const std::string tmp = path + ".tmp";
    sh::json::writeFile(tmp, record);
    if (std::rename(tmp.c_str(), path.c_str()) != 0)
    {
        FatalErrorInFunction << "cannot rename " << tmp << " to " << path
            << Foam::exit(Foam::FatalError);
    }
}

// ForceSettling over the window and tolerance of the shellForces function
// object (its entries in system/controlDict: one source)
std::unique_ptr<sh::ForceSettling> makeSettling
(
    const Foam::Time& runTime,
    const Foam::functionObjects::shellForces& forces,
    const Eigen::VectorXd& scale
)
{
    using namespace Foam;
    const dictionary* functions = runTime.controlDict().findDict("functions");
    const dictionary* dict = functions ? functions->findDict(forces.name()) : nullptr;
    if (!dict)
    {
        FatalErrorInFunction
            << "system/controlDict functions has no dictionary " << forces.name()
            << " (the shellForces function object's window and tolerance)" << exit(FatalError);
    }
    const label window = shellCoupling::readPositiveLabel(*dict, "window");
    const scalar tolerance = shellCoupling::readPositiveScalar(*dict, "tolerance");
    try
    {
        return std::make_unique<sh::ForceSettling>(scale, int(window), tolerance);
    }
    catch (const sh::InputError& e)
    {
        FatalIOErrorInFunction(*dict) << e.what() << nl << exit(FatalIOError);
    }
    return nullptr;
}

// A start flow of one value in every cell (0.orig's uniform field, no
// solution mapped in), over all processors
bool uniformStart(const Foam::volVectorField& U)
{
    using namespace Foam;
    const vector lo = gMin(U.primitiveField());
    const vector hi = gMax(U.primitiveField());
    return mag(hi - lo) <= SMALL*max(mag(hi), scalar(1));
}

} // End anonymous namespace


int main(int argc, char *argv[])
{
    argList::addNote
    (
        "Steady incompressible flow (simpleFoam's SIMPLE) with the reduced"
        " shell coupled inside and the mesh moving with it"
    );

    #include "addCheckCaseOptions.H"
    #include "setRootCaseLists.H"
    #include "createTime.H"
    #include "createDynamicFvMesh.H"
    #include "createControl.H"
    #include "createFields.H"
    #include "initContinuityErrs.H"

    turbulence->validate();

    const auto wall0 = std::chrono::steady_clock::now();
    auto wallSeconds = [&wall0]()
    {
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    };

    // The shell, its start state and the shape the mesh was made for
    const IOdictionary shellProperties(shellCoupling::readConstantDictionary(runTime, "shellProperties"));
    const shellCoupling::shellModelInputs inputs = shellCoupling::readShellModel(shellProperties);
    const shellCoupling::shellSurfaceSettings surfaceSettings =
        shellCoupling::readSurfaceSettings(shellProperties, inputs.parameters.planform);
    const label n = inputs.kinematics.size();
    const Eigen::VectorXd qStart = toEigen
    (
        shellCoupling::readState(shellCoupling::readConstantDictionary(runTime, "shellState"), "q", n)
    );
    Eigen::VectorXd qMesh = qStart;
    {
        IOobject io("shellMeshState", runTime.constant(), runTime, IOobject::READ_IF_PRESENT, IOobject::NO_WRITE);
        if (io.typeHeaderOk<IOdictionary>(true))
        {
            qMesh = toEigen(shellCoupling::readState(IOdictionary(io), "q", n));
        }
    }

    const IOdictionary couplingDict
    (
        IOobject("shellCoupling", runTime.system(), runTime, IOobject::MUST_READ, IOobject::NO_WRITE)
    );
    const couplingSettings settings = readCouplingSettings(couplingDict);
    const IOdictionary snappyDict
    (
        IOobject("snappyHexMeshDict", runTime.system(), runTime, IOobject::MUST_READ, IOobject::NO_WRITE)
    );
    const dictionary& meshQuality = shellCoupling::requireSubDict(snappyDict, "meshQualityControls");

    std::unique_ptr<sh::ShellEnergyModel> model;
    std::unique_ptr<sh::ShellSurface> surface;
    std::unique_ptr<sh::ShellCouplingIteration> iteration;
    try
    {
        model.reset(new sh::ShellEnergyModel(inputs.parameters, inputs.kinematics, inputs.airyOrder));
        surface.reset(new sh::ShellSurface(inputs.kinematics, inputs.parameters.planform, surfaceSettings.model));
        iteration.reset(new sh::ShellCouplingIteration
        (
            *model, sh::makeAccelerator(settings.accelerator, settings.acceleratorOptions), qStart, settings.options
        ));
    }
    catch (const sh::InputError& e)
    {
        FatalErrorInFunction << "Invalid input: " << e.what() << exit(FatalError);
    }

    // The first update: a start flow that is a solution (the previous
    // velocity's rescaled, or the last one's mapped onto a fresh mesh) gives
    // the forces at the start shape at once, a uniform one only after the
    // flow has developed
    const bool warmStart = !uniformStart(U);
    const label firstCoupling = warmStart ? settings.firstCouplingWarmStart : settings.firstCoupling;
    Info<< "shellSimpleFoam: the start flow is " << (warmStart ? "a solution" : "uniform")
        << ": the first shell update after " << firstCoupling << " iterations" << endl;

    // The iteration cap of the coupled solve (not controlDict's endTime,
    // which caps one flow solve of the fixed-point scheme)
    runTime.setEndTime(runTime.startTime().value() + settings.maxIterations*runTime.deltaTValue());

    namespace js = sh::json;
    js::Json names = js::Json::array();
    for (const auto& t : inputs.kinematics.terms()) names.push_back(t.name);
    js::Json record;
    record["solver"] = "shellSimpleFoam";
    record["end"] = "running";
    record["converged"] = false;
    record["settings"] =
    {
        {"accelerator", settings.accelerator},
        {"initialRelaxation", settings.acceleratorOptions.initialRelaxation},
        {"maxColumns", settings.acceleratorOptions.maxColumns},
        {"tolerance", settings.options.tolerance},
        {"divergenceFactor", settings.options.divergenceFactor},
        {"loadIncrements", settings.options.step.loadIncrements},
        {"minimiser", settings.minimiser},
        {"couplingInterval", settings.couplingInterval},
        {"firstCoupling", settings.firstCoupling},
        {"firstCouplingWarmStart", settings.firstCouplingWarmStart},
        {"startFlow", warmStart ? "solution" : "uniform"},
        {"firstUpdateAfter", firstCoupling},
        {"maxCouplings", settings.maxCouplings},
        {"maxIterations", settings.maxIterations}
    };
    record["names"] = names;
    record["scale"] = js::array(iteration->scale());
    record["qStart"] = js::array(qStart);
    record["qMesh"] = js::array(qMesh);
    record["processors"] = Pstream::nProcs();
    record["updates"] = js::Json::array();
    record["motions"] = js::Json::array();
    const fileName recordDir = runTime.globalPath()/"postProcessing"/"shellCoupling";

    functionObjects::shellForces* forces = nullptr;
    // The scale-aware settling test, over shellForces' own window
    std::unique_ptr<sh::ForceSettling> settling;
    label sampled = -1;   // the iteration of the last forces added to it
    // The state the mesh is moved to (written with the fields at the end:
    // the next solve can start from this mesh)
    Eigen::VectorXd qMeshNow = qMesh;
    std::unique_ptr<shellCoupling::shellMeshMotion> motion;

    // Move the mesh to q; a rejected motion is undone. Returns ok.
    auto move = [&](const Eigen::VectorXd& q, const char* why) -> bool
    {
        const shellCoupling::shellMeshMotion::report r = motion->moveTo(q);
        js::Json m =
        {
            {"iteration", runTime.timeIndex()}, {"why", why}, {"q", js::array(q)},
            {"ok", r.ok}, {"valid", r.valid}, {"meshOk", r.meshOk}, {"wrongFaces", r.wrongFaces},
            {"newWrongFaces", r.newWrongFaces}, {"maxNonOrtho", r.maxNonOrtho}, {"maxDisplacement", r.maxDisplacement},
            {"maxStep", r.maxStep}, {"maxMeshDisplacement", r.maxMeshDisplacement}, {"seconds", r.seconds}
        };
        Info<< "shellSimpleFoam: mesh moved (" << why << "): sheet displacement up to "
            << r.maxDisplacement << " m (" << r.maxStep << " m in this motion; other points up to "
            << r.maxMeshDisplacement << " m), "
            << (r.valid ? "cells valid" : "INVALID cells") << ", "
            << (r.meshOk ? "checkMesh OK" : "checkMesh fails") << ", non-orthogonality up to "
            << r.maxNonOrtho << " deg, " << r.newWrongFaces
            << " faces newly beyond the quality limits (" << r.wrongFaces << " in all, "
            << motion->referenceWrongFaces() << " in the reference mesh): "
            << (r.ok ? "accepted" : "REJECTED") << ", " << r.seconds << " s" << endl;
        if (!r.ok)
        {
            m["restoredOk"] = r.restoredOk;
            Info<< "shellSimpleFoam: the motion is undone: the mesh is back at its last accepted"
                << " shape (" << (r.restoredOk ? "which passes the checks" : "which FAILS the checks")
                << ")" << endl;
        }
        record["motions"].push_back(m);
        if (r.ok)
        {
            qMeshNow = q;
        }
        // The fluxes of the moved mesh: a steady solve, no mesh flux
        phi = fvc::flux(U);
        return r.ok;
    };

    auto finish = [&](const word& end, const bool converged, const word& why)
    {
        record["end"] = end;
        record["converged"] = converged;
        record["flowIterations"] = runTime.timeIndex() - runTime.startTimeIndex();
        record["wallSeconds"] = wallSeconds();
        // The shape of the mesh, which the last forces belong to
        record["q"] = js::array(qMeshNow);
        if (forces)
        {
            forces->setCouplingRecord(record.dump());
            forces->writeFinalResult(why);
        }
        writeRecord(recordDir, record);
        Info<< "shellSimpleFoam: " << end << " after " << record["flowIterations"].get<label>()
            << " iterations and " << record["updates"].size() << " shell updates" << endl;
        runTime.writeAndEnd();
        // Function objects write at a write time from the next loop(), which never
        // comes after a coupled end: the surface samples (the report's y = 0 plane,
        // controlDict yPlane) are written here, with the final fields. Only those:
        // shellForces has written its result above.
        functionObjectList& objects = runTime.functionObjects();
        forAll(objects, i)
        {
            // an object with writeControl etc. is wrapped in a timeControl
            const functionObject& fo =
                isA<functionObjects::timeControl>(objects[i])
              ? refCast<const functionObjects::timeControl>(objects[i]).filter()
              : objects[i];
            if (fo.type() == "surfaces")
            {
                objects[i].execute();
                objects[i].write();
            }
        }
    };

    label sinceMove = 0;
    label couplings = 0;
    bool waiting = false;   // consistent to the tolerance, waiting for the forces to settle
    bool done = false;

    Info<< "\nStarting time loop\n" << endl;

    while (!done && simple.loop())
    {
        Info<< "Time = " << runTime.timeName() << nl << endl;

        if (!forces)
        {
            // The function objects exist from the first loop() on
            forces = &findShellForces(runTime);
            forces->setCoupled(true);
            settling = makeSettling(runTime, *forces, iteration->scale());
            motion.reset(new shellCoupling::shellMeshMotion
            (
                mesh, forces->patchIDs(), *surface, qMesh, meshQuality
            ));
            record["sheetPoints"] = motion->sheetPoints();
            record["sheetMappingDistance"] = motion->maxMappingDistance();
            record["referenceWrongFaces"] = motion->referenceWrongFaces();
            Info<< "shellSimpleFoam: " << motion->sheetPoints() << " sheet points mapped at the mesh's"
                << " shape, max distance from the surface " << motion->maxMappingDistance() << " m" << endl;
            if ((qStart - qMesh).norm() > 0)
            {
                if (!move(qStart, "start"))
                {
                    record["remeshState"] = js::array(qStart);
                    finish("remesh", false, "remesh");
                    done = true;
                    break;
                }
            }
            forces->setCouplingRecord(record.dump());
        }
        else if (forces->executed() > 0)
        {
            const functionObjects::shellForces::evaluation& latest = forces->latest();
            if (latest.iteration != sampled)
            {
                sampled = latest.iteration;
                settling->add(latest.force.x(), toEigen(latest.generalised));
            }
            ++sinceMove;
            const label wanted = couplings == 0 ? firstCoupling : settings.couplingInterval;
            const bool windowSettled = forces->settled();
            const bool scaledSettled = settling->settled();
            if (sinceMove >= wanted || (waiting && (windowSettled || scaledSettled)))
            {
                const functionObjects::shellForces::evaluation& e = forces->latest();
                sh::CouplingUpdate u;
                try
                {
                    u = iteration->update(toEigen(e.generalised));
                }
                catch (const std::exception& err)
                {
                    record["error"] = err.what();
                    finish("failed", false, "failed");
                    FatalErrorInFunction << "shell update at iteration " << runTime.timeIndex()
                        << ": " << err.what() << exit(FatalError);
                }
                ++couplings;
                const bool settled = windowSettled || scaledSettled;
                record["updates"].push_back
                ({
                    {"iteration", runTime.timeIndex() - 1}, {"residual", js::number(u.residual)},
                    {"consistent", u.converged}, {"diverged", u.diverged}, {"settled", settled},
                    {"settledBy", windowSettled ? "window" : (scaledSettled ? "scaledForces" : "")},
                    {"windowVariation", js::number(e.variation)},
                    {"scaledForceVariation", js::number(settling->forceVariation())},
                    {"drag", e.force.x()}, {"lift", e.force.z()},
                    {"forces", js::array(u.forces)}, {"state", js::array(u.state)},
                    {"fullStep", js::array(u.fullStep)}, {"fullStepSnaps", u.fullStepSnaps},
                    {"next", js::array(u.next)}, {"relaxation", js::number(u.relaxation)},
                    {"secantPairs", u.secantPairs}, {"approaches", u.approaches},
                    {"snapped", u.snapped}, {"moveDistance", js::number(u.moveDistance)}
                });
                Info<< "shellSimpleFoam: update " << couplings << " at iteration "
                    << runTime.timeIndex() - 1 << ": residual " << u.residual << " (tolerance "
                    << settings.options.tolerance << "), drag " << e.force.x() << " N, lift "
                    << e.force.z() << " N, forces " << e.generalised
                    << (settled ? ", settled" : "") << (u.snapped ? ", SNAP" : "") << endl;

                // G(q) under the last forces, with its residual: the
                // reported equilibrium whatever the end
                record["residual"] = u.residual;
                record["qEquilibrium"] = js::array(u.fullStep);
                if (u.diverged)
                {
                    Info<< "shellSimpleFoam: the coupled iteration diverges: residual " << u.residual
                        << " after " << couplings << " updates, the first " << iteration->history().front().residual
                        << " (divergence factor " << settings.options.divergenceFactor << ")" << endl;
                    finish("diverged", false, "diverged");
                    done = true;
                    break;
                }
                if (u.converged && settled)
                {
                    finish("converged", true, "converged");
                    done = true;
                    break;
                }
                if (couplings >= settings.maxCouplings)
                {
                    finish("capped", false, "capped");
                    done = true;
                    break;
                }
                if (u.converged)
                {
                    waiting = true;
                    sinceMove = 0;
                }
                else
                {
                    waiting = false;
                    if (!move(u.next, "update"))
                    {
                        // Back on u.state; the state to remesh at is u.next
                        // (an equilibrium of the relaxed load nextLoad)
                        record["remeshState"] = js::array(u.next);
                        finish("remesh", false, "remesh");
                        done = true;
                        break;
                    }
                    forces->moveShell(toFoam(u.next));
                    settling->restart();
                    sinceMove = 0;
                }
                forces->setCouplingRecord(record.dump());
                writeRecord(recordDir, record);
            }
        }

        // --- Pressure-velocity SIMPLE corrector
        {
            #include "UEqn.H"
            #include "pEqn.H"
        }

        laminarTransport.correct();
        turbulence->correct();

        runTime.write();

        runTime.printExecutionTime(Info);
    }

    if (!done)
    {
        // maxIterations flow iterations
        finish("iterationCap", false, "iterationCap");
    }

    Info<< "End\n" << endl;

    return 0;
}


// ************************************************************************* //
