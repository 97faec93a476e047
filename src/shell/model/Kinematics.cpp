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

void RootRestraints::validate() const
{
    if (supportRotationalStiffness)
        requirePositive(*supportRotationalStiffness, "support rotationalStiffness (N m/rad)");
    if (rootDisplacementStiffness)
        requirePositive(*rootDisplacementStiffness, "clamp rootDisplacementStiffness (Pa)");
    if (rootSlopeStiffness) requirePositive(*rootSlopeStiffness, "clamp rootSlopeStiffness (N/rad)");
}

Kinematics::Kinematics(std::vector<PolynomialTerm> terms, RootRestraints restraints)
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
}

Kinematics Kinematics::withRoot(std::vector<PolynomialTerm> terms, const RootRestraints& restraints)
{
    if (restraints.supportRotationalStiffness) terms.push_back({"phi", 1, 0, 1.0});
    if (restraints.rootDisplacementStiffness) terms.push_back({"qc", 0, 2, 0.5});
    if (restraints.rootSlopeStiffness) terms.push_back({"qs", 1, 2, 0.5});
    return Kinematics(std::move(terms), restraints);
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
