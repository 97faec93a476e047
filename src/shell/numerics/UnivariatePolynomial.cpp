// SPDX-License-Identifier: GPL-3.0-or-later
#include "numerics/UnivariatePolynomial.hpp"

#include "core/Error.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace snapfoam::shell {

namespace {

// Horner for the value and the derivative together.
inline void valueAndSlope(const double* c, int n, double t, double& p, double& dp)
{
    p = c[n];
    dp = 0.0;
    for (int i = n - 1; i >= 0; --i) {
        dp = dp * t + p;
        p = p * t + c[i];
    }
}

inline double valueOf(const double* c, int n, double t)
{
    double p = c[n];
    for (int i = n - 1; i >= 0; --i) p = p * t + c[i];
    return p;
}

inline double absBound(const double* c, int n, double t)
{
    const double at = std::abs(t);
    double p = std::abs(c[n]);
    for (int i = n - 1; i >= 0; --i) p = p * at + std::abs(c[i]);
    return p;
}

}  // namespace

UnivariatePolynomial::UnivariatePolynomial(std::vector<double> coefficients) : c_(std::move(coefficients))
{
    while (!c_.empty() && c_.back() == 0.0) c_.pop_back();
}

double UnivariatePolynomial::operator()(double t) const
{
    return c_.empty() ? 0.0 : valueOf(c_.data(), degree(), t);
}

double UnivariatePolynomial::absoluteValueBound(double t) const
{
    return c_.empty() ? 0.0 : absBound(c_.data(), degree(), t);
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
    // Fujiwara's bound 2 max |a_{n-k}/a_n|^(1/k) (the last term halved):
    // much tighter than Cauchy's 1 + max |a_i/a_n| when the coefficients
    // spread over many decades, which saves the bisections of a loose bracket.
    const int n = degree();
    if (n <= 0) return 0.0;
    const double lead = std::abs(c_.back());
    double m = 0.0;
    for (int k = 1; k <= n; ++k) {
        double a = std::abs(c_[static_cast<std::size_t>(n - k)]) / lead;
        if (k == n) a *= 0.5;
        m = std::max(m, std::pow(a, 1.0 / k));
    }
    return 2.0 * m * (1.0 + 1e-12) + 1e-300;
}

namespace {

// The one root of a monotone p in [a, b] where p changes sign: Newton,
// falling back to bisection whenever a step would leave the bracket or would
// not halve the step before last (the "rtsafe" safeguard), so it converges
// quadratically near the root and never worse than bisection.
double bracketedRoot(const double* c, int n, double a, double b, double fa, double fb)
{
    const double eps = std::numeric_limits<double>::epsilon();
    double lo = a, hi = b;  // p(lo) has the sign of fa
    (void)fb;
    double t = 0.5 * (a + b), dxOld = b - a, dx = dxOld;
    double f, d;
    valueAndSlope(c, n, t, f, d);
    for (int iter = 0; iter < 200; ++iter) {
        if (std::abs(f) <= 8 * eps * absBound(c, n, t)) return t;  // sign is noise from here on
        const bool outside = ((t - hi) * d - f) * ((t - lo) * d - f) > 0;
        if (outside || std::abs(2 * f) > std::abs(dxOld * d)) {
            dxOld = dx;
            dx = 0.5 * (hi - lo);
            t = lo + dx;
        } else {
            dxOld = dx;
            dx = f / d;
            t -= dx;
        }
        if (std::abs(dx) <= 4 * eps * std::max(1e-3, std::abs(t))) return t;
        valueAndSlope(c, n, t, f, d);
        if ((f < 0) == (fa < 0)) lo = t; else hi = t;
    }
    return t;
}

}  // namespace

std::vector<double> realRoots(const UnivariatePolynomial& p, double lo, double hi)
{
    SNAPFOAM_ASSERT(lo <= hi, "empty interval");
    const int n = p.degree();
    if (n <= 0) return {};
    // The derivative chain p, p', ..., p^(n-1), each stored from its constant term.
    std::vector<std::vector<double>> chain(static_cast<std::size_t>(n));
    chain[0] = p.coefficients();
    for (int k = 1; k < n; ++k) {
        const auto& prev = chain[static_cast<std::size_t>(k - 1)];
        auto& d = chain[static_cast<std::size_t>(k)];
        d.resize(prev.size() - 1);
        for (std::size_t i = 1; i < prev.size(); ++i) d[i - 1] = static_cast<double>(i) * prev[i];
    }
    // From the linear p^(n-1) up: the roots of level k+1 split [lo, hi] into
    // intervals where level k is monotone.
    std::vector<double> roots, knots;
    roots.reserve(static_cast<std::size_t>(n));
    knots.reserve(static_cast<std::size_t>(n) + 2);
    for (int k = n - 1; k >= 0; --k) {
        const double* c = chain[static_cast<std::size_t>(k)].data();
        const int m = n - k;
        knots.assign(1, lo);
        for (double r : roots)
            if (r > knots.back() && r < hi) knots.push_back(r);
        knots.push_back(hi);
        roots.clear();
        auto vanishes = [&](double t) {
            return std::abs(valueOf(c, m, t)) <= 64 * std::numeric_limits<double>::epsilon() * absBound(c, m, t);
        };
        auto add = [&](double t) {
            if (roots.empty() || t > roots.back()) roots.push_back(t);
        };
        double fa = valueOf(c, m, knots[0]);
        for (std::size_t i = 0; i + 1 < knots.size(); ++i) {
            const double a = knots[i], b = knots[i + 1];
            const double fb = valueOf(c, m, b);
            if (vanishes(a)) add(a);
            else if (!vanishes(b) && (fa < 0) != (fb < 0)) add(bracketedRoot(c, m, a, b, fa, fb));
            fa = fb;
        }
        if (vanishes(knots.back())) add(knots.back());
    }
    return roots;
}

std::vector<double> realRoots(const UnivariatePolynomial& p)
{
    const double bound = p.rootBound();
    return realRoots(p, -bound, bound);
}

}  // namespace snapfoam::shell
