// optimal_control_trial.h: the optimal-control driver for a trial: collocation points from a
// trial's kinematics (the frames `sinew solve` uses; points between frames by cubic Hermite
// interpolation of q and u from their derivatives, u̇ and loads linearly), inverse dynamics and
// moment arms at every point, the torque rows and reserves of static optimisation's problem
// (problems/static_optimization.h: the same rows, root residuals, reserves, coupled-coordinate
// reduction), muscles as DeGrooteFregly2016 (model/degroote_fregly.h), the initial guess from
// static optimisation with the same curves and rigid tendons, and the Ipopt solve of
// problems/optimal_control.h. Results per point: states, controls, tendon and fibre states,
// reserves, residuals, and which coordinates and times the solution leaves unmatched.
// Not here: file output and the command line (app/optimal_control_command.cpp).
#pragma once

#include "capture/trial_kinematics.h"
#include "problems/optimal_control.h"
#include "problems/static_optimization.h"
#include "solvers/optimizer.h"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace sinew {

/** Which tendons are compliant: as the model says (an .osim muscle's ignore_tendon_compliance;
 * a YAML muscle when it has a tendon slack length), or all rigid or all compliant. */
enum class TendonCompliance { AsModel, Rigid, Compliant };
/** "model", "rigid" or "compliant"; InputError otherwise. */
TendonCompliance parseTendonCompliance(const std::string& name);

struct OptimalControlRunOptions {
  double meshInterval = 0.01;  ///< s, the mesh interval asked for (the trial is split evenly)
  TranscriptionScheme scheme = TranscriptionScheme::Trapezoidal;
  TendonCompliance tendon = TendonCompliance::AsModel;
  bool passiveFiberForces = true;
  double fiberDamping = 0.01;  ///< β of every muscle
  SmoothActivationDynamics activation;
  double tendonForceRateWeight = 0.01;  ///< w_d
  bool initialActivationFromExcitation = false;
  bool eliminateReserves = true;  ///< OptimalControlOptions::eliminateReserves
  /** Ipopt gets the convexified Hessian (HessianMode::ConvexBlocks) until its barrier parameter
   * μ first falls below this, the exact one from the iteration after: the convexified steps go
   * far without perturbing the Hessian, the exact ones converge fast near the optimum (walking
   * trial: 56 iterations, where exact throughout takes 170 to 200; results/bench/
   * optimal_control_profile.md). +inf: exact throughout (also whenever Ipopt's derivative
   * checker runs); 0: convexified throughout (linear convergence, for comparisons only). */
  double convexHessianUntilBarrier = 1e-6;
  /** Rows, reserves (strengths, bounds, weight W as w_r), activation bounds, EMG weight and mask,
   * as `sinew solve`'s problem; its muscle model is ignored (DeGrooteFregly2016 here). */
  StaticOptimizationOptions problem;
  SolveOptions solve;                ///< Ipopt tolerance, iteration limit, onIteration
  double unmatchedTolerance = 1e-3;  ///< N·m or N: a row residual above this is reported
};

/** The collocation times: n = max(1, round(T / meshInterval)) even intervals over the frames'
 * time span T (and their midpoints for Hermite-Simpson). Throws InputError when meshInterval is
 * not positive or longer than the trial. */
Eigen::VectorXd calcCollocationTimes(const TrialKinematics& kinematics, double meshInterval,
                                     TranscriptionScheme scheme);

/** A coordinate whose torque the solution leaves unmatched beyond unmatchedTolerance. */
struct UnmatchedCoordinate {
  int coordinate = -1;
  std::vector<double> times;  ///< s, the points where it is unmatched
  double worst = 0.0;         ///< largest |residual|, N·m or N
};

struct OptimalControlTrialResult {
  SolveResult solve;             ///< status, iterations, message, x, max constraint violation
  double solveSeconds = 0.0;     ///< Ipopt alone, wall clock
  double solveCpuSeconds = 0.0;  ///< Ipopt alone, this process's CPU time (one thread)
  double setupSeconds = 0.0;     ///< kinematics at the points, inverse dynamics, initial guess
  OptimalControlObjective objective;
  int meshIntervals = 0;
  Eigen::VectorXd time;                        ///< (points) s
  Eigen::MatrixXd activation, excitation;      ///< (points x nm)
  Eigen::MatrixXd tendonForce;                 ///< (points x nm) N
  Eigen::MatrixXd normTendonForce;             ///< (points x nm) F_T / F_max
  Eigen::MatrixXd fiberLength, fiberVelocity;  ///< (points x nm) m, m/s
  /** (points x (reserves + body actuators)) s_k c_k, N·m or N: the reserves on
   * reserveCoordinates, then the options' body actuators in order (optimal force x control). */
  Eigen::MatrixXd reserves;
  Eigen::MatrixXd tau;               ///< (points x nu) reduced inverse-dynamics torques
  Eigen::MatrixXd staticActivation;  ///< (points x nm) the static-optimisation guess
  std::vector<int> rowCoordinates, reserveCoordinates, unactuatedCoordinates;
  std::vector<char> compliant;          ///< (nm)
  double maxTorqueResidual = 0.0;       ///< N·m or N, over rows and points
  double maxEquilibriumResidual = 0.0;  ///< over compliant muscles and points
  double maxUnactuatedTorque = 0.0;     ///< N·m or N on coordinates nothing acts on
  std::vector<UnmatchedCoordinate> unmatched;
  /** Muscles whose fibre, with passive fibre forces on, is stretched beyond
   * kOverstretchedFiberLength optimal lengths at some point even with a rigid tendon (the longest
   * a compliant one leaves it): an implausible path or tendon slack length, where the passive
   * curve makes the muscle's force meaningless. One line each, naming the muscle and the worst
   * point. */
  std::vector<std::string> warnings;
};

/** Normalised fibre length beyond which solveOptimalControl warns (f_PE ≈ 1.9 F_max there). */
constexpr double kOverstretchedFiberLength = 1.7;

/** Which muscles get a compliant tendon; InputError naming the muscle and where it is defined
 * when one must be compliant but has no tendon slack length. */
std::vector<char> selectCompliantTendons(const Model& model, TendonCompliance tendon);

/** Solves the trial. emgTargets (points x nm, at calcCollocationTimes) is needed when the EMG
 * weight is > 0. Throws InputError on bad options or input (naming the point time); numerical
 * outcomes are in result.solve.status. */
OptimalControlTrialResult solveOptimalControl(const Model& model, const TrialKinematics& kinematics,
                                              const OptimalControlRunOptions& options,
                                              const Eigen::MatrixXd& emgTargets = {});

}  // namespace sinew
