// SPDX-License-Identifier: GPL-3.0-or-later
// Generalised forces from face loads: the tip force against the load sweep's
// direction, uniform pressure against closed forms and a quadrature of the
// analytic surface, virtual work against finite differences of S, second-order
// convergence in the face size, the off-surface diagnostics, the two sides of
// a baffle, and the input checks.
#include "core/Error.hpp"
#include "numerics/GaussLegendre.hpp"
#include "surface/GeneralisedForces.hpp"
#include "equilibria/LoadSweep.hpp"
#include "model/ShellEnergyModel.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

using namespace snapfoam::shell;

namespace {

const Planform kPlan{};
const double Lx = kPlan.Lx, Ly = kPlan.Ly;

// The unloaded equilibrium of the paper's shell: curled by a large rotation.
Eigen::VectorXd equilibrium() { return Eigen::Vector3d(13.3, -39.3, -10.4); }

SurfaceState stateOf(SurfaceModel model, const Eigen::VectorXd& q)
{
    return ShellSurface(Kinematics::paperAnsatz(), kPlan, model).state(q);
}

// The faces of a triangulation of the state, seen from the fluid on the +n
// side (side = +1: area vector -n A, into the sheet) or the -n side (side = -1).
std::vector<FaceLoad> facesOf(const SurfaceState& s, int nx, int ny, int side, double pressure,
                              double grading = 0.0)
{
    ShellMeshOptions o;
    o.nx = nx;
    o.ny = ny;
    o.curvatureGrading = grading;
    const ShellMesh mesh = buildShellMesh(s, o);
    std::vector<FaceLoad> faces;
    for (auto f : mesh.faces()) {
        Eigen::Vector3d p[3];
        int k = 0;
        for (auto v : CGAL::vertices_around_face(mesh.halfedge(f), mesh)) {
            const auto& q = mesh.point(v);
            p[k++] = {q.x(), q.y(), q.z()};
        }
        const Eigen::Vector3d area = 0.5 * (p[1] - p[0]).cross(p[2] - p[0]);  // along +n
        faces.push_back({(p[0] + p[1] + p[2]) / 3.0, -double(side) * area, pressure});
    }
    return faces;
}

// F_j = -p int (g_x x g_y) . dS/dq_j dx dy for fluid at pressure p on the +n
// side, by composite Gauss-Legendre on the analytic surface (independent of
// any mesh or projection).
Eigen::VectorXd uniformPressureReference(const SurfaceState& s, double p, Eigen::Vector3d* total = nullptr)
{
    Eigen::VectorXd F = Eigen::VectorXd::Zero(3);
    if (total) total->setZero();
    const int panels = 40;
    const QuadratureRule ry = gaussLegendre(12, -0.5 * Ly, 0.5 * Ly);
    for (int k = 0; k < panels; ++k) {
        const QuadratureRule rx = gaussLegendre(8, Lx * k / panels, Lx * (k + 1) / panels);
        for (std::size_t a = 0; a < rx.points.size(); ++a)
            for (std::size_t b = 0; b < ry.points.size(); ++b) {
                const double x = rx.points[a], y = ry.points[b], w = rx.weights[a] * ry.weights[b];
                const SurfaceFrame f = s.frame(x, y);
                const Eigen::Vector3d force = -p * w * f.gx.cross(f.gy);
                F += s.virtualDisplacements(x, y).transpose() * force;
                if (total) *total += force;
            }
    }
    return F;
}

double relativeError(const Eigen::VectorXd& a, const Eigen::VectorXd& b) { return (a - b).norm() / b.norm(); }

}  // namespace

TEST(GeneralisedForces, TipPointForceGivesTheShallowTipLoadDirection)
{
    const ShellEnergyModel model(ShellParameters::paper(), Kinematics::paperAnsatz());
    const double F = 7.5;
    // Written out: -F d w(Lx, 0)/dq for q1 x^2/2, q3 x^3/6, q4 x^2 y^2/2.
    const Eigen::Vector3d closedForm = -F * Eigen::Vector3d(Lx * Lx / 2, Lx * Lx * Lx / 6, 0.0);
    for (const Eigen::VectorXd& q : {Eigen::VectorXd(Eigen::Vector3d::Zero()), equilibrium()}) {
        const SurfaceState s = stateOf(SurfaceModel::Shallow, q);
        const SurfaceProjector projector(s);
        const FaceForce tip{s.position(Lx, 0.0), Eigen::Vector3d(0, 0, -F)};
        const GeneralisedForceResult r = generalisedForces(projector, {tip});
        const Eigen::VectorXd expected = F * shallowTipLoadDirection(model);
        EXPECT_LT(relativeError(r.generalised, expected), 1e-10) << r.generalised.transpose();
        EXPECT_LT(relativeError(r.generalised, closedForm), 1e-10);
        EXPECT_EQ(r.diagnostics.outsidePlanform, 0);
        EXPECT_EQ(r.diagnostics.included, 1);
        EXPECT_LT(r.diagnostics.maxDistance, 1e-12);
    }
}

TEST(GeneralisedForces, UniformPressureOnFlatShellMatchesClosedForms)
{
    const double p = 1200.0;  // fluid above (+z), area vectors along -z
    // p times int dw/dq_j over the planform, pushing down: F_j = -p int ...
    const Eigen::Vector3d closedForm =
        -p * Eigen::Vector3d(Ly * std::pow(Lx, 3) / 6, Ly * std::pow(Lx, 4) / 24, std::pow(Lx, 3) * std::pow(Ly, 3) / 72);
    for (SurfaceModel model : {SurfaceModel::Shallow, SurfaceModel::LargeRotation}) {
        const SurfaceState s = stateOf(model, Eigen::Vector3d::Zero());
        const SurfaceProjector projector(s);

        // Faces at 2 x 2 Gauss points per cell, area = weight: exact for the
        // cubic integrands, so only the mapping can make a difference.
        std::vector<FaceLoad> gauss;
        const int nx = 7, ny = 3;
        for (int i = 0; i < nx; ++i)
            for (int j = 0; j < ny; ++j) {
                const QuadratureRule rx = gaussLegendre(2, Lx * i / nx, Lx * (i + 1) / nx);
                const QuadratureRule ry = gaussLegendre(2, -Ly / 2 + Ly * j / ny, -Ly / 2 + Ly * (j + 1) / ny);
                for (int a = 0; a < 2; ++a)
                    for (int b = 0; b < 2; ++b)
                        gauss.push_back({Eigen::Vector3d(rx.points[a], ry.points[b], 0.0),
                                         Eigen::Vector3d(0, 0, -rx.weights[a] * ry.weights[b]), p});
            }
        const GeneralisedForceResult exact = generalisedForces(projector, gauss);
        EXPECT_LT(relativeError(exact.generalised, closedForm), 1e-12) << exact.generalised.transpose();
        EXPECT_NEAR(exact.totalForce.z(), -p * Lx * Ly, 1e-12 * p * Lx * Ly);

        // A plain triangulation (centroid rule): O(h^2) close to the closed form.
        const GeneralisedForceResult tri = generalisedForces(projector, facesOf(s, 160, 64, +1, p));
        EXPECT_LT(relativeError(tri.generalised, closedForm), 1e-4) << tri.generalised.transpose();
        EXPECT_EQ(tri.diagnostics.faces, 2 * 160 * 64);
        EXPECT_EQ(tri.diagnostics.outsidePlanform + tri.diagnostics.farFromSurface, 0);
    }
}

TEST(GeneralisedForces, VirtualWorkOfRandomPressureOnCurledState)
{
    const ShellSurface surface(Kinematics::paperAnsatz(), kPlan, SurfaceModel::LargeRotation);
    const Eigen::VectorXd q = equilibrium();
    const SurfaceState s = surface.state(q);
    ASSERT_GT(s.totalTurning(), 1.0);  // really a large rotation
    const SurfaceProjector projector(s);

    std::mt19937 rng(42);
    std::uniform_real_distribution<double> pressure(-500.0, 1500.0), unit(-1.0, 1.0);
    std::vector<FaceLoad> faces = facesOf(s, 37, 13, +1, 0.0, 0.3);
    for (FaceLoad& f : faces) f.pressure = pressure(rng);
    const GeneralisedForceResult r = generalisedForces(projector, faces);
    EXPECT_EQ(r.diagnostics.outsidePlanform + r.diagnostics.farFromSurface, 0);

    const double h = 1e-4;  // central differences: O(h^2) ~ 1e-10 relative
    for (int trial = 0; trial < 4; ++trial) {
        const Eigen::Vector3d dq(unit(rng), unit(rng), unit(rng));
        const SurfaceState plus = surface.state(q + h * dq), minus = surface.state(q - h * dq);
        double W = 0, scale = 0;
        for (const FaceLoad& f : faces) {
            const MaterialProjection m = projector.project(f.centre);
            const Eigen::Vector3d force = f.pressure * f.areaVector;
            const Eigen::Vector3d velocity = (plus.position(m.x, m.y) - minus.position(m.x, m.y)) / (2 * h);
            W += force.dot(velocity);
            scale += force.norm() * velocity.norm();
        }
        EXPECT_NEAR(r.generalised.dot(dq), W, 1e-9 * scale) << "trial " << trial;
    }
}

TEST(GeneralisedForces, RefinedFaceSetsConvergeAtSecondOrder)
{
    const SurfaceState s = stateOf(SurfaceModel::LargeRotation, equilibrium());
    const SurfaceProjector projector(s);
    const double p = 1000.0;
    Eigen::Vector3d totalRef;
    const Eigen::VectorXd reference = uniformPressureReference(s, p, &totalRef);

    std::vector<Eigen::VectorXd> F;
    std::vector<double> errors;
    for (int n : {1, 2, 4, 8}) {
        const GeneralisedForceResult r = generalisedForces(projector, facesOf(s, 10 * n, 4 * n, +1, p));
        EXPECT_EQ(r.diagnostics.outsidePlanform + r.diagnostics.farFromSurface, 0) << r.report();
        F.push_back(r.generalised);
        errors.push_back(relativeError(r.generalised, reference));
        if (n == 8) {
            EXPECT_LT((r.totalForce - totalRef).norm() / totalRef.norm(), 1e-3);
        }
    }
    for (std::size_t k = 0; k + 2 < F.size(); ++k) {
        const double ratio = (F[k + 1] - F[k]).norm() / (F[k + 2] - F[k + 1]).norm();
        EXPECT_GT(ratio, 3.0) << "differences " << k;
        EXPECT_LT(ratio, 5.5) << "differences " << k;
    }
    for (std::size_t k = 0; k + 1 < errors.size(); ++k) {
        EXPECT_GT(errors[k] / errors[k + 1], 3.0) << "errors " << errors[k] << " " << errors[k + 1];
        EXPECT_LT(errors[k] / errors[k + 1], 5.5);
    }
    EXPECT_LT(errors.back(), 1e-2);
}

TEST(GeneralisedForces, ProjectionRecoversMaterialPointAndNormalOffset)
{
    const SurfaceState s = stateOf(SurfaceModel::LargeRotation, equilibrium());
    const SurfaceProjector projector(s);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> ux(0.0, Lx), uy(-Ly / 2, Ly / 2), ud(-2e-3, 2e-3);
    for (int k = 0; k < 200; ++k) {
        const double x = ux(rng), y = uy(rng), d = ud(rng);
        const SurfaceFrame f = s.frame(x, y);
        const MaterialProjection m = projector.project(f.S + d * f.n);
        EXPECT_NEAR(m.x, x, 1e-10);
        EXPECT_NEAR(m.y, y, 1e-10);
        EXPECT_NEAR(m.distance, std::abs(d), 1e-12);
        EXPECT_EQ(m.planformExcess, 0.0);
    }
}

TEST(GeneralisedForces, OffSurfaceFacesAreCountedAndFollowThePolicy)
{
    const SurfaceState s = stateOf(SurfaceModel::LargeRotation, equilibrium());
    const SurfaceProjector projector(s);
    std::vector<FaceForce> onSurface, offSurface;
    for (int i = 0; i < 10; ++i)
        for (int j = 0; j < 5; ++j) {
            const double x = Lx * (i + 0.5) / 10, y = -Ly / 2 + Ly * (j + 0.5) / 5;
            const SurfaceFrame f = s.frame(x, y);
            onSurface.push_back({f.S, -3.0 * f.n});
        }
    const auto unit = [](const Eigen::Vector3d& v) { return Eigen::Vector3d(v.normalized()); };
    // Three faces 1 cm beyond the tip, in the tangent plane: outside and far.
    for (double y : {-0.05, 0.0, 0.05}) {
        const SurfaceFrame f = s.frame(Lx, y);
        offSurface.push_back({f.S + 0.01 * unit(f.gx), Eigen::Vector3d(0, 0, -2.0)});
    }
    // Two faces 1 cm off the surface along the normal: far, not outside.
    for (double x : {0.1, 0.2}) {
        const SurfaceFrame f = s.frame(x, 0.01);
        offSurface.push_back({f.S + 0.01 * f.n, Eigen::Vector3d(1.0, 0, 0)});
    }
    // One face 1 mm beyond the side rim: outside, not far.
    {
        const SurfaceFrame f = s.frame(0.2, Ly / 2);
        offSurface.push_back({f.S + 1e-3 * unit(f.gy), Eigen::Vector3d(0, 1.0, 0)});
    }
    std::vector<FaceForce> all = onSurface;
    all.insert(all.end(), offSurface.begin(), offSurface.end());

    const GeneralisedForceResult clean = generalisedForces(projector, onSurface);
    EXPECT_EQ(clean.diagnostics.outsidePlanform + clean.diagnostics.farFromSurface, 0);

    ForceMappingOptions include;  // the default
    const GeneralisedForceResult in = generalisedForces(projector, all, include);
    const ForceDiagnostics& d = in.diagnostics;
    EXPECT_EQ(d.faces, 56);
    EXPECT_EQ(d.outsidePlanform, 4);
    EXPECT_EQ(d.farFromSurface, 5);
    EXPECT_EQ(d.excluded, 0);
    EXPECT_EQ(d.included, 56);
    EXPECT_NEAR(d.maxDistance, 0.01, 1e-4);
    EXPECT_NEAR(d.maxPlanformExcess, 0.01, 1e-3);
    EXPECT_GT((in.generalised - clean.generalised).norm(), 1e-3 * clean.generalised.norm());
    EXPECT_NE(in.report().find("WARNING: 4 faces outside the planform, 5 farther"), std::string::npos)
        << in.report();

    ForceMappingOptions exclude;
    exclude.policy = OffSurfacePolicy::Exclude;
    const GeneralisedForceResult out = generalisedForces(projector, all, exclude);
    EXPECT_EQ(out.diagnostics.excluded, 6);
    EXPECT_EQ(out.diagnostics.included, 50);
    EXPECT_LT(relativeError(out.generalised, clean.generalised), 1e-14);
    EXPECT_LT((out.diagnostics.excludedForce - Eigen::Vector3d(2.0, 1.0, -6.0)).norm(), 1e-14);
    EXPECT_LT((out.totalForce - in.totalForce).norm(), 1e-14);  // totalForce counts every face
    EXPECT_NE(out.report().find("excluded"), std::string::npos);

    // A looser distance tolerance no longer flags the normal offsets.
    ForceMappingOptions loose;
    loose.distanceTolerance = 0.02;
    EXPECT_EQ(generalisedForces(projector, all, loose).diagnostics.farFromSurface, 0);
}

TEST(GeneralisedForces, BothSidesOfTheSheetAtEqualPressureCancel)
{
    const SurfaceState s = stateOf(SurfaceModel::LargeRotation, equilibrium());
    const SurfaceProjector projector(s);
    const std::vector<FaceLoad> top = facesOf(s, 23, 9, +1, 800.0), bottom = facesOf(s, 23, 9, -1, 800.0);

    GeneralisedForceAccumulator both(projector);
    both.add(top);
    both.add(bottom);
    const GeneralisedForceResult r = both.result();
    const GeneralisedForceResult one = generalisedForces(projector, top);
    ASSERT_GT(one.generalised.norm(), 0.1);
    EXPECT_LT(r.generalised.norm(), 1e-12 * one.generalised.norm());
    EXPECT_LT(r.totalForce.norm(), 1e-12 * one.totalForce.norm());
    EXPECT_EQ(r.diagnostics.faces, 2 * 2 * 23 * 9);

    // Unequal pressures: only the difference acts.
    std::vector<FaceLoad> lower = bottom;
    for (FaceLoad& f : lower) f.pressure = 300.0;
    GeneralisedForceAccumulator diff(projector);
    diff.add(top);
    diff.add(lower);
    EXPECT_LT(relativeError(diff.result().generalised, one.generalised * (500.0 / 800.0)), 1e-12);
}

TEST(GeneralisedForces, RejectsBadInput)
{
    const SurfaceState s = stateOf(SurfaceModel::LargeRotation, equilibrium());
    const SurfaceProjector projector(s);
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const Eigen::Vector3d c = s.position(0.1, 0.0), a(0, 0, -1e-4);
    EXPECT_THROW(generalisedForces(projector, std::vector<FaceLoad>{{c, a, nan}}), InputError);
    EXPECT_THROW(generalisedForces(projector, std::vector<FaceLoad>{{Eigen::Vector3d(nan, 0, 0), a, 1.0}}),
                 InputError);
    EXPECT_THROW(generalisedForces(projector, std::vector<FaceLoad>{{c, Eigen::Vector3d(0, nan, 0), 1.0}}),
                 InputError);
    EXPECT_THROW(generalisedForces(projector, std::vector<FaceForce>{{c, Eigen::Vector3d(0, 0, nan)}}),
                 InputError);
    EXPECT_THROW(generalisedForces(projector, std::vector<FaceLoad>{}), InputError);
    EXPECT_THROW(GeneralisedForceAccumulator(projector).result(), InputError);
    EXPECT_THROW(projector.project(Eigen::Vector3d(0, nan, 0)), InputError);

    ForceMappingOptions o;
    o.distanceTolerance = 0.0;
    EXPECT_THROW(GeneralisedForceAccumulator(projector, o), InputError);
    o = {};
    o.planformTolerance = -1e-3;
    EXPECT_THROW(GeneralisedForceAccumulator(projector, o), InputError);

    ProjectorOptions po;
    po.mesh.thickness = 1e-3;
    EXPECT_THROW(SurfaceProjector(s, po), InputError);
    po = {};
    po.maxGaussNewtonSteps = -1;
    EXPECT_THROW(SurfaceProjector(s, po), InputError);
    po = {};
    po.mesh.nx = 0;
    EXPECT_THROW(SurfaceProjector(s, po), InputError);
}
