// synthetic_test.cpp: the synthetic capture is reproducible from its seed, its noise has the
// stated size, its truth is the motion's own analytic derivatives and the true torque is inverse
// dynamics; bad options say what is wrong in words; joint angles from noise-free markers are
// exact (inverse kinematics).
#include "capture/synthetic.h"
#include "base/errors.h"
#include "capture/demo_trial.h"
#include "capture/inverse_kinematics.h"
#include "model/dynamics.h"
#include "model/kinematics.h"
#include "model/model_yaml.h"
#include "problems/torque_experiment.h"
#include "tests/support/expect_throw.h"

#include <gtest/gtest.h>

namespace sinew {
namespace {

CaptureOptions options(std::uint64_t seed) {
  CaptureOptions o;
  o.endTime = 1.0;
  o.seed = seed;
  return o;
}

TEST(SyntheticCapture, ReproducibleFromSeed) {
  const auto model = loadModel("arm2");
  double end = 0;
  const MinimumJerkMotion motion = arm2Motion(true, end);
  const Capture a = synthesizeCapture(*model, motion, options(5));
  const Capture b = synthesizeCapture(*model, motion, options(5));
  const Capture c = synthesizeCapture(*model, motion, options(6));
  EXPECT_EQ(a.markers.positions, b.markers.positions);
  EXPECT_EQ(a.accelerometers.data, b.accelerometers.data);
  EXPECT_NE(a.markers.positions, c.markers.positions);
  EXPECT_EQ(a.markers.numFrames(), 201);           // 200 Hz over 1 s
  EXPECT_EQ(a.accelerometers.numSamples(), 1001);  // 1 kHz
}

TEST(SyntheticCapture, BadOptionsSayWhatIsWrong) {
  CaptureOptions o = options(1);
  o.accelRate = 300.0;  // the markers at 200 Hz
  EXPECT_THROW_MESSAGE(o.validate(), InputError,
                       "synthetic capture: the accelerometer rate (300 Hz) must be a whole "
                       "multiple of the marker rate (200 Hz)");
  o = options(1);
  o.endTime = o.startTime;
  EXPECT_THROW_MESSAGE(o.validate(), InputError,
                       "synthetic capture: the end time must exceed the start time");
  o = options(1);
  o.markerNoise = -1.0;
  EXPECT_THROW_MESSAGE(o.validate(), InputError, "synthetic capture: noise levels must be >= 0");
}

TEST(SyntheticCapture, NoiseHasTheStatedSize) {
  const auto model = loadModel("arm2");
  double end = 0;
  const MinimumJerkMotion motion = arm2Motion(true, end);
  CaptureOptions clean = options(1);
  clean.markerNoise = 0.0;
  clean.accelNoiseScale = 0.0;
  const Capture exact = synthesizeCapture(*model, motion, clean);
  const Capture noisy = synthesizeCapture(*model, motion, options(1));
  const Eigen::ArrayXXd dm = noisy.markers.positions - exact.markers.positions;
  const double markerStd = std::sqrt(dm.square().mean());
  EXPECT_NEAR(markerStd, 0.001, 0.0001);  // 1809 draws: relative sampling error ~2 %
  const Eigen::ArrayXXd da = noisy.accelerometers.data - exact.accelerometers.data;
  EXPECT_NEAR(std::sqrt(da.square().mean()), 0.05, 0.005);
}

TEST(SyntheticCapture, TruthIsConsistent) {
  const auto model = loadModel("arm2");
  double end = 0;
  const MinimumJerkMotion motion = arm2Motion(true, end);
  const Capture cap = synthesizeCapture(*model, motion, options(1));
  const TimeSeries& t = cap.truth;
  ASSERT_EQ(t.labels, (std::vector<std::string>{"shoulder", "elbow", "shoulder_speed",
                                                "elbow_speed", "shoulder_accel", "elbow_accel",
                                                "shoulder_torque", "elbow_torque"}));
  // speeds are the derivative of the angles (central differences, error ~h² q''' ~ 1e-5)
  for (int i = 100; i < 900; i += 37) {
    const double h = t.time[i + 1] - t.time[i - 1];
    EXPECT_NEAR((t.data(i + 1, 0) - t.data(i - 1, 0)) / h, t.data(i, 2), 1e-3);
    EXPECT_NEAR((t.data(i + 1, 2) - t.data(i - 1, 2)) / h, t.data(i, 4), 2e-2);
  }
  Workspace ws(*model);
  const int i = 400;
  calcKinematics(*model, ws, t.data.block(i, 0, 1, 2).transpose(),
                 t.data.block(i, 2, 1, 2).transpose());
  const Eigen::VectorXd tau = calcInverseDynamics(*model, ws, t.data.block(i, 4, 1, 2).transpose());
  EXPECT_NEAR(tau[0], t.data(i, 6), 1e-12);
  EXPECT_NEAR(tau[1], t.data(i, 7), 1e-12);
  // the move spans about 90 degrees at the elbow in 0.5 s
  EXPECT_NEAR(t.data(t.numSamples() - 1, 1) - t.data(0, 1), M_PI / 2, 1e-12);
}

TEST(SyntheticCapture, TheThreadCountChangesNothing) {
  // the samples are realised on the workers, the noise drawn afterwards in sample order: bit for
  // bit the one-thread capture, loads (a pull on the forearm growing with the elbow speed, read
  // from the sample's Workspace) and the torques they enter included
  const auto model = loadModel("arm2");
  double end = 0;
  const MinimumJerkMotion motion = arm2Motion(true, end);
  const int forearm = model->findSegment("forearm");
  ASSERT_GE(forearm, 0);
  const SampleLoads pull = [&](int sample, const Workspace& ws, const Eigen::VectorXd&,
                               const Eigen::VectorXd&) {
    ExternalLoad l;
    l.segment = forearm;
    l.force = Eigen::Vector3d(ws.u[1], 0.01 * sample, 0.0);
    return std::vector<ExternalLoad>{l};
  };
  CaptureOptions o = options(3);
  o.accelBiasStd = 0.1;
  const Capture one = synthesizeCapture(*model, motion, o, pull);
  o.threads = 3;
  const Capture three = synthesizeCapture(*model, motion, o, pull);
  EXPECT_EQ(one.truth.time, three.truth.time);
  EXPECT_EQ(one.truth.data, three.truth.data);
  EXPECT_EQ(one.markers.time, three.markers.time);
  EXPECT_EQ(one.markers.positions, three.markers.positions);
  EXPECT_EQ(one.accelerometers.data, three.accelerometers.data);
  ASSERT_EQ(three.loads.size(), static_cast<size_t>(three.truth.numSamples()));
  EXPECT_EQ(three.loads[500][0].force, one.loads[500][0].force);
  EXPECT_DOUBLE_EQ(three.loads[500][0].force[1], 5.0);
  // the loads enter the truth torques: without them the torques differ
  o.threads = 1;
  EXPECT_NE(synthesizeCapture(*model, motion, o).truth.data, one.truth.data);
  o.threads = 0;
  EXPECT_THROW_MESSAGE(o.validate(), InputError, "synthetic capture: threads must be >= 1");
}

TEST(SyntheticCapture, TheWholebodyDemoIsTheSameOnTwoThreads) {
  const auto model = loadModel("wholebody");
  DemoTrialOptions two;
  two.threads = 2;
  const Trial a = makeDemoTrial(*model), b = makeDemoTrial(*model, two);
  EXPECT_EQ(a.truth.data, b.truth.data);
  EXPECT_EQ(a.markers.positions, b.markers.positions);
  EXPECT_EQ(a.accelerometers.data, b.accelerometers.data);
  EXPECT_EQ(a.coordinates.data, b.coordinates.data);
  ASSERT_EQ(a.externalLoads.size(), 2u);
  for (size_t k = 0; k < 2; ++k) EXPECT_EQ(a.externalLoads[k].data, b.externalLoads[k].data);
}

TEST(InverseKinematics, ExactMarkersGiveExactAngles) {
  const auto model = loadModel("arm2");
  Workspace ws(*model);
  const Eigen::Vector2d q(0.7, 1.2);
  calcKinematics(*model, ws, q, Eigen::Vector2d::Zero());
  const Eigen::Matrix3Xd targets = calcMarkerPositions(*model, ws);
  const IkResult r = solveInverseKinematics(*model, ws, targets, model->defaultQ());
  EXPECT_TRUE(r.converged);
  EXPECT_NEAR((r.q - q).norm(), 0.0, 1e-6);  // regularisation 1e-4 biases by ~λ²·|Δq|/|J|²
  EXPECT_LT(r.rmsError, 1e-7);
}

}  // namespace
}  // namespace sinew
