/*---------------------------------------------------------------------------*\
  snapfoam: reduced shell model of a pre-stressed aileron coupled to OpenFOAM
-------------------------------------------------------------------------------
License
    This file is part of snapfoam, GPL-3.0-or-later (see the repository).

    SPDX-License-Identifier: GPL-3.0-or-later

Namespace
    Foam::shellSurfaceTools

Description
    A helper of the shellSurface utility that the shell library's mesh
    builder (buildShellMesh) does not offer (it has no y-range option):

    - spanRangeSheet: the zero-thickness sheet on a part yMin <= y <= yMax of
      the span (material coordinates), e.g. y in [-eps, Ly/2] for a case
      with a symmetry plane at y = 0. Same structure as buildShellMesh: the
      same curvature-graded x-stations, two triangles per cell, counter-
      clockwise in (x, y) (face normals along +n), and the "v:material" and
      "v:offset" property maps, so the library writers (STL, VTP) accept it.

SourceFiles
    spanRangeMesh.C

\*---------------------------------------------------------------------------*/

#ifndef snapfoam_spanRangeMesh_H
#define snapfoam_spanRangeMesh_H

#include "surface/ShellSurfaceMesh.hpp"

namespace Foam
{
namespace shellSurfaceTools
{

//- The sheet on yMin <= y <= yMax with nx x ny cells (ny across the range).
//  Throws ::snapfoam::shell::InputError for bad sizes or an empty range.
::snapfoam::shell::ShellMesh spanRangeSheet
(
    const ::snapfoam::shell::SurfaceState& state,
    int nx,
    int ny,
    double curvatureGrading,
    double yMin,
    double yMax
);

} // End namespace shellSurfaceTools
} // End namespace Foam

#endif

// ************************************************************************* //
