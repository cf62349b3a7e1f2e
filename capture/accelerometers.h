// accelerometers.h: accelerometer readings from motion, and joint accelerations from readings.
// A sensor S on segment B reads specific force on its listed axes: f = R_GSᵀ (a_P − g), with
// a_P = J_P q̈ + J̇_P q̇ (eqs. 1-3 of the paper in general form). Inverting that for q̈ (eq. 4) is a
// weighted least-squares problem over all sensor axes, fused with a kinematic estimate q̈_kin
// (from differentiated angles) as a prior of standard deviation priorStd: directions the sensors
// observe well follow the sensors, directions they barely observe (an ill-conditioned sensor
// Jacobian) follow q̈_kin. Needs calcKinematics at the frame's (q, q̇).
#pragma once

#include "model/workspace.h"

#include <limits>

namespace sinew {

/** Number of measured axes over all accelerometers (the length of a readings vector). */
int accelerometerChannelCount(const Model& model);
/** Channel names "<sensor>_<axis>", in readings order. */
std::vector<std::string> accelerometerChannelNames(const Model& model);

/** Noise-free readings (m/s², sensor axes) at the Workspace's state for accelerations udot (nu). */
Eigen::VectorXd calcAccelerometerReadings(const Model& model, const Workspace& ws,
                                          const Eigen::VectorXd& udot);

struct FusionOptions {
  /** Standard deviation of the kinematic prior, rad/s² (or m/s²); infinity: sensors only. */
  double priorStd = 50.0;
  /** conditionNumber from the singular values (one SVD per call) instead of the pivoted QR's
   * diagonal; for a caller that reports it, not for the per-frame fusion. */
  bool exactCondition = false;
  /** The posterior variance (one triangular inverse of the ns x ns Cholesky factor) and the
   * numerical rank observedDirections (a column-pivoted QR) also where the Jacobian's shape
   * already says it is rank deficient (fewer channels, or fewer coordinates on the sensors'
   * chains, than nu). Trial kinematics keeps only udot and the condition number: off, its fusion
   * is one Cholesky solve per frame. */
  bool diagnostics = true;
  void validate() const;
};

struct FusionResult {
  Eigen::VectorXd udot;  // (nu) fused accelerations
  /** (nu) of udot: diag of the posterior covariance; empty without FusionOptions::diagnostics */
  Eigen::VectorXd variance;
  /** σ_max / σ_min of the weighted sensor Jacobian A (channels x nu), infinity when A is rank
   * deficient: exactly so, without a factorisation, when it has fewer channels than nu or a
   * coordinate outside every sensor's chain (a zero column; the whole body's 30 channels and
   * 114 coordinates always), where the prior alone fixes those directions. Else |r_11| / |r_nn|
   * of A's column-pivoted QR (a lower estimate of σ_max / σ_min), or exactly σ_max / σ_min with
   * FusionOptions::exactCondition. */
  double conditionNumber = 0.0;
  /** Numerical rank of the weighted sensor Jacobian: the pivoted QR's |r_kk| above 1e-8 |r_11|;
   * -1 (not computed) without FusionOptions::diagnostics when A's shape makes it rank deficient
   * and the prior is finite. */
  int observedDirections = 0;
};

/** q̈ from readings (accelerometerChannelCount) and a kinematic estimate udotKinematic (nu).
 * Throws InputError when priorStd is infinite and the sensors do not determine q̈. */
FusionResult estimateAccelerations(const Model& model, const Workspace& ws,
                                   const Eigen::VectorXd& readings,
                                   const Eigen::VectorXd& udotKinematic,
                                   const FusionOptions& options);

}  // namespace sinew
