// SPDX-License-Identifier: GPL-3.0-or-later
#include "model/ShellEnergyModel.hpp"

#include "core/Error.hpp"
#include "numerics/GaussLegendre.hpp"
#include "model/NaturalCurvature.hpp"

#include <algorithm>
#include <cmath>

namespace snapfoam::shell {

namespace {

// (1 - t^2)^2 P_m(t) and its first two t-derivatives for m = 0..order: the
// boundary factor makes Phi and its normal derivative vanish at t = +-1.
struct BoundaryLegendre {
    std::vector<double> value, first, second;
};

BoundaryLegendre boundaryLegendre(int order, double t)
{
    std::vector<double> P, dP, d2P;
    legendreWithDerivatives(order, t, P, dP, d2P);
    const double b = (1 - t * t) * (1 - t * t), db = -4 * t * (1 - t * t), d2b = -4 + 12 * t * t;
    BoundaryLegendre f;
    const auto n = P.size();
    f.value.resize(n);
    f.first.resize(n);
    f.second.resize(n);
    for (std::size_t m = 0; m < n; ++m) {
        f.value[m] = b * P[m];
        f.first[m] = db * P[m] + b * dP[m];
        f.second[m] = d2b * P[m] + 2 * db * dP[m] + b * d2P[m];
    }
    return f;
}

int maxTotalDegree(const Kinematics& k)
{
    int d = 0;
    for (const auto& t : k.terms()) d = std::max(d, t.xDegree() + t.yDegree());
    return d;
}

// CLT bending strain of term j: (w_xx, w_yy, 2 w_xy).
Eigen::Vector3d bendingStrain(const TermDerivatives& d) { return {d.wxx, d.wyy, 2.0 * d.wxy}; }

}  // namespace

ShellEnergyModel::ShellEnergyModel(const ShellParameters& parameters, const Kinematics& kinematics,
                                   int airyOrder)
    : parameters_(parameters), kinematics_(kinematics), airyOrder_(airyOrder),
      bending_(kinematics.size()), membrane_(kinematics.size()), restraint_(kinematics.size()),
      total_(kinematics.size())
{
    parameters_.validate();
    kinematics_.requireDomain(parameters_.planform, "shell energy model");
    if (airyOrder < 0 || airyOrder > 30)
        throw InputError("airyOrder must be between 0 and 30, got " + std::to_string(airyOrder));
    buildBending();
    buildMembrane();
    total_ = bending_;
    total_ += membrane_;
    if (!kinematics_.restraints().perfect()) {
        buildRestraint();
        total_ += restraint_;
    }
}

namespace {

// int_{-h}^{h} y^n dy, exact.
double spanMoment(int n, double h)
{
    if (n % 2 != 0) return 0.0;
    return 2.0 * std::pow(h, n + 1) / (n + 1);
}

}  // namespace

void ShellEnergyModel::buildRestraint()
{
    const int N = size();
    const RootRestraints& r = kinematics_.restraints();
    const double h = 0.5 * parameters_.planform.Ly;
    const int support = kinematics_.supportIndex();
    Eigen::MatrixXd K = Eigen::MatrixXd::Zero(N, N);
    // Support: 1/2 k_phi (c q)^2 for the term q c x.
    if (support >= 0) {
        const double c = kinematics_.supportRotationPerUnit();
        K(support, support) += *r.supportRotationalStiffness * c * c;
    }
    // Root line: w(0, y) = sum over a = 0 terms of q c y^b; the slope from
    // the plates w_x(0, y) - phi = sum over a = 1 terms (the support's
    // excluded) of q c y^b. Each foundation energy is 1/2 k int (.)^2 dy.
    for (int j = 0; j < N; ++j)
        for (int k = 0; k < N; ++k) {
            const auto& tj = kinematics_.term(j);
            const auto& tk = kinematics_.term(k);
            if (tj.xPower != tk.xPower || tj.xPower > 1 || j == support || k == support) continue;
            const double stiffness = tj.xPower == 0 ? r.rootDisplacementStiffness.value_or(0.0)
                                                    : r.rootSlopeStiffness.value_or(0.0);
            K(j, k) += stiffness * tj.coefficient * tk.coefficient * spanMoment(tj.yPower + tk.yPower, h);
        }
    restraint_.addQuadraticForm(K);
}

Eigen::VectorXd ShellEnergyModel::coordinateScale() const
{
    const double Lx = parameters_.planform.Lx, halfLy = 0.5 * parameters_.planform.Ly;
    Eigen::VectorXd s(size());
    for (int j = 0; j < size(); ++j) {
        const auto& t = kinematics_.term(j);
        if (!t.monomial()) {
            // A Legendre term: the amplitude whose bending energy equals that
            // of the uniform curvature c x^2 turning the tip by one radian,
            // sqrt(D11 Lx Ly / K_jj) / Lx (exact for c x^2 P_0 P_0). The corner
            // slope would over-weight the fast-turning factors (scaled bending
            // Hessian condition 4e7 at degree 9 against 4e4 with this).
            const double Ly = parameters_.planform.Ly, D11 = parameters_.stiffness.D(0, 0);
            s[j] = std::sqrt(D11 * Lx * Ly / bending_.quadratic(j, j)) / Lx;
            continue;
        }
        // Largest slope w_x (at the corner x = Lx, y = Ly/2) per unit q_j;
        // for a term constant in x (an imperfect clamp's root curvature) the
        // slope w_y there, and w / Lx for a translation.
        const double slope =
            t.xPower > 0 ? std::abs(t.coefficient) * t.xPower * std::pow(Lx, t.xPower - 1) * std::pow(halfLy, t.yPower)
            : t.yPower > 0 ? std::abs(t.coefficient) * t.yPower * std::pow(halfLy, t.yPower - 1)
                           : std::abs(t.coefficient) / Lx;
        s[j] = 1.0 / slope;
    }
    return s;
}

void ShellEnergyModel::buildBending()
{
    const int N = size();
    const double Lx = parameters_.planform.Lx, Ly = parameters_.planform.Ly;
    const Eigen::Matrix3d& D = parameters_.stiffness.D;
    const int nq = maxTotalDegree(kinematics_) + 3;
    const QuadratureRule rx = gaussLegendre(nq, 0.0, Lx), ry = gaussLegendre(nq, -0.5 * Ly, 0.5 * Ly);

    Eigen::MatrixXd K = Eigen::MatrixXd::Zero(N, N);
    Eigen::VectorXd f = Eigen::VectorXd::Zero(N);
    double c = 0.0;
    Eigen::Matrix3Xd strains(3, N);
    for (std::size_t a = 0; a < rx.points.size(); ++a)
        for (std::size_t b = 0; b < ry.points.size(); ++b) {
            const double x = rx.points[a], y = ry.points[b], w = rx.weights[a] * ry.weights[b];
            for (int j = 0; j < N; ++j) strains.col(j) = bendingStrain(kinematics_.termAt(j, x, y));
            const CurvatureTriple h = naturalCurvature(parameters_, x, y);
            const Eigen::Vector3d kh(h.xx, h.yy, 2.0 * h.xy);
            K.noalias() += w * strains.transpose() * D * strains;
            f.noalias() += w * strains.transpose() * (D * kh);
            c += 0.5 * w * kh.dot(D * kh);
        }
    bending_.addQuadraticForm(K);
    bending_.addLinear(-f);
    bending_.constant() += c;
}

namespace {

// Columns (Phi_yy, Phi_xx, -Phi_xy) of the basis functions f_m(xi) g_n(eta),
// i = m (p + 1) + n, with sx = dxi/dx, sy = deta/dy.
void fillAiryStresses(const BoundaryLegendre& fx, const BoundaryLegendre& fy, double sx, double sy,
                      Eigen::Matrix3Xd& stress)
{
    const std::size_t n = fx.value.size();
    for (std::size_t m = 0; m < n; ++m)
        for (std::size_t k = 0; k < n; ++k) {
            const auto i = static_cast<Eigen::Index>(m * n + k);
            stress.col(i) << sy * sy * fx.value[m] * fy.second[k], sx * sx * fx.second[m] * fy.value[k],
                -sx * sy * fx.first[m] * fy.first[k];
        }
}

}  // namespace

Eigen::Matrix3Xd ShellEnergyModel::airyStresses(double x, double y) const
{
    const int p = airyOrder_;
    const double Lx = parameters_.planform.Lx, Ly = parameters_.planform.Ly;
    Eigen::Matrix3Xd stress(3, (p + 1) * (p + 1));
    fillAiryStresses(boundaryLegendre(p, 2.0 * x / Lx - 1.0), boundaryLegendre(p, 2.0 * y / Ly), 2.0 / Lx, 2.0 / Ly,
                     stress);
    return stress;
}

void ShellEnergyModel::buildMembrane()
{
    const int N = size();
    const int p = airyOrder_;
    const int nBasis = (p + 1) * (p + 1);
    const double Lx = parameters_.planform.Lx, Ly = parameters_.planform.Ly;
    // A is validated symmetric positive definite; the check here guards the
    // factorisation itself (it is what the membrane energy is built on).
    const Eigen::LLT<Eigen::Matrix3d> stiffnessFactor(parameters_.stiffness.A);
    if (stiffnessFactor.info() != Eigen::Success)
        throw InputError("membrane stiffness A is not positive definite (Cholesky failed)");
    const Eigen::Matrix3d compliance = stiffnessFactor.solve(Eigen::Matrix3d::Identity());
    if (!compliance.allFinite()) throw InputError("membrane compliance A^-1 is not finite");
    const int dmax = maxTotalDegree(kinematics_);
    // Exact for the Ritz matrix (degree 2p + 8 per direction) and the load
    // (basis degree p + 4 times K, of degree at most 2 dmax - 4).
    const int nq = std::max(p + 5, (p + 2 * dmax) / 2 + 1) + 1;
    const QuadratureRule rx = gaussLegendre(nq), ry = gaussLegendre(nq);
    const double sx = 2.0 / Lx, sy = 2.0 / Ly, jac = 0.25 * Lx * Ly;

    std::vector<BoundaryLegendre> fx, fy;
    for (double t : rx.points) fx.push_back(boundaryLegendre(p, t));
    for (double t : ry.points) fy.push_back(boundaryLegendre(p, t));

    ritzMatrix_ = Eigen::MatrixXd::Zero(nBasis, nBasis);
    loadQuadratic_.assign(static_cast<std::size_t>(nBasis), Eigen::MatrixXd::Zero(N, N));
    loadConstant_ = Eigen::VectorXd::Zero(nBasis);
    Eigen::Matrix3Xd stress(3, nBasis);
    Eigen::VectorXd phi(nBasis);
    std::vector<TermDerivatives> terms(static_cast<std::size_t>(N));
    Eigen::MatrixXd G(N, N);
    for (std::size_t a = 0; a < rx.points.size(); ++a)
        for (std::size_t b = 0; b < ry.points.size(); ++b) {
            const double w = rx.weights[a] * ry.weights[b] * jac;
            const double x = 0.5 * Lx * (rx.points[a] + 1.0), y = 0.5 * Ly * ry.points[b];
            fillAiryStresses(fx[a], fy[b], sx, sy, stress);
            for (int m = 0; m <= p; ++m)
                for (int n = 0; n <= p; ++n)
                    phi[m * (p + 1) + n] = fx[a].value[static_cast<std::size_t>(m)] * fy[b].value[static_cast<std::size_t>(n)];
            ritzMatrix_.noalias() += w * stress.transpose() * compliance * stress;
            // K(q) = q.G.q with G_jk = sym(w_xx^j w_yy^k) - w_xy^j w_xy^k.
            for (int j = 0; j < N; ++j) terms[static_cast<std::size_t>(j)] = kinematics_.termAt(j, x, y);
            for (int j = 0; j < N; ++j)
                for (int k = 0; k < N; ++k) {
                    const auto& tj = terms[static_cast<std::size_t>(j)];
                    const auto& tk = terms[static_cast<std::size_t>(k)];
                    G(j, k) = 0.5 * (tj.wxx * tk.wyy + tk.wxx * tj.wyy) - tj.wxy * tk.wxy;
                }
            const double K0 = naturalGaussianCurvature(parameters_, x, y);
            for (int i = 0; i < nBasis; ++i) {
                loadQuadratic_[static_cast<std::size_t>(i)].noalias() += (w * phi[i]) * G;
                loadConstant_[i] += w * phi[i] * K0;
            }
        }

    ritzFactor_.compute(ritzMatrix_);
    if (ritzFactor_.info() != Eigen::Success)
        throw ConvergenceError("Airy Ritz matrix is not positive definite at order "
                               + std::to_string(p) + " (ill-conditioned basis?)");
    // r = L^-1 b(q): row m of L^-1 applied to the quadratic and constant parts.
    const Eigen::MatrixXd Linv = ritzFactor_.matrixL().solve(Eigen::MatrixXd::Identity(nBasis, nBasis));
    for (int m = 0; m < nBasis; ++m) {
        Eigen::MatrixXd R = Eigen::MatrixXd::Zero(N, N);
        for (int i = 0; i <= m; ++i) R += Linv(m, i) * loadQuadratic_[static_cast<std::size_t>(i)];
        const double rho = Linv.row(m).dot(loadConstant_);
        membrane_.addHalfSquareOfQuadratic(-rho, R);
    }
}

Eigen::VectorXd ShellEnergyModel::airyLoad(const Eigen::Ref<const Eigen::VectorXd>& q) const
{
    if (q.size() != size()) throw InputError("state has " + std::to_string(q.size())
                                             + " coordinates, the kinematics has " + std::to_string(size()));
    Eigen::VectorXd b(loadConstant_.size());
    for (Eigen::Index i = 0; i < b.size(); ++i)
        b[i] = q.dot(loadQuadratic_[static_cast<std::size_t>(i)] * q) - loadConstant_[i];
    return b;
}

double ShellEnergyModel::membraneEnergyBySolve(const Eigen::Ref<const Eigen::VectorXd>& q) const
{
    const Eigen::VectorXd b = airyLoad(q);
    return 0.5 * b.dot(ritzFactor_.solve(b));
}

Eigen::VectorXd ShellEnergyModel::airyCoefficients(const Eigen::Ref<const Eigen::VectorXd>& q) const
{
    return -ritzFactor_.solve(airyLoad(q));
}

Eigen::Vector3d ShellEnergyModel::membraneStress(const Eigen::Ref<const Eigen::VectorXd>& q, double x,
                                                 double y) const
{
    return airyStresses(x, y) * airyCoefficients(q);
}

double ShellEnergyModel::gaussianCurvatureChange(const Eigen::Ref<const Eigen::VectorXd>& q, double x,
                                                 double y) const
{
    double kxx = 0, kyy = 0, kxy = 0;
    for (int j = 0; j < size(); ++j) {
        const TermDerivatives d = kinematics_.termAt(j, x, y);
        kxx += q[j] * d.wxx;
        kyy += q[j] * d.wyy;
        kxy += q[j] * d.wxy;
    }
    return kxx * kyy - kxy * kxy - naturalGaussianCurvature(parameters_, x, y);
}

}  // namespace snapfoam::shell
