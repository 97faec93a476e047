// SPDX-License-Identifier: GPL-3.0-or-later
#include "homotopy/TotalDegreeHomotopy.hpp"

#include "core/Error.hpp"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <sstream>

namespace snapfoam::shell {

using cd = std::complex<double>;

void HomotopyOptions::validate() const
{
    requirePositive(maxPaths, "homotopy maxPaths");
    requirePositive(initialStep, "homotopy initialStep");
    requirePositive(maxStep, "homotopy maxStep");
    requirePositive(minStep, "homotopy minStep");
    requirePositive(correctorTolerance, "homotopy correctorTolerance");
    requirePositive(endgameStart, "homotopy endgameStart");
    requirePositive(infinityTolerance, "homotopy infinityTolerance");
    requirePositive(realTolerance, "homotopy realTolerance");
    requirePositive(singularCondition, "homotopy singularCondition");
    if (!(minStep <= initialStep && initialStep <= maxStep && maxStep < 1.0))
        throw InputError("homotopy steps must satisfy minStep <= initialStep <= maxStep < 1");
    if (!(endgameStart < 0.1)) throw InputError("homotopy endgameStart must be below 0.1");
    if (correctorIterations < 1) throw InputError("homotopy correctorIterations must be >= 1");
    if (retries < 0) throw InputError("homotopy retries must be >= 0");
}

int HomotopyResult::realRoots() const
{
    int n = 0;
    for (const auto& r : roots) n += r.real ? 1 : 0;
    return n;
}

std::string HomotopyResult::summary() const
{
    std::ostringstream os;
    os << totalDegree << " paths: " << nonsingularPaths << " to nonsingular roots ("
       << realRoots() << " distinct real roots of " << roots.size() << " finite), "
       << singularPaths << " to singular roots, " << infinitePaths << " to infinity, "
       << failedPaths << " failed";
    if (retrackedPaths) os << " (" << retrackedPaths << " tracked again)";
    if (completedByConjugation) os << " (" << completedByConjugation << " roots completed by conjugation)";
    os << "; " << (complete() ? "complete" : "INCOMPLETE");
    return os.str();
}

namespace {

struct Settings {
    double initialStep, maxStep, minStep, tolerance;
    int iterations;
    double contraction = 0.5;  // a Newton step must shrink by this factor
};

enum class End { Finite, Infinite, Failed };

struct PathEnd {
    End end = End::Failed;
    Eigen::VectorXcd X;
    std::string why;
};

// H(X, t) = (1 - t) gamma G^h + t F^h with the patch a.X = 1 as a last row.
class Homotopy {
public:
    Homotopy(const GradientSystem& system, cd gamma, Eigen::VectorXcd patch)
        : f_(system), gamma_(gamma), a_(std::move(patch)), n_(system.size())
    {
    }

    // Square system value (N + 1) and Jacobian; optionally dH/dt.
    void evaluate(const Eigen::VectorXcd& X, double t, Eigen::VectorXcd& H, Eigen::MatrixXcd& A,
                  Eigen::VectorXcd* Ht) const
    {
        Eigen::VectorXcd F, G(n_);
        Eigen::MatrixXcd FX, GX = Eigen::MatrixXcd::Zero(n_, n_ + 1);
        f_.evaluateHomogeneous(X, F, &FX);
        const cd x0 = X[0];
        for (int i = 0; i < n_; ++i) {
            const int d = f_.degrees()[static_cast<std::size_t>(i)];
            const cd xi = X[i + 1];
            cd xd = 1.0, x0d = 1.0, xdm = 1.0, x0dm = 1.0;
            for (int k = 0; k < d; ++k) {
                xd *= xi;
                x0d *= x0;
                if (k < d - 1) {
                    xdm *= xi;
                    x0dm *= x0;
                }
            }
            G[i] = xd - x0d;
            GX(i, i + 1) = double(d) * xdm;
            GX(i, 0) = -double(d) * x0dm;
        }
        H.resize(n_ + 1);
        A.resize(n_ + 1, n_ + 1);
        H.head(n_) = (1.0 - t) * gamma_ * G + t * F;
        H[n_] = (a_.transpose() * X)(0) - 1.0;  // a^T X, not Eigen's conjugating dot
        A.topRows(n_) = (1.0 - t) * gamma_ * GX + t * FX;
        A.row(n_) = a_.transpose();
        if (Ht) {
            Ht->resize(n_ + 1);
            Ht->head(n_) = F - gamma_ * G;
            (*Ht)[n_] = 0.0;
        }
    }

    Eigen::VectorXcd tangent(const Eigen::VectorXcd& X, double t) const
    {
        Eigen::VectorXcd H, Ht;
        Eigen::MatrixXcd A;
        evaluate(X, t, H, A, &Ht);
        return A.partialPivLu().solve(-Ht);
    }

    // Newton at fixed t; true when |dX| <= tol |X| within the iterations.
    bool correct(Eigen::VectorXcd& X, double t, const Settings& s) const
    {
        Eigen::VectorXcd H;
        Eigen::MatrixXcd A;
        double previous = 1e300;
        for (int it = 0; it < s.iterations; ++it) {
            evaluate(X, t, H, A, nullptr);
            const Eigen::VectorXcd dX = A.partialPivLu().solve(-H);
            if (!dX.allFinite()) return false;
            X += dX;
            const double step = dX.norm();
            if (step <= s.tolerance * X.norm()) return true;
            if (step > s.contraction * previous) return false;  // not contracting
            previous = step;
        }
        return false;
    }

    PathEnd track(Eigen::VectorXcd X, double tStart, double tEnd, const Settings& s) const
    {
        PathEnd out;
        double t = tStart, h = s.initialStep;
        int successes = 0;
        for (long steps = 0; t < tEnd; ++steps) {
            if (steps > 200000) {
                out.why = "more than 200000 steps at t = " + std::to_string(t);
                return out;
            }
            h = std::min(h, tEnd - t);
            // RK4 predictor
            const Eigen::VectorXcd k1 = tangent(X, t);
            const Eigen::VectorXcd k2 = tangent(X + 0.5 * h * k1, t + 0.5 * h);
            const Eigen::VectorXcd k3 = tangent(X + 0.5 * h * k2, t + 0.5 * h);
            const Eigen::VectorXcd k4 = tangent(X + h * k3, t + h);
            Eigen::VectorXcd Xn = X + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
            if (Xn.allFinite() && correct(Xn, t + h, s)) {
                X = Xn;
                t += h;
                if (++successes >= 3) {
                    h = std::min(2.0 * h, s.maxStep);
                    successes = 0;
                }
            } else {
                h *= 0.5;
                successes = 0;
                if (h < s.minStep) {
                    out.why = "step below minStep at t = " + std::to_string(t);
                    return out;
                }
            }
        }
        out.X = X;
        out.end = End::Finite;
        return out;
    }

private:
    const GradientSystem& f_;
    cd gamma_;
    Eigen::VectorXcd a_;
    int n_;
};

// sigma_max of the terms' magnitudes over sigma_min of their sum: large when
// the Jacobian is singular relative to the size of what it is made of.
double conditionNumber(const GradientSystem& f, const Eigen::VectorXcd& x, const Eigen::MatrixXcd& J)
{
    const Eigen::JacobiSVD<Eigen::MatrixXcd> svd(J);
    const auto& s = svd.singularValues();
    const Eigen::JacobiSVD<Eigen::MatrixXd> magnitude(f.jacobianMagnitude(x));
    const double size = std::max(s[0], magnitude.singularValues()[0]);
    return s[s.size() - 1] > 0 ? size / s[s.size() - 1] : 1e300;
}

// Newton on F(x) = 0 from the endgame point; the best iterate is kept.
HomotopyRoot refine(const GradientSystem& f, Eigen::VectorXcd x, const HomotopyOptions& o)
{
    HomotopyRoot r;
    Eigen::VectorXcd F;
    Eigen::MatrixXcd J;
    const auto relative = [&](const Eigen::VectorXcd& v) {
        f.evaluate(v, F, &J);
        const double size = 1.0 + (J.cwiseAbs() * v.cwiseAbs()).maxCoeff();
        return F.cwiseAbs().maxCoeff() / size;
    };
    double best = relative(x);
    Eigen::VectorXcd bestX = x;
    bool converged = false;
    for (int it = 0; it < 40 && !converged; ++it) {
        f.evaluate(x, F, &J);
        const Eigen::VectorXcd dx = J.partialPivLu().solve(-F);
        if (!dx.allFinite()) break;
        x += dx;
        const double res = relative(x);
        if (res < best) {
            best = res;
            bestX = x;
        }
        converged = dx.norm() <= 1e-13 * (1.0 + x.norm());
    }
    // At rounding level the step may not shrink below 1e-13 (a condition of
    // 1e4 amplifies the residual's round-off): a residual at rounding level
    // is convergence too; singularity is then the condition number's call.
    converged = converged || best <= 1e-13;
    f.evaluate(bestX, F, &J);
    r.x = bestX;
    r.residual = best;
    r.condition = conditionNumber(f, bestX, J);
    r.singular = !converged || r.condition > o.singularCondition;
    double imag = 0.0;
    for (int j = 0; j < r.x.size(); ++j) imag = std::max(imag, std::abs(r.x[j].imag()));
    // A singular root is known to about the square root of the precision.
    r.real = imag <= (r.singular ? std::max(o.realTolerance, 1e-5) : o.realTolerance) * (1.0 + r.x.norm());
    if (r.real) r.x = r.x.real().cast<cd>();
    return r;
}

bool sameRoot(const Eigen::VectorXcd& a, const Eigen::VectorXcd& b, double tolerance)
{
    return (a - b).norm() <= tolerance * (1.0 + std::max(a.norm(), b.norm()));
}

// Two ill-conditioned non-real roots (condition > 1e5: far out, |x| in the
// thousands of the scaled coordinates) closer than 1e-8 cannot be told apart
// in double precision: one cluster of multiplicity 2, not path jumping. Real
// roots (the equilibria) never: two paths at one real root is path jumping,
// which may have lost another real root (seen 0.05 N from a fold).
bool indistinguishable(const HomotopyRoot& a, const HomotopyRoot& b)
{
    return !a.real && !b.real && std::max(a.condition, b.condition) > 1e5;
}

}  // namespace

namespace {

HomotopyResult runHomotopy(const GradientSystem& system, const HomotopyOptions& options)
{
    const auto t0 = std::chrono::steady_clock::now();
    HomotopyResult result;
    result.totalDegree = system.totalDegree();
    if (result.totalDegree > options.maxPaths)
        throw InputError("homotopy: total degree " + std::to_string(result.totalDegree)
                         + " paths exceeds maxPaths " + std::to_string(options.maxPaths)
                         + " (fewer coordinates, or raise maxPaths)");
    const int n = system.size();
    std::mt19937_64 rng(options.seed);
    std::uniform_real_distribution<double> angle(0.0, 2.0 * M_PI), unit(-1.0, 1.0);
    const cd gamma = std::polar(1.0, angle(rng));
    Eigen::VectorXcd patch(n + 1);
    for (int j = 0; j <= n; ++j) patch[j] = cd(unit(rng), unit(rng));

    const Homotopy homotopy(system, gamma, patch);
    const auto startPoint = [&](long index) {
        Eigen::VectorXcd X(n + 1);
        X[0] = 1.0;
        for (int i = 0; i < n; ++i) {
            const int d = system.degrees()[static_cast<std::size_t>(i)];
            X[i + 1] = std::polar(1.0, 2.0 * M_PI * double(index % d) / d);
            index /= d;
        }
        return Eigen::VectorXcd(X / (patch.transpose() * X)(0));
    };
    const Settings base{options.initialStep, options.maxStep, options.minStep,
                        options.correctorTolerance, options.correctorIterations};
    const auto settingsFor = [&](int attempt) {
        Settings s = base;
        for (int k = 0; k < attempt; ++k) {
            s.initialStep /= 8;
            s.maxStep /= 8;
            // Smaller steps and a looser corrector: where the path is
            // ill-conditioned (cond ~ 1e8) Newton's round-off alone exceeds
            // 1e-9 of |X| and no step is small enough; path jumping that a
            // looser corrector allows is caught by the duplicate check.
            s.tolerance *= 30;
            s.contraction = 0.7;
            s.minStep = std::min(s.minStep, s.initialStep * 1e-6);
        }
        return s;
    };

    const long paths = static_cast<long>(result.totalDegree);
    std::vector<PathEnd> ends(static_cast<std::size_t>(paths));
    std::vector<HomotopyRoot> endRoots(static_cast<std::size_t>(paths));
    std::vector<int> attempts(static_cast<std::size_t>(paths), 0);
    // Endgame: from t = 1 - kEndgameZone the path is sampled at s = 1 - t
    // halving down to endgameStart. A path to a nonsingular root converges
    // like s; one to a singular root (multiple, or at infinity, where x0 -> 0)
    // like s^(1/m) with a Jacobian degrading as s -> 0, so Newton there is
    // allowed to converge linearly (contraction 0.9, more iterations). A path
    // whose tracking stops inside the zone ends at its last sample, and x0
    // shrinking geometrically over the last samples (each ratio < 0.95) marks
    // it as going to infinity even before |x0| / |X| < infinityTolerance.
    constexpr double kEndgameZone = 0.1;
    const auto run = [&](long p) {
        const std::size_t k = static_cast<std::size_t>(p);
        const Settings settings = settingsFor(attempts[k]);
        PathEnd end = homotopy.track(startPoint(p), 0.0, 1.0 - kEndgameZone, settings);
        if (end.end == End::Finite) {
            Settings relaxed = settings;
            relaxed.contraction = 0.9;
            relaxed.iterations = std::max(10, settings.iterations);
            relaxed.tolerance = std::max(settings.tolerance, 1e-8);
            std::vector<double> x0;  // |x0| / |X| at each sample
            x0.push_back(std::abs(end.X[0]) / end.X.norm());
            for (double sample = kEndgameZone / 2; sample >= options.endgameStart / 1.0001; sample /= 2) {
                const PathEnd next = homotopy.track(end.X, 1.0 - 2 * sample, 1.0 - sample, relaxed);
                if (next.end != End::Finite) break;  // the last good sample stands
                end.X = next.X;
                x0.push_back(std::abs(end.X[0]) / end.X.norm());
            }
            bool shrinking = x0.size() >= 6 && x0.back() < 1e-2;
            for (std::size_t i = x0.size() >= 6 ? x0.size() - 5 : 0; shrinking && i < x0.size(); ++i)
                shrinking = x0[i] < 0.95 * x0[i - 1];
            if (x0.back() < options.infinityTolerance || shrinking)
                end.end = End::Infinite;
            else
                endRoots[k] = refine(system, end.X.tail(n) / end.X[0], options);
        }
        ends[k] = end;
    };
    for (long p = 0; p < paths; ++p) run(p);

    // Path jumping: two paths at the same nonsingular root. Track them (and
    // failed paths) again with smaller steps.
    for (int attempt = 1; attempt <= options.retries; ++attempt) {
        std::vector<long> again;
        for (long p = 0; p < paths; ++p) {
            const std::size_t k = static_cast<std::size_t>(p);
            if (ends[k].end == End::Failed) {
                again.push_back(p);
                continue;
            }
            if (ends[k].end != End::Finite || endRoots[k].singular) continue;
            for (long q = 0; q < p; ++q) {
                const std::size_t m = static_cast<std::size_t>(q);
                if (ends[m].end == End::Finite && !endRoots[m].singular
                    && sameRoot(endRoots[k].x, endRoots[m].x, 1e-8)
                    && !indistinguishable(endRoots[k], endRoots[m])) {
                    again.push_back(p);
                    if (attempts[m] < attempt) again.push_back(q);
                }
            }
        }
        if (again.empty()) break;
        std::sort(again.begin(), again.end());
        again.erase(std::unique(again.begin(), again.end()), again.end());
        for (long p : again) {
            attempts[static_cast<std::size_t>(p)] = attempt;
            ++result.retrackedPaths;
            run(p);
        }
    }

    // Account for every path; distinct roots (nonsingular once each, singular
    // clustered with a multiplicity).
    for (long p = 0; p < paths; ++p) {
        const std::size_t k = static_cast<std::size_t>(p);
        if (ends[k].end == End::Failed) {
            ++result.failedPaths;
            result.failures.push_back("path " + std::to_string(p) + ": " + ends[k].why);
            continue;
        }
        if (ends[k].end == End::Infinite) {
            ++result.infinitePaths;
            continue;
        }
        const HomotopyRoot& r = endRoots[k];
        bool merged = false;
        for (auto& known : result.roots) {
            const double tolerance = (r.singular || known.singular) ? 1e-4 : 1e-8;
            if (!sameRoot(known.x, r.x, tolerance)) continue;
            if (!r.singular && !known.singular && !indistinguishable(r, known)) {
                ++result.failedPaths;  // unresolved path jumping
                result.failures.push_back("path " + std::to_string(p)
                                          + ": ends at a nonsingular root another path reached"
                                            " (path jumping not resolved by tracking again)");
            } else {
                if (!known.singular) {  // its first path was counted as nonsingular
                    --result.nonsingularPaths;
                    ++result.singularPaths;
                    known.singular = true;
                }
                ++known.multiplicity;
                ++result.singularPaths;
            }
            merged = true;
            break;
        }
        if (merged) continue;
        result.roots.push_back(r);
        if (r.singular)
            ++result.singularPaths;
        else
            ++result.nonsingularPaths;
    }
    // Conjugate completion (the system has real coefficients).
    const std::size_t found = result.roots.size();
    for (std::size_t i = 0; i < found; ++i) {
        const HomotopyRoot& r = result.roots[i];
        if (r.real) continue;
        const Eigen::VectorXcd conjugate = r.x.conjugate();
        bool present = false;
        for (const auto& other : result.roots)
            present = present || sameRoot(other.x, conjugate, r.singular ? 1e-4 : 1e-8);
        if (present) continue;
        HomotopyRoot c = refine(system, conjugate, options);
        c.multiplicity = r.multiplicity;
        result.roots.push_back(c);
        ++result.completedByConjugation;
        if (result.infinitePaths >= c.multiplicity) {
            result.infinitePaths -= c.multiplicity;
            (c.singular ? result.singularPaths : result.nonsingularPaths) += c.multiplicity;
        } else {
            result.failures.push_back("a root completed by conjugation has no path to account for it");
            ++result.failedPaths;
        }
    }
    result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return result;
}

}  // namespace

HomotopyResult solveByTotalDegreeHomotopy(const GradientSystem& system, const HomotopyOptions& options)
{
    options.validate();
    // A path that still fails after being tracked again with smaller steps is
    // a path of this gamma: the whole homotopy is run again with another
    // gamma and patch (a single path cannot be: with another gamma it may
    // end elsewhere and the accounting would not hold), up to kRuns times.
    // The first run that accounts for every path is the result; roots the
    // earlier runs found (Newton-verified) that it lacks would mean a wrong
    // accounting and are added with a failure each, so it is then incomplete.
    constexpr int kRuns = 3;
    HomotopyResult best;
    std::vector<HomotopyRoot> earlier;
    double seconds = 0;
    for (int run = 0; run < kRuns; ++run) {
        HomotopyOptions o = options;
        o.seed = options.seed + 7919u * static_cast<unsigned>(run);
        HomotopyResult r = runHomotopy(system, o);
        seconds += r.seconds;
        if (run == 0 || r.failedPaths < best.failedPaths) best = r;
        if (r.complete()) break;
        for (const auto& root : r.roots) earlier.push_back(root);
    }
    for (const auto& root : earlier) {
        bool present = false;
        for (const auto& known : best.roots)
            present = present || sameRoot(known.x, root.x, (root.singular || known.singular) ? 1e-4 : 1e-6);
        if (present || root.singular) continue;
        best.roots.push_back(root);
        ++best.failedPaths;
        best.failures.push_back("a root found with another gamma that this run's paths did not reach");
    }
    best.seconds = seconds;
    return best;
}

}  // namespace snapfoam::shell
