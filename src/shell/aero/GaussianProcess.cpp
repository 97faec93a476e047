// SPDX-License-Identifier: GPL-3.0-or-later
#include "aero/GaussianProcess.hpp"

#include "core/Error.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <string>

namespace snapfoam::shell {

namespace {

constexpr double infinity = std::numeric_limits<double>::infinity();
constexpr double logTwoPi = 1.8378770664093453;

// Bounds of the variances the options do not bound (standardised outputs, so
// O(1) is the natural size); the linear variance is bounded through s_l^2 rho^2,
// rho^2 the mean squared distance of the samples from their centre, so the
// bound means the same whatever the spread of the inputs.
constexpr double signalVarianceMin = 1e-6, signalVarianceMax = 1e3;
constexpr double biasVarianceMin = 1e-4, biasVarianceMax = 1e3;
constexpr double linearTrendMin = 1e-8, linearTrendMax = 1e4;

std::string str(double v) { return std::to_string(v); }

void requireNonNegative(double value, const std::string& name)
{
    requireFinite(value, name);
    if (value < 0.0)
        throw InputError(name + " must not be negative, got " + str(value));
}

void validateData(const Eigen::Ref<const Eigen::MatrixXd>& inputs, const Eigen::Ref<const Eigen::MatrixXd>& outputs)
{
    if (inputs.rows() == 0)
        throw InputError("GaussianProcess: no samples");
    if (inputs.cols() == 0)
        throw InputError("GaussianProcess: the inputs have no dimensions");
    if (outputs.cols() == 0)
        throw InputError("GaussianProcess: the samples have no outputs");
    if (outputs.rows() != inputs.rows())
        throw InputError("GaussianProcess: " + std::to_string(inputs.rows()) + " input rows but "
                         + std::to_string(outputs.rows()) + " output rows (one row per sample)");
    for (Eigen::Index i = 0; i < inputs.rows(); ++i) {
        for (Eigen::Index k = 0; k < inputs.cols(); ++k)
            if (!std::isfinite(inputs(i, k)))
                throw InputError("GaussianProcess: sample " + std::to_string(i) + ": input " + std::to_string(k)
                                 + " is not finite (" + str(inputs(i, k)) + ")");
        for (Eigen::Index j = 0; j < outputs.cols(); ++j)
            if (!std::isfinite(outputs(i, j)))
                throw InputError("GaussianProcess: sample " + std::to_string(i) + ": output " + std::to_string(j)
                                 + " is not finite (" + str(outputs(i, j)) + ")");
    }
}

void validate(const GaussianProcessHyperparameters& h)
{
    requirePositive(h.lengthScale, "GaussianProcess lengthScale");
    requireNonNegative(h.signalVariance, "GaussianProcess signalVariance");
    requireNonNegative(h.biasVariance, "GaussianProcess biasVariance");
    requireNonNegative(h.linearVariance, "GaussianProcess linearVariance");
    requireNonNegative(h.noiseVariance, "GaussianProcess noiseVariance");
    requireFinite(h.noiseFraction, "GaussianProcess noiseFraction");
}

// What every kernel matrix of one sample set is built from.
struct SampleGeometry {
    Eigen::MatrixXd squaredDistance;  // |x_i - x_k|^2
    Eigen::MatrixXd centredProduct;   // (x_i - xbar).(x_k - xbar)
};

SampleGeometry sampleGeometry(const Eigen::MatrixXd& X, const Eigen::RowVectorXd& centre)
{
    const Eigen::MatrixXd C = X.rowwise() - centre;
    SampleGeometry g;
    g.centredProduct = C * C.transpose();
    const Eigen::VectorXd d = g.centredProduct.diagonal();
    g.squaredDistance = ((-2.0 * g.centredProduct).colwise() + d).rowwise() + d.transpose();
    g.squaredDistance = g.squaredDistance.cwiseMax(0.0);  // rounding of the expansion
    return g;
}

// The kernel matrix without the noise.
Eigen::MatrixXd priorCovariance(const SampleGeometry& g, const GaussianProcessHyperparameters& h)
{
    const double l2 = h.lengthScale * h.lengthScale;
    Eigen::MatrixXd K = h.signalVariance * (g.squaredDistance.array() * (-0.5 / l2)).exp().matrix();
    K.array() += h.biasVariance;
    K += h.linearVariance * g.centredProduct;
    return K;
}

// Cholesky factor of K + noise I. A jitter far below any noise we fit keeps
// exactly duplicated samples without noise factorisable; it grows only when
// the factorisation fails.
bool factoriseWithJitter(const Eigen::MatrixXd& K, double noise, Eigen::LLT<Eigen::MatrixXd>& llt)
{
    const double size = std::max(K.diagonal().cwiseAbs().maxCoeff(), std::numeric_limits<double>::min());
    for (double jitter = 1e-12; jitter <= 1.01e-6; jitter *= 100.0) {
        Eigen::MatrixXd A = K;
        A.diagonal().array() += noise + jitter * size;
        llt.compute(A);
        if (llt.info() != Eigen::Success)
            continue;
        const Eigen::VectorXd d = llt.matrixLLT().diagonal();
        if (d.allFinite() && d.minCoeff() > 0.0)
            return true;
    }
    return false;
}

double logMarginal(const Eigen::LLT<Eigen::MatrixXd>& llt, const Eigen::VectorXd& y)
{
    const Eigen::VectorXd v = llt.matrixL().solve(y);
    return -0.5 * v.squaredNorm() - llt.matrixLLT().diagonal().array().log().sum() - 0.5 * y.size() * logTwoPi;
}

// Outputs with the same noise variance share one kernel matrix: index of the
// first output with each output's noise.
std::vector<int> shareFactors(const Eigen::VectorXd& noise)
{
    std::vector<int> of(noise.size());
    for (int j = 0; j < noise.size(); ++j) {
        of[j] = j;
        for (int k = 0; k < j; ++k)
            if (noise[k] == noise[j]) {
                of[j] = k;
                break;
            }
    }
    return of;
}

// Summed log marginal likelihood of the informative outputs, -inf where a
// kernel matrix does not factorise (that point of the search is skipped).
class Likelihood {
public:
    Likelihood(const SampleGeometry& geometry, Eigen::MatrixXd y, Eigen::VectorXd noiseUnit, Eigen::VectorXd weight)
        : geometry_(geometry), y_(std::move(y)), noiseUnit_(std::move(noiseUnit)), weight_(std::move(weight))
    {
    }
    double operator()(const GaussianProcessHyperparameters& h) const
    {
        const Eigen::MatrixXd K = priorCovariance(geometry_, h);
        const Eigen::VectorXd noise = (h.noiseFraction * noiseUnit_).array().square().matrix();
        const std::vector<int> of = shareFactors(noise);
        std::vector<Eigen::LLT<Eigen::MatrixXd>> llt(noise.size());
        double sum = 0.0;
        for (int j = 0; j < noise.size(); ++j) {
            if (of[j] == j && !factoriseWithJitter(K, noise[j], llt[j]))
                return -infinity;
            sum += weight_[j] * logMarginal(llt[of[j]], y_.col(j));
        }
        return std::isfinite(sum) ? sum : -infinity;
    }

private:
    const SampleGeometry& geometry_;
    Eigen::MatrixXd y_;          // informative standardised outputs
    Eigen::VectorXd noiseUnit_;  // their RMS in standardised units
    Eigen::VectorXd weight_;     // their weights in the sum
};

// Nelder-Mead minimisation in a box (points outside are projected onto it):
// a few hundred evaluations of a smooth function of four or five variables.
Eigen::VectorXd nelderMead(const std::function<double(const Eigen::VectorXd&)>& f, const Eigen::VectorXd& start,
                           const Eigen::VectorXd& lower, const Eigen::VectorXd& upper, double step,
                           int maxEvaluations)
{
    const int n = static_cast<int>(start.size());
    auto clamp = [&](const Eigen::VectorXd& x) -> Eigen::VectorXd { return x.cwiseMax(lower).cwiseMin(upper); };
    std::vector<Eigen::VectorXd> x(n + 1, start);
    std::vector<double> v(n + 1);
    for (int i = 0; i < n; ++i)
        x[i + 1][i] += (start[i] + step <= upper[i]) ? step : -step;
    int evaluations = 0;
    auto eval = [&](const Eigen::VectorXd& p) {
        ++evaluations;
        const double value = f(p);
        return std::isnan(value) ? infinity : value;
    };
    for (int i = 0; i <= n; ++i) {
        x[i] = clamp(x[i]);
        v[i] = eval(x[i]);
    }
    std::vector<int> order(n + 1);
    while (evaluations < maxEvaluations) {
        for (int i = 0; i <= n; ++i)
            order[i] = i;
        std::sort(order.begin(), order.end(), [&](int a, int b) { return v[a] < v[b]; });
        const int best = order.front(), worst = order.back(), second = order[n - 1];
        double size = 0.0;
        for (int i = 0; i <= n; ++i)
            size = std::max(size, (x[i] - x[best]).cwiseAbs().maxCoeff());
        if (size < 1e-4 && v[worst] - v[best] < 1e-9 * (1.0 + std::abs(v[best])))
            break;
        Eigen::VectorXd centroid = Eigen::VectorXd::Zero(n);
        for (int i = 0; i <= n; ++i)
            if (i != worst)
                centroid += x[i] / n;
        const Eigen::VectorXd reflected = clamp(centroid + (centroid - x[worst]));
        const double vr = eval(reflected);
        if (vr < v[best]) {
            const Eigen::VectorXd expanded = clamp(centroid + 2.0 * (centroid - x[worst]));
            const double ve = eval(expanded);
            if (ve < vr) {
                x[worst] = expanded;
                v[worst] = ve;
            } else {
                x[worst] = reflected;
                v[worst] = vr;
            }
            continue;
        }
        if (vr < v[second]) {
            x[worst] = reflected;
            v[worst] = vr;
            continue;
        }
        const Eigen::VectorXd contracted =
            vr < v[worst] ? clamp(centroid + 0.5 * (reflected - centroid)) : clamp(centroid + 0.5 * (x[worst] - centroid));
        const double vc = eval(contracted);
        if (vc < std::min(vr, v[worst])) {
            x[worst] = contracted;
            v[worst] = vc;
            continue;
        }
        for (int i = 0; i <= n; ++i)
            if (i != best) {
                x[i] = clamp(x[best] + 0.5 * (x[i] - x[best]));
                v[i] = eval(x[i]);
            }
    }
    return x[static_cast<std::size_t>(std::min_element(v.begin(), v.end()) - v.begin())];
}

std::vector<double> logSpaced(double lower, double upper, int count)
{
    std::vector<double> values;
    if (count <= 1 || upper <= lower)
        return {std::sqrt(lower * upper)};
    for (int i = 0; i < count; ++i)
        values.push_back(lower * std::pow(upper / lower, static_cast<double>(i) / (count - 1)));
    return values;
}

// The noise fraction alone, the other hyperparameters fixed: a grid, then a
// one-dimensional Nelder-Mead.
GaussianProcessHyperparameters fitNoiseOnly(const Likelihood& likelihood, GaussianProcessHyperparameters h,
                                            const GaussianProcessOptions& options)
{
    auto cost = [&](const Eigen::VectorXd& p) {
        GaussianProcessHyperparameters u = h;
        u.noiseFraction = std::exp(p[0]);
        return -likelihood(u);
    };
    Eigen::VectorXd best(1), p(1);
    double bestCost = infinity;
    best[0] = std::log(options.noiseFractionMin);
    for (double f : logSpaced(options.noiseFractionMin, options.noiseFractionMax, 8)) {
        p[0] = std::log(f);
        const double c = cost(p);
        if (c < bestCost) {
            bestCost = c;
            best = p;
        }
    }
    const Eigen::VectorXd lower = Eigen::VectorXd::Constant(1, std::log(options.noiseFractionMin));
    const Eigen::VectorXd upper = Eigen::VectorXd::Constant(1, std::log(options.noiseFractionMax));
    h.noiseFraction = std::exp(nelderMead(cost, best, lower, upper, 0.5, 60)[0]);
    return h;
}

}  // namespace

void GaussianProcessOptions::validate() const
{
    requireFinite(noiseFraction, "GaussianProcess noiseFraction (< 0: fitted)");
    if (noiseFraction < 0.0) {
        requirePositive(noiseFractionMin, "GaussianProcess noiseFractionMin");
        requireFinite(noiseFractionMax, "GaussianProcess noiseFractionMax");
        if (noiseFractionMax < noiseFractionMin)
            throw InputError("GaussianProcess noiseFractionMax (" + str(noiseFractionMax)
                             + ") is below noiseFractionMin (" + str(noiseFractionMin) + ")");
    }
    requirePositive(lengthScaleMin, "GaussianProcess lengthScaleMin");
    requireFinite(lengthScaleMax, "GaussianProcess lengthScaleMax");
    if (lengthScaleMax < lengthScaleMin)
        throw InputError("GaussianProcess lengthScaleMax (" + str(lengthScaleMax) + ") is below lengthScaleMin ("
                         + str(lengthScaleMin) + ")");
    for (Eigen::Index j = 0; j < outputWeights.size(); ++j)
        if (!(std::isfinite(outputWeights[j]) && outputWeights[j] >= 0.0))
            throw InputError("GaussianProcess outputWeights[" + std::to_string(j) + "] must be finite and >= 0 ("
                             + str(outputWeights[j]) + ")");
    if (outputWeights.size() > 0 && !(outputWeights.sum() > 0.0))
        throw InputError("GaussianProcess outputWeights: at least one must be positive");
}

GaussianProcess::GaussianProcess(const Eigen::Ref<const Eigen::MatrixXd>& inputs,
                                 const Eigen::Ref<const Eigen::MatrixXd>& outputs,
                                 const GaussianProcessOptions& options)
{
    options.validate();
    validateData(inputs, outputs);
    inputs_ = inputs;
    centre_ = inputs_.colwise().mean();
    standardise(outputs);
    fit(options);
    factorise();
}

GaussianProcess::GaussianProcess(const Eigen::Ref<const Eigen::MatrixXd>& inputs,
                                 const Eigen::Ref<const Eigen::MatrixXd>& outputs,
                                 const GaussianProcessHyperparameters& hyperparameters)
{
    validate(hyperparameters);
    validateData(inputs, outputs);
    inputs_ = inputs;
    centre_ = inputs_.colwise().mean();
    standardise(outputs);
    hyperparameters_ = hyperparameters;
    factorise();
}

void GaussianProcess::standardise(const Eigen::Ref<const Eigen::MatrixXd>& outputs)
{
    const double n = static_cast<double>(outputs.rows());
    outputMean_ = outputs.colwise().mean().transpose();
    standardised_ = outputs.rowwise() - outputMean_.transpose();
    outputSpread_.resize(outputs.cols());
    outputRms_.resize(outputs.cols());
    for (Eigen::Index j = 0; j < outputs.cols(); ++j) {
        const double sd = std::sqrt(standardised_.col(j).squaredNorm() / std::max(n - 1.0, 1.0));
        // One sample, or samples that all agree: a spread from the size of the
        // output instead, so the standardised values stay finite.
        outputSpread_[j] =
            std::max({sd, 1e-3 * outputs.col(j).cwiseAbs().maxCoeff(), std::numeric_limits<double>::min()});
        outputRms_[j] = std::sqrt(outputs.col(j).squaredNorm() / n);
    }
    standardised_ = standardised_ * outputSpread_.cwiseInverse().asDiagonal();
}

Eigen::VectorXd GaussianProcess::standardisedNoiseVariances(const GaussianProcessHyperparameters& h) const
{
    if (h.noiseFraction < 0.0)
        return Eigen::VectorXd::Constant(outputs(), h.noiseVariance);
    return (h.noiseFraction * outputRms_.cwiseQuotient(outputSpread_)).array().square().matrix();
}

void GaussianProcess::fit(const GaussianProcessOptions& options)
{
    const bool fittedNoise = options.noiseFraction < 0.0;
    GaussianProcessHyperparameters h;
    h.lengthScale = std::clamp(1.0, options.lengthScaleMin, options.lengthScaleMax);
    h.noiseFraction = fittedNoise ? options.noiseFractionMin : options.noiseFraction;

    // Outputs that are constant over the samples carry no information on the
    // hyperparameters (their likelihood only rewards vanishing variances).
    // So do outputs of weight zero.
    if (options.outputWeights.size() != 0 && options.outputWeights.size() != outputs())
        throw InputError("GaussianProcess: " + std::to_string(options.outputWeights.size()) + " output weights for "
                         + std::to_string(outputs()) + " outputs");
    const auto weightOf = [&](int j) { return options.outputWeights.size() ? options.outputWeights[j] : 1.0; };
    std::vector<int> informative;
    for (int j = 0; j < outputs(); ++j)
        if (weightOf(j) > 0.0 && standardised_.col(j).norm() > 1e-9 * std::sqrt(static_cast<double>(samples())))
            informative.push_back(j);
    // All samples at one shape (one sample, or repeated solves of one shape):
    // the data say nothing about how the outputs vary, so the prior says they
    // may vary by their own size per scaled unit (the standardised unit is then
    // the noise, or 1e-3 of the size, and O(1) variances in it would claim a
    // precision nobody measured). Only the noise is left to fit.
    const bool coincident = (inputs_.rowwise() - centre_).cwiseAbs().maxCoeff()
                            <= 1e-12 * (1.0 + centre_.cwiseAbs().maxCoeff());
    if (coincident) {
        const double size2 = std::max(1.0, outputRms_.cwiseQuotient(outputSpread_).array().square().maxCoeff());
        h.signalVariance = h.biasVariance = h.linearVariance = size2;
    }
    if (informative.empty() || (coincident && !fittedNoise)) {
        hyperparameters_ = h;
        return;
    }
    Eigen::MatrixXd y(samples(), static_cast<Eigen::Index>(informative.size()));
    Eigen::VectorXd noiseUnit(y.cols()), weight(y.cols());
    for (std::size_t k = 0; k < informative.size(); ++k) {
        y.col(static_cast<Eigen::Index>(k)) = standardised_.col(informative[k]);
        noiseUnit[static_cast<Eigen::Index>(k)] = outputRms_[informative[k]] / outputSpread_[informative[k]];
        weight[static_cast<Eigen::Index>(k)] = weightOf(informative[k]);
    }
    const SampleGeometry geometry = sampleGeometry(inputs_, centre_);
    const Likelihood likelihood(geometry, y, noiseUnit, weight);
    const double rho2 = geometry.centredProduct.trace() / samples() > 0.0 ? geometry.centredProduct.trace() / samples()
                                                                          : 1.0;

    // Search variables: logs of l, s_f^2, s_b^2, s_l^2 rho^2 and (fitted) the noise fraction.
    const int m = fittedNoise ? 5 : 4;
    Eigen::VectorXd lower(m), upper(m);
    lower.head(4) << std::log(options.lengthScaleMin), std::log(signalVarianceMin), std::log(biasVarianceMin),
        std::log(linearTrendMin);
    upper.head(4) << std::log(options.lengthScaleMax), std::log(signalVarianceMax), std::log(biasVarianceMax),
        std::log(linearTrendMax);
    if (fittedNoise) {
        lower[4] = std::log(options.noiseFractionMin);
        upper[4] = std::log(options.noiseFractionMax);
    }
    auto unpack = [&](const Eigen::VectorXd& p) {
        GaussianProcessHyperparameters u = h;
        u.lengthScale = std::exp(p[0]);
        u.signalVariance = std::exp(p[1]);
        u.biasVariance = std::exp(p[2]);
        u.linearVariance = std::exp(p[3]) / rho2;
        if (fittedNoise)
            u.noiseFraction = std::exp(p[4]);
        return u;
    };
    auto cost = [&](const Eigen::VectorXd& p) { return -likelihood(unpack(p)); };
    if (coincident) {
        hyperparameters_ = fitNoiseOnly(likelihood, h, options);
        return;
    }

    // Coarse grid: the likelihood is multimodal in l (noise against short
    // length scales), the grid picks the basin, the local search refines it.
    Eigen::VectorXd best = Eigen::VectorXd::Zero(m), p(m);
    double bestCost = infinity;
    const std::vector<double> noiseGrid =
        fittedNoise ? logSpaced(options.noiseFractionMin, options.noiseFractionMax, 4) : std::vector<double>{1.0};
    p[2] = 0.0;  // s_b^2 = 1: the outputs have zero mean and unit spread
    for (double l : logSpaced(options.lengthScaleMin, options.lengthScaleMax, 8))
        for (double sf2 : {1e-2, 1e-1, 1.0, 10.0})
            for (double trend : {1e-2, 1.0, 1e2})
                for (double noise : noiseGrid) {
                    p[0] = std::log(l);
                    p[1] = std::log(sf2);
                    p[3] = std::log(trend);
                    if (fittedNoise)
                        p[4] = std::log(noise);
                    const double c = cost(p);
                    if (c < bestCost) {
                        bestCost = c;
                        best = p;
                    }
                }
    if (!std::isfinite(bestCost))
        throw ConvergenceError("GaussianProcess: no kernel matrix of the hyperparameter grid is positive definite ("
                               + std::to_string(samples()) + " samples)");
    best = nelderMead(cost, best, lower, upper, 1.0, 400);
    hyperparameters_ = unpack(best);
}

void GaussianProcess::factorise()
{
    noiseVariance_ = standardisedNoiseVariances(hyperparameters_);
    if (hyperparameters_.noiseFraction >= 0.0)
        hyperparameters_.noiseVariance = noiseVariance_.maxCoeff();
    factorOf_ = shareFactors(noiseVariance_);
    const Eigen::MatrixXd K = priorCovariance(sampleGeometry(inputs_, centre_), hyperparameters_);
    factors_.assign(outputs(), std::nullopt);
    weights_.resize(samples(), outputs());
    logLikelihood_ = 0.0;
    for (int j = 0; j < outputs(); ++j) {
        if (factorOf_[j] == j && !factoriseWithJitter(K, noiseVariance_[j], factors_[j].emplace()))
            throw ConvergenceError("GaussianProcess: the kernel matrix of output " + std::to_string(j) + " ("
                                   + std::to_string(samples()) + " samples, length scale "
                                   + str(hyperparameters_.lengthScale) + ", noise variance " + str(noiseVariance_[j])
                                   + ") is not positive definite even with a jitter");
        const Eigen::LLT<Eigen::MatrixXd>& llt = *factors_[factorOf_[j]];
        weights_.col(j) = llt.solve(standardised_.col(j));
        logLikelihood_ += logMarginal(llt, standardised_.col(j));
    }
}

int GaussianProcess::samples() const { return static_cast<int>(inputs_.rows()); }
int GaussianProcess::dimensions() const { return static_cast<int>(inputs_.cols()); }
int GaussianProcess::outputs() const { return static_cast<int>(outputMean_.size()); }

void GaussianProcess::checkQuery(const Eigen::Ref<const Eigen::VectorXd>& x) const
{
    SNAPFOAM_ASSERT(x.size() == dimensions(), "GaussianProcess: query point of the wrong dimension");
}

Eigen::VectorXd GaussianProcess::crossCovariance(const Eigen::Ref<const Eigen::VectorXd>& x) const
{
    const auto& h = hyperparameters_;
    const Eigen::VectorXd d2 = (inputs_.rowwise() - x.transpose()).rowwise().squaredNorm();
    const Eigen::VectorXd linear = (inputs_.rowwise() - centre_) * (x.transpose() - centre_).transpose();
    return (h.signalVariance * (d2.array() * (-0.5 / (h.lengthScale * h.lengthScale))).exp() + h.biasVariance
            + h.linearVariance * linear.array())
        .matrix();
}

Eigen::VectorXd GaussianProcess::mean(const Eigen::Ref<const Eigen::VectorXd>& x) const
{
    checkQuery(x);
    return outputMean_ + outputSpread_.cwiseProduct(weights_.transpose() * crossCovariance(x));
}

Eigen::MatrixXd GaussianProcess::meanJacobian(const Eigen::Ref<const Eigen::VectorXd>& x) const
{
    checkQuery(x);
    const auto& h = hyperparameters_;
    const double l2 = h.lengthScale * h.lengthScale;
    // d k(x_i, x)/dx = s_f^2 e_i (x_i - x) / l^2 + s_l^2 (x_i - xbar)
    const Eigen::MatrixXd toSamples = inputs_.rowwise() - x.transpose();
    const Eigen::VectorXd se =
        (h.signalVariance / l2) * (toSamples.rowwise().squaredNorm().array() * (-0.5 / l2)).exp().matrix();
    const Eigen::MatrixXd dk =
        se.asDiagonal() * toSamples + h.linearVariance * (inputs_.rowwise() - centre_);
    return outputSpread_.asDiagonal() * (weights_.transpose() * dk);
}

Eigen::VectorXd GaussianProcess::standardDeviation(const Eigen::Ref<const Eigen::VectorXd>& x) const
{
    checkQuery(x);
    const auto& h = hyperparameters_;
    const Eigen::VectorXd k = crossCovariance(x);
    const double prior = h.signalVariance + h.biasVariance + h.linearVariance * (x.transpose() - centre_).squaredNorm();
    Eigen::VectorXd sd(outputs());
    std::vector<double> variance(outputs(), 0.0);
    for (int j = 0; j < outputs(); ++j) {
        if (factorOf_[j] == j)
            variance[j] = std::max(prior - factors_[j]->matrixL().solve(k).squaredNorm(), 0.0);
        sd[j] = outputSpread_[j] * std::sqrt(variance[factorOf_[j]]);
    }
    return sd;
}

Eigen::VectorXd GaussianProcess::noiseStandardDeviation() const
{
    return outputSpread_.cwiseProduct(noiseVariance_.cwiseSqrt());
}

const GaussianProcessHyperparameters& GaussianProcess::hyperparameters() const { return hyperparameters_; }

double GaussianProcess::logMarginalLikelihood() const { return logLikelihood_; }

double GaussianProcess::distanceToNearestSample(const Eigen::Ref<const Eigen::VectorXd>& x) const
{
    checkQuery(x);
    return std::sqrt((inputs_.rowwise() - x.transpose()).rowwise().squaredNorm().minCoeff());
}

}  // namespace snapfoam::shell
