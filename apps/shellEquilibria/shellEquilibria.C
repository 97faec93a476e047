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

    With the root switches support {} / clamp {} (shellModelDictionary.H,
    docs/model.md) the extra coordinates (phi, qc, qs) are named in every
    output. A compliant support keeps the energy quadratic in all but one
    coordinate (the exhaustive search applies); an imperfect clamp does not,
    and the shallow tip-load path is then traced by continuation from the
    unloaded state (thresholds.json says so; other equilibria are not
    searched for).

    With -loadDirection '(c1 c3 c4)' (one value per coordinate, generalised
    forces per unit lambda, SI) it instead studies the dead load lambda c
    frozen in that direction over [lambdaMin, lambdaMax] (-lambdaMax is then
    required): every equilibrium, the stability of each branch, the folds
    (ascending lambda, located exactly) and, with -lambda, the equilibria at
    that lambda. Writes postProcessing/shellEquilibria/frozenLoad.json (keys
    in src/shell/equilibria/FrozenLoadStudy.cpp); the equilibria {}
    sub-dictionary is not needed then.

    With -allEquilibria '(0 20)' it lists every equilibrium at those shallow
    tip loads (N) for any kinematics, by total-degree homotopy
    (src/shell/homotopy: 3^N paths, each accounted for; an incomplete
    accounting is a FatalError after the file is written) and writes
    postProcessing/shellEquilibria/allEquilibria.json, including the
    polynomial system solved, for an independent solver.

Usage
    shellEquilibria [-case DIR] [-printEnergy] [-noPlot]
    shellEquilibria [-case DIR] -loadDirection '(c1 c3 c4)' -lambdaMax L
                    [-lambdaMin L0] [-nLoads N] [-lambda value]
    shellEquilibria [-case DIR] -allEquilibria '(F1 F2 ...)'

\*---------------------------------------------------------------------------*/

#include "argList.H"
#include "Time.H"
#include "IOdictionary.H"
#include "OSspecific.H"

#include "dictionaryReading.H"
#include "shellModelDictionary.H"

#include "equilibria/EquilibriumStudy.hpp"
#include "equilibria/FrozenLoadStudy.hpp"
#include "equilibria/UnloadedStates.hpp"
#include "equilibria/LocalMinimiser.hpp"
#include "homotopy/AllEquilibriaReport.hpp"
#include "equilibria/LoadSweep.hpp"
#include "core/Error.hpp"
#include "core/Json.hpp"

#include <chrono>
#include <cstdlib>
#include <iostream>
#include <sstream>

using namespace Foam;
namespace sh = ::snapfoam::shell;

namespace
{

// Whether the exhaustive search applies (the energy quadratic in all
// coordinates but one): false for an imperfect clamp (docs/model.md).
bool exhaustiveApplies(const sh::ShellEnergyModel& model)
{
    try
    {
        const sh::EquilibriumFinder finder(model);
        return true;
    }
    catch (const sh::InputError&)
    {
        return false;
    }
}

sh::json::Json stateJson(const sh::Kinematics& k, const Eigen::VectorXd& q)
{
    sh::json::Json o = sh::json::Json::object();
    for (int j = 0; j < k.size(); ++j) o[k.term(j).name] = sh::json::number(q[j]);
    return o;
}

// The tip-load study where the exhaustive search does not apply: the unloaded
// equilibrium by Newton from q = 0, the shallow tip dead load traced from it
// by pseudo-arclength continuation through its folds (F2 the first load
// maximum, F1 the next minimum at which a stable branch ends), each fold
// polished by the Moore-Spence
// system (FoldLocator); then the same large-rotation continuations as the
// exhaustive study. Writes the same files (branches.csv holds the traced
// path, its branch id the segment between folds); thresholds.json says which
// method gave it and that other equilibria were not searched for.
void continuationStudy
(
    const sh::ShellEnergyModel& model,
    const sh::EquilibriumStudyOptions& options,
    const fileName& outDir
)
{
    using sh::json::Json;
    using sh::json::number;
    const auto t0 = std::chrono::steady_clock::now();
    const sh::Kinematics& k = model.kinematics();
    const Eigen::VectorXd scale = model.coordinateScale();
    const sh::EnergyPolynomial scaled = model.total().scaled(scale);
    const int n = model.size();
    // The stable unloaded states (Newton from q = 0 and from the perfect
    // clamp's: equilibria/UnloadedStates); the path is traced from the most
    // curled (largest tip rotation w_x(Lx, 0)), the one the paper loads.
    const double Lx = model.parameters().planform.Lx;
    const sh::UnloadedStates unloaded = sh::findStableUnloadedStates(model);
    const std::vector<Eigen::VectorXd>& minima = unloaded.states;
    const auto tipRotation = [&](const Eigen::VectorXd& q)
    {
        double t = 0;
        for (int j = 0; j < n; ++j) t += q[j]*k.termAt(j, Lx, 0.0).wx;
        return t;
    };
    Eigen::VectorXd q0 = minima.front();
    for (const Eigen::VectorXd& q : minima)
    {
        if (tipRotation(q) > tipRotation(q0)) q0 = q;
    }

    const sh::Planform& planform = model.parameters().planform;
    const sh::ShallowTipLoad tip(k, planform);
    sh::ContinuationOptions c;
    // Below zero too: an opened branch that survives unloading ends at F1 < 0.
    c.lambdaMin = -options.thresholdMaxLoad;
    c.lambdaMax = options.thresholdMaxLoad;
    c.lambdaScale = 10.0;
    // A richer ansatz turns the path through more folds: follow it to the ends
    // of the load range, not to a step count.
    c.maxSteps = 40000;
    c.maxFolds = 20;
    // A fold the bracketed search does not locate is retried with shorter steps.
    const auto trace = [&](const sh::LoadModel& load, sh::ContinuationOptions o)
    {
        for (int attempt = 0;; ++attempt)
        {
            try
            {
                return sh::continueEquilibria(model, load, q0, 0.0, o);
            }
            catch (const sh::ConvergenceError&)
            {
                if (attempt == 3) throw;
                o.initialStep *= 0.25;
                o.maxStep *= 0.25;
            }
        }
    };
    const sh::ContinuationResult shallow = trace(tip, c);
    const sh::FoldLocator locator(model, tip.forces(q0));
    sh::EquilibriumStudyResult r;
    {
        // A new branch wherever the load turns back (at each fold).
        int branch = 0;
        double previousStep = 0;
        for (std::size_t i = 0; i < shallow.points.size(); ++i)
        {
            const sh::ContinuationPoint& p = shallow.points[i];
            if (i > 0)
            {
                const double step = p.lambda - shallow.points[i - 1].lambda;
                if (step*previousStep < 0) ++branch;
                if (step != 0) previousStep = step;
            }
            sh::SweepPoint s;
            s.load = p.lambda;
            s.state.q = p.q;
            s.state.stable = p.stable;
            s.state.smallestEigenvalue = p.smallestEigenvalue;
            s.branch = branch;
            r.sweep.points.push_back(s);
        }
        r.sweep.branchCount = branch + 1;
    }
    // F2: the first load maximum (the curled branch ends). F1: where the
    // branch the shell lands on at F2 ends when the load comes down: the
    // stable stretch of the path (between folds) whose load range contains
    // F2, other than the curled one; its lower end is a load minimum (a fold)
    // or the end of the trace (no snap-back down to -thresholdMaxLoad). The
    // first minimum after F2 is not it in general: with a richer ansatz the
    // path turns through short stable stretches that do not exist at F2.
    struct Stretch { int branch; double lo, hi; std::size_t loFold, hiFold; int stable, points; };
    std::vector<Stretch> stretches(std::size_t(r.sweep.branchCount));
    for (std::size_t b = 0; b < stretches.size(); ++b)
    {
        stretches[b] = {int(b), 1e300, -1e300, std::size_t(-1), std::size_t(-1), 0, 0};
    }
    for (const sh::SweepPoint& p : r.sweep.points)
    {
        Stretch& st = stretches[std::size_t(p.branch)];
        st.lo = std::min(st.lo, p.load);
        st.hi = std::max(st.hi, p.load);
        st.stable += p.state.stable ? 1 : 0;
        st.points += 1;
    }
    // Fold i joins stretches i and i + 1 when the path's load reversals are
    // the folds, one for one (the usual case; otherwise no F1 is claimed).
    const bool paired = int(shallow.folds.size()) == r.sweep.branchCount - 1;
    if (paired)
    {
        for (std::size_t i = 0; i < shallow.folds.size(); ++i)
        {
            for (std::size_t b : {i, i + 1})
            {
                (shallow.foldIsMaximum[i] ? stretches[b].hiFold : stretches[b].loFold) = i;
            }
        }
    }
    std::optional<sh::FoldPoint> F2, F1;
    std::vector<int> landing;
    std::size_t f2 = std::size_t(-1);
    for (std::size_t i = 0; i < shallow.folds.size() && !F2; ++i)
    {
        if (shallow.foldIsMaximum[i])
        {
            F2 = locator.locate(shallow.folds[i].q, shallow.folds[i].lambda);
            f2 = i;
        }
    }
    if (F2 && paired)
    {
        for (std::size_t b = f2 + 1; b < stretches.size(); ++b)
        {
            const Stretch& st = stretches[b];
            if (2*st.stable > st.points && st.lo < F2->load && st.hi >= F2->load) landing.push_back(int(b));
        }
        // Several stable stretches at F2: the one that persists to the lowest
        // load (reported, with the others, in thresholds.json).
        int best = -1;
        for (int b : landing)
        {
            if (best < 0 || stretches[std::size_t(b)].lo < stretches[std::size_t(best)].lo) best = b;
        }
        if (best >= 0 && stretches[std::size_t(best)].loFold != std::size_t(-1))
        {
            const sh::ContinuationPoint& f = shallow.folds[stretches[std::size_t(best)].loFold];
            F1 = locator.locate(f.q, f.lambda);
        }
    }
    const bool f1BeyondTrace = F2 && !landing.empty() && !F1;

    // Stable crossings of F = 0 by the traced path are unloaded stable states
    // too (Newton's starts may miss an opened state the path reaches).
    std::vector<Eigen::VectorXd> crossings;
    for (std::size_t i = 1; i < shallow.points.size(); ++i)
    {
        const sh::ContinuationPoint& a = shallow.points[i - 1];
        const sh::ContinuationPoint& b = shallow.points[i];
        if ((a.lambda > 0) == (b.lambda > 0) || !(a.stable && b.stable)) continue;
        const double w = a.lambda/(a.lambda - b.lambda);
        Eigen::VectorXd guess = scale.cwiseInverse().asDiagonal()*(a.q + w*(b.q - a.q));
        const sh::MinimiserResult m = sh::minimiseLoadedEnergy(scaled, Eigen::VectorXd::Zero(n), guess, sh::MinimiserOptions{});
        if (!m.converged) continue;
        const Eigen::VectorXd q = scale.asDiagonal()*m.x;
        bool known = false;
        for (const Eigen::VectorXd& o : minima) known = known || sh::sameStableState(model, o, q);
        for (const Eigen::VectorXd& o : crossings) known = known || sh::sameStableState(model, o, q);
        if (!known) crossings.push_back(q);
    }
    std::vector<Eigen::VectorXd> allMinima = minima;
    allMinima.insert(allMinima.end(), crossings.begin(), crossings.end());

    const sh::LargeRotationTipLoad load(k, planform);
    c.lambdaMin = -1e-9;
    c.lambdaMax = options.largeRotationMaxLoad;
    c.maxFolds = 10;
    r.largeRotation = trace(load, c);
    const sh::LargeRotationFollowerTipLoad follower(k, planform);
    r.largeRotationFollower = trace(follower, c);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    sh::writeBranchesCsv(outDir/"branches.csv", model, r);
    sh::writeContinuationCsv(outDir/"largeRotationBranch.csv", model, r.largeRotation);
    sh::writeContinuationCsv(outDir/"largeRotationFollowerBranch.csv", model, r.largeRotationFollower);

    const auto fold = [&](const std::optional<sh::FoldPoint>& f) -> Json
    {
        if (!f) return nullptr;
        return Json{{"load", number(f->load)}, {"q", stateJson(k, f->q)},
                    {"newtonIterations", f->iterations}, {"residual", number(f->residual)}};
    };
    const auto folds = [&](const sh::ContinuationResult& lr, const std::string& method) -> Json
    {
        Json FF2 = nullptr, FF1 = nullptr, list = Json::array();
        for (std::size_t i = 0; i < lr.folds.size(); ++i)
        {
            if (lr.foldIsMaximum[i] && FF2.is_null()) FF2 = number(lr.folds[i].lambda);
            else if (!lr.foldIsMaximum[i] && !FF2.is_null() && FF1.is_null()) FF1 = number(lr.folds[i].lambda);
            list.push_back({{"load", number(lr.folds[i].lambda)}, {"q", stateJson(k, lr.folds[i].q)},
                            {"loadMaximum", lr.foldIsMaximum[i] != 0}});
        }
        return Json{{"method", method}, {"F1", FF1}, {"F2", FF2}, {"folds", list},
                    {"maxLoadTraced", number(lr.points.empty() ? 0.0 : lr.points.back().lambda)},
                    {"stopReason", lr.stopReason}};
    };
    const std::string note =
        "the energy is not quadratic in all coordinates but one (an imperfect clamp or a richer ansatz), so "
        "the univariate elimination does not apply: the path of the unloaded state was traced by "
        "continuation; the unloaded states were found by " + unloaded.method + "; equilibria off the "
        "traced path at other loads are listed by shellEquilibria -allEquilibria";
    Json t;
    t["description"] = "tip dead load at (Lx, 0), F > 0 opens the shell; loads in N, q in SI units";
    t["F1"] = F1 ? number(F1->load) : Json(nullptr);
    t["F2"] = F2 ? number(F2->load) : Json(nullptr);
    t["unloaded"] = stateJson(k, q0);
    // Exhaustive by the homotopy (N <= 8, every path accounted for), else
    // found from Newton's starts: a lower bound, and "monostable" not claimed.
    t["unloadedStableEquilibria"] = int(allMinima.size());
    t["unloadedStatesMethod"] = unloaded.method
        + (crossings.empty() ? "" : "; and " + std::to_string(crossings.size())
           + " more where the traced tip-load path crosses F = 0 on a stable stretch");
    t["monostableUnloaded"] = allMinima.size() > 1 ? Json(false)
                            : unloaded.exhaustive ? Json(true) : Json(nullptr);
    {
        Json all = Json::array();
        for (const Eigen::VectorXd& q : allMinima) all.push_back(stateJson(k, q));
        t["unloadedStableStatesFound"] = all;
    }
    {
        Json l = Json::array();
        for (int b : landing)
        {
            const Stretch& st = stretches[std::size_t(b)];
            l.push_back({{"branch", b}, {"loadRange", Json::array({number(st.lo), number(st.hi)})}});
        }
        t["landingBranchesAtF2"] = l;
        t["snapBackBeyondTrace"] = f1BeyondTrace;
    }
    t["shallowDeadLoad"] = Json{{"method", "pseudo-arclength continuation from the unloaded state, folds by Newton "
                                           "on the extended system"},
                                {"F1", t["F1"]}, {"F2", t["F2"]},
                                {"snapBackFold", fold(F1)}, {"snapThroughFold", fold(F2)},
                                {"note", note}};
    t["largeRotationDeadLoad"] = folds(r.largeRotation,
        "force fixed along -z at S(Lx, 0) of the large-rotation surface, pseudo-arclength continuation");
    t["largeRotationFollowerLoad"] = folds(r.largeRotationFollower,
        "force along -n(Lx, 0), turning with the tip of the large-rotation surface (non-conservative; "
        "folds exact, stability from the symmetric part only)");
    t["model"] = Json{{"airyOrder", model.airyOrder()}, {"coordinates", k.size()}};
    t["timing_s"] = Json{{"total", number(seconds)}};
    sh::json::writeFile(outDir/"thresholds.json", t);

    std::ostringstream os;
    os << allMinima.size() << " stable unloaded state(s) found (" << unloaded.method << ")"
       << (crossings.empty() ? "" : ", " + std::to_string(crossings.size()) + " more on the traced path at F = 0")
       << (unloaded.exhaustive && allMinima.size() == 1 ? ": monostable" : "") << "; traced from q = (";
    for (int j = 0; j < k.size(); ++j) os << (j ? ", " : "") << k.term(j).name << " " << q0[j];
    os << ")\nShallow tip dead load (continuation, " << shallow.points.size() << " points):\n"
       << "  F2 (snap-through, curled branch ends) = " << (F2 ? std::to_string(F2->load) + " N" : "none") << '\n'
       << "  F1 (snap-back, opened branch ends)    = " << (F1 ? std::to_string(F1->load) + " N" : "none")
       << (f1BeyondTrace ? " (the branch landed on at F2 survives to the end of the trace)" : "")
       << (landing.size() > 1 ? " (several stable branches at F2: the most persistent)" : "") << '\n'
       << "Large-rotation tip dead load: " << r.largeRotation.folds.size() << " fold(s)";
    for (const auto& f : r.largeRotation.folds) os << ' ' << f.lambda << " N";
    os << "\nLarge-rotation tip follower load (along -n): " << r.largeRotationFollower.folds.size() << " fold(s)";
    for (const auto& f : r.largeRotationFollower.folds) os << ' ' << f.lambda << " N";
    os << "\n  (" << seconds << " s)\n";
    Info<< nl << os.str().c_str() << endl;
}

// The univariate elimination is exhaustive in exact arithmetic only: an
// ill-conditioned elimination polynomial (a very wide planform was seen to
// lose two of three roots) would silently drop equilibria. So its count is
// checked against the homotopy's (an independent, complete method; 3^N paths,
// a few ms for the paper's ansatz) unloaded and half way between F1 and F2;
// a difference is a FatalError naming both counts (the files stay written).
void crossCheckElimination(const sh::ShellEnergyModel& model, const sh::EquilibriumStudyResult& r)
{
    if (model.size() > sh::homotopyMaxCoordinates) return;
    std::vector<double> loads{0.0};
    if (r.shallow.snapThrough && r.shallow.snapBack)
    {
        loads.push_back(0.5*(r.shallow.snapThrough->load + r.shallow.snapBack->load));
    }
    const sh::EquilibriumFinder finder(model);
    const Eigen::VectorXd direction = sh::shallowTipLoadDirection(model);
    for (const double F : loads)
    {
        const std::size_t exact = finder.solve(F*direction).equilibria.size();
        const sh::AllEquilibria all = sh::findAllEquilibria(model, F*direction);
        if (!all.complete()) continue;  // nothing to compare with
        if (all.equilibria.size() != exact)
        {
            FatalErrorInFunction
                << "At a tip load of " << F << " N the univariate elimination found " << label(exact)
                << " equilibria and the homotopy " << label(all.equilibria.size()) << " ("
                << all.homotopy.summary().c_str() << "): the elimination polynomial is too"
                << " ill-conditioned for this shell; use -allEquilibria for its equilibria"
                << " (the files written so far are not complete)" << exit(FatalError);
        }
    }
    Info<< "Cross-check: the elimination's equilibrium counts equal the homotopy's at "
        << loads.size() << " load(s)" << endl;
}

} // End anonymous namespace

// The plot of the outputs in outDir (scripts/plotBranches.py). Debian's
// python3 carries the matplotlib that Allwmake installs (a python3 earlier on
// PATH may not); SNAPFOAM_PYTHON overrides.
static std::string plotCommand(const fileName& outDir)
{
    const char* python = std::getenv("SNAPFOAM_PYTHON");
    return std::string("\"") + (python ? python : "/usr/bin/python3") + "\" \""
         + SNAPFOAM_SCRIPTS_DIR + "/plotBranches.py\" \"" + std::string(outDir) + "\"";
}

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
    argList::addOption("allEquilibria", "(F1 F2 ...)",
        "every equilibrium at these tip loads (N) by homotopy, any kinematics (allEquilibria.json)");
    argList::addBoolOption("unloadedStates",
        "only the stable unloaded states (unloadedStates.json): every one by the homotopy for up to 8"
        " coordinates, else those Newton's starts reach (a lower bound, said so)");

    #include "setRootCase.H"
    #include "createTime.H"

    // One study per run: a second study's option, or an option of the dead-load
    // study without -loadDirection, would otherwise be ignored without a word
    {
        wordList studies;
        for (const word study : {"loadDirection", "unloadedStates", "allEquilibria"})
        {
            if (args.found(study)) studies.append("-" + study);
        }
        if (studies.size() > 1)
        {
            FatalErrorInFunction << "Options " << studies << " ask for different studies: give one"
                << exit(FatalError);
        }
        for (const word option : {"lambdaMin", "lambdaMax", "nLoads", "lambda"})
        {
            if (args.found(option) && !args.found("loadDirection"))
            {
                FatalErrorInFunction << "Option -" << option << " belongs to the dead-load study:"
                    << " give -loadDirection too, or leave -" << option << " out" << exit(FatalError);
            }
        }
    }

    const IOdictionary properties =
        shellCoupling::readConstantDictionary(runTime, "shellProperties");
    const shellCoupling::shellModelInputs inputs =
        shellCoupling::readShellModel(properties);

    // A load beyond this is no load of a shell (the energy overflows long
    // before: 1e300 ended in floating point exceptions); the same bound as
    // the equilibria dictionary's tip loads below
    const scalar maxLoad = 1e9;
    const fileName outDir = runTime.path()/"postProcessing"/"shellEquilibria";
    if (args.found("loadDirection"))
    {
        const scalarList c(shellCoupling::readOptionList(args, "loadDirection", maxLoad, 1000));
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
        if (args.found("lambdaMin")) frozen.lambdaMin = shellCoupling::readOptionScalar(args, "lambdaMin", maxLoad);
        frozen.lambdaMax = shellCoupling::readOptionScalar(args, "lambdaMax", maxLoad);
        // the equilibria dictionary's cap on sweep points (1e9 points did not end)
        frozen.loadCount = args.found("nLoads") ? int(shellCoupling::readOptionLabel(args, "nLoads", 3, 1000000)) : 401;
        if (args.found("lambda")) frozen.lambda = shellCoupling::readOptionScalar(args, "lambda", maxLoad);
        Eigen::VectorXd direction(c.size());
        forAll(c, j) { direction[j] = c[j]; }
        // the load lambda c itself, bounded like every other load of the shell
        const scalar largest = max(max(mag(frozen.lambdaMin), mag(frozen.lambdaMax)),
                                   frozen.lambda ? mag(*frozen.lambda) : 0)*direction.cwiseAbs().maxCoeff();
        if (!(largest <= maxLoad))
        {
            FatalErrorInFunction << "-loadDirection times -lambdaMin/-lambdaMax/-lambda reaches a load of "
                << largest << ", above " << maxLoad << " (no load of this shell)" << exit(FatalError);
        }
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

    if (args.found("unloadedStates"))
    {
        try
        {
            const sh::ShellEnergyModel model(inputs.parameters, inputs.kinematics, inputs.airyOrder);
            const sh::UnloadedStates unloaded = sh::findStableUnloadedStates(model);
            using sh::json::Json;
            Json t;
            t["description"] = "stable equilibria of the unloaded shell; q in SI units";
            t["exhaustive"] = unloaded.exhaustive;
            t["method"] = unloaded.method;
            Json all = Json::array();
            for (const Eigen::VectorXd& q : unloaded.states) all.push_back(stateJson(inputs.kinematics, q));
            t["states"] = all;
            mkDir(outDir);
            sh::json::writeFile(outDir/"unloadedStates.json", t);
            Info<< unloaded.states.size() << " stable unloaded state(s), "
                << (unloaded.exhaustive ? "every one" : "not an exhaustive search") << " ("
                << unloaded.method.c_str() << ")" << nl
                << "Wrote " << outDir/"unloadedStates.json" << nl << "End" << endl;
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

    if (args.found("allEquilibria"))
    {
        // a few loads per run: each is a homotopy of its own (2000 did not end in minutes)
        const scalarList loads(shellCoupling::readOptionList(args, "allEquilibria", maxLoad, 200));
        if (loads.empty())
        {
            FatalErrorInFunction << "-allEquilibria needs at least one load" << exit(FatalError);
        }
        try
        {
            const sh::ShellEnergyModel model(inputs.parameters, inputs.kinematics, inputs.airyOrder);
            const std::vector<sh::LoadedEquilibria> result =
                sh::allEquilibriaUnderTipLoads(model, std::vector<double>(loads.begin(), loads.end()));
            mkDir(outDir);
            sh::writeAllEquilibriaJson(outDir/"allEquilibria.json", model, result);
            Info<< sh::summariseAllEquilibria(model, result).c_str()
                << "Wrote " << outDir/"allEquilibria.json" << nl;
            for (const sh::LoadedEquilibria& l : result)
            {
                if (!l.result.complete())
                {
                    FatalErrorInFunction
                        << "The homotopy at F = " << l.load << " N did not account for every path ("
                        << l.result.homotopy.summary().c_str() << "): the list is not every equilibrium"
                        << " (allEquilibria.json has what was found)" << exit(FatalError);
                }
            }
            Info<< "End" << endl;
        }
        catch (const sh::InputError& e)
        {
            FatalErrorInFunction << "Invalid input: " << e.what() << exit(FatalError);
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

        if (!exhaustiveApplies(model))
        {
            Info<< "The energy is not quadratic in all coordinates but one (an"
                << " imperfect clamp or a richer ansatz): tracing the load path by"
                << " continuation" << endl;
            continuationStudy(model, options, outDir);
            if (!args.found("noPlot"))
            {
                const std::string command = plotCommand(outDir);
                if (std::system(command.c_str()) != 0)
                {
                    WarningInFunction << "The plot script failed: " << command.c_str() << endl;
                }
            }
            Info<< "Wrote " << outDir/"branches.csv" << ", thresholds.json, "
                << "largeRotationBranch.csv, largeRotationFollowerBranch.csv" << nl << "End" << endl;
            return 0;
        }
        const sh::EquilibriumStudyResult result = sh::runEquilibriumStudy(model, options);
        sh::writeBranchesCsv(outDir/"branches.csv", model, result);
        sh::writeContinuationCsv(outDir/"largeRotationBranch.csv", model, result.largeRotation);
        sh::writeContinuationCsv(outDir/"largeRotationFollowerBranch.csv", model, result.largeRotationFollower);
        sh::writeThresholdsJson(outDir/"thresholds.json", model, result);
        crossCheckElimination(model, result);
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
        const std::string command = plotCommand(outDir);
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
