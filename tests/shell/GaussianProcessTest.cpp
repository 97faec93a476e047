// SPDX-License-Identifier: GPL-3.0-or-later
// Gaussian-process regression: the exact mean Jacobian against finite
// differences, interpolation of known smooth fields (scattered samples and
// samples along a curve) with the posterior standard deviation checked as an
// error estimate, the linear trend, the fitted and the fixed noise, the
// degenerate sample sets and the input validation.
#include "aero/GaussianProcess.hpp"
#include "core/Error.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <random>

using namespace snapfoam::shell;

namespace {

// A smooth vector field of R^3 with three outputs of different character.
Eigen::VectorXd field(const Eigen::Vector3d& x)
{
    Eigen::VectorXd y(3);
    y << std::sin(1.3 * x[0]) + 0.5 * x[1] * x[2], std::cos(x[1] + 0.4 * x[0]) + 0.2 * x[2] * x[2],
        std::exp(0.4 * x[2]) - 0.3 * x[0];
    return y;
}

Eigen::MatrixXd uniformPoints(int count, double halfWidth, unsigned seed)
{
    std::mt19937 random(seed);
    std::uniform_real_distribution<double> u(-halfWidth, halfWidth);
    Eigen::MatrixXd X(count, 3);
    for (int i = 0; i < count; ++i)
        for (int k = 0; k < 3; ++k)
            X(i, k) = u(random);
    return X;
}

Eigen::MatrixXd fieldAt(const Eigen::MatrixXd& X)
{
    Eigen::MatrixXd Y(X.rows(), 3);
    for (Eigen::Index i = 0; i < X.rows(); ++i)
        Y.row(i) = field(X.row(i).transpose()).transpose();
    return Y;
}

Eigen::Vector3d helix(double t) { return Eigen::Vector3d(std::cos(t), std::sin(t), 0.3 * t); }

void expectJacobianMatchesFiniteDifferences(const GaussianProcess& gp, const Eigen::VectorXd& x)
{
    const Eigen::MatrixXd J = gp.meanJacobian(x);
    ASSERT_EQ(J.rows(), gp.outputs());
    ASSERT_EQ(J.cols(), gp.dimensions());
    // The fitted models are smooth with little noise: their weights are large
    // and the mean carries rounding of ~1e-11, so a step of 1e-4 balances
    // truncation and rounding.
    const double h = 1e-4;
    for (int k = 0; k < gp.dimensions(); ++k) {
        Eigen::VectorXd e = Eigen::VectorXd::Zero(gp.dimensions());
        e[k] = h;
        const Eigen::VectorXd d = (gp.mean(x + e) - gp.mean(x - e)) / (2 * h);
        for (int j = 0; j < gp.outputs(); ++j)
            EXPECT_NEAR(J(j, k), d[j], 1e-6 * (J.cwiseAbs().maxCoeff() + 1.0)) << "output " << j << " dim " << k;
    }
}

struct Accuracy {
    double maxError = 0;   // largest |error| over the outputs' sample spread
    double calibrated = 0; // fraction of (point, output) with |error| <= 3 sd
};

Accuracy accuracy(const GaussianProcess& gp, const Eigen::MatrixXd& X, const Eigen::MatrixXd& truth,
                  const Eigen::VectorXd& spread)
{
    Accuracy a;
    int inside = 0, total = 0;
    for (Eigen::Index i = 0; i < X.rows(); ++i) {
        const Eigen::VectorXd x = X.row(i).transpose();
        const Eigen::VectorXd error = gp.mean(x) - truth.row(i).transpose();
        const Eigen::VectorXd sd = gp.standardDeviation(x);
        for (Eigen::Index j = 0; j < error.size(); ++j) {
            a.maxError = std::max(a.maxError, std::abs(error[j]) / spread[j]);
            inside += std::abs(error[j]) <= 3.0 * sd[j];
            ++total;
        }
    }
    a.calibrated = static_cast<double>(inside) / total;
    return a;
}

Eigen::VectorXd spreadOf(const Eigen::MatrixXd& Y)
{
    return ((Y.rowwise() - Y.colwise().mean()).colwise().squaredNorm() / (Y.rows() - 1.0)).cwiseSqrt().transpose();
}

}  // namespace

TEST(GaussianProcess, MeanJacobianMatchesFiniteDifferences)
{
    // Scattered samples with a fitted and with a fixed noise, samples along a
    // curve, and given hyperparameters with a short length scale.
    const Eigen::MatrixXd X = uniformPoints(25, 1.0, 3);
    Eigen::MatrixXd C(10, 3);
    for (int i = 0; i < 10; ++i)
        C.row(i) = helix(0.3 * i).transpose();
    GaussianProcessOptions fixedNoise;
    fixedNoise.noiseFraction = 0.01;
    GaussianProcessHyperparameters shortScale;
    shortScale.lengthScale = 0.3;
    shortScale.linearVariance = 0.5;
    const GaussianProcess gps[] = {GaussianProcess(X, fieldAt(X)), GaussianProcess(X, fieldAt(X), fixedNoise),
                                   GaussianProcess(C, fieldAt(C)), GaussianProcess(X, fieldAt(X), shortScale)};
    const Eigen::MatrixXd points = uniformPoints(4, 1.5, 11);
    for (const GaussianProcess& gp : gps)
        for (Eigen::Index i = 0; i < points.rows(); ++i)
            expectJacobianMatchesFiniteDifferences(gp, points.row(i).transpose());
    // At a sample itself (where the squared-exponential term is at its peak).
    expectJacobianMatchesFiniteDifferences(gps[3], X.row(0).transpose());
}

TEST(GaussianProcess, InterpolatesASmoothFieldFromScatteredSamples)
{
    const Eigen::MatrixXd X = uniformPoints(50, 1.0, 5);
    const Eigen::MatrixXd Y = fieldAt(X);
    const GaussianProcess gp(X, Y);
    const Eigen::MatrixXd T = uniformPoints(60, 0.5, 7);  // well inside the sampled cube
    const Accuracy a = accuracy(gp, T, fieldAt(T), spreadOf(Y));
    std::printf("scattered: max error %.3g of the spread, %.2f within 3 sd, l = %.3g\n", a.maxError, a.calibrated,
                gp.hyperparameters().lengthScale);
    EXPECT_LT(a.maxError, 5e-3);
    EXPECT_GE(a.calibrated, 0.9);
}

TEST(GaussianProcess, InterpolatesASmoothFieldAlongACurve)
{
    const int n = 12;
    Eigen::MatrixXd X(n, 3), T(n - 1, 3);
    for (int i = 0; i < n; ++i)
        X.row(i) = helix(3.0 * i / (n - 1)).transpose();
    for (int i = 0; i < n - 1; ++i)
        T.row(i) = helix(3.0 * (i + 0.5) / (n - 1)).transpose();  // midway between samples
    const Eigen::MatrixXd Y = fieldAt(X);
    const GaussianProcess gp(X, Y);
    const Accuracy a = accuracy(gp, T, fieldAt(T), spreadOf(Y));
    std::printf("curve: max error %.3g of the spread, %.2f within 3 sd\n", a.maxError, a.calibrated);
    EXPECT_LT(a.maxError, 2e-3);
    EXPECT_GE(a.calibrated, 0.9);
}

TEST(GaussianProcess, StandardDeviationGrowsAwayFromTheSamples)
{
    const Eigen::MatrixXd X = uniformPoints(20, 0.5, 13);
    const GaussianProcess gp(X, fieldAt(X));
    const Eigen::Vector3d direction = Eigen::Vector3d(1.0, 0.5, -0.3).normalized();
    const Eigen::VectorXd atSample = gp.standardDeviation(X.row(0).transpose());
    double previous = 0.0;
    for (double r = 1.0; r <= 4.0; r += 0.5) {
        const Eigen::Vector3d x = r * direction;
        const double sd = gp.standardDeviation(x).maxCoeff();
        EXPECT_GT(sd, previous) << "at distance " << r;
        previous = sd;
    }
    EXPECT_LT(atSample.maxCoeff(), 0.05 * gp.standardDeviation(3.0 * direction).minCoeff());
    EXPECT_NEAR(gp.distanceToNearestSample(X.row(4).transpose()), 0.0, 1e-15);
}

TEST(GaussianProcess, LinearTrendRecoversALinearField)
{
    Eigen::MatrixXd B(2, 3);
    B << 1.5, -0.7, 0.2, 0.3, 2.0, -1.1;
    const Eigen::Vector2d a(4.0, -0.5);
    const Eigen::MatrixXd X = uniformPoints(6, 1.0, 17);
    const Eigen::MatrixXd Y = (X * B.transpose()).rowwise() + a.transpose();
    const GaussianProcess gp(X, Y);
    // Inside and far outside the samples (extrapolation of the trend).
    for (const Eigen::Vector3d& x : {Eigen::Vector3d(0.1, -0.2, 0.3), Eigen::Vector3d(3.0, -2.0, 2.5)}) {
        const Eigen::Vector2d truth = a + B * x;
        EXPECT_LT((gp.mean(x) - truth).norm(), 1e-6 * truth.norm()) << x.transpose();
        EXPECT_LT((gp.meanJacobian(x) - B).norm(), 1e-6 * B.norm()) << x.transpose();
    }
}

TEST(GaussianProcess, FitsTheNoiseLevel)
{
    // Noise of a known standard deviation on a smooth field: the fit finds it
    // within a factor of two, and smooths it (the mean is closer to the truth
    // than the samples are).
    const Eigen::MatrixXd X = uniformPoints(60, 1.0, 19);
    const Eigen::MatrixXd truth = fieldAt(X).leftCols(2);
    const Eigen::Vector2d noise(0.02, 0.05);
    std::mt19937 random(23);
    std::normal_distribution<double> normal(0.0, 1.0);
    Eigen::MatrixXd Y = truth;
    for (Eigen::Index i = 0; i < Y.rows(); ++i)
        for (int j = 0; j < 2; ++j)
            Y(i, j) += noise[j] * normal(random);
    const GaussianProcess gp(X, Y);
    const Eigen::VectorXd fitted = gp.noiseStandardDeviation();
    std::printf("noise: fitted %.4g %.4g, true %.4g %.4g\n", fitted[0], fitted[1], noise[0], noise[1]);
    for (int j = 0; j < 2; ++j) {
        EXPECT_GT(fitted[j], 0.5 * noise[j]) << j;
        EXPECT_LT(fitted[j], 2.0 * noise[j]) << j;
    }
    double meanError = 0.0;
    for (Eigen::Index i = 0; i < X.rows(); ++i)
        meanError += (gp.mean(X.row(i).transpose()) - truth.row(i).transpose()).cwiseAbs().sum();
    EXPECT_LT(meanError, (Y - truth).cwiseAbs().sum());
}

TEST(GaussianProcess, HonoursAFixedNoiseFraction)
{
    const Eigen::MatrixXd X = uniformPoints(15, 1.0, 29);
    const Eigen::MatrixXd Y = fieldAt(X);
    GaussianProcessOptions options;
    options.noiseFraction = 0.03;
    const GaussianProcess gp(X, Y, options);
    const Eigen::VectorXd rms = (Y.colwise().squaredNorm() / Y.rows()).cwiseSqrt().transpose();
    EXPECT_LT((gp.noiseStandardDeviation() - 0.03 * rms).norm(), 1e-12 * rms.norm());
    EXPECT_DOUBLE_EQ(gp.hyperparameters().noiseFraction, 0.03);
    // The hyperparameters reproduce the same model without a fit.
    const GaussianProcess reused(X, Y, gp.hyperparameters());
    const Eigen::Vector3d x(0.2, -0.4, 0.1);
    EXPECT_LT((reused.mean(x) - gp.mean(x)).norm(), 1e-12);
    EXPECT_NEAR(reused.logMarginalLikelihood(), gp.logMarginalLikelihood(), 1e-9);
    // The posterior sd is the model's error without the noise: below the
    // noise at a sample (one observation there already averages it), above it far away.
    const Eigen::VectorXd atSample = gp.standardDeviation(X.row(3).transpose());
    const Eigen::VectorXd far = gp.standardDeviation(Eigen::Vector3d(4.0, 4.0, -4.0));
    for (int j = 0; j < 3; ++j) {
        EXPECT_LT(atSample[j], gp.noiseStandardDeviation()[j]) << j;
        EXPECT_GT(far[j], gp.noiseStandardDeviation()[j]) << j;
    }
}

TEST(GaussianProcess, OneTwoAndDuplicateSamplesGiveFiniteResults)
{
    const Eigen::Vector3d x(0.3, 0.1, -0.2);
    const Eigen::MatrixXd one = uniformPoints(1, 1.0, 31), two = uniformPoints(2, 1.0, 37);
    Eigen::MatrixXd duplicates(4, 3);
    duplicates << two, two;
    Eigen::MatrixXd duplicateOutputs = fieldAt(duplicates);
    duplicateOutputs.bottomRows(2).array() += 1e-3;  // two solves of one shape that differ
    GaussianProcessOptions noNoise;
    noNoise.noiseFraction = 0.0;
    const GaussianProcess gps[] = {GaussianProcess(one, fieldAt(one)), GaussianProcess(two, fieldAt(two)),
                                   GaussianProcess(duplicates, duplicateOutputs),
                                   GaussianProcess(duplicates, duplicateOutputs, noNoise),
                                   GaussianProcess(one, Eigen::MatrixXd::Zero(1, 3))};
    for (const GaussianProcess& gp : gps) {
        EXPECT_TRUE(gp.mean(x).allFinite());
        EXPECT_TRUE(gp.meanJacobian(x).allFinite());
        EXPECT_TRUE(gp.standardDeviation(x).allFinite());
        EXPECT_TRUE(gp.noiseStandardDeviation().allFinite());
        EXPECT_TRUE(std::isfinite(gp.logMarginalLikelihood()));
    }
    // One sample: the mean there is the sample.
    EXPECT_LT((gps[0].mean(one.row(0).transpose()) - fieldAt(one).row(0).transpose()).norm(), 1e-3);
    // One shape, solved once or twice: the model does not claim to know the
    // outputs one scaled unit away (sd at least a fifth of their size), nor a
    // tiny error at the shape itself beyond the noise of repeated solves.
    const Eigen::Vector3d away = one.row(0).transpose() + Eigen::Vector3d(1.0, 0.0, 0.0);
    const Eigen::VectorXd size = fieldAt(one).row(0).cwiseAbs().transpose();
    EXPECT_GT(gps[0].standardDeviation(away).cwiseQuotient(size).minCoeff(), 0.2);
    Eigen::MatrixXd same(2, 3), sameOutputs(2, 3);
    same << one, one;
    sameOutputs << fieldAt(one), fieldAt(one).array() + 1e-3;
    const GaussianProcess repeated(same, sameOutputs);
    EXPECT_GT(repeated.standardDeviation(away).cwiseQuotient(size).minCoeff(), 0.2);
    EXPECT_GT(repeated.noiseStandardDeviation().minCoeff(), 2e-4);  // the two solves differ by 1e-3
    EXPECT_LT(repeated.noiseStandardDeviation().maxCoeff(), 2e-3);
}

TEST(GaussianProcess, RejectsBadInput)
{
    const Eigen::MatrixXd X = uniformPoints(5, 1.0, 41), Y = fieldAt(X);
    EXPECT_THROW(GaussianProcess(Eigen::MatrixXd(0, 3), Eigen::MatrixXd(0, 3)), InputError);
    EXPECT_THROW(GaussianProcess(X, Y.topRows(4)), InputError);
    EXPECT_THROW(GaussianProcess(X, Eigen::MatrixXd(5, 0)), InputError);
    Eigen::MatrixXd badX = X, badY = Y;
    badX(2, 1) = std::nan("");
    badY(3, 0) = std::numeric_limits<double>::infinity();
    try {
        GaussianProcess gp(badX, Y);
        ADD_FAILURE() << "NaN input accepted";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("sample 2"), std::string::npos) << e.what();
    }
    EXPECT_THROW(GaussianProcess(X, badY), InputError);
    GaussianProcessOptions options;
    options.lengthScaleMin = -1.0;
    EXPECT_THROW(GaussianProcess(X, Y, options), InputError);
    options = {};
    options.noiseFractionMax = 1e-6;
    EXPECT_THROW(GaussianProcess(X, Y, options), InputError);
    GaussianProcessHyperparameters h;
    h.lengthScale = 0.0;
    EXPECT_THROW(GaussianProcess(X, Y, h), InputError);
}

TEST(GaussianProcess, MeanAndJacobianAreCheap)
{
    // 30 samples in 3-D, five outputs (the shell's three forces, drag, lift).
    const Eigen::MatrixXd X = uniformPoints(30, 1.0, 43);
    Eigen::MatrixXd Y(30, 5);
    Y << fieldAt(X), fieldAt(0.5 * X).leftCols(2);
    const auto start = std::chrono::steady_clock::now();
    const GaussianProcess gp(X, Y);
    const auto fitted = std::chrono::steady_clock::now();
    const int evaluations = 2000;
    double sum = 0.0;
    for (int i = 0; i < evaluations; ++i) {
        const Eigen::Vector3d x(0.001 * i, -0.3, 0.2);
        sum += gp.mean(x).sum() + gp.meanJacobian(x).sum();
    }
    const auto end = std::chrono::steady_clock::now();
    const double fitSeconds = std::chrono::duration<double>(fitted - start).count();
    const double perEvaluation = std::chrono::duration<double>(end - fitted).count() / evaluations;
    std::printf("fit %.3g s, mean + Jacobian %.3g us (checksum %.3g)\n", fitSeconds, 1e6 * perEvaluation, sum);
    EXPECT_LT(perEvaluation, 1e-3);
}

TEST(GaussianProcess, OutputWeightsLetTheImportantOutputsChooseTheHyperparameters)
{
    // One smooth output beside five that are pure noise (as the many small,
    // noise-dominated generalised forces of a 36-coordinate shell are beside
    // its few large ones). Unweighted, the noise outputs pull the shared fit to
    // a large noise; weighted (1, 0, ..., 0), the fit is that of the smooth
    // output alone, hyperparameter for hyperparameter.
    const Eigen::MatrixXd X = uniformPoints(40, 1.0, 31);
    const Eigen::MatrixXd smooth = fieldAt(X).leftCols(1);
    Eigen::MatrixXd Y(X.rows(), 6);
    Y.col(0) = smooth;
    std::mt19937 random(37);
    std::normal_distribution<double> normal(0.0, 1.0);
    for (Eigen::Index i = 0; i < Y.rows(); ++i)
        for (int j = 1; j < 6; ++j)
            Y(i, j) = normal(random);
    const GaussianProcess alone(X, smooth);
    GaussianProcessOptions weighted;
    weighted.outputWeights = Eigen::VectorXd::Zero(6);
    weighted.outputWeights[0] = 1.0;
    const GaussianProcess gpWeighted(X, Y, weighted);
    const GaussianProcess gpUniform(X, Y);
    const auto &a = alone.hyperparameters(), &w = gpWeighted.hyperparameters(), &u = gpUniform.hyperparameters();
    std::printf("noise fraction: alone %.3g, weighted %.3g, uniform %.3g; length scale %.3g %.3g %.3g\n",
                a.noiseFraction, w.noiseFraction, u.noiseFraction, a.lengthScale, w.lengthScale, u.lengthScale);
    EXPECT_NEAR(w.lengthScale, a.lengthScale, 1e-9 * a.lengthScale);
    EXPECT_NEAR(w.noiseFraction, a.noiseFraction, 1e-9 * a.noiseFraction);
    EXPECT_NEAR(w.signalVariance, a.signalVariance, 1e-9 * a.signalVariance);
    EXPECT_GT(u.noiseFraction, 10 * a.noiseFraction);  // the test can tell the two fits apart
    // And the smooth output is predicted as well as alone.
    const Eigen::MatrixXd T = uniformPoints(20, 0.8, 41);
    const Eigen::MatrixXd truth = fieldAt(T).leftCols(1);
    for (Eigen::Index i = 0; i < T.rows(); ++i)
        EXPECT_NEAR(gpWeighted.mean(T.row(i).transpose())[0], alone.mean(T.row(i).transpose())[0], 1e-9);

    GaussianProcessOptions bad;
    bad.outputWeights = Eigen::VectorXd::Ones(5);  // six outputs
    EXPECT_THROW(GaussianProcess(X, Y, bad), InputError);
    bad.outputWeights = Eigen::VectorXd::Zero(6);
    EXPECT_THROW(GaussianProcess(X, Y, bad), InputError);
    bad.outputWeights = Eigen::VectorXd::Ones(6);
    bad.outputWeights[2] = -1;
    EXPECT_THROW(GaussianProcess(X, Y, bad), InputError);
}
