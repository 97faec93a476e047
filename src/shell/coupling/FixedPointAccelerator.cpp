// SPDX-License-Identifier: GPL-3.0-or-later
#include "coupling/FixedPointAccelerator.hpp"

#include "core/Error.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <deque>
#include <sstream>

namespace snapfoam::shell {

void AcceleratorOptions::validate() const
{
    auto bad = [](const std::string& entry, double value, const std::string& rule) {
        std::ostringstream msg;
        msg << "fixed-point accelerator: " << entry << " " << rule << ", got " << value;
        throw InputError(msg.str());
    };
    if (!std::isfinite(initialRelaxation) || !(initialRelaxation > 0.0 && initialRelaxation <= 1.0))
        bad("initialRelaxation", initialRelaxation, "must be in (0, 1]");
    if (!std::isfinite(minRelaxation) || !(minRelaxation > 0.0))
        bad("minRelaxation", minRelaxation, "must be a positive finite number");
    if (!std::isfinite(maxRelaxation) || !(maxRelaxation > 0.0))
        bad("maxRelaxation", maxRelaxation, "must be a positive finite number");
    if (minRelaxation > maxRelaxation) {
        std::ostringstream msg;
        msg << "fixed-point accelerator: minRelaxation (" << minRelaxation << ") must not exceed maxRelaxation ("
            << maxRelaxation << ")";
        throw InputError(msg.str());
    }
    if (maxColumns < 1) bad("maxColumns", maxColumns, "must be at least 1");
    if (!std::isfinite(filter) || !(filter >= 0.0 && filter < 1.0)) bad("filter", filter, "must be in [0, 1)");
}

FixedPointAccelerator::FixedPointAccelerator(const AcceleratorOptions& options) : options_(options)
{
    options_.validate();
}

Eigen::VectorXd FixedPointAccelerator::residual(const Eigen::Ref<const Eigen::VectorXd>& x,
                                                const Eigen::Ref<const Eigen::VectorXd>& image)
{
    SNAPFOAM_ASSERT(x.size() > 0, "fixed-point accelerator: empty load vector");
    SNAPFOAM_ASSERT(x.size() == image.size(), "fixed-point accelerator: load and image differ in size");
    SNAPFOAM_ASSERT(dimension_ < 0 || x.size() == dimension_,
                    "fixed-point accelerator: the dimension changed between calls without a restart");
    for (Eigen::Index i = 0; i < x.size(); ++i) {
        if (!std::isfinite(x[i]))
            throw InputError(name() + " accelerator: entry " + std::to_string(i) + " of the load x is not finite ("
                             + std::to_string(x[i]) + ")");
        if (!std::isfinite(image[i]))
            throw InputError(name() + " accelerator: entry " + std::to_string(i) + " of the image H(x) is not finite ("
                             + std::to_string(image[i]) + ")");
    }
    dimension_ = x.size();
    return image - x;
}

void FixedPointAccelerator::recordStep(const Eigen::VectorXd& dx, const Eigen::VectorXd& r)
{
    const double rn = r.norm();
    lastRelaxation_ = rn > 0.0 ? dx.norm() / rn : 0.0;
}

void FixedPointAccelerator::shortenLastStep(double factor)
{
    SNAPFOAM_ASSERT(factor > 0.0 && factor <= 1.0, "fixed-point accelerator: a step shortened by a factor outside (0, 1]");
    SNAPFOAM_ASSERT(dimension_ >= 0, "fixed-point accelerator: a step shortened before any step");
    lastRelaxation_ *= factor;
    shortened(factor);
}

void FixedPointAccelerator::resetBase()
{
    dimension_ = -1;
    lastRelaxation_ = 0;
    secantPairs_ = 0;
}

namespace {

class ConstantRelaxation final : public FixedPointAccelerator {
public:
    explicit ConstantRelaxation(const AcceleratorOptions& o) : FixedPointAccelerator(o) {}
    Eigen::VectorXd next(const Eigen::Ref<const Eigen::VectorXd>& x,
                         const Eigen::Ref<const Eigen::VectorXd>& image) override
    {
        const Eigen::VectorXd r = residual(x, image);
        const Eigen::VectorXd dx = options_.initialRelaxation * r;
        recordStep(dx, r);
        return x + dx;
    }
    void restart() override { resetBase(); }
    std::string name() const override { return "constant"; }
};

class AitkenRelaxation final : public FixedPointAccelerator {
public:
    explicit AitkenRelaxation(const AcceleratorOptions& o) : FixedPointAccelerator(o) {}
    Eigen::VectorXd next(const Eigen::Ref<const Eigen::VectorXd>& x,
                         const Eigen::Ref<const Eigen::VectorXd>& image) override
    {
        const Eigen::VectorXd r = residual(x, image);
        if (!hasPrevious_) {
            w_ = options_.initialRelaxation;
        } else {
            const Eigen::VectorXd dr = r - previous_;
            const double d2 = dr.squaredNorm();
            // Identical residuals carry no secant information: keep w_{k-1}.
            if (d2 > 0.0)
                w_ = std::clamp(-w_ * previous_.dot(dr) / d2, options_.minRelaxation, options_.maxRelaxation);
        }
        previous_ = r;
        hasPrevious_ = true;
        const Eigen::VectorXd dx = w_ * r;
        recordStep(dx, r);
        return x + dx;
    }
    void restart() override
    {
        resetBase();
        hasPrevious_ = false;
        previous_.resize(0);
    }
    std::string name() const override { return "aitken"; }

protected:
    // The factor the next secant starts from is the one applied
    void shortened(double factor) override { w_ *= factor; }

private:
    bool hasPrevious_ = false;
    Eigen::VectorXd previous_;  ///< r_{k-1}
    double w_ = 0;              ///< w_{k-1}, as applied (clamped, then shortened)
};

class InterfaceQuasiNewtonILS final : public FixedPointAccelerator {
public:
    explicit InterfaceQuasiNewtonILS(const AcceleratorOptions& o) : FixedPointAccelerator(o) {}
    Eigen::VectorXd next(const Eigen::Ref<const Eigen::VectorXd>& x,
                         const Eigen::Ref<const Eigen::VectorXd>& image) override
    {
        const Eigen::VectorXd r = residual(x, image);
        const Eigen::Index n = r.size();
        if (hasPrevious_) {
            dr_.push_front(r - previousResidual_);
            dh_.push_front(image - previousImage_);
            const std::size_t cap = static_cast<std::size_t>(std::min<Eigen::Index>(options_.maxColumns, n));
            while (dr_.size() > cap) {
                dr_.pop_back();
                dh_.pop_back();
            }
            filter();
        }
        previousResidual_ = r;
        previousImage_ = image;
        hasPrevious_ = true;

        Eigen::VectorXd dx;
        secantPairs_ = static_cast<int>(dr_.size());
        if (dr_.empty()) {
            dx = options_.initialRelaxation * r;
        } else {
            const Eigen::MatrixXd V = columns(dr_, n), W = columns(dh_, n);
            const Eigen::HouseholderQR<Eigen::MatrixXd> qr(V);
            const Eigen::VectorXd c = qr.solve(-r);
            dx = W * c + r;
        }
        recordStep(dx, r);
        return x + dx;
    }
    void restart() override
    {
        resetBase();
        hasPrevious_ = false;
        dr_.clear();
        dh_.clear();
    }
    std::string name() const override { return "IQN-ILS"; }

private:
    static Eigen::MatrixXd columns(const std::deque<Eigen::VectorXd>& d, Eigen::Index n)
    {
        Eigen::MatrixXd M(n, static_cast<Eigen::Index>(d.size()));
        for (std::size_t j = 0; j < d.size(); ++j) M.col(static_cast<Eigen::Index>(j)) = d[j];
        return M;
    }

    // QR filter: the first column (in the newest-first order) whose R
    // diagonal is small against |R(0,0)| is removed for good, and the QR is
    // redone, until every diagonal passes. An exactly zero diagonal always
    // fails (also for column 0, where the relative test says nothing).
    void filter()
    {
        while (!dr_.empty()) {
            const Eigen::HouseholderQR<Eigen::MatrixXd> qr(columns(dr_, dr_.front().size()));
            const Eigen::MatrixXd& R = qr.matrixQR();  // R is its upper triangle
            const double r00 = std::abs(R(0, 0));
            std::size_t drop = dr_.size();
            for (std::size_t j = 0; j < dr_.size(); ++j) {
                const double rjj = std::abs(R(static_cast<Eigen::Index>(j), static_cast<Eigen::Index>(j)));
                if (rjj == 0.0 || (j > 0 && rjj < options_.filter * r00)) {
                    drop = j;
                    break;
                }
            }
            if (drop == dr_.size()) return;
            dr_.erase(dr_.begin() + static_cast<std::ptrdiff_t>(drop));
            dh_.erase(dh_.begin() + static_cast<std::ptrdiff_t>(drop));
        }
    }

    bool hasPrevious_ = false;
    Eigen::VectorXd previousResidual_, previousImage_;
    std::deque<Eigen::VectorXd> dr_, dh_;  ///< V and W, newest column first
};

}  // namespace

std::unique_ptr<FixedPointAccelerator> makeAccelerator(const std::string& name, const AcceleratorOptions& options)
{
    if (name == "constant") return std::make_unique<ConstantRelaxation>(options);
    if (name == "aitken") return std::make_unique<AitkenRelaxation>(options);
    if (name == "IQN-ILS") return std::make_unique<InterfaceQuasiNewtonILS>(options);
    throw InputError("fixed-point accelerator: unknown method '" + name
                     + "' (valid names: constant, aitken, IQN-ILS)");
}

}  // namespace snapfoam::shell
