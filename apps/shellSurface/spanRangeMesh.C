/*---------------------------------------------------------------------------*\
  snapfoam: reduced shell model of a pre-stressed aileron coupled to OpenFOAM
-------------------------------------------------------------------------------
License
    This file is part of snapfoam, GPL-3.0-or-later (see the repository).

    SPDX-License-Identifier: GPL-3.0-or-later
\*---------------------------------------------------------------------------*/

#include "spanRangeMesh.H"

#include "core/Error.hpp"

#include <cmath>
#include <string>
#include <vector>

namespace sh = ::snapfoam::shell;

// * * * * * * * * * * * * * * * Global Functions  * * * * * * * * * * * * * //

sh::ShellMesh Foam::shellSurfaceTools::spanRangeSheet
(
    const sh::SurfaceState& state,
    int nx,
    int ny,
    double curvatureGrading,
    double yMin,
    double yMax
)
{
    if (ny < 1)
    {
        throw sh::InputError
        (
            "span-range sheet: ny must be at least 1, got " + std::to_string(ny)
        );
    }
    if (!std::isfinite(yMin) || !std::isfinite(yMax) || !(yMax > yMin))
    {
        throw sh::InputError
        (
            "span-range sheet: empty y range [" + std::to_string(yMin) + ", "
          + std::to_string(yMax) + "]"
        );
    }
    if (!std::isfinite(curvatureGrading) || curvatureGrading < 0 || curvatureGrading >= 1)
    {
        throw sh::InputError
        (
            "span-range sheet: curvature grading must be in [0, 1), got "
          + std::to_string(curvatureGrading)
        );
    }

    // Checks nx itself
    const std::vector<double> xs = sh::gradedStations(state, nx, curvatureGrading);

    using Vertex = sh::ShellMesh::Vertex_index;
    sh::ShellMesh mesh;
    sh::MaterialMap material =
        mesh.add_property_map<Vertex, sh::MaterialPoint>("v:material").first;
    mesh.add_property_map<Vertex, double>("v:offset", 0.0);

    const auto at = [ny](int i, int j)
    {
        return static_cast<std::size_t>(i)*(ny + 1) + j;
    };
    std::vector<Vertex> v((nx + 1)*static_cast<std::size_t>(ny + 1));
    for (int i = 0; i <= nx; ++i)
    {
        for (int j = 0; j <= ny; ++j)
        {
            const double x = xs[i];
            const double y = (j == ny) ? yMax : yMin + (yMax - yMin)*j/ny;
            const Eigen::Vector3d S = state.position(x, y);
            v[at(i, j)] = mesh.add_vertex(sh::MeshKernel::Point_3(S[0], S[1], S[2]));
            material[v[at(i, j)]] = sh::MaterialPoint(x, y);
        }
    }
    for (int i = 0; i < nx; ++i)
    {
        for (int j = 0; j < ny; ++j)
        {
            const std::size_t a = at(i, j), b = at(i + 1, j);
            const std::size_t c = at(i + 1, j + 1), d = at(i, j + 1);
            mesh.add_face(v[a], v[b], v[c]);
            mesh.add_face(v[a], v[c], v[d]);
        }
    }
    return mesh;
}


// ************************************************************************* //
