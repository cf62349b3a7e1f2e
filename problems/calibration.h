// calibration.h: fits EMG gains, activation time constants and muscle strengths to a trial, the
// hybrid EMG-informed approach of Sartori et al. (2014, CEINMS), calibrated over a trial as
// Lloyd & Besier (2003) do. Parameters θ = [g (nc channel gains); τ_act; τ_deact; s (ns force
// scales)]. For a θ: each channel's normalised envelope e_c becomes the excitation u_c = min(1,
// g_c e_c), first-order activation dynamics (capture/emg.h) give ê_c, mapped to its muscles; every
// frame is solved by EMG-informed static optimisation (torques matched with reserves, muscles
// without EMG free, tensions scaled by s; the fast path for p = 2 and linear muscles). Objective:
//   J(θ) = J_emg + w_r J_res + w_p J_prior
//   J_emg   = mean over muscles with EMG of Σ_frames (a − ê)² / Σ_frames ê²   (0.01: 10 % RMS
//             mismatch; relative, so a gain cannot shrink a channel's EMG out of the fit)
//   J_res   = Σ reserve² / Σ τ² over the reserves of muscle-crossed coordinates (0.01: reserves
//             carry 10 % RMS of the torque); root residuals are left out (muscles cannot act there)
//   J_prior = mean over free parameters of ln(θ/θ0)², which picks one point on the ridge where a
//             channel's gain and its muscles' strengths trade off (only their product sets force)
// minimised by NLopt over θ mapped linearly onto [0, 1] within its bounds; a parameter whose
// bounds are equal is fixed. Units: s, dimensionless gains and scales. Not here: files, CLI.
#pragma once

#include "capture/emg.h"
#include "capture/trial.h"
#include "model/model.h"
#include "problems/static_optimization.h"
#include "solvers/solve_result.h"

#include <Eigen/Core>

#include <functional>
#include <map>
#include <string>
#include <vector>

namespace sinew {

/** What a calibration fits and `sinew solve --calibration` reuses. */
struct EmgCalibration {
  std::vector<std::string> channels;  ///< (nc) EMG channel labels
  Eigen::VectorXd gains;              ///< (nc) g_c
  ActivationDynamics dynamics;
  Eigen::VectorXd forceScale;  ///< (nm) s_i, 1 for muscles not calibrated
};

/** EMG-tracking targets (nf x nm) at times (nf): u = min(1, max(0, g e)) per channel on the EMG's
 * own samples, activation dynamics, interpolated to the times and mapped to muscles; mask (nm)
 * is 1 for muscles with EMG. Gains are matched to the trial's channels by label. InputError
 * (from calcEmgTargets) when the trial has no EMG or a time lies outside it, and naming a trial
 * channel that has no gain. */
Eigen::MatrixXd calcCalibratedEmgTargets(const Trial& trial, const Model& model,
                                         const Eigen::VectorXd& times,
                                         const EmgCalibration& calibration, Eigen::VectorXd& mask);

struct ParameterBounds {
  double lower = 0.0;
  double upper = 0.0;
};

struct CalibrationOptions {
  /** The per-frame solves: reserves and emgWeight > 0 required; the feasibility check and the
   * frame callback are not used. When its stop flag is raised the fit ends (result.interrupted). */
  StaticOptimizationRunOptions run;
  double reserveWeight = 1.0;  ///< w_r >= 0
  double priorWeight = 1e-4;   ///< w_p >= 0
  ActivationDynamics start;    ///< starting τ_act, τ_deact and the dynamics' form
  ParameterBounds gainBounds{0.2, 5.0};
  ParameterBounds tauActBounds{0.005, 0.1};  ///< s
  ParameterBounds tauDeactBounds{0.02, 0.25};
  ParameterBounds scaleBounds{0.5, 2.0};
  std::map<std::string, ParameterBounds> channelBounds;  ///< gain bounds of single channels
  std::map<std::string, ParameterBounds> muscleBounds;   ///< scale bounds of single muscles
  /** Muscles whose strength is fitted (may be empty). Gains and scales start at 1 clamped into
   * their bounds; the starting τ must lie inside theirs. */
  std::vector<std::string> scaledMuscles;
  /** bobyqa, cobyla, neldermead, sbplx, praxis, newuoa, slsqp, mma, ccsaq, lbfgs, tnewton or
   * any NLopt name; gradient-based (LD_*) ones get central differences in the scaled θ. */
  std::string algorithm = "bobyqa";
  double tolerance = 1e-4;   ///< relative, on the scaled θ and on J
  int maxEvaluations = 400;  ///< NLopt objective calls (each LD_* call costs 2n + 1 trial solves)
  /** Called after every evaluation: count so far, its J, the best J so far. */
  std::function<void(int evaluations, double objective, double best)> onEvaluation;
};

/** One fitted number. */
struct CalibrationParameter {
  std::string name;  ///< channel or muscle name, or "tau_act" / "tau_deact"
  std::string kind;  ///< "gain", "tau_act", "tau_deact" or "force_scale"
  double start = 0, value = 0, lower = 0, upper = 0;
  bool fixed = false;  ///< lower == upper
};

struct CalibrationObjective {
  double total = 0, emg = 0, reserve = 0, prior = 0;  ///< J and its unweighted parts
};

struct CalibrationResult {
  std::vector<CalibrationParameter> parameters;  ///< gains, τ_act, τ_deact, scales
  EmgCalibration calibration;                    ///< the fitted values
  CalibrationObjective before, after;            ///< at the start and at the fitted values
  Status status = Status::Failed;
  std::string message;
  std::string algorithm;  ///< as NLopt names it
  int evaluations = 0;    ///< trial solves, finite-difference ones included
  double seconds = 0.0;
  /** options.run.stop was raised: the values are the best evaluated so far, status
   * IterationLimit. */
  bool interrupted = false;
};

/** Calibrates on the frames (their tau, or inverse dynamics of q, u, udot and loads when empty)
 * against the trial's EMG. InputError on bad options (unknown channel or muscle named with the
 * nearest names, inverted or non-positive bounds, a start outside its bounds, no reserves, an EMG
 * weight of 0, nothing left free, an unknown algorithm), no EMG in the trial, frames outside the
 * EMG, or torques that are zero on every muscle-crossed coordinate. A frame that cannot be solved
 * stops the fit: status EvaluationFailure with its time in the message. */
CalibrationResult calibrateEmg(const Model& model, const Trial& trial,
                               const std::vector<StaticOptimizationFrame>& frames,
                               const CalibrationOptions& options);

}  // namespace sinew
