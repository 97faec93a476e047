// SPDX-License-Identifier: GPL-3.0-or-later
// Geometry, natural shape and stiffness of the shell, validated on construction.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace snapfoam::shell {

/// Rectangular planform 0 <= x <= Lx, -Ly/2 <= y <= Ly/2; clamp at x = 0.
struct Planform {
    double Lx = 0.33;
    double Ly = 0.15;
};

/// Natural (stress-free) shape w0 = y^2/2 (h1 + (h2 - h1) x/Lx).
struct NaturalShape {
    double h1 = 1.0 / 0.064;
    double h2 = 0.0;
};

/// Membrane stiffness A and bending stiffness D (B = 0), CLT convention:
/// N = A (e_x, e_y, gamma_xy), M = D (k_x, k_y, 2 k_xy).
struct Stiffness {
    Eigen::Matrix3d A = Eigen::Matrix3d::Identity();
    Eigen::Matrix3d D = Eigen::Matrix3d::Identity();

    /// The paper's form A/A11 = D/D11 = [[1, nu, 0], [nu, beta, 0], [0, 0, gamma]].
    static Stiffness fromNormalised(double A11, double D11, double nu, double beta, double gamma);
};

/// Elastic constants of one unidirectional ply (fibre direction 1).
struct PlyProperties {
    double E1 = 0, E2 = 0, G12 = 0, nu12 = 0;
};

/// Laminate stiffness by classical lamination theory.
struct Laminate {
    Eigen::Matrix3d A, B, D;
    double thickness = 0;
};

/// A, B, D of a stack (angles in degrees, listed from the bottom face up).
/// Throws InputError for non-physical ply constants or an empty stack.
Laminate laminateStiffness(const PlyProperties& ply, double plyThickness,
                           const std::vector<double>& anglesDegrees);

/// A, D of the stack; throws InputError when B is not negligible, since the
/// reduced model assumes B = 0.
Stiffness stiffnessFromLaminate(const PlyProperties& ply, double plyThickness,
                                const std::vector<double>& anglesDegrees);

struct ShellParameters {
    Planform planform;
    NaturalShape natural;
    Stiffness stiffness = Stiffness::fromNormalised(4.59e7, 3.82, 0.851, 1.0, 0.858);

    /// Throws InputError naming the first invalid entry: sizes must be
    /// positive, numbers finite, A and D symmetric positive definite.
    void validate() const;

    /// The aileron of the paper (the defaults above).
    static ShellParameters paper() { return {}; }
};

}  // namespace snapfoam::shell
