// force_holding.h: joint stiffness of a limb whose end point holds a static force, against the
// joint torque it takes, as in the force-holding experiments (Gomi & Osu 1998; Franklin & Milner
// 2003): per condition, the end point exerts F_h (ground frame, N) at rest, the muscles carry
//   τ = τ_ID(q, q̇ = 0, q̈ = 0, environment force −F_h at the point) = gravity terms + Jᵀ F_h
// with the activations closest to a co-contraction level (0: least effort Σ a²), and K_q (nu x nu,
// N·m/rad, joint_impedance.h) follows. Magnitudes are fractions of the largest force each direction
// allows within the MVC-like joint torques (every muscle of a joint fully active, one joint at a
// time). fitAffine gives the regressions R = c0 + Σ c_k x_k of those studies. Not here: the
// experiments' perturbation and identification; this is the model's own K_q.
#pragma once

#include "problems/joint_impedance.h"

#include <Eigen/Core>

#include <vector>

namespace sinew {

/** MVC-like joint torques (nu each, N·m): the greatest positive (`positive` >= 0) and negative
 * (`negative` <= 0) muscle torque on each coordinate with every muscle that pulls it that way fully
 * active and the others off (passive tensions included), each coordinate on its own. Needs ws after
 * calcKinematics + calcMuscleKinematics. */
void calcMaxJointTorques(const Model& model, const Workspace& ws, MuscleModel muscleModel,
                         Eigen::VectorXd& positive, Eigen::VectorXd& negative);

/** One force-holding condition. */
struct ForceHoldingCondition {
  Eigen::Vector3d handForce = Eigen::Vector3d::Zero();  ///< F_h, N, ground, exerted by the point
  double fraction = 0.0;       ///< of the direction's MVC-like force (0 for the unloaded condition)
  double directionDeg = 0.0;   ///< from the point's first direction towards its second
  Eigen::VectorXd torque;      ///< (nu) τ the muscles hold, N·m
  Eigen::VectorXd activation;  ///< (nm)
  Eigen::MatrixXd stiffness;   ///< K_q (nu x nu), N·m/rad; empty unless status is Solved
  Status status = Status::Solved;
};

/** The muscle torque that holds the pose with the point exerting handForce (nu): inverse dynamics
 * at rest (q̈ = 0; ws after calcKinematics at q̇ = 0, or its velocity terms are included) with
 * the environment's reaction −handForce at the point. */
Eigen::VectorXd calcForceHoldingTorque(const Model& model, const Workspace& ws,
                                       const EndPoint& point, const Eigen::Vector3d& handForce);

/** Solves one condition at the Workspace's pose: the activations closest to `level` that hold
 * handForce (solveCoContraction) and their K_q. stiffness must be updated from ws. */
ForceHoldingCondition solveForceHolding(const Model& model, const Workspace& ws,
                                        const JointStiffness& stiffness, const EndPoint& point,
                                        const Eigen::Vector3d& handForce, double level,
                                        MuscleModel muscleModel);

/** The unloaded condition, then `directions` evenly spaced directions d_k (angle 360° k /
 * directions in the plane of the point's first two directions) times each fraction of the
 * largest force along d_k whose torque Jᵀ d_k s stays within calcMaxJointTorques on every
 * coordinate of the point. Throws InputError on directions < 1, a fraction outside (0, 1], a point
 * with fewer than two directions, or a direction no coordinate resists. */
std::vector<ForceHoldingCondition> solveForceHoldingSweep(const Model& model, const Workspace& ws,
                                                          const JointStiffness& stiffness,
                                                          const EndPoint& point, int directions,
                                                          const std::vector<double>& fractions,
                                                          double level, MuscleModel muscleModel);

/** y ≈ coeff[0] + Σ_k coeff[k + 1] X(i, k) by least squares. */
struct AffineFit {
  Eigen::VectorXd coeff;  ///< (1 + p): intercept, then one slope per column of X
  double rSquared = 0.0;  ///< 1 − SS_res / SS_tot (1 when y is constant and fitted exactly)
  double rmsResidual = 0.0;
};
/** Fits y (n) on the columns of X (n x p). Throws InputError when the sizes differ, n < p + 1, a
 * value is not finite, or [1 X] is rank deficient (a column constant or a combination of others).
 */
AffineFit fitAffine(const Eigen::MatrixXd& X, const Eigen::VectorXd& y);

}  // namespace sinew
