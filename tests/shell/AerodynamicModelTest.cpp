// SPDX-License-Identifier: GPL-3.0-or-later
// The aerodynamic model learned from samples of a known load: the large-rotation
// tip load's c(q) (LoadModel.hpp) plays the flow, so the interpolation error,
// the Jacobian and the error estimate can be checked against the truth.
#include "aero/AerodynamicModel.hpp"
#include "core/Error.hpp"
#include "loads/LoadModel.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace snapfoam::shell;

namespace {

const Planform planform{};
const Kinematics kinematics = Kinematics::paperAnsatz();
const LargeRotationTipLoad truthLoad(kinematics, planform);

// As ShellEnergyModel::coordinateScale: 1 / (largest slope per unit q_j).
Eigen::VectorXd coordinateScale()
{
    Eigen::VectorXd s(kinematics.size());
    for (int j = 0; j < kinematics.size(); ++j) {
        const auto& t = kinematics.term(j);
        s[j] = 1.0 / (std::abs(t.coefficient) * t.xPower * std::pow(planform.Lx, t.xPower - 1)
                      * std::pow(0.5 * planform.Ly, t.yPower));
    }
    return s;
}
const Eigen::VectorXd scale = coordinateScale();

// Made-up but smooth drag and lift per lambda (m^2) of the shape.
double dragPerLambda(const Eigen::VectorXd& q) { return 0.01 + 0.4 * std::pow(truthLoad.tipHeight(q), 2); }
double liftPerLambda(const Eigen::VectorXd& q) { return 0.2 * truthLoad.tipHeight(q); }

AerodynamicSample sample(const std::string& id, const Eigen::VectorXd& q, double velocity)
{
    AerodynamicSample s;
    s.id = id;
    s.q = q;
    s.velocity = velocity;
    s.lambda = 0.5 * 1.2 * velocity * velocity;
    s.forces = s.lambda * truthLoad.forces(q);
    s.drag = s.lambda * dragPerLambda(q);
    s.lift = s.lambda * liftPerLambda(q);
    return s;
}

// The shell opening from its curled shape towards flat, with a wobble in q4.
const Eigen::Vector3d curled(13.3, -39.3, -10.4);
Eigen::VectorXd path(double t) { return t * curled + Eigen::Vector3d(0.0, 0.0, 80.0 * std::sin(3.0 * t)); }

std::vector<AerodynamicSample> samplesAlongThePath(int count)
{
    std::vector<AerodynamicSample> samples;
    for (int i = 0; i < count; ++i)
        samples.push_back(sample("path" + std::to_string(i), path(static_cast<double>(i) / (count - 1)), 10.0 + i));
    return samples;
}

// Uniform in a box of the scaled coordinates around the path's middle.
Eigen::MatrixXd scatteredStates(int count, double shrink, unsigned seed)
{
    std::mt19937 random(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const Eigen::Vector3d centre = 0.5 * curled.cwiseQuotient(scale);
    const Eigen::Vector3d half(2.2, 1.1, 0.3);
    Eigen::MatrixXd Q(count, 3);
    for (int i = 0; i < count; ++i)
        for (int k = 0; k < 3; ++k)
            Q(i, k) = (centre[k] + shrink * half[k] * u(random)) * scale[k];
    return Q;
}

std::vector<AerodynamicSample> scatteredSamples(int count)
{
    const Eigen::MatrixXd Q = scatteredStates(count, 1.0, 3);
    std::vector<AerodynamicSample> samples;
    for (int i = 0; i < count; ++i)
        samples.push_back(sample("scattered" + std::to_string(i), Q.row(i).transpose(), 20.0 + 0.5 * i));
    return samples;
}

struct Accuracy {
    double maxError = 0;    // largest |c error .* scale| / largest |c .* scale| over the test points
    double calibrated = 0;  // fraction of components with |error| <= 3 sd
};

Accuracy accuracy(const AerodynamicModel& model, const std::vector<Eigen::VectorXd>& states)
{
    double size = 0, worst = 0;
    int inside = 0, total = 0;
    for (const Eigen::VectorXd& q : states) {
        const Eigen::VectorXd truth = truthLoad.forces(q);
        const Eigen::VectorXd error = model.forces(q) - truth;
        const Eigen::VectorXd sd = model.forcesStandardDeviation(q);
        size = std::max(size, truth.cwiseProduct(scale).norm());
        worst = std::max(worst, error.cwiseProduct(scale).norm());
        for (int j = 0; j < 3; ++j)
            inside += std::abs(error[j]) <= 3 * sd[j];
        total += 3;
        const double dragError = model.dragPerLambda(q) - dragPerLambda(q);
        const double liftError = model.liftPerLambda(q) - liftPerLambda(q);
        const Eigen::Vector2d dragLiftSd = model.dragLiftStandardDeviation(q);
        inside += (std::abs(dragError) <= 3 * dragLiftSd[0]) + (std::abs(liftError) <= 3 * dragLiftSd[1]);
        total += 2;
    }
    return {worst / size, static_cast<double>(inside) / total};
}

}  // namespace

TEST(AerodynamicModel, ForceJacobianMatchesFiniteDifferences)
{
    const AerodynamicModel model(scatteredSamples(20), scale);
    const Eigen::MatrixXd Q = scatteredStates(4, 1.2, 5);
    for (Eigen::Index i = 0; i < Q.rows(); ++i) {
        const Eigen::VectorXd q = Q.row(i).transpose();
        const Eigen::MatrixXd J = model.forceJacobian(q);
        for (int k = 0; k < 3; ++k) {
            Eigen::VectorXd e = Eigen::VectorXd::Zero(3);
            e[k] = 1e-4 * scale[k];  // steps of 1e-4 in the scaled coordinates
            const Eigen::VectorXd d = (model.forces(q + e) - model.forces(q - e)) / (2 * e[k]);
            for (int j = 0; j < 3; ++j)
                EXPECT_NEAR(J(j, k), d[j], 1e-6 * (J.cwiseAbs().maxCoeff())) << "point " << i << " " << j << k;
        }
    }
}

TEST(AerodynamicModel, InterpolatesTheLargeRotationTipLoadAlongAPath)
{
    const AerodynamicModel model(samplesAlongThePath(12), scale);
    std::vector<Eigen::VectorXd> midway;
    for (int i = 1; i < 10; ++i)
        midway.push_back(path((i + 0.5) / 11.0));
    const Accuracy a = accuracy(model, midway);
    std::printf("path: max error %.3g of |c scale|, %.2f within 3 sd\n", a.maxError, a.calibrated);
    EXPECT_LT(a.maxError, 1e-4);
    EXPECT_GE(a.calibrated, 0.85);
    // At a sample the model is the sample (c = F / lambda, whatever the velocity).
    const AerodynamicSample& s = model.samples()[4];
    EXPECT_LT((model.forces(s.q) - s.forces / s.lambda).norm(), 1e-4 * (s.forces / s.lambda).norm());
    EXPECT_LT(model.relativeError(s.q), 1e-3);
}

TEST(AerodynamicModel, InterpolatesTheLargeRotationTipLoadFromScatteredSamples)
{
    const AerodynamicModel model(scatteredSamples(40), scale);
    const Eigen::MatrixXd Q = scatteredStates(30, 0.6, 7);  // well inside the sampled box
    std::vector<Eigen::VectorXd> inside;
    for (Eigen::Index i = 0; i < Q.rows(); ++i)
        inside.push_back(Q.row(i).transpose());
    const Accuracy a = accuracy(model, inside);
    std::printf("scattered: max error %.3g of |c scale|, %.2f within 3 sd\n", a.maxError, a.calibrated);
    EXPECT_LT(a.maxError, 1e-2);
    EXPECT_GE(a.calibrated, 0.85);
}

TEST(AerodynamicModel, RelativeErrorGrowsAwayFromTheSamples)
{
    const AerodynamicModel model(samplesAlongThePath(8), scale);
    const double atSample = model.relativeError(model.samples()[3].q);
    const double between = model.relativeError(path(3.5 / 7.0));
    const Eigen::Vector3d away = path(0.5) + Eigen::Vector3d(0.0, 1.5 * scale[1], 0.0);
    const double far = model.relativeError(away);
    std::printf("relative error: at a sample %.3g, between %.3g, away %.3g\n", atSample, between, far);
    EXPECT_LT(atSample, between);
    EXPECT_LT(10 * between, far);
}

TEST(AerodynamicModel, HonoursAFixedNoiseFraction)
{
    const std::vector<AerodynamicSample> samples = samplesAlongThePath(6);
    GaussianProcessOptions options;
    options.noiseFraction = 0.02;
    const AerodynamicModel model(samples, scale, options);
    Eigen::Vector3d rms = Eigen::Vector3d::Zero();
    for (const auto& s : samples)
        rms += (s.forces / s.lambda).cwiseAbs2();
    rms = (rms / samples.size()).cwiseSqrt();
    EXPECT_LT((model.forcesNoise() - 0.02 * rms).norm(), 1e-12 * rms.norm());
}

TEST(AerodynamicModel, OneSampleGivesFiniteResults)
{
    const AerodynamicModel model({sample("only", path(0.5), 20.0)}, scale);
    const Eigen::VectorXd q = path(0.6);
    EXPECT_TRUE(model.forces(q).allFinite());
    EXPECT_TRUE(model.forceJacobian(q).allFinite());
    EXPECT_TRUE(model.forcesStandardDeviation(q).allFinite());
    EXPECT_TRUE(std::isfinite(model.relativeError(q)));
    EXPECT_LT((model.forces(path(0.5)) - truthLoad.forces(path(0.5))).norm(), 1e-3 * truthLoad.forces(path(0.5)).norm());
}

TEST(AerodynamicModel, RejectsBadSamplesNamingThem)
{
    // The message names the sample and what is wrong with it.
    auto expectRejected = [](std::vector<AerodynamicSample> samples, const Eigen::VectorXd& s,
                             const std::vector<std::string>& parts) {
        try {
            AerodynamicModel model(std::move(samples), s);
            ADD_FAILURE() << "accepted, expected an error naming " << parts.front();
        } catch (const InputError& e) {
            for (const std::string& part : parts)
                EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
        }
    };
    const std::vector<AerodynamicSample> good = samplesAlongThePath(3);
    expectRejected({}, scale, {"no samples"});
    auto bad = good;
    bad[1].q = Eigen::Vector2d(1.0, 2.0);
    expectRejected(bad, scale, {"'path1'", "q has 2 coordinates"});
    bad = good;
    bad[2].forces = Eigen::VectorXd(4);
    expectRejected(bad, scale, {"'path2'", "4 generalised forces"});
    bad = good;
    bad[0].lambda = 0.0;
    expectRejected(bad, scale, {"'path0'", "lambda", "positive"});
    bad = good;
    bad[1].forces[2] = std::nan("");
    expectRejected(bad, scale, {"'path1'", "force 2 is not finite"});
    bad = good;
    bad[2].drag = std::numeric_limits<double>::infinity();
    expectRejected(bad, scale, {"'path2'", "drag must be a finite"});
    expectRejected(good, Eigen::Vector3d(1.0, -1.0, 1.0), {"coordinateScale[1]"});
}
