// optimal_control.h: the muscle-redundancy problem over a whole trial as one NLP, by direct
// collocation (De Groote et al. 2016, Ann Biomed Eng 44:2922; the problem MocoInverse solves).
// Kinematics are prescribed, so each collocation point p carries fixed path lengths and speeds
// l_mt, l̇_mt (nm), the torque rows' coefficients and the torques τ to match (from static
// optimisation's structure: the same rows, reserves and coupled-coordinate reduction).
// Variables, point by point: x_p = [a (nm); F̃_T (nc); e (nm); dF̃_T/dt (nc); c (kept reserves)]:
// activations, normalised tendon forces of the nc compliant muscles (states), excitations, tendon
// force rates (controls) and reserve controls (reserve force s_k c_k). A free reserve alone on
// its row is eliminated by that row (OptimalControlOptions::eliminateReserves) when that makes
// the KKT system no larger: its cost w_r (τ − Σ r F_T)²/s² then couples the row's muscles in the
// Hessian, and the row is no constraint.
// Constraints: at every point the implicit tendon equilibrium F̃_T − cos α (a f_L f_V + f_PE + β ṽ)
// = 0 of each compliant muscle and the torque rows Σ r F_T + Σ s c = τ (F_T = F_max F̃_T, or
// a A + P for a rigid tendon: linear in x); per mesh interval the defects, over h so they are
// rates of O(1) like the other rows, of ȧ = f(a, e)
// (model/degroote_fregly.h) and of the tendon force F̃_T' = dF̃_T/dt, trapezoidal or
// Hermite-Simpson (midpoints are points of their own: node 2k, midpoint 2k+1, node 2k+2);
// optionally a(t0) = e(t0). Cost ∫ Σe² + W_e Σ m (a − e_emg)² + w_r Σc² + w_d Σ(dF̃_T/dt)² dt by
// the scheme's quadrature. Exact sparse Jacobian and Hessian of the Lagrangian: each muscle's
// dynamics touch only its own variables, so the Hessian is a 4x4 (compliant) or 2x2 (rigid) block
// per muscle and point plus the kept reserves' diagonal and, per eliminated reserve, a block over
// its row's muscles. Not here: kinematics, the initial guess and
// the trial driver (problems/optimal_control_trial.h).
#pragma once

#include "model/degroote_fregly.h"
#include "solvers/problem.h"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace sinew {

enum class TranscriptionScheme { Trapezoidal, HermiteSimpson };
const char* toString(TranscriptionScheme scheme);
/** "trapezoidal" or "hermite-simpson"; InputError otherwise. */
TranscriptionScheme parseTranscriptionScheme(const std::string& name);

/** The torque rows' sparsity, the same at every point: entry e puts coefficient value_e (per
 * point) on column cols[e] of row rows[e], cols < nm a muscle's tendon force in F_max units, the
 * others reserve k = cols − nm. */
struct TorqueRows {
  int numRows = 0;
  std::vector<int> rows, cols;
};

/** The prescribed data at one collocation point. */
struct CollocationPoint {
  double time = 0.0;
  Eigen::VectorXd pathLength, pathSpeed;  ///< (nm) m, m/s
  Eigen::VectorXd torqueCoefficients;     ///< (TorqueRows entries) r F_max, or s_k (f' s_k)
  Eigen::VectorXd target;                 ///< (rows) τ to match, N·m or N
  Eigen::VectorXd emgTarget;              ///< (nm) when the EMG term is on, else empty
};

struct OptimalControlOptions {
  TranscriptionScheme scheme = TranscriptionScheme::Trapezoidal;
  SmoothActivationDynamics activation;
  std::vector<DeGrooteFreglyMuscle> muscles;     ///< (nm)
  std::vector<char> compliant;                   ///< (nm) 1: implicit compliant tendon
  Eigen::VectorXd minActivation, maxActivation;  ///< (nm) bounds of a and e
  Eigen::VectorXd reserveMin, reserveMax;        ///< (nres) bounds of c (±inf: free)
  double reserveWeight = 1.0;                    ///< w_r
  double tendonForceRateWeight = 0.01;           ///< w_d
  double emgWeight = 0.0;                        ///< W_e (0: off)
  Eigen::VectorXd emgMask;                       ///< (nm) m_i, or empty for all
  bool initialActivationFromExcitation = false;  ///< a(t0) = e(t0), as MocoInverse
  double maxNormTendonForce = 5.0;               ///< F̃_T in [0, this]
  double maxNormTendonForceRate = 100.0;         ///< |dF̃_T/dt| <= this, 1/s
  /** A reserve with no bounds that is its torque row's only reserve and acts on no other row is
   * defined by that row, c = (τ − Σ r F_T)/s, instead of being a variable with the row as a
   * constraint, when the Hessian entries its cost adds over pairs of the row's muscles are no
   * more than the row's Jacobian entries and the reserve's diagonal it removes (rows with the
   * fewest muscles first): the same optimum from a smaller KKT system. */
  bool eliminateReserves = true;
  /** Throws InputError on sizes or values out of range. */
  void validate(int numReserves) const;
};

/** The objective's parts at x, each already integrated over time. */
struct OptimalControlObjective {
  double excitation = 0.0, reserves = 0.0, tendonForceRate = 0.0, emg = 0.0;
  double total() const { return excitation + reserves + tendonForceRate + emg; }
};

/** What OptimalControlProblem's hessianValues gives. Every term of the Lagrangian outside the
 * muscles' blocks (each muscle's variables at one point) is convex: the costs are squares and the
 * torque rows and tendon-force defects are linear. The blocks carry the curvature of the
 * activation dynamics (the tanh switch between τ_a and τ_d: about 10³ near the activation floor)
 * and of the tendon equilibrium, weighted by multipliers of either sign, so the exact Hessian is
 * indefinite at most iterates and Ipopt adds δI to the whole of it, refactorising, at nearly every
 * iteration: its steps are then short and many. */
enum class HessianMode {
  Exact,
  /** Each muscle's block at each point projected on the positive semidefinite matrices (its
   * negative eigenvalues set to 0): the KKT matrix then has the inertia Ipopt wants without δI,
   * for a step that is exact wherever the curvature is convex. Not the Lagrangian's Hessian:
   * Newton then converges only linearly, so a solve ends with Exact. The problem, its
   * optimality conditions and Ipopt's test of them are the same in both; the path, and so
   * which of this nonconvex problem's neighbouring local optima it ends in, may differ. */
  ConvexBlocks
};

class OptimalControlProblem : public Problem {
 public:
  /** points in increasing time (trapezoidal: every point a mesh node; Hermite-Simpson: an odd
   * number, midpoints at odd indices). Throws InputError on sizes, fewer than two mesh nodes or
   * non-increasing times. */
  OptimalControlProblem(const OptimalControlOptions& options, const TorqueRows& torqueRows,
                        std::vector<CollocationPoint> points);

  const OptimalControlOptions& options() const { return m_options; }
  /** Exact (the default) or ConvexBlocks, for the hessianValues calls that follow. */
  void setHessianMode(HessianMode mode) { m_hessianMode = mode; }
  HessianMode hessianMode() const { return m_hessianMode; }
  int numPoints() const { return static_cast<int>(m_points.size()); }
  int numMuscles() const { return m_nm; }
  int numCompliant() const { return m_nc; }
  int numReserves() const { return m_nres; }
  const std::vector<CollocationPoint>& points() const { return m_points; }
  const TorqueRows& torqueRows() const { return m_torque; }
  /** Quadrature weight of each point (numPoints), s. */
  const Eigen::VectorXd& quadratureWeights() const { return m_weights; }

  // variable indices
  int activation(int p, int i) const { return p * m_nv + i; }
  /** -1 for a rigid-tendon muscle. */
  int tendonForce(int p, int i) const {
    return m_compliantIndex[i] < 0 ? -1 : p * m_nv + m_nm + m_compliantIndex[i];
  }
  int excitation(int p, int i) const { return p * m_nv + m_nm + m_nc + i; }
  int tendonForceRate(int p, int i) const {
    return m_compliantIndex[i] < 0 ? -1 : p * m_nv + 2 * m_nm + m_nc + m_compliantIndex[i];
  }
  /** -1 for a reserve eliminated by its torque row. */
  int reserve(int p, int k) const {
    return m_reserveSlot[k] < 0 ? -1 : p * m_nv + 2 * (m_nm + m_nc) + m_reserveSlot[k];
  }
  bool isEliminated(int k) const { return m_reserveSlot[k] < 0; }
  // constraint rows
  /** Row of muscle i's equilibrium at point p (-1 for a rigid tendon). */
  int equilibriumRow(int p, int i) const {
    return m_compliantIndex[i] < 0 ? -1 : p * m_np + m_compliantIndex[i];
  }
  /** -1 for a row that defines an eliminated reserve. */
  int torqueRow(int p, int r) const {
    return m_rowSlot[r] < 0 ? -1 : p * m_np + m_nc + m_rowSlot[r];
  }

  /** Tendon forces F_T (nm) at point p, N. */
  Eigen::VectorXd calcTendonForces(const ConstVecRef& x, int p) const;
  /** Fibre states (nm) at point p. */
  std::vector<FiberState> calcFibers(const ConstVecRef& x, int p) const;
  /** Tendon force minus fibre force along the tendon over F_max, worst over muscles and points. */
  double calcMaxEquilibriumResidual(const ConstVecRef& x) const;
  /** Reserve k's control c at point p (an eliminated one from its row). */
  double calcReserve(const ConstVecRef& x, int p, int k) const;
  /** Torque row residuals Σ r F_T + Σ s c − τ (rows) at point p (0 on eliminated rows). */
  Eigen::VectorXd calcTorqueResiduals(const ConstVecRef& x, int p) const;
  OptimalControlObjective calcObjectiveParts(const ConstVecRef& x) const;

 private:
  int numVariablesImpl() const override { return numPoints() * m_nv; }
  int numConstraintsImpl() const override { return m_numConstraints; }
  void boundsImpl(VecRef xl, VecRef xu, VecRef cl, VecRef cu) const override;
  double objectiveImpl(const ConstVecRef& x) const override;
  void gradientImpl(const ConstVecRef& x, VecRef g) const override;
  void constraintsImpl(const ConstVecRef& x, VecRef c) const override;
  const SparsityPattern& jacobianStructureImpl() const override { return m_jac; }
  void jacobianValuesImpl(const ConstVecRef& x, VecRef values) const override;
  const SparsityPattern& hessianStructureImpl() const override { return m_hess; }
  void hessianValuesImpl(const ConstVecRef& x, double objFactor, const ConstVecRef& lambda,
                         VecRef values) const override;

  /** One defect: Σ_t α_t y(p_t) + β_t ẏ(p_t) over up to three points of an interval. */
  struct Defect {
    int row0 = 0;  // first row: activations of muscles 0..nm−1, then compliant tendons
    int n = 0;
    int point[3] = {0, 0, 0};
    double alpha[3] = {0, 0, 0}, beta[3] = {0, 0, 0};
  };
  void eliminateReserves();
  void buildDefects();
  void buildJacobianStructure();
  void buildHessianStructure();
  /** Variable of torque entry e at point p: a muscle's F̃_T (or a, rigid) or a reserve. */
  int torqueVariable(int p, int e) const;
  /** Coefficient of torque entry e at point p on that variable. */
  double torqueCoefficient(int p, int e) const;

  OptimalControlOptions m_options;
  HessianMode m_hessianMode = HessianMode::Exact;
  TorqueRows m_torque;
  std::vector<CollocationPoint> m_points;
  int m_nm = 0, m_nc = 0, m_nres = 0, m_nr = 0;
  int m_nv = 0;                     // variables per point
  int m_np = 0;                     // path rows per point (nc equilibria + kept torque rows)
  std::vector<int> m_reserveSlot;   // (nres) index among the kept reserves, or -1: eliminated
  std::vector<int> m_rowSlot;       // (nr) index among the kept torque rows, or -1
  std::vector<int> m_reserveEntry;  // (nres) the eliminated reserve's torque entry, else -1
  std::vector<std::vector<int>> m_rowMuscleEntries;  // (nres) its row's muscle entries
  int m_numConstraints = 0;
  int m_initialRow = -1;                          // first row of a(t0) = e(t0), or -1
  std::vector<int> m_compliantIndex;              // (nm) index among the compliant muscles, or -1
  std::vector<int> m_compliantMuscle;             // (nc)
  Eigen::VectorXd m_weights;                      // (points) quadrature
  Eigen::MatrixXd m_rigidActive, m_rigidPassive;  // (points x nm) A, P of rigid muscles, N
  Eigen::MatrixXd m_targetRows;                   // (points x rows) τ − Σ_rigid r P
  Eigen::VectorXd m_emgMask;                      // (nm) m_i W_e
  std::vector<Defect> m_defects;
  SparsityPattern m_jac, m_hess;
  std::vector<int> m_hessSlot;  // raw Hessian entry of a point -> its merged entry in that point
  int m_hessPerPoint = 0;       // merged Hessian entries per point
  // Jacobian entry order: per point the equilibria (3 each), then torque entries; then the defects
  // (2 per term for activations: a, e; 2 per term for tendons: F, dF); then a(t0) = e(t0) rows.
  // Hessian entries: per point the same m_hessPerPoint merged entries of the raw order per muscle
  // its block (10 compliant, 3 rigid), then the kept reserves, then per eliminated reserve the
  // lower triangle of its row's muscle entries.
};

}  // namespace sinew
