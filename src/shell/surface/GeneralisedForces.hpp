// SPDX-License-Identifier: GPL-3.0-or-later
// Generalised forces F_j = sum_faces f . dS/dq_j of a set of face forces
// (pressure on the faces of a flow mesh) acting on the shell's mid-surface.
//
// A face is located on the shell by its material point (x, y): the closest
// point on a triangulation of the current surface (CGAL AABB tree), whose
// material coordinates are interpolated in the triangle, then refined by
// Gauss-Newton on the analytic surface S(x, y), clamped to the planform.
// Faces that land beyond the rim or far from the surface are counted and
// reported, and included or excluded by an explicit policy: a face that does
// not belong to the sheet (a wrong patch, a stale shape) should be visible.
//
// Sign convention (OpenFOAM's, see coupling-notes.md): a face's area vector
// points out of the fluid into the sheet, on either side of a baffle, so the
// pressure force on the sheet is f = p * areaVector (p in Pa, kinematic
// pressure already multiplied by rho).
#pragma once

#include "surface/ShellSurface.hpp"
#include "surface/ShellSurfaceMesh.hpp"

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

namespace snapfoam::shell {

/// A face carrying a pressure: force p * areaVector on the sheet.
struct FaceLoad {
    Eigen::Vector3d centre;
    Eigen::Vector3d areaVector;  ///< out of the fluid, into the sheet; |.| = area
    double pressure = 0.0;       ///< Pa (static pressure times rho)
};

/// A face carrying a given force on the sheet (pressure plus viscous, say).
struct FaceForce {
    Eigen::Vector3d centre;
    Eigen::Vector3d force;
};

struct ProjectorOptions {
    /// Triangulation searched for the first guess (a sheet; thickness must be 0).
    ShellMeshOptions mesh;
    /// Gauss-Newton iterations on the analytic surface after the mesh guess.
    int maxGaussNewtonSteps = 8;
};

/// Where a point in space lands on the shell.
struct MaterialProjection {
    double x = 0, y = 0;       ///< material point, inside the planform
    Eigen::Vector3d surfacePoint;  ///< S(x, y)
    double distance = 0;       ///< |S(x, y) - point|
    /// How far (in material length) the unconstrained closest point lies
    /// beyond the planform: 0 inside, > 0 when the rim clamp was active.
    double planformExcess = 0;
};

/// The current surface, its triangulation and an AABB tree over it: build
/// once per state, then project any number of points (const queries; the
/// tree's distance-search structure is built in the constructor).
class SurfaceProjector {
public:
    /// Throws InputError for bad mesh options, a solid (thickness > 0) mesh or
    /// maxGaussNewtonSteps < 0.
    explicit SurfaceProjector(const SurfaceState& state, const ProjectorOptions& options = {});
    ~SurfaceProjector();
    SurfaceProjector(SurfaceProjector&&) noexcept;
    SurfaceProjector& operator=(SurfaceProjector&&) noexcept;

    const SurfaceState& state() const;
    const ShellMesh& mesh() const;

    /// Throws InputError for a non-finite point.
    MaterialProjection project(const Eigen::Ref<const Eigen::Vector3d>& point) const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

/// What to do with a face that lands beyond the rim or far from the surface.
enum class OffSurfacePolicy {
    Include,  ///< keep it, at its clamped material point (counted either way)
    Exclude,  ///< leave its force out of F (but still in totalForce)
};

struct ForceMappingOptions {
    /// A face farther than this from the surface is "far" (m). Half of the
    /// 5 mm cells of the coupled case; set it from the flow mesh's cell size.
    double distanceTolerance = 2.5e-3;
    /// A face whose closest point lies more than this beyond the rim is
    /// "outside the planform" (m).
    double planformTolerance = 1e-4;
    OffSurfacePolicy policy = OffSurfacePolicy::Include;

    /// Throws InputError for a non-positive or non-finite tolerance.
    void validate() const;
};

struct ForceDiagnostics {
    int faces = 0;            ///< faces given
    int included = 0;         ///< faces whose force entered F
    int outsidePlanform = 0;  ///< planformExcess > planformTolerance
    int farFromSurface = 0;   ///< distance > distanceTolerance
    int excluded = 0;         ///< off-surface faces left out (policy Exclude)
    double maxDistance = 0, rmsDistance = 0;  ///< over all faces
    double maxPlanformExcess = 0;
    Eigen::Vector3d excludedForce = Eigen::Vector3d::Zero();
};

struct GeneralisedForceResult {
    Eigen::VectorXd generalised;  ///< F_j, one per coordinate of the kinematics
    /// Sum of all face forces given, included or not: compare it with the
    /// flow solver's own force integral.
    Eigen::Vector3d totalForce = Eigen::Vector3d::Zero();
    ForceDiagnostics diagnostics;
    ForceMappingOptions options;

    /// Several lines: counts, distances, forces; flags what is off-surface.
    std::string report() const;
};

/// Accumulates faces from any number of patches (both sides of a baffle,
/// pressure and viscous parts) into one result.
class GeneralisedForceAccumulator {
public:
    /// Throws InputError for invalid options. Keeps a reference to projector.
    explicit GeneralisedForceAccumulator(const SurfaceProjector& projector,
                                         const ForceMappingOptions& options = {});

    /// Throw InputError (naming the face) for a non-finite entry.
    void add(const FaceLoad& face);
    void add(const FaceForce& face);
    void add(const std::vector<FaceLoad>& faces);
    void add(const std::vector<FaceForce>& faces);

    /// Throws InputError when no face was added (a misnamed patch, typically).
    GeneralisedForceResult result() const;

private:
    void addForce(const Eigen::Vector3d& centre, const Eigen::Vector3d& force);

    const SurfaceProjector& projector_;
    GeneralisedForceResult result_;
    double squaredDistanceSum_ = 0;
};

/// One-call versions; throw InputError for an empty face list.
GeneralisedForceResult generalisedForces(const SurfaceProjector& projector, const std::vector<FaceLoad>& faces,
                                         const ForceMappingOptions& options = {});
GeneralisedForceResult generalisedForces(const SurfaceProjector& projector, const std::vector<FaceForce>& faces,
                                         const ForceMappingOptions& options = {});

}  // namespace snapfoam::shell
