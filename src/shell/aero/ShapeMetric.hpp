// SPDX-License-Identifier: GPL-3.0-or-later
// How far apart two shell shapes are, for the model of the flow's forces c(q).
//
// The model of c(q) (AerodynamicModel) is a Gaussian process whose kernel,
// trust radius and length-scale bounds are distances between shapes. They
// must mean the same shape change whatever the kinematics: with the paper's
// three monomials or with 36 Legendre terms, a tip rotation of 15 degrees
// should be about the same distance. Two metrics:
//
// - coordinateScale: |(q - q') / scale|, scale = ShellEnergyModel::
//   coordinateScale() (the corner slope per unit q_j for a monomial; for a
//   Legendre term the amplitude with the bending energy of a uniform
//   curvature that turns the tip by one radian). Diagonal, so it counts every
//   coordinate's change on its own. With three monomials a unit is about a
//   radian of tip rotation; with 36 Legendre terms a change of the branch's
//   shape moves many coordinates at once and the bending weighting makes the
//   fine ones count heavily: along the curled branch a unit was about 4 deg
//   of tip rotation, against 57 deg with three terms (docs/results.md 5), so
//   a model with a length scale of 0.25 was local to a degree of rotation.
// - surfaceSlope: the RMS change of the surface itself,
//     d^2 = 3 / (Lx Ly) int int ( |grad dw|^2 + dw^2 / Lx^2 ) dx dy,
//   dw = w(q) - w(q'), over the planform 0 <= x <= Lx, |y| <= Ly/2. The flow
//   sees the surface's slopes (and its position): the metric weighs them
//   alike in any basis, and it is the same for two kinematics spanning the
//   same shapes. The factor 3 makes a uniform curvature that turns the tip
//   by one radian (w = x^2 / (2 Lx)) a distance of sqrt(1 + 3/20) = 1.07, as
//   its coordinateScale distance is 1. The dw^2 term keeps a translation (a
//   soft root's coordinate, no slope) at a nonzero distance.
//
// Either metric is a linear map x = T q (T = diag(1/scale), or the Cholesky
// factor of the surfaceSlope Gram matrix): the model's inputs.
#pragma once

#include "model/Kinematics.hpp"
#include "model/ShellParameters.hpp"

#include <Eigen/Core>
#include <string>

namespace snapfoam::shell {

class ShapeMetric {
public:
    /// Diagonal: x_j = q_j / scale_j. Throws InputError for a scale that is
    /// not positive and finite.
    static ShapeMetric coordinateScale(const Eigen::Ref<const Eigen::VectorXd>& scale);
    /// The surface's RMS slope and displacement change (above), exact for
    /// the polynomial terms (Gauss-Legendre of their degree). Throws
    /// InputError when two terms give the same surface (a singular Gram).
    static ShapeMetric surfaceSlope(const Kinematics& kinematics, const Planform& planform);
    /// By name: "coordinateScale" or "surfaceSlope" (InputError otherwise).
    static ShapeMetric named(const std::string& name, const Kinematics& kinematics, const Planform& planform,
                             const Eigen::Ref<const Eigen::VectorXd>& scale);

    /// x = T q.
    Eigen::VectorXd map(const Eigen::Ref<const Eigen::VectorXd>& q) const { return T_ * q; }
    double distance(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& r) const
    {
        return (T_ * (q - r)).norm();
    }
    const Eigen::MatrixXd& matrix() const { return T_; }
    const std::string& name() const { return name_; }
    int size() const { return static_cast<int>(T_.rows()); }

private:
    ShapeMetric(Eigen::MatrixXd T, std::string name) : T_(std::move(T)), name_(std::move(name)) {}
    Eigen::MatrixXd T_;
    std::string name_;
};

}  // namespace snapfoam::shell
