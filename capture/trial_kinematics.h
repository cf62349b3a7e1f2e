// trial_kinematics.h: per-frame q, q̇, q̈ and external loads from a loaded trial.
// Frames are the coordinate samples (or, without coordinates, the marker frames, converted to q
// by inverse kinematics from the previous frame) inside the time range. q is low-passed with a
// zero-lag Butterworth filter (OpenSim's default: 6 Hz, third order per pass, padded by one
// cut-off period; 0 Hz turns it off), q̇ and q̈ are derivatives of the not-a-knot spline through
// the filtered samples; when the trial has accelerometers (and they are not turned off) q̈ is their
// fusion with that kinematic estimate (capture/accelerometers.h), readings linearly interpolated to
// the frame time. External loads are linearly interpolated to the frame times. Locked coordinates
// are held at their default with zero speed and acceleration; dependent coordinates
// (Model::couplings()) follow their independent ones (model/coupling.h), whatever the trial holds
// for them (a warning says when the trial's values differ by more than 1e-3 rad or m). SI units;
// sizes (frames x nq).
// Not here: inverse dynamics and muscles (problems/).
#pragma once

#include "capture/accelerometers.h"
#include "capture/inverse_kinematics.h"
#include "capture/trial.h"
#include "model/dynamics.h"

#include <limits>
#include <string>
#include <vector>

namespace sinew {

struct TrialKinematicsOptions {
  double lowpassHz = 6.0;  ///< cut-off of the zero-lag low-pass on q, Hz; 0: no filter
  int filterOrder = 3;     ///< Butterworth order of each pass
  bool useAccelerometers = true;
  FusionOptions fusion;
  /** Frames inside [startTime, endTime]; NaN: the trial's time_range (or all samples). */
  double startTime = std::numeric_limits<double>::quiet_NaN();
  double endTime = std::numeric_limits<double>::quiet_NaN();
  IkOptions ik;
  int threads = 1;  ///< for the accelerometer fusion and inverse kinematics-free per-frame work
  /** Throws InputError on a negative cut-off, order < 1, threads < 1 or start > end. */
  void validate() const;
  /** What loadTrial needs to read for [startTime, endTime] (when they are NaN: the manifest's
   * time_range, or all of it): the range widened by max(1 s, 10 cut-off periods), over which the
   * filter's and the spline's edge effects have died out, so the frames are those of reading the
   * whole file. */
  TimeWindow readWindow() const;
};

struct TrialKinematics {
  Eigen::VectorXd time;                          ///< (nf) s
  Eigen::MatrixXd q;                             ///< (nf x nq) rad or m
  Eigen::MatrixXd u;                             ///< (nf x nu)
  Eigen::MatrixXd udot;                          ///< (nf x nu)
  std::vector<std::vector<ExternalLoad>> loads;  ///< (nf) one entry per trial load
  std::string qSource;     ///< "coordinates" or "markers (inverse kinematics)"
  std::string udotSource;  ///< "spline" or "accelerometers"
  /** When fused: the largest FusionResult::conditionNumber over the frames, σ_max / σ_min of the
   * weighted sensor Jacobian; infinite (null in summary.json) whenever the sensors cannot see
   * every coordinate, as on the whole body (30 channels, 114 coordinates), where the prior fixes
   * the unseen directions. */
  double worstFusionCondition = 0.0;
  double worstIkRmsError = 0.0;       ///< m, when q came from markers
  std::vector<std::string> warnings;  ///< e.g. a dependent coordinate the trial disagrees with
  int numFrames() const { return static_cast<int>(time.size()); }
};

/** q (frames x nq) at every frame of markers by inverse kinematics, each frame started from the
 * previous one; source names the file in messages. Markers that stay more than 0.1 m (RMS) from
 * the model's after the fit do not belong to this model (units, lab frame, another model's marker
 * set): an InputError naming the frame and the farthest marker; more than 2 cm in some frame adds
 * a warning naming the worst. worstRms is raised to the worst frame's RMS (m). */
Eigen::MatrixXd calcAnglesFromMarkers(const Model& model, const MarkerSeries& markers,
                                      const std::string& source, const IkOptions& ik,
                                      double& worstRms, std::vector<std::string>& warnings);

/** The frames of a trial. Throws InputError (naming the file or time) when the time range holds
 * fewer than one frame, the samples are too unevenly spaced to filter (more than 1 % off the
 * mean step), or the accelerometer or load samples do not cover a frame. */
TrialKinematics calcTrialKinematics(const Model& model, const Trial& trial,
                                    const TrialKinematicsOptions& options = {});

}  // namespace sinew
