// synthetic.h: what a lab would record of a known motion, reproducible from a seed.
// Ground truth q(t) is a chain of minimum-jerk moves through waypoints (q, q̇, q̈ analytic; q̈ is
// continuous). From it: marker positions at camera rate with Gaussian noise, accelerometer readings
// at a higher rate with each sensor's noise (and an optional constant bias), and the true torques
// by inverse dynamics. SI units throughout.
#pragma once

#include "capture/io/time_series.h"
#include "capture/io/trc.h"
#include "model/dynamics.h"
#include "model/model.h"
#include "model/workspace.h"

#include <cstdint>
#include <functional>

namespace sinew {

struct Waypoint {
  double time = 0.0;
  Eigen::VectorXd q;  // (nq)
};

/** Minimum-jerk moves between consecutive waypoints; holds still before the first and after the
 * last. */
class MinimumJerkMotion {
 public:
  explicit MinimumJerkMotion(std::vector<Waypoint> waypoints);
  /** q, q̇, q̈ (nq each) at time t. */
  void evaluate(double t, Eigen::VectorXd& q, Eigen::VectorXd& qd, Eigen::VectorXd& qdd) const;
  double startTime() const { return m_waypoints.front().time; }
  double endTime() const { return m_waypoints.back().time; }

 private:
  std::vector<Waypoint> m_waypoints;
};

struct CaptureOptions {
  double startTime = 0.0, endTime = 1.0;  // s
  double markerRate = 200.0;              // Hz
  double markerNoise = 0.001;             // m, per axis
  double accelRate = 1000.0;              // Hz, a multiple of markerRate
  double accelNoiseScale = 1.0;           // multiplies each sensor's `noise`
  double accelBiasStd = 0.0;              // m/s², std of a constant bias drawn per channel
  std::uint64_t seed = 1;
  /** Workers realising the samples (base/parallel.h); the capture is the same bit for bit for
   * every count: the noise is drawn afterwards, in sample order, on one thread. */
  int threads = 1;
  void validate() const;
};

struct Capture {
  /** At accelRate: per coordinate c the columns c, c_speed, c_accel, c_torque. */
  TimeSeries truth;
  MarkerSeries markers;       // at markerRate, with noise
  TimeSeries accelerometers;  // at accelRate, labels accelerometerChannelNames(model)
  /** (truth samples) what the SampleLoads returned at each sample; empty without one */
  std::vector<std::vector<ExternalLoad>> loads;
};

/** Loads acting on the body at sample `sample`, from the Workspace realised at the truth's q, q̇
 * (calcKinematics), its q̈ (nu) and the inverse dynamics without loads there (nu): the truth
 * torques become those with the loads. Called once per sample, from several threads at once
 * (different samples, in no set order) when CaptureOptions::threads > 1. */
using SampleLoads = std::function<std::vector<ExternalLoad>(
    int sample, const Workspace& ws, const Eigen::VectorXd& udot,
    const Eigen::VectorXd& tauWithoutLoads)>;

/** Records the motion over [startTime, endTime], with `loads` (when set) acting on the body. */
Capture synthesizeCapture(const Model& model, const MinimumJerkMotion& motion,
                          const CaptureOptions& options, const SampleLoads& loads = {});

}  // namespace sinew
