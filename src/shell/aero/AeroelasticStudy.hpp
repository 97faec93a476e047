// SPDX-License-Identifier: GPL-3.0-or-later
// Every equilibrium branch of the shell under the aerodynamic load,
//   R(q, lambda) = grad E(q) - lambda c(q) = 0,  lambda = 1/2 rho U^2,
// with c(q) the AerodynamicModel learned from the stored flow solves, and the
// flow solves the model still needs (the caller runs them and calls again).
//
// One call = one round of an adaptive study:
//  - branches are traced by pseudo-arclength continuation through folds from
//    every stable unloaded state, and from seeds of other branches (the
//    equilibria of the shell under each sample's forces frozen in direction,
//    corrected onto the model's equilibria); a trace stops where the model's
//    error exceeds modelTolerance, and that point becomes an "extend" request;
//    a seed where the model is not trusted becomes an "explore" request;
//  - once no branch needs more samples, each fold and a few points per branch
//    are checked by a direct flow solve at that shape and velocity ("verify"):
//    the coupled residual |grad E(q) - lambda c_CFD(q)| / |lambda c_CFD(q)|
//    (scaled coordinates) must be below verifyTolerance.
// Stability under a non-conservative load: the stiffness K = Hess E - lambda
// dc/dq is not symmetric. A state is called stable when every eigenvalue of K
// has a positive real part (no divergence: the static criterion). A complex
// pair is flagged: whether it flutters needs the shell's mass and the flow's
// damping, which a quasi-static model does not have.
#pragma once

#include "aero/AeroShellStates.hpp"
#include "aero/AerodynamicModel.hpp"
#include "aero/FrozenLoadLimit.hpp"
#include "model/ShellEnergyModel.hpp"

#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace snapfoam::shell {

struct AeroelasticStudyOptions {
    double density = 1.225;          ///< kg/m^3, that of the flow solves' forces
    double velocityMax = 60;         ///< m/s: branches are traced up to this velocity
    double solveVelocityMin = 10;    ///< m/s: samples wanted below it are solved at it (F scales with U^2)
    double modelTolerance = 0.2;     ///< relative error of c allowed anywhere along a traced branch
    /// Velocity error allowed at a branch point: at a fixed shape lambda ~ |c|,
    /// so U (c + dc) differs by 1/2 U |dc|/|c|; the model must be accurate where
    /// the load matters (fast flow, folds), not where it hardly moves the shell.
    double velocityTolerance = 0.5;  ///< m/s
    /// The distance between shapes that the model of c(q) works in, its length
    /// scale and trustRadius are stated in: "coordinateScale" (q / scale) or
    /// "surfaceSlope" (the surface's RMS slope change, the same for any
    /// kinematics; aero/ShapeMetric.hpp).
    std::string shapeMetric = "coordinateScale";
    /// How the outputs of the model of c(q) (the N generalised forces, drag,
    /// lift) weigh in the fit of its shared hyperparameters: "uniform" (1
    /// each) or "load" (force j by its share of the samples' scaled load,
    /// N (c_j scale_j)^2 / sum_k (c_k scale_k)^2 in RMS over the samples;
    /// drag and lift 1 each): with 36 forces most are small and
    /// noise-dominated, and an unweighted fit follows them to a short length
    /// scale and a large noise.
    std::string fitWeights = "uniform";
    /// Distance (in shapeMetric) from the nearest flow solve beyond
    /// which the model is never trusted, whatever its own sd says: a Gaussian
    /// process fitted to a handful of solves is overconfident (the first aileron
    /// round trusted two solves at one shape 1.9 scaled units away).
    double trustRadius = 0.5;
    /// An extend solve goes this fraction of the first untrusted point's
    /// distance to the nearest solve beyond that point, along the branch's
    /// tangent (0: at the point itself).
    double extendLookahead = 0;
    double verifyTolerance = 0.05;   ///< coupled residual a verification solve must meet
    int verifyPointsPerBranch = 3;   ///< besides the folds
    double verifyMatchDistance = 0.03;  ///< scaled |q - q_sample| within which a solve verifies a point
    int maxExploreSamples = 4;       ///< solves spent looking for branches not connected to the unloaded one
    double distinctBranchDistance = 0.05;  ///< scaled distance beyond which a seed is a new branch
    double meshForceBias = 0;        ///< the mesh's generalised forces are low by this fraction (mesh study)
    double meshForceBiasUncertainty = 0;  ///< its uncertainty (fraction)
    bool requestVerification = true; ///< false: report verification only from solves already stored
    /// Where the energy lacks the structure of the exhaustive search (any N,
    /// clamp, support), the frozen-load barrier comes from the frozen-load path
    /// traced by continuation from the state (one trace per point): at this
    /// many stable points per branch, evenly spread (0: none).
    int barrierPointsPerBranch = 8;
    GaussianProcessOptions process;
    void validate() const;           ///< throws InputError naming the entry
};

/// The model of c(q) over the samples, in the options' shape metric and
/// Gaussian-process options: the one used by every round and probe.
AerodynamicModel makeAerodynamicModel(std::vector<AerodynamicSample> samples, const ShellEnergyModel& model,
                                      const AeroelasticStudyOptions& options);

struct AeroBranchPoint {
    Eigen::VectorXd q;
    double lambda = 0, velocity = 0;      ///< Pa, m/s
    double drag = 0, lift = 0, dragSd = 0, liftSd = 0;  ///< N (model mean and sd)
    double tipRotationDeg = 0;            ///< rotation of the centreline at the tip
    double smallestRealPart = 0;          ///< of the eigenvalues of K (scaled coordinates)
    double smallestSymmetric = 0;         ///< smallest eigenvalue of (K + K^T)/2
    bool complexPair = false;             ///< K has a complex eigenvalue pair
    bool stable = false;                  ///< every eigenvalue of K has a positive real part
    double modelError = 0;                ///< relative error of c at q (see modelTolerance)
    /// How close a snap is without a fold: the energy barrier (J) from this state
    /// to the lowest unstable equilibrium of the shell under the load frozen at
    /// this state (lambda c(q) held fixed: "the barrier of the frozen load", a
    /// turbulent gust must supply it); NaN when that load has no other
    /// equilibrium or the state is unstable, or where it was not computed
    /// (AeroelasticStudyResult::barrierMethod says which points have it).
    double frozenLoadBarrier = std::numeric_limits<double>::quiet_NaN();
    int frozenLoadStableStates = 0;       ///< stable equilibria of that frozen load found (1: monostable)
    /// Smallest eigenvalue of Hess E at q (scaled coordinates): the stiffness of
    /// the shell under the load frozen at this state (a dead load adds none).
    /// Positive: a minimum of that frozen load, a state a velocity loop can
    /// hold; not positive on a stable point: a saddle held only by -lambda dc/dq
    /// (FrozenLoadLimit.hpp). At every point, any kinematics.
    double frozenLoadSmallestEigenvalue = std::numeric_limits<double>::quiet_NaN();
    /// The staggered iteration's gain at this state (StaggeredGain.hpp): the
    /// spectral radius of lambda (Hess E)^-1 dc/dq (above 1: a lagged or
    /// unrelaxed fixed-point iteration cannot converge to this state) and the
    /// real part of its dominant eigenvalue (negative: the iterates alternate).
    double staggeredGain = std::numeric_limits<double>::quiet_NaN();
    double staggeredGainDominantReal = std::numeric_limits<double>::quiet_NaN();
};

struct AeroBranch {
    int id = 0;
    std::string origin;                 ///< where the trace started
    std::vector<AeroBranchPoint> points;  ///< in arclength order
    std::string stopReason;
    bool needsSamples = false;          ///< the trace ended where the model is not trusted
};

struct FoldErrorBar {
    double model = 0;  ///< m/s, from the model's posterior sd of c at the fold
    double noise = 0;  ///< m/s, one flow solve's remeshing noise (the fitted observation noise)
    double mesh = 0;   ///< m/s, the uncertainty of the mesh-level correction
    double total = 0;  ///< m/s, the three in quadrature
};

struct AeroFold {
    int branch = 0;
    AeroBranchPoint point;
    bool loadMaximum = false;        ///< lambda peaks: the branch ends when loading (snap-through)
    /// snapThrough (a stable branch ends at a lambda maximum), snapBack (at a
    /// lambda minimum), unstableFold (both sides unstable: no physical event),
    /// or unresolvedStretch (one of two folds bounding a stable stretch
    /// narrower than their model and noise error bars: not resolved, no event)
    std::string kind;
    bool stableBranchEnds = false;
    int segment = 0;  ///< the fold lies between branch points segment and segment + 1
    /// The last stable branch point next to the fold (its velocity, m/s; NaN if
    /// none within a few points), and whether stability was lost there through
    /// a complex pair of K before the fold (flutter-like: the quasi-static
    /// model cannot say what the shell does there, only that it cannot stay)
    double stableUntil = std::numeric_limits<double>::quiet_NaN();
    bool complexPairBeforeFold = false;
    /// Where the shell lands: the stable state of another stretch at the fold's
    /// velocity (branch id, -1 when there is none in the traced diagram).
    int landingBranch = -1;
    Eigen::VectorXd landing;
    FoldErrorBar error;
    /// Where the stable stretch ending here stops being a frozen-load minimum
    /// (the limit of every velocity loop), and the gap to the fold: not part of
    /// `error` (FrozenLoadLimit.hpp says why).
    FrozenLoadLimit frozenLoad;
    double velocityMeshCorrected = 0;  ///< m/s, with the forces raised by meshForceBias
    bool verified = false;
    std::optional<double> residual;  ///< of the matching verification solve
    std::string verificationSample;
};

struct AeroRequest {
    Eigen::VectorXd q;
    double velocity = 0;
    std::string kind;    ///< start | scaling | extend | explore | verify
    std::string reason;
};

struct AeroVerification {
    std::string target;   ///< "fold k" or "branch b point p"
    std::string sample;
    std::string sampleKind;  ///< "verify", or the extend/explore solve that met the tolerance there
    double velocity = 0;
    double distance = 0;  ///< scaled |q_target - q_sample|
    double residual = 0;
    bool passed = false;
};

/// Every stored solve at its own shape and velocity: how far that state is
/// from a coupled equilibrium (the same residual as a verification's).
struct AeroSolveResidual {
    std::string sample, kind;
    double velocity = 0;
    double residual = 0;
    Eigen::VectorXd forces;  ///< generalised forces F_j (N, whole shell)
    /// Could any velocity hold this shape? The lambda that best balances
    /// grad E(q) = lambda c(q) (least squares, scaled coordinates), its
    /// velocity (NaN when lambda <= 0: the flow pushes the other way), and the
    /// misalignment |grad E - lambda c| / |grad E| left (0: an equilibrium at
    /// that velocity; near 1: no velocity holds it).
    double holdingVelocity = 0;
    double misalignment = 0;
};

/// A seed of another branch that no solve has looked at: where the model is
/// not trusted and the exploration budget is spent (complete stays false).
struct AeroUnexploredSeed {
    Eigen::VectorXd q;
    double velocity = 0;  ///< m/s, of the seed's load
    std::string what;
};

struct AeroelasticStudyResult {
    std::vector<Eigen::VectorXd> unloaded;     ///< stable equilibria at lambda = 0
    bool unloadedExhaustive = false;
    std::string unloadedMethod;
    std::vector<AeroBranch> branches;
    std::vector<AeroFold> folds;
    /// (branch, point) of the points ending a stable segment that lies in a
    /// stretch the model cannot resolve (between two unresolvedStretch folds)
    std::vector<std::pair<int, int>> unresolvedStretchPoints;
    std::vector<AeroRequest> requests;         ///< the solves still needed
    std::vector<AeroVerification> verifications;
    std::vector<AeroSolveResidual> solveResiduals;  ///< one per stored solve
    /// Nothing left to do: no request, no unexplored seed, every verification
    /// target matched by a solve (within verifyMatchDistance, and for a fold
    /// within its error bar in U) that passed. `incomplete` says why not.
    bool complete = false;
    /// The branches are sampled and explored (no request other than verify,
    /// no unexplored seed): what a sweep on stored solves calls covered.
    bool covered = false;
    std::vector<std::string> incomplete;
    std::vector<AeroUnexploredSeed> unexploredSeeds;
    std::vector<std::string> failedVerifications;  ///< target: residual above verifyTolerance
    std::vector<std::string> unverifiedTargets;    ///< targets without a matching verify solve
    std::string barrierMethod;                 ///< how frozenLoadBarrier was computed, and where
    /// Wall time of this round's parts (s): model, branches, frozenSeeds (new
    /// solves' only: the others come from the shell states), seeds, barrier,
    /// verification.
    std::vector<std::pair<std::string, double>> seconds;
    /// m/s: the first velocity interval with two or more stable states (from
    /// the traced branches, to 0.05 m/s), and all of them.
    std::optional<std::pair<double, double>> bistableInterval;
    std::vector<std::pair<double, double>> bistableIntervals;
    std::optional<double> scalingDifference;   ///< relative |c(U1) - c(U2)| at the same shape, when solved
    std::vector<std::string> notes;
    int samples = 0;
    GaussianProcessHyperparameters hyperparameters;
    Eigen::VectorXd forcesNoise;               ///< fitted per-solve noise of c
};

/// Throws InputError for bad options or samples, ConvergenceError when the
/// unloaded state or a continuation fails. Computes the shell's states itself.
AeroelasticStudyResult runAeroelasticStudy(const ShellEnergyModel& model, const std::vector<AerodynamicSample>& samples,
                                           const AeroelasticStudyOptions& options);
/// The same with the shape-only states given (computeAeroShellStates, or
/// read back from a cache): InputError when their key is not the model's.
/// The frozen-direction seeds of samples not yet in states.frozen are
/// computed and added (so the caller can store them for the next round).
AeroelasticStudyResult runAeroelasticStudy(const ShellEnergyModel& model, const std::vector<AerodynamicSample>& samples,
                                           const AeroelasticStudyOptions& options, AeroShellStates& states);

/// Marks as "unresolvedStretch" the two folds of a branch (with their kinds,
/// stableBranchEnds, segments and error bars set) that bound a stable stretch
/// narrower in velocity than the sum of their model and noise error bars, and
/// lists that stretch's points in r.unresolvedStretchPoints. Part of every
/// study's fold classification; public for its tests.
void markUnresolvedStretches(AeroelasticStudyResult& r);

/// branches.csv: branch,point,lambda,U,<coordinates>,drag,lift,dragSd,liftSd,
/// tipRotation_deg,stable,smallestRealPart,complexPair,modelError,
/// frozenLoadBarrier_J (empty where none), frozenLoadStableStates,
/// frozenLoadSmallestEigenvalue, marginToFold_m_s, staggeredGain, staggeredGainDominantReal.
void writeAeroBranchesCsv(const std::string& path, const ShellEnergyModel& model, const AeroelasticStudyResult& r);
/// folds.json (folds, bistable interval, verification, model, notes).
void writeAeroFoldsJson(const std::string& path, const ShellEnergyModel& model, const AeroelasticStudyOptions& options,
                        const AeroelasticStudyResult& r);
/// requests.json: {"complete", "requests": [{q, U, kind, reason}]}.
void writeAeroRequestsJson(const std::string& path, const AeroelasticStudyResult& r);
/// A few lines for the terminal.
std::string summariseAeroelasticStudy(const AeroelasticStudyResult& r);

}  // namespace snapfoam::shell
