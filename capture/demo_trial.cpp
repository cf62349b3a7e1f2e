// demo_trial.cpp: waypoints of the demo movement, foot-load synthesis, and the recorded trial.
#include "capture/demo_trial.h"
#include "base/units.h"

#include "base/errors.h"
#include "capture/accelerometers.h"
#include "model/kinematics.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <random>

namespace sinew {
namespace {

/** Coordinate values by name, in degrees (rotations) or metres, both sides at once. */
class Pose {
 public:
  explicit Pose(const Model& model) : m_model(&model), m_q(model.defaultQ()) {}
  Pose& set(const std::string& name, double value) {
    const int c = m_model->coordinateIndex(name);
    m_q[c] = m_model->coordinates()[c].rotational ? value * kDeg : value;
    return *this;
  }
  Pose& both(const std::string& name, double value) {
    return set(name + "_r", value).set(name + "_l", value);
  }
  Pose& lumbar(const std::string& dof, double perLevel) {
    for (const char* j : {"l5_s1", "l4_l5", "l3_l4", "l2_l3", "l1_l2"})
      set(std::string(j) + "_" + dof, perLevel);
    return *this;
  }
  Pose& cervical(const std::string& dof, double perLevel) {
    for (const char* j : {"c6_c7", "c5_c6", "c4_c5", "c3_c4", "c2_c3", "c1_c2", "skull_c1"})
      set(std::string(j) + "_" + dof, perLevel);
    return *this;
  }
  /** Flexes every finger joint of both hands: mcp, pip, dip (degrees) and the thumb. */
  Pose& grasp(double mcp, double pip, double dip, double thumb) {
    for (const char* f : {"index", "middle", "ring", "little"}) {
      both(std::string(f) + "_mcp_flexion", mcp);
      both(std::string(f) + "_pip_flexion", pip);
      both(std::string(f) + "_dip_flexion", dip);
    }
    both("thumb_cmc_flexion", 0.6 * thumb);
    both("thumb_cmc_abduction", thumb);
    both("thumb_mcp_flexion", 0.7 * thumb);
    both("thumb_ip_flexion", thumb);
    return *this;
  }
  /** Legs for a squat with thigh angle thighDeg from vertical and the feet flat: hip flexion
   * compensates the pelvic tilt, the ankle the shank angle. */
  Pose& squat(double thighDeg, double kneeDeg, double pelvisTiltDeg) {
    set("pelvis_tilt", pelvisTiltDeg);
    both("hip_flexion", thighDeg - pelvisTiltDeg);
    both("knee_flexion", kneeDeg);
    both("ankle_dorsiflexion", kneeDeg - thighDeg);
    return *this;
  }
  const Eigen::VectorXd& q() const { return m_q; }

 private:
  const Model* m_model;
  Eigen::VectorXd m_q;
};

/** Midpoint of the two ankle centres (talus origins) at pose q. */
Eigen::Vector3d ankleMidpoint(const Model& model, Workspace& ws, const Eigen::VectorXd& q,
                              int talusR, int talusL) {
  calcKinematics(model, ws, q, Eigen::VectorXd::Zero(model.nu()));
  return 0.5 * (ws.p_GB[talusR] + ws.p_GB[talusL]);
}

/** Solves the root translations so the ankle midpoint is at target (Newton, numerical Jacobian). */
void placeFeet(const Model& model, Workspace& ws, Eigen::VectorXd& q, const Eigen::Vector3d& target,
               int talusR, int talusL) {
  const int tx = model.coordinateIndex("pelvis_tx");
  const std::array<int, 3> t = {tx, model.coordinateIndex("pelvis_ty"),
                                model.coordinateIndex("pelvis_tz")};
  for (int it = 0; it < 20; ++it) {
    const Eigen::Vector3d e = ankleMidpoint(model, ws, q, talusR, talusL) - target;
    if (e.norm() < 1e-12) return;
    Eigen::Matrix3d J;
    for (int k = 0; k < 3; ++k) {
      Eigen::VectorXd qh = q;
      qh[t[k]] += 1e-6;
      J.col(k) = (ankleMidpoint(model, ws, qh, talusR, talusL) - target - e) / 1e-6;
    }
    const Eigen::Vector3d step = J.fullPivLu().solve(e);
    for (int k = 0; k < 3; ++k) q[t[k]] -= step[k];
  }
}

/** The waypoints are ours: a value outside its range is our bug. */
void checkInRange(const Model& model, const Eigen::VectorXd& q, double time) {
  for (int j = 0; j < model.nq(); ++j) {
    const Coordinate& c = model.coordinates()[j];
    if (q[j] < c.rangeMin - 1e-12 || q[j] > c.rangeMax + 1e-12)
      throw InternalError("demo waypoint at t = " + std::to_string(time) + " s: " + c.name +
                          " outside its range");
  }
}

int segmentOf(const Model& model, const std::string& name) {
  const int s = model.findSegment(name);
  if (s < 0)
    throw InputError("the built-in trial 'demo' needs segment '" + name +
                     "' (it is made for model 'wholebody', not '" + model.name() + "')");
  return s;
}

const Marker& markerOf(const Model& model, const std::string& name) {
  for (const Marker& m : model.markers())
    if (m.name == name) return m;
  throw InputError("the built-in trial 'demo' needs marker '" + name +
                   "' (it is made for model 'wholebody', not '" + model.name() + "')");
}

constexpr double kWaypointTimes[] = {0.2, 1.0, 1.6, 2.6, 3.7, 4.35};
constexpr double kDuration = 4.5;

}  // namespace

double demoDuration() { return kDuration; }

void DemoTrialOptions::validate() const {
  if (!(coordinateRate > 0) || !(markerRate > 0) || !(accelRate > 0))
    throw InputError("demo trial: rates must be positive");
  for (double r : {coordinateRate, markerRate}) {
    const double ratio = accelRate / r;
    if (ratio < 1.0 || std::abs(ratio - std::round(ratio)) > 1e-9)
      throw InputError("demo trial: accelRate must be a whole multiple of the other rates");
  }
  if (coordinateNoiseDeg < 0 || coordinateNoiseM < 0 || markerNoise < 0)
    throw InputError("demo trial: noise levels must be >= 0");
}

MinimumJerkMotion makeDemoMotion(const Model& model) {
  if (model.rootCoordinates().size() != 6)
    throw InputError("the built-in trial 'demo' needs a floating root (model 'wholebody')");
  const int talusR = segmentOf(model, "talus_r"), talusL = segmentOf(model, "talus_l");
  Workspace ws(model);
  const Eigen::Vector3d feet = ankleMidpoint(model, ws, model.defaultQ(), talusR, talusL);

  std::vector<Pose> poses(6, Pose(model));
  // 1: reach forward with both arms, trunk leans a little, head turns right
  poses[1]
      .both("shoulder_flexion", 70)
      .both("shoulder_abduction", 10)
      .both("elbow_flexion", 35)
      .both("pronation", 75)
      .both("wrist_flexion", -20)
      .both("wrist_deviation", 10)
      .grasp(-10, 5, 5, 10)
      .lumbar("flexion", 3)
      .cervical("rotation", 1)
      .set("c1_c2_rotation", 20);
  // 2: grasp, head turns back and nods
  poses[2] = poses[1];
  poses[2]
      .grasp(60, 70, 40, 40)
      .both("wrist_flexion", 10)
      .cervical("rotation", 0)
      .cervical("flexion", 3)
      .set("c1_c2_rotation", 0);
  // 3: squat holding the grasp, trunk forward, head up and turned left, toes lifted
  poses[3] = poses[2];
  poses[3]
      .squat(55, 80, -20)
      .lumbar("flexion", 6)
      .cervical("flexion", -4)
      .set("c1_c2_rotation", -25)
      .both("shoulder_flexion", 85)
      .both("elbow_flexion", 20)
      .both("mtp_flexion", -15);
  // 4: stand up, release, turn the trunk right and bend it sideways, the arms open
  poses[4]
      .lumbar("rotation", 3)
      .lumbar("lateral_bending", 2)
      .set("shoulder_abduction_r", 60)
      .set("shoulder_abduction_l", 30)
      .both("shoulder_flexion", 30)
      .both("shoulder_rotation", -20)
      .both("elbow_flexion", 60)
      .both("pronation", 30)
      .both("wrist_flexion", 25)
      .both("wrist_deviation", -10)
      .grasp(10, 10, 10, 0)
      .cervical("lateral_bending", 2)
      .set("skull_c1_rotation", 4)
      .both("mtp_flexion", 10);
  // 5 and 0: standing
  std::vector<Waypoint> waypoints;
  for (size_t k = 0; k < poses.size(); ++k) {
    Eigen::VectorXd q = poses[k].q();
    placeFeet(model, ws, q, feet, talusR, talusL);
    checkInRange(model, q, kWaypointTimes[k]);
    waypoints.push_back({kWaypointTimes[k], q});
  }
  return MinimumJerkMotion(std::move(waypoints));
}

std::array<FootContact, 2> findFeet(const Model& model) {
  std::array<FootContact, 2> feet;
  const char* sides[2] = {"_r", "_l"};
  for (int s = 0; s < 2; ++s) {
    feet[s].segment = segmentOf(model, std::string("calcaneus") + sides[s]);
    const Marker& heel = markerOf(model, std::string("heel") + sides[s]);
    const Marker& toe = markerOf(model, std::string("toe") + sides[s]);
    feet[s].heelSegment = heel.segment;
    feet[s].heel = heel.position;
    feet[s].toeSegment = toe.segment;
    feet[s].toe = toe.position;
  }
  return feet;
}

namespace {

/** calcBalancingFootLoads from tau0, the inverse dynamics without loads (nu). */
BalancingLoads balanceRoot(const Model& model, const Workspace& ws, const Eigen::VectorXd& tau0,
                           const std::array<FootContact, 2>& feet, double floorHeight) {
  const std::vector<int>& root = model.rootCoordinates();
  if (root.size() != 6)
    throw InputError("balancing foot loads: model '" + model.name() + "' has no floating root");
  // the root's generalised forces without loads (tau0): what the feet must supply
  // B maps a ground wrench (moment about O, force), applied to any body below the root, to the
  // root's generalised forces: τ_j = ω_j·(M + (O − o_j) × F) + v_j·F
  const Eigen::Vector3d O = ws.p_GB[model.coordinateSegment()[root[0]]];
  Eigen::Matrix<double, 6, 6> B;
  Eigen::Matrix<double, 6, 1> rhs;
  for (int r = 0; r < 6; ++r) {
    const int j = root[r];
    const Eigen::Vector3d w = ws.hingeAngular.col(j), v = ws.hingeLinear.col(j);
    const Eigen::Vector3d o = ws.p_GB[model.coordinateSegment()[j]];
    B.block<1, 3>(r, 0) = w.transpose();
    B.block<1, 3>(r, 3) = (w.cross(O - o) + v).transpose();
    rhs[r] = tau0[j];
  }
  const Eigen::Matrix<double, 6, 1> wrench = B.fullPivLu().solve(rhs);
  const Eigen::Vector3d M = wrench.head<3>(), F = wrench.tail<3>();

  // joint centre of pressure p on the floor and free moment T about the vertical:
  // M = (p − O) × F + T up, with p = p0 + a e1 + b e2
  const Eigen::Vector3d up = -model.gravity().normalized();
  Eigen::Vector3d e1 = up.unitOrthogonal(), e2 = up.cross(e1);
  const Eigen::Vector3d p0 = O + (floorHeight - up.dot(O)) * up;
  Eigen::Matrix3d A;
  A << e1.cross(F), e2.cross(F), up;
  const Eigen::Vector3d abT = A.fullPivLu().solve(M - (p0 - O).cross(F));
  BalancingLoads out;
  out.centreOfPressure = p0 + abT[0] * e1 + abT[1] * e2;
  const double T = abT[2];

  // share between the feet: equal unless the centre of pressure is well off to one side
  for (int s = 0; s < 2; ++s) {
    const Eigen::Vector3d mid = 0.5 * (calcPointPosition(ws, feet[s].heelSegment, feet[s].heel) +
                                       calcPointPosition(ws, feet[s].toeSegment, feet[s].toe));
    out.footCentres[s] = mid + (floorHeight - up.dot(mid)) * up;
  }
  const Eigen::Vector3d d = out.footCentres[0] - out.footCentres[1];  // left to right
  const double width = d.norm();
  const double side =
      (out.centreOfPressure - 0.5 * (out.footCentres[0] + out.footCentres[1])).dot(d / width);
  const double deadZone = 0.02;
  const double excess = side > 0 ? std::max(0.0, side - deadZone) : std::min(0.0, side + deadZone);
  out.rightShare = std::clamp(0.5 + excess / width, 0.05, 0.95);
  const double share[2] = {out.rightShare, 1.0 - out.rightShare};
  const Eigen::Vector3d base = share[0] * out.footCentres[0] + share[1] * out.footCentres[1];
  for (int s = 0; s < 2; ++s) {
    ExternalLoad& l = out.loads[s];
    l.segment = feet[s].segment;
    l.force = share[s] * F;
    l.point = out.footCentres[s] + (out.centreOfPressure - base);
    l.torque = share[s] * T * up;
  }
  return out;
}

}  // namespace

BalancingLoads calcBalancingFootLoads(const Model& model, const Workspace& ws,
                                      const Eigen::VectorXd& udot,
                                      const std::array<FootContact, 2>& feet, double floorHeight) {
  return balanceRoot(model, ws, calcInverseDynamics(model, ws, udot), feet, floorHeight);
}

Trial makeDemoTrial(const Model& model, const DemoTrialOptions& options) {
  options.validate();
  const MinimumJerkMotion motion = makeDemoMotion(model);
  const std::array<FootContact, 2> feet = findFeet(model);
  CaptureOptions co;
  co.startTime = 0.0;
  co.endTime = kDuration;
  co.markerRate = options.markerRate;
  co.markerNoise = options.markerNoise;
  co.accelRate = options.accelRate;
  co.seed = options.seed;
  co.threads = options.threads;
  // force plates: the loads that balance the true motion, found at the state and inverse
  // dynamics the synthesis realises anyway; truth torques include them
  const SampleLoads balance = [&](int, const Workspace& ws, const Eigen::VectorXd&,
                                  const Eigen::VectorXd& tau0) {
    const std::array<ExternalLoad, 2> l = balanceRoot(model, ws, tau0, feet, 0.0).loads;
    return std::vector<ExternalLoad>(l.begin(), l.end());
  };
  Capture cap = synthesizeCapture(model, motion, co, balance);

  Trial trial;
  trial.name = kDemoTrialName;
  trial.description =
      "built-in demo for wholebody: reach and grasp, trunk bending and turning, head turning, a "
      "squat; synthesised by capture/demo_trial.cpp (seed " +
      std::to_string(options.seed) + ")";
  trial.source = "built-in trial 'demo'";
  trial.markers = std::move(cap.markers);
  trial.accelerometers = std::move(cap.accelerometers);

  const int nq = model.nq(), ns = cap.truth.numSamples();
  SINEW_ASSERT(static_cast<int>(cap.loads.size()) == ns);
  TrialLoad plates[2];
  const char* names[2] = {"foot_r", "foot_l"};
  for (int s = 0; s < 2; ++s) {
    plates[s].name = names[s];
    plates[s].segment = feet[s].segment;
    plates[s].time = cap.truth.time;
    plates[s].data.resize(ns, 9);
    for (int i = 0; i < ns; ++i) {
      const ExternalLoad& l = cap.loads[i][s];
      plates[s].data.row(i) << l.force.transpose(), l.point.transpose(), l.torque.transpose();
    }
  }
  trial.externalLoads = {plates[0], plates[1]};

  // joint coordinates as an IK result: the truth at the coordinate rate plus noise
  std::mt19937_64 rng(options.seed + 7919);
  std::normal_distribution<double> normal(0.0, 1.0);
  const int stride = static_cast<int>(std::llround(options.accelRate / options.coordinateRate));
  const int nc = (ns - 1) / stride + 1;
  trial.coordinates.name = "coordinates";
  for (const Coordinate& c : model.coordinates()) trial.coordinates.labels.push_back(c.name);
  trial.coordinates.time.resize(nc);
  trial.coordinates.data.resize(nc, nq);
  for (int i = 0; i < nc; ++i) {
    trial.coordinates.time[i] = cap.truth.time[i * stride];
    for (int j = 0; j < nq; ++j) {
      const Coordinate& c = model.coordinates()[j];
      const double sigma = c.locked       ? 0.0
                           : c.rotational ? options.coordinateNoiseDeg * kDeg
                                          : options.coordinateNoiseM;
      trial.coordinates.data(i, j) = cap.truth.data(i * stride, j) + sigma * normal(rng);
    }
  }
  trial.truth = std::move(cap.truth);
  validateTrial(trial, model);
  return trial;
}

}  // namespace sinew
