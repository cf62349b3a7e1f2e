// reconstruction_test.cpp: replaying solutions through CVODES.
// - Ground-truth torques of a synthetic whole-body trial, applied through the reserves, rebuild the
//   motion open loop to < 0.05° RMS over 1 s (the bound; the rest is interpolation and
//   integrator tolerance).
// - The static-optimisation solution of arm2_6m replayed from its forces stays within 1° RMS
//   (forces at 200 Hz are interpolated linearly; the arm is damped, so errors stay bounded).
// - The static-optimisation solution of the wholebody demo: how long it stays on track open loop
//   with the plates' loads and with foot-ground contact, and how closely with feedback (below);
//   CVODES' right-hand-side counts with contact (deterministic, so bounded without timing), and at
//   the command's tolerances with feedback its steps and error-test failures: C² inputs (loads
//   linear between frames) failed the error test at most samples, and a Newton matrix without the
//   muscles' dampers doubled the steps (issue 15 item 3).
// - The muscles' Newton terms: D is −∂τ/∂u of the recomputed muscle torques, K is −∂τ/∂q with the
//   moment arms held (central differences, tests/support/gradient_check.h).
// - Feedback through the reserves tracks a wrong solution and reports its share of the torque.
// - A coordinate leaving its range, a non-finite force and a CVODES failure stop the run with
//   time, coordinate and reason and keep what was integrated.
#include "problems/reconstruction.h"
#include "base/errors.h"
#include "base/units.h"
#include "capture/demo_trial.h"
#include "capture/synthetic.h"
#include "capture/trial_kinematics.h"
#include "model/kinematics.h"
#include "model/model_yaml.h"
#include "model/moment_arms.h"
#include "problems/muscle_force.h"
#include "problems/static_optimization.h"
#include "tests/support/gradient_check.h"

#include <gtest/gtest.h>

#include <limits>
#include <vector>

namespace sinew {
namespace {

struct Truth {
  Eigen::VectorXd time;
  Eigen::MatrixXd q, u, udot, tau;
};

Truth sampleTruth(const Model& model, const MinimumJerkMotion& motion, double t1, double rate) {
  Truth t;
  const int n = static_cast<int>(std::llround(t1 * rate)) + 1;
  t.time = Eigen::VectorXd::LinSpaced(n, 0.0, t1);
  t.q.resize(n, model.nq());
  t.u = t.udot = t.tau = t.q;
  Workspace ws(model);
  Eigen::VectorXd q, qd, qdd;
  for (int i = 0; i < n; ++i) {
    motion.evaluate(t.time[i], q, qd, qdd);
    calcKinematics(model, ws, q, qd);
    t.q.row(i) = q.transpose();
    t.u.row(i) = qd.transpose();
    t.udot.row(i) = qdd.transpose();
    t.tau.row(i) = calcInverseDynamics(model, ws, qdd).transpose();
  }
  return t;
}

/** A whole-body motion: every coordinate moves 20 % of the way toward one end of its range. */
MinimumJerkMotion wholeBodyMotion(const Model& model) {
  Eigen::VectorXd a = model.defaultQ(), b = a;
  for (int j = 0; j < model.nq(); ++j) {
    const Coordinate& c = model.coordinates()[j];
    if (!c.rotational) continue;
    b[j] = c.defaultValue + 0.2 * ((j % 2 ? c.rangeMax : c.rangeMin) - c.defaultValue);
  }
  return MinimumJerkMotion({{0.1, a}, {0.9, b}});
}

TEST(Reconstruction, GroundTruthTorquesRebuildTheWholeBody) {
  const auto model = loadModel("wholebody");
  const Truth t = sampleTruth(*model, wholeBodyMotion(*model), 1.0, 1000.0);
  ReconstructionInput in;
  in.time = t.time;
  in.forces = Eigen::MatrixXd::Zero(t.time.size(), model->nm());
  in.reserves = t.tau;
  in.qRef = t.q;
  in.uRef = t.u;
  ReconstructionOptions opt;
  opt.integrator.relativeTolerance = 1e-7;
  opt.integrator.absoluteTolerance = 1e-9;
  const ReconstructionResult r = reconstruct(*model, in, opt);
  ASSERT_TRUE(r.stopReason.empty()) << r.stopReason;
  EXPECT_EQ(r.replay.q.rows(), t.time.size());
  EXPECT_LT(r.overallRmsErrorDeg, 0.05);
  EXPECT_LT(r.timeToExceed, 0.0);
  EXPECT_EQ(r.feedbackShare.norm(), 0.0);
}

std::vector<StaticOptimizationFrame> frames(const Truth& t) {
  std::vector<StaticOptimizationFrame> f(t.time.size());
  for (Eigen::Index i = 0; i < t.time.size(); ++i) {
    f[i].time = t.time[i];
    f[i].q = t.q.row(i).transpose();
    f[i].u = t.u.row(i).transpose();
    f[i].udot = t.udot.row(i).transpose();
  }
  return f;
}

TEST(Reconstruction, StaticOptimizationSolutionOfArm2SixMuscles) {
  const auto model = loadModel("arm2_6m");
  const MinimumJerkMotion motion(
      {{0.1, Eigen::Vector2d(0.2, 0.6)}, {0.7, Eigen::Vector2d(0.9, 1.6)}});
  const Truth t = sampleTruth(*model, motion, 1.0, 200.0);
  StaticOptimizationRunOptions so;
  const StaticOptimizationTrialResult s = solveStaticOptimization(*model, frames(t), so);
  ReconstructionInput in;
  in.time = t.time;
  in.forces.resize(t.time.size(), model->nm());
  in.activations = in.forces;
  in.reserves = Eigen::MatrixXd::Zero(t.time.size(), model->nq());
  for (Eigen::Index i = 0; i < t.time.size(); ++i) {
    ASSERT_TRUE(s.frames[i].status == Status::Solved) << "frame " << i;
    in.forces.row(i) = s.frames[i].forces.transpose();
    in.activations.row(i) = s.frames[i].activations.transpose();
    for (size_t k = 0; k < s.reserveCoordinates.size(); ++k)
      in.reserves(i, s.reserveCoordinates[k]) += s.frames[i].reserves[k];
  }
  in.qRef = t.q;
  in.uRef = t.u;
  const ReconstructionResult fromForces = reconstruct(*model, in, {});
  ASSERT_TRUE(fromForces.stopReason.empty()) << fromForces.stopReason;
  EXPECT_LT(fromForces.overallRmsErrorDeg, 1.0);
  // recomputing tensions from activations at the replayed state gives the same motion when the
  // state stays on track (the passive parts then agree)
  ReconstructionOptions recompute;
  recompute.recomputeForces = true;
  const ReconstructionResult fromActivations = reconstruct(*model, in, recompute);
  ASSERT_TRUE(fromActivations.stopReason.empty()) << fromActivations.stopReason;
  EXPECT_LT(fromActivations.overallRmsErrorDeg, 1.0);
}

// The static-optimisation solution of the wholebody demo's first 0.4 s (standing, 81 frames),
// replayed at --rtol 1e-4 (the stated errors in README, sinew reconstruct, are these runs):
// - with the force plates' loads prescribed at their centres of pressure nothing holds the feet
//   down: a foot tips over and an ankle inversion leaves its range within 0.15 s (under 1° RMS
//   until then);
// - foot-ground contact keeps the feet on the floor, so the run lasts at least 1.5 times longer,
//   until a straight knee buckles (a standing knee with no joint-limit ligaments is unstable);
// - with contact, tensions recomputed from the activations and computed-torque feedback
//   10000,200 the whole 0.4 s tracks within 1° RMS (0.73° measured).
TEST(Reconstruction, StaticOptimizationSolutionOfTheWholebodyDemo) {
  const auto model = loadModel("wholebody");
  TrialKinematicsOptions ko;
  ko.endTime = 0.4 + 1e-9;
  const TrialKinematics k = calcTrialKinematics(*model, makeDemoTrial(*model), ko);
  const ReconstructionInput in = makeReconstructionInput(
      *model, k, solveStaticOptimization(*model, makeFrames(k), StaticOptimizationRunOptions{}));
  ReconstructionOptions open;
  open.integrator.relativeTolerance = 1e-4;
  open.integrator.absoluteTolerance = 1e-6;
  const ReconstructionResult loads = reconstruct(*model, in, open);
  EXPECT_NE(loads.stopCoordinate.find("ankle_inversion"), std::string::npos) << loads.stopReason;
  EXPECT_LT(loads.stopTime, 0.15);
  EXPECT_LT(loads.overallRmsErrorDeg, 1.0);

  ReconstructionOptions contact = open;
  contact.contact = true;
  const ReconstructionResult onFloor = reconstruct(*model, in, contact);
  EXPECT_LT(onFloor.contactFit.maxCopError, 1e-6);
  EXPECT_GT(onFloor.replay.time[onFloor.replay.time.size() - 1], 1.5 * loads.stopTime)
      << onFloor.stopReason;
  EXPECT_GT(onFloor.timeToExceed, 1.5 * loads.timeToExceed);
  EXPECT_LT(onFloor.overallRmsErrorDeg, 1.0);

  // what `--feedback 10000,200 --forces recomputed` sets on top of the other options
  auto withFeedback = [](ReconstructionOptions o) {
    o.recomputeForces = true;
    o.kp = 10000.0;
    o.kd = 200.0;
    return o;
  };
  const ReconstructionResult fb = reconstruct(*model, in, withFeedback(contact));
  ASSERT_TRUE(fb.stopReason.empty()) << fb.stopReason;
  EXPECT_LT(fb.overallRmsErrorDeg, 1.0);
  EXPECT_GT(fb.feedbackShare.maxCoeff(), 0.0);

  // the contact costs CVODES no more steps than the plates' loads (about 3000 right-hand sides per
  // trial second either way, 4600 with feedback); sole points' velocities taken at the wrong
  // station made it 15600 and 21900. The Newton terms are re-evaluated as CVODES asks.
  auto rate = [](const ReconstructionResult& r) {
    const Eigen::VectorXd& t = r.replay.time;
    return static_cast<double>(r.replay.stats.rhsEvaluations) / (t[t.size() - 1] - t[0]);
  };
  EXPECT_LT(rate(onFloor), 1.5 * rate(loads));
  EXPECT_LT(rate(fb), 9000.0);
  EXPECT_GT(fb.replay.stats.jacobianEvaluations, 1);

  // `sinew reconstruct --feedback 10000,200 --forces recomputed` at its tolerances (1e-6, 1e-8):
  // about 3500 steps per trial second and 18 error-test failures over the 80 samples; with C²
  // inputs and linear loads 7600 and 1.7 per sample (first 1 s), without the muscles' springs and
  // dampers in the Newton matrix 6300 steps per trial second with the same C⁴ inputs
  const ReconstructionResult cmd = reconstruct(*model, in, withFeedback(ReconstructionOptions{}));
  ASSERT_TRUE(cmd.stopReason.empty()) << cmd.stopReason;
  EXPECT_LT(cmd.overallRmsErrorDeg, 0.05);
  const double seconds = cmd.replay.time[cmd.replay.time.size() - 1] - cmd.replay.time[0];
  EXPECT_LT(static_cast<double>(cmd.replay.stats.steps) / seconds, 4500.0);
  EXPECT_LT(static_cast<double>(cmd.replay.stats.errorTestFailures),
            0.5 * static_cast<double>(in.time.size()));
}

TEST(Reconstruction, MuscleNewtonTermsAreTheMuscleTorquesDerivatives) {
  const auto model = loadModel("arm2_6m");
  const int n = model->nq(), nm = model->nm();
  Workspace ws(*model);
  const Eigen::VectorXd a = Eigen::VectorXd::LinSpaced(nm, 0.1, 0.6);
  const Eigen::Vector2d q0(0.5, 1.2), u0(0.8, -1.5);
  Eigen::VectorXd active, passive;
  // τ = Σ r F(l, l̇) with the moment arms r at (q0, u0) when `held`, else at (q, u)
  calcKinematics(*model, ws, q0, u0);
  calcMuscleKinematics(*model, ws);
  const Eigen::VectorXd r0 = ws.momentArmValues;
  auto tau = [&](const Eigen::VectorXd& q, const Eigen::VectorXd& u, bool held) {
    calcKinematics(*model, ws, q, u);
    calcMuscleKinematics(*model, ws);
    calcMuscleForceCoefficients(*model, ws, MuscleModel::Linear, active, passive);
    const Eigen::VectorXd F = a.cwiseProduct(active) + passive;
    const Eigen::VectorXd& r = held ? r0 : ws.momentArmValues;
    Eigen::VectorXd t = Eigen::VectorXd::Zero(n);
    for (int i = 0; i < nm; ++i)
      for (int e = model->crossedStart()[i]; e < model->crossedStart()[i + 1]; ++e)
        t[model->crossed()[e]] += r[e] * F[i];
    return Eigen::VectorXd(-t);
  };
  calcKinematics(*model, ws, q0, u0);
  calcMuscleKinematics(*model, ws);
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n, n), D = K;
  addMuscleForceTerms(*model, ws, MuscleModel::Linear, a, K, D);
  EXPECT_GT(D.norm(), 0.0);
  const test::GradientTolerance tol{1e-5, 1e-5};
  const test::GradientCheck du =
      test::checkGradient([&](const Eigen::VectorXd& v) { return tau(q0, v, false); }, u0, D, tol);
  EXPECT_TRUE(du.ok()) << "D: " << du;
  // at rest l̇ = 0 whatever q, so with r held −∂τ/∂q is the springs' Σ k r rᵀ alone
  Eigen::MatrixXd Kr = Eigen::MatrixXd::Zero(n, n), Dr = Kr;
  const Eigen::Vector2d rest = Eigen::Vector2d::Zero();
  calcKinematics(*model, ws, q0, rest);
  calcMuscleKinematics(*model, ws);
  addMuscleForceTerms(*model, ws, MuscleModel::Linear, a, Kr, Dr);
  const test::GradientCheck dq = test::checkGradient(
      [&](const Eigen::VectorXd& v) { return tau(v, rest, true); }, q0, Kr, tol);
  EXPECT_TRUE(dq.ok()) << "K: " << dq;
  EXPECT_GT(Kr.norm(), 0.0) << "no passive spring engaged at this pose: choose another";
}

TEST(Reconstruction, FeedbackTracksAWrongSolutionAndReportsItsShare) {
  const auto model = loadModel("arm2");
  const MinimumJerkMotion motion(
      {{0.1, Eigen::Vector2d(0.2, 0.6)}, {0.7, Eigen::Vector2d(0.9, 1.6)}});
  const Truth t = sampleTruth(*model, motion, 1.0, 200.0);
  ReconstructionInput in;
  in.time = t.time;
  in.forces = Eigen::MatrixXd::Zero(t.time.size(), 0);
  in.reserves = 0.7 * t.tau;  // a solution that gives only 70 % of the torque
  in.qRef = t.q;
  in.uRef = t.u;
  ReconstructionOptions open;
  open.stopOutsideRange = false;
  const ReconstructionResult drift = reconstruct(*model, in, open);
  ReconstructionOptions fb = open;
  fb.kp = 400.0;
  fb.kd = 40.0;
  const ReconstructionResult tracked = reconstruct(*model, in, fb);
  EXPECT_GT(drift.overallRmsErrorDeg, 5.0);
  EXPECT_GT(drift.timeToExceed, 0.0);
  EXPECT_LT(tracked.overallRmsErrorDeg, 0.5 * drift.overallRmsErrorDeg);
  // the feedback supplied a large part of the torque: a good match cannot hide the poor solution
  EXPECT_GT(tracked.feedbackShare.maxCoeff(), 0.1);
}

TEST(Reconstruction, LeavingTheRangeStopsWithTimeAndCoordinate) {
  const auto model = loadModel("arm2");
  ReconstructionInput in;
  in.time = Eigen::VectorXd::LinSpaced(101, 0.0, 1.0);
  in.forces = Eigen::MatrixXd::Zero(101, 0);
  in.reserves = Eigen::MatrixXd::Zero(101, 2);
  in.reserves.col(1).setConstant(-30.0);  // drives the elbow below its -10° limit
  in.qRef = Eigen::MatrixXd::Zero(101, 2);
  in.qRef.col(1).setConstant(0.1);
  in.uRef = Eigen::MatrixXd::Zero(101, 2);
  const ReconstructionResult r = reconstruct(*model, in, {});
  EXPECT_EQ(r.stopCoordinate, "elbow");
  EXPECT_NE(r.stopReason.find("range"), std::string::npos) << r.stopReason;
  EXPECT_GT(r.stopTime, 0.0);
  EXPECT_LT(r.stopTime, 1.0);
  EXPECT_GT(r.replay.q.rows(), 1);  // what was integrated is kept
  EXPECT_LT(r.replay.q.rows(), 101);
  EXPECT_GE(r.replay.q(r.replay.q.rows() - 1, 1), model->coordinates()[1].rangeMin);
}

TEST(Reconstruction, IntegratorFailureIsReportedWithTime) {
  const auto model = loadModel("arm2");
  ReconstructionInput in;
  in.time = Eigen::VectorXd::LinSpaced(11, 0.0, 1.0);
  in.forces = Eigen::MatrixXd::Zero(11, 0);
  in.reserves = Eigen::MatrixXd::Zero(11, 2);
  in.qRef = Eigen::MatrixXd::Constant(11, 2, 0.5);
  in.uRef = Eigen::MatrixXd::Zero(11, 2);
  ReconstructionOptions opt;
  opt.integrator.maxSteps = 2;
  const ReconstructionResult r = reconstruct(*model, in, opt);
  EXPECT_FALSE(r.replay.ok);
  EXPECT_NE(r.stopReason.find("CV_TOO_MUCH_WORK"), std::string::npos) << r.stopReason;
  EXPECT_GE(r.replay.q.rows(), 1);
}

TEST(Reconstruction, NonFiniteForceStopsWithTimeAndCoordinate) {
  // a force law that breaks down at 0.5 s on the elbow: CVODES rejects every step past it, and the
  // failure names the coordinate and when it first went wrong
  const auto model = loadModel("arm2");
  const ForceLaw law = [](double t, Workspace&) {
    Eigen::VectorXd tau = Eigen::VectorXd::Zero(2);
    if (t > 0.5) tau[1] = std::numeric_limits<double>::quiet_NaN();
    return tau;
  };
  const ReplayResult r = replay(*model, law, Eigen::Vector2d(0.5, 0.5), Eigen::Vector2d::Zero(),
                                Eigen::VectorXd::LinSpaced(11, 0.0, 1.0), {});
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.stopCoordinate, "elbow");
  EXPECT_NE(r.message.find("not finite"), std::string::npos) << r.message;
  EXPECT_GE(r.stopTime, 0.5);
  EXPECT_LT(r.stopTime, 0.6);
  EXPECT_EQ(r.q.rows(), 6);  // 0 … 0.5 s kept
  EXPECT_TRUE(r.q.allFinite());
}

TEST(Reconstruction, PassiveDampedArmLosesEnergy) {
  // released from rest at 60°/30° with no actuation: damping must take energy out monotonically
  const auto model = loadModel("arm2");
  const int n = 201;
  ReconstructionInput in;
  in.time = Eigen::VectorXd::LinSpaced(n, 0.0, 2.0);
  in.forces = Eigen::MatrixXd::Zero(n, 0);
  in.qRef = Eigen::MatrixXd::Zero(n, 2);
  in.qRef.row(0) << 60 * kDeg, 30 * kDeg;
  in.uRef = Eigen::MatrixXd::Zero(n, 2);
  ReconstructionOptions opt;
  opt.integrator.relativeTolerance = 1e-9;
  opt.integrator.absoluteTolerance = 1e-11;
  const ReconstructionResult r = reconstruct(*model, in, opt);
  ASSERT_TRUE(r.replay.ok);
  Workspace ws(*model);
  double previous = 1e300;
  for (int k = 0; k < n; ++k) {
    calcKinematics(*model, ws, r.replay.q.row(k).transpose(), r.replay.u.row(k).transpose());
    const Eigen::MatrixXd M = calcMassMatrix(*model, ws);
    const Eigen::VectorXd u = r.replay.u.row(k).transpose();
    double potential = 0.0;
    for (size_t b = 0; b < model->segments().size(); ++b) {
      const Segment& s = model->segments()[b];
      potential -= s.mass * model->gravity().dot(calcPointPosition(ws, static_cast<int>(b), s.com));
    }
    const double energy = 0.5 * u.dot(M * u) + potential;
    EXPECT_LE(energy, previous + 1e-7) << "sample " << k;
    previous = energy;
  }
}

// SampledLoads over a trial whose set of loads changes twice: frames 0-3 one load (segment 0),
// frame 4 alone a load on segment 1 (a run of one frame), frames 5-8 both. Within a run each
// value is that run's C⁴ spline (the replay's other inputs' form), which differs from the linear
// interpolation between frames; across a change, the nearer frame's loads and values.
TEST(SampledLoads, SplinesEachRunAndTakesTheNearerFrameAcrossAChange) {
  const int nt = 9;
  const double dt = 0.01;
  const Eigen::VectorXd time = Eigen::VectorXd::LinSpaced(nt, 0.0, dt * (nt - 1));
  // load i at frame k: 9 smooth, distinct values (force, point, torque)
  auto sample = [&](int i, int k) {
    Eigen::VectorXd v(9);
    for (int c = 0; c < 9; ++c) v[c] = std::sin(7.0 * time[k] + c + 3.0 * i) * (10.0 + c);
    return v;
  };
  auto load = [&](int i, int k) {
    const Eigen::VectorXd v = sample(i, k);
    ExternalLoad l;
    l.segment = i;
    l.force = v.segment<3>(0);
    l.point = v.segment<3>(3);
    l.torque = v.segment<3>(6);
    l.forceFrame = i == 0 ? -1 : 1;
    l.pointFrame = -1;
    return l;
  };
  std::vector<std::vector<ExternalLoad>> loads(nt);
  for (int k = 0; k < nt; ++k) {
    if (k <= 3 || k >= 5) loads[k].push_back(load(0, k));
    if (k >= 4) loads[k].push_back(load(1, k));
  }
  const SampledLoads sampled(time, loads);
  auto values = [](const std::vector<ExternalLoad>& ls) {
    Eigen::VectorXd v(9 * static_cast<Eigen::Index>(ls.size()));
    for (size_t i = 0; i < ls.size(); ++i)
      v.segment<9>(9 * static_cast<Eigen::Index>(i)) << ls[i].force, ls[i].point, ls[i].torque;
    return v;
  };
  // frames first..last of the loads on segments `segments`, through the C⁴ spline
  auto runSpline = [&](int first, int last, std::vector<int> segments) {
    Eigen::MatrixXd v(last - first + 1, 9 * static_cast<Eigen::Index>(segments.size()));
    for (int k = first; k <= last; ++k)
      for (size_t i = 0; i < segments.size(); ++i)
        v.row(k - first).segment<9>(9 * static_cast<Eigen::Index>(i)) =
            sample(segments[i], k).transpose();
    return SplineTable(time.segment(first, last - first + 1), v, SplineTable::Continuity::C4);
  };
  const SplineTable first = runSpline(0, 3, {0}), last = runSpline(5, 8, {0, 1});
  auto expectLoads = [&](double t, std::vector<int> segments, const Eigen::VectorXd& expected) {
    const std::vector<ExternalLoad> got = sampled(t);
    ASSERT_EQ(got.size(), segments.size()) << "t " << t;
    for (size_t i = 0; i < got.size(); ++i) {
      EXPECT_EQ(got[i].segment, segments[i]) << "t " << t;
      EXPECT_EQ(got[i].forceFrame, segments[i] == 0 ? -1 : 1) << "t " << t;
    }
    EXPECT_TRUE(values(got).isApprox(expected, 1e-12))
        << "t " << t << "\n got " << values(got).transpose() << "\n expected "
        << expected.transpose();
  };
  // within the runs of several frames: the run's spline, not the chord between frames
  for (double t : {0.0, 0.004, 0.013, 0.02, 0.027}) expectLoads(t, {0}, first(t));
  for (double t : {0.05, 0.056, 0.065, 0.071, 0.08}) expectLoads(t, {0, 1}, last(t));
  const double mid = 0.5 * (time[1] + time[2]);
  const Eigen::VectorXd chord = 0.5 * (sample(0, 1) + sample(0, 2));
  EXPECT_GT((first(mid) - chord).cwiseAbs().maxCoeff(), 1e-4);
  // across a change: the nearer frame, whole (its loads and its values)
  expectLoads(time[3] + 0.4 * dt, {0}, sample(0, 3));
  expectLoads(time[3] + 0.6 * dt, {1}, sample(1, 4));
  // the run of one frame is its constant, up to the halfway points on both sides
  expectLoads(time[4], {1}, sample(1, 4));
  expectLoads(time[4] + 0.4 * dt, {1}, sample(1, 4));
  Eigen::VectorXd both(18);
  both << sample(0, 5), sample(1, 5);
  expectLoads(time[4] + 0.6 * dt, {0, 1}, both);
  // outside the samples: the first and last frames
  expectLoads(-1.0, {0}, sample(0, 0));
  both << sample(0, 8), sample(1, 8);
  expectLoads(1.0, {0, 1}, both);
  EXPECT_THROW(SampledLoads(time.head(4), loads), InputError);
}

}  // namespace
}  // namespace sinew
