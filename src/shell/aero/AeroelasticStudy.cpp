// SPDX-License-Identifier: GPL-3.0-or-later
#include "aero/AeroelasticStudy.hpp"
#include "aero/StaggeredGain.hpp"

#include "core/Error.hpp"
#include "core/Format.hpp"
#include "core/Json.hpp"
#include "equilibria/Continuation.hpp"
#include "equilibria/Equilibria.hpp"
#include "loads/LoadModel.hpp"
#include "numerics/SymmetricSpectrum.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <functional>
#include <iomanip>
#include <map>
#include <sstream>

namespace snapfoam::shell {

void AeroelasticStudyOptions::validate() const
{
    requirePositive(density, "continuation density");
    requirePositive(velocityMax, "continuation Umax");
    requirePositive(solveVelocityMin, "continuation solveVelocityMin");
    if (solveVelocityMin >= velocityMax)
        throw InputError("continuation: solveVelocityMin (" + std::to_string(solveVelocityMin)
                         + " m/s) must be below Umax (" + std::to_string(velocityMax) + " m/s)");
    requirePositive(modelTolerance, "continuation modelTolerance");
    requirePositive(velocityTolerance, "continuation velocityTolerance");
    requirePositive(verifyTolerance, "continuation verifyTolerance");
    requirePositive(verifyMatchDistance, "continuation verifyMatchDistance");
    requirePositive(distinctBranchDistance, "continuation distinctBranchDistance");
    requirePositive(trustRadius, "continuation trustRadius");
    if (!(extendLookahead >= 0 && extendLookahead <= 2))
        throw InputError("continuation: extendLookahead must be in [0, 2] (a fraction of the distance to the nearest solve)");
    if (verifyPointsPerBranch < 0 || verifyPointsPerBranch > 100)
        throw InputError("continuation: verifyPointsPerBranch must be in [0, 100]");
    if (maxExploreSamples < 0) throw InputError("continuation: maxExploreSamples must be >= 0");
    requireFinite(meshForceBias, "continuation meshForceBias");
    if (meshForceBias <= -1 || meshForceBias > 1) throw InputError("continuation: meshForceBias must be in (-1, 1]");
    if (!(meshForceBiasUncertainty >= 0) || meshForceBiasUncertainty > 1)
        throw InputError("continuation: meshForceBiasUncertainty must be in [0, 1]");
    if (modelTolerance >= 1) throw InputError("continuation: modelTolerance must be below 1 (a fraction)");
    if (shapeMetric != "coordinateScale" && shapeMetric != "surfaceSlope")
        throw InputError("continuation: shapeMetric '" + shapeMetric + "' is not known (coordinateScale or surfaceSlope)");
    if (fitWeights != "uniform" && fitWeights != "load")
        throw InputError("continuation: fitWeights '" + fitWeights + "' is not known (uniform or load)");
    process.validate();
}

AerodynamicModel makeAerodynamicModel(std::vector<AerodynamicSample> samples, const ShellEnergyModel& model,
                                      const AeroelasticStudyOptions& options)
{
    const Eigen::VectorXd scale = model.coordinateScale();
    GaussianProcessOptions process = options.process;
    if (options.fitWeights == "load" && !samples.empty()) {
        const Eigen::Index n = scale.size();
        Eigen::VectorXd share = Eigen::VectorXd::Zero(n);
        for (const auto& s : samples)
            if (s.forces.size() == n) share += (s.forces / s.lambda).cwiseProduct(scale).cwiseAbs2();
        process.outputWeights = Eigen::VectorXd::Ones(n + 2);
        if (share.sum() > 0) process.outputWeights.head(n) = static_cast<double>(n) * share / share.sum();
    }
    return AerodynamicModel(std::move(samples), scale,
                            ShapeMetric::named(options.shapeMetric, model.kinematics(), model.parameters().planform, scale),
                            process);
}

namespace {

// A dead load mu Q, Q fixed: the aerodynamic load frozen at one state.
class FrozenShape final : public LoadModel {
public:
    explicit FrozenShape(Eigen::VectorXd Q) : Q_(std::move(Q)) {}
    Eigen::VectorXd forces(const Eigen::Ref<const Eigen::VectorXd>&) const override { return Q_; }
    Eigen::MatrixXd forceJacobian(const Eigen::Ref<const Eigen::VectorXd>&) const override
    {
        return Eigen::MatrixXd::Zero(Q_.size(), Q_.size());
    }
    std::string name() const override { return "frozenLoad"; }

private:
    Eigen::VectorXd Q_;
};

// Everything a round needs about the shell, the model and the options.
class Study {
public:
    Study(const ShellEnergyModel& model, const AerodynamicModel& aero, const AeroelasticStudyOptions& options)
        : model_(model), aero_(aero), options_(options), scale_(model.coordinateScale()),
          energy_(model.total().scaled(scale_)), quad_(model.kinematics(), model.parameters().planform)
    {
        // The relative error of c is measured against |c|, floored at a tenth of
        // the samples' median |c| (a shell edge-on to the flow has c ~ 0, and
        // "relative to nothing" would ask for solves for ever).
        std::vector<double> sizes;
        for (const auto& s : aero.samples()) sizes.push_back((s.forces / s.lambda).cwiseProduct(scale_).norm());
        std::nth_element(sizes.begin(), sizes.begin() + sizes.size() / 2, sizes.end());
        errorFloor_ = 0.1 * sizes[sizes.size() / 2];
        try {
            finder_.emplace(model);
        } catch (const InputError&) {
            // not the paper-structured ansatz: no exhaustive frozen-load barrier
        }
    }

    double lambdaOf(double U) const { return 0.5 * options_.density * U * U; }
    /// Rotation of the centreline at the tip (rad).
    double tipRotation(const Eigen::VectorXd& q) const { return quad_.thetaAtTip.dot(q); }
    double velocityOf(double lambda) const { return lambda > 0 ? std::sqrt(2 * lambda / options_.density) : 0.0; }
    const Eigen::VectorXd& scale() const { return scale_; }

    // The model's relative error at q, or, beyond trustRadius from every
    // solve, at least the tolerance scaled by how far beyond.
    double modelError(const Eigen::VectorXd& q) const
    {
        const double size = aero_.forces(q).cwiseProduct(scale_).norm();
        const double sd = aero_.forcesStandardDeviation(q).cwiseProduct(scale_).norm() / std::max(size, errorFloor_);
        const double reach = distanceToSamples(q) / options_.trustRadius;
        return reach > 1 ? std::max(sd, options_.modelTolerance * reach) : sd;
    }
    // Trusted where the error is below tolerance, or so close to a solve that
    // another solve would only sample the remeshing noise again.
    bool trusted(const Eigen::VectorXd& q, double lambda) const
    {
        if (distanceToSamples(q) < 0.2 * options_.trustRadius) return true;
        const double e = modelError(q);
        return e <= options_.modelTolerance && 0.5 * velocityOf(lambda) * e <= options_.velocityTolerance;
    }

    // Hess E and lambda dc/dq in scaled coordinates: K = Hess E - lambda dc/dq.
    Eigen::MatrixXd shellStiffness(const Eigen::VectorXd& q) const { return energy_.hessian(q.cwiseQuotient(scale_)); }
    Eigen::MatrixXd aeroStiffness(const Eigen::VectorXd& q, double lambda) const
    {
        return lambda * scale_.asDiagonal() * aero_.forceJacobian(q) * scale_.asDiagonal();
    }
    Eigen::MatrixXd stiffness(const Eigen::VectorXd& q, double lambda) const
    {
        return shellStiffness(q) - aeroStiffness(q, lambda);
    }

    AeroBranchPoint point(const Eigen::VectorXd& q, double lambda) const
    {
        AeroBranchPoint p;
        p.q = q;
        p.lambda = lambda;
        p.velocity = velocityOf(lambda);
        p.drag = lambda * aero_.dragPerLambda(q);
        p.lift = lambda * aero_.liftPerLambda(q);
        const Eigen::Vector2d sd = aero_.dragLiftStandardDeviation(q);
        p.dragSd = std::abs(lambda) * sd[0];
        p.liftSd = std::abs(lambda) * sd[1];
        p.tipRotationDeg = tipRotation(q) * 180.0 / M_PI;
        const Eigen::MatrixXd H = shellStiffness(q), A = aeroStiffness(q, lambda);
        const Eigen::MatrixXd K = H - A;
        const Eigen::EigenSolver<Eigen::MatrixXd> eig(K, false);
        if (eig.info() != Eigen::Success)
            throw ConvergenceError("aeroelastic study: eigenvalues of the stiffness at U = "
                                   + std::to_string(p.velocity) + " m/s did not converge");
        p.smallestRealPart = eig.eigenvalues().real().minCoeff();
        p.complexPair = (eig.eigenvalues().imag().cwiseAbs().array() > 1e-9 * K.norm()).any();
        p.stable = p.smallestRealPart > 0;
        p.smallestSymmetric = smallestEigenvalue(0.5 * (K + K.transpose()), "aeroelastic study: symmetric stiffness");
        p.modelError = modelError(q);
        p.frozenLoadSmallestEigenvalue = smallestEigenvalue(H, "aeroelastic study: frozen-load Hessian");
        const StaggeredGain gain = staggeredGain(H, A);
        p.staggeredGain = gain.radius;
        p.staggeredGainDominantReal = gain.dominant.real();
        frozenLoadBarrier(p);
        return p;
    }

    // Hess E alone: the stiffness of the shell under a dead (frozen) load.
    double frozenLoadSmallestEigenvalue(const Eigen::VectorXd& q) const
    {
        return smallestEigenvalue(shellStiffness(q), "aeroelastic study: frozen-load Hessian");
    }

    // The branch's state at lambda near a guess between two of its points, for
    // the bisection of the frozen-load limit; nothing when Newton fails or
    // lands farther than a trace step from the guess (another branch).
    FrozenLoadProbe frozenLoadProbe() const
    {
        return [this](double lambda, const Eigen::VectorXd& guess) -> std::optional<std::pair<Eigen::VectorXd, double>> {
            const auto q = equilibriumAt(guess, lambda);
            if (!q || (*q - guess).cwiseQuotient(scale_).norm() > 0.1) return std::nullopt;
            return std::make_pair(*q, frozenLoadSmallestEigenvalue(*q));
        };
    }

    // Every equilibrium of the shell under lambda c(q) frozen (exhaustive): the
    // state itself is one of them; the barrier is to the lowest unstable one.
    void frozenLoadBarrier(AeroBranchPoint& p) const
    {
        if (!finder_ || !p.stable) return;
        const Eigen::VectorXd Q = p.lambda * aero_.forces(p.q);
        const EquilibriumSet set = finder_->solve(Q);
        auto energy = [&](const Eigen::VectorXd& q) { return model_.total().value(q) - Q.dot(q); };
        const double here = energy(p.q);
        double lowest = std::numeric_limits<double>::infinity();
        for (const auto& e : set.equilibria) {
            if (e.stable) ++p.frozenLoadStableStates;
            else lowest = std::min(lowest, energy(e.q));
        }
        if (std::isfinite(lowest)) p.frozenLoadBarrier = lowest - here;
    }
    bool exhaustiveBarrier() const { return finder_.has_value(); }

    // Any N: the equilibria of the frozen load mu Q (Q = lambda c(q) at this
    // state) traced by continuation from the state (mu = 1) both ways; where
    // the path crosses mu = 1 again it meets another equilibrium of the same
    // frozen load (Newton-polished there): an unstable one is a saddle the
    // barrier is measured to (the lowest), a stable one another stable state.
    // Not exhaustive: equilibria off this path are not seen. Returns why not,
    // when the trace fails.
    std::optional<std::string> frozenLoadBarrierByPath(AeroBranchPoint& p) const
    {
        // unloaded (lambda = 0): no load to freeze, no barrier of it
        if (!p.stable || !(p.lambda > 0)) return std::nullopt;
        // A state that is itself a saddle of its frozen load (held only by
        // -lambda dc/dq: past the frozen-load limit) has no barrier to climb:
        // 0, as the exhaustive search gives (it finds the state among the
        // unstable equilibria); the path from it would count it as stable.
        if (!(p.frozenLoadSmallestEigenvalue > 0)) {
            p.frozenLoadBarrier = 0;
            p.frozenLoadStableStates = 0;
            return std::nullopt;
        }
        const Eigen::VectorXd Q = p.lambda * aero_.forces(p.q);
        const Eigen::VectorXd Qs = Q.cwiseProduct(scale_);
        const FrozenShape load(Q);
        // The frozen load's own fold (where its saddle branch turns back) is
        // looked for up to 1.2 lambdaMax: a frozen pattern that folds only
        // beyond Umax gives no barrier (a larger range costs much: the shell
        // under hundreds of times the load is far outside the study).
        const double lambdaMax = lambdaOf(options_.velocityMax);
        const double muMax = std::clamp(1.2 * lambdaMax / p.lambda, 1.5, 1e4);
        ContinuationOptions o;
        o.lambdaMin = -muMax;
        o.lambdaMax = muMax;
        o.lambdaScale = std::max(1.0, muMax / 8);
        o.initialStep = 0.02;
        o.maxStep = 0.1;
        o.maxSteps = 1500;
        o.maxFolds = 4;
        o.stopOnFailure = true;
        auto energy = [&](const Eigen::VectorXd& q) { return model_.total().value(q) - Q.dot(q); };
        const double here = energy(p.q);
        double lowest = std::numeric_limits<double>::infinity();
        std::vector<Eigen::VectorXd> found{p.q};
        p.frozenLoadStableStates = 1;
        std::string failure;
        for (int direction : {+1, -1}) {
            o.initialDirection = direction;
            ContinuationResult r;
            try {
                r = continueEquilibria(model_, load, p.q, 1.0, o);
            } catch (const std::exception& e) {
                failure = e.what();
                continue;
            }
            if (r.stopReason.rfind("failed: ", 0) == 0) failure = r.stopReason;
            int crossings = 0;
            for (std::size_t i = 1; i < r.points.size(); ++i) {
                const double a = r.points[i - 1].lambda - 1, b = r.points[i].lambda - 1;
                if (!(a * b < 0)) continue;
                // the nearest crossings along the path (a richer ansatz's path
                // can wind through mu = 1 many times; each costs a Newton solve)
                if (++crossings > 4) break;
                Eigen::VectorXd x = (r.points[i - 1].q + a / (a - b) * (r.points[i].q - r.points[i - 1].q))
                                        .cwiseQuotient(scale_);
                // Newton at mu = 1, at most 0.5 scaled per step and never far
                // from the guess (a full step near a singular Hessian overflowed
                // the energy: a floating point exception under FOAM_SIGFPE).
                bool converged = false;
                const Eigen::VectorXd guess = x;
                const int n = static_cast<int>(x.size());
                Eigen::VectorXd G(n);
                Eigen::MatrixXd H(n, n);
                double value = 0;
                for (int it = 0; it < 15 && !converged; ++it) {
                    energy_.evaluate(x, value, G, H);  // one pass: the cost at 36 coordinates
                    const Eigen::VectorXd R = G - Qs;
                    if (!R.allFinite()) break;
                    converged = R.norm() < 1e-10 * (H.norm() * (x.norm() + 1) + Qs.norm());
                    if (converged) break;
                    const Eigen::VectorXd dx = H.fullPivLu().solve(R);
                    if (!dx.allFinite()) break;
                    x -= std::min(1.0, 0.5 / std::max(dx.norm(), 1e-300)) * dx;
                    if ((x - guess).norm() > 2 * (1 + guess.norm())) break;
                }
                if (!converged || !x.allFinite()) continue;
                const Eigen::VectorXd q = x.cwiseProduct(scale_);
                bool known = false;
                for (const auto& f : found) known = known || (f - q).cwiseQuotient(scale_).norm() < 1e-6 * (1 + x.norm());
                if (known) continue;
                found.push_back(q);
                const double smallest = smallestEigenvalue(H, "aeroelastic study: frozen-load Hessian");
                if (smallest > 0) ++p.frozenLoadStableStates;
                else lowest = std::min(lowest, energy(q));
            }
        }
        if (std::isfinite(lowest)) p.frozenLoadBarrier = lowest - here;
        if (!failure.empty() && !std::isfinite(lowest)) return failure;
        return std::nullopt;
    }

    // Newton on grad E(q) = lambda c(q) at fixed lambda (scaled coordinates).
    std::optional<Eigen::VectorXd> equilibriumAt(Eigen::VectorXd q, double lambda) const
    {
        for (int it = 0; it < 30; ++it) {
            const Eigen::VectorXd x = q.cwiseQuotient(scale_);
            const Eigen::VectorXd c = aero_.forces(q).cwiseProduct(scale_);
            const Eigen::VectorXd R = energy_.gradient(x) - lambda * c;
            const double size = energy_.hessian(x).norm() * (x.norm() + 1) + std::abs(lambda) * c.norm();
            if (!R.allFinite()) return std::nullopt;
            if (R.norm() < 1e-11 * size) return q;
            const Eigen::VectorXd dx = stiffness(q, lambda).fullPivLu().solve(R);
            if (!dx.allFinite()) return std::nullopt;
            const double step = std::min(1.0, 0.5 / std::max(dx.norm(), 1e-300));  // at most 0.5 scaled per step
            q -= (step * dx).cwiseProduct(scale_);
        }
        return std::nullopt;
    }

    // One trace from an equilibrium (q, lambda) in one direction of lambda.
    ContinuationResult trace(const Eigen::VectorXd& q, double lambda, int direction) const
    {
        ContinuationOptions o;
        o.lambdaScale = lambdaOf(options_.velocityMax) / 4;
        o.lambdaMin = -1e-9 * o.lambdaScale;
        o.lambdaMax = lambdaOf(options_.velocityMax);
        o.initialStep = 0.02;
        o.maxStep = 0.08;
        o.maxSteps = 20000;
        o.initialDirection = direction;
        o.stopOnFailure = true;  // a model wiggle must not end the study: the branch ends there, and is sampled
        o.stopAt = [this](const ContinuationPoint& p) { return !trusted(p.q, p.lambda); };
        return continueEquilibria(model_, aero_, q, lambda, o);
    }

    // Scaled distance from q to the polyline of a branch.
    double distanceToBranch(const Eigen::VectorXd& q, const AeroBranch& b) const
    {
        const Eigen::VectorXd x = q.cwiseQuotient(scale_);
        double best = 1e300;
        for (std::size_t i = 0; i < b.points.size(); ++i) {
            const Eigen::VectorXd a = b.points[i].q.cwiseQuotient(scale_);
            best = std::min(best, (x - a).norm());
            if (i + 1 < b.points.size()) {
                const Eigen::VectorXd d = b.points[i + 1].q.cwiseQuotient(scale_) - a;
                const double t = std::clamp(d.dot(x - a) / std::max(d.squaredNorm(), 1e-300), 0.0, 1.0);
                best = std::min(best, (x - a - t * d).norm());
            }
        }
        return best;
    }

    double distanceToSamples(const Eigen::VectorXd& q) const
    {
        return aero_.distanceToNearestSample(q);
    }

    // The best holding lambda of a solved shape and what it leaves unbalanced.
    std::pair<double, double> holding(const AerodynamicSample& s) const
    {
        const Eigen::VectorXd c = (s.forces / s.lambda).cwiseProduct(scale_);
        const Eigen::VectorXd g = energy_.gradient(s.q.cwiseQuotient(scale_));
        const double lambda = g.dot(c) / std::max(c.squaredNorm(), 1e-300);
        const double misalignment = (g - std::max(lambda, 0.0) * c).norm() / std::max(g.norm(), 1e-300);
        return {lambda > 0 ? velocityOf(lambda) : std::numeric_limits<double>::quiet_NaN(), misalignment};
    }

    // The coupled residual of a flow solve at its own shape and velocity.
    double coupledResidual(const AerodynamicSample& s) const
    {
        const Eigen::VectorXd F = s.forces.cwiseProduct(scale_);
        const Eigen::VectorXd R = energy_.gradient(s.q.cwiseQuotient(scale_)) - F;
        return R.norm() / std::max(F.norm(), 1e-300);
    }

    // Error bar of a fold's velocity: delta lambda / lambda = |psi.(delta c)| / |psi.c|
    // with psi the left null vector of K (first-order perturbation of the fold).
    FoldErrorBar foldError(const AeroBranchPoint& f) const
    {
        const Eigen::MatrixXd K = stiffness(f.q, f.lambda);
        const Eigen::JacobiSVD<Eigen::MatrixXd> svd(K, Eigen::ComputeFullU);
        const Eigen::VectorXd psi = svd.matrixU().col(K.rows() - 1);
        const Eigen::VectorXd c = aero_.forces(f.q).cwiseProduct(scale_);
        const double psic = std::max(std::abs(psi.dot(c)), 1e-300);
        auto relative = [&](const Eigen::VectorXd& sd) {
            return psi.cwiseProduct(sd.cwiseProduct(scale_)).norm() / psic;
        };
        FoldErrorBar e;
        // U ~ sqrt(lambda): half the relative error of lambda.
        e.model = 0.5 * f.velocity * relative(aero_.forcesStandardDeviation(f.q));
        e.noise = 0.5 * f.velocity * relative(aero_.forcesNoise());
        e.mesh = 0.5 * f.velocity * options_.meshForceBiasUncertainty / (1 + options_.meshForceBias);
        e.total = std::sqrt(e.model * e.model + e.noise * e.noise + e.mesh * e.mesh);
        return e;
    }

    AeroBranch branchFrom(const ContinuationResult& forward, const ContinuationResult* backward, int id,
                          const std::string& origin, std::vector<AeroFold>& folds) const
    {
        AeroBranch b;
        b.id = id;
        b.origin = origin;
        // segmentOf(i): the branch index of the segment a trace's fold after point i lies on
        auto addFolds = [&](const ContinuationResult& r, const std::function<int(int)>& segmentOf) {
            for (std::size_t k = 0; k < r.folds.size(); ++k) {
                AeroFold f;
                f.branch = id;
                f.segment = segmentOf(r.foldAfterPoint[k]);
                f.point = point(r.folds[k].q, r.folds[k].lambda);
                f.loadMaximum = r.foldIsMaximum[k] == 1;
                f.kind = f.loadMaximum ? "snapThrough" : "snapBack";
                f.error = foldError(f.point);
                f.velocityMeshCorrected = f.point.velocity / std::sqrt(1 + options_.meshForceBias);
                folds.push_back(f);
            }
        };
        std::string reasons;
        if (backward) {
            for (auto it = backward->points.rbegin(); it != backward->points.rend(); ++it)
                b.points.push_back(point(it->q, it->lambda));
            if (!b.points.empty()) b.points.pop_back();  // the seed, again first in `forward`
            const int nb = static_cast<int>(backward->points.size());
            // backward points j, j + 1 are branch points nb - 2 - j and nb - 1 - j
            addFolds(*backward, [nb](int j) { return nb - 2 - j; });
            reasons = "decreasing lambda: " + backward->stopReason + "; ";
            b.needsSamples = backward->stopReason == "stopAt" || backward->stopReason == "stopAt: the start point";
        }
        const int offset = static_cast<int>(b.points.size());
        for (const auto& p : forward.points) b.points.push_back(point(p.q, p.lambda));
        addFolds(forward, [offset](int i) { return offset + i; });
        b.stopReason = reasons + (backward ? "increasing lambda: " : "") + forward.stopReason;
        b.needsSamples = b.needsSamples || forward.stopReason == "stopAt" || forward.stopReason == "stopAt: the start point";
        if (forward.stopReason.rfind("failed: ", 0) == 0 || (backward && backward->stopReason.rfind("failed: ", 0) == 0))
            b.needsSamples = true;
        return b;
    }

    // The first untrusted point of a trace: where the next sample goes.
    std::optional<AeroRequest> extension(const ContinuationResult& r, const std::string& what) const
    {
        const bool failed = r.stopReason.rfind("failed: ", 0) == 0;
        if (r.stopReason != "stopAt" && r.stopReason != "stopAt: the start point" && !failed) return std::nullopt;
        if (failed && distanceToSamples(r.points.back().q) < 0.2 * options_.trustRadius)
            return std::nullopt;  // sampled there already: reported as a failed trace, not asked again
        const auto& p = r.points.back();
        AeroRequest q;
        q.q = p.q;
        double lambda = p.lambda;
        // Look ahead: a solve at the first untrusted point trusts the branch about
        // one trust distance beyond it; one placed further along the trace's
        // tangent (a fraction of that distance on) covers the stretch between the
        // two solves from both ends. The solve need not lie on the branch: c(q)
        // is a function of the shape, learned wherever it is sampled.
        if (!failed && options_.extendLookahead > 0 && r.points.size() >= 2) {
            const auto& before = r.points[r.points.size() - 2];
            const double length = aero_.metric().distance(p.q, before.q);
            if (length > 0) {
                const double reach = distanceToSamples(p.q);
                const double ahead = options_.extendLookahead * reach / length;
                const Eigen::VectorXd beyond = p.q + ahead * (p.q - before.q);
                // only into unsampled shapes: where a solve lies ahead, the gap
                // between the two is what is untrusted, and it is filled at p
                if (distanceToSamples(beyond) >= reach) {
                    q.q = beyond;
                    lambda = std::max(p.lambda + ahead * (p.lambda - before.lambda), 0.0);
                }
            }
        }
        q.velocity = std::max(options_.solveVelocityMin, velocityOf(lambda));
        q.kind = "extend";
        std::ostringstream os;
        os << what << ": the model's error reaches " << std::setprecision(3) << modelError(p.q) << " (U error "
           << 0.5 * velocityOf(p.lambda) * modelError(p.q) << " m/s) at U = " << velocityOf(p.lambda) << " m/s, "
           << distanceToSamples(p.q) << " from the nearest solve";
        q.reason = os.str();
        return q;
    }

private:
    const ShellEnergyModel& model_;
    const AerodynamicModel& aero_;
    const AeroelasticStudyOptions& options_;
    Eigen::VectorXd scale_;
    EnergyPolynomial energy_;
    CentrelineQuadrature quad_;
    double errorFloor_ = 0;
    std::optional<EquilibriumFinder> finder_;
};

std::string fmt(double v, int digits = 4) { return formatNumber(v, digits); }

}  // namespace

namespace {

// Stretches of a branch between consecutive points that are both stable.
struct StableStretch { int branch; const AeroBranchPoint* a; const AeroBranchPoint* b; };

std::vector<StableStretch> stableStretches(const AeroelasticStudyResult& r)
{
    std::vector<StableStretch> out;
    for (const auto& br : r.branches)
        for (std::size_t i = 0; i + 1 < br.points.size(); ++i)
            if (br.points[i].stable && br.points[i + 1].stable)
                out.push_back({br.id, &br.points[i], &br.points[i + 1]});
    return out;
}

// The first stable branch point beside a fold, within a few points of it
// (stability can go first through a complex pair of the non-symmetric K, just
// before the limit point): the side (-1: points up to segment, +1: after it),
// its index and how many points lie between it and the fold.
struct StableSide { int side, index, between; };
std::optional<StableSide> stableSideOfFold(const AeroBranch& br, int segment)
{
    const int n = static_cast<int>(br.points.size());
    constexpr int window = 4;
    for (int side : {-1, +1})
        for (int k = 0; k < window; ++k) {
            const int i = side < 0 ? segment - k : segment + 1 + k;
            if (i < 0 || i >= n) break;
            if (br.points[static_cast<std::size_t>(i)].stable) return StableSide{side, i, k};
        }
    return std::nullopt;
}

// The frozen-load limit of each fold that ends a stable branch: the stretch
// walked from its far end (where its stability begins) to the fold.
void locateFrozenLoadLimits(AeroelasticStudyResult& r, const Study& study)
{
    for (auto& f : r.folds) {
        f.frozenLoad = FrozenLoadLimit{};
        if (!f.stableBranchEnds) continue;
        const AeroBranch& br = r.branches[static_cast<std::size_t>(f.branch)];
        const auto side = stableSideOfFold(br, f.segment);
        if (!side) continue;
        std::vector<FrozenLoadState> stretch;
        const int n = static_cast<int>(br.points.size());
        for (int i = side->index; i >= 0 && i < n && br.points[static_cast<std::size_t>(i)].stable; i += side->side) {
            const AeroBranchPoint& p = br.points[static_cast<std::size_t>(i)];
            stretch.push_back({p.q, p.lambda, p.velocity, p.frozenLoadSmallestEigenvalue});
        }
        std::reverse(stretch.begin(), stretch.end());
        stretch.push_back({f.point.q, f.point.lambda, f.point.velocity, f.point.frozenLoadSmallestEigenvalue});
        f.frozenLoad = frozenLoadLimitAlong(stretch, study.frozenLoadProbe(),
                                            [&](double lambda) { return study.velocityOf(lambda); });
    }
}

// A fold is a physical snap only where a stable branch ends: the branch
// points next to it (one on each side) tell. The landing state is a stable
// state of another stretch at the fold's velocity; the bistable intervals are
// where two or more stable stretches cover a velocity.
}  // namespace

// Two folds of one branch that bound a stable stretch narrower in velocity
// than the model can resolve (the width below the sum of the two folds'
// model and noise error bars; the mesh bias moves both alike and is left
// out): whether that stretch exists at all is within the model's error, so
// neither fold is a snap a user would see. Both become "unresolvedStretch",
// and the stretch takes no part in landings or bistable intervals. (The
// 36-coordinate ansatz's unloaded saddle branch has one: stable between
// 21.642 and 21.645 m/s with a stiffness eigenvalue 3% of the curled
// state's, against fold error bars of 0.14 m/s.)
void markUnresolvedStretches(AeroelasticStudyResult& r)
{
    const auto resolution = [](const AeroFold& f) { return std::hypot(f.error.model, f.error.noise); };
    for (std::size_t i = 0; i < r.folds.size(); ++i)
        for (std::size_t j = 0; j < r.folds.size(); ++j) {
            AeroFold &a = r.folds[i], &b = r.folds[j];
            if (i == j || a.branch != b.branch || a.segment >= b.segment || !a.stableBranchEnds || !b.stableBranchEnds)
                continue;
            const AeroBranch& br = r.branches[static_cast<std::size_t>(a.branch)];
            // Stable from just after a to just before b, with no fold between.
            bool between = true;
            for (const auto& f : r.folds)
                between = between && !(f.branch == a.branch && f.segment > a.segment && f.segment < b.segment);
            for (int k = a.segment + 1; between && k <= b.segment; ++k)
                between = br.points[static_cast<std::size_t>(k)].stable;
            if (!between) continue;
            if (std::abs(a.point.velocity - b.point.velocity) >= resolution(a) + resolution(b)) continue;
            a.kind = b.kind = "unresolvedStretch";
            for (int k = a.segment + 1; k <= b.segment; ++k) r.unresolvedStretchPoints.push_back({a.branch, k});
        }
}

namespace {

void classifyFolds(AeroelasticStudyResult& r, const Study& study, const AeroelasticStudyOptions& options)
{
    for (auto& f : r.folds) {
        const AeroBranch& br = r.branches[static_cast<std::size_t>(f.branch)];
        // A stable branch ends here when one side of the fold is stable up to
        // it, or up to within a few points of it.
        const int n = static_cast<int>(br.points.size());
        if (const auto side = stableSideOfFold(br, f.segment)) {
            const int i = side->index;
            const AeroBranchPoint& p = br.points[static_cast<std::size_t>(i)];
            f.stableBranchEnds = true;
            f.stableUntil = p.velocity;
            // the points between it and the fold lost stability without a fold
            for (int m = 1; m <= side->between; ++m) {
                const int j = side->side < 0 ? i + m : i - m;
                if (j >= 0 && j < n && br.points[static_cast<std::size_t>(j)].complexPair)
                    f.complexPairBeforeFold = true;
            }
            if (p.complexPair) f.complexPairBeforeFold = true;
        }
        f.kind = !f.stableBranchEnds ? "unstableFold" : f.loadMaximum ? "snapThrough" : "snapBack";
    }
    markUnresolvedStretches(r);
    // The stretches a shell can rest on: not those the model cannot resolve.
    std::vector<StableStretch> stretches;
    for (const auto& s : stableStretches(r)) {
        const auto& points = r.branches[static_cast<std::size_t>(s.branch)].points;
        const int k = static_cast<int>(s.b - points.data());
        const std::pair<int, int> key{s.branch, k};
        if (std::find(r.unresolvedStretchPoints.begin(), r.unresolvedStretchPoints.end(), key)
            == r.unresolvedStretchPoints.end())
            stretches.push_back(s);
    }
    for (auto& f : r.folds) {
        if (!f.stableBranchEnds || f.kind == "unresolvedStretch") continue;
        const double U = f.point.velocity;
        double nearest = 1e300;
        for (const auto& s : stretches) {
            const double ua = s.a->velocity, ub = s.b->velocity;
            if (!(std::min(ua, ub) <= U && U <= std::max(ua, ub)) || ua == ub) continue;
            const double t = (U - ua) / (ub - ua);
            const Eigen::VectorXd q = s.a->q + t * (s.b->q - s.a->q);
            const double d = (q - f.point.q).cwiseQuotient(study.scale()).norm();
            if (d < options.distinctBranchDistance) continue;  // the stretch that ends here
            if (d < nearest) { nearest = d; f.landingBranch = s.branch; f.landing = q; }
        }
    }
    // Bistable intervals: a 0.05 m/s grid over [0, Umax].
    const double step = 0.05;
    double start = -1;  // < 0: not inside an interval
    for (double U = 0; U <= options.velocityMax + 1e-9; U += step) {
        int count = 0;
        for (const auto& s : stretches)
            if (std::min(s.a->velocity, s.b->velocity) <= U && U <= std::max(s.a->velocity, s.b->velocity)) ++count;
        if (count >= 2 && start < 0) start = U;
        if ((count < 2 || U + step > options.velocityMax + 1e-9) && start >= 0) {
            r.bistableIntervals.emplace_back(start, count >= 2 ? U : U - step);
            start = -1;
        }
    }
    if (!r.bistableIntervals.empty()) r.bistableInterval = r.bistableIntervals.front();
}

}  // namespace

AeroelasticStudyResult runAeroelasticStudy(const ShellEnergyModel& model, const std::vector<AerodynamicSample>& samples,
                                           const AeroelasticStudyOptions& options)
{
    options.validate();
    AeroShellStates states = computeAeroShellStates(model);
    return runAeroelasticStudy(model, samples, options, states);
}

AeroelasticStudyResult runAeroelasticStudy(const ShellEnergyModel& model, const std::vector<AerodynamicSample>& samples,
                                           const AeroelasticStudyOptions& options, AeroShellStates& states)
{
    options.validate();
    if (states.key != shellModelKey(model))
        throw InputError("aeroelastic study: the shell states given are of another shell model (key " + states.key
                         + ", the model's " + shellModelKey(model) + ")");
    if (states.unloaded.empty()) throw InputError("aeroelastic study: the shell states have no unloaded state");
    AeroelasticStudyResult out;
    out.unloaded = states.unloaded;
    out.unloadedExhaustive = states.unloadedExhaustive;
    out.unloadedMethod = states.unloadedMethod;
    if (!states.unloadedExhaustive) out.notes.push_back("unloaded states: " + states.unloadedMethod);
    for (const auto& n : states.notes) out.notes.push_back(n);
    out.samples = static_cast<int>(samples.size());
    const double Uref = std::clamp(options.velocityMax / 3, options.solveVelocityMin, options.velocityMax);

    // Round zero: the unloaded shape at two velocities (the start of the curled
    // branch, and the U^2 scaling of its forces measured, not assumed).
    if (samples.empty()) {
        for (const auto& q0 : out.unloaded) {
            out.requests.push_back({q0, Uref, "start", "the unloaded shape: start of its branch"});
            out.requests.push_back({q0, std::min(2 * Uref, options.velocityMax), "scaling",
                                    "the unloaded shape at a second velocity: is F / (1/2 rho U^2) independent of U?"});
        }
        out.notes.push_back("no flow solve stored yet");
        out.incomplete.push_back("no flow solve stored yet");
        return out;
    }

    auto clock = std::chrono::steady_clock::now();
    const auto lap = [&](const char* what) {
        const auto now = std::chrono::steady_clock::now();
        out.seconds.emplace_back(what, std::chrono::duration<double>(now - clock).count());
        clock = now;
    };
    const AerodynamicModel aero = makeAerodynamicModel(samples, model, options);
    out.hyperparameters = aero.process().hyperparameters();
    out.forcesNoise = aero.forcesNoise();
    const Study study(model, aero, options);
    const Eigen::VectorXd& scale = study.scale();

    // The scaling check: two solves at the same shape, different velocities.
    for (std::size_t i = 0; i < samples.size(); ++i)
        for (std::size_t j = i + 1; j < samples.size(); ++j) {
            const auto &a = samples[i], &b = samples[j];
            if ((a.q - b.q).cwiseQuotient(scale).norm() > 1e-9 || std::abs(a.velocity - b.velocity) < 1e-6) continue;
            const Eigen::VectorXd ca = (a.forces / a.lambda).cwiseProduct(scale);
            const Eigen::VectorXd cb = (b.forces / b.lambda).cwiseProduct(scale);
            out.scalingDifference = (ca - cb).norm() / (0.5 * (ca.norm() + cb.norm()));
            out.notes.push_back("U^2 scaling at one shape: c at " + fmt(a.velocity) + " and " + fmt(b.velocity)
                                + " m/s differ by " + fmt(100 * *out.scalingDifference, 3) + "% (" + a.id + ", " + b.id
                                + ")");
        }

    for (const auto& s : samples) {
        const auto [U, misalignment] = study.holding(s);
        out.solveResiduals.push_back({s.id, s.kind, s.velocity, study.coupledResidual(s), s.forces, U, misalignment});
    }

    lap("model");
    // Branches from the unloaded states.
    for (std::size_t k = 0; k < out.unloaded.size(); ++k) {
        const std::string what = "branch of unloaded state " + std::to_string(k);
        const ContinuationResult r = study.trace(out.unloaded[k], 0.0, +1);
        out.branches.push_back(study.branchFrom(r, nullptr, static_cast<int>(out.branches.size()), what, out.folds));
        if (auto e = study.extension(r, what)) out.requests.push_back(*e);
    }

    // Seeds of other branches. A seed is an equilibrium of some load near the
    // model's: corrected onto the model (Newton at its lambda) where the model
    // is trusted and traced both ways when not near a known branch; where the
    // model is not trusted it becomes a candidate for an "explore" solve.
    struct Candidate { Eigen::VectorXd q; double lambda; std::string what; };
    std::vector<Candidate> untrustedSeeds;
    int seedsNotCorrected = 0;
    const auto known = [&](const Eigen::VectorXd& q) {
        for (const auto& b : out.branches)
            if (study.distanceToBranch(q, b) < options.distinctBranchDistance) return true;
        return false;
    };
    // Returns false when the model is not trusted at the seed (or Newton fails there).
    const auto branchFromSeed = [&](const Eigen::VectorXd& guess, double lambda, const std::string& what) {
        if (known(guess)) return true;
        const auto q = study.equilibriumAt(guess, lambda);
        if (!q) {
            if (study.trusted(guess, lambda)) ++seedsNotCorrected;
            return false;
        }
        if (!study.trusted(*q, lambda)) return false;
        if (known(*q)) return true;
        const ContinuationResult up = study.trace(*q, lambda, +1);
        const ContinuationResult down = study.trace(*q, lambda, -1);
        out.branches.push_back(study.branchFrom(up, &down, static_cast<int>(out.branches.size()), what, out.folds));
        if (auto e = study.extension(up, what)) out.requests.push_back(*e);
        if (auto e = study.extension(down, what)) out.requests.push_back(*e);
        return true;
    };
    lap("branches");
    // First the states the flow would have to hold for the tunnel's flat shape:
    // the opened branch of the tip-load problem and the flat shell. Solved once
    // each (any U: c does not depend on it), they say whether a flow load can
    // point the way that holds them.
    for (auto it = states.openedTipLoad.rbegin(); it != states.openedTipLoad.rend(); ++it)
        untrustedSeeds.push_back({it->q, study.lambdaOf(Uref), it->what});
    untrustedSeeds.push_back({Eigen::VectorXd::Zero(model.size()), study.lambdaOf(Uref), "the flat shell"});
    // An explored solve the flow nearly holds (small misalignment at its
    // holding velocity) is a start too: the branch through it, if the model
    // there now knows it.
    for (const auto& s : samples) {
        if (s.kind != "explore") continue;
        const auto [U, misalignment] = study.holding(s);
        if (!std::isfinite(U) || misalignment > 0.5 || U > options.velocityMax) continue;
        branchFromSeed(s.q, study.lambdaOf(U), "branch through the explored solve " + s.id + " (held at U = " + fmt(U)
                                                   + " m/s, misalignment " + fmt(misalignment, 2) + ")");
    }
    // Each sample's forces frozen in direction: their equilibria (shape-only,
    // kept in states.frozen between rounds).
    const double lambdaMax = study.lambdaOf(options.velocityMax);
    for (const auto& s : samples) {
        const std::string key = frozenSeedsKey(s, lambdaMax);
        if (states.frozen.find(key) == states.frozen.end())
            states.frozen.emplace(key, computeFrozenDirectionSeeds(model, states, s, lambdaMax,
                                                                   options.distinctBranchDistance));
    }
    lap("frozenSeeds");
    for (const auto& s : samples) {
        const FrozenDirectionSeeds& frozen = states.frozen.at(frozenSeedsKey(s, lambdaMax));
        if (!frozen.note.empty() && std::find(out.notes.begin(), out.notes.end(), frozen.note) == out.notes.end())
            out.notes.push_back(frozen.note);
        for (const auto& seed : frozen.seeds) {
            const std::string what = "branch seeded from " + seed.what + " at U = " + fmt(study.velocityOf(seed.lambda))
                                     + " m/s";
            if (!branchFromSeed(seed.q, seed.lambda, what))
                untrustedSeeds.push_back({seed.q, seed.lambda, seed.what + ", at U = "
                                                                   + fmt(study.velocityOf(seed.lambda)) + " m/s"});
        }
    }
    if (seedsNotCorrected > 0)
        out.notes.push_back(std::to_string(seedsNotCorrected)
                            + " seed(s) where the model is trusted gave no equilibrium of the model nearby (Newton "
                              "from the seed at its lambda failed): solved as explore candidates like untrusted ones");
    // Explore where the model cannot say whether a seed is a branch: a few
    // solves, far from every sample and from each other, and only once the
    // branches already found are sampled (a seed is often a part of them that
    // their traces have not reached yet).
    const bool pendingExtension = !out.requests.empty();
    int explored = 0;
    for (const auto& s : samples) explored += s.kind == "explore";
    std::vector<Eigen::VectorXd> chosen;
    bool budgetSpent = false;
    if (!pendingExtension)
        for (std::size_t k = 0; k < untrustedSeeds.size(); ++k) {
            const Candidate& c = untrustedSeeds[k];
            // The opened and flat seeds are solved even where the model claims trust
            // (it may extrapolate there from the curled branch alone); the others
            // are here because the model is not trusted at them or failed there.
            // One solve informs the model within about trustRadius: closer seeds share it.
            if (study.distanceToSamples(c.q) < options.trustRadius) continue;
            bool near = false;
            for (const auto& q : chosen) near = near || aero.metric().distance(q, c.q) < options.trustRadius;
            for (const auto& u : out.unexploredSeeds)
                near = near || aero.metric().distance(u.q, c.q) < options.trustRadius;
            if (near) continue;
            if (!chosen.empty()) break;  // one a round: the next seeds are judged with its answer
            if (budgetSpent || explored >= options.maxExploreSamples) {
                budgetSpent = true;
                out.unexploredSeeds.push_back({c.q, study.velocityOf(c.lambda), c.what});
                continue;
            }
            chosen.push_back(c.q);
            out.requests.push_back({c.q, std::max(options.solveVelocityMin, study.velocityOf(c.lambda)), "explore",
                                    c.what + ": can the flow hold it? another branch?"});
        }
    if (!out.unexploredSeeds.empty()) {
        out.notes.push_back("exploration budget (maxExploreSamples " + std::to_string(options.maxExploreSamples)
                            + ") spent: " + std::to_string(out.unexploredSeeds.size())
                            + " seed(s) far from every solve, where the model is not trusted, were not explored "
                              "(listed in unexploredSeeds)");
        out.incomplete.push_back(std::to_string(out.unexploredSeeds.size()) + " unexplored seed(s)");
    }

    lap("seeds");
    // The frozen-load barrier where the exhaustive search does not apply: by
    // the frozen-load path at a few stable points of each branch.
    if (study.exhaustiveBarrier()) {
        out.barrierMethod = "exhaustive (every equilibrium of the frozen load), at every stable point";
    } else if (options.barrierPointsPerBranch > 0) {
        int computed = 0, failed = 0;
        std::string reason;
        // On the branches of the unloaded states and those with a fold (where a
        // gust-triggered snap matters); a seeded stretch without a fold is a
        // piece of a branch still being sampled, and each point costs a trace.
        int skipped = 0;
        for (auto& b : out.branches) {
            bool fold = false;
            for (const auto& f : out.folds) fold = fold || f.branch == b.id;
            if (b.origin.rfind("branch of unloaded state", 0) != 0 && !fold) {
                ++skipped;
                continue;
            }
            std::vector<AeroBranchPoint*> stable;
            for (auto& p : b.points)
                if (p.stable && p.lambda > 0) stable.push_back(&p);
            const std::size_t n = std::min<std::size_t>(static_cast<std::size_t>(options.barrierPointsPerBranch),
                                                        stable.size());
            for (std::size_t i = 0; i < n; ++i) {
                AeroBranchPoint& p = *stable[n == 1 ? 0 : i * (stable.size() - 1) / (n - 1)];
                if (p.frozenLoadStableStates > 0) continue;  // the same point twice
                ++computed;
                if (auto why = study.frozenLoadBarrierByPath(p)) { ++failed; reason = *why; }
            }
        }
        out.barrierMethod = "the frozen-load path traced by continuation from the state (not exhaustive: equilibria "
                            "off that path are not seen), at up to " + std::to_string(options.barrierPointsPerBranch)
                            + " stable points per branch of an unloaded state or with a fold ("
                            + std::to_string(computed) + " points; " + std::to_string(skipped)
                            + " seeded branches without a fold not computed); empty elsewhere";
        if (failed)
            out.notes.push_back("frozen-load barrier: the trace failed at " + std::to_string(failed) + " of "
                                + std::to_string(computed) + " points (" + reason + ")");
    } else {
        out.barrierMethod = "not computed (barrierPointsPerBranch 0 and no exhaustive search for this energy)";
    }

    lap("barrier");
    // Verification, once the branches are sampled.
    const bool sampled = out.requests.empty();
    SNAPFOAM_ASSERT(out.solveResiduals.size() == samples.size(), "one residual per stored solve");
    // A fold is verified by a solve at its own shape; a branch by a solve
    // anywhere in each of verifyPointsPerBranch equal parts of its eligible
    // points (a branch is traced afresh every round and its points move along
    // it: a solve asked for at one round's middle point still verifies that
    // part of the branch at the next).
    struct Target { std::string what; AeroBranchPoint p; AeroFold* fold; std::vector<const AeroBranchPoint*> part; };
    std::vector<Target> targets;
    for (std::size_t k = 0; k < out.folds.size(); ++k)
        targets.push_back({"fold " + std::to_string(k), out.folds[k].point, &out.folds[k], {&out.folds[k].point}});
    for (const auto& b : out.branches) {
        std::vector<const AeroBranchPoint*> eligible;
        for (const auto& p : b.points)
            if (p.velocity >= options.solveVelocityMin && study.trusted(p.q, p.lambda)) eligible.push_back(&p);
        const std::size_t m = eligible.size();
        const int n = std::min<int>(options.verifyPointsPerBranch, static_cast<int>(m));
        for (int i = 0; i < n; ++i) {
            const std::size_t index = (m * (2 * i + 1)) / (2 * n);
            const auto lo = eligible.begin() + static_cast<std::ptrdiff_t>(m * i / n);
            const auto hi = eligible.begin() + static_cast<std::ptrdiff_t>(m * (i + 1) / n);
            targets.push_back({"branch " + std::to_string(b.id) + " point " + std::to_string(index)
                                   + " (part " + std::to_string(i + 1) + " of " + std::to_string(n) + ")",
                               *eligible[index], nullptr, std::vector<const AeroBranchPoint*>(lo, hi)});
        }
    }
    for (const auto& t : targets) {
        // A solve verifies a point when it is at that shape and velocity: within
        // verifyMatchDistance (in the model's shape metric) and 1% in U, and for
        // a fold also within the fold's error bar (a fold that moved by more
        // than its bar since the solve was asked is not verified by it).
        const auto windowAt = [&](const AeroBranchPoint& p) {
            const double w = std::max(0.01 * p.velocity, 0.02);
            return t.fold ? std::min(w, std::max(t.fold->error.total, 0.02)) : w;
        };
        const double window = windowAt(t.p);
        // How far a solve at (q, U) is from the target: the nearest of its points
        // within their velocity window, in the shape metric (1e300: none).
        const auto distanceToTarget = [&](const Eigen::VectorXd& q, double U) {
            double d = 1e300;
            for (const AeroBranchPoint* p : t.part)
                if (std::abs(U - p->velocity) <= windowAt(*p)) d = std::min(d, aero.metric().distance(q, p->q));
            return d;
        };
        // The nearest stored solve at the target among those the predicate admits.
        const auto nearest = [&](auto admits) {
            std::pair<const AerodynamicSample*, double> found{nullptr, 1e300};
            for (std::size_t k = 0; k < samples.size(); ++k) {
                if (!admits(k)) continue;
                const double d = distanceToTarget(samples[k].q, samples[k].velocity);
                if (d < found.second) found = {&samples[k], d};
            }
            return found;
        };
        // A verify solve decides, passed or failed. Without one, any other stored
        // solve (extend, explore) at the target that meets the tolerance verifies
        // it as well: it is a direct flow solve at that shape and velocity, and the
        // residual does not depend on the model. One that fails is not counted
        // against the target: it was placed by an earlier model and corrected it.
        auto found = nearest([&](std::size_t k) { return samples[k].kind == "verify"; });
        const auto other = nearest([&](std::size_t k) {
            return samples[k].kind != "verify" && out.solveResiduals[k].residual <= options.verifyTolerance;
        });
        if ((!found.first || found.second > options.verifyMatchDistance) && other.first
            && other.second <= options.verifyMatchDistance)
            found = other;
        const AerodynamicSample* best = found.first;
        const double bestDistance = found.second;
        if (best && bestDistance <= options.verifyMatchDistance) {
            AeroVerification v;
            v.target = t.what;
            v.sample = best->id;
            v.sampleKind = best->kind;
            v.velocity = best->velocity;
            v.distance = bestDistance;
            v.residual = study.coupledResidual(*best);
            v.passed = v.residual <= options.verifyTolerance;
            if (t.fold) {
                t.fold->verified = v.passed;
                t.fold->residual = v.residual;
                t.fold->verificationSample = best->id;
            }
            if (!v.passed)
                out.failedVerifications.push_back(t.what + ": " + best->id + " at U = " + fmt(best->velocity)
                                                  + " m/s has the coupled residual " + fmt(v.residual, 3)
                                                  + " > verifyTolerance " + fmt(options.verifyTolerance, 3));
            out.verifications.push_back(v);
            continue;
        }
        std::ostringstream why;
        why << t.what << " at U = " << std::setprecision(4) << t.p.velocity << " m/s: ";
        if (best)
            why << "the nearest verify solve within " << window << " m/s (" << best->id << ") is "
                << std::setprecision(3) << bestDistance << " away (verifyMatchDistance " << options.verifyMatchDistance
                << ")";
        else
            why << "no verify solve within " << std::setprecision(3) << window << " m/s";
        if (other.first)
            why << "; the nearest other solve meeting the tolerance (" << other.first->id << ", "
                << other.first->kind << ") is " << std::setprecision(3) << other.second << " away";
        out.unverifiedTargets.push_back(why.str());
        // One solve for targets that share a shape (two folds a hundredth of a m/s
        // apart): a verify solve asked this round that will match this target too
        // serves it; it is matched to it at the next round.
        const bool servedByAnother = std::any_of(out.requests.begin(), out.requests.end(), [&](const AeroRequest& r) {
            return r.kind == "verify" && distanceToTarget(r.q, r.velocity) <= options.verifyMatchDistance;
        });
        if (sampled && options.requestVerification && !servedByAnother)
            out.requests.push_back({t.p.q, t.p.velocity, "verify",
                                    t.what + ": a direct flow solve at the predicted shape and U = "
                                        + fmt(t.p.velocity) + " m/s"});
    }

    classifyFolds(out, study, options);
    locateFrozenLoadLimits(out, study);
    lap("verification");
    bool onlyVerify = true;
    for (const auto& q : out.requests) onlyVerify = onlyVerify && q.kind == "verify";
    out.covered = onlyVerify && out.unexploredSeeds.empty() && !pendingExtension;
    int otherRequests = 0;
    for (const auto& q : out.requests) otherRequests += q.kind != "verify";
    if (otherRequests) out.incomplete.push_back(std::to_string(otherRequests) + " flow solve(s) requested to extend or explore");
    if (!out.unverifiedTargets.empty())
        out.incomplete.push_back(std::to_string(out.unverifiedTargets.size()) + " verification target(s) without a matching solve");
    if (!out.failedVerifications.empty())
        out.incomplete.push_back(std::to_string(out.failedVerifications.size()) + " failed verification(s)");
    out.complete = out.requests.empty() && out.incomplete.empty();
    return out;
}

}  // namespace snapfoam::shell
