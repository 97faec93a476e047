// SPDX-License-Identifier: GPL-3.0-or-later
// The root switches (Kinematics.hpp RootRestraints): a compliant support (a
// rigid rotation phi against k_phi) and an imperfect clamp (the root line on
// an elastic foundation, k_w and k_s). Checked: the perfect clamp is bit for
// bit the paper's model; the springs are present exactly and nothing else
// changes for the support; finite differences of the extended energy; the
// stiff limits give the perfect clamp's F1, F2; the rotated surface is the
// rigidly rotated shell; the generalised force of phi is the moment of the
// loads about the clamp axis.
#include "core/Error.hpp"
#include "equilibria/Continuation.hpp"
#include "equilibria/Equilibria.hpp"
#include "equilibria/FoldLocator.hpp"
#include "equilibria/LoadSweep.hpp"
#include "equilibria/LocalMinimiser.hpp"
#include "loads/LoadModel.hpp"
#include "model/ShellEnergyModel.hpp"
#include "surface/GeneralisedForces.hpp"
#include "surface/ShellSurface.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <optional>

using namespace snapfoam::shell;

namespace {

const std::vector<PolynomialTerm> paperTerms = Kinematics::paperAnsatz().terms();

RootRestraints support(double k)
{
    RootRestraints r;
    r.supportRotationalStiffness = k;
    return r;
}

RootRestraints clamp(double kw, double ks)
{
    RootRestraints r;
    r.rootDisplacementStiffness = kw;
    r.rootSlopeStiffness = ks;
    return r;
}

// F1, F2 of the shallow tip dead load by the exhaustive search.
std::pair<double, double> exhaustiveThresholds(const ShellEnergyModel& model)
{
    const EquilibriumFinder finder(model);
    const BistabilityThresholds t =
        findBistabilityThresholds(model, finder, shallowTipLoadDirection(model), 60.0, 301);
    EXPECT_TRUE(t.snapBack && t.snapThrough) << t.note;
    return {t.snapBack->load, t.snapThrough->load};
}

// F1, F2 along the continuation of the curled unloaded state (any energy).
std::pair<double, double> continuationThresholds(const ShellEnergyModel& model, const Eigen::VectorXd& start)
{
    const Eigen::VectorXd scale = model.coordinateScale();
    const MinimiserResult m = minimiseLoadedEnergy(model.total().scaled(scale), Eigen::VectorXd::Zero(model.size()),
                                                   start.cwiseQuotient(scale), MinimiserOptions{});
    EXPECT_TRUE(m.converged) << m.message;
    const Eigen::VectorXd q0 = scale.asDiagonal() * m.x;
    const ShallowTipLoad tip(model.kinematics(), model.parameters().planform);
    ContinuationOptions c;
    c.lambdaMin = -60.0;
    c.lambdaMax = 60.0;
    c.lambdaScale = 10.0;
    c.maxFolds = 2;
    const ContinuationResult r = continueEquilibria(model, tip, q0, 0.0, c);
    EXPECT_EQ(r.folds.size(), 2u) << r.stopReason;
    if (r.folds.size() < 2) return {NAN, NAN};
    const FoldLocator locator(model, tip.forces(q0));
    const FoldPoint F2 = locator.locate(r.folds[0].q, r.folds[0].lambda);
    const FoldPoint F1 = locator.locate(r.folds[1].q, r.folds[1].lambda);
    return {F1.load, F2.load};
}

// The paper's unloaded state padded with zeros for the extra coordinates.
Eigen::VectorXd paddedPaperUnloaded(int n)
{
    const ShellEnergyModel paper(ShellParameters::paper(), Kinematics::paperAnsatz());
    const EquilibriumFinder finder(paper);
    Eigen::VectorXd q = Eigen::VectorXd::Zero(n);
    for (const Equilibrium& e : finder.solve(Eigen::VectorXd::Zero(3)).equilibria)
        if (e.stable) q.head(3) = e.q;
    return q;
}

}  // namespace

// -----------------------------------------------------------------------------
// The perfect clamp: no switch, exactly today's model.

TEST(RootRestraints, PerfectClampIsThePaperModelBitForBit)
{
    const Kinematics k = Kinematics::withRoot(paperTerms, RootRestraints{});
    ASSERT_EQ(k.size(), 3);
    EXPECT_EQ(k.supportIndex(), -1);
    EXPECT_TRUE(k.restraints().perfect());
    const ShellEnergyModel a(ShellParameters::paper(), Kinematics::paperAnsatz());
    const ShellEnergyModel b(ShellParameters::paper(), k);
    EXPECT_EQ(a.total().constant(), b.total().constant());
    for (int i = 0; i < 3; ++i) {
        EXPECT_EQ(a.total().linear(i), b.total().linear(i));
        for (int j = 0; j < 3; ++j) {
            EXPECT_EQ(a.total().quadratic(i, j), b.total().quadratic(i, j));
            EXPECT_EQ(b.restraint().quadratic(i, j), 0.0);
            for (int l = 0; l < 3; ++l) {
                EXPECT_EQ(a.total().cubic(i, j, l), b.total().cubic(i, j, l));
                for (int m = 0; m < 3; ++m) EXPECT_EQ(a.total().quartic(i, j, l, m), b.total().quartic(i, j, l, m));
            }
        }
    }
    const auto [F1, F2] = exhaustiveThresholds(b);
    const auto [F1a, F2a] = exhaustiveThresholds(a);
    EXPECT_EQ(F1, F1a);
    EXPECT_EQ(F2, F2a);
    // F1 and F2 themselves are pinned from outside the code by
    // IndependentHeadlineNumbersTest; a zero restraint must not move them.
}

// -----------------------------------------------------------------------------
// Input checks: a term that frees the root needs the restraint that holds it.

TEST(RootRestraints, BadStiffnessIsAnErrorNamingTheEntry)
{
    for (double bad : {0.0, -1.0, std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
        try {
            Kinematics::withRoot(paperTerms, support(bad));
            ADD_FAILURE() << "accepted k_phi = " << bad;
        } catch (const InputError& e) {
            EXPECT_NE(std::string(e.what()).find("rotationalStiffness"), std::string::npos) << e.what();
        }
        try {
            Kinematics::withRoot(paperTerms, clamp(bad, 1.0));
            ADD_FAILURE() << "accepted k_w = " << bad;
        } catch (const InputError& e) {
            EXPECT_NE(std::string(e.what()).find("rootDisplacementStiffness"), std::string::npos) << e.what();
        }
        try {
            Kinematics::withRoot(paperTerms, clamp(1.0, bad));
            ADD_FAILURE() << "accepted k_s = " << bad;
        } catch (const InputError& e) {
            EXPECT_NE(std::string(e.what()).find("rootSlopeStiffness"), std::string::npos) << e.what();
        }
    }
}

TEST(RootRestraints, UnrestrainedRootTermsAreRefused)
{
    auto terms = paperTerms;
    terms.push_back({"phi", 1, 0, 1.0});
    EXPECT_THROW(Kinematics{terms}, InputError);  // rigid clamp: x^1 refused
    try {
        Kinematics k(terms);
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("rotationalStiffness"), std::string::npos) << e.what();
    }
    EXPECT_NO_THROW(Kinematics(terms, support(10.0)));
    EXPECT_NO_THROW(Kinematics(terms, clamp(1e6, 10.0)));  // held by the root slope spring
    auto curvature = paperTerms;
    curvature.push_back({"qc", 0, 2, 0.5});
    EXPECT_THROW(Kinematics{curvature}, InputError);
    EXPECT_THROW(Kinematics(curvature, support(10.0)), InputError);
    try {
        Kinematics k(curvature, support(10.0));
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("rootDisplacementStiffness"), std::string::npos) << e.what();
    }
    auto slope = paperTerms;
    slope.push_back({"qs", 1, 2, 0.5});
    EXPECT_THROW(Kinematics(slope, support(10.0)), InputError);  // the support holds only x^1 y^0
    // A support stiffness needs its coordinate.
    EXPECT_THROW(Kinematics(paperTerms, support(10.0)), InputError);
    // The switches' own terms may not collide with the user's.
    EXPECT_THROW(Kinematics::withRoot(terms, support(10.0)), InputError);
}

// -----------------------------------------------------------------------------
// Compliant support.

TEST(CompliantSupport, EnergyIsTheShellsPlusTheSpringExactly)
{
    const double k = 37.5;
    const Kinematics kin = Kinematics::withRoot(paperTerms, support(k));
    ASSERT_EQ(kin.size(), 4);
    ASSERT_EQ(kin.supportIndex(), 3);
    EXPECT_EQ(kin.term(3).name, "phi");
    const ShellEnergyModel paper(ShellParameters::paper(), Kinematics::paperAnsatz());
    const ShellEnergyModel m(ShellParameters::paper(), kin);
    // A rigid rotation: zero curvature, zero Gaussian curvature, so the
    // bending and membrane energies do not contain phi at all (exact zeros),
    // and the shell's own coefficients are unchanged bit for bit.
    const int p = 3;
    for (const EnergyPolynomial* e : {&m.bending(), &m.membrane()}) {
        EXPECT_EQ(e->linear(p), 0.0);
        for (int i = 0; i < 4; ++i) {
            EXPECT_EQ(e->quadratic(p, i), 0.0);
            for (int j = 0; j < 4; ++j)
                for (int l = 0; l < 4; ++l) EXPECT_EQ(e->quartic(p, i, j, l), 0.0);
        }
    }
    for (int x = 0; x < 50; ++x) {
        const double X = 0.33 * x / 49.0, Y = -0.075 + 0.15 * ((x * 7) % 50) / 49.0;
        Eigen::VectorXd q(4);
        q << 0, 0, 0, 1.0;
        EXPECT_EQ(m.gaussianCurvatureChange(q, X, Y), m.gaussianCurvatureChange(Eigen::Vector4d::Zero(), X, Y));
    }
    EXPECT_EQ(m.total().quadratic(p, p), k);
    EXPECT_EQ(m.restraint().quadratic(p, p), k);
    EXPECT_EQ(m.total().constant(), paper.total().constant());
    for (int i = 0; i < 3; ++i) {
        EXPECT_EQ(m.total().linear(i), paper.total().linear(i));
        for (int j = 0; j < 3; ++j) {
            EXPECT_EQ(m.total().quadratic(i, j), paper.total().quadratic(i, j));
            for (int l = 0; l < 3; ++l)
                for (int n = 0; n < 3; ++n) EXPECT_EQ(m.total().quartic(i, j, l, n), paper.total().quartic(i, j, l, n));
        }
    }
    // E(q, phi) = E_paper(q) + k phi^2 / 2 at an arbitrary state.
    Eigen::Vector4d q(13.0, -39.0, -10.0, 0.07);
    EXPECT_NEAR(m.total().value(q), paper.total().value(q.head(3)) + 0.5 * k * 0.07 * 0.07,
                1e-12 * std::abs(m.total().value(q)));
}

TEST(CompliantSupport, ExhaustiveSearchStillAppliesAndThresholdsAreThePerfectClamps)
{
    // The support is quadratic in phi and does not couple to the shell, so
    // the energy stays quadratic in all coordinates but one, and under the
    // shallow dead tip load phi = -F Lx / k_phi (the tip force pushes the
    // support down) while the shell's equilibria
    // (hence F1, F2) are those of the perfect clamp for every k_phi.
    const ShellEnergyModel paper(ShellParameters::paper(), Kinematics::paperAnsatz());
    const auto [F1p, F2p] = exhaustiveThresholds(paper);
    for (double k : {1.0, 30.0, 1000.0, 1e8}) {
        const ShellEnergyModel m(ShellParameters::paper(), Kinematics::withRoot(paperTerms, support(k)));
        const auto [F1, F2] = exhaustiveThresholds(m);
        EXPECT_NEAR(F1, F1p, 1e-9 * F1p) << "k_phi = " << k;
        EXPECT_NEAR(F2, F2p, 1e-9 * F2p) << "k_phi = " << k;
        const EquilibriumFinder finder(m);
        const Eigen::VectorXd tip = shallowTipLoadDirection(m);
        for (const Equilibrium& e : finder.solve(20.0 * tip).equilibria)
            EXPECT_NEAR(e.q[3], -20.0 * 0.33 / k, 1e-9 * (1 + 20.0 * 0.33 / k)) << "k_phi = " << k;
    }
}

TEST(CompliantSupport, StiffSupportConvergesToThePerfectClampUnderTheLargeRotationDeadLoad)
{
    // The large-rotation dead load does couple (the force keeps its direction
    // while the shell turns): the equilibrium at F = 20 N converges to the
    // perfect clamp's as k_phi grows, and k_phi phi = -F x_tip (the curled
    // tip lies behind the clamp, x_tip < 0, so phi > 0 here).
    const ShellEnergyModel paper(ShellParameters::paper(), Kinematics::paperAnsatz());
    const LargeRotationTipLoad paperLoad(paper.kinematics(), paper.parameters().planform);
    ContinuationOptions c;
    c.lambdaMin = -1e-9;
    c.lambdaMax = 20.0;
    c.lambdaScale = 10.0;
    const Eigen::VectorXd q0 = paddedPaperUnloaded(3);
    const ContinuationResult ref = continueEquilibria(paper, paperLoad, q0, 0.0, c);
    ASSERT_FALSE(ref.points.empty());
    // Newton at exactly F = 20 N from the last point.
    auto solveAt = [](const ShellEnergyModel& m, const LoadModel& load, Eigen::VectorXd q, double F) {
        for (int it = 0; it < 50; ++it) {
            const Eigen::VectorXd r = m.total().gradient(q) - F * load.forces(q);
            const Eigen::MatrixXd J = m.total().hessian(q) - F * load.forceJacobian(q);
            const Eigen::VectorXd dq = J.fullPivLu().solve(-r);
            q += dq;
            if (dq.cwiseQuotient(m.coordinateScale()).norm() < 1e-13) break;
        }
        return q;
    };
    const Eigen::VectorXd qRef = solveAt(paper, paperLoad, ref.points.back().q, 20.0);
    double previous = 1e300;
    for (double k : {10.0, 1e3, 1e5, 1e7}) {
        const ShellEnergyModel m(ShellParameters::paper(), Kinematics::withRoot(paperTerms, support(k)));
        const LargeRotationTipLoad load(m.kinematics(), m.parameters().planform);
        Eigen::VectorXd start(4);
        start << qRef, 0.0;
        const Eigen::VectorXd q = solveAt(m, load, start, 20.0);
        const double gap = (q.head(3) - qRef).cwiseQuotient(paper.coordinateScale()).norm();
        EXPECT_LT(gap, previous) << "k_phi = " << k;
        previous = gap;
        const double xTip = -load.forces(q)[3];  // c_phi = -x_tip
        EXPECT_LT(xTip, 0.0);
        EXPECT_NEAR(q[3], -20.0 * xTip / k, 1e-9 * (1 + std::abs(q[3])));
        if (k == 10.0) {
            EXPECT_GT(gap, 1e-3);
        }
    }
    EXPECT_LT(previous, 1e-5);
}

TEST(CompliantSupport, LargeRotationSurfaceIsTheRigidlyRotatedShell)
{
    const Kinematics kin = Kinematics::withRoot(paperTerms, support(30.0));
    const Planform planform;
    const ShellSurface paperSurface(Kinematics::paperAnsatz(), planform, SurfaceModel::LargeRotation);
    const ShellSurface surface(kin, planform, SurfaceModel::LargeRotation);
    const Eigen::Vector3d q3(13.3195, -39.2827, -10.4325);
    const double phi = 0.4;
    Eigen::Vector4d q;
    q << q3, phi;
    const SurfaceState base = paperSurface.state(q3);
    const SurfaceState turned = surface.state(q);
    // Rotation about +y that takes (1, 0, 0) to (cos phi, 0, sin phi), like theta.
    Eigen::Matrix3d R;
    R << std::cos(phi), 0, -std::sin(phi), 0, 1, 0, std::sin(phi), 0, std::cos(phi);
    for (int i = 0; i <= 10; ++i)
        for (int j = 0; j <= 6; ++j) {
            const double x = 0.33 * i / 10.0, y = -0.075 + 0.15 * j / 6.0;
            const Eigen::Vector3d S = turned.position(x, y);
            EXPECT_LT((S - R * base.position(x, y)).norm(), 1e-13) << x << ' ' << y;
            const SurfaceFrame f = turned.frame(x, y), g = base.frame(x, y);
            EXPECT_LT((f.n - R * g.n).norm(), 1e-12);
            EXPECT_LT((f.gx - R * g.gx).norm(), 1e-12);
            // The virtual displacement of phi is the rotation's velocity e_y x S.
            const Eigen::Matrix3Xd d = turned.virtualDisplacements(x, y);
            EXPECT_LT((d.col(3) - Eigen::Vector3d(S.z(), 0.0, -S.x()) * -1.0).norm(), 1e-12) << x << ' ' << y;
            // The shell's own virtual displacements are the rotated ones.
            const Eigen::Matrix3Xd d0 = base.virtualDisplacements(x, y);
            for (int c = 0; c < 3; ++c) EXPECT_LT((d.col(c) - R * d0.col(c)).norm(), 1e-12 * (1 + d0.col(c).norm()));
        }
    // Shallow: w gains phi x.
    const ShellSurface shallow(kin, planform, SurfaceModel::Shallow);
    const ShellSurface paperShallow(Kinematics::paperAnsatz(), planform, SurfaceModel::Shallow);
    for (double x : {0.0, 0.1, 0.33})
        EXPECT_NEAR(shallow.position(q, x, 0.05).z(), paperShallow.position(q3, x, 0.05).z() + phi * x, 1e-15);
}

TEST(CompliantSupport, GeneralisedForceOfPhiIsTheMomentAboutTheClampAxis)
{
    const Kinematics kin = Kinematics::withRoot(paperTerms, support(30.0));
    const Planform planform;
    Eigen::Vector4d q(13.3195, -39.2827, -10.4325, 0.05);
    // Tip loads: the work of a force -z at the tip on a rigid rotation is
    // -F x_tip (shallow: x_tip = Lx).
    const ShallowTipLoad shallowTip(kin, planform);
    EXPECT_DOUBLE_EQ(shallowTip.forces(q)[3], -planform.Lx);
    const LargeRotationTipLoad lrTip(kin, planform);
    const ShellSurface surface(kin, planform, SurfaceModel::LargeRotation);
    const SurfaceState state = surface.state(q);
    EXPECT_NEAR(lrTip.forces(q)[3], -state.position(planform.Lx, 0.0).x(), 1e-12);
    // A uniform pressure on faces lying on the surface: F_phi = sum (-z f_x + x f_z),
    // minus the moment about the y axis through the root, exactly.
    std::vector<FaceForce> faces;
    double moment = 0.0;
    const int nx = 24, ny = 10;
    for (int i = 0; i < nx; ++i)
        for (int j = 0; j < ny; ++j) {
            const double x = planform.Lx * (i + 0.5) / nx, y = planform.Ly * ((j + 0.5) / ny - 0.5);
            const SurfaceFrame f = state.frame(x, y);
            const double area = (planform.Lx / nx) * (planform.Ly / ny) * f.gx.cross(f.gy).norm();
            const Eigen::Vector3d force = -250.0 * area * f.n;  // 250 Pa
            faces.push_back({f.S, force});
            moment += -f.S.z() * force.x() + f.S.x() * force.z();
        }
    const SurfaceProjector projector(state);
    const GeneralisedForceResult r = generalisedForces(projector, faces);
    EXPECT_NEAR(r.generalised[3], moment, 1e-9 * std::abs(moment));
    EXPECT_GT(std::abs(moment), 1.0);
}

// -----------------------------------------------------------------------------
// Imperfect clamp.

TEST(ImperfectClamp, SpringTermsAreTheFoundationIntegralsExactly)
{
    const double kw = 2.0e6, ks = 3.0e3, kphi = 40.0, h = 0.075;
    RootRestraints r = clamp(kw, ks);
    r.supportRotationalStiffness = kphi;
    const Kinematics kin = Kinematics::withRoot(paperTerms, r);
    ASSERT_EQ(kin.size(), 6);
    const int phi = kin.indexOf("phi"), qc = kin.indexOf("qc"), qs = kin.indexOf("qs");
    ASSERT_EQ(kin.supportIndex(), phi);
    const ShellEnergyModel m(ShellParameters::paper(), kin);
    const double y4 = 2.0 * std::pow(h, 5) / 5.0;  // int y^4 dy over the span
    // w(0, y) = qc y^2/2: 1/2 kw int (y^2/2)^2 dy qc^2; w_x(0, y) - phi = qs y^2/2.
    EXPECT_NEAR(m.restraint().quadratic(qc, qc), kw * 0.25 * y4, 1e-14 * kw * y4);
    EXPECT_NEAR(m.restraint().quadratic(qs, qs), ks * 0.25 * y4, 1e-14 * ks * y4);
    EXPECT_EQ(m.restraint().quadratic(phi, phi), kphi);
    for (int i = 0; i < 6; ++i)
        for (int j = 0; j < 6; ++j)
            if (!(i == j && (i == qc || i == qs || i == phi))) {
                EXPECT_EQ(m.restraint().quadratic(i, j), 0.0);
            }
    // The restraint is all the difference in the quadratic part: total =
    // bending + membrane + restraint.
    for (int i = 0; i < 6; ++i)
        for (int j = 0; j < 6; ++j)
            EXPECT_EQ(m.total().quadratic(i, j),
                      m.bending().quadratic(i, j) + m.membrane().quadratic(i, j) + m.restraint().quadratic(i, j));
    // A slope term x^1 y^0 held by the clamp alone: 1/2 ks Ly phi^2.
    auto terms = paperTerms;
    terms.push_back({"r", 1, 0, 1.0});
    const ShellEnergyModel uniform(ShellParameters::paper(), Kinematics(terms, clamp(kw, ks)));
    EXPECT_NEAR(uniform.restraint().quadratic(3, 3), ks * 2 * h, 1e-14 * ks);
}

TEST(ImperfectClamp, EnergyDerivativesMatchFiniteDifferences)
{
    RootRestraints r = clamp(1e6, 1e3);
    r.supportRotationalStiffness = 20.0;
    const ShellEnergyModel m(ShellParameters::paper(), Kinematics::withRoot(paperTerms, r), 6);
    const Eigen::VectorXd scale = m.coordinateScale();
    const EnergyPolynomial e = m.total().scaled(scale);
    Eigen::VectorXd x(6);
    x << 0.7, -0.4, -0.3, 0.2, 0.15, -0.25;  // scaled
    const double h = 1e-5;
    const Eigen::VectorXd g = e.gradient(x);
    const Eigen::MatrixXd H = e.hessian(x);
    const Eigen::VectorXd v = Eigen::VectorXd::LinSpaced(6, -1.0, 1.0);
    const Eigen::MatrixXd T = e.hessianDirectionalDerivative(x, v);
    for (int i = 0; i < 6; ++i) {
        Eigen::VectorXd d = Eigen::VectorXd::Zero(6);
        d[i] = h;
        const double fd = (e.value(x + d) - e.value(x - d)) / (2 * h);
        EXPECT_NEAR(g[i], fd, 1e-7 * (1 + g.norm())) << i;
        const Eigen::VectorXd fdH = (e.gradient(x + d) - e.gradient(x - d)) / (2 * h);
        EXPECT_LT((H.col(i) - fdH).norm(), 1e-7 * (1 + H.norm())) << i;
    }
    const Eigen::MatrixXd fdT = (e.hessian(x + h * v) - e.hessian(x - h * v)) / (2 * h);
    EXPECT_LT((T - fdT).norm(), 1e-6 * (1 + T.norm()));
    // The polynomial against the membrane energy solved directly (Ritz system).
    const Eigen::VectorXd q = scale.asDiagonal() * x;
    EXPECT_NEAR(m.membrane().value(q), m.membraneEnergyBySolve(q), 1e-9 * (1 + m.membraneEnergyBySolve(q)));
    // No singular direction: the bending quadratic plus the springs is
    // positive definite (the rigid rotation phi is held by its spring alone).
    Eigen::MatrixXd K(6, 6);
    for (int i = 0; i < 6; ++i)
        for (int j = 0; j < 6; ++j)
            K(i, j) = (m.bending().quadratic(i, j) + m.restraint().quadratic(i, j)) * scale[i] * scale[j];
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(K).eigenvalues()[0], 1e-9 * K.norm());
}

TEST(ImperfectClamp, BreaksTheQuadraticStructureOfTheExhaustiveSearch)
{
    // qc y^2/2 has w_yy != 0 and couples to q1 (w_xx) in the Gaussian curvature:
    // the energy is no longer quadratic in all coordinates but one.
    const ShellEnergyModel m(ShellParameters::paper(), Kinematics::withRoot(paperTerms, clamp(1e6, 1e3)));
    EXPECT_THROW(EquilibriumFinder{m}, InputError);
}

TEST(ImperfectClamp, StiffClampConvergesToThePerfectClampsThresholds)
{
    const ShellEnergyModel paper(ShellParameters::paper(), Kinematics::paperAnsatz());
    const auto [F1p, F2p] = exhaustiveThresholds(paper);
    double previous = 1e300;
    for (auto [kw, ks] : {std::pair{1e8, 1e5}, std::pair{1e10, 1e7}, std::pair{1e12, 1e10}}) {
        const ShellEnergyModel m(ShellParameters::paper(), Kinematics::withRoot(paperTerms, clamp(kw, ks)));
        const auto [F1, F2] = continuationThresholds(m, paddedPaperUnloaded(5));
        const double gap = std::abs(F1 - F1p) + std::abs(F2 - F2p);
        EXPECT_LT(gap, previous) << kw << ' ' << ks;
        EXPECT_LT(F2, F2p + 1e-9);  // a softer root never stiffens the shell
        previous = gap;
    }
    EXPECT_LT(previous, 2e-4);
}

TEST(ImperfectClamp, SurfaceCarriesTheRootCurvature)
{
    const Kinematics kin = Kinematics::withRoot(paperTerms, clamp(1e6, 1e3));
    const Planform planform;
    Eigen::VectorXd q(5);
    q << 13.0, -39.0, -10.0, 2.0, 5.0;
    for (SurfaceModel model : {SurfaceModel::Shallow, SurfaceModel::LargeRotation}) {
        const SurfaceState s = ShellSurface(kin, planform, model).state(q);
        // The root line is no longer straight: w(0, y) = qc y^2/2 (no turn at x = 0).
        EXPECT_NEAR(s.position(0.0, 0.06).z(), 2.0 * 0.06 * 0.06 / 2, 1e-15);
        EXPECT_NEAR(s.position(0.0, 0.06).x(), 0.0, 1e-15);
        // dS/dq against central differences.
        const double x = 0.2, y = 0.05, h = 1e-6;
        const Eigen::Matrix3Xd d = s.virtualDisplacements(x, y);
        for (int j = 0; j < 5; ++j) {
            Eigen::VectorXd dq = Eigen::VectorXd::Zero(5);
            dq[j] = h;
            const ShellSurface surf(kin, planform, model);
            const Eigen::Vector3d fd = (surf.position(q + dq, x, y) - surf.position(q - dq, x, y)) / (2 * h);
            EXPECT_LT((d.col(j) - fd).norm(), 1e-7 * (1 + fd.norm())) << j;
        }
    }
}

TEST(ImperfectClamp, SoftRootHoldsAStraightShellWithoutLoad)
{
    // The tape-spring hypothesis of issue 10, in this ansatz: with a soft root
    // (k_w = 1e5 Pa, docs/model.md 3.2) Newton from the flat shell q = 0 lands on a stable,
    // straight state (tip rotation below 2 degrees) that keeps most of the
    // natural transverse curvature at the root; with the perfect clamp the
    // same start lands on the curled state (the unloaded shell is monostable).
    const auto tipRotation = [](const Kinematics& k, const Eigen::VectorXd& q) {
        double t = 0.0;
        for (int j = 0; j < k.size(); ++j) t += q[j] * k.termAt(j, 0.33, 0.0).wx;
        return t;
    };
    const auto minimumFromFlat = [](const ShellEnergyModel& m) {
        const Eigen::VectorXd scale = m.coordinateScale();
        const MinimiserResult r = minimiseLoadedEnergy(m.total().scaled(scale), Eigen::VectorXd::Zero(m.size()),
                                                       Eigen::VectorXd::Zero(m.size()), MinimiserOptions{});
        EXPECT_TRUE(r.converged) << r.message;
        EXPECT_GT(r.smallestEigenvalue, 0.0);
        return Eigen::VectorXd(scale.asDiagonal() * r.x);
    };
    const ShellEnergyModel perfect(ShellParameters::paper(), Kinematics::paperAnsatz());
    EXPECT_GT(tipRotation(perfect.kinematics(), minimumFromFlat(perfect)), 2.0);  // curled, about 2.26 rad
    RootRestraints r;
    r.rootDisplacementStiffness = 1e5;  // root slope rigid: qc only
    const ShellEnergyModel soft(ShellParameters::paper(), Kinematics::withRoot(paperTerms, r));
    ASSERT_EQ(soft.size(), 4);
    const Eigen::VectorXd q = minimumFromFlat(soft);
    EXPECT_LT(std::abs(tipRotation(soft.kinematics(), q)), 2.0 * M_PI / 180.0);
    EXPECT_GT(q[soft.kinematics().indexOf("qc")], 5.0);  // root curvature kept (h1 = 15.6 1/m)
    // ... and the curled state still exists beside it: bistable without load.
    const Eigen::VectorXd scale = soft.coordinateScale();
    const MinimiserResult curled = minimiseLoadedEnergy(soft.total().scaled(scale), Eigen::VectorXd::Zero(4),
                                                        paddedPaperUnloaded(4).cwiseQuotient(scale), MinimiserOptions{});
    ASSERT_TRUE(curled.converged);
    EXPECT_GT(tipRotation(soft.kinematics(), scale.asDiagonal() * curled.x), 2.0);
}
