// reconstruction.h: replay a muscle-force solution through the forward dynamics and compare the
// motion with the capture (the paper's figs. 8-9, for any model and any solution).
// Generalised forces at time t and state (q, u):
//   τ = R(q)ᵀ F + r(t) + M(q) [k_p (q_ref(t) − q) + k_d (u_ref(t) − u)]
// with F the muscle tensions, either interpolated from the solution or recomputed from its
// activations at the reconstructed state (F = a∘A(q, u) + P(q, u), so the springs and dampers react
// to the motion), r the solution's reserves, and the optional feedback applied through the reserve
// actuators (as computed muscle control does). External loads are interpolated from the trial, or
// (options.contact) replaced by compliant foot-ground contact (model/ground_contact.h) whose
// floor is fitted so it carries the trial's loads at the first frame: with loads prescribed at
// fixed centres of pressure a standing body has nothing holding its feet to the floor.
// Stops, keeping everything integrated so far, when a coordinate leaves its range, the state is
// not finite, or CVODES fails. Units SI; angles in the results are degrees where named _deg.
#pragma once

#include "model/ground_contact.h"
#include "problems/forward_dynamics.h"
#include "problems/muscle_force.h"
#include "problems/static_optimization.h"

namespace sinew {

/** What the solution and the capture give, sampled at common times. */
struct ReconstructionInput {
  Eigen::VectorXd time;                          // (nt)
  Eigen::MatrixXd forces;                        // (nt x nm) muscle tensions, N
  Eigen::MatrixXd activations;                   // (nt x nm), used when forces are recomputed
  Eigen::MatrixXd reserves;                      // (nt x nu) generalised reserve forces, or empty
  Eigen::MatrixXd qRef, uRef;                    // (nt x nq) the captured motion
  std::vector<std::vector<ExternalLoad>> loads;  // (nt) per frame, or empty
};

struct ReconstructionOptions {
  bool recomputeForces = false;  // from activations at the reconstructed state
  MuscleModel muscleModel = MuscleModel::Linear;
  double kp = 0.0, kd = 0.0;  // feedback gains, acceleration level: 1/s², 1/s
  bool contact = false;       // foot-ground contact instead of the trial's loads
  ContactParameters contactParameters;
  double exceedDeg = 5.0;  // threshold for time_to_exceed
  bool stopOutsideRange = true;
  IntegratorOptions integrator;
  /** When set and it becomes true (a SIGINT, app/interrupt.h), the replay ends at the next
   * evaluation, as at an event: the times reached are kept, stopReason "interrupted". */
  const std::atomic<bool>* stop = nullptr;
  void validate() const;
};

struct ReconstructionResult {
  ReplayResult replay;                 // q, u at the input times reached
  Eigen::VectorXd rmsError, maxError;  // (nq) rad or m, against qRef over the times reached
  double overallRmsErrorDeg = 0.0;     // over all rotational coordinates
  double timeToExceed = -1.0;          // first time a rotational error passes exceedDeg, or −1
  Eigen::VectorXd feedbackShare;       // (nu) ∫|τ_feedback| / ∫|τ_total| over the run
  std::string stopReason;              // empty when the whole trial was integrated
  double stopTime = 0.0;
  std::string stopCoordinate;   // the coordinate that left its range, if that was why
  GroundContactFit contactFit;  // when options.contact
};

/** Adds the muscles' stiffness and damping at activations a (nm) to K and D (nu x nu, −∂τ/∂q and
 * −∂τ/∂u of τ = R(q)ᵀ F, F = a∘A(l, l̇) + P(l, l̇)): Σ_i (∂F_i/∂l_i) r_i r_iᵀ and
 * Σ_i (∂F_i/∂l̇_i) r_i r_iᵀ, with r_i muscle i's moment arms. D is exact; K leaves out F ∂r/∂q (the
 * moment arms' curvature), which is slow next to the dampers on light segments. For BDF's Newton
 * matrix when forces are recomputed: without the dampers in it the muscles' fast modes (a finger's
 * r² b / I is thousands per second) cut the step to what the Newton iteration on them tolerates.
 * The slopes are central differences in each muscle's length and speed (any muscle model; each
 * muscle's force depends on its own length and speed only, so one pass perturbs all). Reads and
 * restores ws.muscleLength and ws.muscleSpeed; needs calcMuscleKinematics. */
void addMuscleForceTerms(const Model& model, Workspace& ws, MuscleModel muscleModel,
                         const Eigen::VectorXd& a, Eigen::MatrixXd& K, Eigen::MatrixXd& D);

/** The trial's loads between frames: each run of consecutive frames carrying the same loads
 * (segments and frames) through a C⁴ SplineTable of their forces, points and torques, like the
 * other inputs (linear interpolation kinked every frame, and BDF's error test failed at most of
 * them), and across a change of loads the nearer frame (a load that appears or vanishes has no
 * values to interpolate on the other side). A run of one frame is that frame's constant. Outside
 * the samples, the first or last frame. A load in a body frame is re-expressed at the replayed
 * pose (model/dynamics.cpp). InputError unless there is one frame of loads per time (nt >= 1). */
class SampledLoads {
 public:
  SampledLoads(Eigen::VectorXd time, std::vector<std::vector<ExternalLoad>> loads);
  std::vector<ExternalLoad> operator()(double t) const;

 private:
  Eigen::VectorXd m_time;                          // (nt)
  std::vector<std::vector<ExternalLoad>> m_loads;  // (nt) per frame
  std::vector<size_t> m_run;                       // (nt) each frame's run, an index into m_tables
  std::vector<SplineTable> m_tables;  // per run: (frames x 9 per load) force, point, torque
};

/** The input for replaying a static-optimisation solution of a trial: its frames' forces,
 * activations and reserves (summed per coordinate) against the kinematics and loads it was solved
 * for. InputError naming the frame when the counts or times differ or a frame has no finite
 * solution. */
ReconstructionInput makeReconstructionInput(const Model& model, const TrialKinematics& kinematics,
                                            const StaticOptimizationTrialResult& solution);

/** Integrates from the captured initial state (qRef, uRef at time[0]). InputError on bad sizes. */
ReconstructionResult reconstruct(const Model& model, const ReconstructionInput& input,
                                 const ReconstructionOptions& options);

}  // namespace sinew
