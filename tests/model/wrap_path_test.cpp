// wrap_path_test.cpp: wrapped paths as OpenSim 4.3 defines them (model/wrap_path.h) and the
// moment arms that follow (model/moment_arms.h). References: (1) OpenSim 4.3's MuscleAnalysis of
// arm26 (shared/data/arm26/opensim-4.3-muscle-analysis, lengths printed to 1e-10 m): every
// muscle within 1e-6 m at every frame, the worst printed; (2) moment arms against central
// differences of those lengths in the coordinates (h = 1e-6 rad; OpenSim's ellipsoid length
// jumps by ~1e-8 m where its chord count changes, so a frame whose one-sided differences
// disagree is skipped and the skipped share is bounded); (3) each wrap's length gradient against
// central differences in p1, p2 (h = 1e-6 m; 1e-7 m where the cylinder's chord count changes
// while it slides); (4) an independent numerical geodesic where OpenSim's path is one: the
// sphere's great circle against a shot geodesic (RK4 on the geodesic ODE), the cylinder's adjusted
// spiral against the unrolled straight line; (5) the ellipsoid's
// construction evaluated again by other means: tangency and the wrapping plane checked on the
// result, its chord sum recomputed with ray-surface crossings found by bisection.
#include "model/wrap_path.h"
#include "capture/io/sto.h"
#include "model/kinematics.h"
#include "model/model_yaml.h"
#include "model/moment_arms.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <cstdio>
#include <map>
#include <vector>

namespace sinew {
namespace {

WrapObject cylinder(double R, double length, int axis = -1, int sign = 1) {
  WrapObject w;
  w.shape = WrapObject::Shape::Cylinder;
  w.radius = R;
  w.length = length;
  w.quadrantAxis = axis;
  w.quadrantSign = sign;
  return w;
}

WrapObject sphere(double R, int axis = -1, int sign = 1) {
  WrapObject w;
  w.shape = WrapObject::Shape::Sphere;
  w.radius = R;
  w.quadrantAxis = axis;
  w.quadrantSign = sign;
  return w;
}

WrapObject ellipsoid(const Eigen::Vector3d& D, int axis = -1, int sign = 1) {
  WrapObject w;
  w.shape = WrapObject::Shape::Ellipsoid;
  w.dimensions = D;
  w.quadrantAxis = axis;
  w.quadrantSign = sign;
  return w;
}

struct Case {
  WrapObject object;
  Eigen::Vector3d p1, p2;
};

/** Wrapping cases: arcs from about 40 to 150 degrees, oblique to the axes, with and without a
 * quadrant; the ellipsoids have arm26's humeral-head proportions and a flatter one. */
std::vector<Case> cases() {
  using V = Eigen::Vector3d;
  return {
      {cylinder(0.016, 0.05), V(0.05, 0.004, -0.01), V(-0.04, 0.01, 0.015)},
      {cylinder(0.016, 0.05, 1, -1), V(0.03, 0.02, 0.0), V(-0.035, 0.025, 0.01)},
      {sphere(0.02), V(0.05, 0.003, 0.01), V(-0.04, 0.01, -0.012)},
      {sphere(0.02, 2, 1), V(0.03, -0.01, -0.004), V(-0.03, 0.02, -0.006)},
      {ellipsoid(V(0.025, 0.02, 0.02)), V(0.045, 0.0, 0.01), V(-0.04, 0.005, -0.012)},
      {ellipsoid(V(0.035, 0.02, 0.02)), V(0.05, 0.012, 0.02), V(-0.05, -0.01, 0.015)},
      {ellipsoid(V(0.03, 0.018, 0.012), 1, -1), V(0.04, 0.01, 0.005), V(-0.035, 0.012, -0.003)},
      {ellipsoid(V(0.025, 0.02, 0.015)), V(0.03, 0.004, 0.03), V(-0.02, -0.003, -0.04)},
  };
}

/** Independent geodesic over an ellipsoid by shooting (see the file comment). Returns the whole
 * length p1 -> p2 and fills `curve` with its surface samples. */
double shootOverEllipsoid(const Eigen::Vector3d& D, const Eigen::Vector3d& p1,
                          const Eigen::Vector3d& p2, const Eigen::Vector3d& startNear,
                          std::vector<Eigen::Vector3d>* curve) {
  const Eigen::Vector3d A = D.cwiseProduct(D).cwiseInverse();
  // p1's horizon: in unit-sphere coordinates the circle c + ρ(cos φ e1 + sin φ e2), sᵀy = 1
  const Eigen::Vector3d s = p1.cwiseQuotient(D), c = s / s.squaredNorm();
  const double rho = std::sqrt(1 - 1 / s.squaredNorm());
  const Eigen::Vector3d e1 = s.unitOrthogonal(), e2 = s.normalized().cross(e1);
  const auto start = [&](double phi) {
    return (c + rho * (std::cos(phi) * e1 + std::sin(phi) * e2)).cwiseProduct(D).eval();
  };
  using State = Eigen::Matrix<double, 6, 1>;
  const auto rate = [&](const State& y) {
    const Eigen::Vector3d x = y.head<3>(), v = y.tail<3>(), Ax = x.cwiseProduct(A);
    State d;
    d.head<3>() = v;
    d.tail<3>() = -(v.dot(v.cwiseProduct(A)) / Ax.squaredNorm()) * Ax;
    return d;
  };
  const auto rk4 = [&](const State& y, double h) {
    const State k1 = rate(y), k2 = rate(y + 0.5 * h * k1), k3 = rate(y + 0.5 * h * k2),
                k4 = rate(y + h * k3);
    return (y + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)).eval();
  };
  // p2 sees x when p2ᵀAx > 1: integrate until the geodesic enters that cap
  const auto seen = [&](const State& y) { return p2.dot(y.head<3>().cwiseProduct(A)) - 1.0; };
  struct Shot {
    double residual, arc;
    State end;
  };
  const double h = 2e-5;
  const auto shoot = [&](double phi, std::vector<Eigen::Vector3d>* samples) {
    State y;
    y.head<3>() = start(phi);
    y.tail<3>() = (y.head<3>() - p1).normalized();
    if (samples) samples->assign(1, y.head<3>());
    double arc = 0.0;
    for (int k = 0; k < 100000 && seen(y) < 0; ++k) {
      const State next = rk4(y, h);
      if (seen(next) >= 0) {
        // the crossing by secant on the last step's size
        double a = 0.0, b = h, ga = seen(y), gb = seen(next);
        for (int i = 0; i < 30 && std::abs(b - a) > 1e-16; ++i) {
          const double t = b - gb * (b - a) / (gb - ga);
          a = b;
          ga = gb;
          b = t;
          gb = seen(rk4(y, b));
        }
        arc += b;
        y = rk4(y, b);
        break;
      }
      y = next;
      arc += h;
      if (samples) samples->push_back(y.head<3>());
    }
    if (samples) samples->push_back(y.head<3>());
    const Eigen::Vector3d x = y.head<3>(), v = y.tail<3>().normalized();
    const Eigen::Vector3d n = x.cwiseProduct(A).normalized(), w = (p2 - x).normalized();
    return Shot{v.cross(w).dot(n), arc, y};
  };
  // secant on the start angle, from the angle nearest the given point
  const Eigen::Vector3d y0 = startNear.cwiseQuotient(D) - c;
  double phiA = std::atan2(y0.dot(e2), y0.dot(e1)), phiB = phiA + 1e-3;
  double rA = shoot(phiA, nullptr).residual, rB = shoot(phiB, nullptr).residual;
  for (int i = 0; i < 40 && std::abs(rB) > 1e-13; ++i) {
    const double phi = phiB - rB * (phiB - phiA) / (rB - rA);
    phiA = phiB;
    rA = rB;
    phiB = phi;
    rB = shoot(phiB, nullptr).residual;
  }
  EXPECT_LT(std::abs(rB), 1e-11) << "the shooting did not converge";
  const Shot final = shoot(phiB, curve);
  return (start(phiB) - p1).norm() + final.arc + (p2 - final.end.head<3>()).norm();
}

struct Arm26 {
  std::unique_ptr<Model> model;
  TimeSeries ik, ma;
};

const Arm26& arm26() {
  static const Arm26 a = [] {
    const std::string dir = std::string(SINEW_SOURCE_DIR) + "/../shared/data/arm26/";
    Arm26 r;
    r.model = loadModel(dir + "opensim-models-tutorial/arm26.osim");
    r.ik = readSto(dir + "opensim-models-tutorial/arm26_InverseKinematics.mot");
    r.ma = readSto(dir + "opensim-4.3-muscle-analysis/arm26_MuscleAnalysis_Length.sto");
    return r;
  }();
  return a;
}

Eigen::Vector2d arm26Pose(const Arm26& a, Eigen::Index k) {
  return Eigen::Vector2d(a.ik.col("r_shoulder_elev")[k], a.ik.col("r_elbow_flex")[k]) * M_PI / 180;
}

TEST(WrapPath, Arm26LengthsMatchOpenSimMuscleAnalysisAtEveryFrame) {
  const Arm26& a = arm26();
  ASSERT_EQ(a.ik.numSamples(), a.ma.numSamples());
  Workspace ws(*a.model);
  const std::vector<std::string> names = {"TRIlong", "TRIlat",   "TRImed",
                                          "BIClong", "BICshort", "BRA"};
  std::map<std::string, double> worst;
  for (Eigen::Index k = 0; k < a.ik.numSamples(); ++k) {
    ASSERT_NEAR(a.ik.time[k], a.ma.time[k], 1e-6);
    calcKinematics(*a.model, ws, arm26Pose(a, k), Eigen::VectorXd::Zero(2));
    calcMuscleKinematics(*a.model, ws);
    for (const std::string& name : names) {
      const double d = ws.muscleLength[a.model->muscleIndex(name)] - a.ma.col(name)[k];
      EXPECT_LE(std::abs(d), 1e-6) << name << " at t = " << a.ik.time[k];
      worst[name] = std::max(worst[name], std::abs(d));
    }
  }
  for (const auto& [name, d] : worst)
    std::printf("arm26 %-8s worst |sinew - OpenSim 4.3| = %.3g m\n", name.c_str(), d);
}

TEST(WrapPath, Arm26MomentArmsAreMinusTheLengthDerivative) {
  const Arm26& a = arm26();
  const Model& model = *a.model;
  Workspace ws(model), wp(model), wm(model);
  const double h = 1e-6;
  int checked = 0, skipped = 0;
  double worst = 0.0;
  for (Eigen::Index k = 0; k < a.ik.numSamples(); k += 2) {
    const Eigen::Vector2d q = arm26Pose(a, k);
    calcKinematics(model, ws, q, Eigen::VectorXd::Zero(2));
    calcMuscleKinematics(model, ws);
    for (int i = 0; i < model.muscles().size(); ++i) {
      for (int e = model.crossedStart()[i]; e < model.crossedStart()[i + 1]; ++e) {
        const int j = model.crossed()[e];
        Eigen::Vector2d qp = q, qm = q;
        qp[j] += h;
        qm[j] -= h;
        calcKinematics(model, wp, qp, Eigen::VectorXd::Zero(2));
        calcMuscleKinematics(model, wp);
        calcKinematics(model, wm, qm, Eigen::VectorXd::Zero(2));
        calcMuscleKinematics(model, wm);
        const double forward = (wp.muscleLength[i] - ws.muscleLength[i]) / h;
        const double backward = (ws.muscleLength[i] - wm.muscleLength[i]) / h;
        // a chord-count jump inside the step shows as one-sided differences that disagree
        if (std::abs(forward - backward) > 1e-4) {
          ++skipped;
          continue;
        }
        const double central = -(wp.muscleLength[i] - wm.muscleLength[i]) / (2 * h);
        EXPECT_NEAR(ws.momentArmValues[e], central, 2e-8)
            << model.muscles().names[i] << " coordinate " << j << " frame " << k;
        worst = std::max(worst, std::abs(ws.momentArmValues[e] - central));
        ++checked;
      }
    }
  }
  std::printf("arm26 moment arms: %d checked (worst %.3g m), %d skipped at a length jump\n",
              checked, worst, skipped);
  EXPECT_LT(skipped, checked / 10);
}

TEST(WrapPath, LengthGradientMatchesCentralDifferences) {
  for (const Case& c : cases()) {
    {
      const WrapPath p = calcWrapPath(c.object, c.p1, c.p2);
      ASSERT_TRUE(p.wrapped) << static_cast<int>(c.object.shape);
      const double h = 1e-6;
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector3d e = h * Eigen::Vector3d::Unit(k);
        const double d1 = (calcWrapPath(c.object, c.p1 + e, c.p2).length -
                           calcWrapPath(c.object, c.p1 - e, c.p2).length) /
                          (2 * h);
        const double d2 = (calcWrapPath(c.object, c.p1, c.p2 + e).length -
                           calcWrapPath(c.object, c.p1, c.p2 - e).length) /
                          (2 * h);
        EXPECT_NEAR(p.grad1[k], d1, 1e-6) << k << " shape " << static_cast<int>(c.object.shape);
        EXPECT_NEAR(p.grad2[k], d2, 1e-6) << k << " shape " << static_cast<int>(c.object.shape);
      }
    }
  }
}

// The cylinder's tangent slides carry their derivatives by a reverse sweep in which each chord
// count has its own coefficients; on these end points (a 0.2 m cylinder) the chord count changes
// while the points slide (twice, twice and three times). OpenSim's length jumps where the slide
// count or a chord count changes, which a 1e-6 m step already crosses on the last of them, so the
// differences here are taken with h = 1e-7 m.
TEST(WrapPath, CylinderGradientWhereTheChordCountChangesWhileSliding) {
  const WrapObject w = cylinder(0.016, 0.2);
  using V = Eigen::Vector3d;
  const V ends[3][2] = {{V(0.0507, 0.0035, 0.0209), V(-0.0319, 0.0044, -0.0329)},
                        {V(0.0479, -0.0038, 0.0035), V(-0.0399, -0.0030, 0.0314)},
                        {V(0.0509, 0.0046, 0.0302), V(-0.0314, 0.0098, -0.0183)}};
  for (const auto& [p1, p2] : ends) {
    const WrapPath p = calcWrapPath(w, p1, p2);
    ASSERT_TRUE(p.wrapped);
    const double h = 1e-7;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d e = h * Eigen::Vector3d::Unit(k);
      const double d1 =
          (calcWrapPath(w, p1 + e, p2).length - calcWrapPath(w, p1 - e, p2).length) / (2 * h);
      const double d2 =
          (calcWrapPath(w, p1, p2 + e).length - calcWrapPath(w, p1, p2 - e).length) / (2 * h);
      EXPECT_NEAR(p.grad1[k], d1, 1e-6) << k << " p1 " << p1.transpose();
      EXPECT_NEAR(p.grad2[k], d2, 1e-6) << k << " p1 " << p1.transpose();
    }
  }
}

TEST(WrapPath, SphereIsTheGreatCircleGeodesic) {
  for (const Case& c : cases()) {
    if (c.object.shape != WrapObject::Shape::Sphere || c.object.quadrantAxis >= 0) continue;
    const WrapPath p = calcWrapPath(c.object, c.p1, c.p2);
    ASSERT_TRUE(p.wrapped);
    const double shot =
        shootOverEllipsoid(Eigen::Vector3d::Constant(c.object.radius), c.p1, c.p2, p.t1, nullptr);
    EXPECT_NEAR(p.length, shot, 1e-8);
  }
}

TEST(WrapPath, CylinderSpiralAgainstTheUnrolledGeodesic) {
  for (const Case& c : cases()) {
    if (c.object.shape != WrapObject::Shape::Cylinder || c.object.quadrantAxis >= 0) continue;
    const double R = c.object.radius;
    // unrolled, the shortest path is straight: in-plane tangent lengths and arc, then the rise
    const Eigen::Vector2d a = c.p1.head<2>(), b = c.p2.head<2>();
    const double L1 = std::sqrt(a.squaredNorm() - R * R), L2 = std::sqrt(b.squaredNorm() - R * R);
    const double between = std::acos(a.normalized().dot(b.normalized()));
    const double sweep = between - std::acos(R / a.norm()) - std::acos(R / b.norm());
    const double geodesic = std::hypot(L1 + R * sweep + L2, c.p2.z() - c.p1.z());
    const WrapPath p = calcWrapPath(c.object, c.p1, c.p2);
    ASSERT_TRUE(p.wrapped);
    // sliding to 0.1° of tangency leaves the path within ~(0.1°)² · length of the geodesic
    EXPECT_GE(p.length, geodesic - 1e-12);
    EXPECT_LE(p.length, geodesic + 3e-6 * geodesic);
    std::printf("cylinder: OpenSim's spiral %.3g m longer than the geodesic\n",
                p.length - geodesic);
  }
}

TEST(WrapPath, EllipsoidConstructionRecomputedByOtherMeans) {
  for (const Case& c : cases()) {
    if (c.object.shape != WrapObject::Shape::Ellipsoid) continue;
    const WrapPath p = calcWrapPath(c.object, c.p1, c.p2);
    ASSERT_TRUE(p.wrapped);
    const Eigen::Vector3d D = c.object.dimensions, A = D.cwiseProduct(D).cwiseInverse();
    // tangent points on the surface, their straight parts tangent, all in one plane with p1, p2
    for (const Eigen::Vector3d& t : {p.t1, p.t2})
      EXPECT_NEAR(t.cwiseQuotient(D).norm(), 1.0, 1e-12);
    EXPECT_NEAR((c.p1 - p.t1).normalized().dot(p.t1.cwiseProduct(A).normalized()), 0.0, 1e-10);
    EXPECT_NEAR((c.p2 - p.t2).normalized().dot(p.t2.cwiseProduct(A).normalized()), 0.0, 1e-10);
    const Eigen::Vector3d n = (c.p1 - c.p2).cross(c.p1 - p.t1).normalized();
    EXPECT_NEAR(n.dot(p.t2 - c.p1), 0.0, 1e-12);
    // the chord sum again: in the plane's own 2D coordinates about the point a0 where it crosses
    // the coordinate axis most normal to it, each ray's surface crossing by bisection
    int imax = 0;
    for (int i = 1; i < 3; ++i)
      if (std::abs(n[i]) > std::abs(n[imax])) imax = i;
    Eigen::Vector3d a0 = Eigen::Vector3d::Zero();
    a0[imax] = n.dot(c.p1) / n[imax];
    const Eigen::Vector3d e1 = (p.t1 - a0).normalized(), e2 = n.cross(e1).normalized();
    const Eigen::Vector3d u2 = (p.t2 - a0).normalized();
    double phi = std::atan2(u2.dot(e2), u2.dot(e1));
    // the short way round, as the unconstrained cases go
    const int segments = std::min(static_cast<int>((p.t1 - p.t2).norm() / 0.001), 499);
    ASSERT_GE(segments, 2);
    const auto surface = [&](double angle) {
      const Eigen::Vector3d dir = std::cos(angle) * e1 + std::sin(angle) * e2;
      double lo = 0.0, hi = 1.0;  // a0 inside, a0 + 1 m · dir outside
      for (int it = 0; it < 200; ++it) {
        const double mid = 0.5 * (lo + hi);
        ((a0 + mid * dir).cwiseQuotient(D).squaredNorm() < 1.0 ? lo : hi) = mid;
      }
      return (a0 + lo * dir).eval();
    };
    double sum = 0.0;
    Eigen::Vector3d prev = p.t1;
    for (int i = 1; i < segments; ++i) {
      const Eigen::Vector3d s = surface(phi * i / segments);
      sum += (s - prev).norm();
      prev = s;
    }
    sum += (p.t2 - prev).norm();
    EXPECT_NEAR(p.arc, sum, 1e-12) << D.transpose();
  }
}

TEST(WrapPath, WhenOpenSimDoesNotWrap) {
  const Eigen::Vector3d D(0.025, 0.02, 0.02);
  // the straight segment misses the ellipsoid: no wrap on any quadrant (OpenSim wraps an
  // ellipsoid or a sphere only where the line cuts it)
  const Eigen::Vector3d a(0.05, 0.03, 0.0), b(-0.05, 0.03, 0.0);
  for (int sign : {-1, 1}) {
    EXPECT_FALSE(calcWrapPath(ellipsoid(D, 1, sign), a, b).wrapped);
    EXPECT_FALSE(calcWrapPath(sphere(0.02, 1, sign), a, b).wrapped);
  }
  // a cylinder with a quadrant wraps a segment that misses it when the ends lie on both sides
  // of the quadrant's plane and the line passes on the inactive side
  const WrapPath below = calcWrapPath(cylinder(0.016, 0.05, 1, 1), Eigen::Vector3d(0.03, 0.01, 0),
                                      Eigen::Vector3d(0.01, -0.03, 0.005));
  EXPECT_TRUE(below.wrapped);
  EXPECT_FALSE(below.mandatory);
  // ends inside the surface
  EXPECT_TRUE(calcWrapPath(ellipsoid(D), Eigen::Vector3d(0.01, 0, 0), b).inside);
  EXPECT_TRUE(calcWrapPath(sphere(0.02), Eigen::Vector3d(0.01, 0, 0), b).inside);
  EXPECT_TRUE(calcWrapPath(cylinder(0.016, 0.05), Eigen::Vector3d(0.01, 0, 0), b).inside);
  // a cylinder whose tangent points both fall beyond its ends
  EXPECT_FALSE(calcWrapPath(cylinder(0.016, 0.05), Eigen::Vector3d(0.05, 0.004, 0.2),
                            Eigen::Vector3d(-0.04, 0.01, 0.21))
                   .wrapped);
}

}  // namespace
}  // namespace sinew
