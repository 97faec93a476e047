// SPDX-License-Identifier: GPL-3.0-or-later
#include "model/Kinematics.hpp"

#include "core/Error.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <set>
#include <utility>

namespace snapfoam::shell {

namespace {

// x^n with x^0 = 1 and a zero for negative n (derivatives of low powers).
double ipow(double x, int n)
{
    if (n < 0) return 0.0;
    double r = 1.0;
    for (int i = 0; i < n; ++i) r *= x;
    return r;
}

// The largest Legendre degree of a factor (the recurrence is stable far
// beyond; this only keeps the input sane).
constexpr int kMaxLegendreDegree = 30;

// P_n(t), P_n'(t), P_n''(t) by the differentiated Bonnet recurrence, without
// allocation (this runs per point and term in the surface).
struct LegendreValue {
    double p, dp, d2p;
};

LegendreValue legendre(int n, double t)
{
    double p0 = 1.0, dp0 = 0.0, d2p0 = 0.0;
    if (n == 0) return {p0, dp0, d2p0};
    double p1 = t, dp1 = 1.0, d2p1 = 0.0;
    for (int k = 2; k <= n; ++k) {
        const double a = 2.0 * k - 1.0, b = k - 1.0, c = static_cast<double>(k);
        const double p2 = (a * t * p1 - b * p0) / c;
        const double dp2 = (a * (p1 + t * dp1) - b * dp0) / c;
        const double d2p2 = (a * (2.0 * dp1 + t * d2p1) - b * d2p0) / c;
        p0 = p1, dp0 = dp1, d2p0 = d2p1;
        p1 = p2, dp1 = dp2, d2p1 = d2p2;
    }
    return {p1, dp1, d2p1};
}

// f(u) = u^a P_n(s u + s0) and its first two u-derivatives (s = ds/du).
struct FactorValue {
    double f[3];
};

FactorValue legendreFactor(int a, int n, double u, double s, double s0)
{
    const LegendreValue L = legendre(n, s * u + s0);
    const double P[3] = {L.p, s * L.dp, s * s * L.d2p};
    const double U[3] = {ipow(u, a), a * ipow(u, a - 1), a * (a - 1.0) * ipow(u, a - 2)};
    return {{U[0] * P[0], U[1] * P[0] + U[0] * P[1], U[2] * P[0] + 2.0 * U[1] * P[1] + U[0] * P[2]}};
}

// The factors of a term in x (x^a P_n(2x/Lx - 1)) and in y (y^b P_m(2y/Ly)).
FactorValue xFactor(const PolynomialTerm& t, const Planform& d, double x)
{
    return legendreFactor(t.xPower, t.xLegendre, x, 2.0 / d.Lx, -1.0);
}

FactorValue yFactor(const PolynomialTerm& t, const Planform& d, double y)
{
    return legendreFactor(t.yPower, t.yLegendre, y, 2.0 / d.Ly, 0.0);
}

// Coefficients of P_n(s) (in s, shifted: in xi with s = 2 xi - 1) by the
// Bonnet recurrence on coefficient vectors; exact integers (shifted) or
// dyadic rationals for the degrees allowed.
Eigen::VectorXd legendreCoefficients(int n, bool shifted)
{
    Eigen::VectorXd p0 = Eigen::VectorXd::Zero(n + 1), p1 = Eigen::VectorXd::Zero(n + 1);
    p0[0] = 1.0;
    if (n == 0) return p0;
    if (shifted) p1[0] = -1.0, p1[1] = 2.0;
    else p1[1] = 1.0;
    for (int k = 1; k < n; ++k) {
        // (k+1) P_{k+1} = (2k+1) t P_k - k P_{k-1}, t = s or 2 xi - 1
        Eigen::VectorXd tp = Eigen::VectorXd::Zero(n + 1);
        for (int i = 0; i < n; ++i) tp[i + 1] += (shifted ? 2.0 : 1.0) * p1[i];
        if (shifted) tp -= p1;
        const Eigen::VectorXd p2 = ((2.0 * k + 1.0) * tp - k * p0) / (k + 1.0);
        p0 = p1;
        p1 = p2;
    }
    return p1;
}

}  // namespace

std::string PolynomialTerm::describe() const
{
    std::string s = "x^" + std::to_string(xPower) + " y^" + std::to_string(yPower);
    if (xLegendre > 0) s += " P_" + std::to_string(xLegendre) + "(2x/Lx-1)";
    if (yLegendre > 0) s += " P_" + std::to_string(yLegendre) + "(2y/Ly)";
    return s;
}

void RootRestraints::validate() const
{
    if (supportRotationalStiffness)
        requirePositive(*supportRotationalStiffness, "support rotationalStiffness (N m/rad)");
    if (rootDisplacementStiffness)
        requirePositive(*rootDisplacementStiffness, "clamp rootDisplacementStiffness (Pa)");
    if (rootSlopeStiffness) requirePositive(*rootSlopeStiffness, "clamp rootSlopeStiffness (N/rad)");
}

Kinematics::Kinematics(std::vector<PolynomialTerm> terms, RootRestraints restraints,
                       std::optional<Planform> legendreDomain)
    : terms_(std::move(terms)), restraints_(restraints)
{
    if (terms_.empty()) throw InputError("kinematics: the list of polynomial terms is empty");
    restraints_.validate();
    std::set<std::pair<int, int>> seen;
    std::set<std::string> names;
    for (const auto& t : terms_) {
        const std::string label = "kinematics term '" + t.name + "'";
        if (t.name.empty()) throw InputError("kinematics: every term needs a name");
        if (!names.insert(t.name).second) throw InputError(label + " is named twice");
        if (t.yPower < 0) throw InputError(label + ": negative power of y");
        if (t.xPower < 0) throw InputError(label + ": negative power of x");
        const bool supportTerm = t.xPower == 1 && t.yPower == 0 && restraints_.supportRotationalStiffness;
        if (t.xPower == 0 && !restraints_.rootDisplacementStiffness)
            throw InputError(label + ": power of x 0 moves the root (w(0, y) != 0), which the perfect clamp "
                                     "forbids; it needs clamp { rootDisplacementStiffness } to restrain it "
                                     "(or a power of x of at least 2)");
        if (t.xPower == 1 && !supportTerm && !restraints_.rootSlopeStiffness)
            throw InputError(label + ": power of x 1 turns the root (w_x(0, y) != 0), which the perfect clamp "
                                     "forbids; it needs clamp { rootSlopeStiffness }"
                             + std::string(t.yPower == 0 ? " or support { rotationalStiffness }" : "")
                             + " to restrain it (or a power of x of at least 2)");
        requireFinite(t.coefficient, label + " coefficient");
        if (t.coefficient == 0.0) throw InputError(label + ": coefficient is zero");
        if (t.xLegendre < 0 || t.yLegendre < 0 || t.xLegendre > kMaxLegendreDegree || t.yLegendre > kMaxLegendreDegree)
            throw InputError(label + ": Legendre degrees must be between 0 and " + std::to_string(kMaxLegendreDegree));
        if (!t.monomial()) {
            if (!legendreDomain)
                throw InputError(label + ": a Legendre factor needs the planform that scales it (Lx, Ly)");
            if (t.xPower < 2)
                throw InputError(label + ": a Legendre factor is allowed on clamped terms only (power of x "
                                         "at least 2); the root's coordinates are monomials");
            continue;
        }
        if (!seen.insert({t.xPower, t.yPower}).second)
            throw InputError(label + ": monomial x^" + std::to_string(t.xPower) + " y^"
                             + std::to_string(t.yPower) + " appears twice");
    }
    if (restraints_.supportRotationalStiffness) {
        for (int j = 0; j < size(); ++j)
            if (terms_[static_cast<std::size_t>(j)].xPower == 1 && terms_[static_cast<std::size_t>(j)].yPower == 0)
                supportIndex_ = j;
        if (supportIndex_ < 0)
            throw InputError("support rotationalStiffness is given but the kinematics has no term x^1 y^0 "
                             "(the rigid rotation of the support)");
    }
    bool anyLegendre = false;
    for (const auto& t : terms_) anyLegendre = anyLegendre || !t.monomial();
    if (anyLegendre) {
        legendreDomain_ = legendreDomain;
        requirePositive(legendreDomain_->Lx, "kinematics Legendre domain Lx (m)");
        requirePositive(legendreDomain_->Ly, "kinematics Legendre domain Ly (m)");
        requireIndependent();
    }
}

void Kinematics::requireIndependent() const
{
    // Each term is c Lx^a (Ly/2)^b times a polynomial in xi = x/Lx and
    // eta = 2y/Ly with exact coefficients: the terms are linearly dependent
    // exactly when these coefficient rows are. Rows enter one at a time
    // (Gram-Schmidt, twice); a row with nothing left is the named culprit.
    int maxX = 0, maxY = 0;
    for (const auto& t : terms_) maxX = std::max(maxX, t.xDegree()), maxY = std::max(maxY, t.yDegree());
    std::vector<Eigen::VectorXd> basis;
    for (const auto& t : terms_) {
        const Eigen::VectorXd px = legendreCoefficients(t.xLegendre, true);
        const Eigen::VectorXd py = legendreCoefficients(t.yLegendre, false);
        Eigen::VectorXd row = Eigen::VectorXd::Zero((maxX + 1) * (maxY + 1));
        for (int i = 0; i <= t.xLegendre; ++i)
            for (int k = 0; k <= t.yLegendre; ++k)
                row[(t.xPower + i) * (maxY + 1) + t.yPower + k] = px[i] * py[k];
        row.normalize();
        for (int pass = 0; pass < 2; ++pass)
            for (const auto& e : basis) row -= e.dot(row) * e;
        const double left = row.norm();
        if (!(left > 1e-8))
            throw InputError("kinematics term '" + t.name + "' (" + t.describe()
                             + ") is a linear combination of the terms before it: the coordinates would not be unique");
        basis.push_back(row / left);
    }
}

void Kinematics::requireDomain(const Planform& planform, const std::string& user) const
{
    if (!legendreDomain_) return;
    if (legendreDomain_->Lx != planform.Lx || legendreDomain_->Ly != planform.Ly)
        throw InputError(user + ": the kinematics' Legendre factors are scaled by the planform "
                         + std::to_string(legendreDomain_->Lx) + " x " + std::to_string(legendreDomain_->Ly)
                         + " m, not this one (" + std::to_string(planform.Lx) + " x "
                         + std::to_string(planform.Ly) + " m)");
}

Kinematics Kinematics::withRoot(std::vector<PolynomialTerm> terms, const RootRestraints& restraints,
                                std::optional<Planform> legendreDomain)
{
    if (restraints.supportRotationalStiffness) terms.push_back({"phi", 1, 0, 1.0});
    if (restraints.rootDisplacementStiffness) terms.push_back({"qc", 0, 2, 0.5});
    if (restraints.rootSlopeStiffness) terms.push_back({"qs", 1, 2, 0.5});
    return Kinematics(std::move(terms), restraints, legendreDomain);
}

double Kinematics::supportRotationPerUnit() const
{
    SNAPFOAM_ASSERT(supportIndex_ >= 0, "the support is rigid: no support coordinate");
    return term(supportIndex_).coefficient;
}

Kinematics Kinematics::paperAnsatz()
{
    return Kinematics({{"q1", 2, 0, 0.5}, {"q3", 3, 0, 1.0 / 6.0}, {"q4", 2, 2, 0.5}});
}

const PolynomialTerm& Kinematics::term(int j) const
{
    SNAPFOAM_ASSERT(j >= 0 && j < size(), "term index out of range");
    return terms_[static_cast<std::size_t>(j)];
}

int Kinematics::indexOf(const std::string& name) const
{
    for (int j = 0; j < size(); ++j)
        if (terms_[static_cast<std::size_t>(j)].name == name) return j;
    return -1;
}

TermDerivatives Kinematics::termAt(int j, double x, double y) const
{
    const auto& t = term(j);
    if (!t.monomial()) {
        const FactorValue f = xFactor(t, *legendreDomain_, x), g = yFactor(t, *legendreDomain_, y);
        const double c = t.coefficient;
        return {c * f.f[0] * g.f[0], c * f.f[1] * g.f[0], c * f.f[0] * g.f[1],
                c * f.f[2] * g.f[0], c * f.f[0] * g.f[2], c * f.f[1] * g.f[1]};
    }
    const int a = t.xPower, b = t.yPower;
    const double c = t.coefficient;
    TermDerivatives d{};
    d.w = c * ipow(x, a) * ipow(y, b);
    d.wx = c * a * ipow(x, a - 1) * ipow(y, b);
    d.wy = c * b * ipow(x, a) * ipow(y, b - 1);
    d.wxx = c * a * (a - 1) * ipow(x, a - 2) * ipow(y, b);
    d.wyy = c * b * (b - 1) * ipow(x, a) * ipow(y, b - 2);
    d.wxy = c * a * b * ipow(x, a - 1) * ipow(y, b - 1);
    return d;
}

double Kinematics::derivative(int j, int m, int n, double x, double y) const
{
    const auto& t = term(j);
    SNAPFOAM_ASSERT(m >= 0 && n >= 0, "negative derivative order");
    if (t.monomial()) {
        // the arithmetic of the surface since the paper's ansatz (bit for bit)
        if (m > t.xPower || n > t.yPower) return 0.0;
        double r = t.coefficient;
        for (int i = 0; i < m; ++i) r *= t.xPower - i;
        for (int i = 0; i < n; ++i) r *= t.yPower - i;
        for (int i = 0; i < t.xPower - m; ++i) r *= x;
        for (int i = 0; i < t.yPower - n; ++i) r *= y;
        return r;
    }
    SNAPFOAM_ASSERT(m <= 2 && n <= 2, "derivatives of a Legendre term are available to second order");
    return t.coefficient * xFactor(t, *legendreDomain_, x).f[m] * yFactor(t, *legendreDomain_, y).f[n];
}

double Kinematics::centrelineCurvatureBound(int j, double Lx) const
{
    const auto& t = term(j);
    if (t.monomial()) return std::abs(derivative(j, 2, 0, Lx, 0.0));
    const double g0 = std::abs(yFactor(t, *legendreDomain_, 0.0).f[0]);
    const int a = t.xPower, n = t.xLegendre;
    const double s = 2.0 / legendreDomain_->Lx, L = Lx;
    const double dP = 0.5 * n * (n + 1.0), d2P = 0.125 * (n - 1.0) * n * (n + 1.0) * (n + 2.0);
    return std::abs(t.coefficient) * g0
           * (a * (a - 1.0) * ipow(L, a - 2) + 2.0 * a * ipow(L, a - 1) * s * dP + ipow(L, a) * s * s * d2P);
}

double Kinematics::w(const Eigen::Ref<const Eigen::VectorXd>& q, double x, double y) const
{
    SNAPFOAM_ASSERT(q.size() == size(), "q has the wrong number of coordinates");
    return q.dot(dwdq(x, y));
}

Eigen::VectorXd Kinematics::dwdq(double x, double y) const
{
    Eigen::VectorXd g(size());
    for (int j = 0; j < size(); ++j) g[j] = termAt(j, x, y).w;
    return g;
}

}  // namespace snapfoam::shell
