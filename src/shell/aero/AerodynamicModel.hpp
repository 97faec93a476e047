// SPDX-License-Identifier: GPL-3.0-or-later
// The aerodynamic load of the shell as a LoadModel, learned from flow solves.
//
// At a fixed shape the pressure forces scale with the dynamic pressure:
// F_j(q, U) = lambda c_j(q), lambda = 1/2 rho U^2 (measured; see
// docs/results.md). Every stored flow solve gives one sample of c(q) = F / lambda
// (and of drag / lambda, lift / lambda); a Gaussian process over the shape
// coordinates x = T q of a ShapeMetric (by default q / coordinateScale)
// interpolates them, with its exact Jacobian
// dc/dq (the aerodynamic stiffness) and a posterior standard deviation (the
// model's error) that decides where the next flow solve goes.
#pragma once

#include "aero/GaussianProcess.hpp"
#include "aero/ShapeMetric.hpp"
#include "loads/LoadModel.hpp"

#include <string>
#include <vector>

namespace snapfoam::shell {

/// One flow solve, reduced to what the model needs.
struct AerodynamicSample {
    std::string id;             ///< the store's key
    Eigen::VectorXd q;          ///< the shape it was solved on
    double velocity = 0;        ///< m/s
    double lambda = 0;          ///< 1/2 rho U^2, Pa
    Eigen::VectorXd forces;     ///< generalised forces F_j, whole shell, SI
    double drag = 0, lift = 0;  ///< N, whole shell
    std::string kind;           ///< why it was solved (start, scaling, extend, explore, verify)
};

class AerodynamicModel final : public LoadModel {
public:
    /// Throws InputError for no samples, a sample with the wrong number of
    /// coordinates, lambda <= 0 or non-finite values.
    AerodynamicModel(std::vector<AerodynamicSample> samples, const Eigen::Ref<const Eigen::VectorXd>& coordinateScale,
                     const GaussianProcessOptions& options = {});
    /// The same over the inputs of another shape metric (its size must be
    /// the scale's). The errors (relativeError) stay in the coordinate scale.
    AerodynamicModel(std::vector<AerodynamicSample> samples, const Eigen::Ref<const Eigen::VectorXd>& coordinateScale,
                     const ShapeMetric& metric, const GaussianProcessOptions& options = {});

    Eigen::VectorXd forces(const Eigen::Ref<const Eigen::VectorXd>& q) const override;  ///< c(q)
    Eigen::MatrixXd forceJacobian(const Eigen::Ref<const Eigen::VectorXd>& q) const override;
    std::string name() const override { return "aerodynamicModel"; }

    /// Posterior standard deviation of c(q) (per coordinate) and of drag/lift per lambda.
    Eigen::VectorXd forcesStandardDeviation(const Eigen::Ref<const Eigen::VectorXd>& q) const;
    double dragPerLambda(const Eigen::Ref<const Eigen::VectorXd>& q) const;  ///< m^2
    double liftPerLambda(const Eigen::Ref<const Eigen::VectorXd>& q) const;
    Eigen::Vector2d dragLiftStandardDeviation(const Eigen::Ref<const Eigen::VectorXd>& q) const;
    /// Relative error of c at q: |sd(c)| / |c| in the scaled coordinates
    /// (c_j scale_j), the quantity the sampling tolerance is stated in.
    double relativeError(const Eigen::Ref<const Eigen::VectorXd>& q) const;
    /// Observation noise of c per coordinate (the remeshing noise the fit found).
    Eigen::VectorXd forcesNoise() const;

    const std::vector<AerodynamicSample>& samples() const { return samples_; }
    const GaussianProcess& process() const { return process_; }
    const Eigen::VectorXd& coordinateScale() const { return scale_; }
    const ShapeMetric& metric() const { return metric_; }
    /// Distance (in the metric) from q to the nearest sample: how far the
    /// model extrapolates there.
    double distanceToNearestSample(const Eigen::Ref<const Eigen::VectorXd>& q) const;

private:
    std::vector<AerodynamicSample> samples_;
    Eigen::VectorXd scale_;
    ShapeMetric metric_;
    GaussianProcess process_;
};

}  // namespace snapfoam::shell
