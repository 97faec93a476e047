// SPDX-License-Identifier: GPL-3.0-or-later
#include "model/ShellParameters.hpp"

#include "core/Error.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <string>

namespace snapfoam::shell {

namespace {

void requireSymmetricPositiveDefinite(const Eigen::Matrix3d& M, const std::string& name)
{
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
            requireFinite(M(i, j), name + "(" + std::to_string(i) + "," + std::to_string(j) + ")");
    const double scale = M.cwiseAbs().maxCoeff();
    if ((M - M.transpose()).cwiseAbs().maxCoeff() > 1e-12 * scale)
        throw InputError(name + " must be symmetric");
    const double smallest = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(M).eigenvalues()[0];
    if (!(smallest > 1e-12 * scale))
        throw InputError(name + " must be positive definite (smallest eigenvalue "
                         + std::to_string(smallest) + ")");
}

}  // namespace

Stiffness Stiffness::fromNormalised(double A11, double D11, double nu, double beta, double gamma)
{
    requirePositive(A11, "A11");
    requirePositive(D11, "D11");
    requireFinite(nu, "nu");
    requirePositive(beta, "beta");
    requirePositive(gamma, "gamma");
    Eigen::Matrix3d shape;
    shape << 1, nu, 0, nu, beta, 0, 0, 0, gamma;
    if (!(beta - nu * nu > 0))
        throw InputError("nu and beta give a stiffness that is not positive definite "
                         "(need beta > nu^2, got nu = " + std::to_string(nu)
                         + ", beta = " + std::to_string(beta) + ")");
    Stiffness s;
    s.A = A11 * shape;
    s.D = D11 * shape;
    return s;
}

Laminate laminateStiffness(const PlyProperties& ply, double plyThickness,
                           const std::vector<double>& anglesDegrees)
{
    requirePositive(ply.E1, "ply E1");
    requirePositive(ply.E2, "ply E2");
    requirePositive(ply.G12, "ply G12");
    requireFinite(ply.nu12, "ply nu12");
    requirePositive(plyThickness, "ply thickness");
    if (anglesDegrees.empty()) throw InputError("stacking sequence is empty");
    const double nu21 = ply.nu12 * ply.E2 / ply.E1;
    if (!(1.0 - ply.nu12 * nu21 > 0))
        throw InputError("ply constants are not positive definite (nu12^2 E2/E1 >= 1)");

    // Reduced stiffness of the ply in its own axes (engineering shear).
    const double den = 1.0 - ply.nu12 * nu21;
    const double Q11 = ply.E1 / den, Q22 = ply.E2 / den, Q12 = ply.nu12 * ply.E2 / den,
                 Q66 = ply.G12;

    Laminate lam;
    lam.A.setZero();
    lam.B.setZero();
    lam.D.setZero();
    const int n = static_cast<int>(anglesDegrees.size());
    lam.thickness = n * plyThickness;
    for (int k = 0; k < n; ++k) {
        const double theta = anglesDegrees[static_cast<std::size_t>(k)];
        requireFinite(theta, "ply angle " + std::to_string(k + 1));
        const double t = theta * M_PI / 180.0;
        const double m = std::cos(t), s = std::sin(t);
        const double m2 = m * m, s2 = s * s;
        // Rotated reduced stiffness (standard CLT transformation).
        Eigen::Matrix3d Qb;
        const double q11 = Q11 * m2 * m2 + 2 * (Q12 + 2 * Q66) * m2 * s2 + Q22 * s2 * s2;
        const double q22 = Q11 * s2 * s2 + 2 * (Q12 + 2 * Q66) * m2 * s2 + Q22 * m2 * m2;
        const double q12 = (Q11 + Q22 - 4 * Q66) * m2 * s2 + Q12 * (m2 * m2 + s2 * s2);
        const double q66 = (Q11 + Q22 - 2 * Q12 - 2 * Q66) * m2 * s2 + Q66 * (m2 * m2 + s2 * s2);
        const double q16 = (Q11 - Q12 - 2 * Q66) * m2 * m * s + (Q12 - Q22 + 2 * Q66) * m * s2 * s;
        const double q26 = (Q11 - Q12 - 2 * Q66) * m * s2 * s + (Q12 - Q22 + 2 * Q66) * m2 * m * s;
        Qb << q11, q12, q16, q12, q22, q26, q16, q26, q66;
        const double z0 = -0.5 * lam.thickness + k * plyThickness;
        const double z1 = z0 + plyThickness;
        lam.A += Qb * (z1 - z0);
        lam.B += Qb * (z1 * z1 - z0 * z0) / 2.0;
        lam.D += Qb * (z1 * z1 * z1 - z0 * z0 * z0) / 3.0;
    }
    return lam;
}

Stiffness stiffnessFromLaminate(const PlyProperties& ply, double plyThickness,
                                const std::vector<double>& anglesDegrees)
{
    const Laminate lam = laminateStiffness(ply, plyThickness, anglesDegrees);
    // B is compared with the natural scale A t of a membrane-bending coupling.
    const double scale = lam.A.cwiseAbs().maxCoeff() * lam.thickness;
    if (lam.B.cwiseAbs().maxCoeff() > 1e-9 * scale)
        throw InputError("laminate is not balanced through the thickness: B != 0 (largest |B_ij| = "
                         + std::to_string(lam.B.cwiseAbs().maxCoeff())
                         + " N), which the reduced model does not support");
    Stiffness s;
    s.A = lam.A;
    s.D = lam.D;
    return s;
}

void ShellParameters::validate() const
{
    requirePositive(planform.Lx, "Lx");
    requirePositive(planform.Ly, "Ly");
    requireFinite(natural.h1, "h1");
    requireFinite(natural.h2, "h2");
    requireSymmetricPositiveDefinite(stiffness.A, "A");
    requireSymmetricPositiveDefinite(stiffness.D, "D");
}

}  // namespace snapfoam::shell
