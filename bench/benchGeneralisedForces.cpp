// SPDX-License-Identifier: GPL-3.0-or-later
// Cost of the force mapping per coupled solve: building the projector (mesh +
// AABB tree) for the current shape, then mapping and integrating a flow
// mesh's worth of faces (20k, both sides of the sheet).
#include "surface/GeneralisedForces.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

using namespace snapfoam::shell;
using Clock = std::chrono::steady_clock;

namespace {

double secondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// 2 nx ny faces per side of a triangulation (different from the projector's).
std::vector<FaceLoad> flowFaces(const SurfaceState& s, int nx, int ny)
{
    ShellMeshOptions o;
    o.nx = nx;
    o.ny = ny;
    const ShellMesh mesh = buildShellMesh(s, o);
    std::vector<FaceLoad> faces;
    for (auto f : mesh.faces()) {
        Eigen::Vector3d p[3];
        int k = 0;
        for (auto v : CGAL::vertices_around_face(mesh.halfedge(f), mesh)) {
            const auto& q = mesh.point(v);
            p[k++] = {q.x(), q.y(), q.z()};
        }
        const Eigen::Vector3d area = 0.5 * (p[1] - p[0]).cross(p[2] - p[0]);
        const Eigen::Vector3d c = (p[0] + p[1] + p[2]) / 3.0;
        faces.push_back({c, -area, 1000.0 + 100.0 * c.x()});  // +n side
        faces.push_back({c, area, 200.0});                    // -n side
    }
    return faces;
}

}  // namespace

int main()
{
    const ShellSurface surface(Kinematics::paperAnsatz(), Planform{}, SurfaceModel::LargeRotation);
    const SurfaceState state = surface.state(Eigen::Vector3d(13.3, -39.3, -10.4));
    const std::vector<FaceLoad> faces = flowFaces(state, 100, 50);  // 20000 faces

    ProjectorOptions po;
    po.mesh.nx = 100;
    po.mesh.ny = 40;
    const int repeats = 5;
    double build = 1e300, map = 1e300;
    GeneralisedForceResult result;
    for (int r = 0; r < repeats; ++r) {
        auto t0 = Clock::now();
        const SurfaceProjector projector(state, po);
        build = std::min(build, secondsSince(t0));
        t0 = Clock::now();
        result = generalisedForces(projector, faces);
        map = std::min(map, secondsSince(t0));
    }
    std::printf("projector build (100 x 40 mesh, %zu triangles + AABB tree): %.2f ms (best of %d)\n",
                static_cast<std::size_t>(2 * 100 * 40), 1e3 * build, repeats);
    std::printf("map + integrate %zu faces: %.2f ms (%.2f us/face, best of %d)\n", faces.size(), 1e3 * map,
                1e6 * map / faces.size(), repeats);
    std::printf("%s", result.report().c_str());
    return 0;
}
