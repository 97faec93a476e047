// SPDX-License-Identifier: GPL-3.0-or-later
// Gaussian-process regression of several outputs over a few expensive samples
// (flow solves at chosen shell shapes), with an error estimate that says where
// the next sample should go.
//
// Kernel, on inputs x already scaled to O(1) (q / coordinateScale):
//   k(x, x') = s_f^2 exp(-|x - x'|^2 / (2 l^2))             (smooth local variation)
//            + s_b^2 + s_l^2 (x - xbar).(x' - xbar)           (a linear trend: the
//              model extrapolates linearly, with growing uncertainty, instead of
//              reverting to a constant; the linear part is Bayesian, so it is
//              well posed with fewer samples than coordinates)
//            + s_n^2 delta(x, x')                             (observation noise: the
//              remeshing noise of a flow solve)
// Each output is standardised (minus its sample mean, over its sample spread)
// and shares the hyperparameters (l, s_f, s_b, s_l, s_n), chosen by maximising
// the summed log marginal likelihood (a coarse grid, then a local refinement;
// optionally weighted per output).
// The noise can instead be fixed as a fraction of each output's RMS size.
// With every sample at one point nothing but the noise can be fitted: the
// other variances then say the outputs may vary by their own size per scaled unit.
//
// Mean and Jacobian of the posterior mean are exact (analytic), the posterior
// standard deviation excludes the observation noise: it is the error of the
// model, not of one more solve.
#pragma once

#include <Eigen/Core>
#include <Eigen/Cholesky>
#include <optional>
#include <vector>

namespace snapfoam::shell {

struct GaussianProcessOptions {
    /// < 0: the noise is a hyperparameter (maximum likelihood, bounded by
    /// noiseFractionBounds); >= 0: fixed, s_n = noiseFraction x RMS of the output.
    double noiseFraction = -1.0;
    double noiseFractionMin = 1e-4;   ///< bounds of the fitted noise (fraction of RMS)
    double noiseFractionMax = 0.2;
    double lengthScaleMin = 0.05;     ///< bounds of l in scaled input units
    double lengthScaleMax = 20.0;
    /// Weight of each output's log marginal likelihood in the fit (empty: 1
    /// each). The outputs share the hyperparameters; with many outputs of very
    /// different importance (36 generalised forces, most of them small and
    /// noise-dominated) the unweighted fit is driven by the unimportant ones.
    Eigen::VectorXd outputWeights;
    void validate() const;            ///< throws InputError
};

struct GaussianProcessHyperparameters {
    double lengthScale = 1.0;       ///< l
    double signalVariance = 1.0;    ///< s_f^2 (standardised outputs)
    double biasVariance = 1.0;      ///< s_b^2
    double linearVariance = 1.0;    ///< s_l^2
    double noiseVariance = 1e-6;    ///< s_n^2 (standardised outputs)
    /// >= 0: the noise of each output is this fraction of its RMS (s_n,j =
    /// noiseFraction RMS_j) and noiseVariance only reports the largest of the
    /// outputs' standardised noise variances; < 0: noiseVariance, shared, is used.
    /// A fit sets it (the noise is one fraction for all outputs, fitted or fixed).
    double noiseFraction = -1.0;
};

class GaussianProcess {
public:
    /// inputs: samples x dimensions; outputs: samples x outputs. Throws
    /// InputError for no samples, mismatched sizes or non-finite values.
    GaussianProcess(const Eigen::Ref<const Eigen::MatrixXd>& inputs, const Eigen::Ref<const Eigen::MatrixXd>& outputs,
                    const GaussianProcessOptions& options = {});
    /// With given hyperparameters (no fit): for tests and for reuse.
    GaussianProcess(const Eigen::Ref<const Eigen::MatrixXd>& inputs, const Eigen::Ref<const Eigen::MatrixXd>& outputs,
                    const GaussianProcessHyperparameters& hyperparameters);

    int samples() const;
    int dimensions() const;
    int outputs() const;

    /// Posterior mean of every output at x.
    Eigen::VectorXd mean(const Eigen::Ref<const Eigen::VectorXd>& x) const;
    /// d mean / dx (outputs x dimensions), exact.
    Eigen::MatrixXd meanJacobian(const Eigen::Ref<const Eigen::VectorXd>& x) const;
    /// Posterior standard deviation of each output's mean at x (no observation noise).
    Eigen::VectorXd standardDeviation(const Eigen::Ref<const Eigen::VectorXd>& x) const;
    /// Observation noise standard deviation of each output (in output units).
    Eigen::VectorXd noiseStandardDeviation() const;

    const GaussianProcessHyperparameters& hyperparameters() const;
    /// Summed over the outputs, at the chosen hyperparameters, of the standardised outputs.
    double logMarginalLikelihood() const;
    /// Smallest distance from x to a sample (scaled input units).
    double distanceToNearestSample(const Eigen::Ref<const Eigen::VectorXd>& x) const;

private:
    void standardise(const Eigen::Ref<const Eigen::MatrixXd>& outputs);
    void fit(const GaussianProcessOptions& options);
    void factorise();  // factors_ and weights_ at hyperparameters_; throws ConvergenceError
    Eigen::VectorXd standardisedNoiseVariances(const GaussianProcessHyperparameters& h) const;
    Eigen::VectorXd crossCovariance(const Eigen::Ref<const Eigen::VectorXd>& x) const;  // k(x_i, x)
    void checkQuery(const Eigen::Ref<const Eigen::VectorXd>& x) const;

    Eigen::MatrixXd inputs_;          // samples x dimensions
    Eigen::RowVectorXd centre_;       // xbar, the centre of the linear trend
    Eigen::VectorXd outputMean_;      // per output: sample mean,
    Eigen::VectorXd outputSpread_;    //   guarded sample standard deviation,
    Eigen::VectorXd outputRms_;       //   RMS (the unit of the noise fraction)
    Eigen::MatrixXd standardised_;    // samples x outputs
    GaussianProcessHyperparameters hyperparameters_;
    Eigen::VectorXd noiseVariance_;   // per output, standardised
    // One per distinct noise variance, empty for an output that shares another's:
    // a default-constructed Eigen::LLT leaves its info() uninitialised, and copying
    // the process would read it (UBSan: an invalid ComputationInfo).
    std::vector<std::optional<Eigen::LLT<Eigen::MatrixXd>>> factors_;
    std::vector<int> factorOf_;       // output -> factors_ index
    Eigen::MatrixXd weights_;         // samples x outputs: K_j^-1 y_j
    double logLikelihood_ = 0.0;
};

}  // namespace snapfoam::shell
