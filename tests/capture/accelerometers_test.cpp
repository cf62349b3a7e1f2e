// accelerometers_test.cpp: the sensor model inverted. Noise-free readings of arm2's 2-axis sensor
// determine q̈ exactly (2 equations, 2 unknowns, regular away from the singular elbow angles), so
// the sensors-only estimate must return the true q̈ up to rounding (1e-9). Where the sensors observe
// too little, the fused estimate must follow the kinematic prior in the unobserved directions.
#include "capture/accelerometers.h"
#include "base/errors.h"
#include "model/kinematics.h"
#include "model/model_yaml.h"
#include "tests/support/expect_throw.h"
#include "tests/support/test_models.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <algorithm>
#include <random>

namespace sinew {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

TEST(Accelerometers, NoiseFreeReadingsGiveTrueAccelerationsOnArm2) {
  const auto model = loadModel("arm2");
  Workspace ws(*model);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> q1(-1.5, 1.5), q2(0.2, 2.5), w(-8, 8), a(-200, 200);
  FusionOptions sensorsOnly;
  sensorsOnly.priorStd = kInf;
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::Vector2d q(q1(rng), q2(rng)), qd(w(rng), w(rng)), qdd(a(rng), a(rng));
    calcKinematics(*model, ws, q, qd);
    const Eigen::VectorXd f = calcAccelerometerReadings(*model, ws, qdd);
    ASSERT_EQ(f.size(), 2);
    const FusionResult r =
        estimateAccelerations(*model, ws, f, Eigen::Vector2d::Zero(), sensorsOnly);
    EXPECT_NEAR((r.udot - qdd).norm(), 0.0, 1e-9 * qdd.norm()) << "trial " << trial;
    EXPECT_EQ(r.observedDirections, 2);
  }
}

TEST(Accelerometers, ReadingsAtRestAreMinusGravityInTheSensorFrame) {
  // hanging straight down at rest, the forearm sensor's y axis points up the link: it reads +g
  const auto model = loadModel("arm2");
  Workspace ws(*model);
  calcKinematics(*model, ws, Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero());
  const Eigen::VectorXd f = calcAccelerometerReadings(*model, ws, Eigen::Vector2d::Zero());
  EXPECT_NEAR(f[0], 0.0, 1e-12);
  EXPECT_NEAR(f[1], 9.81, 1e-12);
}

TEST(Accelerometers, PriorFillsWhatTheSensorsDoNotObserve) {
  // chain3d: 11 sensor channels for 12 coordinates, so at least one direction is unobserved
  const auto model = test::makeModel(test::kChain3d);
  Workspace ws(*model);
  Eigen::VectorXd q = model->defaultQ();
  q[model->coordinateIndex("knee_flexion")] = 0.6;
  q[model->coordinateIndex("hip_flexion")] = 0.3;
  const Eigen::VectorXd u = Eigen::VectorXd::LinSpaced(model->nu(), -0.5, 0.5);
  const Eigen::VectorXd udot = Eigen::VectorXd::LinSpaced(model->nu(), 3.0, -2.0);
  calcKinematics(*model, ws, q, u);
  const Eigen::VectorXd f = calcAccelerometerReadings(*model, ws, udot);
  EXPECT_EQ(f.size(), accelerometerChannelCount(*model));
  FusionOptions sensorsOnly;
  sensorsOnly.priorStd = kInf;
  EXPECT_THROW_MESSAGE(estimateAccelerations(*model, ws, f, udot, sensorsOnly), InputError,
                       "a kinematic prior (finite priorStd) is needed");
  // with the truth as the prior, the fused estimate is exact whatever the prior weight
  FusionOptions fused;
  fused.priorStd = 1.0;
  const FusionResult r = estimateAccelerations(*model, ws, f, udot, fused);
  EXPECT_NEAR((r.udot - udot).norm(), 0.0, 1e-9);
  EXPECT_LT(r.observedDirections, model->nu());
  // a wrong prior is corrected along observed directions only: the sensor residual stays tiny
  const FusionResult off = estimateAccelerations(
      *model, ws, f, udot + Eigen::VectorXd::Constant(model->nu(), 5.0), fused);
  const Eigen::VectorXd residual = calcAccelerometerReadings(*model, ws, off.udot) - f;
  EXPECT_LT(residual.norm(), 0.05 * f.norm());
}

/** The fusion's reference: the whitened sensor model A q̈ + c built column by column from the
 * readings (they are affine in q̈), and the regularised least-squares minimiser and posterior
 * covariance from one full SVD of A, independently of estimateAccelerations' factorisations. */
struct SvdFusion {
  Eigen::VectorXd udot, variance;
  int rank = 0;
};
SvdFusion svdFusion(const Model& model, const Workspace& ws, const Eigen::VectorXd& readings,
                    const Eigen::VectorXd& prior, double priorStd) {
  const int nu = model.nu();
  const Eigen::VectorXd c = calcAccelerometerReadings(model, ws, Eigen::VectorXd::Zero(nu));
  Eigen::MatrixXd A(c.size(), nu);
  for (int j = 0; j < nu; ++j)
    A.col(j) = calcAccelerometerReadings(model, ws, Eigen::VectorXd::Unit(nu, j)) - c;
  Eigen::VectorXd noise(c.size());
  int row = 0;
  for (const Accelerometer& s : model.accelerometers())
    for (size_t k = 0; k < s.axes.size(); ++k) noise[row++] = s.noise;
  A = noise.cwiseInverse().asDiagonal() * A;
  const Eigen::VectorXd r = (readings - c).cwiseQuotient(noise) - A * prior;
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const double w2 = 1.0 / (priorStd * priorStd);
  Eigen::VectorXd s2 = Eigen::VectorXd::Zero(nu), gain = Eigen::VectorXd::Zero(nu);
  for (Eigen::Index k = 0; k < svd.singularValues().size(); ++k) {
    const double s = svd.singularValues()[k];
    s2[k] = s * s;
    gain[k] = s / (s * s + w2);
  }
  SvdFusion out;
  for (Eigen::Index k = 0; k < svd.singularValues().size(); ++k)
    if (svd.singularValues()[k] > 1e-8 * svd.singularValues()[0]) ++out.rank;
  const Eigen::MatrixXd& V = svd.matrixV();
  const Eigen::VectorXd Utr = svd.matrixU().transpose() * r;
  Eigen::VectorXd coeff = Eigen::VectorXd::Zero(nu);
  for (Eigen::Index k = 0; k < std::min<Eigen::Index>(Utr.size(), nu); ++k)
    coeff[k] = gain[k] * Utr[k];
  out.udot = prior + V * coeff;
  out.variance = V.cwiseAbs2() * (s2.array() + w2).inverse().matrix();
  return out;
}

TEST(Accelerometers, FusionMatchesTheSvdSolutionOnTheWholeBody) {
  // the whole body's ten sensors (30 channels) see 41 of its 114 coordinates: rank deficient,
  // so the prior carries the rest; poses and speeds near the demo's, readings of a q̈ the prior
  // misses by up to 20 rad/s² (and the sensors' noise)
  const auto model = loadModel("wholebody");
  Workspace ws(*model);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const int nu = model->nu();
  for (int trial = 0; trial < 5; ++trial) {
    Eigen::VectorXd q = model->defaultQ(), u(nu), udot(nu), miss(nu);
    for (int j = 0; j < nu; ++j) {
      const Coordinate& c = model->coordinates()[j];
      q[j] = std::clamp(q[j] + 0.2 * unit(rng), c.rangeMin, c.rangeMax);
      u[j] = unit(rng);
      udot[j] = 10.0 * unit(rng);
      miss[j] = 20.0 * unit(rng);
    }
    calcKinematics(*model, ws, q, u);
    Eigen::VectorXd f = calcAccelerometerReadings(*model, ws, udot);
    for (Eigen::Index k = 0; k < f.size(); ++k) f[k] += 0.05 * unit(rng);
    for (double priorStd : {50.0, 1.0}) {
      FusionOptions options;
      options.priorStd = priorStd;
      const FusionResult r = estimateAccelerations(*model, ws, f, udot + miss, options);
      const SvdFusion ref = svdFusion(*model, ws, f, udot + miss, priorStd);
      EXPECT_EQ(r.observedDirections, ref.rank);
      EXPECT_EQ(r.conditionNumber, kInf);
      EXPECT_LT((r.udot - ref.udot).lpNorm<Eigen::Infinity>(), 1e-9 * ref.udot.norm())
          << "trial " << trial << ", priorStd " << priorStd;
      EXPECT_LT(((r.variance - ref.variance).array() / ref.variance.array()).abs().maxCoeff(), 1e-8)
          << "trial " << trial << ", priorStd " << priorStd;
      // the fusion moved q̈ towards the truth where the sensors look
      EXPECT_LT((r.udot - udot).norm(), miss.norm());
      // without the diagnostics (as trial kinematics runs it) the same solve, no variance and
      // no rank: the shape (30 channels, 114 coordinates) already says the condition is infinite
      options.diagnostics = false;
      const FusionResult lean = estimateAccelerations(*model, ws, f, udot + miss, options);
      EXPECT_EQ(lean.udot, r.udot);
      EXPECT_EQ(lean.variance.size(), 0);
      EXPECT_EQ(lean.observedDirections, -1);
      EXPECT_EQ(lean.conditionNumber, kInf);
    }
  }
}

TEST(Accelerometers, ReadingsAreTheStationAccelerationsOfSimbodysJacobian) {
  // the readings (one pass for all bodies) against each sensor's station Jacobian and bias from
  // Simbody (calcStationAcceleration): a_P = J q̈ + J̇ u, read on the sensor's axes
  const auto model = loadModel("wholebody");
  Workspace ws(*model);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const int nu = model->nu();
  Eigen::VectorXd q = model->defaultQ(), u(nu), udot(nu);
  for (int j = 0; j < nu; ++j) {
    const Coordinate& c = model->coordinates()[j];
    q[j] = std::clamp(q[j] + 0.3 * unit(rng), c.rangeMin, c.rangeMax);
    u[j] = 2.0 * unit(rng);
    udot[j] = 20.0 * unit(rng);
  }
  calcKinematics(*model, ws, q, u);
  const Eigen::VectorXd f = calcAccelerometerReadings(*model, ws, udot);
  int row = 0;
  for (const Accelerometer& s : model->accelerometers()) {
    const StationAcceleration sa = calcStationAcceleration(*model, ws, s.segment, s.frame.position);
    const Eigen::Vector3d a = sa.J * udot + sa.bias - model->gravity();
    const Eigen::Matrix3d R_GS = ws.R_GB[s.segment] * s.frame.rotation;
    for (int axis : s.axes) {
      EXPECT_NEAR(f[row], R_GS.col(axis).dot(a), 1e-10 * a.norm()) << s.name << " " << axis;
      ++row;
    }
  }
  EXPECT_EQ(row, f.size());
}

TEST(Accelerometers, SensorsOnlyVarianceAndConditionOnArm2) {
  // 2 channels for 2 coordinates: the posterior covariance is (AᵀA)⁻¹ and the condition number
  // is the exact σ_max / σ_min when asked, bounded below by the QR's estimate otherwise
  const auto model = loadModel("arm2");
  Workspace ws(*model);
  calcKinematics(*model, ws, Eigen::Vector2d(0.4, 1.1), Eigen::Vector2d(1.0, -2.0));
  const Eigen::VectorXd f = calcAccelerometerReadings(*model, ws, Eigen::Vector2d(3.0, -4.0));
  FusionOptions options;
  options.priorStd = kInf;
  const FusionResult r = estimateAccelerations(*model, ws, f, Eigen::Vector2d::Zero(), options);
  const SvdFusion ref = svdFusion(*model, ws, f, Eigen::Vector2d::Zero(), kInf);
  EXPECT_NEAR((r.udot - Eigen::Vector2d(3.0, -4.0)).norm(), 0.0, 1e-9);
  EXPECT_LT(((r.variance - ref.variance).array() / ref.variance.array()).abs().maxCoeff(), 1e-9);
  options.exactCondition = true;
  const FusionResult exact = estimateAccelerations(*model, ws, f, Eigen::Vector2d::Zero(), options);
  const Eigen::VectorXd c = calcAccelerometerReadings(*model, ws, Eigen::Vector2d::Zero());
  Eigen::Matrix2d A;
  for (int j = 0; j < 2; ++j)
    A.col(j) = calcAccelerometerReadings(*model, ws, Eigen::Vector2d::Unit(j)) - c;
  const Eigen::Vector2d sv = Eigen::JacobiSVD<Eigen::Matrix2d>(A).singularValues();
  EXPECT_NEAR(exact.conditionNumber, sv[0] / sv[1], 1e-9 * sv[0] / sv[1]);
  EXPECT_LE(r.conditionNumber, exact.conditionNumber * (1 + 1e-12));
  EXPECT_GT(r.conditionNumber, 1.0);
  // a square Jacobian may be regular: without the diagnostics its QR still gives the rank and
  // the condition, with a prior as without
  for (double priorStd : {kInf, 50.0}) {
    FusionOptions lean = options, full = options;
    lean.exactCondition = full.exactCondition = false;
    lean.diagnostics = false;
    lean.priorStd = full.priorStd = priorStd;
    const FusionResult a = estimateAccelerations(*model, ws, f, Eigen::Vector2d::Zero(), lean);
    const FusionResult b = estimateAccelerations(*model, ws, f, Eigen::Vector2d::Zero(), full);
    EXPECT_EQ(a.udot, b.udot);
    EXPECT_EQ(a.observedDirections, 2);
    EXPECT_EQ(a.conditionNumber, b.conditionNumber);
    EXPECT_EQ(a.variance.size(), 0);
  }
}

TEST(Accelerometers, WrongSizesAreInputErrors) {
  const auto model = loadModel("arm2");
  Workspace ws(*model);
  calcKinematics(*model, ws, Eigen::Vector2d(0.1, 0.5), Eigen::Vector2d::Zero());
  EXPECT_THROW_MESSAGE(
      estimateAccelerations(*model, ws, Eigen::VectorXd::Zero(3), Eigen::Vector2d::Zero(), {}),
      InputError,
      "accelerometer fusion: model 'arm2' has 2 accelerometer channels and 2 coordinates, the "
      "frame gives 3 readings and 2 accelerations");
  EXPECT_EQ(accelerometerChannelNames(*model),
            (std::vector<std::string>{"acc_forearm_x", "acc_forearm_y"}));
}

}  // namespace
}  // namespace sinew
