// SPDX-License-Identifier: GPL-3.0-or-later
#include "aero/AerodynamicModel.hpp"

#include "core/Error.hpp"

#include <cmath>
#include <limits>

namespace snapfoam::shell {

namespace {

std::string describe(const AerodynamicSample& s, std::size_t index)
{
    return "aerodynamic sample '" + s.id + "' (number " + std::to_string(index) + ")";
}

void requireFiniteVector(const Eigen::VectorXd& v, const std::string& what)
{
    for (Eigen::Index j = 0; j < v.size(); ++j)
        if (!std::isfinite(v[j]))
            throw InputError(what + " " + std::to_string(j) + " is not finite (" + std::to_string(v[j]) + ")");
}

void validate(const std::vector<AerodynamicSample>& samples, const Eigen::VectorXd& scale, const ShapeMetric& metric)
{
    if (scale.size() == 0)
        throw InputError("aerodynamic model: the coordinate scale is empty");
    for (Eigen::Index j = 0; j < scale.size(); ++j)
        requirePositive(scale[j], "aerodynamic model: coordinateScale[" + std::to_string(j) + "]");
    if (metric.size() != scale.size())
        throw InputError("aerodynamic model: the shape metric has " + std::to_string(metric.size())
                         + " coordinates, the scale " + std::to_string(scale.size()));
    if (samples.empty())
        throw InputError("aerodynamic model: no samples (at least one flow solve is needed)");
    const std::string n = std::to_string(scale.size());
    for (std::size_t i = 0; i < samples.size(); ++i) {
        const AerodynamicSample& s = samples[i];
        const std::string name = describe(s, i);
        if (s.q.size() != scale.size())
            throw InputError(name + ": q has " + std::to_string(s.q.size()) + " coordinates, the model " + n);
        if (s.forces.size() != scale.size())
            throw InputError(name + ": " + std::to_string(s.forces.size()) + " generalised forces for " + n
                             + " coordinates");
        requireFiniteVector(s.q, name + ": q");
        requireFiniteVector(s.forces, name + ": force");
        requireFinite(s.velocity, name + ": velocity");
        requireFinite(s.drag, name + ": drag");
        requireFinite(s.lift, name + ": lift");
        requirePositive(s.lambda, name + ": lambda (1/2 rho U^2)");
    }
}

// Validates first (so a bad sample is named before any fit), then the
// samples as GP data: inputs x = T q, outputs [F / lambda, drag / lambda, lift / lambda].
GaussianProcess fitProcess(const std::vector<AerodynamicSample>& samples, const Eigen::VectorXd& scale,
                           const ShapeMetric& metric, const GaussianProcessOptions& options)
{
    validate(samples, scale, metric);
    const Eigen::Index n = scale.size(), m = static_cast<Eigen::Index>(samples.size());
    Eigen::MatrixXd inputs(m, n), outputs(m, n + 2);
    for (Eigen::Index i = 0; i < m; ++i) {
        const AerodynamicSample& s = samples[static_cast<std::size_t>(i)];
        inputs.row(i) = metric.map(s.q).transpose();
        outputs.row(i).head(n) = s.forces.transpose() / s.lambda;
        outputs(i, n) = s.drag / s.lambda;
        outputs(i, n + 1) = s.lift / s.lambda;
    }
    return GaussianProcess(inputs, outputs, options);
}

}  // namespace

AerodynamicModel::AerodynamicModel(std::vector<AerodynamicSample> samples,
                                   const Eigen::Ref<const Eigen::VectorXd>& coordinateScale,
                                   const GaussianProcessOptions& options)
    : AerodynamicModel(std::move(samples), coordinateScale, ShapeMetric::coordinateScale(coordinateScale), options)
{
}

AerodynamicModel::AerodynamicModel(std::vector<AerodynamicSample> samples,
                                   const Eigen::Ref<const Eigen::VectorXd>& coordinateScale, const ShapeMetric& metric,
                                   const GaussianProcessOptions& options)
    : samples_(std::move(samples)), scale_(coordinateScale), metric_(metric),
      process_(fitProcess(samples_, scale_, metric_, options))
{
}

double AerodynamicModel::distanceToNearestSample(const Eigen::Ref<const Eigen::VectorXd>& q) const
{
    SNAPFOAM_ASSERT(q.size() == scale_.size(), "aerodynamic model: state has the wrong size");
    return process_.distanceToNearestSample(metric_.map(q));
}

Eigen::VectorXd AerodynamicModel::forces(const Eigen::Ref<const Eigen::VectorXd>& q) const
{
    SNAPFOAM_ASSERT(q.size() == scale_.size(), "aerodynamic model: state has the wrong size");
    return process_.mean(metric_.map(q)).head(scale_.size());
}

Eigen::MatrixXd AerodynamicModel::forceJacobian(const Eigen::Ref<const Eigen::VectorXd>& q) const
{
    SNAPFOAM_ASSERT(q.size() == scale_.size(), "aerodynamic model: state has the wrong size");
    const Eigen::Index n = scale_.size();
    // x = T q: dc/dq = dc/dx T
    return process_.meanJacobian(metric_.map(q)).topRows(n) * metric_.matrix();
}

Eigen::VectorXd AerodynamicModel::forcesStandardDeviation(const Eigen::Ref<const Eigen::VectorXd>& q) const
{
    SNAPFOAM_ASSERT(q.size() == scale_.size(), "aerodynamic model: state has the wrong size");
    return process_.standardDeviation(metric_.map(q)).head(scale_.size());
}

double AerodynamicModel::dragPerLambda(const Eigen::Ref<const Eigen::VectorXd>& q) const
{
    SNAPFOAM_ASSERT(q.size() == scale_.size(), "aerodynamic model: state has the wrong size");
    return process_.mean(metric_.map(q))[scale_.size()];
}

double AerodynamicModel::liftPerLambda(const Eigen::Ref<const Eigen::VectorXd>& q) const
{
    SNAPFOAM_ASSERT(q.size() == scale_.size(), "aerodynamic model: state has the wrong size");
    return process_.mean(metric_.map(q))[scale_.size() + 1];
}

Eigen::Vector2d AerodynamicModel::dragLiftStandardDeviation(const Eigen::Ref<const Eigen::VectorXd>& q) const
{
    SNAPFOAM_ASSERT(q.size() == scale_.size(), "aerodynamic model: state has the wrong size");
    return process_.standardDeviation(metric_.map(q)).tail<2>();
}

double AerodynamicModel::relativeError(const Eigen::Ref<const Eigen::VectorXd>& q) const
{
    // In the scaled coordinates every component of c scale is the work per unit
    // scaled displacement, so the norms weigh the coordinates alike.
    const double error = forcesStandardDeviation(q).cwiseProduct(scale_).norm();
    const double size = forces(q).cwiseProduct(scale_).norm();
    if (size > 0.0)
        return error / size;
    return error > 0.0 ? std::numeric_limits<double>::infinity() : 0.0;
}

Eigen::VectorXd AerodynamicModel::forcesNoise() const { return process_.noiseStandardDeviation().head(scale_.size()); }

}  // namespace snapfoam::shell
