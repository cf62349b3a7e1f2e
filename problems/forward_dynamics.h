// forward_dynamics.h: the model's equations of motion as an ODE for solvers/ (CVODES), driven by
// a history of generalised forces. State y = [q (nq); u (nu)], ẏ = [u; M⁻¹(τ(t) − c − D u + g)].
// With couplings (model/coupling.h) only the independent coordinates are integrated freely: the
// dependent entries of y follow them (ẏ from the coupling, reduced mass matrix Jᵀ M J).
// The force law is any function of time and state (interpolated torques, muscles, feedback);
// problems/reconstruction.h builds the muscle-driven one on this.
#pragma once

#include "base/spline.h"
#include "model/dynamics.h"
#include "solvers/integrator.h"

#include <functional>
#include <stdexcept>

namespace sinew {

/** Generalised forces (nu) at time t for the state in the Workspace (after calcKinematics; the
 * law may compute more into it, e.g. muscle kinematics): feedback, muscles, sampled torques. */
using ForceLaw = std::function<Eigen::VectorXd(double t, Workspace& ws)>;
/** External loads at time t (may be empty). */
using LoadLaw = std::function<std::vector<ExternalLoad>(double t, Workspace& ws)>;

/** Adds the loads' and the force law's stiffness and damping in coordinates (nu x nu, −∂τ/∂q and
 * −∂τ/∂u) to K and D at the Workspace's state (after calcKinematics), for BDF's Newton iteration:
 * foot-ground contact is as stiff as the feedback, muscle dampers on light segments stiffer. */
using LoadTerms =
    std::function<void(double t, Workspace& ws, Eigen::MatrixXd& K, Eigen::MatrixXd& D)>;

/** Thrown by a ForceLaw to end a replay at a physical event (kept as the replay's stop reason). */
struct ReplayStop : std::runtime_error {
  ReplayStop(const std::string& why, double t, std::string coord)
      : std::runtime_error(why), time(t), coordinate(std::move(coord)) {}
  double time;
  std::string coordinate;
};

/** Acceleration-level tracking gains the force law applies (τ_fb = M (k_p e + k_d ė)); the
 * Jacobian includes them, or BDF's Newton iteration would stall on stiff feedback. 1/s², 1/s. */
struct TrackingGains {
  double kp = 0.0, kd = 0.0;
};

class ModelDynamics : public MechanicalSystem {
 public:
  ModelDynamics(const Model& model, ForceLaw forces, LoadLaw loads = {}, TrackingGains gains = {},
                LoadTerms loadTerms = {});
  int size() const override { return 2 * m_model.nq(); }
  bool rhs(double t, const Eigen::Ref<const Eigen::VectorXd>& y,
           Eigen::Ref<Eigen::VectorXd> ydot) override;
  /** M, and K, D from the joint springs and dampers, the tracking gains (M k_p, M k_d) and the
   * loads' terms: the stiff part of the system (light segments on springs, feedback, contact). */
  bool newtonTerms(double t, const Eigen::Ref<const Eigen::VectorXd>& y, Eigen::MatrixXd& M,
                   Eigen::MatrixXd& K, Eigen::MatrixXd& D) override;
  /** The first coordinate whose position, speed, force or acceleration was not finite in an
   * evaluation (CVODES rejects such steps, so they only show in its failure), with the time; −1 if
   * none. */
  int firstNonFiniteCoordinate() const { return m_nonFinite; }
  double firstNonFiniteTime() const { return m_nonFiniteTime; }

 private:
  bool recordNonFinite(double t, const Eigen::Ref<const Eigen::VectorXd>& v);
  const Model& m_model;
  Workspace m_ws;
  ForceLaw m_forces;
  LoadLaw m_loads;
  TrackingGains m_gains;
  LoadTerms m_loadTerms;
  int m_nonFinite = -1;
  double m_nonFiniteTime = 0.0;
};

/** Every column of a sampled signal through a natural spline, constant outside the samples: cubic
 * (C²) or quintic (C⁴). Continuity matters here: piecewise-linear forcing would make CVODES cut its
 * step at every sample, and a C² forcing's third derivative still jumps at every sample, which BDF
 * at orders 3-5 meets in its error test (the replay's accelerations inherit the jumps); the
 * natural quintic spline (S''' = S'''' = 0 at both ends; de Boor, "A Practical Guide to Splines",
 * the odd-degree natural splines of ch. XIV) keeps the derivatives continuous to the fourth.
 * time (ns) strictly increasing, values (ns x columns); one sample gives a constant.
 * The columns share their knots, so an evaluation finds the interval once and reads contiguous
 * columns of knot data (the replay evaluates hundreds of columns per right-hand side; one
 * CubicSpline per column searched the knots once per column). */
class SplineTable {
 public:
  enum class Continuity { C2, C4 };
  SplineTable() = default;
  SplineTable(const Eigen::VectorXd& time, const Eigen::MatrixXd& values,
              Continuity continuity = Continuity::C2);
  Eigen::VectorXd operator()(double t) const;
  bool empty() const { return m_values.size() == 0; }

 private:
  Continuity m_continuity = Continuity::C2;
  Eigen::VectorXd m_time;    // (ns) knots
  Eigen::MatrixXd m_values;  // (columns x ns): column k holds the samples at m_time[k]
  Eigen::MatrixXd m_first;   // (columns x ns) C4 only: the splines' first derivatives at the knots
  Eigen::MatrixXd m_second;  // (columns x ns) the splines' second derivatives at the knots
};

/** Sampled generalised forces (time (ns), values (ns x nu)) through a SplineTable. */
ForceLaw interpolatedForces(const Eigen::VectorXd& time, const Eigen::MatrixXd& values);

struct ReplayResult {
  Eigen::VectorXd time;  // (nt) output times reached
  Eigen::MatrixXd q, u;  // (nt x nq) at those times
  IntegratorStats stats;
  bool ok = true;
  std::string message;         // why the run stopped early, with the time
  double stopTime = 0.0;       // when !ok
  std::string stopCoordinate;  // when a ReplayStop named one
};

/** Integrates from (q0, u0) at outputTimes[0] and records q, u at every output time reached; a
 * CVODES failure or a ReplayStop ends the run early with ok = false and the reason. */
ReplayResult replay(const Model& model, ForceLaw forces, const Eigen::VectorXd& q0,
                    const Eigen::VectorXd& u0, const Eigen::VectorXd& outputTimes,
                    const IntegratorOptions& options, LoadLaw loads = {}, TrackingGains gains = {},
                    LoadTerms loadTerms = {});

}  // namespace sinew
