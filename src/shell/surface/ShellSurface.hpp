// SPDX-License-Identifier: GPL-3.0-or-later
// Mid-surface S(x, y) of the shell for a state q, in two models (paper,
// appendix "Reconstruction of the surface"):
//
//  * Shallow:       S = (x, y, w(x, y)); valid near the natural shape.
//  * LargeRotation: shallow only in the curvatures. The centreline angle is
//    theta(x) = int_0^x w_xx(s, 0) ds, the (inextensible, s = x) centreline
//    p(x) = int_0^x (cos theta, 0, sin theta) ds, and
//    S = p(x) + (0, y, 0) + o(x, y) (-sin theta, 0, cos theta), with the
//    offset o(x, y) = w(x, y) - w(x, 0) laid along the centreline normal.
//    This stays a valid surface when the shell curls by more than 90 degrees.
//
// For the paper's ansatz (y-powers 0 and 2) o = w_yy y^2/2, the paper's
// formula. Written as w_yy y^2/2 it reproduces the shallow surface to first
// order in q only for y-powers 0 and 2: a term odd in y (twist, w_yy = 0)
// would vanish and a y^4 term would count 6 times. With o every term
// x^a y^b enters with its own shape, so S = (x, y, w) + O(q^2) for any
// kinematics the energy accepts (test ShellSurface.LargeRotationTendsTo-
// ShallowForSmallStates).
//
// Root restraints (Kinematics.hpp): theta(x) = w_x(x, 0) includes the slope
// at the root, so a compliant support's phi x turns the large-rotation
// surface rigidly by phi about the y axis, and the shallow one gains phi x.
// An imperfect clamp's root curvature qc y^2/2 and slope qs x y^2/2 (y-power
// 2) enter through w_yy like the paper's q4; a root translation (x^0 y^0)
// lifts the centreline by w(0, 0).
//
// Positions, tangents and the virtual displacements dS/dq_j are analytic
// except for the centreline integrals, which use composite Gauss-Legendre
// quadrature with panels bounded in turning angle (error ~1e-15 of the
// length; checked against the circular arc of a pure-q1 state).
#pragma once

#include "model/Kinematics.hpp"
#include "model/ShellParameters.hpp"

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

namespace snapfoam::shell {

enum class SurfaceModel { Shallow, LargeRotation };

/// Position, covariant tangents g_x = dS/dx, g_y = dS/dy and unit normal
/// n = g_x x g_y / |g_x x g_y| at one material point.
struct SurfaceFrame {
    Eigen::Vector3d S, gx, gy, n;
};

/// Curvatures of the polynomial w at a material point (the model's strains).
struct SurfaceCurvatures {
    double wxx, wyy, wxy;
};

/// The surface for one fixed state q, with the centreline integrals cached
/// on a grid of panels over [0, Lx]: use it to evaluate many points.
/// Points outside the planform are allowed (finite differences at the rim);
/// the quadrature there uses the same panel width.
class SurfaceState {
public:
    const Eigen::VectorXd& q() const { return q_; }
    SurfaceModel model() const { return model_; }
    const Kinematics& kinematics() const { return kinematics_; }
    const Planform& planform() const { return planform_; }

    /// Centreline angle theta(x) = w_x(x, 0) (exact polynomial).
    double theta(double x) const;
    /// Centreline curvature d theta / dx = w_xx(x, 0).
    double centrelineCurvature(double x) const;
    /// Total turning int_0^Lx |w_xx(s, 0)| ds (quadrature).
    double totalTurning() const;

    /// Centreline p(x) (LargeRotation) or (x, 0, w(x, 0)) (Shallow).
    Eigen::Vector3d centreline(double x) const;
    Eigen::Vector3d position(double x, double y) const;
    /// Throws InputError where the tangents are parallel (degenerate state).
    SurfaceFrame frame(double x, double y) const;
    /// 3 x N matrix; column j is dS/dq_j at (x, y) (the virtual displacement).
    Eigen::Matrix3Xd virtualDisplacements(double x, double y) const;
    SurfaceCurvatures curvatures(double x, double y) const;

    int panelCount() const { return static_cast<int>(pNodes_.size()) - 1; }

private:
    friend class ShellSurface;
    SurfaceState(const Kinematics& kinematics, const Planform& planform, SurfaceModel model,
                 const Eigen::VectorXd& q);

    // d theta / d q_j at x (zero for terms that vanish on y = 0).
    Eigen::VectorXd dThetaDq(double x) const;
    // Integral of (cos, sin) theta and of (-sin, cos) theta dtheta/dq over
    // [a, b], in the (x, z) plane; the y components are identically zero.
    void integrate(double a, double b, Eigen::Vector2d& p, Eigen::Matrix2Xd* dp) const;
    // Cached integrals from 0 to x (start at the nearest node below x).
    void centrelineIntegrals(double x, Eigen::Vector2d& p, Eigen::Matrix2Xd* dp) const;
    // d^m/dx^m d^n/dy^n of w for this q.
    double wDerivative(int m, int n, double x, double y) const;
    // d^m/dx^m d^n/dy^n of the offset o = w(x, y) - w(x, 0) for this q.
    double offset(int m, int n, double x, double y) const;

    Kinematics kinematics_;
    Planform planform_;
    SurfaceModel model_;
    Eigen::VectorXd q_;
    double panelWidth_ = 0;
    std::vector<Eigen::Vector2d> pNodes_;    // p(x_k), (x, z) components
    std::vector<Eigen::Matrix2Xd> dpNodes_;  // dp/dq(x_k), (x, z) rows
};

class ShellSurface {
public:
    /// Throws InputError for a non-positive or non-finite planform.
    ShellSurface(const Kinematics& kinematics, const Planform& planform, SurfaceModel model);

    const Kinematics& kinematics() const { return kinematics_; }
    const Planform& planform() const { return planform_; }
    SurfaceModel model() const { return model_; }

    /// Precompute the centreline for q. Throws InputError for a wrong size
    /// or a non-finite entry of q.
    SurfaceState state(const Eigen::Ref<const Eigen::VectorXd>& q) const;

    // One-point conveniences (each builds a SurfaceState: use state() for many points).
    Eigen::Vector3d position(const Eigen::Ref<const Eigen::VectorXd>& q, double x, double y) const;
    SurfaceFrame frame(const Eigen::Ref<const Eigen::VectorXd>& q, double x, double y) const;
    Eigen::Matrix3Xd virtualDisplacements(const Eigen::Ref<const Eigen::VectorXd>& q, double x,
                                          double y) const;

    /// Triangulates the sheet on an nx x ny cell grid (curvature-graded in x)
    /// and reports a self-intersection (with the material points of one
    /// intersecting pair), or nullopt for a valid surface.
    /// Throws InputError for non-positive grid sizes.
    std::optional<std::string> findSelfIntersection(const Eigen::Ref<const Eigen::VectorXd>& q,
                                                    int gridNx, int gridNy) const;

private:
    Kinematics kinematics_;
    Planform planform_;
    SurfaceModel model_;
};

}  // namespace snapfoam::shell
