// SPDX-License-Identifier: GPL-3.0-or-later
// Polynomial kinematics of the clamped shell: w(x, y) = sum_j q_j c_j x^a_j y^b_j,
// each term optionally times Legendre polynomials of the planform's scaled
// coordinates, P_n(2x/Lx - 1) P_m(2y/Ly) (the shifted Legendre polynomial in x).
//
// Why the Legendre factors: the monomials x^2, x^3, ..., x^9 on [0, Lx] are
// nearly linearly dependent, so past about nine terms in x the energy's
// Hessian in monomial coordinates is too ill-conditioned for the solvers
// (docs/model.md section 7). x^2 P_n(2x/Lx - 1) spans the same functions with
// a well-conditioned Hessian, and the factors are evaluated by the Legendre
// recurrence (no expansion into monomials, whose alternating coefficients
// would cost digits).
//
// The number of coordinates is a run-time parameter: the paper's three-term
// ansatz is the default, richer ansaetze are lists of more terms. With the
// perfect (rigid) clamp every term respects w = w_x = 0 at x = 0, i.e.
// a_j >= 2. Two switches relax the root (RootRestraints, docs/model.md):
//
//  * compliant support: the clamp's plates turn rigidly by phi about the y
//    axis against a rotational spring k_phi (N m/rad): the term phi x
//    (monomial x^1 y^0), a rigid rotation of the whole shell, whose spring
//    energy is 1/2 k_phi phi^2 (the shell's own energy does not see it:
//    w_xx = w_yy = w_xy = 0 for phi x);
//  * imperfect clamp: the root line x = 0 rests on an elastic foundation
//    (the Styrofoam between shell and plates) instead of being held rigidly:
//    1/2 k_w int w(0, y)^2 dy (rootDisplacementStiffness k_w, N/m per m of
//    root, i.e. Pa) and 1/2 k_s int (w_x(0, y) - phi)^2 dy (rootSlopeStiffness
//    k_s, N m/rad per m of root, i.e. N/rad), the slope measured from the
//    plates (which turn by phi with a compliant support).
//
// A term with a < 2 is accepted only when the switch that restrains it is on
// (a = 0: k_w; a = 1: k_s, or the support coordinate x^1 y^0 with k_phi), so
// that the energy is never singular.
#pragma once

#include "model/ShellParameters.hpp"

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

namespace snapfoam::shell {

/// One term c x^a y^b P_n(2x/Lx - 1) P_m(2y/Ly) of the transverse
/// displacement (n = m = 0: the monomial c x^a y^b).
struct PolynomialTerm {
    std::string name;   ///< label of its coordinate, e.g. "q1"
    int xPower = 0;     ///< a
    int yPower = 0;     ///< b
    double coefficient = 1.0;  ///< c (the paper's 1/2, 1/6, ...)
    int xLegendre = 0;  ///< n: degree of the Legendre factor in x (0: none)
    int yLegendre = 0;  ///< m: degree of the Legendre factor in y (0: none)

    bool monomial() const { return xLegendre == 0 && yLegendre == 0; }
    int xDegree() const { return xPower + xLegendre; }  ///< polynomial degree in x
    int yDegree() const { return yPower + yLegendre; }  ///< polynomial degree in y
    /// Odd in y (a twist): y^b P_m(eta) has the parity of b + m.
    bool oddInY() const { return (yPower + yLegendre) % 2 == 1; }
    /// The same function up to its coefficient (the same powers and degrees).
    bool sameShape(const PolynomialTerm& o) const
    {
        return xPower == o.xPower && yPower == o.yPower && xLegendre == o.xLegendre && yLegendre == o.yLegendre;
    }
    /// "x^a y^b" with " P_n(2x/Lx-1)" and " P_m(2y/Ly)" where present.
    std::string describe() const;
};

/// Values of one term and of its derivatives at a point.
struct TermDerivatives {
    double w, wx, wy, wxx, wyy, wxy;
};

/// The compliance of the root (all absent: the perfect clamp of the paper).
struct RootRestraints {
    /// k_phi (N m/rad): the support turns rigidly about the y axis, the
    /// coordinate of the term x^1 y^0 (named "phi" when added by withRoot).
    std::optional<double> supportRotationalStiffness;
    /// k_w (N/m per m of root = Pa): elastic foundation under w(0, y).
    std::optional<double> rootDisplacementStiffness;
    /// k_s (N m/rad per m of root = N/rad): elastic foundation under the root
    /// slope w_x(0, y) measured from the (possibly turned) plates.
    std::optional<double> rootSlopeStiffness;

    bool perfect() const
    {
        return !supportRotationalStiffness && !rootDisplacementStiffness && !rootSlopeStiffness;
    }
    /// Throws InputError naming the entry for a given value that is not
    /// finite and strictly positive.
    void validate() const;
};

class Kinematics {
public:
    /// Throws InputError for an empty list, a term violating the clamp (a < 2
    /// without the restraint that holds it), a repeated monomial or name, a
    /// non-finite/zero coefficient, invalid restraints, a support
    /// stiffness without its term x^1 y^0, a Legendre factor without the
    /// planform that scales it (`legendreDomain`) or on a term that is not
    /// clamped (a < 2), or terms that are linearly dependent (the first term
    /// that is a combination of those before it is named).
    explicit Kinematics(std::vector<PolynomialTerm> terms, RootRestraints restraints = {},
                        std::optional<Planform> legendreDomain = {});

    /// The paper's clamped ansatz: q1 x^2/2 + q3 x^3/6 + q4 x^2 y^2/2.
    static Kinematics paperAnsatz();

    /// The terms with those the switches of `restraints` add, in this order:
    /// phi x (support rotation, rad) with a support stiffness; qc y^2/2 (root
    /// transverse curvature, 1/m, uniform in x) with a root displacement
    /// stiffness; qs x y^2/2 (root slope varying across the span, 1/m^2) with
    /// a root slope stiffness. The uniform part of the root slope is not added
    /// by the clamp: it is the support's rotation.
    static Kinematics withRoot(std::vector<PolynomialTerm> terms, const RootRestraints& restraints,
                               std::optional<Planform> legendreDomain = {});

    /// The planform whose Lx, Ly scale the Legendre factors (absent when no
    /// term has one). A model or surface on another planform is refused.
    const std::optional<Planform>& legendreDomain() const { return legendreDomain_; }
    /// Throws InputError when a term has a Legendre factor and `planform` is
    /// not the one the factors are scaled by (`user` names the caller).
    void requireDomain(const Planform& planform, const std::string& user) const;

    const RootRestraints& restraints() const { return restraints_; }
    /// Index of the support rotation phi (the term x^1 y^0 with a support
    /// stiffness), -1 for a rigid support.
    int supportIndex() const { return supportIndex_; }
    /// Rotation of the support, in rad, per unit q of the support coordinate
    /// (its coefficient c: w = q c x).
    double supportRotationPerUnit() const;

    int size() const { return static_cast<int>(terms_.size()); }
    const PolynomialTerm& term(int j) const;
    const std::vector<PolynomialTerm>& terms() const { return terms_; }
    int indexOf(const std::string& name) const;  ///< -1 when absent

    /// Term j (q_j = 1, others 0) and its derivatives at (x, y).
    TermDerivatives termAt(int j, double x, double y) const;
    /// d^m/dx^m d^n/dy^n of term j at (x, y): any order for a monomial (zero
    /// once a derivative exhausts a power), m, n <= 2 with Legendre factors.
    double derivative(int j, int m, int n, double x, double y) const;
    /// An upper bound of |d^2/dx^2 term j| along the centreline y = 0 over
    /// 0 <= x <= Lx (monomials: the value at Lx; Legendre factors: from
    /// |P| <= 1, |P'| <= n(n+1)/2, |P''| <= (n-1)n(n+1)(n+2)/8 on [-1, 1]).
    double centrelineCurvatureBound(int j, double Lx) const;

    double w(const Eigen::Ref<const Eigen::VectorXd>& q, double x, double y) const;
    /// d w / d q_j at (x, y): the shallow virtual displacement field.
    Eigen::VectorXd dwdq(double x, double y) const;

private:
    void requireIndependent() const;

    std::vector<PolynomialTerm> terms_;
    RootRestraints restraints_;
    std::optional<Planform> legendreDomain_;
    int supportIndex_ = -1;
};

}  // namespace snapfoam::shell
