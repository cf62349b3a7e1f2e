// forward_dynamics_test.cpp: CVODES through the model's equations of motion. A passive undamped
// pendulum keeps its energy (drift bounded by the tolerances) and swings with the small-angle
// period 2π·sqrt(I_pivot / (m g c)) at small amplitude. Running at all also proves SUNDIALS'
// N_Vector names bind to SUNDIALS 6, not to Simbody's older copy (see CMakeLists.txt). A coupled
// model keeps its energy and its couplings. The Newton terms of OpenSim's passive coordinate
// forces are the central differences of the inverse dynamics (gravity off, at rest, so only the
// forces' −∂τ/∂q and −∂τ/∂q̇ remain; tests/support/gradient_check.h, 1e-5 relative and absolute).
// SplineTable is each column's natural CubicSpline (to
// round-off: the same formula, 1e-12 relative), held constant outside the samples. Its C⁴ form
// (the natural quintic spline) interpolates the samples, reproduces quadratics (which meet its end
// conditions), has a third derivative continuous at the knots where the cubic's jumps (one-sided
// differences on rough data, the replay's case), and is more accurate on a smooth signal.
#include "problems/forward_dynamics.h"
#include "base/errors.h"
#include "base/spline.h"
#include "model/dynamics.h"
#include "model/functions.h"
#include "model/kinematics.h"
#include "model/osim_reader.h"
#include "tests/support/expect_throw.h"
#include "tests/support/gradient_check.h"
#include "tests/support/test_models.h"

#include <gtest/gtest.h>

#include <limits>

namespace sinew {
namespace {

const char* kPendulum = R"(name: pendulum
segments:
  - {name: bob, mass: 2.0, com: [0, -0.5, 0], inertia: [0.01, 0.01, 0.01]}
joints:
  - name: pivot
    type: pin
    parent: ground
    child: bob
    axes: [[0, 0, 1]]
    coordinates:
      - {name: swing, range: [-180, 180]}
)";

double energy(const Model& model, const Eigen::VectorXd& q, const Eigen::VectorXd& u) {
  const double m = 2.0, c = 0.5, I = 0.01 + m * c * c;
  (void)model;
  return 0.5 * I * u[0] * u[0] - m * 9.81 * c * std::cos(q[0]);
}

TEST(ForwardDynamics, PassivePendulumConservesEnergy) {
  const auto model = test::makeModel(kPendulum);
  IntegratorOptions opt;
  opt.relativeTolerance = 1e-10;
  opt.absoluteTolerance = 1e-12;
  const Eigen::VectorXd times = Eigen::VectorXd::LinSpaced(201, 0.0, 10.0);
  const ReplayResult r =
      replay(*model, interpolatedForces(Eigen::VectorXd::Zero(1), Eigen::MatrixXd::Zero(1, 1)),
             Eigen::VectorXd::Constant(1, 1.0), Eigen::VectorXd::Zero(1), times, opt);
  ASSERT_TRUE(r.ok) << r.message;
  ASSERT_EQ(r.q.rows(), 201);
  const double e0 = energy(*model, r.q.row(0), r.u.row(0));
  double worst = 0.0;
  for (Eigen::Index k = 0; k < r.q.rows(); ++k) {
    worst = std::max(worst, std::abs(energy(*model, r.q.row(k), r.u.row(k)) - e0));
  }
  EXPECT_LT(worst / std::abs(e0), 1e-7);
  EXPECT_GT(r.stats.steps, 0);
  EXPECT_GT(r.stats.rhsEvaluations, r.stats.steps);
}

TEST(ForwardDynamics, SmallAnglePeriod) {
  const auto model = test::makeModel(kPendulum);
  IntegratorOptions opt;
  opt.relativeTolerance = 1e-10;
  opt.absoluteTolerance = 1e-12;
  const double m = 2.0, c = 0.5, I = 0.01 + m * c * c;
  const double period = 2 * M_PI * std::sqrt(I / (m * 9.81 * c));
  const Eigen::VectorXd times = Eigen::VectorXd::LinSpaced(4001, 0.0, 2.0 * period);
  const ReplayResult r =
      replay(*model, interpolatedForces(Eigen::VectorXd::Zero(1), Eigen::MatrixXd::Zero(1, 1)),
             Eigen::VectorXd::Constant(1, 0.01), Eigen::VectorXd::Zero(1), times, opt);
  ASSERT_TRUE(r.ok);
  // find the second upward zero crossing of u (two periods after release at rest, u < 0 first)
  std::vector<double> crossings;
  for (Eigen::Index k = 1; k < r.u.rows(); ++k) {
    if (r.u(k - 1, 0) < 0 && r.u(k, 0) >= 0) {
      const double w = -r.u(k - 1, 0) / (r.u(k, 0) - r.u(k - 1, 0));
      crossings.push_back(times[k - 1] + w * (times[k] - times[k - 1]));
    }
  }
  ASSERT_GE(crossings.size(), 2u);
  // amplitude 0.01 rad: the exact period exceeds the small-angle one by θ²/16 ≈ 6e-6 relative
  EXPECT_NEAR(crossings[1] - crossings[0], period, 2e-5 * period);
}

TEST(ForwardDynamics, ReplayingInverseDynamicsTorquesReproducesTheMotion) {
  const auto model = loadModel("arm2");
  Workspace ws(*model);
  // a smooth motion and its exact torques at 1 kHz
  const int n = 1001;
  Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(n, 0.0, 1.0);
  Eigen::MatrixXd tau(n, 2), q(n, 2);
  for (int i = 0; i < n; ++i) {
    const double s = t[i];
    const Eigen::Vector2d qi(0.5 * std::sin(3 * s), 0.8 + 0.4 * std::sin(5 * s));
    const Eigen::Vector2d qd(1.5 * std::cos(3 * s), 2.0 * std::cos(5 * s));
    const Eigen::Vector2d qdd(-4.5 * std::sin(3 * s), -10.0 * std::sin(5 * s));
    calcKinematics(*model, ws, qi, qd);
    tau.row(i) = calcInverseDynamics(*model, ws, qdd).transpose();
    q.row(i) = qi.transpose();
  }
  IntegratorOptions opt;
  opt.relativeTolerance = 1e-9;
  opt.absoluteTolerance = 1e-11;
  const ReplayResult r = replay(*model, interpolatedForces(t, tau), q.row(0).transpose(),
                                Eigen::Vector2d(1.5, 2.0), t, opt);
  ASSERT_TRUE(r.ok) << r.message;
  // linear interpolation of τ at 1 kHz: error ~ h²/8 τ'' ~ 1e-6 N·m, far below a millidegree
  EXPECT_LT((r.q - q).cwiseAbs().maxCoeff(), 1e-5);
}

}  // namespace
}  // namespace sinew

namespace sinew {
namespace {

// A coupled model (patella and ankle following the knee, test_models.h) swings passively: only the
// knee is free, the energy of the whole constrained system stays (tolerance-bounded drift) and the
// integrated dependent coordinates stay on their couplings.
TEST(ForwardDynamics, CoupledModelConservesEnergyAndStaysOnItsCouplings) {
  const auto model = test::makeModel(test::kCoupledKnee);
  const int n = model->nq(), knee = model->coordinateIndex("knee_angle");
  IntegratorOptions opt;
  opt.relativeTolerance = 1e-10;
  opt.absoluteTolerance = 1e-12;
  Eigen::VectorXd q0 = Eigen::VectorXd::Zero(n), u0 = q0;
  q0[knee] = 1.0;
  u0[knee] = -0.5;
  const Eigen::VectorXd times = Eigen::VectorXd::LinSpaced(101, 0.0, 3.0);
  const ReplayResult r = replay(
      *model, [n](double, Workspace&) { return Eigen::VectorXd(Eigen::VectorXd::Zero(n)); }, q0, u0,
      times, opt);
  ASSERT_TRUE(r.ok) << r.message;
  Workspace ws(*model);
  auto energy = [&](Eigen::Index k) {
    calcKinematics(*model, ws, r.q.row(k).transpose(), r.u.row(k).transpose());
    double e = 0.5 * ws.u.dot(calcMassMatrix(*model, ws) * ws.u);
    for (size_t b = 0; b < model->segments().size(); ++b) {
      const Segment& s = model->segments()[b];
      e -= s.mass * model->gravity().dot(ws.p_GB[b] + ws.R_GB[b] * s.com);
    }
    return e;
  };
  const double e0 = energy(0);
  double worstEnergy = 0.0, worstCoupling = 0.0, swing = 0.0;
  for (Eigen::Index k = 0; k < r.q.rows(); ++k) {
    worstEnergy = std::max(worstEnergy, std::abs(energy(k) - e0));
    swing = std::max(swing, std::abs(r.q(k, knee) - q0[knee]));
    for (const CoordinateCoupling& c : model->couplings()) {
      const double x = r.q(k, c.independent);
      worstCoupling = std::max(worstCoupling, std::abs(r.q(k, c.dependent) - c.function->value(x)));
      worstCoupling = std::max(
          worstCoupling,
          std::abs(r.u(k, c.dependent) - c.function->derivative(x, 1) * r.u(k, c.independent)));
    }
  }
  EXPECT_GT(swing, 0.5);  // it really swings
  EXPECT_LT(worstEnergy / std::abs(e0), 1e-7);
  EXPECT_LT(worstCoupling, 1e-6);
}

TEST(ForwardDynamics, NewtonTermsOfCoordinateForcesAreTheirDerivatives) {
  ModelDescription d =
      readOsim(std::string(SINEW_SOURCE_DIR) + "/tests/data/osim/coordinate_forces.osim");
  d.gravity.setZero();
  const Model model(d);
  const int n = model.nq();
  ModelDynamics dynamics(model,
                         interpolatedForces(Eigen::VectorXd::Zero(1), Eigen::MatrixXd::Zero(1, n)));
  Workspace ws(model);
  auto tau = [&](const Eigen::VectorXd& q, const Eigen::VectorXd& u) {
    calcKinematics(model, ws, q, u);
    return calcInverseDynamics(model, ws, Eigen::VectorXd::Zero(n));
  };
  // hinge past its upper limit's transition start, slide within its lower transition
  for (const Eigen::Vector2d& q : {Eigen::Vector2d(0.75, -0.22), Eigen::Vector2d(0.1, 0.4)}) {
    Eigen::VectorXd y = Eigen::VectorXd::Zero(2 * n);
    y.head(n) = q;
    Eigen::MatrixXd M, K, D;
    ASSERT_TRUE(dynamics.newtonTerms(0.0, y, M, K, D));
    const Eigen::VectorXd u0 = Eigen::VectorXd::Zero(n);
    // |analytic − fd| <= 1e-5 (1 + |fd|) per entry
    const test::GradientTolerance tol{1e-5, 1e-5};
    const test::GradientCheck dq =
        test::checkGradient([&](const Eigen::VectorXd& v) { return tau(v, u0); }, q, K, tol);
    EXPECT_TRUE(dq.ok()) << "K: " << dq;
    const test::GradientCheck du =
        test::checkGradient([&](const Eigen::VectorXd& v) { return tau(q, v); }, u0, D, tol);
    EXPECT_TRUE(du.ok()) << "D: " << du;
    EXPECT_GT(K.diagonal().minCoeff(), 1.0);  // both limits engaged
  }
}

TEST(SplineTable, IsEachColumnsNaturalSplineAndConstantOutside) {
  // unevenly spaced samples, three columns of different shapes
  const Eigen::VectorXd time = (Eigen::VectorXd(6) << 0.0, 0.1, 0.25, 0.3, 0.5, 0.8).finished();
  Eigen::MatrixXd values(6, 3);
  for (Eigen::Index k = 0; k < 6; ++k)
    values.row(k) << std::sin(7 * time[k]), time[k] * time[k] * time[k], k % 2 ? 1.0 : -2.0;
  const SplineTable table(time, values);
  ASSERT_FALSE(table.empty());
  for (double t : {0.0, 0.03, 0.1, 0.17, 0.25, 0.299, 0.4, 0.5, 0.79, 0.8}) {
    const Eigen::VectorXd v = table(t);
    ASSERT_EQ(v.size(), 3);
    for (Eigen::Index c = 0; c < 3; ++c) {
      const double expected = CubicSpline(time, values.col(c)).value(t);
      EXPECT_NEAR(v[c], expected, 1e-12 * (1 + std::abs(expected))) << "t " << t << " col " << c;
    }
  }
  EXPECT_TRUE(table(-1.0).isApprox(values.row(0).transpose(), 1e-14));
  EXPECT_TRUE(table(2.0).isApprox(values.row(5).transpose(), 1e-14));
  const SplineTable single(Eigen::VectorXd::Constant(1, 0.2), values.topRows(1));
  EXPECT_EQ(single(5.0), values.row(0).transpose());
  EXPECT_TRUE(SplineTable().empty());
  EXPECT_THROW_MESSAGE(SplineTable(time, values.topRows(4)), InputError,
                       "sampled signal: 6 knots but 4 values");
  Eigen::MatrixXd bad = values.topRows(1);
  bad(0, 2) = std::nan("");
  EXPECT_THROW_MESSAGE(SplineTable(Eigen::VectorXd::Constant(1, 0.2), bad), InputError,
                       "sampled signal: non-finite knot 0 (x=0.2, y=nan)");
  EXPECT_THROW_MESSAGE(SplineTable(Eigen::VectorXd(), Eigen::MatrixXd(0, 3)), InputError,
                       "sampled signal: needs at least 1 knots, got 0");
}

TEST(SplineTable, QuinticIsC4AndInterpolates) {
  // uneven knots; a rough column (as a frame-by-frame solution is) and a quadratic
  const int n = 12;
  Eigen::VectorXd time(n);
  Eigen::MatrixXd values(n, 2);
  for (int k = 0; k < n; ++k) {
    time[k] = 0.05 * k + 0.01 * std::sin(3.0 * k);
    values.row(k) << (k % 3 == 0 ? 1.0 : -0.5) + std::cos(k),
        1 + 2 * time[k] - 3 * time[k] * time[k];
  }
  const SplineTable quintic(time, values, SplineTable::Continuity::C4), cubic(time, values);
  for (int k = 0; k < n; ++k)
    EXPECT_TRUE(quintic(time[k]).isApprox(values.row(k).transpose(), 1e-12)) << "knot " << k;
  for (double t = time[0]; t <= time[n - 1]; t += 0.0137) {
    const double quadratic = 1 + 2 * t - 3 * t * t;
    EXPECT_NEAR(quintic(t)[1], quadratic, 1e-11) << "t " << t;
  }
  // one-sided third derivatives at each interior knot, left and right: third differences of step
  // δ and 2δ extrapolated to δ → 0 (Richardson), since rough data have large fourth derivatives
  auto third = [](const SplineTable& s, double t, double dir) {
    auto difference = [&](double d) {
      return dir *
             (s(t + 3 * dir * d)[0] - 3 * s(t + 2 * dir * d)[0] + 3 * s(t + dir * d)[0] - s(t)[0]) /
             (d * d * d);
    };
    return 2 * difference(1e-5) - difference(2e-5);
  };
  double quinticJump = 0.0, cubicJump = 0.0, scale = 0.0;
  for (int k = 1; k + 1 < n; ++k) {
    quinticJump =
        std::max(quinticJump, std::abs(third(quintic, time[k], 1) - third(quintic, time[k], -1)));
    cubicJump = std::max(cubicJump, std::abs(third(cubic, time[k], 1) - third(cubic, time[k], -1)));
    scale = std::max(scale, std::abs(third(quintic, time[k], 1)));
  }
  EXPECT_LT(quinticJump, 1e-3 * scale);
  EXPECT_GT(cubicJump, 0.3 * scale);  // what the C⁴ form removes
  // a smooth signal on 41 samples, away from the natural ends
  const Eigen::VectorXd ts = Eigen::VectorXd::LinSpaced(41, 0.0, 1.0);
  const Eigen::MatrixXd sine = (2 * M_PI * ts).array().sin().matrix();
  const SplineTable q5(ts, sine, SplineTable::Continuity::C4), q3(ts, sine);
  double e5 = 0.0, e3 = 0.0;
  for (double t = 0.3; t <= 0.7; t += 0.001) {
    e5 = std::max(e5, std::abs(q5(t)[0] - std::sin(2 * M_PI * t)));
    e3 = std::max(e3, std::abs(q3(t)[0] - std::sin(2 * M_PI * t)));
  }
  EXPECT_LT(e5, 0.1 * e3);
  EXPECT_LT(e5, 1e-7);
  // two samples: the straight line (a quintic's end conditions leave quadratics free)
  const SplineTable line(time.head(2), values.topRows(2), SplineTable::Continuity::C4);
  const double mid = 0.5 * (time[0] + time[1]);
  EXPECT_TRUE(line(mid).isApprox(0.5 * (values.row(0) + values.row(1)).transpose(), 1e-12));
  EXPECT_THROW_MESSAGE(SplineTable(time, values.topRows(4), SplineTable::Continuity::C4),
                       InputError, "sampled signal: 12 knots but 4 values");
  // the quintic form's own checks are the cubic's (checkSplineSamples), naming the sample
  Eigen::MatrixXd bad = values;
  bad(5, 1) = std::numeric_limits<double>::infinity();
  EXPECT_THROW_MESSAGE(SplineTable(time, bad, SplineTable::Continuity::C4), InputError,
                       "sampled signal: non-finite knot 5");
  Eigen::VectorXd repeated = time;
  repeated[7] = repeated[6];
  EXPECT_THROW_MESSAGE(SplineTable(repeated, values, SplineTable::Continuity::C4), InputError,
                       "sampled signal: knots not strictly increasing at 7");
}

}  // namespace
}  // namespace sinew
