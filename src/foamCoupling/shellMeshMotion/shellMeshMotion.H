/*---------------------------------------------------------------------------*\
  snapfoam: reduced shell model of a pre-stressed aileron coupled to OpenFOAM
-------------------------------------------------------------------------------
License
    This file is part of snapfoam, GPL-3.0-or-later (see the repository).

Class
    Foam::shellCoupling::shellMeshMotion

Description
    Moves the sheet of a baffle, and the mesh around it, with the reduced
    shell: every point of the sheet's patches is mapped once to its material
    point (X, Y) on the surface S(.; qReference) the mesh was made for
    (snapfoam::shell::SurfaceProjector), and for a state q it is displaced
    by S(X, Y; q) - S(X, Y; qReference). A point that lies a little off the
    surface (snappyHexMesh snaps to a triangulation; baffle edges reach a
    fraction of a cell beyond the rim) keeps its offset, carried with its
    material point. The displacement is set on the pointDisplacement field
    of the mesh's motion solver (constant/dynamicMeshDict: a displacement
    motion solver, e.g. displacementLaplacian, relative to the reference
    points points0) and dynamicFvMesh::update() moves the mesh.

    After each motion the mesh is checked, in parallel as well. It is
    accepted when
    - every cell is valid for a finite-volume solve: closed, of positive
      volume, with positive face pyramids and face areas (the checks of
      checkMesh that an inverted or collapsed cell fails), and
    - no face is beyond the limits snappyHexMesh meshed to (meshQuality-
      Controls of system/snappyHexMeshDict, checked by motionSmoother::
      checkMesh as snappyHexMesh checks them: non-orthogonality, skewness,
      concavity, pyramid volumes, twist, determinant, face weight, volume
      ratio) unless it was beyond them in the reference mesh. The one
      control left out is the face-decomposition tet quality: it guards
      tet-based algorithms (particle tracking, cell-point interpolation),
      not the finite-volume solve, checkMesh does not check it without
      -allGeometry, and it was the reason for 18 of the 21 rejected motions
      of the default aileron loop (shellMeshMotion.C, motionQuality).
    A fresh snappyHexMesh mesh meets those limits (its reference then has
    no such face); a reference that is a moved mesh accepted by this rule
    has only the faces its fresh mesh had: the moved mesh is never worse
    than snappyHexMesh's own by the case's own criterion. (Until this rule
    a motion was accepted on non-orthogonality alone, and in the
    benchmarked aileron loop 32 of 69 accepted motions failed checkMesh on
    one face's skewness of 4.06: faces that motions had pushed beyond the
    limits, carried from velocity to velocity on the reused meshes.) The
    verdict of all of checkMesh's checks (polyMesh::checkMesh) is reported
    with every motion; with the skewness limits at most checkMesh's 4 the
    rule implies it.
    A rejected motion is undone exactly (points and motion fields as they
    were before it) and reported, so that the caller can remesh.

Usage
    \verbatim
    shellMeshMotion motion(mesh, patchIDs, surface, qReference, quality);
    const shellMeshMotion::report r = motion.moveTo(q);
    if (!r.ok) { ... the mesh is as before the call: remesh at q ... }
    \endverbatim

SourceFiles
    shellMeshMotion.C

\*---------------------------------------------------------------------------*/

#ifndef snapfoam_shellCoupling_shellMeshMotion_H
#define snapfoam_shellCoupling_shellMeshMotion_H

#include "dynamicFvMesh.H"
#include "dictionary.H"
#include "labelList.H"
#include "scalarList.H"

#include "surface/ShellSurface.hpp"

#include <Eigen/Core>
#include <vector>

namespace Foam
{
namespace shellCoupling
{

class shellMeshMotion
{
public:

    //- What one motion did
    struct report
    {
        bool ok = true;            //!< valid, and no face newly beyond the quality limits
        bool valid = true;         //!< closed cells, positive volumes, pyramids, areas
        bool meshOk = true;        //!< polyMesh::checkMesh (the checkMesh utility's verdict)
        label wrongFaces = 0;      //!< faces beyond the quality limits (global)
        label newWrongFaces = 0;   //!< of them, faces within them in the reference mesh
        scalar maxNonOrtho = 0;    //!< degrees
        scalar maxDisplacement = 0;//!< of the sheet's points from the reference (m)
        scalar maxStep = 0;        //!< of the sheet's points in this motion (m)
        scalar maxMeshDisplacement = 0; //!< of all other points from the reference (m)
        scalar seconds = 0;        //!< motion solve plus check
        bool restoredOk = true;    //!< rejected: the mesh as it was passes again
    };

private:

    dynamicFvMesh& mesh_;
    labelList patchIDs_;
    const ::snapfoam::shell::ShellSurface& surface_;
    Eigen::VectorXd qReference_;
    dictionary quality_;

    //- Sheet points (mesh point labels, unique over the patches)
    labelList sheetPoints_;
    //- Whether each mesh point is one of them
    boolList onSheet_;
    //- Their material points and reference positions S(X, Y; qReference)
    std::vector<Eigen::Vector2d> material_;
    std::vector<Eigen::Vector3d> referenceSurface_;
    //- The last displacement set (for the step size)
    vectorField lastDisplacement_;

    //- Largest distance of a sheet point from the reference surface (m)
    scalar maxMappingDistance_;

    //- Faces of the reference mesh beyond the quality limits
    labelHashSet referenceWrongFaces_;
    label referenceWrongFacesTotal_;

public:

    //- Map the sheet points of the patches at qReference. FatalError for
    //- patches without points or a mesh without a displacement motion
    //- solver (pointDisplacement).
    shellMeshMotion
    (
        dynamicFvMesh& mesh,
        const labelList& patchIDs,
        const ::snapfoam::shell::ShellSurface& surface,
        const Eigen::VectorXd& qReference,
        const dictionary& meshQuality
    );

    //- Move the sheet to state q and the mesh with it; check the mesh;
    //- a rejected motion is undone
    report moveTo(const Eigen::VectorXd& q);

    //- Check the current mesh against the quality limits
    report check() const;

    //- Largest distance of a sheet point from the reference surface (m)
    scalar maxMappingDistance() const
    {
        return maxMappingDistance_;
    }

    //- Sheet points, over all processors
    label sheetPoints() const;

    //- Faces of the reference mesh beyond the quality limits (global)
    label referenceWrongFaces() const
    {
        return referenceWrongFacesTotal_;
    }
};

} // End namespace shellCoupling
} // End namespace Foam

#endif
