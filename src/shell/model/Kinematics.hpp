// SPDX-License-Identifier: GPL-3.0-or-later
// Polynomial kinematics of the clamped shell: w(x, y) = sum_j q_j c_j x^a_j y^b_j.
//
// The number of coordinates is a run-time parameter: the paper's three-term
// ansatz is the default, richer ansaetze are lists of more terms. Every term
// must respect the clamp at x = 0 (w = w_x = 0 there), i.e. a_j >= 2.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace snapfoam::shell {

/// One monomial c x^a y^b of the transverse displacement.
struct PolynomialTerm {
    std::string name;   ///< label of its coordinate, e.g. "q1"
    int xPower = 0;     ///< a
    int yPower = 0;     ///< b
    double coefficient = 1.0;  ///< c (the paper's 1/2, 1/6, ...)
};

/// Values of one term and of its derivatives at a point.
struct TermDerivatives {
    double w, wx, wy, wxx, wyy, wxy;
};

class Kinematics {
public:
    /// Throws InputError for an empty list, a term violating the clamp, a
    /// repeated monomial or a non-finite/zero coefficient.
    explicit Kinematics(std::vector<PolynomialTerm> terms);

    /// The paper's clamped ansatz: q1 x^2/2 + q3 x^3/6 + q4 x^2 y^2/2.
    static Kinematics paperAnsatz();

    int size() const { return static_cast<int>(terms_.size()); }
    const PolynomialTerm& term(int j) const;
    const std::vector<PolynomialTerm>& terms() const { return terms_; }
    int indexOf(const std::string& name) const;  ///< -1 when absent

    /// Term j (q_j = 1, others 0) and its derivatives at (x, y).
    TermDerivatives termAt(int j, double x, double y) const;

    double w(const Eigen::Ref<const Eigen::VectorXd>& q, double x, double y) const;
    /// d w / d q_j at (x, y): the shallow virtual displacement field.
    Eigen::VectorXd dwdq(double x, double y) const;

private:
    std::vector<PolynomialTerm> terms_;
};

}  // namespace snapfoam::shell
