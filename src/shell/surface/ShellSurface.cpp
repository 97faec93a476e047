// SPDX-License-Identifier: GPL-3.0-or-later
#include "surface/ShellSurface.hpp"

#include "core/Error.hpp"
#include "surface/ShellSurfaceMesh.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>

namespace snapfoam::shell {

namespace {

// 8-point Gauss-Legendre rule on [-1, 1] (half of the symmetric nodes). With
// panels turning by at most kMaxPanelTurning the error of the rule on
// (cos theta, sin theta) is below 1e-20 per unit length, so the composite
// rule is limited by round-off only.
constexpr std::array<double, 4> kGaussNodes = {0.1834346424956498, 0.5255324099163290,
                                               0.7966664774136267, 0.9602898564975363};
constexpr std::array<double, 4> kGaussWeights = {0.3626837833783620, 0.3137066458778873,
                                                 0.2223810344533745, 0.1012285362903763};
constexpr double kMaxPanelTurning = 0.5;  // radians
constexpr int kMinPanels = 8;
constexpr int kMaxPanels = 200000;        // only reached by absurd states

// d^m/dx^m d^n/dy^n of term j's part off the centreline, the term minus
// its value at y = 0: the whole term for a monomial with b >= 1, nothing for
// b = 0 (those terms live in the centreline). A y^2 monomial's offset is its
// w_yy y^2/2, the paper's form (equal to the term; same values to round-off
// as before the general offset). A term with Legendre factors may be nonzero
// at y = 0 (P_m(0) != 0 for even m), so its value there is subtracted.
double termOffset(const Kinematics& k, int j, int m, int n, double x, double y)
{
    const PolynomialTerm& t = k.term(j);
    if (!t.monomial()) return k.derivative(j, m, n, x, y) - (n == 0 ? k.derivative(j, m, 0, x, 0.0) : 0.0);
    if (t.yPower == 0) return 0.0;
    if (t.yPower != 2) return k.derivative(j, m, n, x, y);
    const double wyy = k.derivative(j, m, 2, x, y);  // constant in y
    if (n == 0) return wyy * (0.5 * y * y);
    if (n == 1) return wyy * y;
    return n == 2 ? wyy : 0.0;
}

Eigen::Vector3d inPlane(const Eigen::Vector2d& xz) { return {xz[0], 0.0, xz[1]}; }

}  // namespace

// --------------------------------------------------------------------------
// SurfaceState

SurfaceState::SurfaceState(const Kinematics& kinematics, const Planform& planform,
                           SurfaceModel model, const Eigen::VectorXd& q)
    : kinematics_(kinematics), planform_(planform), model_(model), q_(q)
{
    kinematics_.requireDomain(planform_, "shell surface");
    // Panel width from a bound on |w_xx(x, 0)| over [0, Lx] (sum of the
    // terms' bounds), so that no panel turns by more than kMaxPanelTurning.
    double kappaBound = 0.0;
    for (int j = 0; j < kinematics_.size(); ++j)
        kappaBound += std::abs(q_[j]) * kinematics_.centrelineCurvatureBound(j, planform_.Lx);
    const double panels = std::ceil(kappaBound * planform_.Lx / kMaxPanelTurning);
    const int count = static_cast<int>(std::clamp(panels, double(kMinPanels), double(kMaxPanels)));
    panelWidth_ = planform_.Lx / count;
    if (model_ != SurfaceModel::LargeRotation) return;

    // Cumulative centreline integrals at the panel ends x_k = k h.
    const int n = kinematics_.size();
    pNodes_.assign(static_cast<std::size_t>(count) + 1, Eigen::Vector2d::Zero());
    dpNodes_.assign(static_cast<std::size_t>(count) + 1, Eigen::Matrix2Xd::Zero(2, n));
    for (int k = 0; k < count; ++k) {
        Eigen::Vector2d p;
        Eigen::Matrix2Xd dp(2, n);
        integrate(k * panelWidth_, (k + 1) * panelWidth_, p, &dp);
        pNodes_[k + 1] = pNodes_[k] + p;
        dpNodes_[k + 1] = dpNodes_[k] + dp;
    }
}

double SurfaceState::wDerivative(int m, int n, double x, double y) const
{
    double r = 0.0;
    for (int j = 0; j < kinematics_.size(); ++j)
        r += q_[j] * kinematics_.derivative(j, m, n, x, y);
    return r;
}

double SurfaceState::offset(int m, int n, double x, double y) const
{
    double r = 0.0;
    for (int j = 0; j < kinematics_.size(); ++j)
        r += q_[j] * termOffset(kinematics_, j, m, n, x, y);
    return r;
}

// theta = w_x(0, 0) + int_0^x w_xx(s, 0) ds = w_x(x, 0): the angle is exact,
// no quadrature needed. The perfect clamp makes w_x(0, 0) = 0; a compliant
// support's phi x adds phi to theta everywhere, so the large-rotation
// surface turns rigidly by phi about the y axis (the root line x = 0).
double SurfaceState::theta(double x) const { return wDerivative(1, 0, x, 0.0); }

double SurfaceState::centrelineCurvature(double x) const { return wDerivative(2, 0, x, 0.0); }

Eigen::VectorXd SurfaceState::dThetaDq(double x) const
{
    Eigen::VectorXd d(kinematics_.size());
    for (int j = 0; j < kinematics_.size(); ++j)
        d[j] = kinematics_.derivative(j, 1, 0, x, 0.0);
    return d;
}

double SurfaceState::totalTurning() const
{
    // |w_xx| has kinks where w_xx changes sign; the panels are fine enough
    // for the grading this serves (it is not used in any derivative).
    double total = 0.0;
    const int count = static_cast<int>(std::round(planform_.Lx / panelWidth_));
    for (int k = 0; k < count; ++k) {
        const double mid = (k + 0.5) * panelWidth_, half = 0.5 * panelWidth_;
        for (std::size_t i = 0; i < kGaussNodes.size(); ++i)
            for (double sign : {-1.0, 1.0})
                total += kGaussWeights[i] * half
                         * std::abs(centrelineCurvature(mid + sign * half * kGaussNodes[i]));
    }
    return total;
}

void SurfaceState::integrate(double a, double b, Eigen::Vector2d& p, Eigen::Matrix2Xd* dp) const
{
    p.setZero();
    if (dp) dp->setZero(2, kinematics_.size());
    // Sub-panels no wider than the cached panels (the tolerance avoids a
    // spurious extra sub-panel from round-off in b - a).
    const int m = std::max(1, static_cast<int>(std::ceil(std::abs(b - a) / panelWidth_ - 1e-9)));
    const double width = (b - a) / m;
    for (int s = 0; s < m; ++s) {
        const double mid = a + (s + 0.5) * width, half = 0.5 * width;
        for (std::size_t i = 0; i < kGaussNodes.size(); ++i) {
            for (double sign : {-1.0, 1.0}) {
                const double xs = mid + sign * half * kGaussNodes[i];
                const double wgt = kGaussWeights[i] * half;
                const double th = theta(xs), c = std::cos(th), sn = std::sin(th);
                p += wgt * Eigen::Vector2d(c, sn);
                // d/dq_j (cos, sin) theta = (-sin, cos) theta dtheta/dq_j
                if (dp) dp->noalias() += wgt * Eigen::Vector2d(-sn, c) * dThetaDq(xs).transpose();
            }
        }
    }
}

void SurfaceState::centrelineIntegrals(double x, Eigen::Vector2d& p, Eigen::Matrix2Xd* dp) const
{
    SNAPFOAM_ASSERT(std::isfinite(x), "non-finite material coordinate");
    const int last = panelCount();
    const int k = static_cast<int>(std::clamp(std::floor(x / panelWidth_), 0.0, double(last)));
    integrate(k * panelWidth_, x, p, dp);
    p += pNodes_[static_cast<std::size_t>(k)];
    if (dp) *dp += dpNodes_[static_cast<std::size_t>(k)];
}

Eigen::Vector3d SurfaceState::centreline(double x) const
{
    if (model_ == SurfaceModel::Shallow) return {x, 0.0, wDerivative(0, 0, x, 0.0)};
    Eigen::Vector2d p;
    centrelineIntegrals(x, p, nullptr);
    // A root that moves (an imperfect clamp's x^0 y^0 term) lifts the whole
    // centreline by w(0, 0); zero with the perfect clamp.
    return inPlane(p) + Eigen::Vector3d(0.0, 0.0, wDerivative(0, 0, 0.0, 0.0));
}

Eigen::Vector3d SurfaceState::position(double x, double y) const
{
    if (model_ == SurfaceModel::Shallow) return {x, y, wDerivative(0, 0, x, y)};
    const double th = theta(x);
    const Eigen::Vector3d m(-std::sin(th), 0.0, std::cos(th));  // centreline normal
    const double lift = offset(0, 0, x, y);  // w(x, y) - w(x, 0)
    return centreline(x) + Eigen::Vector3d(0.0, y, 0.0) + lift * m;
}

SurfaceFrame SurfaceState::frame(double x, double y) const
{
    SurfaceFrame f;
    f.S = position(x, y);
    if (model_ == SurfaceModel::Shallow) {
        f.gx = {1.0, 0.0, wDerivative(1, 0, x, y)};
        f.gy = {0.0, 1.0, wDerivative(0, 1, x, y)};
    } else {
        // t = dp/dx, m = t rotated by +90 deg, dm/dx = -theta' t.
        const double th = theta(x), kappa = centrelineCurvature(x);
        const Eigen::Vector3d t(std::cos(th), 0.0, std::sin(th));
        const Eigen::Vector3d m(-std::sin(th), 0.0, std::cos(th));
        // The offset o = w(x, y) - w(x, 0) along m: g_x = t + o_x m - o kappa t,
        // g_y = e_y + o_y m.
        f.gx = t + offset(1, 0, x, y) * m - offset(0, 0, x, y) * kappa * t;
        f.gy = Eigen::Vector3d(0.0, 1.0, 0.0) + offset(0, 1, x, y) * m;
    }
    const Eigen::Vector3d c = f.gx.cross(f.gy);
    const double norm = c.norm();
    if (!(norm > 1e-12 * f.gx.norm() * f.gy.norm()))
        throw InputError("shell surface is degenerate (parallel tangents) at x = "
                         + std::to_string(x) + ", y = " + std::to_string(y));
    f.n = c / norm;
    return f;
}

Eigen::Matrix3Xd SurfaceState::virtualDisplacements(double x, double y) const
{
    const int n = kinematics_.size();
    Eigen::Matrix3Xd d = Eigen::Matrix3Xd::Zero(3, n);
    if (model_ == SurfaceModel::Shallow) {
        d.row(2) = kinematics_.dwdq(x, y).transpose();
        return d;
    }
    Eigen::Vector2d p;
    Eigen::Matrix2Xd dp(2, n);
    centrelineIntegrals(x, p, &dp);
    const double th = theta(x);
    const Eigen::Vector3d t(std::cos(th), 0.0, std::sin(th));
    const Eigen::Vector3d m(-std::sin(th), 0.0, std::cos(th));
    const double o = offset(0, 0, x, y);
    const Eigen::VectorXd dTheta = dThetaDq(x);
    for (int j = 0; j < n; ++j) {
        const double oj = termOffset(kinematics_, j, 0, 0, x, y);  // d o / dq_j
        d.col(j) = inPlane(dp.col(j)) + oj * m - o * dTheta[j] * t;
        d(2, j) += kinematics_.derivative(j, 0, 0, 0.0, 0.0);  // w_j(0, 0): root lift
    }
    return d;
}

SurfaceCurvatures SurfaceState::curvatures(double x, double y) const
{
    return {wDerivative(2, 0, x, y), wDerivative(0, 2, x, y), wDerivative(1, 1, x, y)};
}

// --------------------------------------------------------------------------
// ShellSurface

ShellSurface::ShellSurface(const Kinematics& kinematics, const Planform& planform,
                           SurfaceModel model)
    : kinematics_(kinematics), planform_(planform), model_(model)
{
    requirePositive(planform_.Lx, "planform Lx");
    requirePositive(planform_.Ly, "planform Ly");
}

SurfaceState ShellSurface::state(const Eigen::Ref<const Eigen::VectorXd>& q) const
{
    if (q.size() != kinematics_.size())
        throw InputError("shell surface: q has " + std::to_string(q.size())
                         + " coordinates, the kinematics has " + std::to_string(kinematics_.size()));
    for (int j = 0; j < q.size(); ++j) requireFinite(q[j], "q[" + kinematics_.term(j).name + "]");
    return SurfaceState(kinematics_, planform_, model_, q);
}

Eigen::Vector3d ShellSurface::position(const Eigen::Ref<const Eigen::VectorXd>& q, double x,
                                       double y) const
{
    return state(q).position(x, y);
}

SurfaceFrame ShellSurface::frame(const Eigen::Ref<const Eigen::VectorXd>& q, double x,
                                 double y) const
{
    return state(q).frame(x, y);
}

Eigen::Matrix3Xd ShellSurface::virtualDisplacements(const Eigen::Ref<const Eigen::VectorXd>& q,
                                                    double x, double y) const
{
    return state(q).virtualDisplacements(x, y);
}

std::optional<std::string> ShellSurface::findSelfIntersection(
    const Eigen::Ref<const Eigen::VectorXd>& q, int gridNx, int gridNy) const
{
    ShellMeshOptions options;
    options.nx = gridNx;
    options.ny = gridNy;
    options.thickness = 0.0;  // the mid-surface sheet itself
    return findMeshSelfIntersection(buildShellMesh(state(q), options));
}

}  // namespace snapfoam::shell
