/*---------------------------------------------------------------------------*\
  snapfoam: reduced shell model of a pre-stressed aileron coupled to OpenFOAM
-------------------------------------------------------------------------------
License
    This file is part of snapfoam, GPL-3.0-or-later (see the repository).

    SPDX-License-Identifier: GPL-3.0-or-later
\*---------------------------------------------------------------------------*/

#include "shellForces.H"

#include "addToRunTimeSelectionTable.H"
#include "dictionaryReading.H"
#include "shellModelDictionary.H"
#include "volFields.H"
#include "solutionControl.H"
#include "IFstream.H"
#include "OSspecific.H"
#include "Pstream.H"
#include "ListListOps.H"

#include "core/Error.hpp"
#include "model/ShellEnergyModel.hpp"
#include "surface/GeneralisedForces.hpp"
#include "surface/ShellSurface.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

namespace sh = ::snapfoam::shell;

// * * * * * * * * * * * * * * Static Data Members * * * * * * * * * * * * * //

namespace Foam
{
namespace functionObjects
{
    defineTypeNameAndDebug(shellForces, 0);
    addToRunTimeSelectionTable(functionObject, shellForces, dictionary);
}
}


// * * * * * * * * * * * * * * * Local Functions * * * * * * * * * * * * * * //

namespace
{

double seconds
(
    std::chrono::steady_clock::time_point a,
    std::chrono::steady_clock::time_point b
)
{
    return std::chrono::duration<double>(b - a).count();
}


// A dictionary from a file, relative paths against the (undecomposed) case
Foam::dictionary readDictionaryFile
(
    const Foam::dictionary& fromDict,
    const Foam::word& key,
    const Foam::fileName& file,
    const Foam::fileName& casePath
)
{
    const Foam::fileName path = file.isAbsolute() ? file : casePath/file;
    Foam::IFstream is(path);
    if (!is.good())
    {
        FatalIOErrorInFunction(fromDict)
            << "Cannot read " << path << " (entry '" << key << "' in "
            << fromDict.name() << ")" << Foam::nl
            << Foam::exit(Foam::FatalIOError);
    }
    Foam::dictionary dict(is);
    dict.name() = path;
    return dict;
}


// A number for result.json: null when not finite (JSON has no NaN or inf)
nlohmann::ordered_json jsonNumber(double v)
{
    if (!std::isfinite(v))
    {
        return nullptr;
    }
    return v;
}


// A non-negative diagnostic (-1: not available) as a number or null
nlohmann::ordered_json jsonOptional(double v)
{
    return v < 0 ? nlohmann::ordered_json(nullptr) : jsonNumber(v);
}


nlohmann::ordered_json jsonVector(const Foam::vector& v)
{
    return {jsonNumber(v.x()), jsonNumber(v.y()), jsonNumber(v.z())};
}


// A list on one line, "(a b c)": OpenFOAM writes a list of more than 10
// numbers over several lines, which would leave the header's comment
// (36 coordinates: numbers read as data lines)
Foam::string oneLine(const Foam::scalarList& values, const int precision)
{
    std::ostringstream os;
    os.precision(precision);
    os << '(';
    forAll(values, j)
    {
        os << (j ? " " : "") << values[j];
    }
    os << ')';
    return os.str();
}


// num/den, 0 for 0/0, NaN (null in JSON) for x/0
double ratio(double num, double den)
{
    if (den > 0)
    {
        return num/den;
    }
    return num == 0 ? 0.0 : std::numeric_limits<double>::quiet_NaN();
}

} // End anonymous namespace


// * * * * * * * * * * * * * Private Member Functions  * * * * * * * * * * * //

void Foam::functionObjects::shellForces::readShell(const dictionary& dict)
{
    const fileName casePath = time_.globalPath();

    const dictionary propsDict
    (
        readDictionaryFile
        (
            dict, "shellProperties", shellPropertiesFile_, casePath
        )
    );
    const shellCoupling::shellModelInputs in =
        shellCoupling::readShellModel(propsDict);
    // The one source of the surface model and mirrorY (as shellSurface)
    const shellCoupling::shellSurfaceSettings surf =
        shellCoupling::readSurfaceSettings(propsDict, in.parameters.planform);
    surfaceModelName_ = surf.modelName;
    mirrorY_ = surf.mirrorY;

    const dictionary stateDict
    (
        readDictionaryFile(dict, "stateFile", stateFile_, casePath)
    );
    q_ = shellCoupling::readState
    (
        stateDict, stateEntry_, label(in.kinematics.size())
    );
    shellCoupling::requireSymmetricForMirror
    (
        in.kinematics, in.parameters.planform, q_, mirrorY_,
        std::string(stateDict.name())
    );

    const label n = in.kinematics.size();
    coordinateNames_.setSize(n);
    oddInY_.setSize(n);
    for (label j = 0; j < n; ++j)
    {
        const sh::PolynomialTerm& t = in.kinematics.term(int(j));
        coordinateNames_[j] = word(t.name);
        oddInY_[j] = t.oddInY();
    }

    const sh::SurfaceModel model = surf.model;

    Eigen::VectorXd q(n);
    for (label j = 0; j < n; ++j)
    {
        q[j] = q_[j];
    }

    try
    {
        surface_.reset
        (
            new sh::ShellSurface(in.kinematics, in.parameters.planform, model)
        );
        const sh::SurfaceState state = surface_->state(q);

        sh::ForceMappingOptions mapping;
        mapping.distanceTolerance = distanceTolerance_;
        mapping.planformTolerance = planformTolerance_;
        mapping.validate();

        // Only the master maps faces
        if (Pstream::master())
        {
            const auto t0 = std::chrono::steady_clock::now();
            projector_.reset(new sh::SurfaceProjector(state));
            projectorSeconds_ =
                seconds(t0, std::chrono::steady_clock::now());
        }
    }
    catch (const sh::InputError& e)
    {
        FatalIOErrorInFunction(stateDict)
            << "Invalid shell state in " << stateDict.name() << ": "
            << e.what() << nl << exit(FatalIOError);
    }

    // The convergence test (master only): ForceSettling with the scale of
    // the coupled solver (apps/shellSimpleFoam: the energy model's
    // coordinateScale(), the same vector). Building the model costs
    // 0.002 s at 3 coordinates, 0.4 s at 36 (measured, once per run)
    if (Pstream::master())
    {
        try
        {
            const auto t0 = std::chrono::steady_clock::now();
            const Eigen::VectorXd scale =
                sh::ShellEnergyModel
                (
                    in.parameters, in.kinematics, in.airyOrder
                ).coordinateScale();
            scaleSeconds_ = seconds(t0, std::chrono::steady_clock::now());
            coordinateScale_.setSize(n);
            for (label j = 0; j < n; ++j)
            {
                coordinateScale_[j] = scale[j];
            }
            settling_.reset
            (
                new sh::ForceSettling(scale, int(window_), tolerance_)
            );
        }
        catch (const sh::InputError& e)
        {
            FatalIOErrorInFunction(propsDict)
                << "shellForces " << name() << ": the convergence test"
                << " (coordinate scale of the shell model in "
                << propsDict.name() << "): " << e.what() << nl
                << exit(FatalIOError);
        }
    }
}


Foam::functionObjects::shellForces::evaluation
Foam::functionObjects::shellForces::evaluate()
{
    const volScalarField& p = lookupObject<volScalarField>(pName_);

    // Kinematic pressure times rhoInf; a pressure in Pa as it is
    const scalar factor = (p.dimensions() == dimPressure) ? 1.0 : rhoInf_;

    label nLocal = 0;
    for (const label patchi : patchIDs_)
    {
        nLocal += mesh_.boundary()[patchi].size();
    }
    pointField centres(nLocal);
    vectorField areas(nLocal);
    scalarField pressures(nLocal);
    label i = 0;
    for (const label patchi : patchIDs_)
    {
        const fvPatch& pp = mesh_.boundary()[patchi];
        const vectorField& Cf = pp.Cf();
        const vectorField& Sf = pp.Sf();
        const scalarField& pf = p.boundaryField()[patchi];
        forAll(pf, facei)
        {
            centres[i] = Cf[facei];
            areas[i] = Sf[facei];
            pressures[i] = factor*pf[facei];
            ++i;
        }
    }

    // Gather to the master, in processor order
    List<pointField> allCentres(Pstream::nProcs());
    List<vectorField> allAreas(Pstream::nProcs());
    List<scalarField> allPressures(Pstream::nProcs());
    allCentres[Pstream::myProcNo()] = centres;
    allAreas[Pstream::myProcNo()] = areas;
    allPressures[Pstream::myProcNo()] = pressures;
    Pstream::gatherList(allCentres);
    Pstream::gatherList(allAreas);
    Pstream::gatherList(allPressures);

    evaluation e;
    e.iteration = time_.timeIndex();
    e.residualP = initialResidual(pName_);
    e.residualU = initialResidual(UName_);

    if (Pstream::master())
    {
        const auto t0 = std::chrono::steady_clock::now();

        // Faces in gathered order: processor by processor, patch by patch
        std::vector<sh::FaceLoad> faces;
        {
            std::size_t n = 0;
            for (const pointField& C : allCentres)
            {
                n += C.size();
            }
            faces.reserve(n);
        }
        forAll(allCentres, proci)
        {
            const pointField& C = allCentres[proci];
            const vectorField& S = allAreas[proci];
            const scalarField& P = allPressures[proci];
            forAll(C, facei)
            {
                sh::FaceLoad f;
                f.centre = Eigen::Vector3d(C[facei].x(), C[facei].y(), C[facei].z());
                f.areaVector = Eigen::Vector3d(S[facei].x(), S[facei].y(), S[facei].z());
                f.pressure = P[facei];
                faces.push_back(f);
            }
        }

        const bool remap =
            cachedFaces_ != label(faces.size())
         || shellMoved_
         || (mesh_.changing() && !coupled_);
        const bool check = !remap && !cacheChecked_;

        sh::GeneralisedForceResult r;
        try
        {
            if (remap || check)
            {
                // The shell library's accumulator: maps every face
                sh::ForceMappingOptions mapping;
                mapping.distanceTolerance = distanceTolerance_;
                mapping.planformTolerance = planformTolerance_;
                sh::GeneralisedForceAccumulator acc(*projector_, mapping);
                acc.add(faces);
                r = acc.result();
            }
            if (remap)
            {
                // The mesh is static in a steady solve: keep dS/dq of
                // every face for the following iterations
                const sh::SurfaceState& state = projector_->state();
                virtualDisplacements_.resize(3*faces.size(), q_.size());
                unmappedFaces_.assign(faces.size(), false);
                label far = 0, outside = 0;
                for (std::size_t k = 0; k < faces.size(); ++k)
                {
                    const sh::MaterialProjection mp =
                        projector_->project(faces[k].centre);
                    virtualDisplacements_.middleRows(3*k, 3) =
                        state.virtualDisplacements(mp.x, mp.y);
                    // The accumulator's tests
                    // (src/shell/surface/GeneralisedForces.cpp)
                    const bool isFar = mp.distance > distanceTolerance_;
                    const bool isOutside =
                        mp.planformExcess > planformTolerance_;
                    far += isFar;
                    outside += isOutside;
                    unmappedFaces_[k] = isFar || isOutside;
                }
                if
                (
                    far != r.diagnostics.farFromSurface
                 || outside != r.diagnostics.outsidePlanform
                )
                {
                    FatalErrorInFunction
                        << "shellForces " << name() << ": the face cache"
                        << " counts " << far << " far and " << outside
                        << " outside faces, the accumulator "
                        << r.diagnostics.farFromSurface << " and "
                        << r.diagnostics.outsidePlanform << exit(FatalError);
                }
                cachedFaces_ = label(faces.size());
                shellMoved_ = false;
                cachedDiagnostics_ = r.diagnostics;
                ++mappings_;
            }
            else
            {
                sh::GeneralisedForceResult c;
                c.generalised = Eigen::VectorXd::Zero(q_.size());
                for (std::size_t k = 0; k < faces.size(); ++k)
                {
                    const Eigen::Vector3d f =
                        faces[k].pressure*faces[k].areaVector;
                    c.totalForce += f;
                    c.generalised.noalias() +=
                        virtualDisplacements_.middleRows(3*k, 3).transpose()*f;
                }
                c.diagnostics = cachedDiagnostics_;
                if (check)
                {
                    // Once: the cached sum against the full mapping
                    cacheChecked_ = true;
                    const scalar scale =
                        std::max(r.generalised.norm(), VSMALL);
                    cacheDeviation_ =
                        (c.generalised - r.generalised).norm()/scale;
                    Info<< type() << ' ' << name()
                        << ": cached face mapping vs full mapping, relative"
                        << " difference of F " << cacheDeviation_ << endl;
                }
                r = c;
            }
        }
        catch (const sh::InputError& err)
        {
            FatalErrorInFunction
                << "shellForces " << name() << " at iteration "
                << e.iteration << ": " << err.what() << nl
                << "    patches " << patchNames_ << exit(FatalError);
        }

        const scalar m = mirrorY_ ? 2.0 : 1.0;
        e.force = vector
        (
            m*r.totalForce[0],
            mirrorY_ ? 0.0 : r.totalForce[1],
            m*r.totalForce[2]
        );
        e.generalised.setSize(r.generalised.size());
        forAll(e.generalised, j)
        {
            e.generalised[j] =
                mirrorY_
              ? (oddInY_[j] ? 0.0 : 2.0*r.generalised[j])
              : r.generalised[j];
        }
        e.faces = r.diagnostics.faces;
        e.outsidePlanform = r.diagnostics.outsidePlanform;
        e.farFromSurface = r.diagnostics.farFromSurface;
        e.maxDistance = r.diagnostics.maxDistance;
        e.rmsDistance = r.diagnostics.rmsDistance;

        // The unmapped faces (included in F and the total): their share
        Eigen::Vector3d unmappedForce = Eigen::Vector3d::Zero();
        scalar unmappedAbs = 0, totalAbs = 0;
        for (std::size_t k = 0; k < faces.size(); ++k)
        {
            const Eigen::Vector3d f = faces[k].pressure*faces[k].areaVector;
            const scalar a = f.norm();
            totalAbs += a;
            if (unmappedFaces_[k])
            {
                ++e.unmapped;
                unmappedForce += f;
                unmappedAbs += a;
            }
        }
        e.unmappedForce = vector
        (
            m*unmappedForce[0],
            mirrorY_ ? 0.0 : unmappedForce[1],
            m*unmappedForce[2]
        );
        e.unmappedForceFraction =
            ratio(unmappedForce.norm(), r.totalForce.norm());
        e.unmappedAbsForceFraction = ratio(unmappedAbs, totalAbs);
        if (remap)
        {
            Info<< type() << ' ' << name() << ": mapped " << e.faces
                << " faces: " << e.unmapped << " unmapped ("
                << e.farFromSurface << " farther than " << distanceTolerance_
                << " m, " << e.outsidePlanform << " outside the planform;"
                << " included), carrying " << e.unmappedForceFraction
                << " of the pressure force; max distance " << e.maxDistance
                << " m" << endl;
        }

        const scalar dt = seconds(t0, std::chrono::steady_clock::now());
        mappingSeconds_ += dt;
        if (remap)
        {
            fullMappingSeconds_ = dt;
        }
    }

    return e;
}


Foam::scalar Foam::functionObjects::shellForces::initialResidual
(
    const word& fieldName
) const
{
    const dictionary& perf = mesh_.solverPerformanceDict();
    const entry* ePtr = perf.findEntry(fieldName, keyType::LITERAL);
    if (!ePtr)
    {
        return -1;
    }
    return solutionControl::maxResidual(mesh_, *ePtr).first();
}


void Foam::functionObjects::shellForces::writeFileHeader(Ostream& os) const
{
    writeHeader(os, "shellForces: pressure force on the shell and its generalised forces");
    writeHeaderValue(os, "patches", patchNames_);
    writeHeaderValue(os, "rhoInf", rhoInf_);
    writeHeaderValue(os, "surfaceModel", surfaceModelName_);
    writeHeaderValue(os, "q", oneLine(q_, os.precision()));
    writeHeaderValue
    (
        os,
        "mirrorY",
        string
        (
            mirrorY_
          ? "yes: half shell meshed, values are for the whole shell"
            " (2 x half; side force and F of terms odd in y are 0)"
          : "no"
        )
    );
    writeHeaderValue(os, "distanceTolerance", distanceTolerance_);
    writeHeaderValue(os, "planformTolerance", planformTolerance_);
    writeHeaderValue(os, "maxUnmappedFraction", maxUnmappedFraction_);
    writeHeaderValue
    (
        os,
        "unmapped faces",
        string("far or outside; included in F and the forces")
    );
    writeHeaderValue(os, "window", window_);
    writeHeaderValue(os, "tolerance", tolerance_);
    writeHeaderValue
    (
        os,
        "convergence test",
        string
        (
            "drag (max-min)/|mean| and max_ij |(F_i-F_j) o s|/|mean(F) o s|"
            " over the window, both below tolerance (ForceSettling);"
            " variation = the larger"
        )
    );
    writeHeaderValue
    (
        os, "coordinateScale s", oneLine(coordinateScale_, os.precision())
    );
    writeCommented(os, "Iteration");
    writeTabbed(os, "drag");
    writeTabbed(os, "lift");
    writeTabbed(os, "side");
    for (const word& n : coordinateNames_)
    {
        writeTabbed(os, "F_" + n);
    }
    writeTabbed(os, "faces");
    writeTabbed(os, "outsidePlanform");
    writeTabbed(os, "farFromSurface");
    writeTabbed(os, "maxDistance");
    writeTabbed(os, "unmapped");
    writeTabbed(os, "unmappedForceFraction");
    writeTabbed(os, "variation");
    writeTabbed(os, "converged");
    os << endl;
}


void Foam::functionObjects::shellForces::writeLine(const evaluation& e)
{
    if (!Pstream::master())
    {
        return;
    }
    if (!writeToFile())
    {
        return;
    }
    OFstream& os = file();
    if (!writtenHeader_)
    {
        writeFileHeader(os);
        writtenHeader_ = true;
    }
    os  << e.iteration
        << tab << e.force.x() << tab << e.force.z() << tab << e.force.y();
    for (const scalar F : e.generalised)
    {
        os << tab << F;
    }
    os  << tab << e.faces << tab << e.outsidePlanform
        << tab << e.farFromSurface << tab << e.maxDistance
        << tab << e.unmapped << tab << e.unmappedForceFraction
        << tab << e.variation << tab << (converged_ ? 1 : 0) << endl;
}


void Foam::functionObjects::shellForces::writeResult
(
    const word& why,
    const std::string& error
)
{
    finalWritten_ = true;
    if (!Pstream::master())
    {
        return;
    }
    const evaluation& e = last_;

    using json = nlohmann::ordered_json;
    auto namedValues = [this](const scalarList& values)
    {
        json list = json::array();
        forAll(values, j)
        {
            list.push_back
            (
                {{"name", coordinateNames_[j]}, {"value", jsonNumber(values[j])}}
            );
        }
        return list;
    };

    json r;
    r["functionObject"] = name();
    r["converged"] = converged_;
    r["convergedBy"] = reason_;
    r["writtenAt"] = why;
    if (!error.empty())
    {
        r["error"] = error;
    }
    r["iterations"] = executed_;
    r["lastIteration"] = e.iteration;
    r["time"] = jsonNumber(time_.value());
    r["drag"] = jsonNumber(e.force.x());
    r["lift"] = jsonNumber(e.force.z());
    r["side"] = jsonNumber(e.force.y());
    r["forceUnits"] = "N, whole shell";
    r["generalisedForces"] = namedValues(e.generalised);
    r["q"] = namedValues(q_);
    r["surfaceModel"] = surfaceModelName_;
    r["mirrorY"] = bool(mirrorY_);
    r["surfaceSettingsFrom"] = shellPropertiesFile_ + " surface {}";
    r["mirrorNote"] =
        mirrorY_
      ? "half shell meshed (symmetry plane y = 0): drag, lift and F of terms"
        " even in y are 2 x the half's; side force and F of terms odd in y"
        " are 0"
      : "whole shell meshed";
    r["mapping"] =
    {
        {"faces", e.faces},
        {"outsidePlanform", e.outsidePlanform},
        {"farFromSurface", e.farFromSurface},
        {"unmapped", e.unmapped},
        {"unmappedFraction", jsonNumber(ratio(e.unmapped, e.faces))},
        {"maxUnmappedFraction", jsonNumber(maxUnmappedFraction_)},
        {"unmappedForce", jsonVector(e.unmappedForce)},
        {"unmappedForceFraction", jsonNumber(e.unmappedForceFraction)},
        {"unmappedAbsForceFraction", jsonNumber(e.unmappedAbsForceFraction)},
        {"policy", "include"},
        {"maxDistance", jsonNumber(e.maxDistance)},
        {"rmsDistance", jsonNumber(e.rmsDistance)},
        {"distanceTolerance", jsonNumber(distanceTolerance_)},
        {"planformTolerance", jsonNumber(planformTolerance_)}
    };
    r["window"] = window_;
    r["tolerance"] = jsonNumber(tolerance_);
    r["minIterations"] = minIterations_;
    r["settlingTest"] =
        "drag (max-min)/|mean| and scaled force diameter"
        " max_ij |(F_i-F_j) o s|/|mean(F) o s| over the window, both below"
        " tolerance (snapfoam::shell::ForceSettling, as apps/shellSimpleFoam)";
    r["coordinateScale"] = namedValues(coordinateScale_);
    r["windowVariation"] = jsonOptional(e.variation);
    r["dragVariation"] = jsonOptional(e.dragVariation);
    r["forceVariation"] = jsonOptional(e.forceVariation);
    r["residualFloor"] = jsonNumber(residualFloor_);
    r["initialResiduals"] =
    {
        {"p", jsonOptional(e.residualP)},
        {"U", jsonOptional(e.residualU)}
    };
    r["faceMappings"] = mappings_;
    r["cachedMappingDeviation"] =
        cacheChecked_ ? jsonNumber(cacheDeviation_) : json(nullptr);
    r["timing"] =
    {
        {"projectorSeconds", jsonNumber(projectorSeconds_)},
        {"coordinateScaleSeconds", jsonNumber(scaleSeconds_)},
        {"fullMappingSeconds", jsonNumber(fullMappingSeconds_)},
        {
            "mappingSecondsPerExecute",
            jsonNumber(executed_ ? mappingSeconds_/executed_ : 0.0)
        }
    };
    r["processors"] = Pstream::nProcs();
    if (!couplingRecord_.empty())
    {
        // Invalid JSON from the solver is a programming error: say so
        try
        {
            r["coupling"] = json::parse(couplingRecord_);
        }
        catch (const std::exception& err)
        {
            FatalErrorInFunction
                << "the coupling record is not JSON: " << err.what()
                << exit(FatalError);
        }
    }

    // Invalid UTF-8 (a patch or term name) replaced, never a throw
    const std::string text =
        r.dump(2, ' ', false, json::error_handler_t::replace) + "\n";

    // Atomic: a reader (the loop driver) sees the old file or the new one
    const fileName dir = baseFileDir()/prefix_;
    mkDir(dir);
    const fileName path = dir/"result.json";
    const fileName tmp = dir/"result.json.tmp";
    {
        std::ofstream out(tmp.c_str());
        out << text;
        out.close();
        if (!out)
        {
            FatalErrorInFunction
                << "Cannot write " << tmp << exit(FatalError);
        }
    }
    if (std::rename(tmp.c_str(), path.c_str()) != 0)
    {
        FatalErrorInFunction
            << "Cannot rename " << tmp << " to " << path << exit(FatalError);
    }

    Info<< type() << ' ' << name() << ": "
        << (converged_ ? "converged" : "NOT converged")
        << (reason_.empty() ? std::string() : " (" + reason_ + ")").c_str()
        << " after " << executed_ << " iterations"
        << (mirrorY_ ? " (whole shell from the mirrored half)" : "") << nl
        << "    drag " << e.force.x() << " N, lift " << e.force.z()
        << " N, side " << e.force.y() << " N" << nl
        << "    generalised forces " << coordinateNames_ << ' '
        << e.generalised << nl
        << "    mapping: " << e.faces << " faces, " << e.outsidePlanform
        << " outside the planform, " << e.farFromSurface
        << " farther than " << distanceTolerance_ << " m (max "
        << e.maxDistance << " m); " << e.unmapped << " unmapped ("
        << ratio(e.unmapped, e.faces) << " of the faces, limit "
        << maxUnmappedFraction_ << ", included) carrying "
        << e.unmappedForceFraction << " of the pressure force" << nl
        << "    written " << path << endl;
}


void Foam::functionObjects::shellForces::checkMapping(const evaluation& e)
{
    // The evaluation is the master's; every processor fails together
    bool failed = false;
    string message;
    if (Pstream::master())
    {
        const scalar fraction = ratio(e.unmapped, e.faces);
        failed = !(fraction <= maxUnmappedFraction_);
        if (failed)
        {
            OStringStream os;
            os  << "shellForces " << name() << ": " << e.unmapped << " of "
                << e.faces << " faces of the patches " << patchNames_
                << " (fraction " << fraction << ") do not map onto the shell"
                << " surface: " << e.farFromSurface << " farther than"
                << " distanceTolerance " << distanceTolerance_ << " m (max "
                << e.maxDistance << " m), " << e.outsidePlanform
                << " beyond the planform by more than planformTolerance "
                << planformTolerance_ << " m. They carry "
                << e.unmappedForceFraction << " of the pressure force (sum"
                << " |f|: " << e.unmappedAbsForceFraction << "). More than"
                << " maxUnmappedFraction " << maxUnmappedFraction_
                << " of the faces: the mesh does not match the shell state"
                << " q " << q_ << " of " << stateFile_ << " ("
                << surfaceModelName_ << " surface, mirrorY " << mirrorY_
                << " from " << shellPropertiesFile_ << " surface {})";
            message = os.str();
        }
    }
    Pstream::scatter(failed);
    if (!failed)
    {
        return;
    }
    last_ = e;
    writeResult("mappingFailure", message);
    Pstream::scatter(message);
    FatalErrorInFunction
        << message.c_str() << nl << exit(FatalError);
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::functionObjects::shellForces::shellForces
(
    const word& name,
    const Time& runTime,
    const dictionary& dict
)
:
    fvMeshFunctionObject(name, runTime, dict),
    writeFile(mesh_, name, typeName, dict),
    patchNames_(),
    patchIDs_(),
    pName_("p"),
    UName_("U"),
    rhoName_("rhoInf"),
    rhoInf_(1),
    mirrorY_(false),
    surfaceModelName_("largeRotation"),
    stateFile_("constant/shellState"),
    stateEntry_("q"),
    shellPropertiesFile_("constant/shellProperties"),
    distanceTolerance_(2.5e-3),
    planformTolerance_(1e-4),
    maxUnmappedFraction_(1e-3),
    window_(30),
    tolerance_(2e-3),
    minIterations_(30),
    residualFloor_(0),
    stopOnConvergence_(true),
    writeInterval_(1),
    projectorSeconds_(0),
    surface_(),
    coordinateScale_(),
    scaleSeconds_(0),
    coupled_(false),
    shellMoved_(false),
    couplingRecord_(),
    executed_(0),
    settling_(),
    last_(),
    converged_(false),
    reason_(),
    finalWritten_(false),
    mappingSeconds_(0),
    fullMappingSeconds_(0),
    cachedFaces_(-1),
    mappings_(0),
    cacheChecked_(false),
    cacheDeviation_(0)
{
    read(dict);
}


// * * * * * * * * * * * * * * * * Destructor  * * * * * * * * * * * * * * * //

Foam::functionObjects::shellForces::~shellForces()
{
    // A run ended by another function object's writeAndEnd() calls no end()
    if (executed_ > 0 && !finalWritten_)
    {
        writeResult("destructor");
    }
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

bool Foam::functionObjects::shellForces::read(const dictionary& dict)
{
    if (projector_ || coordinateNames_.size())
    {
        Info<< type() << ' ' << name()
            << ": the dictionary is read once per run; changes ignored"
            << endl;
        return true;
    }

    fvMeshFunctionObject::read(dict);
    writeFile::read(dict);

    using namespace shellCoupling;

    patchNames_ = dict.get<wordRes>("patches");
    patchIDs_ = mesh_.boundaryMesh().patchSet(patchNames_).sortedToc();
    if (patchIDs_.empty())
    {
        FatalIOErrorInFunction(dict)
            << "Entry 'patches' " << patchNames_ << " in " << dict.name()
            << " matches no patch; the patches are "
            << mesh_.boundaryMesh().names() << nl << exit(FatalIOError);
    }

    pName_ = dict.found("p") ? readWord(dict, "p") : word("p");
    UName_ = dict.found("U") ? readWord(dict, "U") : word("U");
    // The fields exist when the function objects start (after the solver's
    // createFields); a misspelt U would otherwise silently disable the
    // residual test
    if (!foundObject<volScalarField>(pName_))
    {
        FatalIOErrorInFunction(dict)
            << "Entry 'p' in " << dict.name() << ": no pressure field '"
            << pName_ << "'; the volScalarFields are "
            << mesh_.sortedNames<volScalarField>() << nl << exit(FatalIOError);
    }
    if (!foundObject<volVectorField>(UName_))
    {
        FatalIOErrorInFunction(dict)
            << "Entry 'U' in " << dict.name() << ": no velocity field '"
            << UName_ << "'; the volVectorFields are "
            << mesh_.sortedNames<volVectorField>() << nl << exit(FatalIOError);
    }
    rhoName_ = dict.found("rho") ? readWord(dict, "rho") : word("rhoInf");
    if (rhoName_ != "rhoInf")
    {
        FatalIOErrorInFunction(dict)
            << "Entry 'rho' in " << dict.name() << ": '" << rhoName_
            << "' is not supported, only rhoInf (incompressible: kinematic"
            << " p times rhoInf; a p field in Pa is used as it is)" << nl
            << exit(FatalIOError);
    }
    rhoInf_ = readPositiveScalar(dict, "rhoInf");

    // One source of the surface settings: constant/shellProperties
    rejectMovedEntry
    (
        dict, "surfaceModel",
        "the shellProperties file's surface { model ...; }"
    );
    rejectMovedEntry
    (
        dict, "mirrorY",
        "the shellProperties file's surface { mirrorY ...; }"
    );

    stateFile_ = dict.lookupOrDefault<fileName>("stateFile", "constant/shellState");
    stateFile_.expand();
    stateEntry_ =
        dict.found("stateEntry") ? readWord(dict, "stateEntry") : word("q");
    shellPropertiesFile_ =
        dict.lookupOrDefault<fileName>("shellProperties", "constant/shellProperties");
    shellPropertiesFile_.expand();

    distanceTolerance_ = readPositiveScalar(dict, "distanceTolerance");
    if (dict.found("planformTolerance"))
    {
        planformTolerance_ = readPositiveScalar(dict, "planformTolerance");
    }
    if (dict.found("maxUnmappedFraction"))
    {
        maxUnmappedFraction_ = readFiniteScalar(dict, "maxUnmappedFraction");
        if (maxUnmappedFraction_ < 0 || maxUnmappedFraction_ > 1)
        {
            FatalIOErrorInFunction(dict)
                << "Entry 'maxUnmappedFraction' in " << dict.name() << ": "
                << maxUnmappedFraction_ << " is not a fraction in [0, 1]"
                << nl << exit(FatalIOError);
        }
    }

    window_ = readPositiveLabel(dict, "window");
    if (window_ < 2)
    {
        FatalIOErrorInFunction(dict)
            << "Entry 'window' in " << dict.name() << ": " << window_
            << " iterations; at least 2 are needed" << nl
            << exit(FatalIOError);
    }
    tolerance_ = readPositiveScalar(dict, "tolerance");
    minIterations_ =
        dict.found("minIterations")
      ? readNonNegativeLabel(dict, "minIterations")
      : window_;
    residualFloor_ = 0;
    if (dict.found("residualFloor"))
    {
        residualFloor_ = readFiniteScalar(dict, "residualFloor");
        if (residualFloor_ < 0)
        {
            FatalIOErrorInFunction(dict)
                << "Entry 'residualFloor' in " << dict.name() << ": "
                << residualFloor_ << " is negative (0 disables it)" << nl
                << exit(FatalIOError);
        }
    }
    stopOnConvergence_ = readSwitch(dict, "stopOnConvergence");
    writeInterval_ =
        dict.found("writeInterval") ? readPositiveLabel(dict, "writeInterval") : 1;

    readShell(dict);

    Info<< type() << ' ' << name() << ':' << nl
        << "    patches " << patchNames_ << " -> "
        << UIndirectList<word>(mesh_.boundaryMesh().names(), patchIDs_)
        << nl
        << "    shell " << shellPropertiesFile_ << ", state " << stateFile_
        << " q " << coordinateNames_ << ' ' << q_ << ", " << surfaceModelName_
        << nl
        << "    surface model " << surfaceModelName_ << ", mirrorY "
        << mirrorY_
        << (mirrorY_ ? " (values for the whole shell, 2 x the half)" : "")
        << " (" << shellPropertiesFile_ << " surface {})" << nl
        << "    mapping: distanceTolerance " << distanceTolerance_
        << " m, planformTolerance " << planformTolerance_
        << " m, maxUnmappedFraction " << maxUnmappedFraction_
        << " (unmapped faces are included)" << nl
        << "    convergence: window " << window_ << ", tolerance "
        << tolerance_ << ", minIterations " << minIterations_
        << ", residualFloor " << residualFloor_ << ", stopOnConvergence "
        << stopOnConvergence_ << nl
        << "    convergence test (ForceSettling, as shellSimpleFoam): drag"
        << " (max-min)/|mean| and the generalised forces' scaled diameter"
        << " max_ij |(F_i-F_j) o s|/|mean(F) o s| over the window, both"
        << " below the tolerance" << nl;
    if (Pstream::master())
    {
        Info<< "    coordinate scale s "
            << oneLine(coordinateScale_, IOstream::defaultPrecision())
            << " (built in "
            << scaleSeconds_ << " s)" << nl
            << "    surface projector built in " << projectorSeconds_ << " s"
            << nl;
    }
    Info<< endl;

    return true;
}


bool Foam::functionObjects::shellForces::execute()
{
    evaluation e = evaluate();
    ++executed_;
    checkMapping(e);

    bool converged = false;
    word reason;
    if (Pstream::master())
    {
        Eigen::VectorXd F(e.generalised.size());
        forAll(e.generalised, j)
        {
            F[j] = e.generalised[j];
        }
        settling_->add(e.force.x(), F);
        // A zero mean under a moving window (HUGE_VAL) is reported as GREAT
        e.dragVariation = min(settling_->dragVariation(), GREAT);
        e.forceVariation = min(settling_->forceVariation(), GREAT);
        e.variation =
            settling_->full()
          ? max(e.dragVariation, e.forceVariation)
          : scalar(-1);

        if (executed_ >= minIterations_)
        {
            if (settling_->settled())
            {
                converged = true;
                reason = "window";
            }
            else if
            (
                residualFloor_ > 0
             && e.residualP >= 0 && e.residualP < residualFloor_
             && e.residualU >= 0 && e.residualU < residualFloor_
            )
            {
                converged = true;
                reason = "residuals";
            }
        }
    }
    Pstream::scatter(converged);
    Pstream::scatter(reason);
    // The forces on every processor: a coupled solver moves the shell
    // with them everywhere
    Pstream::scatter(e.force);
    Pstream::scatter(e.generalised);
    Pstream::scatter(e.variation);
    Pstream::scatter(e.dragVariation);
    Pstream::scatter(e.forceVariation);

    const bool newlyConverged = converged && !converged_;
    converged_ = converged;
    reason_ = reason;
    last_ = e;

    const bool stopNow = converged && stopOnConvergence_ && !coupled_;
    const bool lastIteration =
        time_.value() >= time_.endTime().value() - 0.5*time_.deltaTValue();
    if
    (
        executed_ % writeInterval_ == 0
     || newlyConverged || stopNow || lastIteration
    )
    {
        writeLine(e);
        Log << type() << ' ' << name() << " iteration " << e.iteration
            << ": drag " << e.force.x() << " lift " << e.force.z()
            << " side " << e.force.y() << " F " << e.generalised
            << " variation " << e.variation << " (drag " << e.dragVariation
            << ", scaled forces " << e.forceVariation << ')' << nl;
    }

    if (newlyConverged)
    {
        Info<< type() << ' ' << name() << ": converged (" << reason
            << ") at iteration " << e.iteration << endl;
    }

    if (stopNow)
    {
        writeResult("converged");
        Info<< type() << ' ' << name()
            << ": stopping the run, writing the final state" << endl;
        const_cast<Time&>(time_).writeAndEnd();
    }

    return true;
}


void Foam::functionObjects::shellForces::setCoupled(const bool coupled)
{
    coupled_ = coupled;
}


void Foam::functionObjects::shellForces::moveShell(const scalarList& q)
{
    if (q.size() != q_.size())
    {
        FatalErrorInFunction
            << "shellForces " << name() << ": moveShell with " << q.size()
            << " coordinates, the kinematics has " << q_.size()
            << exit(FatalError);
    }
    q_ = q;
    if (Pstream::master())
    {
        Eigen::VectorXd qe(q.size());
        forAll(q, j)
        {
            qe[j] = q[j];
        }
        try
        {
            const auto t0 = std::chrono::steady_clock::now();
            projector_.reset(new sh::SurfaceProjector(surface_->state(qe)));
            projectorSeconds_ = seconds(t0, std::chrono::steady_clock::now());
        }
        catch (const sh::InputError& err)
        {
            FatalErrorInFunction
                << "shellForces " << name() << ": moveShell to q " << q
                << ": " << err.what() << exit(FatalError);
        }
    }
    // Every face again at the next execute(); the window restarts
    shellMoved_ = true;
    cacheChecked_ = false;
    if (settling_)
    {
        settling_->restart();
    }
    converged_ = false;
    reason_.clear();
}


void Foam::functionObjects::shellForces::setCouplingRecord
(
    const std::string& json
)
{
    couplingRecord_ = json;
}


void Foam::functionObjects::shellForces::writeFinalResult(const word& why)
{
    writeResult(why);
}


bool Foam::functionObjects::shellForces::write()
{
    return true;
}


bool Foam::functionObjects::shellForces::end()
{
    if (executed_ > 0 && !finalWritten_)
    {
        writeResult("end");

        // The iteration cap: write the last fields too (with writeControl
        // timeStep and writeInterval > endTime v1912 would not), so that a
        // driver can restart or map from them
        if (!time_.writeTime())
        {
            Info<< type() << ' ' << name()
                << ": writing the fields of the last iteration" << endl;
            const_cast<Time&>(time_).writeNow();
        }
    }
    return true;
}


// ************************************************************************* //
