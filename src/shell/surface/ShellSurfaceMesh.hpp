// SPDX-License-Identifier: GPL-3.0-or-later
// Triangulated mid-surface of the shell for one state (CGAL Surface_mesh),
// for snappyHexMesh (STL) and for visualisation (VTK).
//
// The grid is structured in material coordinates (x, y): nx x ny cells, each
// split into two triangles. The x-stations are graded so that both the
// length and the centreline turning angle per cell are bounded (a uniform
// grid wastes cells on the flat root and under-resolves the curled tip).
// Every vertex keeps its material point in the property map "v:material"
// and its signed offset along the normal in "v:offset" (0 for a sheet).
#pragma once

#include "surface/ShellSurface.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>

#include <optional>
#include <string>
#include <vector>

namespace snapfoam::shell {

using MeshKernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using ShellMesh = CGAL::Surface_mesh<MeshKernel::Point_3>;
using MaterialPoint = MeshKernel::Point_2;
using MaterialMap = ShellMesh::Property_map<ShellMesh::Vertex_index, MaterialPoint>;
using OffsetMap = ShellMesh::Property_map<ShellMesh::Vertex_index, double>;

struct ShellMeshOptions {
    int nx = 100;  ///< cells along x (chordwise, from the clamp)
    int ny = 40;   ///< cells along y (spanwise)
    /// Share of the x-stations placed by equal turning angle rather than
    /// equal length, in [0, 1): 0 is uniform; with g, a cell is at most
    /// Lx / ((1 - g) nx) long and turns at most totalTurning / (g nx).
    double curvatureGrading = 0.5;
    /// 0: a zero-thickness sheet (open, with a rim). > 0: a closed thin
    /// solid, faces offset by +-thickness/2 along the normal, rim walled.
    double thickness = 0.0;
    /// For a solid, also reject a self-intersecting result (e.g. thickness
    /// above the radius of curvature folds the inner face); costs a search.
    bool rejectSelfIntersection = false;
};

/// Throws InputError for non-positive grid sizes, a grading outside [0, 1),
/// or a negative/non-finite thickness; and, for a solid, when the result is
/// not closed or not outward oriented (or self-intersects, if asked).
ShellMesh buildShellMesh(const SurfaceState& state, const ShellMeshOptions& options = {});
ShellMesh buildShellMesh(const ShellSurface& surface, const Eigen::Ref<const Eigen::VectorXd>& q,
                         const ShellMeshOptions& options = {});

/// The nx + 1 graded x-stations from 0 to Lx (increasing).
std::vector<double> gradedStations(const SurfaceState& state, int nx, double curvatureGrading);

/// The material-point map of a mesh built here (logic_error if absent).
MaterialMap materialMap(const ShellMesh& mesh);
/// The signed normal offset of each vertex (logic_error if absent).
OffsetMap offsetMap(const ShellMesh& mesh);

/// A description of one pair of intersecting triangles, or nullopt.
std::optional<std::string> findMeshSelfIntersection(const ShellMesh& mesh);

}  // namespace snapfoam::shell
