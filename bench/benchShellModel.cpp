// SPDX-License-Identifier: GPL-3.0-or-later
// Speed of the reduced shell model (a benchmark, not a test): one energy +
// gradient + Hessian evaluation, the full tip-load sweep with every
// equilibrium (601 loads), and locating F1/F2 at the folds, on the paper's
// shell and on hard cases. Each timing is the median of repeats. With an
// argument DIR it also writes DIR/energy.json (the coefficient tensors) and
// DIR/cpp.json (these timings) for bench/numpyReference.py, which times a
// plain numpy implementation of the same model on the same coefficients.
#include "equilibria/EquilibriumStudy.hpp"
#include "equilibria/LoadSweep.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <functional>
#include <vector>

using namespace snapfoam::shell;
using Clock = std::chrono::steady_clock;

namespace {

double medianSeconds(const std::function<void()>& f, int repeats)
{
    std::vector<double> t;
    for (int r = 0; r < repeats; ++r) {
        const auto t0 = Clock::now();
        f();
        t.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
    }
    std::sort(t.begin(), t.end());
    return t[t.size() / 2];
}

void writeEnergyJson(const std::string& path, const ShellEnergyModel& m, const Eigen::VectorXd& tip)
{
    const auto& p = m.total();
    const int n = p.size();
    std::ofstream os(path);
    os.precision(17);
    os << "{\"n\": " << n << ", \"c0\": " << p.constant() << ", \"c1\": [";
    for (int i = 0; i < n; ++i) os << (i ? "," : "") << p.linear(i);
    os << "], \"c2\": [";
    for (int i = 0; i < n * n; ++i) os << (i ? "," : "") << p.quadratic(i / n, i % n);
    os << "], \"c3\": [";
    for (int i = 0; i < n * n * n; ++i) os << (i ? "," : "") << p.cubic(i / (n * n), (i / n) % n, i % n);
    os << "], \"c4\": [";
    for (int i = 0; i < n * n * n * n; ++i)
        os << (i ? "," : "") << p.quartic(i / (n * n * n), (i / (n * n)) % n, (i / n) % n, i % n);
    os << "], \"scale\": [";
    const Eigen::VectorXd s = m.coordinateScale();
    for (int i = 0; i < n; ++i) os << (i ? "," : "") << s[i];
    os << "], \"tip\": [";
    for (int i = 0; i < n; ++i) os << (i ? "," : "") << tip[i];
    os << "]}\n";
}

struct CaseTiming {
    std::string name;
    double build, eval, sweep, thresholds, F1, F2;
    int equilibria;
};

CaseTiming timeCase(const std::string& name, const ShellParameters& p, int order, double maxLoad)
{
    CaseTiming c{name, 0, 0, 0, 0, -1, -1, 0};
    c.build = medianSeconds([&] { ShellEnergyModel m(p, Kinematics::paperAnsatz(), order); }, 5);
    const ShellEnergyModel model(p, Kinematics::paperAnsatz(), order);
    const EquilibriumFinder finder(model);
    const Eigen::VectorXd tip = shallowTipLoadDirection(model);

    // Energy + gradient + Hessian, q varying so nothing is hoisted.
    const int evals = 2000000;
    Eigen::VectorXd q = Eigen::Vector3d(13.3, -39.3, -10.4), g(3);
    Eigen::MatrixXd H(3, 3);
    double sink = 0, e = 0;
    c.eval = medianSeconds([&] {
                 for (int k = 0; k < evals; ++k) {
                     q[0] += 1e-9;
                     model.total().evaluate(q, e, g, H);
                     sink += e + g[0] + H(2, 2);
                 }
             }, 5) / evals;
    if (sink == 42.0) std::printf(" ");

    LoadSweepResult sweep;
    c.sweep = medianSeconds([&] { sweep = sweepLoad(finder, tip, 0.0, maxLoad, 601); }, 9);
    c.equilibria = static_cast<int>(sweep.points.size());
    BistabilityThresholds t;
    c.thresholds = medianSeconds([&] { t = findBistabilityThresholds(model, finder, tip, 60.0, 601); }, 9);
    if (t.snapBack) c.F1 = t.snapBack->load;
    if (t.snapThrough) c.F2 = t.snapThrough->load;
    return c;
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
    std::printf("%-24s %10s %12s %12s %12s %8s %10s %10s\n", "case", "build ms", "eval ns", "sweep ms",
                "F1/F2 ms", "equil.", "F1 N", "F2 N");
    for (const auto& c : cases)
        std::printf("%-24s %10.3f %12.1f %12.3f %12.3f %8d %10.5f %10.5f\n", c.name.c_str(), 1e3 * c.build,
                    1e9 * c.eval, 1e3 * c.sweep, 1e3 * c.thresholds, c.equilibria, c.F1, c.F2);
    if (argc > 1) {
        const std::string dir = argv[1];
        const ShellEnergyModel model(paper, Kinematics::paperAnsatz(), 8);
        writeEnergyJson(dir + "/energy.json", model, shallowTipLoadDirection(model));
        std::ofstream os(dir + "/cpp.json");
        os.precision(10);
        os << "{\"eval_s\": " << cases[0].eval << ", \"sweep_s\": " << cases[0].sweep
           << ", \"thresholds_s\": " << cases[0].thresholds << ", \"equilibria\": " << cases[0].equilibria
           << ", \"F1\": " << cases[0].F1 << ", \"F2\": " << cases[0].F2 << "}\n";
    }
    return 0;
}
