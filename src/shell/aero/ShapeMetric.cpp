// SPDX-License-Identifier: GPL-3.0-or-later
#include "aero/ShapeMetric.hpp"

#include "core/Error.hpp"
#include "numerics/GaussLegendre.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

namespace snapfoam::shell {

ShapeMetric ShapeMetric::coordinateScale(const Eigen::Ref<const Eigen::VectorXd>& scale)
{
    if (scale.size() == 0) throw InputError("shape metric: the coordinate scale is empty");
    for (Eigen::Index j = 0; j < scale.size(); ++j)
        requirePositive(scale[j], "shape metric: coordinateScale[" + std::to_string(j) + "]");
    return ShapeMetric(Eigen::MatrixXd(scale.cwiseInverse().asDiagonal()), "coordinateScale");
}

ShapeMetric ShapeMetric::surfaceSlope(const Kinematics& kinematics, const Planform& planform)
{
    requirePositive(planform.Lx, "shape metric: planform Lx");
    requirePositive(planform.Ly, "shape metric: planform Ly");
    const int n = kinematics.size();
    if (n == 0) throw InputError("shape metric: the kinematics has no terms");
    int degree = 0;
    for (const auto& t : kinematics.terms()) degree = std::max({degree, t.xDegree(), t.yDegree()});
    // Products of two terms (or their first derivatives): degree <= 2 degree,
    // exact with degree + 1 points.
    const int points = degree + 2;
    const QuadratureRule rx = gaussLegendre(points, 0.0, planform.Lx);
    const QuadratureRule ry = gaussLegendre(points, -0.5 * planform.Ly, 0.5 * planform.Ly);
    const double Lx = planform.Lx, norm = 3.0 / (planform.Lx * planform.Ly);
    Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n, n);
    Eigen::VectorXd w(n), wx(n), wy(n);
    for (std::size_t a = 0; a < rx.points.size(); ++a)
        for (std::size_t b = 0; b < ry.points.size(); ++b) {
            for (int j = 0; j < n; ++j) {
                const TermDerivatives d = kinematics.termAt(j, rx.points[a], ry.points[b]);
                w[j] = d.w / Lx;
                wx[j] = d.wx;
                wy[j] = d.wy;
            }
            const double weight = norm * rx.weights[a] * ry.weights[b];
            M.noalias() += weight * (wx * wx.transpose() + wy * wy.transpose() + w * w.transpose());
        }
    // T with T^T T = M: the upper factor of M = L L^T is L^T.
    const Eigen::LLT<Eigen::MatrixXd> llt(M);
    const double smallest = M.diagonal().minCoeff(), largest = M.diagonal().maxCoeff();
    if (llt.info() != Eigen::Success || !(smallest > 1e-14 * largest))
        throw InputError("shape metric surfaceSlope: the kinematics' terms are not independent surfaces "
                         "(the Gram matrix of their slopes is singular)");
    Eigen::MatrixXd T = llt.matrixU();
    // An ill-conditioned Gram (nearly dependent terms) would make the factor
    // meaningless: check that it reproduces M.
    if (!((T.transpose() * T - M).norm() <= 1e-8 * M.norm()))
        throw InputError("shape metric surfaceSlope: the Gram matrix of the terms' slopes is too ill-conditioned "
                         "to factor");
    return ShapeMetric(std::move(T), "surfaceSlope");
}

ShapeMetric ShapeMetric::named(const std::string& name, const Kinematics& kinematics, const Planform& planform,
                               const Eigen::Ref<const Eigen::VectorXd>& scale)
{
    if (name == "coordinateScale") return coordinateScale(scale);
    if (name == "surfaceSlope") return surfaceSlope(kinematics, planform);
    throw InputError("shape metric '" + name + "' is not known (coordinateScale or surfaceSlope)");
}

}  // namespace snapfoam::shell
