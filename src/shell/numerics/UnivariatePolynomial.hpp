// SPDX-License-Identifier: GPL-3.0-or-later
// Dense univariate polynomials and a real-root isolation that cannot miss a
// root: the real roots of p are isolated between consecutive real roots of
// p' (found recursively), where p is monotone, so each interval holds at most
// one root and a sign change proves it is there.
#pragma once

#include <vector>

namespace snapfoam::shell {

class UnivariatePolynomial {
public:
    UnivariatePolynomial() = default;
    /// Coefficients from the constant term up: c[0] + c[1] t + ...
    explicit UnivariatePolynomial(std::vector<double> coefficients);

    int degree() const { return static_cast<int>(c_.size()) - 1; }  ///< -1 for the zero polynomial
    const std::vector<double>& coefficients() const { return c_; }
    double operator()(double t) const;
    /// |p|(|t|): the scale of the rounding error of evaluating p at t.
    double absoluteValueBound(double t) const;
    UnivariatePolynomial derivative() const;

    UnivariatePolynomial operator+(const UnivariatePolynomial& o) const;
    UnivariatePolynomial operator-(const UnivariatePolynomial& o) const;
    UnivariatePolynomial operator*(const UnivariatePolynomial& o) const;
    UnivariatePolynomial operator*(double s) const;

    /// Drops leading coefficients below relativeTolerance * max |c_i|.
    UnivariatePolynomial trimmed(double relativeTolerance = 0.0) const;

    /// Cauchy's bound: every root has |t| <= it.
    double rootBound() const;

private:
    std::vector<double> c_;
};

/// All real roots in [lo, hi], sorted, each once (double roots included, found
/// at a critical point where p vanishes to rounding accuracy).
std::vector<double> realRoots(const UnivariatePolynomial& p, double lo, double hi);

/// All real roots.
std::vector<double> realRoots(const UnivariatePolynomial& p);

}  // namespace snapfoam::shell
