// SPDX-License-Identifier: GPL-3.0-or-later
// Every equilibrium of the shell under a load that is linear in q (a dead
// load in the shallow description, generalised forces Q fixed):
//   grad E(q) = Q.
//
// Why it is exhaustive: for the paper's ansatz (and any ansatz with the same
// structure, detected at construction) the energy is quadratic in all
// coordinates but one, s, with a positive definite matrix P(s). Eliminating
// the others, p(s) = -P(s)^-1 f(s), turns dE/ds = 0 into one univariate
// polynomial G(s) = det(P)^2 dE/ds, whose real roots are isolated without
// a possible miss (numerics/UnivariatePolynomial.hpp). Each root is then polished by
// Newton on the full system with the exact Hessian and classified by the
// Hessian's smallest eigenvalue.
#pragma once

#include "model/EnergyPolynomial.hpp"
#include "model/ShellEnergyModel.hpp"
#include "numerics/UnivariatePolynomial.hpp"

#include <Eigen/Core>
#include <vector>

namespace snapfoam::shell {

struct Equilibrium {
    Eigen::VectorXd q;             ///< physical coordinates
    double energy = 0;             ///< E(q) - Q.q (J)
    double smallestEigenvalue = 0; ///< of the Hessian in scaled coordinates (J)
    bool stable = false;           ///< Hessian positive definite
    double residual = 0;           ///< |grad E - Q| in scaled coordinates, relative
};

struct EquilibriumSet {
    std::vector<Equilibrium> equilibria;  ///< sorted by the eliminated coordinate
    int candidates = 0;                   ///< real roots of G(s) found
    int rejected = 0;                     ///< roots whose Newton polish failed
};

/// |grad E - Q| of a scaled energy at scaled qs, relative to the size of the
/// terms that cancel at equilibrium (|H| |qs| + |Qs| + |grad E(0)|).
double equilibriumResidual(const EnergyPolynomial& scaledEnergy, const Eigen::VectorXd& qs,
                           const Eigen::VectorXd& Qs);
/// Newton in real arithmetic towards grad E = Q (scaled), as long as it
/// improves that residual (a singular Hessian stops it); returns the residual.
double polishEquilibrium(const EnergyPolynomial& scaledEnergy, Eigen::VectorXd& qs, const Eigen::VectorXd& Qs,
                         int maxIterations = 20);

class EquilibriumFinder {
public:
    /// Throws InputError when the energy of this kinematics lacks the
    /// quadratic-in-all-but-one structure (name of the culprit term given).
    explicit EquilibriumFinder(const ShellEnergyModel& model);

    /// All equilibria under generalised forces Q (physical units).
    EquilibriumSet solve(const Eigen::Ref<const Eigen::VectorXd>& Q) const;

    /// G(s) for the forces Q, in the scaled eliminated coordinate.
    UnivariatePolynomial eliminationPolynomial(const Eigen::Ref<const Eigen::VectorXd>& Q) const;

    int eliminatedCoordinate() const { return s_; }
    const Eigen::VectorXd& scale() const { return scale_; }
    const EnergyPolynomial& scaledEnergy() const { return energy_; }

    /// Polishes q towards grad E = Q by Newton (scaled coordinates inside);
    /// returns the relative residual reached.
    double polish(Eigen::VectorXd& q, const Eigen::Ref<const Eigen::VectorXd>& Q, int maxIterations = 20) const;

    /// Residual tolerance an equilibrium must meet.
    static constexpr double residualTolerance = 1e-9;

private:
    Equilibrium classify(const Eigen::VectorXd& qScaled, const Eigen::VectorXd& Qscaled) const;
    double relativeResidual(const Eigen::VectorXd& qScaled, const Eigen::VectorXd& Qscaled) const;

    EnergyPolynomial energy_;  // in scaled coordinates
    Eigen::VectorXd scale_;
    int n_ = 0, s_ = 0;
    std::vector<int> others_;
    // E = e(s) + f(s).p + 1/2 p.P(s).p in scaled coordinates, load excluded.
    UnivariatePolynomial e_;
    std::vector<UnivariatePolynomial> f_;
    std::vector<std::vector<UnivariatePolynomial>> P_;
    // G(Q) = K0 + Q_s Ks + sum_a Q_a K1[a] + sum_ab Q_a Q_b K2[a][b]: the load
    // enters G at most quadratically, so these are built once.
    UnivariatePolynomial K0_, Ks_;
    std::vector<UnivariatePolynomial> K1_;
    std::vector<std::vector<UnivariatePolynomial>> K2_;
};

}  // namespace snapfoam::shell
