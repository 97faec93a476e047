/*---------------------------------------------------------------------------*\
  snapfoam: reduced shell model of a pre-stressed aileron coupled to OpenFOAM
-------------------------------------------------------------------------------
License
    This file is part of snapfoam, GPL-3.0-or-later (see the repository).
\*---------------------------------------------------------------------------*/

#include "shellMeshMotion.H"

#include "dynamicMotionSolverFvMesh.H"
#include "displacementMotionSolver.H"
#include "fixedValuePointPatchFields.H"
#include "motionSmoother.H"
#include "pointFields.H"
#include "volFields.H"
#include "polyMeshTools.H"
#include "unitConversion.H"

#include "core/Error.hpp"
#include "surface/GeneralisedForces.hpp"

#include <chrono>

namespace sh = ::snapfoam::shell;

namespace
{

double secondsSince(const std::chrono::steady_clock::time_point& t0)
{
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

const Foam::displacementMotionSolver& displacementSolver(const Foam::dynamicFvMesh& mesh)
{
    const auto* moving = dynamic_cast<const Foam::dynamicMotionSolverFvMesh*>(&mesh);
    const auto* solver = moving
        ? dynamic_cast<const Foam::displacementMotionSolver*>(&moving->motion())
        : nullptr;
    if (!solver)
    {
        FatalErrorInFunction
            << "the mesh does not move with a displacement motion solver: "
            << "constant/dynamicMeshDict needs dynamicFvMesh "
            << "dynamicMotionSolverFvMesh and a displacement motionSolver "
            << "(e.g. displacementLaplacian), and 0/pointDisplacement a "
            << "fixedValue condition on the sheet's patches"
            << Foam::exit(Foam::FatalError);
    }
    return *solver;
}


// What OpenFOAM reads without complaint but which would move the mesh wrongly
void checkMotionInputs(const Foam::displacementMotionSolver& solver)
{
    using namespace Foam;

    // A displacement of another dimension is taken as metres all the same
    const pointVectorField& pointDisplacement = solver.pointDisplacement();
    if (pointDisplacement.dimensions() != dimLength)
    {
        FatalErrorInFunction
            << pointDisplacement.objectPath() << ": dimensions "
            << pointDisplacement.dimensions() << " are not those of a length "
            << dimLength << " (the sheet's displacement is set in metres)"
            << exit(FatalError);
    }

    // The inverse*Distance diffusivities take a list of patch names (a word
    // is literal, a quoted string a regular expression, as wordRes) and
    // silently skip the names no patch has: the mesh then stiffens near other
    // patches, or nowhere
    const dictionary& coeffs = solver.coeffDict();
    const entry* diffusivity = coeffs.findEntry("diffusivity", keyType::LITERAL);
    if (!diffusivity || diffusivity->isDict())
    {
        return;   // the motion solver has reported it already
    }
    const wordList patchNames(solver.mesh().boundaryMesh().names());
    const wordList withPatches({"inverseDistance", "inverseFaceDistance", "inversePointDistance"});
    const tokenList& tokens = diffusivity->stream();
    forAll(tokens, i)
    {
        if (!tokens[i].isWord() || !withPatches.found(tokens[i].wordToken()))
        {
            continue;
        }
        label j = i + 1;
        if (j < tokens.size() && tokens[j].isLabel()) ++j;   // N(...)
        if (!(j < tokens.size() && tokens[j].isPunctuation() && tokens[j].pToken() == token::BEGIN_LIST))
        {
            continue;   // the diffusivity's own reader reports it
        }
        for (++j; j < tokens.size() && !(tokens[j].isPunctuation() && tokens[j].pToken() == token::END_LIST); ++j)
        {
            if (!tokens[j].isStringType())
            {
                continue;
            }
            const wordRe name
            (
                tokens[j].stringToken(),
                tokens[j].isWord() ? wordRe::LITERAL : wordRe::REGEX
            );
            bool matched = false;
            for (const word& patch : patchNames)
            {
                matched = matched || name.match(patch);
            }
            if (!matched)
            {
                FatalIOErrorInFunction(coeffs)
                    << "entry 'diffusivity' in dictionary " << coeffs.name() << ": "
                    << tokens[i].wordToken() << " names the patch " << name
                    << ", which the mesh does not have (its patches: "
                    << flatOutput(patchNames) << ")" << nl << exit(FatalIOError);
            }
        }
    }
}

// The limits a moved mesh is held to: the case's meshQualityControls
// without the face-decomposition tet quality. That check guards the tets of
// a face's triangles and the cell centre, which only tet-based algorithms use
// (particle tracking, cell-point interpolation, tet searches); the finite-
// volume solve needs the face pyramids positive (minVol, checked, and part of
// "valid") and checkMesh does not look at tets without -allGeometry. Measured:
// in the default aileron loop (coarse, 0 -> 35 -> 0 m/s) 18 of the 21
// rejected motions had a face with a negative tet (most of them that face
// alone, checkMesh OK), each costing a fresh mesh. -1e30 is snappyHexMesh's
// own "off" for this control.
Foam::dictionary motionQuality(const Foam::dictionary& meshQuality)
{
    Foam::dictionary d(meshQuality);
    d.set("minTetQuality", -1e30);
    return d;
}

} // End anonymous namespace


Foam::shellCoupling::shellMeshMotion::shellMeshMotion
(
    dynamicFvMesh& mesh,
    const labelList& patchIDs,
    const sh::ShellSurface& surface,
    const Eigen::VectorXd& qReference,
    const dictionary& meshQuality
)
:
    mesh_(mesh),
    patchIDs_(patchIDs),
    surface_(surface),
    qReference_(qReference),
    quality_(motionQuality(meshQuality)),
    maxMappingDistance_(0),
    referenceWrongFaces_(),
    referenceWrongFacesTotal_(0)
{
    checkMotionInputs(displacementSolver(mesh_));
    const pointField& points0 = displacementSolver(mesh_).points0();

    // The sheet's points, once each (the two sides of a baffle share them)
    labelHashSet seen;
    DynamicList<label> sheet;
    for (const label patchi : patchIDs_)
    {
        for (const label pointi : mesh_.boundaryMesh()[patchi].meshPoints())
        {
            if (seen.insert(pointi))
            {
                sheet.append(pointi);
            }
        }
    }
    sheetPoints_.transfer(sheet);
    onSheet_.setSize(mesh_.nPoints(), false);
    for (const label pointi : sheetPoints_)
    {
        onSheet_[pointi] = true;
    }
    if (returnReduce(sheetPoints_.size(), sumOp<label>()) == 0)
    {
        FatalErrorInFunction
            << "the sheet's patches have no points" << exit(FatalError);
    }

    try
    {
        // Every processor maps its own points (the projector takes a few ms)
        const sh::SurfaceProjector projector(surface_.state(qReference_));
        material_.resize(sheetPoints_.size());
        referenceSurface_.resize(sheetPoints_.size());
        forAll(sheetPoints_, k)
        {
            const point& p = points0[sheetPoints_[k]];
            const sh::MaterialProjection mp =
                projector.project(Eigen::Vector3d(p.x(), p.y(), p.z()));
            material_[k] = Eigen::Vector2d(mp.x, mp.y);
            referenceSurface_[k] = mp.surfacePoint;
            maxMappingDistance_ = max(maxMappingDistance_, scalar(mp.distance));
        }
    }
    catch (const sh::InputError& e)
    {
        FatalErrorInFunction
            << "mapping the sheet's points at the mesh's shape: " << e.what()
            << exit(FatalError);
    }
    reduce(maxMappingDistance_, maxOp<scalar>());
    lastDisplacement_.setSize(sheetPoints_.size(), Zero);

    // What snappyHexMesh left beyond its own limits (the mesh is the
    // reference one here: nothing has moved it yet)
    motionSmoother::checkMesh(false, mesh_, quality_, referenceWrongFaces_);
    referenceWrongFacesTotal_ =
        returnReduce(referenceWrongFaces_.size(), sumOp<label>());
}


Foam::label Foam::shellCoupling::shellMeshMotion::sheetPoints() const
{
    // Points on processor boundaries are counted on each side
    return returnReduce(sheetPoints_.size(), sumOp<label>());
}


Foam::shellCoupling::shellMeshMotion::report
Foam::shellCoupling::shellMeshMotion::moveTo(const Eigen::VectorXd& q)
{
    const auto t0 = std::chrono::steady_clock::now();
    report r;

    // What a rejected motion goes back to, exactly. (Solving the motion
    // back instead is no good: the Laplacian is discretised on the current,
    // possibly inverted, mesh; measured: 6 cm left over.)
    pointVectorField& pointDisplacement =
        mesh_.lookupObjectRef<pointVectorField>("pointDisplacement");
    volVectorField* cellDisplacement =
        mesh_.getObjectPtr<volVectorField>("cellDisplacement");
    const pointField savedPoints(mesh_.points());
    const pointVectorField savedPointDisplacement("savedPointDisplacement", pointDisplacement);
    autoPtr<volVectorField> savedCellDisplacement;
    if (cellDisplacement)
    {
        savedCellDisplacement.reset
        (
            new volVectorField("savedCellDisplacement", *cellDisplacement)
        );
    }
    const vectorField savedLast(lastDisplacement_);

    // The displacement of every sheet point, by mesh point label
    Map<vector> displacement(2*sheetPoints_.size());
    try
    {
        const sh::SurfaceState state = surface_.state(q);
        forAll(sheetPoints_, k)
        {
            const Eigen::Vector3d d =
                state.position(material_[k].x(), material_[k].y())
              - referenceSurface_[k];
            const vector v(d.x(), d.y(), d.z());
            displacement.insert(sheetPoints_[k], v);
            r.maxDisplacement = max(r.maxDisplacement, mag(v));
            r.maxStep = max(r.maxStep, mag(v - lastDisplacement_[k]));
            lastDisplacement_[k] = v;
        }
    }
    catch (const sh::InputError& e)
    {
        FatalErrorInFunction
            << "the surface of the state to move to: " << e.what()
            << exit(FatalError);
    }
    reduce(r.maxDisplacement, maxOp<scalar>());
    reduce(r.maxStep, maxOp<scalar>());

    for (const label patchi : patchIDs_)
    {
        pointPatchVectorField& field =
            pointDisplacement.boundaryFieldRef()[patchi];
        auto* fixed =
            dynamic_cast<fixedValuePointPatchVectorField*>(&field);
        if (!fixed)
        {
            FatalErrorInFunction
                << "pointDisplacement on the sheet's patch "
                << mesh_.boundaryMesh()[patchi].name() << " is "
                << field.type() << ", not fixedValue" << exit(FatalError);
        }
        const labelList& meshPoints = mesh_.boundaryMesh()[patchi].meshPoints();
        vectorField values(meshPoints.size());
        forAll(meshPoints, i)
        {
            values[i] = displacement[meshPoints[i]];
        }
        *fixed == values;
    }
    // Into the point values themselves: the motion solver's boundary
    // condition on the cells (cellMotion) averages the point values of each
    // face, not the patch field's own copy
    pointDisplacement.correctBoundaryConditions();

    mesh_.update();

    {
        checkMotionInputs(displacementSolver(mesh_));
    const pointField& points0 = displacementSolver(mesh_).points0();
        const pointField& points = mesh_.points();
        forAll(points, pointi)
        {
            if (!onSheet_[pointi])
            {
                r.maxMeshDisplacement =
                    max(r.maxMeshDisplacement, mag(points[pointi] - points0[pointi]));
            }
        }
        reduce(r.maxMeshDisplacement, maxOp<scalar>());
    }

    const report c = check();
    r.ok = c.ok;
    r.valid = c.valid;
    r.meshOk = c.meshOk;
    r.wrongFaces = c.wrongFaces;
    r.newWrongFaces = c.newWrongFaces;
    r.maxNonOrtho = c.maxNonOrtho;
    if (!r.ok)
    {
        mesh_.movePoints(savedPoints);
        pointDisplacement == savedPointDisplacement;
        if (cellDisplacement)
        {
            *cellDisplacement == savedCellDisplacement();
        }
        lastDisplacement_ = savedLast;
        const report back = check();
        r.restoredOk = back.ok;
    }
    r.seconds = secondsSince(t0);
    return r;
}


Foam::shellCoupling::shellMeshMotion::report
Foam::shellCoupling::shellMeshMotion::check() const
{
    report r;
    r.valid =
        !mesh_.checkClosedCells(false)
     && !mesh_.checkFaceAreas(false)
     && !mesh_.checkCellVolumes(false)
     && !mesh_.checkFacePyramids(false);
    reduce(r.valid, andOp<bool>());
    r.meshOk = !mesh_.checkMesh(false);
    reduce(r.meshOk, andOp<bool>());
    if (!r.meshOk)
    {
        // Which of checkMesh's tests fail, for the log
        Info<< "shellMeshMotion: the moved mesh fails checkMesh:" << endl;
        mesh_.checkMesh(true);
    }
    labelHashSet wrongFaces(mesh_.nFaces()/100 + 1);
    motionSmoother::checkMesh(false, mesh_, quality_, wrongFaces);
    label newWrong = 0;
    for (const label facei : wrongFaces)
    {
        newWrong += !referenceWrongFaces_.found(facei);
    }
    r.wrongFaces = returnReduce(wrongFaces.size(), sumOp<label>());
    r.newWrongFaces = returnReduce(newWrong, sumOp<label>());

    // Internal faces (coupled ones are judged on their own processor side
    // only: enough for a limit)
    const scalarField cosine
    (
        polyMeshTools::faceOrthogonality(mesh_, mesh_.faceAreas(), mesh_.cellCentres())
    );
    scalar minCosine = 1;
    for (label facei = 0; facei < mesh_.nInternalFaces(); ++facei)
    {
        minCosine = min(minCosine, cosine[facei]);
    }
    reduce(minCosine, minOp<scalar>());
    r.maxNonOrtho = radToDeg(::acos(min(scalar(1), max(scalar(-1), minCosine))));
    // The rule (shellMeshMotion.H): valid cells, and no face beyond
    // snappyHexMesh's limits that was within them in the reference mesh
    r.ok = r.valid && r.newWrongFaces == 0;
    return r;
}


// ************************************************************************* //
