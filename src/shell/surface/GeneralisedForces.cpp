// SPDX-License-Identifier: GPL-3.0-or-later
#include "surface/GeneralisedForces.hpp"

#include "core/Error.hpp"

#include <CGAL/AABB_face_graph_triangle_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace snapfoam::shell {

namespace {

using Primitive = CGAL::AABB_face_graph_triangle_primitive<ShellMesh>;
using Traits = CGAL::AABB_traits<MeshKernel, Primitive>;
using Tree = CGAL::AABB_tree<Traits>;

Eigen::Vector3d toEigen(const MeshKernel::Point_3& p) { return {p.x(), p.y(), p.z()}; }

void requireFinite(const Eigen::Vector3d& v, const std::string& name)
{
    if (!v.allFinite())
        throw InputError(name + " must be finite, got (" + std::to_string(v[0]) + ", " + std::to_string(v[1])
                         + ", " + std::to_string(v[2]) + ")");
}

// Barycentric coordinates of p (already in the triangle's plane) in (a, b, c),
// clamped and renormalised: the closest point is in the closed triangle, but
// round-off may put a coordinate at -1e-17.
Eigen::Vector3d barycentric(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                            const Eigen::Vector3d& c)
{
    const Eigen::Vector3d e0 = b - a, e1 = c - a, e2 = p - a;
    const double d00 = e0.dot(e0), d01 = e0.dot(e1), d11 = e1.dot(e1);
    const double d20 = e2.dot(e0), d21 = e2.dot(e1);
    const double det = d00 * d11 - d01 * d01;
    SNAPFOAM_ASSERT(det > 0.0, "degenerate triangle in the shell mesh");
    Eigen::Vector3d l;
    l[1] = (d11 * d20 - d01 * d21) / det;
    l[2] = (d00 * d21 - d01 * d20) / det;
    l[0] = 1.0 - l[1] - l[2];
    l = l.cwiseMax(0.0);
    return l / l.sum();
}

// Distance of u from the box [lo, hi] (0 inside).
double excessBeyond(const Eigen::Vector2d& u, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi)
{
    return (u - u.cwiseMax(lo).cwiseMin(hi)).norm();
}

}  // namespace

// ---------------------------------------------------------------------------
// SurfaceProjector

struct SurfaceProjector::Impl {
    Impl(const SurfaceState& s, const ProjectorOptions& o)
        : state(s), options(o), mesh(buildShellMesh(s, o.mesh)), material(materialMap(mesh)),
          tree(faces(mesh).first, faces(mesh).second, mesh)
    {
        // Build the distance-query search structure now, not inside the first
        // (timed, possibly concurrent) query.
        tree.accelerate_distance_queries();
        lo = {0.0, -0.5 * s.planform().Ly};
        hi = {s.planform().Lx, 0.5 * s.planform().Ly};
        length = std::max(s.planform().Lx, s.planform().Ly);
    }
    // The tree refers to the mesh: never copied or moved (the projector moves the pointer).
    Impl(const Impl&) = delete;
    Impl& operator=(const Impl&) = delete;

    SurfaceState state;
    ProjectorOptions options;
    ShellMesh mesh;
    MaterialMap material;
    Tree tree;
    Eigen::Vector2d lo, hi;
    double length = 1;
};

namespace {

const ProjectorOptions& validated(const ProjectorOptions& o)
{
    if (o.mesh.thickness != 0.0)
        throw InputError("surface projector: the search mesh must be a sheet (thickness 0), got thickness "
                         + std::to_string(o.mesh.thickness));
    if (o.maxGaussNewtonSteps < 0)
        throw InputError("surface projector: maxGaussNewtonSteps must be >= 0, got "
                         + std::to_string(o.maxGaussNewtonSteps));
    return o;
}

}  // namespace

SurfaceProjector::SurfaceProjector(const SurfaceState& state, const ProjectorOptions& options)
    : impl_(std::make_unique<Impl>(state, validated(options)))
{
}

SurfaceProjector::~SurfaceProjector() = default;
SurfaceProjector::SurfaceProjector(SurfaceProjector&&) noexcept = default;
SurfaceProjector& SurfaceProjector::operator=(SurfaceProjector&&) noexcept = default;

const SurfaceState& SurfaceProjector::state() const { return impl_->state; }
const ShellMesh& SurfaceProjector::mesh() const { return impl_->mesh; }

MaterialProjection SurfaceProjector::project(const Eigen::Ref<const Eigen::Vector3d>& point) const
{
    const Impl& m = *impl_;
    const Eigen::Vector3d c = point;
    requireFinite(c, "point to project onto the shell");

    // First guess: closest point on the triangulation, material point
    // interpolated linearly in its triangle.
    const auto hit = m.tree.closest_point_and_primitive(MeshKernel::Point_3(c[0], c[1], c[2]));
    Eigen::Vector3d corner[3];
    Eigen::Vector2d material[3];
    int k = 0;
    for (auto v : CGAL::vertices_around_face(m.mesh.halfedge(hit.second), m.mesh)) {
        corner[k] = toEigen(m.mesh.point(v));
        material[k] = {m.material[v].x(), m.material[v].y()};
        ++k;
    }
    SNAPFOAM_ASSERT(k == 3, "shell mesh face is not a triangle");
    const Eigen::Vector3d l = barycentric(toEigen(hit.first), corner[0], corner[1], corner[2]);
    Eigen::Vector2d u = l[0] * material[0] + l[1] * material[1] + l[2] * material[2];
    u = u.cwiseMax(m.lo).cwiseMin(m.hi);

    // Gauss-Newton on |S(u) - c|^2 with the planform as bounds: a coordinate
    // on its bound whose step points outwards is held (active set), the other
    // takes the 1D step. The unconstrained step at the end measures how far
    // beyond the rim the point lies.
    Eigen::Vector2d unconstrained = Eigen::Vector2d::Zero();
    SurfaceFrame f = m.state.frame(u[0], u[1]);
    for (int it = 0;; ++it) {
        Eigen::Matrix<double, 3, 2> J;
        J << f.gx, f.gy;
        const Eigen::Vector3d r = f.S - c;
        const Eigen::Matrix2d H = J.transpose() * J;
        const Eigen::Vector2d g = J.transpose() * r;
        const Eigen::LDLT<Eigen::Matrix2d> ldlt(H);
        // J^T J is singular only where the surface's tangents are parallel
        // or vanish: no Gauss-Newton step, and no material point, there.
        if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().minCoeff() > 1e-14 * H.norm()))
            throw ConvergenceError("face mapping: the surface tangents are degenerate at material point ("
                                   + std::to_string(u[0]) + ", " + std::to_string(u[1]) + ")");
        unconstrained = -ldlt.solve(g);
        if (it >= m.options.maxGaussNewtonSteps) break;
        Eigen::Vector2d step = unconstrained;
        for (int i = 0; i < 2; ++i) {
            const bool blocked = (u[i] <= m.lo[i] && step[i] < 0) || (u[i] >= m.hi[i] && step[i] > 0);
            if (!blocked) continue;
            const int o = 1 - i;
            step[i] = 0.0;
            step[o] = -g[o] / H(o, o);
            if ((u[o] <= m.lo[o] && step[o] < 0) || (u[o] >= m.hi[o] && step[o] > 0)) step[o] = 0.0;
            break;
        }
        // Halve the step while it increases the distance: the mesh guess is
        // within a cell, but a point far off a strongly curled surface may
        // overshoot with the full Gauss-Newton step.
        Eigen::Vector2d next = u;
        SurfaceFrame fNext = f;
        for (int halving = 0; halving < 30; ++halving, step *= 0.5) {
            next = (u + step).cwiseMax(m.lo).cwiseMin(m.hi);
            fNext = m.state.frame(next[0], next[1]);
            if ((fNext.S - c).squaredNorm() <= r.squaredNorm()) break;
        }
        const double moved = (next - u).norm();
        if (moved == 0.0 || (fNext.S - c).squaredNorm() > r.squaredNorm()) break;  // no descent left
        u = next;
        f = fNext;
        if (moved < 1e-15 * m.length) break;  // converged to round-off; f is current
    }

    MaterialProjection out;
    out.x = u[0];
    out.y = u[1];
    out.surfacePoint = f.S;
    out.distance = (f.S - c).norm();
    out.planformExcess = excessBeyond(u + unconstrained, m.lo, m.hi);
    return out;
}

// ---------------------------------------------------------------------------
// Forces

void ForceMappingOptions::validate() const
{
    requirePositive(distanceTolerance, "force mapping distance tolerance");
    requirePositive(planformTolerance, "force mapping planform tolerance");
}

GeneralisedForceAccumulator::GeneralisedForceAccumulator(const SurfaceProjector& projector,
                                                         const ForceMappingOptions& options)
    : projector_(projector)
{
    options.validate();
    result_.options = options;
    result_.generalised = Eigen::VectorXd::Zero(projector.state().kinematics().size());
}

void GeneralisedForceAccumulator::add(const FaceLoad& face)
{
    const std::string name = "face " + std::to_string(result_.diagnostics.faces);
    requireFinite(face.centre, name + " centre");
    requireFinite(face.areaVector, name + " area vector");
    shell::requireFinite(face.pressure, name + " pressure");
    addForce(face.centre, face.pressure * face.areaVector);
}

void GeneralisedForceAccumulator::add(const FaceForce& face)
{
    const std::string name = "face " + std::to_string(result_.diagnostics.faces);
    requireFinite(face.centre, name + " centre");
    requireFinite(face.force, name + " force");
    addForce(face.centre, face.force);
}

void GeneralisedForceAccumulator::add(const std::vector<FaceLoad>& faces)
{
    for (const FaceLoad& f : faces) add(f);
}

void GeneralisedForceAccumulator::add(const std::vector<FaceForce>& faces)
{
    for (const FaceForce& f : faces) add(f);
}

void GeneralisedForceAccumulator::addForce(const Eigen::Vector3d& centre, const Eigen::Vector3d& force)
{
    const MaterialProjection p = projector_.project(centre);
    const ForceMappingOptions& o = result_.options;
    ForceDiagnostics& d = result_.diagnostics;
    ++d.faces;
    squaredDistanceSum_ += p.distance * p.distance;
    d.rmsDistance = std::sqrt(squaredDistanceSum_ / d.faces);
    d.maxDistance = std::max(d.maxDistance, p.distance);
    d.maxPlanformExcess = std::max(d.maxPlanformExcess, p.planformExcess);
    result_.totalForce += force;

    const bool outside = p.planformExcess > o.planformTolerance;
    const bool far = p.distance > o.distanceTolerance;
    d.outsidePlanform += outside;
    d.farFromSurface += far;
    if ((outside || far) && o.policy == OffSurfacePolicy::Exclude) {
        ++d.excluded;
        d.excludedForce += force;
        return;
    }
    ++d.included;
    result_.generalised.noalias() += projector_.state().virtualDisplacements(p.x, p.y).transpose() * force;
}

GeneralisedForceResult GeneralisedForceAccumulator::result() const
{
    if (result_.diagnostics.faces == 0)
        throw InputError("generalised forces: no faces were given (is the patch name right?)");
    return result_;
}

namespace {

template <class Face>
GeneralisedForceResult integrate(const SurfaceProjector& projector, const std::vector<Face>& faces,
                                 const ForceMappingOptions& options)
{
    GeneralisedForceAccumulator acc(projector, options);
    acc.add(faces);
    return acc.result();
}

}  // namespace

GeneralisedForceResult generalisedForces(const SurfaceProjector& projector, const std::vector<FaceLoad>& faces,
                                         const ForceMappingOptions& options)
{
    return integrate(projector, faces, options);
}

GeneralisedForceResult generalisedForces(const SurfaceProjector& projector, const std::vector<FaceForce>& faces,
                                         const ForceMappingOptions& options)
{
    return integrate(projector, faces, options);
}

std::string GeneralisedForceResult::report() const
{
    const ForceDiagnostics& d = diagnostics;
    std::ostringstream s;
    s.precision(6);
    s << "generalised forces from " << d.faces << " faces (" << d.included << " included, " << d.excluded
      << " excluded)\n";
    s << "  F =";
    for (Eigen::Index j = 0; j < generalised.size(); ++j) s << ' ' << generalised[j];
    s << "\n  total force = (" << totalForce[0] << ", " << totalForce[1] << ", " << totalForce[2] << ") N";
    if (d.excluded > 0)
        s << ", of which excluded (" << d.excludedForce[0] << ", " << d.excludedForce[1] << ", "
          << d.excludedForce[2] << ") N";
    s << "\n  mapping distance: max " << d.maxDistance << " m, rms " << d.rmsDistance << " m (tolerance "
      << options.distanceTolerance << " m)\n";
    s << "  beyond the planform: max " << d.maxPlanformExcess << " m (tolerance " << options.planformTolerance
      << " m)\n";
    if (d.outsidePlanform > 0 || d.farFromSurface > 0) {
        s << "  WARNING: " << d.outsidePlanform << " faces outside the planform, " << d.farFromSurface
          << " farther than the tolerance from the surface; they are "
          << (options.policy == OffSurfacePolicy::Include ? "included at their clamped points" : "excluded")
          << "\n";
    }
    return s.str();
}

}  // namespace snapfoam::shell
