// SPDX-License-Identifier: GPL-3.0-or-later
#include "surface/ShellSurfaceMesh.hpp"

#include "core/Error.hpp"

#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/boost/graph/helpers.h>
#include <boost/iterator/function_output_iterator.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace snapfoam::shell {

namespace PMP = CGAL::Polygon_mesh_processing;
using Vertex = ShellMesh::Vertex_index;

namespace {

void validate(const ShellMeshOptions& o)
{
    if (o.nx < 1) throw InputError("shell mesh: nx must be at least 1, got " + std::to_string(o.nx));
    if (o.ny < 1) throw InputError("shell mesh: ny must be at least 1, got " + std::to_string(o.ny));
    requireFinite(o.curvatureGrading, "shell mesh curvature grading");
    if (o.curvatureGrading < 0.0 || o.curvatureGrading >= 1.0)
        throw InputError("shell mesh: curvature grading must be in [0, 1), got "
                         + std::to_string(o.curvatureGrading));
    requireFinite(o.thickness, "shell mesh thickness");
    if (o.thickness < 0.0)
        throw InputError("shell mesh: thickness must be >= 0, got " + std::to_string(o.thickness));
}

MeshKernel::Point_3 toPoint(const Eigen::Vector3d& v) { return {v[0], v[1], v[2]}; }

// Used to stop CGAL's search at the first intersecting pair.
struct FoundIntersection {};

}  // namespace

std::vector<double> gradedStations(const SurfaceState& state, int nx, double curvatureGrading)
{
    if (nx < 1) throw InputError("shell mesh: nx must be at least 1, got " + std::to_string(nx));
    const double Lx = state.planform().Lx;
    // Equidistribute the monitor (1 - g)/Lx + g |w_xx(x, 0)| / Theta, Theta the
    // total turning: its integral is 1, each cell receives 1/nx of it.
    const int samples = std::max(256, 16 * nx);
    std::vector<double> xs(samples + 1), kappa(samples + 1), cumulative(samples + 1, 0.0);
    for (int s = 0; s <= samples; ++s) {
        xs[s] = Lx * s / samples;
        kappa[s] = std::abs(state.centrelineCurvature(xs[s]));
    }
    double turning = 0.0;  // trapezoid, consistent with the cumulative sum below
    for (int s = 0; s < samples; ++s) turning += 0.5 * (kappa[s] + kappa[s + 1]) * (xs[s + 1] - xs[s]);
    const double g = turning > 1e-12 ? curvatureGrading : 0.0;
    for (int s = 0; s < samples; ++s) {
        const double dx = xs[s + 1] - xs[s];
        const double curved = g > 0 ? g * 0.5 * (kappa[s] + kappa[s + 1]) * dx / turning : 0.0;
        cumulative[s + 1] = cumulative[s] + (1.0 - g) * dx / Lx + curved;
    }
    std::vector<double> stations(static_cast<std::size_t>(nx) + 1);
    stations.front() = 0.0;
    stations.back() = Lx;
    int s = 0;
    for (int i = 1; i < nx; ++i) {
        const double target = cumulative.back() * i / nx;
        while (cumulative[s + 1] < target) ++s;
        const double f = (target - cumulative[s]) / (cumulative[s + 1] - cumulative[s]);
        stations[i] = xs[s] + f * (xs[s + 1] - xs[s]);
    }
    return stations;
}

ShellMesh buildShellMesh(const ShellSurface& surface, const Eigen::Ref<const Eigen::VectorXd>& q,
                         const ShellMeshOptions& options)
{
    return buildShellMesh(surface.state(q), options);
}

ShellMesh buildShellMesh(const SurfaceState& state, const ShellMeshOptions& options)
{
    validate(options);
    const int nx = options.nx, ny = options.ny;
    const double Ly = state.planform().Ly, half = 0.5 * options.thickness;
    const bool solid = options.thickness > 0.0;
    const std::vector<double> xs = gradedStations(state, nx, options.curvatureGrading);

    ShellMesh mesh;
    MaterialMap material = mesh.add_property_map<Vertex, MaterialPoint>("v:material").first;
    OffsetMap offset = mesh.add_property_map<Vertex, double>("v:offset", 0.0).first;

    // Vertex grids: index (i, j), i along x, j along y; "top" is the sheet
    // itself or the +t/2 face, "bottom" the -t/2 face of a solid.
    const auto at = [ny](int i, int j) { return static_cast<std::size_t>(i) * (ny + 1) + j; };
    std::vector<Vertex> top((nx + 1) * static_cast<std::size_t>(ny + 1)), bottom;
    if (solid) bottom.resize(top.size());
    for (int i = 0; i <= nx; ++i) {
        for (int j = 0; j <= ny; ++j) {
            const double x = xs[i], y = -0.5 * Ly + Ly * j / ny;
            if (!solid) {
                top[at(i, j)] = mesh.add_vertex(toPoint(state.position(x, y)));
                material[top[at(i, j)]] = {x, y};
                continue;
            }
            const SurfaceFrame f = state.frame(x, y);
            top[at(i, j)] = mesh.add_vertex(toPoint(f.S + half * f.n));
            bottom[at(i, j)] = mesh.add_vertex(toPoint(f.S - half * f.n));
            material[top[at(i, j)]] = material[bottom[at(i, j)]] = {x, y};
            offset[top[at(i, j)]] = half;
            offset[bottom[at(i, j)]] = -half;
        }
    }

    // Counter-clockwise in (x, y), so each face normal follows g_x x g_y = +n;
    // the bottom face of a solid is reversed to point out of the solid.
    for (int i = 0; i < nx; ++i) {
        for (int j = 0; j < ny; ++j) {
            const std::size_t a = at(i, j), b = at(i + 1, j), c = at(i + 1, j + 1), d = at(i, j + 1);
            mesh.add_face(top[a], top[b], top[c]);
            mesh.add_face(top[a], top[c], top[d]);
            if (solid) {
                mesh.add_face(bottom[a], bottom[c], bottom[b]);
                mesh.add_face(bottom[a], bottom[d], bottom[c]);
            }
        }
    }
    if (!solid) return mesh;

    // Rim walls: walk the boundary counter-clockwise in (x, y); the top face
    // holds each rim edge as a -> b, so the wall holds b -> a on top and
    // a -> b on the (reversed) bottom: consistent orientation, no open edge.
    std::vector<std::size_t> loop;
    for (int i = 0; i < nx; ++i) loop.push_back(at(i, 0));
    for (int j = 0; j < ny; ++j) loop.push_back(at(nx, j));
    for (int i = nx; i > 0; --i) loop.push_back(at(i, ny));
    for (int j = ny; j > 0; --j) loop.push_back(at(0, j));
    for (std::size_t e = 0; e < loop.size(); ++e) {
        const std::size_t a = loop[e], b = loop[(e + 1) % loop.size()];
        mesh.add_face(top[b], top[a], bottom[a]);
        mesh.add_face(top[b], bottom[a], bottom[b]);
    }

    const std::string what = "shell mesh: the thin solid of thickness " + std::to_string(options.thickness);
    if (!CGAL::is_closed(mesh)) throw InputError(what + " is not closed (watertight)");
    if (!PMP::is_outward_oriented(mesh))
        throw InputError(what + " is not outward oriented (is the thickness larger than the "
                                "radius of curvature?)");
    if (options.rejectSelfIntersection) {
        if (auto hit = findMeshSelfIntersection(mesh)) throw InputError(what + ": " + *hit);
    }
    return mesh;
}

MaterialMap materialMap(const ShellMesh& mesh)
{
    auto [map, found] = mesh.property_map<Vertex, MaterialPoint>("v:material");
    SNAPFOAM_ASSERT(found, "mesh has no v:material map (not built by buildShellMesh)");
    return map;
}

OffsetMap offsetMap(const ShellMesh& mesh)
{
    auto [map, found] = mesh.property_map<Vertex, double>("v:offset");
    SNAPFOAM_ASSERT(found, "mesh has no v:offset map (not built by buildShellMesh)");
    return map;
}

std::optional<std::string> findMeshSelfIntersection(const ShellMesh& mesh)
{
    if (!PMP::does_self_intersect(mesh)) return std::nullopt;

    // Locate one pair for the message: stop CGAL's search at the first hit.
    using Face = ShellMesh::Face_index;
    std::pair<Face, Face> pair;
    try {
        PMP::self_intersections(mesh, boost::make_function_output_iterator(
                                          [&pair](const std::pair<Face, Face>& p) {
                                              pair = p;
                                              throw FoundIntersection{};
                                          }));
    } catch (const FoundIntersection&) {
    }
    const auto material = mesh.property_map<Vertex, MaterialPoint>("v:material");
    const auto describe = [&](Face f) {
        std::ostringstream s;
        if (!material.second || f == ShellMesh::null_face()) {
            s << "face " << f;
            return s.str();
        }
        double x = 0, y = 0;
        for (Vertex v : CGAL::vertices_around_face(mesh.halfedge(f), mesh)) {
            x += material.first[v].x() / 3.0;
            y += material.first[v].y() / 3.0;
        }
        s << "(x, y) = (" << x << ", " << y << ")";
        return s.str();
    };
    return "the surface self-intersects: the triangle at material point " + describe(pair.first)
           + " crosses the triangle at " + describe(pair.second);
}

}  // namespace snapfoam::shell
