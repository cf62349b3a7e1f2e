// live.h: muscle-driven forward dynamics of the whole body in real time, for the viewer's live
// mode. At the control rate (default 100 Hz) a posture controller asks for the accelerations
//   q̈_des = s k_p (q_ref − q) − √s k_d q̇        (PD about a reference posture; s the stiffness
//                                                  slider; on the root too when standing)
// inverse dynamics turns them into generalised forces (with the floor's contact loads when
// standing; the push is a disturbance the controller does not know), and the static-optimisation
// fast path (problems/static_optimization.h, BoxQp) shares them among the muscles; the
// co-contraction slider is its EMG-tracking term with every muscle's target at that level, so the
// same torques come from more activation. Over the next control period the activations ramp to
// the new values (a first-order hold) and CVODES (BDF, problems/forward_dynamics.h) integrates with
// the muscles' tensions recomputed at the simulated state, F = a∘F_max + k (l − l_rest)⁺ + b l̇ (the
// paper's linear muscle: springs and dampers react to the motion at once), the reserves and root
// residuals the solution asked for, the cursor's spring on the pushed segment and, when standing,
// Hunt-Crossley foot contact (model/ground_contact.h) fitted to carry the body at the start.
// "Pelvis fixed" holds the root with its residuals plus a stiff spring-damper that removes the
// drift between control steps. Everything that is not a muscle is reported as non-muscle help: the
// reserves' share of the joint torques, and the root's residuals plus the pelvis support as a force
// and a moment (with the pelvis fixed that force carries the body's weight). SI units.
#pragma once

#include "model/ground_contact.h"
#include "problems/forward_dynamics.h"
#include "problems/static_optimization.h"

#include <Eigen/Core>

#include <chrono>
#include <memory>
#include <string>
#include <vector>

namespace sinew {

struct LiveOptions {
  double controlRate = 100.0;    ///< Hz, >= 100
  double kp = 400.0;             ///< 1/s², posture stiffness at slider 1
  double kd = 40.0;              ///< 1/s
  double pushStiffness = 800.0;  ///< N/m, the cursor's spring
  double pushDamping = 20.0;     ///< N·s/m
  double maxPushForce = 300.0;   ///< N, the spring's force is capped there
  bool standing = false;         ///< else the pelvis is fixed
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
  /** s > 0 multiplying the posture stiffness. */
  void setStiffness(double scale);
  /** Co-contraction level in [0, 1] (the EMG-tracking target of every muscle). */
  void setCoContraction(double level);

  /** Integrates `seconds` of simulated time in control steps; returns false (and resets) when
   * the integration fails, with the reason in lastError(). */
  bool advance(double seconds);

  double time() const { return m_t; }
  bool standing() const { return m_standing; }
  double stiffness() const { return m_stiffness; }
  double coContraction() const { return m_coContraction; }
  const Eigen::VectorXd& q() const { return m_q; }
  const Eigen::VectorXd& u() const { return m_u; }
  const Eigen::VectorXd& qRef() const { return m_qRef; }
  const Eigen::VectorXd& activations() const { return m_a; }
  /** Muscle tensions (nm) at the last control step, N. */
  const Eigen::VectorXd& forces() const { return m_forces; }
  /** Contact loads and the push (ground frame) at the last control step, for drawing. */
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
  Eigen::VectorXd muscleTorques(const Workspace& ws, const Eigen::VectorXd& F) const;
  Eigen::VectorXd supportTorques(const Workspace& ws) const;
  /** Adds the muscles' passive stiffness Rᵀ k R and damping Rᵀ b R (nu x nu) at ws. */
  void addMuscleTerms(Workspace& ws, Eigen::MatrixXd& K, Eigen::MatrixXd& D) const;
  std::vector<ExternalLoad> currentLoads(Workspace& ws, bool withPush) const;

  const Model& m_model;
  LiveOptions m_options;
  Eigen::VectorXd m_qRef, m_q, m_u;
  double m_t = 0.0;
  bool m_standing = false;
  double m_stiffness = 1.0, m_coContraction = 0.0;
  Push m_push;
  GroundContact m_contact;
  std::vector<int> m_root;  // root coordinates
  // controller
  Workspace m_ws;
  std::unique_ptr<StaticOptimizationProblem> m_so;
  BoxQp m_qp;
  BoxQpSolver m_qpSolver;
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
