// SPDX-License-Identifier: GPL-3.0-or-later
#include "UnivariatePolynomial.hpp"

#include "Error.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace snapfoam::shell {

UnivariatePolynomial::UnivariatePolynomial(std::vector<double> coefficients) : c_(std::move(coefficients))
{
    while (!c_.empty() && c_.back() == 0.0) c_.pop_back();
}

double UnivariatePolynomial::operator()(double t) const
{
    double r = 0.0;
    for (auto it = c_.rbegin(); it != c_.rend(); ++it) r = r * t + *it;
    return r;
}

double UnivariatePolynomial::absoluteValueBound(double t) const
{
    double r = 0.0;
    const double at = std::abs(t);
    for (auto it = c_.rbegin(); it != c_.rend(); ++it) r = r * at + std::abs(*it);
    return r;
}

UnivariatePolynomial UnivariatePolynomial::derivative() const
{
    if (c_.size() <= 1) return {};
    std::vector<double> d(c_.size() - 1);
    for (std::size_t i = 1; i < c_.size(); ++i) d[i - 1] = static_cast<double>(i) * c_[i];
    return UnivariatePolynomial(std::move(d));
}

UnivariatePolynomial UnivariatePolynomial::operator+(const UnivariatePolynomial& o) const
{
    std::vector<double> r(std::max(c_.size(), o.c_.size()), 0.0);
    for (std::size_t i = 0; i < c_.size(); ++i) r[i] += c_[i];
    for (std::size_t i = 0; i < o.c_.size(); ++i) r[i] += o.c_[i];
    return UnivariatePolynomial(std::move(r));
}

UnivariatePolynomial UnivariatePolynomial::operator-(const UnivariatePolynomial& o) const
{
    return *this + o * -1.0;
}

UnivariatePolynomial UnivariatePolynomial::operator*(const UnivariatePolynomial& o) const
{
    if (c_.empty() || o.c_.empty()) return {};
    std::vector<double> r(c_.size() + o.c_.size() - 1, 0.0);
    for (std::size_t i = 0; i < c_.size(); ++i)
        for (std::size_t j = 0; j < o.c_.size(); ++j) r[i + j] += c_[i] * o.c_[j];
    return UnivariatePolynomial(std::move(r));
}

UnivariatePolynomial UnivariatePolynomial::operator*(double s) const
{
    std::vector<double> r(c_);
    for (double& x : r) x *= s;
    return UnivariatePolynomial(std::move(r));
}

UnivariatePolynomial UnivariatePolynomial::trimmed(double relativeTolerance) const
{
    double m = 0.0;
    for (double x : c_) m = std::max(m, std::abs(x));
    std::vector<double> r(c_);
    while (!r.empty() && std::abs(r.back()) <= relativeTolerance * m) r.pop_back();
    return UnivariatePolynomial(std::move(r));
}

double UnivariatePolynomial::rootBound() const
{
    if (c_.size() <= 1) return 0.0;
    const double lead = std::abs(c_.back());
    double m = 0.0;
    for (std::size_t i = 0; i + 1 < c_.size(); ++i) m = std::max(m, std::abs(c_[i]) / lead);
    return 1.0 + m;
}

namespace {

// The one root of a monotone p in [a, b] with p(a), p(b) of opposite signs:
// Newton steps kept inside the shrinking bracket, bisection when they leave.
double bracketedRoot(const UnivariatePolynomial& p, const UnivariatePolynomial& dp, double a, double b)
{
    double fa = p(a);
    double t = 0.5 * (a + b);
    for (int iter = 0; iter < 200; ++iter) {
        const double f = p(t);
        if (f == 0.0) return t;
        if ((f < 0) == (fa < 0)) { a = t; fa = f; } else { b = t; }
        const double d = dp(t);
        double next = (d != 0.0) ? t - f / d : 0.5 * (a + b);
        if (!(next > a && next < b)) next = 0.5 * (a + b);
        if (std::abs(next - t) <= 4 * std::numeric_limits<double>::epsilon() * std::max(1.0, std::abs(t))
            || b - a <= 4 * std::numeric_limits<double>::epsilon() * std::max(1.0, std::abs(t)))
            return next;
        t = next;
    }
    return t;
}

bool vanishesToRounding(const UnivariatePolynomial& p, double t)
{
    return std::abs(p(t)) <= 64 * std::numeric_limits<double>::epsilon() * p.absoluteValueBound(t);
}

}  // namespace

std::vector<double> realRoots(const UnivariatePolynomial& p, double lo, double hi)
{
    SNAPFOAM_ASSERT(lo <= hi, "empty interval");
    const int n = p.degree();
    if (n <= 0) return {};
    if (n == 1) {
        const double t = -p.coefficients()[0] / p.coefficients()[1];
        if (t >= lo && t <= hi) return {t};
        return {};
    }
    const UnivariatePolynomial dp = p.derivative();
    std::vector<double> knots{lo};
    for (double c : realRoots(dp, lo, hi))
        if (c > knots.back()) knots.push_back(c);
    if (hi > knots.back()) knots.push_back(hi);

    std::vector<double> roots;
    auto add = [&](double t) {
        if (roots.empty() || t > roots.back()) roots.push_back(t);
    };
    for (std::size_t k = 0; k + 1 < knots.size(); ++k) {
        const double a = knots[k], b = knots[k + 1];
        const double fa = p(a), fb = p(b);
        if (vanishesToRounding(p, a)) { add(a); continue; }
        if (vanishesToRounding(p, b)) continue;  // added as the left end of the next interval
        if ((fa < 0) != (fb < 0)) add(bracketedRoot(p, dp, a, b));
    }
    if (vanishesToRounding(p, knots.back())) add(knots.back());
    return roots;
}

std::vector<double> realRoots(const UnivariatePolynomial& p)
{
    const double bound = p.rootBound();
    return realRoots(p, -bound, bound);
}

}  // namespace snapfoam::shell
