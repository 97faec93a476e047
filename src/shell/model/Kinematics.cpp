// SPDX-License-Identifier: GPL-3.0-or-later
#include "model/Kinematics.hpp"

#include "core/Error.hpp"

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

}  // namespace

Kinematics::Kinematics(std::vector<PolynomialTerm> terms) : terms_(std::move(terms))
{
    if (terms_.empty()) throw InputError("kinematics: the list of polynomial terms is empty");
    std::set<std::pair<int, int>> seen;
    std::set<std::string> names;
    for (const auto& t : terms_) {
        const std::string label = "kinematics term '" + t.name + "'";
        if (t.name.empty()) throw InputError("kinematics: every term needs a name");
        if (!names.insert(t.name).second) throw InputError(label + " is named twice");
        if (t.yPower < 0) throw InputError(label + ": negative power of y");
        if (t.xPower < 2)
            throw InputError(label + ": power of x must be at least 2 so that the clamp at x = 0 "
                                     "holds (w = w_x = 0), got " + std::to_string(t.xPower));
        requireFinite(t.coefficient, label + " coefficient");
        if (t.coefficient == 0.0) throw InputError(label + ": coefficient is zero");
        if (!seen.insert({t.xPower, t.yPower}).second)
            throw InputError(label + ": monomial x^" + std::to_string(t.xPower) + " y^"
                             + std::to_string(t.yPower) + " appears twice");
    }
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
