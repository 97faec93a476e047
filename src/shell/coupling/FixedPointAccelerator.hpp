// SPDX-License-Identifier: GPL-3.0-or-later
// Accelerators of the partitioned fluid-structure fixed point. The coupled
// solver holds a load x_k (the generalised forces the shell carries, scaled
// units, a handful of entries) and gets back its image H(x_k) (the forces the
// flow gives the shell in the state x_k leads to); the coupled answer is the
// fixed point x* = H(x*). Plain iteration x_{k+1} = H(x_k) diverges as soon
// as the interaction has an eigenvalue beyond -1 (the added-mass-like
// instability of a light shell in a dense flow), so the next load is chosen
// from the residual r_k = H(x_k) - x_k and the history instead:
//   - "constant": x_{k+1} = x_k + w0 r_k, a fixed under-relaxation;
//   - "aitken": the same with Aitken's dynamic factor in the vector form of
//     Irons & Tuck (1969) as used by Kuettler & Wall (2008),
//       w_k = -w_{k-1} r_{k-1}.(r_k - r_{k-1}) / |r_k - r_{k-1}|^2,
//     clamped to [minRelaxation, maxRelaxation]; w0 for the first step, and
//     w_{k-1} kept when r_k = r_{k-1};
//   - "IQN-ILS": the interface quasi-Newton method with an approximation of
//     the inverse Jacobian from a least-squares model (Degroote, Bathe &
//     Vierendeels 2009). It keeps the consecutive differences
//       V = [dr_k, dr_{k-1}, ...],  W = [dH_k, dH_{k-1}, ...],
//       dr_k = r_k - r_{k-1},  dH_k = H(x_k) - H(x_{k-1}),
//     newest first (they span the same space as the paper's r_k - r_i),
//     solves V c = -r_k in the least-squares sense by a Householder QR and
//     steps x_{k+1} = x_k + W c + r_k. At most min(maxColumns, n) columns
//     are kept, the oldest dropped first. Before each solve the QR filter of
//     Haelterman et al. (2016) removes, one at a time and for good, the first
//     (so the oldest of a dependent set) column whose R diagonal is below
//     filter * |R(0,0)|; a nearly dependent secant pair would otherwise make
//     the least-squares coefficients blow up. With no pair left (the first
//     step, after restart(), or all filtered) the step is x_k + w0 r_k.
// For a linear H, once V spans the whole space the IQN-ILS step lands on the
// fixed point exactly (the secant equations are then the map itself).
//
// A restart() forgets the history (after a snap or a remesh makes the old
// differences meaningless); the dimension is fixed between restarts.
//
// A caller may take only part of a step (ShellCouplingIteration stops short
// of a fold) and says so with shortenLastStep(): Aitken's secant is the
// change of residual over the step actually taken, so its next factor must
// start from the factor actually applied, not the one proposed (with the
// proposed one, the factor after a step shortened to s of itself is 1/s too
// large). IQN-ILS needs nothing: its differences are of the residuals and
// images measured at the loads actually used.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>

namespace snapfoam::shell {

struct AcceleratorOptions {
    /// First step (and the first after restart()): x + w0 (H(x) - x); in (0, 1].
    double initialRelaxation = 0.5;
    /// Aitken's factor is clamped to [minRelaxation, maxRelaxation];
    /// 0 < minRelaxation <= maxRelaxation, both finite.
    double minRelaxation = 0.05;
    double maxRelaxation = 1.0;
    /// IQN-ILS: secant pairs kept (the oldest dropped first); >= 1.
    int maxColumns = 8;
    /// IQN-ILS: QR filter; a column whose R diagonal is below
    /// filter * |R(0,0)| is dropped. In [0, 1) (0 drops only exactly
    /// dependent columns).
    double filter = 1e-10;

    /// Throws InputError naming the bad entry.
    void validate() const;
};

class FixedPointAccelerator {
public:
    virtual ~FixedPointAccelerator() = default;

    /// x_{k+1} from x_k and its image H(x_k). InputError for non-finite
    /// entries; a size mismatch (between x and image, or with the previous
    /// calls since the last restart) is a programmer error (std::logic_error).
    virtual Eigen::VectorXd next(const Eigen::Ref<const Eigen::VectorXd>& x,
                                 const Eigen::Ref<const Eigen::VectorXd>& image) = 0;
    /// Forget the history: the next step is x + w0 r.
    virtual void restart() = 0;
    /// The last step was taken only `factor` (in (0, 1]) of the way from x_k
    /// to the x_{k+1} next() returned, along the same line; the next call
    /// gets that shortened load as its x. std::logic_error for a factor
    /// outside (0, 1] or before any step.
    void shortenLastStep(double factor);
    /// "constant", "aitken" or "IQN-ILS".
    virtual std::string name() const = 0;

    /// Effective relaxation of the last step, |x_{k+1} - x_k| / |H(x_k) - x_k|
    /// (0 when the residual was 0, and before any step), shortened ones as
    /// taken.
    double lastRelaxation() const { return lastRelaxation_; }
    /// Secant pairs used in the last IQN-ILS step (0 for the other methods).
    int secantPairs() const { return secantPairs_; }

protected:
    explicit FixedPointAccelerator(const AcceleratorOptions& options);

    /// Checks the input (finite entries, sizes) and returns r = image - x.
    Eigen::VectorXd residual(const Eigen::Ref<const Eigen::VectorXd>& x,
                             const Eigen::Ref<const Eigen::VectorXd>& image);
    /// Records the effective relaxation of a step dx taken for residual r.
    void recordStep(const Eigen::VectorXd& dx, const Eigen::VectorXd& r);
    /// Forgets the dimension and the reported figures (for restart()).
    void resetBase();
    /// What shortenLastStep means to the method (nothing by default).
    virtual void shortened(double /*factor*/) {}

    AcceleratorOptions options_;
    double lastRelaxation_ = 0;
    int secantPairs_ = 0;

private:
    Eigen::Index dimension_ = -1;  ///< -1 until the first call after a restart
};

/// "constant" (fixed under-relaxation initialRelaxation), "aitken" or
/// "IQN-ILS"; anything else, or invalid options, is an InputError.
std::unique_ptr<FixedPointAccelerator> makeAccelerator(const std::string& name,
                                                       const AcceleratorOptions& options = {});

}  // namespace snapfoam::shell
