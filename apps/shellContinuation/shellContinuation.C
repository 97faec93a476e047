/*---------------------------------------------------------------------------*\
  snapfoam: reduced shell model of a pre-stressed aileron coupled to OpenFOAM
-------------------------------------------------------------------------------
License
    This file is part of snapfoam, GPL-3.0-or-later (see the repository).

Application
    shellContinuation

Description
    Every equilibrium branch of the shell under the aerodynamic load,
    grad E(q) = lambda c(q) with lambda = 1/2 rho U^2, traced through its
    folds on a Gaussian-process model of c(q) learned from the flow solves
    stored in the case (src/shell/aero/AeroelasticStudy.hpp): stability,
    fold velocities with error bars, beside each fold the frozen-load limit
    of its stretch (where a velocity loop snaps instead: FrozenLoadLimit.hpp)
    and the gap to it, the bistable interval, the verification
    of folds and branch points by direct flow solves, and the flow solves the
    diagram still needs. scripts/continuationStudy.py runs it in a loop with
    the flow solves it asks for; run alone, it reports on what is stored.

    Reads constant/shellProperties (the shell), system/continuation:

    \verbatim
    Umax                     60;     // m/s, trace branches up to here
    solveVelocityMin         10;     // m/s, slower samples are solved at this U
    modelTolerance           0.2;    // relative error of c(q) allowed along a branch
    velocityTolerance        0.5;    // m/s: its effect 1/2 U |dc|/|c| allowed
    shapeMetric              surfaceSlope; // distance between shapes of the model of c(q):
                                     // surfaceSlope (RMS slope change, any kinematics)
                                     // or coordinateScale (q / scale)
    fitWeights               load;   // the outputs' weights in the fit of the model's
                                     // hyperparameters: uniform, or load (by their share
                                     // of the scaled load)
    trustRadius              0.5;    // distance from a solve beyond which c(q) is not trusted
    extendLookahead          0.5;    // an extend solve goes this fraction of its distance to
                                     // the nearest solve further along the branch's tangent
    verifyTolerance          0.05;   // coupled residual of a verification solve
    verifyPointsPerBranch    3;
    maxExploreSamples        4;      // solves spent looking for other branches
    meshForceBias            0.07;   // generalised forces low by (mesh study)
    meshForceBiasUncertainty 0.03;
    noiseFraction            -1;     // < 0: fitted; else fixed fraction of RMS
    lengthScaleMin           0.25;   // bounds of the model's length scale (scaled q)
    lengthScaleMax           5;
    \endverbatim

    and the store postProcessing/aeroStore/solves.json (samples with q, U,
    rho, lambda, forces, drag, lift, meshKey, kind). Writes
    postProcessing/continuation/{branches.csv, folds.json, requests.json},
    and keeps what depends on the shell alone (unloaded states, opened
    tip-load seeds, each solve's frozen-direction seeds) in
    postProcessing/continuation/shellStates-<key>.json, reused by every later
    round and run of the same shell model (key: a hash of the kinematics and
    every coefficient of the energy; a thickness factor is another model),
    and with -thicknessFactors thicknessSweep.{csv,json}: the same study for
    a laminate of scaled thickness (A x f, D x f^3) on the stored solves, no
    new solve asked, saying where the stored solves do not cover the branches.

Usage
    shellContinuation [-case DIR] [-store FILE] [-meshKey KEY]
                      [-thicknessFactors '(0.9 1 1.1)']
    shellContinuation -probe '(q1 q3 q4)' -probeU U   (the model at one state)

\*---------------------------------------------------------------------------*/

#include "argList.H"
#include "Time.H"
#include "IOdictionary.H"
#include "OSspecific.H"

#include "dictionaryReading.H"
#include "shellModelDictionary.H"

#include "aero/AeroelasticStudy.hpp"
#include "core/Error.hpp"
#include "core/Json.hpp"

#include <fstream>
#include <iomanip>
#include <set>

using namespace Foam;
namespace sh = ::snapfoam::shell;

namespace
{

// The velocity loop's bound (scripts/snapfoamloop/config.py, UMAX_LIMIT): far
// above the tunnel's 30 m/s, still an incompressible flow
const scalar maxVelocity = 150;

// The value of a magnitude of system/continuation, if at most `limit` (huge
// values overflowed the study: 1e300 ended in floating point exceptions)
scalar atMost(const dictionary& dict, const word& key, const scalar value, const scalar limit, const char* why)
{
    if (!(value <= limit))
    {
        FatalIOErrorInFunction(dict)
            << "Entry '" << key << "' in " << dict.name() << ": value " << value
            << " is above " << limit << " (" << why << ")" << nl << exit(FatalIOError);
    }
    return value;
}

sh::AeroelasticStudyOptions readOptions(const dictionary& dict)
{
    sh::AeroelasticStudyOptions o;
    o.velocityMax = atMost(dict, "Umax", shellCoupling::readPositiveScalar(dict, "Umax"), maxVelocity,
                           "m/s: the velocity loop's bound, an incompressible flow");
    o.solveVelocityMin = shellCoupling::readPositiveScalar(dict, "solveVelocityMin");
    o.modelTolerance = shellCoupling::readPositiveScalar(dict, "modelTolerance");
    o.velocityTolerance = shellCoupling::readPositiveScalar(dict, "velocityTolerance");
    o.trustRadius = shellCoupling::readPositiveScalar(dict, "trustRadius");
    o.extendLookahead = shellCoupling::readFiniteScalar(dict, "extendLookahead");
    o.shapeMetric = shellCoupling::readWord(dict, "shapeMetric", wordList({"coordinateScale", "surfaceSlope"}));
    o.fitWeights = shellCoupling::readWord(dict, "fitWeights", wordList({"uniform", "load"}));
    o.verifyTolerance = shellCoupling::readPositiveScalar(dict, "verifyTolerance");
    o.verifyPointsPerBranch = int(shellCoupling::readNonNegativeLabel(dict, "verifyPointsPerBranch"));
    o.maxExploreSamples = int(shellCoupling::readNonNegativeLabel(dict, "maxExploreSamples"));
    o.meshForceBias = shellCoupling::readFiniteScalar(dict, "meshForceBias");
    o.meshForceBiasUncertainty = shellCoupling::readFiniteScalar(dict, "meshForceBiasUncertainty");
    o.process.noiseFraction = shellCoupling::readFiniteScalar(dict, "noiseFraction");
    o.process.lengthScaleMin = shellCoupling::readPositiveScalar(dict, "lengthScaleMin");
    o.process.lengthScaleMax = shellCoupling::readPositiveScalar(dict, "lengthScaleMax");
    atMost(dict, "velocityTolerance", o.velocityTolerance, o.velocityMax, "m/s: at most Umax");
    atMost(dict, "trustRadius", o.trustRadius, 100, "a scaled distance: 1 is about a tip rotation of 15 degrees");
    atMost(dict, "extendLookahead", o.extendLookahead, 2, "a fraction of the distance to the nearest solve");
    atMost(dict, "verifyTolerance", o.verifyTolerance, 1, "a relative residual");
    atMost(dict, "maxExploreSamples", o.maxExploreSamples, 10000, "flow solves");
    atMost(dict, "noiseFraction", o.process.noiseFraction, 1, "a fraction of the forces' RMS; < 0: fitted");
    for (const word key : {"meshForceBias", "meshForceBiasUncertainty"})
    {
        atMost(dict, key, mag(dict.get<scalar>(key)), 1, "a fraction of the forces");
    }
    for (const word key : {"lengthScaleMin", "lengthScaleMax"})
    {
        atMost(dict, key, dict.get<scalar>(key), 1e3, "a length in scaled coordinates, O(1)");
    }
    return o;
}

// The store's samples of one mesh (the flow's settings key), with the density
// they share; a store that mixes meshes without -meshKey is refused.
std::vector<sh::AerodynamicSample> readStore(const fileName& path, const bool explicitStore, const word& meshKey,
                                            label size, double& rho)
{
    std::vector<sh::AerodynamicSample> out;
    if (!isFile(path))
    {
        // no store yet: the study starts (and asks for its first solves); a
        // store named with -store must exist
        if (explicitStore)
        {
            FatalErrorInFunction << "-store " << path << " is not a file" << exit(FatalError);
        }
        return out;
    }
    sh::json::Json j;
    try
    {
        std::ifstream is(path);
        j = sh::json::Json::parse(is);
    }
    catch (const std::exception& e)
    {
        FatalErrorInFunction << "The store " << path << " is not JSON: " << e.what() << exit(FatalError);
    }
    if (!j.contains("samples") || !j["samples"].is_array())
    {
        FatalErrorInFunction << "The store " << path << " has no samples list" << exit(FatalError);
    }
    std::set<std::string> keys;
    std::set<double> densities;
    label stored = 0;
    for (const auto& s : j["samples"])
    {
        if (!s.is_object())
        {
            FatalErrorInFunction << "Sample " << stored + 1 << " of " << path << " is not an object {...}"
                << exit(FatalError);
        }
        ++stored;
        const std::string id = s.value("id", std::string("?"));
        // a value that is not a finite number within bounds is refused, naming it
        // (1e300 ended in floating point exceptions in the model of c(q))
        auto finite = [&](const char* key, const double v, const double limit)
        {
            if (!(std::abs(v) <= limit))
            {
                FatalErrorInFunction << "Sample " << id << " of " << path << ": " << key << " = " << v
                    << " is not a finite number of magnitude at most " << limit << exit(FatalError);
            }
            return v;
        };
        try
        {
            const std::string key = s.at("meshKey").get<std::string>();
            if (!meshKey.empty() && key != meshKey) continue;
            keys.insert(key);
            sh::AerodynamicSample a;
            a.id = id;
            a.kind = s.value("kind", std::string());
            const auto q = s.at("q").get<std::vector<double>>();
            const auto F = s.at("forces").get<std::vector<double>>();
            if (label(q.size()) != size || label(F.size()) != size)
            {
                FatalErrorInFunction << "Sample " << id << " of " << path << " has " << q.size()
                    << " coordinates and " << F.size() << " forces, the kinematics has " << size
                    << " (a store of another model?)" << exit(FatalError);
            }
            for (const double v : q) finite("q", v, shellCoupling::maxStateMagnitude);
            for (const double v : F) finite("forces", v, 1e9);
            a.q = Eigen::Map<const Eigen::VectorXd>(q.data(), size);
            a.forces = Eigen::Map<const Eigen::VectorXd>(F.data(), size);
            a.velocity = finite("U", s.at("U").get<double>(), maxVelocity);
            a.lambda = finite("lambda", s.at("lambda").get<double>(), 0.5*1e3*maxVelocity*maxVelocity);
            a.drag = finite("drag", s.at("drag").get<double>(), 1e9);
            a.lift = finite("lift", s.at("lift").get<double>(), 1e9);
            const double rho = finite("rho", s.at("rho").get<double>(), 1e3);
            // lambda is 1/2 rho U^2 of the solve (c = F / lambda rests on it)
            if (!(a.velocity > 0) || !(rho > 0)
             || !(std::abs(a.lambda - 0.5*rho*a.velocity*a.velocity) <= 1e-6*a.lambda))
            {
                FatalErrorInFunction << "Sample " << id << " of " << path << ": U = " << a.velocity
                    << " m/s, rho = " << rho << " and lambda = " << a.lambda
                    << " Pa must be positive with lambda = 1/2 rho U^2" << exit(FatalError);
            }
            densities.insert(rho);
            if (!s.value("converged", true)) continue;  // never a sample of a flow that did not converge
            out.push_back(a);
        }
        catch (const sh::json::Json::exception& e)
        {
            FatalErrorInFunction << "Sample " << id << " of " << path << ": " << e.what() << exit(FatalError);
        }
    }
    if (!meshKey.empty() && keys.empty())
    {
        FatalErrorInFunction << "-meshKey " << meshKey << ": none of the " << stored << " solves of "
            << path << " has it" << exit(FatalError);
    }
    if (keys.size() > 1)
    {
        FatalErrorInFunction << "The store " << path << " holds solves of " << label(keys.size())
            << " different flow settings (meshKey); choose one with -meshKey" << exit(FatalError);
    }
    if (densities.size() > 1)
    {
        FatalErrorInFunction << "The samples of " << path << " disagree on the density rho" << exit(FatalError);
    }
    if (!densities.empty()) rho = *densities.begin();
    return out;
}

// The shape-only states of one shell model (src/shell/aero/AeroShellStates.hpp),
// kept in dir/shellStates-<key>.json: computed once per shell (about a minute
// of CPU for the unloaded states at N = 9 or 36), then read back by every
// later round, run and thickness factor of the same shell. A file that does
// not parse or belongs to another model is recomputed (and said so).
sh::AeroShellStates loadShellStates(const fileName& dir, const sh::ShellEnergyModel& model)
{
    const std::string key = sh::shellModelKey(model);
    const fileName path = dir/("shellStates-" + key + ".json");
    if (isFile(path))
    {
        try
        {
            std::ifstream is(path);
            const sh::json::Json j = sh::json::Json::parse(is);
            sh::AeroShellStates s = sh::aeroShellStatesFromJson(j, model.size(), path);
            if (s.key == key)
            {
                Info<< "Shell states of this shell model read from " << path << " (computed once in "
                    << s.seconds << " s; " << label(s.frozen.size()) << " solves' frozen-direction seeds)" << endl;
                return s;
            }
            WarningInFunction << path << " holds the states of shell " << s.key.c_str() << ", not " << key.c_str()
                << ": recomputed" << endl;
        }
        catch (const std::exception& e)
        {
            WarningInFunction << path << " is not readable (" << e.what() << "): recomputed" << endl;
        }
    }
    sh::AeroShellStates s = sh::computeAeroShellStates(model);
    // kept at once: a round stopped later does not lose them
    sh::json::writeFile(path, sh::aeroShellStatesJson(s));
    Info<< "Shell states of this shell model computed in " << s.seconds << " s (" << label(s.unloaded.size())
        << " unloaded, " << label(s.openedTipLoad.size()) << " opened tip-load seeds), kept in " << path << endl;
    return s;
}

void saveShellStates(const fileName& dir, const sh::AeroShellStates& s)
{
    sh::json::writeFile(dir/("shellStates-" + s.key + ".json"), sh::aeroShellStatesJson(s));
}

void writeThicknessSweep(const fileName& dir, const sh::ShellEnergyModel& base, const shellCoupling::shellModelInputs& inputs,
                         const scalarList& factors, const std::vector<sh::AerodynamicSample>& samples,
                         sh::AeroelasticStudyOptions options)
{
    options.requestVerification = false;
    std::ofstream csv(dir/"thicknessSweep.csv");
    csv << "thicknessFactor,snapThrough_m_s,snapThroughError_m_s,snapBack_m_s,snapBackError_m_s,"
           "bistableFrom_m_s,bistableTo_m_s,folds,branches,covered,newSolvesNeeded\n" << std::setprecision(8);
    sh::json::Json j = sh::json::Json::array();
    for (const scalar f : factors)
    {
        if (!(f > 0)) FatalErrorInFunction << "-thicknessFactors: " << f << " is not positive" << exit(FatalError);
        sh::ShellParameters p = inputs.parameters;
        p.stiffness.A *= f;
        p.stiffness.D *= f * f * f;
        const sh::ShellEnergyModel model(p, inputs.kinematics, inputs.airyOrder);
        sh::AeroShellStates states = loadShellStates(dir, model);
        const sh::AeroelasticStudyResult r = sh::runAeroelasticStudy(model, samples, options, states);
        saveShellStates(dir, states);
        const sh::AeroFold* through = nullptr;
        const sh::AeroFold* back = nullptr;
        for (const auto& fold : r.folds)
        {
            if (fold.kind == "snapThrough" && (!through || fold.point.velocity < through->point.velocity)) through = &fold;
            if (fold.kind == "snapBack" && (!back || fold.point.velocity > back->point.velocity)) back = &fold;
        }
        auto cell = [](const sh::AeroFold* x, bool error) {
            std::ostringstream os;
            os << std::setprecision(6);
            if (x) os << (error ? x->error.total : x->point.velocity);
            return os.str();
        };
        csv << f << ',' << cell(through, false) << ',' << cell(through, true) << ',' << cell(back, false) << ','
            << cell(back, true) << ',';
        if (r.bistableInterval) csv << r.bistableInterval->first << ',' << r.bistableInterval->second;
        else csv << ',';
        // covered: the stored solves sample and explore every branch (no
        // verification is asked in a sweep; folds.json-style verification
        // status is in thicknessSweep.json)
        csv << ',' << r.folds.size() << ',' << r.branches.size() << ',' << (r.covered ? 1 : 0) << ','
            << r.requests.size() << '\n';
        sh::json::Json e;
        e["thicknessFactor"] = f;
        e["snapThrough_m_s"] = through ? sh::json::number(through->point.velocity) : sh::json::Json(nullptr);
        e["snapBack_m_s"] = back ? sh::json::number(back->point.velocity) : sh::json::Json(nullptr);
        // beside each snap, where a loop would snap instead (null: at the fold)
        auto limit = [](const sh::AeroFold* x) {
            return x && x->frozenLoad.velocity ? sh::json::number(*x->frozenLoad.velocity) : sh::json::Json(nullptr);
        };
        e["snapThroughFrozenLoadLimit_m_s"] = limit(through);
        e["snapBackFrozenLoadLimit_m_s"] = limit(back);
        e["covered"] = r.covered;
        e["complete"] = r.complete;
        e["incomplete"] = r.incomplete;
        e["unexploredSeeds"] = label(r.unexploredSeeds.size());
        e["failedVerifications"] = r.failedVerifications;
        e["newSolvesNeeded"] = sh::json::Json::array();
        for (const auto& q : r.requests)
            e["newSolvesNeeded"].push_back({{"q", sh::json::array(q.q)}, {"U", q.velocity}, {"kind", q.kind},
                                            {"reason", q.reason}});
        j.push_back(e);
        Info<< "thickness x " << f << ": " << sh::summariseAeroelasticStudy(r).c_str();
    }
    sh::json::writeFile(dir/"thicknessSweep.json", j);
}

} // namespace

int main(int argc, char* argv[])
{
    argList::addNote
    (
        "Every equilibrium branch of the shell under the aerodynamic load, on a"
        " model of the stored flow solves; folds, stability, verification, and"
        " the flow solves still needed"
    );
    argList::noParallel();
    argList::addOption("store", "file", "the flow-solve store (default postProcessing/aeroStore/solves.json)");
    argList::addOption("meshKey", "key", "use the stored solves of these flow settings only");
    argList::addOption("thicknessFactors", "(f1 f2 ..)", "also the study for laminates f times as thick");
    argList::addOption("probe", "(q1 q3 ..)", "print the model's forces at this shape (with -probeU) and the residual");
    argList::addOption("probeU", "U", "with -probe: the velocity (m/s)");

    #include "setRootCase.H"
    #include "createTime.H"

    const IOdictionary properties = shellCoupling::readConstantDictionary(runTime, "shellProperties");
    const shellCoupling::shellModelInputs inputs = shellCoupling::readShellModel(properties);
    IOdictionary studyDict
    (
        IOobject("continuation", runTime.system(), runTime, IOobject::MUST_READ, IOobject::NO_WRITE)
    );
    sh::AeroelasticStudyOptions options = readOptions(studyDict);

    const fileName store = args.getOrDefault<fileName>
    (
        "store", runTime.path()/"postProcessing"/"aeroStore"/"solves.json"
    );
    const word meshKey = args.getOrDefault<word>("meshKey", word::null);
    if (args.found("probeU") && !args.found("probe"))
    {
        FatalErrorInFunction << "Option -probeU belongs to -probe: give -probe too, or leave -probeU out"
            << exit(FatalError);
    }
    // Read before the study runs: a bad list is an error, not a late one
    scalarList thicknessFactors;
    if (args.found("thicknessFactors"))
    {
        thicknessFactors = shellCoupling::readOptionList(args, "thicknessFactors", 10, 100);
        if (thicknessFactors.empty())
        {
            FatalErrorInFunction << "-thicknessFactors needs at least one factor" << exit(FatalError);
        }
        for (const scalar f : thicknessFactors)
        {
            if (!(f > 0))
            {
                FatalErrorInFunction << "-thicknessFactors: " << f << " is not positive" << exit(FatalError);
            }
        }
    }
    const fileName outDir = runTime.path()/"postProcessing"/"continuation";
    mkDir(outDir);

    try
    {
        const std::vector<sh::AerodynamicSample> samples =
            readStore(store, args.found("store"), meshKey, inputs.kinematics.size(), options.density);
        const sh::ShellEnergyModel model(inputs.parameters, inputs.kinematics, inputs.airyOrder);
        Info<< "Continuation on " << label(samples.size()) << " stored flow solves (" << store << ")"
            << ", Umax " << options.velocityMax << " m/s" << endl;
        if (args.found("probe"))
        {
            const scalarList qp(shellCoupling::readOptionList(args, "probe", shellCoupling::maxStateMagnitude, 1000));
            if (qp.size() != inputs.kinematics.size() || !args.found("probeU") || samples.empty())
            {
                FatalErrorInFunction << "-probe needs one value per coordinate, -probeU and stored solves"
                    << exit(FatalError);
            }
            Eigen::VectorXd q(qp.size());
            forAll(qp, j) { q[j] = qp[j]; }
            const double U = shellCoupling::readOptionScalar(args, "probeU", maxVelocity);
            if (!(U > 0))
            {
                FatalErrorInFunction << "-probeU " << U << " must be a velocity > 0 (m/s)" << exit(FatalError);
            }
            const double lambda = 0.5 * options.density * U * U;
            const sh::AerodynamicModel aero = sh::makeAerodynamicModel(samples, model, options);
            const Eigen::VectorXd F = lambda * aero.forces(q);
            const Eigen::VectorXd sd = lambda * aero.forcesStandardDeviation(q);
            const Eigen::VectorXd g = model.total().gradient(q);
            const Eigen::VectorXd s = model.coordinateScale();
            Info<< "probe at U = " << U << " m/s (lambda " << lambda << " Pa):" << nl;
            for (int j = 0; j < q.size(); ++j)
            {
                Info<< "  " << model.kinematics().term(j).name.c_str() << ": model F " << F[j] << " +- " << sd[j]
                    << ", grad E " << g[j] << nl;
            }
            Info<< "  drag " << lambda * aero.dragPerLambda(q) << " N, lift " << lambda * aero.liftPerLambda(q)
                << " N; relative residual |grad E - F| / |F| (scaled) "
                << (g - F).cwiseProduct(s).norm() / F.cwiseProduct(s).norm() << nl << "End" << endl;
            return 0;
        }
        sh::AeroShellStates states = loadShellStates(outDir, model);
        const sh::AeroelasticStudyResult r = sh::runAeroelasticStudy(model, samples, options, states);
        saveShellStates(outDir, states);
        sh::writeAeroBranchesCsv(outDir/"branches.csv", model, r);
        sh::writeAeroFoldsJson(outDir/"folds.json", model, options, r);
        sh::writeAeroRequestsJson(outDir/"requests.json", r);
        Info<< sh::summariseAeroelasticStudy(r).c_str();
        if (args.found("thicknessFactors"))
        {
            if (!r.complete)
            {
                WarningInFunction << "The study is not complete: the thickness sweep uses the solves stored so far"
                    << endl;
            }
            writeThicknessSweep(outDir, model, inputs, thicknessFactors, samples, options);
        }
    }
    catch (const sh::InputError& e)
    {
        FatalErrorInFunction << "Invalid input: " << e.what() << exit(FatalError);
    }
    catch (const sh::ConvergenceError& e)
    {
        FatalErrorInFunction << "Did not converge: " << e.what() << exit(FatalError);
    }
    Info<< "Wrote " << outDir/"branches.csv" << ", folds.json, requests.json" << nl << "End" << endl;
    return 0;
}

// ************************************************************************* //
