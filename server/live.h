// live.h: muscle-driven forward dynamics of the whole body in real time, for the viewer's live
// mode. At the control rate (default 100 Hz) a posture controller asks for the accelerations
//   q̈_des = k_p (q_ref − q) − k_d q̇        (PD about a reference posture; on the root too when
//                                            standing)
// inverse dynamics turns them into generalised forces (with the floor's contact loads when
// standing; the push and self-contact are disturbances the controller does not know), and the
// static-optimisation fast path (problems/static_optimization.h, BoxQp) shares them among the
// muscles at least effort. The stiffness slider s asks for more: with s > 1 the impedance problem
// of `sinew impedance` (problems/joint_impedance.h, least-squares targets, the fast path) is
// solved at every control step for the same torques with the targets
//   K_q,jj = K_q,jj(least effort) + (s − 1) k_p M_jj(q_ref)    on every joint muscles cross,
// i.e. the muscles co-contract until their own stiffness adds s − 1 times the controller's
// (k_p M). That stiffness acts in the integration: the active tension has the short-range
// stiffness the impedance problem assumes (γ a A / l_opt, γ = 23.4), about the muscle lengths of
// the reference posture, F_active = a A (1 + γ (l − l_ref) / l_opt) within [0, 2 a A]; the
// controller plans with a A, so a deflection is resisted by k_p M plus the muscles' K_q and a
// stiffer setting gives way less to the same push, while at rest (l = l_ref) the torques are the
// same. Over the next control period the activations ramp to the new values (a first-order hold)
// and CVODES (BDF, problems/forward_dynamics.h) integrates with the muscles' tensions recomputed
// at the simulated state, F = F_active + k (l − l_rest)⁺ + b l̇ (the paper's linear muscle:
// springs and dampers react to the motion at once), the reserves and root residuals the solution
// asked for, the cursor's spring on the pushed segment, self-collision between segments
// (model/self_collision.h; the pairs overlapping at the model's default or the reference posture
// excluded) and, when standing, Hunt-Crossley foot contact (model/ground_contact.h) fitted to
// carry the body at the start. "Pelvis fixed" holds the root with its residuals plus a stiff
// spring-damper that removes the drift between control steps. Everything that is not a muscle is
// reported as non-muscle help: the reserves' share of the joint torques, and the root's residuals
// plus the pelvis support as a force and a moment (with the pelvis fixed that force carries the
// body's weight). SI units.
#pragma once

#include "model/ground_contact.h"
#include "model/self_collision.h"
#include "problems/forward_dynamics.h"
#include "problems/joint_impedance.h"
#include "problems/static_optimization.h"

#include <Eigen/Core>

#include <chrono>
#include <memory>
#include <string>
#include <vector>

namespace sinew {

struct LiveOptions {
  double controlRate = 100.0;    ///< Hz, >= 100
  double kp = 400.0;             ///< 1/s², the posture controller's stiffness
  double kd = 40.0;              ///< 1/s
  double pushStiffness = 800.0;  ///< N/m, the cursor's spring
  double pushDamping = 20.0;     ///< N·s/m
  double maxPushForce = 300.0;   ///< N, the spring's force is capped there
  bool standing = false;         ///< else the pelvis is fixed
  bool selfCollision = true;     ///< contact between segments
  SelfCollisionParameters collision;
  /** Weight of the stiffness targets' least squares (`sinew impedance --weight`'s default). */
  double stiffnessWeight = 100.0;
  IntegratorOptions integrator;  ///< defaults: BDF, rtol 1e-4, atol 1e-6
  LiveOptions();
  /** InputError on a control rate below 100 Hz, negative gains or bad integrator options. */
  void validate() const;
};

/** The cursor's spring: a point on a segment pulled towards a target in ground. */
struct Push {
  int segment = -1;
  Eigen::Vector3d p_B = Eigen::Vector3d::Zero();
  Eigen::Vector3d target = Eigen::Vector3d::Zero();
};

class LiveSimulation {
 public:
  /** qRef (nq) is the posture to hold and the starting pose. InputError on bad options, a qRef of
   * the wrong size, or standing on a model without contact points. */
  LiveSimulation(const Model& model, const Eigen::VectorXd& qRef, const LiveOptions& options);
  ~LiveSimulation();

  /** Starts again from the reference posture at rest (pelvis fixed or standing). */
  void reset(const Eigen::VectorXd& qRef, bool standing);
  void setPush(const Push& push);
  void clearPush();
  /** The stiffness setting s in [1, 10] (file comment): 1 is least effort. */
  void setStiffness(double scale);

  /** Integrates `seconds` of simulated time in control steps; returns false (and resets) when
   * the integration fails, with the reason in lastError(). */
  bool advance(double seconds);

  double time() const { return m_t; }
  bool standing() const { return m_standing; }
  double stiffness() const { return m_stiffness; }
  /** Σ achieved / Σ target muscle stiffness K_q,jj over the targets at the last control step
   * (1 when s = 1). */
  double stiffnessReached() const { return m_stiffnessReached; }
  /** Joints with a stiffness target (non-root, independent, crossed by a muscle). */
  const std::vector<int>& stiffnessCoordinates() const { return m_targetCoordinates; }
  /** The muscles' own K_q,jj (N·m/rad or N/m) at the last control step with s > 1 (zero
   * before), per stiffness coordinate. */
  const Eigen::VectorXd& muscleStiffness() const { return m_muscleStiffness; }
  /** Segment contacts at the last control step. */
  const std::vector<SelfContact>& selfContacts() const { return m_selfContacts; }
  const SelfCollision* selfCollision() const { return m_collision.get(); }
  const Eigen::VectorXd& q() const { return m_q; }
  const Eigen::VectorXd& u() const { return m_u; }
  const Eigen::VectorXd& qRef() const { return m_qRef; }
  const Eigen::VectorXd& activations() const { return m_a; }
  /** Muscle tensions (nm) at the last control step, N. */
  const Eigen::VectorXd& forces() const { return m_forces; }
  /** Contact loads (floor and self-contact) and the push (ground frame) at the last control
   * step, for drawing. */
  const std::vector<ExternalLoad>& loads() const { return m_loads; }
  /** Muscles whose tension opposes the push's generalised force (empty without a push). */
  const std::vector<int>& resisting() const { return m_resisting; }
  bool pushing() const { return m_push.segment >= 0; }
  /** Σ|reserve torque| / Σ|reserve and muscle torque| over the joints (root excluded), at the
   * last control step. */
  double helpShare() const { return m_helpShare; }
  /** Root residual force (N) and moment (N·m) magnitudes at the last control step. */
  double helpForce() const { return m_helpForce; }
  double helpMoment() const { return m_helpMoment; }
  /** Simulated seconds per second of computing, over the last advance() calls. */
  double realTimeFactor() const { return m_rtf; }
  const std::string& lastError() const { return m_error; }
  /** CVODES' counters since the last reset. */
  IntegratorStats integratorStats() const { return m_integrator->stats(); }

 private:
  void control();
  /** The ramped activations (nm) at time t of the current control period. */
  Eigen::VectorXd activationsAt(double t) const;
  /** The active tension per unit activation with the short-range stiffness (nm), at ws. */
  Eigen::VectorXd activeWithStiffness(const Workspace& ws, const Eigen::VectorXd& active) const;
  Eigen::VectorXd muscleTorques(const Workspace& ws, const Eigen::VectorXd& F) const;
  Eigen::VectorXd supportTorques(const Workspace& ws) const;
  /** Adds the muscles' stiffness Rᵀ k R (passive and short-range at activations a) and damping
   * Rᵀ b R (nu x nu) at ws. */
  void addMuscleTerms(Workspace& ws, const Eigen::VectorXd& a, Eigen::MatrixXd& K,
                      Eigen::MatrixXd& D) const;
  /** Floor contact, and with `disturbances` the push and self-contact (contacts, when given,
   * receives the latter). */
  std::vector<ExternalLoad> currentLoads(Workspace& ws, bool disturbances,
                                         std::vector<SelfContact>* contacts = nullptr) const;
  /** The stiffness targets' coordinates and k_p M_jj at the reference posture. */
  void setUpStiffnessTargets();

  const Model& m_model;
  LiveOptions m_options;
  Eigen::VectorXd m_qRef, m_q, m_u;
  double m_t = 0.0;
  bool m_standing = false;
  double m_stiffness = 1.0;
  Push m_push;
  GroundContact m_contact;
  std::unique_ptr<SelfCollision> m_collision;
  std::vector<SelfContact> m_selfContacts;
  Eigen::VectorXd m_lengthRef;  // (nm) muscle lengths at the reference posture
  std::vector<int> m_root;      // root coordinates
  // controller
  Workspace m_ws;
  std::unique_ptr<StaticOptimizationProblem> m_so;
  BoxQp m_qp;
  BoxQpSolver m_qpSolver;
  // the impedance problem (s > 1)
  JointStiffness m_jointStiffness;
  std::vector<int> m_targetCoordinates;
  Eigen::VectorXd m_controllerStiffness;          // (targets) k_p M_jj at q_ref
  Eigen::VectorXd m_muscleStiffness;              // (targets) achieved K_q,jj
  std::unique_ptr<ImpedanceProblem> m_impedance;  // on *m_so, made with it
  BoxQp m_targetQp;
  BoxQpSolver m_targetSolver;
  double m_stiffnessReached = 1.0;
  Eigen::VectorXd m_a, m_forces, m_reserveTau;  // (nm), (nm), (nu) of the last control step
  Eigen::VectorXd m_aFrom, m_reserveFrom;       // of the one before: ramped from, over a period
  double m_tControl = 0.0;                      // time of the last control step
  std::vector<ExternalLoad> m_loads;
  std::vector<int> m_resisting;
  double m_helpShare = 0.0, m_helpForce = 0.0, m_helpMoment = 0.0;
  // dynamics
  Eigen::VectorXd m_active, m_passive;  // scratch of the force law
  std::unique_ptr<ModelDynamics> m_dynamics;
  std::unique_ptr<CvodesIntegrator> m_integrator;
  Eigen::VectorXd m_y;
  double m_rtf = 0.0;
  std::string m_error;
};

}  // namespace sinew
