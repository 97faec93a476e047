// SPDX-License-Identifier: GPL-3.0-or-later
// Speed of the reduced shell model (a benchmark, not a test): one energy +
// gradient + Hessian evaluation, the full tip-load sweep with every
// equilibrium (601 loads), and locating F1/F2 at the folds, on the paper's
// shell and on hard cases; before and after side by side in one run:
//
//  * evaluation: EnergyPolynomial::evaluate (symmetric packed tensors,
//    fixed-size code up to 8 coordinates, its own kernel at N = 3) against a
//    copy of the former dense kernel (all N^4 entries of the quartic,
//    run-time loops) on the same coefficients; at N = 3 on the paper's shell
//    also against the generic fixed-size kernel the N = 3 kernel replaced
//    (EnergyPolynomial::evaluateFixedSize), the three in turn in three rounds;
//  * thresholds: locateBistabilityThresholds (the stable branches followed to
//    their folds, Newton at each fold, no sweep) against
//    findBistabilityThresholds with the former dense 601-load sweep; both
//    must give the same F1, F2.
//
// Then the growth with the number of coordinates N (3, 5, 8, 12; the paper's
// terms plus x^4, x^3 y^2, x^2 y^4, x^5, ... with coefficients 1/(a! b!)):
// model build, one evaluation (both kernels), F2 by following the stable
// branch of the unloaded state to its fold (followStableBranchToFold, which
// needs no exhaustive solve: beyond 3 coordinates EquilibriumFinder does not
// apply) and one Newton solve of the fold system alone (FoldLocator, from
// the exact fold with q and F both perturbed by 1%).
//
// Every timing is the median of repeats of the thread's CPU time (the
// machine may be shared: wall time would count other jobs' slices). With an
// argument DIR it also writes DIR/energy.json (the coefficient tensors) and
// DIR/cpp.json (these timings) for bench/numpyReference.py, which times a
// plain numpy implementation of the same model on the same coefficients.
#include "core/Error.hpp"
#include "core/Json.hpp"
#include "equilibria/EquilibriumStudy.hpp"
#include "equilibria/LoadSweep.hpp"
#include "equilibria/LocalMinimiser.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <functional>
#include <optional>
#include <vector>

using namespace snapfoam::shell;

namespace {

double threadSeconds()
{
    timespec t{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

double medianSeconds(const std::function<void()>& f, int repeats)
{
    std::vector<double> t;
    for (int r = 0; r < repeats; ++r) {
        const double t0 = threadSeconds();
        f();
        t.push_back(threadSeconds() - t0);
    }
    std::sort(t.begin(), t.end());
    return t[t.size() / 2];
}

// The evaluation kernel as it was before the packed form (commit 21ae525,
// EnergyPolynomial::evaluate): dense tensors, run-time loops over all
// indices. Same coefficients, read through the public accessors.
class DenseReference {
public:
    explicit DenseReference(const EnergyPolynomial& p)
        : n_(p.size()), c0_(p.constant()), hasCubic_(p.hasCubicTerms()), hasQuartic_(p.hasQuarticTerms())
    {
        const int n = n_;
        for (int i = 0; i < n; ++i) {
            c1_.push_back(p.linear(i));
            for (int j = 0; j < n; ++j) {
                c2_.push_back(p.quadratic(i, j));
                for (int k = 0; k < n; ++k) {
                    c3_.push_back(p.cubic(i, j, k));
                    for (int l = 0; l < n; ++l) c4_.push_back(p.quartic(i, j, k, l));
                }
            }
        }
    }

    __attribute__((noinline)) void evaluate(const Eigen::Ref<const Eigen::VectorXd>& q, double& energy,
                                            Eigen::Ref<Eigen::VectorXd> g, Eigen::Ref<Eigen::MatrixXd> H) const
    {
        SNAPFOAM_ASSERT(q.size() == n_ && g.size() == n_ && H.rows() == n_ && H.cols() == n_,
                        "evaluate: argument sizes do not match the polynomial");
        const int n = n_;
        double e = c0_;
        for (int i = 0; i < n; ++i) {
            double gi = c1_[idx(i)];
            e += c1_[idx(i)] * q[i];
            for (int j = 0; j < n; ++j) {
                double c4qq = 0.0, c3q = 0.0;
                if (hasQuartic_) {
                    for (int k = 0; k < n; ++k) {
                        const double* row = &c4_[idx(i, j, k, 0)];
                        double s = 0.0;
                        for (int l = 0; l < n; ++l) s += row[l] * q[l];
                        c4qq += s * q[k];
                    }
                }
                if (hasCubic_)
                    for (int k = 0; k < n; ++k) c3q += c3_[idx(i, j, k)] * q[k];
                const double c2 = c2_[idx(i, j)];
                H(i, j) = c2 + c3q + 0.5 * c4qq;
                gi += (c2 + 0.5 * c3q + c4qq / 6.0) * q[j];
                e += (0.5 * c2 + c3q / 6.0 + c4qq / 24.0) * q[i] * q[j];
            }
            g[i] = gi;
        }
        energy = e;
    }

private:
    std::size_t idx(int i) const { return static_cast<std::size_t>(i); }
    std::size_t idx(int i, int j) const { return static_cast<std::size_t>(i * n_ + j); }
    std::size_t idx(int i, int j, int k) const { return static_cast<std::size_t>((i * n_ + j) * n_ + k); }
    std::size_t idx(int i, int j, int k, int l) const
    {
        return static_cast<std::size_t>(((i * n_ + j) * n_ + k) * n_ + l);
    }

    int n_;
    double c0_;
    std::vector<double> c1_, c2_, c3_, c4_;
    bool hasCubic_, hasQuartic_;
};

// The fixed-size packed kernel the N = 3 kernel replaced for the paper's
// shell (EnergyPolynomial::evaluateSmall<3>, unchanged since 37b040b), through
// the library's own entry to it.
struct FixedSizePath {
    const EnergyPolynomial& p;
    void evaluate(const Eigen::Ref<const Eigen::VectorXd>& q, double& energy, Eigen::Ref<Eigen::VectorXd> g,
                  Eigen::Ref<Eigen::MatrixXd> H) const
    {
        p.evaluateFixedSize(q, energy, g, H);
    }
};

// Seconds per evaluation of both kernels at q (q[0] varies so nothing is hoisted);
// also the largest relative difference between them.
struct EvalTiming {
    double packed, dense, difference;
};

// Seconds per evaluation of any kernel with evaluate(q, e, g, H) at q, as in
// timeEvaluation.
template <class Kernel>
double secondsPerEvaluation(const Kernel& kernel, Eigen::VectorXd q, int evals)
{
    const Eigen::Index n = q.size();
    Eigen::VectorXd g(n);
    Eigen::MatrixXd H(n, n);
    double e = 0, sink = 0;
    const double t = medianSeconds([&] {
                         for (int k = 0; k < evals; ++k) {
                             q[0] += 1e-12;
                             kernel.evaluate(q, e, g, H);
                             sink += e + g[0] + H(n - 1, n - 1);
                         }
                     }, 7) / evals;
    if (sink == 42.0) std::printf(" ");
    return t;
}

EvalTiming timeEvaluation(const EnergyPolynomial& p, Eigen::VectorXd q, int evals)
{
    const int n = p.size();
    const DenseReference dense(p);
    Eigen::VectorXd g(n), g2(n);
    Eigen::MatrixXd H(n, n), H2(n, n);
    double e = 0, e2 = 0;
    p.evaluate(q, e, g, H);
    dense.evaluate(q, e2, g2, H2);
    EvalTiming t{0, 0, 0};
    t.difference = std::max({std::abs(e - e2) / std::max(std::abs(e2), 1e-300), (g - g2).norm() / g2.norm(),
                             (H - H2).norm() / H2.norm()});
    t.packed = secondsPerEvaluation(p, q, evals);
    t.dense = secondsPerEvaluation(dense, q, evals);
    return t;
}

void writeEnergyJson(const std::string& path, const ShellEnergyModel& m, const Eigen::VectorXd& tip)
{
    namespace json = snapfoam::shell::json;
    const auto& p = m.total();
    const int n = p.size();
    // Flat row-major coefficient arrays, as bench/numpyReference.py reads them.
    json::Json c2 = json::Json::array(), c3 = json::Json::array(), c4 = json::Json::array();
    Eigen::VectorXd c1(n);
    for (int i = 0; i < n; ++i) c1[i] = p.linear(i);
    for (int i = 0; i < n * n; ++i) c2.push_back(json::number(p.quadratic(i / n, i % n)));
    for (int i = 0; i < n * n * n; ++i) c3.push_back(json::number(p.cubic(i / (n * n), (i / n) % n, i % n)));
    for (int i = 0; i < n * n * n * n; ++i)
        c4.push_back(json::number(p.quartic(i / (n * n * n), (i / (n * n)) % n, (i / n) % n, i % n)));
    json::Json out;
    out["n"] = n;
    out["c0"] = json::number(p.constant());
    out["c1"] = json::array(c1);
    out["c2"] = c2;
    out["c3"] = c3;
    out["c4"] = c4;
    out["scale"] = json::array(m.coordinateScale());
    out["tip"] = json::array(tip);
    json::writeFile(path, out, -1);
}

// F2 of a model from its unloaded minimum u (q0 = u in model coordinates):
// the stable branch followed to its fold, and one fold Newton solve alone from
// q and F 1% off; thread CPU medians of `repeats`. `failure` says why not.
struct FoldTiming {
    std::optional<FoldPoint> F2;
    int steps = 0;
    double followSeconds = 0, newtonSeconds = 0;
    std::string failure;
};

FoldTiming timeFold(const ShellEnergyModel& m, const Eigen::VectorXd& tip, const MinimiserResult& u,
                    const Eigen::VectorXd& q0, int repeats)
{
    FoldTiming t;
    try {
        if (!u.converged) throw ConvergenceError("no unloaded minimum: " + u.message);
        t.followSeconds =
            medianSeconds([&] { t.F2 = followStableBranchToFold(m, tip, q0, 0.0, 60.0, &t.steps); }, repeats);
        if (!t.F2) throw ConvergenceError("no fold below 60 N");
        const FoldLocator locator(m, tip);
        const Eigen::VectorXd qp = 1.01 * t.F2->q;
        FoldPoint f;
        t.newtonSeconds = medianSeconds([&] { f = locator.locate(qp, 0.99 * t.F2->load); }, repeats);
        if (std::abs(f.load - t.F2->load) > 1e-8 * t.F2->load)
            throw ConvergenceError("the perturbed Newton found another fold, F = " + std::to_string(f.load));
        t.F2->iterations = f.iterations;
    } catch (const std::exception& e) {
        t.failure = e.what();
    }
    return t;
}

struct CaseTiming {
    std::string name;
    double build = 0, sweep = 0, denseThresholds = 0, fastThresholds = 0;
    EvalTiming eval{0, 0, 0};
    double F1 = -1, F2 = -1, fastF1 = -1, fastF2 = -1;
    int equilibria = 0;
};

CaseTiming timeCase(const std::string& name, const ShellParameters& p, int order, double maxLoad)
{
    CaseTiming c;
    c.name = name;
    c.build = medianSeconds([&] { ShellEnergyModel m(p, Kinematics::paperAnsatz(), order); }, 5);
    const ShellEnergyModel model(p, Kinematics::paperAnsatz(), order);
    const EquilibriumFinder finder(model);
    const Eigen::VectorXd tip = shallowTipLoadDirection(model);
    c.eval = timeEvaluation(model.total(), Eigen::Vector3d(13.3, -39.3, -10.4), 1000000);

    LoadSweepResult sweep;
    c.sweep = medianSeconds([&] { sweep = sweepLoad(finder, tip, 0.0, maxLoad, 601); }, 9);
    c.equilibria = static_cast<int>(sweep.points.size());
    BistabilityThresholds t, f;
    c.denseThresholds = medianSeconds([&] { t = findBistabilityThresholds(model, finder, tip, 60.0, 601); }, 9);
    c.fastThresholds = medianSeconds([&] { f = locateBistabilityThresholds(model, finder, tip, 60.0); }, 31);
    if (t.snapBack) c.F1 = t.snapBack->load;
    if (t.snapThrough) c.F2 = t.snapThrough->load;
    if (f.snapBack) c.fastF1 = f.snapBack->load;
    if (f.snapThrough) c.fastF2 = f.snapThrough->load;
    return c;
}

// The paper's three terms, then x^4, x^3 y^2, x^2 y^4, x^5, x^4 y^2, x^3 y^4,
// x^2 y^6, x^6, x^5 y^2, ... with coefficients 1/(a! b!).
Kinematics richerAnsatz(int n)
{
    std::vector<PolynomialTerm> terms = Kinematics::paperAnsatz().terms();
    const int extra[][2] = {{4, 0}, {3, 2}, {2, 4}, {5, 0}, {4, 2}, {3, 4}, {2, 6}, {6, 0}, {5, 2}};
    const auto factorial = [](int k) {
        double f = 1;
        for (int i = 2; i <= k; ++i) f *= i;
        return f;
    };
    for (const auto& ab : extra) {
        if (static_cast<int>(terms.size()) >= n) break;
        terms.push_back({"x" + std::to_string(ab[0]) + "y" + std::to_string(ab[1]), ab[0], ab[1],
                         1.0 / (factorial(ab[0]) * factorial(ab[1]))});
    }
    SNAPFOAM_ASSERT(static_cast<int>(terms.size()) == n, "richer ansatz: too many coordinates asked");
    return Kinematics(terms);
}

}  // namespace

int main(int argc, char** argv)
{
    const ShellParameters paper = ShellParameters::paper();
    ShellParameters flat = paper;
    flat.natural.h1 = 1e-6;
    std::vector<CaseTiming> cases{timeCase("paper, Airy order 8", paper, 8, 40.0),
                                  timeCase("paper, Airy order 20", paper, 20, 40.0),
                                  timeCase("flat plate (h1 -> 0)", flat, 8, 40.0),
                                  timeCase("paper, loads to 1e5 N", paper, 8, 1e5)};
    std::printf("Thread CPU time, median of repeats. eval: one energy + gradient + Hessian (3 coordinates);\n"
                "F1/F2: both thresholds, before = dense 601-load sweep + Newton at the folds, after = branches "
                "followed to the folds + Newton (no sweep).\n\n");
    std::printf("%-22s %9s %10s %10s %9s %10s %10s %7s %7s %12s %12s %9s\n", "case", "build ms", "eval ns",
                "eval ns", "sweep ms", "F1/F2 ms", "F1/F2 ms", "ratio", "equil.", "F1 N", "F2 N", "|dF| N");
    std::printf("%-22s %9s %10s %10s %9s %10s %10s %7s %7s %12s %12s %9s\n", "", "", "before", "after", "601",
                "before", "after", "", "", "", "", "");
    for (const auto& c : cases) {
        const double dF = std::max(std::abs(c.F1 - c.fastF1), std::abs(c.F2 - c.fastF2));
        std::printf("%-22s %9.3f %10.1f %10.1f %9.3f %10.3f %10.3f %6.1fx %7d %12.8f %12.8f %9.1e\n",
                    c.name.c_str(), 1e3 * c.build, 1e9 * c.eval.dense, 1e9 * c.eval.packed, 1e3 * c.sweep,
                    1e3 * c.denseThresholds, 1e3 * c.fastThresholds, c.denseThresholds / c.fastThresholds,
                    c.equilibria, c.F1, c.F2, dF);
    }
    std::printf("(F1, F2 = -1: absent, the flat plate is not bistable; |dF|: largest difference between the "
                "two threshold paths;\n eval before/after relative difference at most %.1e)\n\n",
                std::max({cases[0].eval.difference, cases[1].eval.difference, cases[2].eval.difference}));

    // N = 3 on the paper's shell: the three kernels in turn, three times, and
    // whether this kernel and the former fixed-size one give the same bits.
    {
        const ShellEnergyModel m(paper, Kinematics::paperAnsatz(), 8);
        const EnergyPolynomial& p = m.total();
        const DenseReference dense(p);
        const FixedSizePath former{p};
        const Eigen::VectorXd scale = m.coordinateScale();
        int identical = 0, states = 0;
        for (const Eigen::Vector3d& qs : {Eigen::Vector3d(13.3, -39.3, -10.4), Eigen::Vector3d(0.1, 0.2, 0.3),
                                          Eigen::Vector3d(-5.0, 30.0, 40.0), Eigen::Vector3d(-1e3, 2e-3, 7.0)}) {
            for (const Eigen::VectorXd& q : {Eigen::VectorXd(qs), Eigen::VectorXd(qs.cwiseProduct(scale))}) {
                Eigen::VectorXd g(3), g2(3);
                Eigen::MatrixXd H(3, 3), H2(3, 3);
                double e = 0, e2 = 0;
                p.evaluate(q, e, g, H);
                former.evaluate(q, e2, g2, H2);
                identical += e == e2 && g == g2 && H == H2;
                ++states;
            }
        }
        std::printf("One evaluation at N = 3 (paper, Airy order 8), ns, each kernel in turn, three rounds:\n");
        std::printf("%8s %12s %12s %12s\n", "round", "dense", "fixed-size", "N = 3");
        std::printf("%8s %12s %12s %12s\n", "", "(before)", "(37b040b)", "(now)");
        const Eigen::VectorXd q = Eigen::Vector3d(13.3, -39.3, -10.4);
        for (int round = 1; round <= 3; ++round)
            std::printf("%8d %12.1f %12.1f %12.1f\n", round, 1e9 * secondsPerEvaluation(dense, q, 1000000),
                        1e9 * secondsPerEvaluation(former, q, 1000000), 1e9 * secondsPerEvaluation(p, q, 1000000));
        std::printf("(now = EnergyPolynomial::evaluate; e, g, H bit for bit those of the former fixed-size kernel at "
                    "%d of %d states)\n\n", identical, states);
    }

    // Growth with the number of coordinates.
    std::printf("Growth with N (paper shell, Airy order 8, richer ansatz):\n");
    std::printf("%4s %9s %11s %11s %7s %10s %6s %10s %6s %12s\n", "N", "build ms", "eval ns", "eval ns", "ratio",
                "F2 ms", "steps", "fold us", "iter.", "F2 N");
    std::printf("%4s %9s %11s %11s %7s %10s %6s %10s %6s %12s\n", "", "", "before", "after", "", "follow",
                "", "Newton", "", "");
    Eigen::VectorXd unloaded3;
    {
        const ShellEnergyModel m(paper, Kinematics::paperAnsatz(), 8);
        unloaded3 = locateBistabilityThresholds(m, EquilibriumFinder(m), shallowTipLoadDirection(m), 60.0).unloaded.q;
    }
    for (int n : {3, 5, 8, 12}) {
        const Kinematics k = richerAnsatz(n);
        const double build = medianSeconds([&] { ShellEnergyModel m(paper, k, 8); }, 3);
        const ShellEnergyModel m(paper, k, 8);
        const Eigen::VectorXd tip = shallowTipLoadDirection(m), scale = m.coordinateScale();
        // The unloaded state: Newton from the paper's, padded with zeros.
        Eigen::VectorXd start = Eigen::VectorXd::Zero(n);
        start.head(3) = unloaded3;
        const MinimiserResult u = minimiseLoadedEnergy(m.total().scaled(scale), Eigen::VectorXd::Zero(n),
                                                       start.cwiseQuotient(scale), MinimiserOptions{});
        const Eigen::VectorXd q0 = u.x.cwiseProduct(scale);
        const EvalTiming ev = timeEvaluation(m.total(), q0, n <= 5 ? 500000 : (n <= 8 ? 100000 : 20000));
        const FoldTiming ft = timeFold(m, tip, u, q0, 9);
        const auto& [F2, steps, followSeconds, newtonSeconds, failure] = ft;
        if (failure.empty())
            std::printf("%4d %9.2f %11.1f %11.1f %6.1fx %10.3f %6d %10.1f %6d %12.6f\n", n, 1e3 * build,
                        1e9 * ev.dense, 1e9 * ev.packed, ev.dense / ev.packed, 1e3 * followSeconds, steps,
                        1e6 * newtonSeconds, F2->iterations, F2->load);
        else
            std::printf("%4d %9.2f %11.1f %11.1f %6.1fx   failed: %.90s\n", n, 1e3 * build, 1e9 * ev.dense,
                        1e9 * ev.packed, ev.dense / ev.packed, failure.c_str());
    }
    std::printf("(F2 follow: the stable branch of the unloaded state followed to its fold and the fold located;\n"
                " fold Newton: the extended system grad E = F g, H v = 0, l.v = 1 alone, from q and F 1%% off)\n");

    // Growth with N for the converged ansatz of docs/model.md 7.1: the complete
    // Legendre family x^2 P_n(2x/Lx - 1) P_m(2y/Ly), n + m <= d - 2, m even.
    // The unloaded state by Newton from q = 0 (the natural shape), its branch
    // followed to F2 as above. SNAPFOAM_BENCH_MAX_DEGREE limits the degrees
    // (default 12: N = 36; degree 14, N = 49, builds in about a minute).
    int maxDegree = 12;
    if (const char* e = std::getenv("SNAPFOAM_BENCH_MAX_DEGREE")) maxDegree = std::atoi(e);
    std::printf("\nGrowth with N, Legendre family of complete degree d (paper shell, Airy order 8):\n");
    std::printf("%3s %4s %10s %11s %11s %10s %6s %10s %6s %12s\n", "d", "N", "build ms", "eval ns", "eval ns",
                "F2 ms", "steps", "fold us", "iter.", "F2 N");
    std::printf("%3s %4s %10s %11s %11s %10s %6s %10s %6s %12s\n", "", "", "", "before", "after", "follow", "",
                "Newton", "", "");
    for (int d : {3, 5, 8, 10, 12, 14}) {
        if (d > maxDegree) break;
        std::vector<PolynomialTerm> terms;
        if (d < 4) terms.push_back({"p0_2", 2, 0, 0.5, 0, 2});
        for (int deg = 2; deg <= d; ++deg)
            for (int m = 0; m <= deg - 2; m += 2)
                terms.push_back({"p" + std::to_string(deg - 2 - m) + "_" + std::to_string(m), 2, 0, 0.5, deg - 2 - m, m});
        const Kinematics k(terms, {}, Planform{});
        const int n = k.size();
        const double build = medianSeconds([&] { ShellEnergyModel m(paper, k, 8); }, d <= 8 ? 3 : 1);
        const ShellEnergyModel m(paper, k, 8);
        const Eigen::VectorXd tip = shallowTipLoadDirection(m), scale = m.coordinateScale();
        const MinimiserResult u = minimiseLoadedEnergy(m.total().scaled(scale), Eigen::VectorXd::Zero(n),
                                                       Eigen::VectorXd::Zero(n), MinimiserOptions{});
        const Eigen::VectorXd q0 = u.x.cwiseProduct(scale);
        const EvalTiming ev = timeEvaluation(m.total(), q0, n <= 8 ? 100000 : (n <= 20 ? 5000 : 500));
        const FoldTiming ft = timeFold(m, tip, u, q0, n <= 12 ? 5 : 1);
        const auto& [F2, steps, followSeconds, newtonSeconds, failure] = ft;
        if (failure.empty())
            std::printf("%3d %4d %10.1f %11.1f %11.1f %10.3f %6d %10.1f %6d %12.6f\n", d, n, 1e3 * build,
                        1e9 * ev.dense, 1e9 * ev.packed, 1e3 * followSeconds, steps, 1e6 * newtonSeconds,
                        F2->iterations, F2->load);
        else
            std::printf("%3d %4d %10.1f %11.1f %11.1f   failed: %.90s\n", d, n, 1e3 * build, 1e9 * ev.dense,
                        1e9 * ev.packed, failure.c_str());
        std::fflush(stdout);
    }
    std::printf("(F2 at each degree against docs/model/ansatz-legendre.csv, Airy order 8: the same model)\n");

    if (argc > 1) {
        const std::string dir = argv[1];
        const ShellEnergyModel model(paper, Kinematics::paperAnsatz(), 8);
        writeEnergyJson(dir + "/energy.json", model, shallowTipLoadDirection(model));
        namespace json = snapfoam::shell::json;
        json::Json timing;
        timing["eval_s"] = json::number(cases[0].eval.packed);
        timing["eval_dense_s"] = json::number(cases[0].eval.dense);
        timing["sweep_s"] = json::number(cases[0].sweep);
        timing["thresholds_s"] = json::number(cases[0].fastThresholds);
        timing["thresholds_dense_s"] = json::number(cases[0].denseThresholds);
        timing["equilibria"] = cases[0].equilibria;
        timing["F1"] = json::number(cases[0].F1);
        timing["F2"] = json::number(cases[0].F2);
        json::writeFile(dir + "/cpp.json", timing);
    }
    return 0;
}
