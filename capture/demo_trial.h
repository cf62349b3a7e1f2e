// demo_trial.h: the built-in trial `demo` for the `wholebody` model, synthesised in memory.
// 4.5 s in which every region moves: both arms reach forward and the hands grasp (shoulder, elbow,
// forearm, wrist, fingers, thumbs), the trunk bends and turns (the five lumbar joints), the head
// turns and nods (the seven cervical joints), a squat (hip, knee, ankle, toes) with the feet kept
// on the floor, then back to standing. The truth is a MinimumJerkMotion through waypoints inside
// the coordinate ranges; the lab records it as synthesizeCapture does (markers at 200 Hz with 1 mm
// noise, the ten accelerometers at 1 kHz with their noise), the joint coordinates as an IK result
// would give them (200 Hz, small Gaussian noise) and two force plates at 1 kHz whose forces,
// centres of pressure and free moments balance the body (calcBalancingFootLoads), so the root
// residuals of a solve are only what the kinematics estimate gets wrong. Seeded, reproducible.
// Not here: EMG (a later issue synthesises it from activations).
#pragma once

#include "capture/synthetic.h"
#include "capture/trial.h"
#include "model/dynamics.h"
#include "model/workspace.h"

#include <array>
#include <cstdint>

namespace sinew {

inline constexpr const char* kDemoTrialName = "demo";

struct DemoTrialOptions {
  double coordinateRate = 200.0;     ///< Hz, the IK-like coordinates file
  double coordinateNoiseDeg = 0.1;   ///< std of the noise on rotational coordinates, degrees
  double coordinateNoiseM = 0.0002;  ///< std of the noise on translational coordinates, m
  double markerRate = 200.0;         ///< Hz
  double markerNoise = 0.001;        ///< m
  double accelRate = 1000.0;         ///< Hz, also the force plates' rate; a multiple of both above
  std::uint64_t seed = 1;
  int threads = 1;  ///< for the synthesis (CaptureOptions::threads): the same trial for any count
  void validate() const;
};

/** The demo's ground-truth motion for a model with the wholebody coordinate names (InputError
 * naming the first missing one otherwise). Root translations are solved at each waypoint so that
 * the midpoint of the two ankle centres stays where it is when standing. */
MinimumJerkMotion makeDemoMotion(const Model& model);
/** Duration of makeDemoMotion, s. */
double demoDuration();

/** A foot in contact with the floor: loads act on `segment`; the foot's centre on the floor is
 * the midpoint of the heel and toe stations (each a segment and a point in its frame). */
struct FootContact {
  int segment = -1;
  int heelSegment = -1, toeSegment = -1;
  Eigen::Vector3d heel = Eigen::Vector3d::Zero(), toe = Eigen::Vector3d::Zero();
};

/** Right then left foot of a model with wholebody names (calcaneus_r/l, markers heel_r/l and
 * toe_r/l); InputError when they are missing. */
std::array<FootContact, 2> findFeet(const Model& model);

struct BalancingLoads {
  std::array<ExternalLoad, 2> loads;  ///< right, left: force, centre of pressure, free moment
  double rightShare = 0.5;            ///< fraction of the total force on the right foot
  Eigen::Vector3d centreOfPressure = Eigen::Vector3d::Zero();  ///< of both feet, on the floor
  std::array<Eigen::Vector3d, 2> footCentres;                  ///< on the floor
};

/** Ground reaction loads on the two feet that make the root's generalised forces zero at the
 * Workspace's state (after calcKinematics) for accelerations udot (nu): the wrench W the body needs
 * (from the root rows of inverse dynamics without loads) is split between the feet equally unless
 * the joint centre of pressure lies more than 2 cm sideways of the feet's midpoint (then the
 * nearer foot takes more, between 5 % and 95 %); both centres of pressure move by the same
 * offset from the foot centres, on the floor plane (height floorHeight along −gravity); the
 * vertical moment left over is a free moment, shared like the force. Needs a floating root. */
BalancingLoads calcBalancingFootLoads(const Model& model, const Workspace& ws,
                                      const Eigen::VectorXd& udot,
                                      const std::array<FootContact, 2>& feet,
                                      double floorHeight = 0.0);

/** The demo trial for model (wholebody), as loadTrial("demo", model) returns it. */
Trial makeDemoTrial(const Model& model, const DemoTrialOptions& options = {});

}  // namespace sinew
