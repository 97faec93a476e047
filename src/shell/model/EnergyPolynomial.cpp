// SPDX-License-Identifier: GPL-3.0-or-later
#include "model/EnergyPolynomial.hpp"

#include "core/Error.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <iomanip>
#include <ostream>

namespace snapfoam::shell {

EnergyPolynomial::EnergyPolynomial(int numberOfCoordinates)
    : n_(numberOfCoordinates)
{
    SNAPFOAM_ASSERT(n_ >= 0, "negative number of coordinates");
    const auto n = static_cast<std::size_t>(n_);
    c1_.assign(n, 0.0);
    c2_.assign(n * n, 0.0);
    c3_.assign(n * n * n, 0.0);
    c4_.assign(n * n * n * n, 0.0);
    pack();
}

void EnergyPolynomial::addQuadraticForm(const Eigen::Ref<const Eigen::MatrixXd>& M)
{
    SNAPFOAM_ASSERT(M.rows() == n_ && M.cols() == n_, "quadratic form has the wrong size");
    for (int i = 0; i < n_; ++i)
        for (int j = 0; j < n_; ++j) c2_[idx(i, j)] += 0.5 * (M(i, j) + M(j, i));
    pack();
}

void EnergyPolynomial::addLinear(const Eigen::Ref<const Eigen::VectorXd>& a)
{
    SNAPFOAM_ASSERT(a.size() == n_, "linear term has the wrong size");
    for (int i = 0; i < n_; ++i) c1_[idx(i)] += a[i];
}

void EnergyPolynomial::addHalfSquareOfQuadratic(double alpha, const Eigen::Ref<const Eigen::MatrixXd>& R)
{
    SNAPFOAM_ASSERT(R.rows() == n_ && R.cols() == n_, "quadratic has the wrong size");
    // 1/2 (alpha + q.Rq)^2 = alpha^2/2 + alpha q.Rq + 1/2 (q.Rq)^2; the
    // symmetric fourth derivative of 1/2 (q.Rq)^2 is 4 (R_ij R_kl + R_ik R_jl + R_il R_jk).
    c0_ += 0.5 * alpha * alpha;
    for (int i = 0; i < n_; ++i)
        for (int j = 0; j < n_; ++j) c2_[idx(i, j)] += alpha * (R(i, j) + R(j, i));
    for (int i = 0; i < n_; ++i)
        for (int j = 0; j < n_; ++j)
            for (int k = 0; k < n_; ++k)
                for (int l = 0; l < n_; ++l)
                    c4_[idx(i, j, k, l)] += 4.0 * (R(i, j) * R(k, l) + R(i, k) * R(j, l) + R(i, l) * R(j, k));
    hasQuartic_ = true;
    pack();
}

EnergyPolynomial& EnergyPolynomial::operator+=(const EnergyPolynomial& other)
{
    SNAPFOAM_ASSERT(other.n_ == n_, "adding polynomials of different sizes");
    c0_ += other.c0_;
    for (std::size_t i = 0; i < c1_.size(); ++i) c1_[i] += other.c1_[i];
    for (std::size_t i = 0; i < c2_.size(); ++i) c2_[i] += other.c2_[i];
    for (std::size_t i = 0; i < c3_.size(); ++i) c3_[i] += other.c3_[i];
    for (std::size_t i = 0; i < c4_.size(); ++i) c4_[i] += other.c4_[i];
    hasCubic_ = hasCubic_ || other.hasCubic_;
    hasQuartic_ = hasQuartic_ || other.hasQuartic_;
    pack();
    return *this;
}

void EnergyPolynomial::pack()
{
    const int n = n_;
    const int pairs = n * (n + 1) / 2;
    const bool small = n <= maxSmall;
    const auto P = static_cast<std::size_t>(pairs);
    c2Packed_.assign(P, 0.0);
    c3Packed_.assign(small && hasCubic_ ? P * static_cast<std::size_t>(n) : 0, 0.0);
    c4Packed_.assign(small && hasQuartic_ ? P * P : 0, 0.0);
    rowStart_.assign(small ? 0 : P + 1, 0);
    cubicEnd_.assign(small ? 0 : P, 0);
    column_.clear();
    value_.clear();
    std::size_t p = 0;
    for (int i = 0; i < n; ++i)
        for (int j = i; j < n; ++j, ++p) {
            c2Packed_[p] = c2_[idx(i, j)];
            if (!small) rowStart_[p] = static_cast<int>(column_.size());
            for (int k = 0; k < n && hasCubic_; ++k) {
                const double c = c3_[idx(i, j, k)];
                if (small) c3Packed_[p * static_cast<std::size_t>(n) + static_cast<std::size_t>(k)] = c;
                else if (c != 0.0) { column_.push_back(k); value_.push_back(c); }
            }
            if (!small) cubicEnd_[p] = static_cast<int>(column_.size());
            if (!hasQuartic_) continue;
            std::size_t r = 0;
            for (int k = 0; k < n; ++k)
                for (int l = k; l < n; ++l, ++r) {
                    // Both orderings (k, l) and (l, k) of the dense sum, as
                    // stored (a tensor symmetric only to rounding stays so).
                    const double c = k == l ? c4_[idx(i, j, k, l)] : c4_[idx(i, j, k, l)] + c4_[idx(i, j, l, k)];
                    if (small) c4Packed_[r * P + p] = c;  // by columns r: the pairs p contiguous
                    else if (c != 0.0) { column_.push_back(static_cast<int>(r)); value_.push_back(c); }
                }
        }
    if (!small) rowStart_[P] = static_cast<int>(column_.size());
    useThree_ = n == 3 && hasQuartic_ && !hasCubic_;
    if (useThree_) {
        // Halving is exact, so 0.5 C4 here gives the fixed-size path's 0.5 y
        // bit for bit.
        for (std::size_t k = 0; k < 36; ++k) three_[k] = 0.5 * c4Packed_[k];
        for (std::size_t k = 0; k < 6; ++k) {
            three_[36 + k] = c2Packed_[k];
            three_[42 + k] = 0.5 * c2Packed_[k];
        }
    }
}

namespace {

constexpr double sixth = 1.0 / 6.0, twelfth = 1.0 / 12.0;

}  // namespace

// Per pair (i <= j), with C3q = C3_ijk q_k and C4qq = C4_ijkl q_k q_l, the
// three homogeneous parts of degree d = 2, 3, 4 have Hessians h2 = C2,
// h3 = C3q, h4 = C4qq/2, gradients h_d q/(d - 1) and values g_d.q/d:
//   H = h2 + h3 + h4,  g = c1 + (h2 + h3/2 + h4/3) q,
//   E = c0 + c1.q + q.(h2/2 + h3/6 + h4/12).q.
// Fixed size N: every loop bound is a constant (unrolled, in registers).
template <int N>
void EnergyPolynomial::evaluateSmall(const double* q, double& energy, double* g, double* H,
                                     Eigen::Index hStride) const
{
    constexpr int P = N * (N + 1) / 2;
    double qq[P], h[P], gc[P], ec[P];
    int p = 0;
    for (int k = 0; k < N; ++k)
        for (int l = k; l < N; ++l) qq[p++] = q[k] * q[l];
    const double* c2 = c2Packed_.data();
    if (hasQuartic_ && !hasCubic_) {
        // The shell's energy: y = C4qq over all pairs at once, by columns
        // (independent sums, vectorised), then h = C2 + y/2, and the
        // gradient and energy weights C2 + y/6 and C2/2 + y/24.
        const double* c4 = c4Packed_.data();
        double y[P];
        for (p = 0; p < P; ++p) y[p] = c4[p] * qq[0];
        for (int r = 1; r < P; ++r)
            for (p = 0; p < P; ++p) y[p] += c4[r * P + p] * qq[r];
        for (p = 0; p < P; ++p) {
            h[p] = c2[p] + 0.5 * y[p];
            gc[p] = c2[p] + sixth * y[p];
            ec[p] = 0.5 * c2[p] + (1.0 / 24.0) * y[p];
        }
    } else {
        for (p = 0; p < P; ++p) {
            h[p] = c2[p];
            gc[p] = c2[p];
            ec[p] = 0.5 * c2[p];
        }
        if (hasCubic_) {
            const double* c3 = c3Packed_.data();
            for (p = 0; p < P; ++p) {
                double s = 0.0;
                for (int k = 0; k < N; ++k) s += c3[p * N + k] * q[k];
                h[p] += s;
                gc[p] += 0.5 * s;
                ec[p] += sixth * s;
            }
        }
        if (hasQuartic_) {
            const double* c4 = c4Packed_.data();
            for (p = 0; p < P; ++p) {
                double s = 0.0;
                for (int r = 0; r < P; ++r) s += c4[r * P + p] * qq[r];
                const double h4 = 0.5 * s;
                h[p] += h4;
                gc[p] += h4 * (1.0 / 3.0);
                ec[p] += h4 * twelfth;
            }
        }
    }
    double gl[N];
    double e = c0_;
    for (int i = 0; i < N; ++i) {
        gl[i] = c1_[static_cast<std::size_t>(i)];
        e += gl[i] * q[i];
    }
    p = 0;
    for (int i = 0; i < N; ++i)
        for (int j = i; j < N; ++j, ++p) {
            H[i + j * hStride] = h[p];
            H[j + i * hStride] = h[p];
            if (i == j) {
                gl[i] += gc[p] * q[i];
                e += ec[p] * qq[p];
            } else {
                gl[i] += gc[p] * q[j];
                gl[j] += gc[p] * q[i];
                e += 2.0 * ec[p] * qq[p];
            }
        }
    for (int i = 0; i < N; ++i) g[i] = gl[i];
    energy = e;
}

namespace {

// Two doubles operated on together (GCC/Clang vector extension: each
// operation is the IEEE operation on both lanes, one SSE2 instruction on
// x86-64, two scalar ones where there is no such unit).
typedef double Pair __attribute__((vector_size(16)));

Pair loadPair(const double* p)
{
    Pair v;
    std::memcpy(&v, p, sizeof v);
    return v;
}

}  // namespace

// N = 3, quartic, no cubic (the paper's shell): evaluateSmall<3>'s branch for
// it, the same operations in the same order, so the same bits (h4 = 0.5 y
// from halved coefficients; third * h4 and twelfth * h4 are sixth * y and
// y/24 exactly, the constants differing by a factor of two). Written on
// pairs of doubles: the six index pairs of the Hessian are three Pairs, the
// 6 x 6 contraction 18 Pair multiply-adds. Left to itself the compiler
// vectorised the generic code only in part (248 instructions per call under
// callgrind, scratch arrays on the stack, a run-time division by 24 that
// -frounding-math keeps), and this kernel written on scalars to 188-222
// depending on its surroundings; on Pairs it is 190, plus 21 in evaluate().
void EnergyPolynomial::evaluateThree(const double* q, double& energy, double* g, double* H,
                                     Eigen::Index hStride) const
{
    constexpr double third = 1.0 / 3.0;
    const double* c4 = three_.data();  // 6 x 6 by columns: H4 = c4 qq
    const double* c2 = c4 + 36;
    const double* c2half = c2 + 6;
    const double q0 = q[0], q1 = q[1], q2 = q[2];
    // Pairs (0,0), (0,1), (0,2), (1,1), (1,2), (2,2); Pair k holds 2k, 2k + 1.
    const double qq[6] = {q0 * q0, q0 * q1, q0 * q2, q1 * q1, q1 * q2, q2 * q2};
    Pair h4[3];
    for (int k = 0; k < 3; ++k) h4[k] = loadPair(c4 + 2 * k) * qq[0];
    for (int r = 1; r < 6; ++r)
        for (int k = 0; k < 3; ++k) h4[k] += loadPair(c4 + 6 * r + 2 * k) * qq[r];
    Pair h[3], gc[3], ec[3];
    for (int k = 0; k < 3; ++k) {
        const Pair c = loadPair(c2 + 2 * k);
        h[k] = c + h4[k];
        gc[k] = c + third * h4[k];
        ec[k] = loadPair(c2half + 2 * k) + twelfth * h4[k];
    }
    // Everything read before the first store (g and H may alias the
    // coefficients as far as the compiler knows). g0, g1 together:
    // ((c1 + gc_0j q0) + gc_1j q1) + gc_2j q2 as the generic code sums.
    const double* c1 = c1_.data();
    const Pair g01 = ((loadPair(c1) + gc[0] * q0) + Pair{gc[0][1], gc[1][1]} * q1) + Pair{gc[1][0], gc[2][0]} * q2;
    const double g2 = ((c1[2] + gc[1][0] * q0) + gc[2][0] * q1) + gc[2][1] * q2;
    double e = c0_;
    e += c1[0] * q0;
    e += c1[1] * q1;
    e += c1[2] * q2;
    e += ec[0][0] * qq[0];
    e += 2.0 * ec[0][1] * qq[1];
    e += 2.0 * ec[1][0] * qq[2];
    e += ec[1][1] * qq[3];
    e += 2.0 * ec[2][0] * qq[4];
    e += ec[2][1] * qq[5];
    g[0] = g01[0];
    g[1] = g01[1];
    g[2] = g2;
    energy = e;
    double* H1 = H + hStride;
    double* H2 = H1 + hStride;
    H[0] = h[0][0];
    H[1] = h[0][1];
    H[2] = h[1][0];
    H1[0] = h[0][1];
    H1[1] = h[1][1];
    H1[2] = h[2][0];
    H2[0] = h[1][0];
    H2[1] = h[2][0];
    H2[2] = h[2][1];
}

// Any size, the non-zero entries only. Not inlined: its 8 kB of stack
// scratch would otherwise give evaluate() a frame to set up (and 37
// instructions) on every call, the small sizes' too.
__attribute__((noinline)) void EnergyPolynomial::evaluateSparse(const double* q, double& energy, double* g,
                                                                double* H, Eigen::Index hStride) const
{
    const int n = n_;
    const int pairs = n * (n + 1) / 2;
    // Scratch (pairs + n doubles) on the stack up to N = 32, on the heap above
    // (where the O(N^4) work dwarfs one allocation).
    constexpr int stackN = 32;
    double stackWork[stackN * (stackN + 1) + stackN];
    std::vector<double> heapWork;
    double* work = stackWork;
    if (n > stackN) {
        heapWork.resize(static_cast<std::size_t>(n * (n + 1) + n));
        work = heapWork.data();
    }
    double* qq = work;
    double* gl = work + pairs;
    int p = 0;
    for (int k = 0; k < n; ++k)
        for (int l = k; l < n; ++l) qq[p++] = q[k] * q[l];
    double e = c0_;
    for (int i = 0; i < n; ++i) {
        gl[i] = c1_[static_cast<std::size_t>(i)];
        e += gl[i] * q[i];
    }
    const double* c2 = c2Packed_.data();
    const int* start = rowStart_.data();
    const int* cubicEnd = cubicEnd_.data();
    const int* column = column_.data();
    const double* value = value_.data();
    p = 0;
    for (int i = 0; i < n; ++i)
        for (int j = i; j < n; ++j, ++p) {
            double c3q = 0.0, c4qq = 0.0;
            for (int t = start[p]; t < cubicEnd[p]; ++t) c3q += value[t] * q[column[t]];
            for (int t = cubicEnd[p]; t < start[p + 1]; ++t) c4qq += value[t] * qq[column[t]];
            const double h4 = 0.5 * c4qq;
            const double hp = c2[p] + c3q + h4;
            const double gc = c2[p] + 0.5 * c3q + h4 * (1.0 / 3.0);
            const double ec = 0.5 * c2[p] + sixth * c3q + twelfth * h4;
            H[i + j * hStride] = hp;
            H[j + i * hStride] = hp;
            if (i == j) {
                gl[i] += gc * q[i];
                e += ec * qq[p];
            } else {
                gl[i] += gc * q[j];
                gl[j] += gc * q[i];
                e += 2.0 * ec * qq[p];
            }
        }
    for (int i = 0; i < n; ++i) g[i] = gl[i];
    energy = e;
}

void EnergyPolynomial::evaluate(const Eigen::Ref<const Eigen::VectorXd>& q, double& energy,
                                Eigen::Ref<Eigen::VectorXd> g, Eigen::Ref<Eigen::MatrixXd> H) const
{
    SNAPFOAM_ASSERT(q.size() == n_ && g.size() == n_ && H.rows() == n_ && H.cols() == n_,
                    "evaluate: argument sizes do not match the polynomial");
    const double* x = q.data();
    double* gd = g.data();
    double* Hd = H.data();
    const Eigen::Index s = H.outerStride();
    if (useThree_) {
        evaluateThree(x, energy, gd, Hd, s);
        return;
    }
    if (evaluateFixedSizeKernel(x, energy, gd, Hd, s)) return;
    evaluateSparse(x, energy, gd, Hd, s);
}

bool EnergyPolynomial::evaluateFixedSizeKernel(const double* x, double& energy, double* gd, double* Hd,
                                               Eigen::Index s) const
{
    switch (n_) {
    case 0: energy = c0_; return true;
    case 1: evaluateSmall<1>(x, energy, gd, Hd, s); return true;
    case 2: evaluateSmall<2>(x, energy, gd, Hd, s); return true;
    case 3: evaluateSmall<3>(x, energy, gd, Hd, s); return true;
    case 4: evaluateSmall<4>(x, energy, gd, Hd, s); return true;
    case 5: evaluateSmall<5>(x, energy, gd, Hd, s); return true;
    case 6: evaluateSmall<6>(x, energy, gd, Hd, s); return true;
    case 7: evaluateSmall<7>(x, energy, gd, Hd, s); return true;
    case 8: evaluateSmall<8>(x, energy, gd, Hd, s); return true;
    default: return false;
    }
    static_assert(maxSmall == 8, "one case per fixed size");
}

void EnergyPolynomial::evaluateFixedSize(const Eigen::Ref<const Eigen::VectorXd>& q, double& energy,
                                         Eigen::Ref<Eigen::VectorXd> g, Eigen::Ref<Eigen::MatrixXd> H) const
{
    SNAPFOAM_ASSERT(q.size() == n_ && g.size() == n_ && H.rows() == n_ && H.cols() == n_,
                    "evaluateFixedSize: argument sizes do not match the polynomial");
    SNAPFOAM_ASSERT(n_ <= maxSmall, "evaluateFixedSize: only for at most 8 coordinates");
    evaluateFixedSizeKernel(q.data(), energy, g.data(), H.data(), H.outerStride());
}

double EnergyPolynomial::value(const Eigen::Ref<const Eigen::VectorXd>& q) const
{
    double e;
    Eigen::VectorXd g(n_);
    Eigen::MatrixXd H(n_, n_);
    evaluate(q, e, g, H);
    return e;
}

Eigen::VectorXd EnergyPolynomial::gradient(const Eigen::Ref<const Eigen::VectorXd>& q) const
{
    double e;
    Eigen::VectorXd g(n_);
    Eigen::MatrixXd H(n_, n_);
    evaluate(q, e, g, H);
    return g;
}

Eigen::MatrixXd EnergyPolynomial::hessian(const Eigen::Ref<const Eigen::VectorXd>& q) const
{
    double e;
    Eigen::VectorXd g(n_);
    Eigen::MatrixXd H(n_, n_);
    evaluate(q, e, g, H);
    return H;
}

Eigen::MatrixXd EnergyPolynomial::hessianDirectionalDerivative(const Eigen::Ref<const Eigen::VectorXd>& q,
                                                               const Eigen::Ref<const Eigen::VectorXd>& v) const
{
    SNAPFOAM_ASSERT(q.size() == n_ && v.size() == n_, "sizes do not match the polynomial");
    Eigen::MatrixXd T = Eigen::MatrixXd::Zero(n_, n_);
    for (int i = 0; i < n_; ++i)
        for (int k = 0; k < n_; ++k) {
            double s = 0.0;
            for (int j = 0; j < n_; ++j) {
                double c = c3_[idx(i, j, k)];
                for (int l = 0; l < n_; ++l) c += c4_[idx(i, j, k, l)] * q[l];
                s += c * v[j];
            }
            T(i, k) = s;
        }
    return T;
}

Eigen::VectorXd EnergyPolynomial::gradientTermMagnitudes(const Eigen::Ref<const Eigen::VectorXd>& q) const
{
    SNAPFOAM_ASSERT(q.size() == n_, "state has the wrong size");
    EnergyPolynomial a(*this);
    for (auto* t : {&a.c1_, &a.c2_, &a.c3_, &a.c4_})
        for (double& v : *t) v = std::abs(v);
    a.pack();
    return a.gradient(q.cwiseAbs());
}

EnergyPolynomial EnergyPolynomial::scaled(const Eigen::Ref<const Eigen::VectorXd>& s) const
{
    SNAPFOAM_ASSERT(s.size() == n_, "scale has the wrong size");
    EnergyPolynomial p(*this);
    for (int i = 0; i < n_; ++i) {
        p.c1_[idx(i)] *= s[i];
        for (int j = 0; j < n_; ++j) {
            p.c2_[idx(i, j)] *= s[i] * s[j];
            for (int k = 0; k < n_; ++k) {
                p.c3_[idx(i, j, k)] *= s[i] * s[j] * s[k];
                for (int l = 0; l < n_; ++l) p.c4_[idx(i, j, k, l)] *= s[i] * s[j] * s[k] * s[l];
            }
        }
    }
    p.pack();
    return p;
}

namespace {

double factorial(int n)
{
    double f = 1.0;
    for (int i = 2; i <= n; ++i) f *= i;
    return f;
}

// Coefficient of prod q^powers in 1/d! T[q,...,q] for a symmetric tensor:
// the number of index orderings d!/prod(powers!) times T at one ordering / d!.
double monomialCoefficient(const std::vector<int>& powers, double tensorEntry)
{
    double denom = 1.0;
    for (int p : powers) denom *= factorial(p);
    return tensorEntry / denom;
}

}  // namespace

std::vector<Monomial> EnergyPolynomial::monomials(double relativeTolerance) const
{
    std::vector<Monomial> out;
    const auto n = static_cast<std::size_t>(n_);
    auto emit = [&](const std::vector<int>& indices, double entry, double scale) {
        std::vector<int> powers(n, 0);
        for (int i : indices) ++powers[static_cast<std::size_t>(i)];
        const double c = monomialCoefficient(powers, entry);
        if (std::abs(c) > relativeTolerance * scale && c != 0.0) out.push_back({powers, c});
    };
    auto maxAbs = [](const std::vector<double>& v) {
        double m = 0;
        for (double x : v) m = std::max(m, std::abs(x));
        return m;
    };
    if (c0_ != 0.0) out.push_back({std::vector<int>(n, 0), c0_});
    const double s1 = maxAbs(c1_), s2 = maxAbs(c2_), s3 = maxAbs(c3_), s4 = maxAbs(c4_);
    for (int i = 0; i < n_; ++i) emit({i}, c1_[idx(i)], s1);
    for (int i = 0; i < n_; ++i)
        for (int j = i; j < n_; ++j) emit({i, j}, c2_[idx(i, j)], s2);
    for (int i = 0; i < n_; ++i)
        for (int j = i; j < n_; ++j)
            for (int k = j; k < n_; ++k) emit({i, j, k}, c3_[idx(i, j, k)], s3);
    for (int i = 0; i < n_; ++i)
        for (int j = i; j < n_; ++j)
            for (int k = j; k < n_; ++k)
                for (int l = k; l < n_; ++l) emit({i, j, k, l}, c4_[idx(i, j, k, l)], s4);
    return out;
}

void EnergyPolynomial::print(std::ostream& os, const std::vector<std::string>& names) const
{
    SNAPFOAM_ASSERT(static_cast<int>(names.size()) == n_, "one name per coordinate");
    for (const auto& m : monomials()) {
        os << std::setw(24) << std::setprecision(16) << std::scientific << m.coefficient;
        bool any = false;
        for (std::size_t j = 0; j < m.powers.size(); ++j) {
            if (m.powers[j] == 0) continue;
            os << ' ' << names[j];
            if (m.powers[j] > 1) os << '^' << m.powers[j];
            any = true;
        }
        if (!any) os << " (constant)";
        os << '\n';
    }
}

}  // namespace snapfoam::shell
