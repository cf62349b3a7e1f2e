// optimal_control_test.cpp: the collocation NLP of problems/optimal_control.h and its trial
// driver (problems/optimal_control_trial.h).
// References: central differences of constraints and of the Lagrangian's gradient (h =
// cbrt(eps)·max(1, |x|): error ~1e-10 on these O(1)-scaled rows, tolerance 1e-5 relative) plus
// zeros outside the declared structures, and Ipopt's own second-order derivative checker on a
// model; static optimisation with the same curves and rigid tendons (activation dynamics
// 500x faster make a = e to ~2e-4, so 1e-3 as the issue asks); a forward simulation (CVODES) of
// known excitations through the same muscle model on a two-muscle arm, where least effort with
// costly reserves is well posed (one muscle per coordinate), recovered to the trapezoidal rule's
// accuracy; the equilibrium residual at Ipopt's solution (constraint tolerance 1e-8); the same
// optimum with the free reserves eliminated by their rows as with them as variables.
#include "problems/optimal_control.h"
#include "problems/optimal_control_trial.h"

#include "../support/test_models.h"
#include "base/errors.h"
#include "model/dynamics.h"
#include "model/kinematics.h"
#include "model/model_yaml.h"
#include "model/moment_arms.h"
#include "model/weld_joints.h"
#include "solvers/integrator.h"

#include "tests/support/expect_throw.h"

#include <gtest/gtest.h>
#include <Eigen/Eigenvalues>

#include <cmath>
#include <random>
#include <set>
#include <utility>

namespace sinew {
namespace {

/** A smooth two-coordinate motion of arm2_6m sampled at 100 Hz (no loads). */
TrialKinematics armMotion(const Model& model, double duration, double rate = 100.0) {
  const int nf = static_cast<int>(std::lround(duration * rate)) + 1;
  TrialKinematics k;
  k.time.resize(nf);
  k.q.setZero(nf, model.nq());
  k.u.setZero(nf, model.nu());
  k.udot.setZero(nf, model.nu());
  k.loads.resize(nf);
  for (int f = 0; f < nf; ++f) {
    const double t = f / rate, w = 2.0 * M_PI / 0.8;
    k.time[f] = t;
    k.q(f, 0) = 0.3 + 0.4 * std::sin(w * t);
    k.u(f, 0) = 0.4 * w * std::cos(w * t);
    k.udot(f, 0) = -0.4 * w * w * std::sin(w * t);
    k.q(f, 1) = 0.8 + 0.5 * std::sin(w * t + 1.0);
    k.u(f, 1) = 0.5 * w * std::cos(w * t + 1.0);
    k.udot(f, 1) = -0.5 * w * w * std::sin(w * t + 1.0);
  }
  return k;
}

/** A small problem built directly: 3 muscles (2 compliant, one pennated) on 2 torque rows with
 * 2 reserves, lengths and speeds varying over the points. */
OptimalControlProblem smallProblem(TranscriptionScheme scheme, bool emg, bool initial,
                                   bool eliminate = true) {
  OptimalControlOptions o;
  o.scheme = scheme;
  for (int i = 0; i < 3; ++i) {
    DeGrooteFreglyMuscle m;
    m.maxIsometricForce = 500.0 + 200.0 * i;
    m.optimalFiberLength = 0.08 + 0.01 * i;
    m.tendonSlackLength = 0.15;
    m.pennationAtOptimal = i == 1 ? 0.3 : 0.0;
    o.muscles.push_back(m);
  }
  o.compliant = {1, 1, 0};
  o.minActivation = Eigen::VectorXd::Constant(3, 0.01);
  o.maxActivation = Eigen::VectorXd::Ones(3);
  const double inf = std::numeric_limits<double>::infinity();
  o.reserveMin = Eigen::VectorXd::Constant(2, -inf);
  o.reserveMax = Eigen::VectorXd::Constant(2, inf);
  o.emgWeight = emg ? 0.7 : 0.0;
  o.initialActivationFromExcitation = initial;
  o.eliminateReserves = eliminate;
  TorqueRows rows;
  rows.numRows = 2;
  rows.rows = {0, 0, 1, 1, 0, 1};
  rows.cols = {0, 1, 1, 2, 3, 4};
  const int P = scheme == TranscriptionScheme::Trapezoidal ? 5 : 7;
  std::vector<CollocationPoint> points(P);
  for (int p = 0; p < P; ++p) {
    CollocationPoint& c = points[p];
    c.time = 0.013 * p;
    c.pathLength = Eigen::Vector3d(0.24 + 0.005 * p, 0.235 - 0.003 * p, 0.25 + 0.002 * p);
    c.pathSpeed = Eigen::Vector3d(0.3, -0.2, 0.15 - 0.05 * p);
    c.torqueCoefficients.resize(6);
    c.torqueCoefficients << 0.03 * 500, 0.02 * 700, -0.025 * 700, 0.04 * 900, 1.0, 2.0;
    c.target = Eigen::Vector2d(10.0 + p, -3.0 + 0.5 * p);
    if (emg) c.emgTarget = Eigen::Vector3d(0.2, 0.1 * p, 0.3);
  }
  return OptimalControlProblem(o, rows, std::move(points));
}

Eigen::VectorXd interiorPoint(const Problem& problem, std::mt19937& rng) {
  const int n = problem.numVariables(), m = problem.numConstraints();
  Eigen::VectorXd xl(n), xu(n), cl(m), cu(m);
  problem.bounds(xl, xu, cl, cu);
  std::uniform_real_distribution<double> u(0.1, 0.9);
  Eigen::VectorXd x(n);
  for (int i = 0; i < n; ++i) {
    // tendon forces, rates and reserves in the physiological part of their boxes
    const double lo = std::max(xl[i], -2.0), hi = std::min(xu[i], lo + 4.0);
    x[i] = lo + u(rng) * (hi - lo);
  }
  return x;
}

/** Central differences of the constraints and of ∇L against jacobianValues and hessianValues,
 * and zeros outside both structures. */
void expectExactDerivatives(const Problem& problem, const Eigen::VectorXd& x, double objFactor,
                            const Eigen::VectorXd& lambda) {
  const int n = problem.numVariables(), m = problem.numConstraints();
  const SparsityPattern& js = problem.jacobianStructure();
  Eigen::VectorXd jv(js.size());
  problem.jacobianValues(x, jv);
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(m, n);
  for (int k = 0; k < js.size(); ++k) J(js.rows[k], js.cols[k]) += jv[k];
  const SparsityPattern& hs = problem.hessianStructure();
  Eigen::VectorXd hv(hs.size());
  problem.hessianValues(x, objFactor, lambda, hv);
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
  for (int k = 0; k < hs.size(); ++k) {
    ASSERT_GE(hs.rows[k], hs.cols[k]) << "Hessian entries must be in the lower triangle";
    H(hs.rows[k], hs.cols[k]) += hv[k];
    if (hs.rows[k] != hs.cols[k]) H(hs.cols[k], hs.rows[k]) += hv[k];
  }
  auto lagrangianGradient = [&](const Eigen::VectorXd& y) {
    Eigen::VectorXd g(n), v(js.size());
    problem.gradient(y, g);
    problem.jacobianValues(y, v);
    g *= objFactor;
    for (int k = 0; k < js.size(); ++k) g[js.cols[k]] += lambda[js.rows[k]] * v[k];
    return g;
  };
  const double eps = std::cbrt(std::numeric_limits<double>::epsilon());
  Eigen::VectorXd g(n);
  problem.gradient(x, g);
  for (int i = 0; i < n; ++i) {
    const double h = eps * std::max(1.0, std::abs(x[i]));
    Eigen::VectorXd xp = x, xm = x;
    xp[i] += h;
    xm[i] -= h;
    Eigen::VectorXd cp(m), cm(m);
    problem.constraints(xp, cp);
    problem.constraints(xm, cm);
    const Eigen::VectorXd dc = (cp - cm) / (2 * h);
    for (int r = 0; r < m; ++r)
      EXPECT_NEAR(J(r, i), dc[r], 1e-5 * (1.0 + std::abs(dc[r]))) << "J(" << r << ", " << i << ")";
    EXPECT_NEAR(g[i], (problem.objective(xp) - problem.objective(xm)) / (2 * h),
                1e-6 * (1.0 + std::abs(g[i])))
        << "gradient " << i;
    const Eigen::VectorXd dg = (lagrangianGradient(xp) - lagrangianGradient(xm)) / (2 * h);
    for (int r = 0; r < n; ++r)
      EXPECT_NEAR(H(r, i), dg[r], 1e-5 * (1.0 + std::abs(dg[r]))) << "H(" << r << ", " << i << ")";
  }
}

TEST(OptimalControlProblem, DerivativesMatchCentralDifferencesAndStructure) {
  std::mt19937 rng(11);
  for (TranscriptionScheme scheme :
       {TranscriptionScheme::Trapezoidal, TranscriptionScheme::HermiteSimpson}) {
    for (bool extras : {false, true}) {
      SCOPED_TRACE(std::string(toString(scheme)) + (extras ? " with EMG and a(t0) = e(t0)" : "") +
                   (extras ? ", reserves as variables" : ", reserves eliminated"));
      OptimalControlProblem problem = smallProblem(scheme, extras, extras, !extras);
      // both free reserves are alone on their rows: eliminated unless asked not to
      EXPECT_EQ(problem.isEliminated(0), !extras);
      EXPECT_EQ(problem.isEliminated(1), !extras);
      EXPECT_EQ(problem.numVariables(), problem.numPoints() * (2 * (3 + 2) + (extras ? 2 : 0)));
      problem.setCheckMode(true);
      std::normal_distribution<double> normal(0.0, 1.0);
      Eigen::VectorXd lambda(problem.numConstraints());
      for (int k = 0; k < lambda.size(); ++k) lambda[k] = normal(rng);
      expectExactDerivatives(problem, interiorPoint(problem, rng), 0.8, lambda);
    }
  }
}

/** The dense symmetric Hessian from hessianValues' lower triangle. */
Eigen::MatrixXd denseHessian(const Problem& problem, const Eigen::VectorXd& x, double objFactor,
                             const Eigen::VectorXd& lambda) {
  const SparsityPattern& hs = problem.hessianStructure();
  Eigen::VectorXd hv(hs.size());
  problem.hessianValues(x, objFactor, lambda, hv);
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(problem.numVariables(), problem.numVariables());
  for (int k = 0; k < hs.size(); ++k) {
    H(hs.rows[k], hs.cols[k]) += hv[k];
    if (hs.rows[k] != hs.cols[k]) H(hs.cols[k], hs.rows[k]) += hv[k];
  }
  return H;
}

TEST(OptimalControlProblem, ConvexBlocksAreTheExactHessianWithoutItsNegativeCurvature) {
  // Exact = Σ muscle blocks B + convex terms, ConvexBlocks = Σ P(B) + the same terms, P the
  // projection on the semidefinite cone: so ConvexBlocks is semidefinite, Exact − ConvexBlocks
  // = Σ (B − P(B)) is negative semidefinite, and a Lagrangian without constraint curvature
  // (λ = 0: the costs alone, convex) is left as it is
  std::mt19937 rng(5);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (TranscriptionScheme scheme :
       {TranscriptionScheme::Trapezoidal, TranscriptionScheme::HermiteSimpson}) {
    SCOPED_TRACE(toString(scheme));
    OptimalControlProblem problem = smallProblem(scheme, true, false);
    ASSERT_TRUE(problem.isEliminated(0));  // the reserves' blocks over muscles are in the sum
    const Eigen::VectorXd x = interiorPoint(problem, rng);
    Eigen::VectorXd lambda(problem.numConstraints());
    for (int k = 0; k < lambda.size(); ++k) lambda[k] = 10.0 * normal(rng);
    EXPECT_EQ(problem.hessianMode(), HessianMode::Exact);
    const Eigen::MatrixXd exact = denseHessian(problem, x, 0.8, lambda);
    const Eigen::MatrixXd costs =
        denseHessian(problem, x, 0.8, Eigen::VectorXd::Zero(lambda.size()));
    problem.setHessianMode(HessianMode::ConvexBlocks);
    const Eigen::MatrixXd convex = denseHessian(problem, x, 0.8, lambda);
    const double scale = exact.cwiseAbs().maxCoeff();
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es;
    EXPECT_LT(es.compute(exact).eigenvalues().minCoeff(), -1e-3 * scale)
        << "the exact Hessian must be indefinite here for the test to mean anything";
    EXPECT_GT(es.compute(convex).eigenvalues().minCoeff(), -1e-12 * scale);
    EXPECT_LT(es.compute(exact - convex).eigenvalues().maxCoeff(), 1e-12 * scale);
    EXPECT_GT((exact - convex).cwiseAbs().maxCoeff(), 1e-3 * scale);
    EXPECT_LT((denseHessian(problem, x, 0.8, Eigen::VectorXd::Zero(lambda.size())) - costs)
                  .cwiseAbs()
                  .maxCoeff(),
              1e-12 * costs.cwiseAbs().maxCoeff());
  }
}

TEST(OptimalControlProblem, EliminatesAReserveOnlyWhereItsDenseBlockIsNoLargerThanItsRow) {
  // six muscles: row 0 crosses all six (the elimination would add 15 muscle pairs to the
  // Hessian for the 7 Jacobian entries and 1 diagonal it removes: kept), row 1 crosses muscles
  // 0 and 1, muscle 0 twice as on a coupled coordinate (1 pair: eliminated)
  OptimalControlOptions o;
  for (int i = 0; i < 6; ++i) {
    DeGrooteFreglyMuscle m;
    m.maxIsometricForce = 400.0 + 100.0 * i;
    m.optimalFiberLength = 0.08 + 0.005 * i;
    m.tendonSlackLength = 0.15;
    o.muscles.push_back(m);
  }
  o.compliant = {1, 0, 1, 0, 1, 0};
  o.minActivation = Eigen::VectorXd::Constant(6, 0.01);
  o.maxActivation = Eigen::VectorXd::Ones(6);
  const double inf = std::numeric_limits<double>::infinity();
  o.reserveMin = Eigen::VectorXd::Constant(2, -inf);
  o.reserveMax = Eigen::VectorXd::Constant(2, inf);
  TorqueRows rows;
  rows.numRows = 2;
  rows.rows = {0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1};
  rows.cols = {0, 1, 2, 3, 4, 5, 6, 0, 1, 0, 7};
  std::vector<CollocationPoint> points(4);
  for (int p = 0; p < 4; ++p) {
    CollocationPoint& c = points[p];
    c.time = 0.01 * p;
    c.pathLength = Eigen::VectorXd::LinSpaced(6, 0.23, 0.25).array() + 0.002 * p;
    c.pathSpeed = Eigen::VectorXd::LinSpaced(6, -0.2, 0.3);
    c.torqueCoefficients.resize(11);
    c.torqueCoefficients << 12, -9, 15, 8, -11, 10, 1.0, 7, 13, -4, 2.0;
    c.target = Eigen::Vector2d(5.0 + p, -2.0);
  }
  OptimalControlProblem problem(o, rows, std::move(points));
  EXPECT_FALSE(problem.isEliminated(0));
  EXPECT_TRUE(problem.isEliminated(1));
  EXPECT_EQ(problem.numVariables(), 4 * (2 * (6 + 3) + 1));
  EXPECT_EQ(problem.numConstraints(), 4 * (3 + 1) + 3 * (6 + 3));
  // each Hessian entry once: muscle 0's tendon force is on its own block, on row 1 twice
  const SparsityPattern& hs = problem.hessianStructure();
  std::set<std::pair<int, int>> entries;
  for (int k = 0; k < hs.size(); ++k)
    EXPECT_TRUE(entries.emplace(hs.rows[k], hs.cols[k]).second)
        << "(" << hs.rows[k] << ", " << hs.cols[k] << ") twice";
  problem.setCheckMode(true);
  std::mt19937 rng(5);
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::VectorXd lambda(problem.numConstraints());
  for (int k = 0; k < lambda.size(); ++k) lambda[k] = normal(rng);
  expectExactDerivatives(problem, interiorPoint(problem, rng), 1.3, lambda);
}

TEST(OptimalControlProblem, QuadratureIntegratesTheCostOverTheTrial) {
  for (TranscriptionScheme scheme :
       {TranscriptionScheme::Trapezoidal, TranscriptionScheme::HermiteSimpson}) {
    // reserves as variables, so x = 0 leaves them at zero (eliminated, rows would define them)
    const OptimalControlProblem problem = smallProblem(scheme, false, false, false);
    const std::vector<CollocationPoint>& pts = problem.points();
    EXPECT_NEAR(problem.quadratureWeights().sum(), pts.back().time - pts.front().time, 1e-15);
    // excitations all 0.5, nothing else: ∫ 3·0.25 dt
    Eigen::VectorXd x = Eigen::VectorXd::Zero(problem.numVariables());
    for (int p = 0; p < problem.numPoints(); ++p)
      for (int i = 0; i < 3; ++i) x[problem.excitation(p, i)] = 0.5;
    EXPECT_NEAR(problem.objective(x), 0.75 * (pts.back().time - pts.front().time), 1e-15);
  }
}

TEST(OptimalControl, IpoptDerivativeCheckerFindsNoErrorOnArm6) {
  const auto model = loadModel("arm2_6m");
  OptimalControlRunOptions o;
  o.tendon = TendonCompliance::Compliant;
  o.meshInterval = 0.02;  // three nodes: the checker differences every variable
  o.solve.derivativeTest = true;
  o.solve.maxIterations = 1;
  for (TranscriptionScheme scheme :
       {TranscriptionScheme::Trapezoidal, TranscriptionScheme::HermiteSimpson}) {
    o.scheme = scheme;
    const OptimalControlTrialResult r = solveOptimalControl(*model, armMotion(*model, 0.04), o);
    EXPECT_NE(r.solve.message.find("No errors detected by derivative checker"), std::string::npos)
        << r.solve.message;
  }
}

TEST(OptimalControl, RigidTendonsWithFastActivationReduceToStaticOptimization) {
  const auto model = loadModel("arm2_6m");
  const TrialKinematics kin = armMotion(*model, 0.4);
  OptimalControlRunOptions o;
  o.tendon = TendonCompliance::Rigid;
  o.activation.activationTime = o.activation.deactivationTime = 3e-5;
  o.solve.tolerance = 1e-9;
  const OptimalControlTrialResult r = solveOptimalControl(*model, kin, o);
  ASSERT_TRUE(r.solve.usable()) << r.solve.message;
  ASSERT_EQ(r.time.size(), kin.numFrames());  // the 0.01 s mesh is the frames

  StaticOptimizationRunOptions so;
  so.problem.muscleModel = MuscleModel::DeGrooteFregly;
  const StaticOptimizationTrialResult s = solveStaticOptimization(*model, makeFrames(kin), so);
  double worst = 0.0;
  for (int f = 0; f < kin.numFrames(); ++f)
    worst = std::max(
        worst,
        (r.activation.row(f).transpose() - s.frames[f].activations).lpNorm<Eigen::Infinity>());
  EXPECT_LT(worst, 1e-3);
  EXPECT_GT(r.activation.maxCoeff(), 0.02);  // the arm does work: activations are not trivial
  EXPECT_LT(r.maxTorqueResidual, 1e-6);
}

TEST(OptimalControl, CompliantTendonsSolveWithTheEquilibriumMet) {
  const auto model = loadModel("arm2_6m");
  for (TranscriptionScheme scheme :
       {TranscriptionScheme::Trapezoidal, TranscriptionScheme::HermiteSimpson}) {
    OptimalControlRunOptions o;
    o.scheme = scheme;
    o.tendon = TendonCompliance::Compliant;
    const OptimalControlTrialResult r = solveOptimalControl(*model, armMotion(*model, 0.5), o);
    ASSERT_EQ(r.solve.status, Status::Solved) << toString(scheme) << ": " << r.solve.message;
    EXPECT_LT(r.maxEquilibriumResidual, 1e-6);
    EXPECT_LT(r.maxTorqueResidual, 1e-6);
    EXPECT_TRUE(r.unmatched.empty());
    EXPECT_EQ(r.meshIntervals, 50);
    // fibres stay where the curves are meant to be used
    EXPECT_GT(r.fiberLength.minCoeff(), 0.3 * 0.0858);
    for (int i = 0; i < model->nm(); ++i)
      EXPECT_NEAR(r.tendonForce(10, i),
                  r.normTendonForce(10, i) * model->muscles().maxIsometricForce[i], 1e-9);
  }
}

TEST(OptimalControl, StartingWithTheConvexifiedHessianEndsAtAnOptimumOfTheSameProblem) {
  // the convexified Hessian only changes Ipopt's path, not the problem: its result passes
  // Ipopt's optimality test (which uses no Hessian) to 1e-9 like the exact Hessian's throughout,
  // in no more iterations. The problem is not convex (the activation dynamics' switch), and the
  // two paths end in neighbouring local optima: objectives 2.4e-4 apart, activations 0.02 (the
  // walking trial's: 4e-7 apart), so they are compared to 1e-3 and 0.05
  const auto model = loadModel("arm2_6m");
  const TrialKinematics kin = armMotion(*model, 0.4);
  OptimalControlRunOptions o;
  o.tendon = TendonCompliance::Compliant;
  o.solve.tolerance = 1e-9;
  std::vector<double> barriers;
  o.solve.onIteration = [&](const IterationReport& r) { barriers.push_back(r.barrier); };
  const OptimalControlTrialResult convexStart = solveOptimalControl(*model, kin, o);
  EXPECT_FALSE(barriers.empty()) << "the caller's progress callback is still called";
  o.convexHessianUntilBarrier = std::numeric_limits<double>::infinity();
  const OptimalControlTrialResult exact = solveOptimalControl(*model, kin, o);
  ASSERT_EQ(convexStart.solve.status, Status::Solved) << convexStart.solve.message;
  ASSERT_EQ(exact.solve.status, Status::Solved) << exact.solve.message;
  EXPECT_NEAR(convexStart.objective.total(), exact.objective.total(),
              1e-3 * exact.objective.total());
  EXPECT_LT((convexStart.activation - exact.activation).lpNorm<Eigen::Infinity>(), 0.05);
  EXPECT_LT(convexStart.maxTorqueResidual, 1e-6);
  EXPECT_LT(convexStart.maxEquilibriumResidual, 1e-6);
  EXPECT_LE(convexStart.solve.iterations, exact.solve.iterations);
  o.convexHessianUntilBarrier = -1.0;
  EXPECT_THROW(solveOptimalControl(*model, kin, o), InputError);
}

TEST(OptimalControl, EliminatingTheReservesKeepsTheOptimum) {
  // the arm's two reserves are free and alone on their rows: defined by the rows, or variables
  // with the rows as constraints, the optimum is the same (to Ipopt's tolerance, 1e-9 here)
  const auto model = loadModel("arm2_6m");
  const TrialKinematics kin = armMotion(*model, 0.3);
  OptimalControlRunOptions o;
  o.tendon = TendonCompliance::Compliant;
  o.problem.reserveWeight = 0.05;  // cheap reserves, so they carry part of the torque
  o.solve.tolerance = 1e-9;
  // the exact Hessian throughout: the convexified one's path is less alike between the two
  // formulations and ends in different neighbouring local optima (0.4 % apart here)
  o.convexHessianUntilBarrier = std::numeric_limits<double>::infinity();
  const OptimalControlTrialResult eliminated = solveOptimalControl(*model, kin, o);
  o.eliminateReserves = false;
  const OptimalControlTrialResult kept = solveOptimalControl(*model, kin, o);
  ASSERT_EQ(eliminated.solve.status, Status::Solved) << eliminated.solve.message;
  ASSERT_EQ(kept.solve.status, Status::Solved) << kept.solve.message;
  EXPECT_LT(eliminated.solve.x.size(), kept.solve.x.size());
  EXPECT_GT(eliminated.objective.reserves, 0.05 * eliminated.objective.total());
  EXPECT_NEAR(eliminated.objective.total(), kept.objective.total(), 1e-6 * kept.objective.total());
  EXPECT_LT((eliminated.activation - kept.activation).lpNorm<Eigen::Infinity>(), 1e-4);
  EXPECT_LT((eliminated.reserves - kept.reserves).lpNorm<Eigen::Infinity>(),
            1e-4 * (1.0 + kept.reserves.lpNorm<Eigen::Infinity>()));
  EXPECT_LT(eliminated.maxTorqueResidual, 1e-9);
  EXPECT_LT(kept.maxTorqueResidual, 1e-6);
}

/** Two flexors, one per joint, on the horizontal arm: least effort with costly reserves is well
 * posed (each joint's torque fixes its muscle's force). */
const char* kTwoMuscleArm = R"(
name: arm2_2m
gravity: [0, 0, -9.81]
segments:
  - {name: thorax, mass: 20.0, com: [-0.10, 0.05, 0], inertia: [0.2, 0.2, 0.2]}
  - {name: upper_arm, mass: 2.05, com: [0, -0.140, 0], inertia: [0.0134, 0.00092, 0.0134]}
  - {name: forearm, mass: 1.90, com: [0, -0.125, 0], inertia: [0.0099, 0.00086, 0.0099]}
joints:
  - {name: thorax_weld, type: weld, parent: ground, child: thorax}
  - name: shoulder
    type: pin
    parent: ground
    child: upper_arm
    axes: [[0, 0, 1]]
    coordinates:
      - {name: shoulder, range: [-180, 180], default: 0, damping: 3.0}
  - name: elbow
    type: pin
    parent: upper_arm
    child: forearm
    parent_frame: {position: [0, -0.280, 0]}
    axes: [[0, 0, 1]]
    coordinates:
      - {name: elbow, range: [-10, 170], default: 0, damping: 3.0}
muscles:
  - name: shoulder_flexor
    path:
      - {segment: thorax, position: [0.03, 0.052, 0]}
      - {segment: upper_arm, position: [0.0311, -0.1159, 0]}
    max_isometric_force: 1142.6
    optimal_fiber_length: 0.0976
    tendon_slack_length: 0.0366
  - name: elbow_flexor
    path:
      - {segment: upper_arm, position: [0.0226, -0.152, 0]}
      - {segment: forearm, position: [0.001, -0.03, 0]}
    max_isometric_force: 987.26
    optimal_fiber_length: 0.0858
    tendon_slack_length: 0.0414
)";

/** y = [q; u; a; F̃_T]: the arm driven by its muscles' tendon forces, excitations e(t) known. */
class MuscleDrivenArm : public OdeSystem {
 public:
  explicit MuscleDrivenArm(const Model& model) : m_model(model), m_ws(model) {}
  int size() const override { return 2 * m_model.nq() + 2 * m_model.nm(); }
  static double excitation(int i, double t) {
    return 0.06 + 0.05 * std::sin(2.0 * M_PI * 2.5 * t + 1.3 * i);
  }
  bool rhs(double t, const Eigen::Ref<const Eigen::VectorXd>& y,
           Eigen::Ref<Eigen::VectorXd> ydot) override {
    const int n = m_model.nq(), nm = m_model.nm();
    calcKinematics(m_model, m_ws, y.head(n), y.segment(n, n));
    calcMuscleKinematics(m_model, m_ws);
    Eigen::VectorXd tension(nm);
    for (int i = 0; i < nm; ++i) {
      const DeGrooteFreglyMuscle mus = makeDeGrooteFreglyMuscle(m_model.muscles(), i);
      const double a = y[2 * n + i], F = y[2 * n + nm + i];
      ydot[2 * n + i] = calcActivationRate(a, excitation(i, t), SmoothActivationDynamics{}).value;
      ydot[2 * n + nm + i] =
          solveTendonForceRate(mus, m_ws.muscleLength[i], m_ws.muscleSpeed[i], a, F);
      tension[i] = mus.maxIsometricForce * F;
    }
    const Eigen::VectorXd tau = m_ws.momentArmMatrix().transpose() * tension;
    ydot.head(n) = y.segment(n, n);
    ydot.segment(n, n) = calcForwardDynamics(m_model, m_ws, tau);
    return true;
  }

 private:
  const Model& m_model;
  Workspace m_ws;
};

TEST(OptimalControl, RecoversTheExcitationsOfAForwardSimulation) {
  const auto model = test::makeModel(kTwoMuscleArm);
  MuscleDrivenArm arm(*model);
  // start at rest in tendon equilibrium at a = e(0)
  Eigen::VectorXd y = Eigen::VectorXd::Zero(arm.size());
  y[0] = 0.2;
  y[1] = 0.6;
  {
    Workspace ws(*model);
    calcKinematics(*model, ws, y.head(2), y.segment(2, 2));
    calcMuscleKinematics(*model, ws);
    for (int i = 0; i < 2; ++i) {
      y[4 + i] = MuscleDrivenArm::excitation(i, 0.0);
      // the force at which the tendon is static: bisection on the equilibrium with dF̃/dt = 0
      const DeGrooteFreglyMuscle m = makeDeGrooteFreglyMuscle(model->muscles(), i);
      double lo = 0.0, hi = 2.0;
      for (int k = 0; k < 80; ++k) {
        const double mid = 0.5 * (lo + hi);
        const double res =
            calcTendonEquilibrium(m, ws.muscleLength[i], 0.0, y[4 + i], mid, 0.0).residual;
        (res > 0.0 ? hi : lo) = mid;
      }
      y[6 + i] = 0.5 * (lo + hi);
    }
  }
  IntegratorOptions io;
  io.relativeTolerance = 1e-10;
  io.absoluteTolerance = 1e-12;
  CvodesIntegrator cvodes(arm, 0.0, y, io);
  const double rate = 200.0, duration = 0.6;
  const int nf = static_cast<int>(duration * rate) + 1;
  TrialKinematics kin;
  kin.time.resize(nf);
  kin.q.resize(nf, 2);
  kin.u.resize(nf, 2);
  kin.udot.resize(nf, 2);
  kin.loads.resize(nf);
  Eigen::VectorXd ydot(arm.size());
  Eigen::MatrixXd trueActivation(nf, 2), trueForce(nf, 2);
  for (int f = 0; f < nf; ++f) {
    const double t = f / rate;
    if (f > 0) {
      ASSERT_TRUE(cvodes.advance(t, y).ok);
    }
    arm.rhs(t, y, ydot);
    kin.time[f] = t;
    kin.q.row(f) = y.head(2).transpose();
    kin.u.row(f) = y.segment(2, 2).transpose();
    kin.udot.row(f) = ydot.segment(2, 2).transpose();
    trueActivation.row(f) = y.segment(4, 2).transpose();
    trueForce.row(f) = y.segment(6, 2).transpose();
  }
  EXPECT_GT((kin.q.row(nf - 1) - kin.q.row(0)).norm(), 0.1);  // the muscles did move the arm

  // trapezoidal on the frames: activations and tendon forces recovered; its excitations are
  // determined only up to an alternating mode (the defect fixes e_k + e_k+1 in effect), so they
  // are not compared
  OptimalControlRunOptions o;
  o.tendon = TendonCompliance::Compliant;
  o.meshInterval = 0.005;
  o.problem.reserveWeight = 100.0;
  const OptimalControlTrialResult r = solveOptimalControl(*model, kin, o);
  ASSERT_EQ(r.solve.status, Status::Solved) << r.solve.message;
  ASSERT_EQ(r.time.size(), nf);
  EXPECT_LT(r.maxTorqueResidual, 1e-6);
  EXPECT_LT(r.reserves.cwiseAbs().maxCoeff(), 0.01);
  EXPECT_LT((r.activation - trueActivation).cwiseAbs().maxCoeff(), 2e-3);
  EXPECT_LT((r.normTendonForce - trueForce).cwiseAbs().maxCoeff(), 1e-3);
}

TEST(OptimalControl, ATrialMusclesCannotMatchNamesItsCoordinatesAndTimes) {
  const auto model = loadModel("arm2_6m");
  OptimalControlRunOptions o;
  o.problem.reserves = false;
  // rigid tendons, so the torque rows are the only place a shortfall can go (a compliant tendon's
  // equilibrium could absorb it instead); muscles at most 2 % active cannot hold the arm against
  // gravity
  o.tendon = TendonCompliance::Rigid;
  o.problem.maxActivation = Eigen::VectorXd::Constant(model->nm(), 0.02);
  o.solve.maxIterations = 200;
  const OptimalControlTrialResult r = solveOptimalControl(*model, armMotion(*model, 0.2), o);
  EXPECT_FALSE(r.solve.status == Status::Solved);
  ASSERT_FALSE(r.unmatched.empty());
  bool shoulder = false;
  for (const UnmatchedCoordinate& u : r.unmatched) {
    EXPECT_FALSE(u.times.empty());
    EXPECT_GT(u.worst, 1e-3);
    shoulder |= model->coordinates()[u.coordinate].name == "shoulder";
  }
  EXPECT_TRUE(shoulder);
}

TEST(OptimalControl, BodyActuatorsAreControlsOfTheTorqueRows) {
  // muscles at most 2 % active cannot hold the arm (the test above); two TorqueActuators, one
  // per joint and bounded, make the trial matchable, and with rigid tendons and fast activation
  // the split is static optimisation's with the same actuators
  const auto model = loadModel("arm2_6m");
  OptimalControlRunOptions o;
  o.problem.reserves = false;
  o.tendon = TendonCompliance::Rigid;
  o.activation.activationTime = o.activation.deactivationTime = 3e-5;
  o.solve.tolerance = 1e-9;
  o.problem.maxActivation = Eigen::VectorXd::Constant(model->nm(), 0.02);
  for (const char* joint : {"upper_arm", "forearm"}) {
    BodyActuator a;
    a.name = std::string("torque_") + joint;
    a.type = BodyActuator::Type::Torque;
    a.segment = model->findSegment(joint);
    a.segmentB =
        a.segment == model->findSegment("upper_arm") ? -1 : model->findSegment("upper_arm");
    a.direction = Eigen::Vector3d::UnitZ();
    a.optimalForce = 10.0;
    a.minControl = -50.0;
    a.maxControl = 50.0;
    o.problem.bodyActuators.push_back(a);
  }
  const TrialKinematics kin = armMotion(*model, 0.2);
  const OptimalControlTrialResult r = solveOptimalControl(*model, kin, o);
  ASSERT_EQ(r.solve.status, Status::Solved) << r.solve.message;
  EXPECT_LT(r.maxTorqueResidual, 1e-6);
  EXPECT_TRUE(r.unmatched.empty());
  ASSERT_EQ(r.reserves.cols(), 2);  // no reserves: the two actuators' torques, N·m

  StaticOptimizationRunOptions so;
  so.problem = o.problem;
  so.problem.muscleModel = MuscleModel::DeGrooteFregly;
  const StaticOptimizationTrialResult s = solveStaticOptimization(*model, makeFrames(kin), so);
  double worst = 0.0, largest = 0.0;
  for (int f = 0; f < kin.numFrames(); ++f) {
    ASSERT_EQ(s.frames[f].bodyActuators.size(), 2);
    worst = std::max(
        worst,
        (r.reserves.row(f).transpose() - s.frames[f].bodyActuators).lpNorm<Eigen::Infinity>());
    largest = std::max(largest, s.frames[f].bodyActuators.lpNorm<Eigen::Infinity>());
  }
  EXPECT_GT(largest, 1.0);  // the actuators carry what the weak muscles cannot
  EXPECT_LT(worst, 1e-2 * largest);
}

TEST(OptimalControl, AnOverstretchedFibreWithPassiveForcesIsNamed) {
  std::string yaml = kTwoMuscleArm;
  yaml.replace(yaml.find("optimal_fiber_length: 0.0858"), 28, "optimal_fiber_length: 0.0400");
  const auto model = test::makeModel(yaml);
  OptimalControlRunOptions o;
  o.solve.maxIterations = 1;
  const OptimalControlTrialResult on = solveOptimalControl(*model, armMotion(*model, 0.2), o);
  ASSERT_EQ(on.warnings.size(), 1u);
  EXPECT_NE(on.warnings[0].find("elbow_flexor"), std::string::npos) << on.warnings[0];
  EXPECT_NE(on.warnings[0].find("--passive-fiber-forces off"), std::string::npos);
  o.passiveFiberForces = false;
  EXPECT_TRUE(solveOptimalControl(*model, armMotion(*model, 0.2), o).warnings.empty());
  // the unchanged arm is plausible
  o.passiveFiberForces = true;
  EXPECT_TRUE(solveOptimalControl(*test::makeModel(kTwoMuscleArm), armMotion(*model, 0.2), o)
                  .warnings.empty());
}

TEST(OptimalControl, BadInputIsAClearError) {
  const auto model = loadModel("arm2_6m");
  OptimalControlRunOptions o;
  o.meshInterval = 0.5;
  try {
    solveOptimalControl(*model, armMotion(*model, 0.2), o);
    FAIL() << "a mesh interval longer than the trial was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("longer than the trial"), std::string::npos) << e.what();
  }
  // a muscle without tendon slack length cannot have a compliant tendon
  std::string yaml = kTwoMuscleArm;
  yaml.replace(yaml.find("tendon_slack_length: 0.0414"), 27, "tendon_slack_length: 0");
  const auto noTendon = test::makeModel(yaml);
  try {
    selectCompliantTendons(*noTendon, TendonCompliance::Compliant);
    FAIL() << "a compliant tendon without slack length was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("elbow_flexor"), std::string::npos) << e.what();
  }
  EXPECT_EQ(selectCompliantTendons(*noTendon, TendonCompliance::AsModel),
            (std::vector<char>{1, 0}));
  // a weld of a joint the model does not have
  ModelDescription d = model->description();
  try {
    weldJoints(d, {"elbow", "subtalar_r"});
    FAIL() << "an unknown joint was welded";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("subtalar_r"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(d.coordinates[model->coordinateIndex("elbow")].locked);
  EXPECT_THROW_MESSAGE(parseTendonCompliance("springy"), InputError,
                       "unknown tendon option 'springy', expected 'model', 'rigid' or 'compliant'");
  EXPECT_THROW_MESSAGE(
      parseTranscriptionScheme("euler"), InputError,
      "unknown transcription scheme 'euler', expected 'trapezoidal' or 'hermite-simpson'");
}

}  // namespace
}  // namespace sinew
