// dynamics.h: inverse and forward dynamics of the multibody system, for any model.
//   τ = M(q) q̈ + c(q, q̇) + D q̇ + K (q − q₀) − g(q) − Σ J_Pᵀ F_ext
// i.e. the paper's eq. (5) H q̈ + (½Ḣ + S) q̇ + C q̇ + G = τ with external loads moved to the right.
// Gravity, joint damping D and passive joint springs K (about the default pose q₀) come from the
// model; external loads (force plates, contact) are given per frame. Units N·m (rotational) or N
// (translational). Needs calcKinematics at (q, q̇).
#pragma once

#include "model/workspace.h"

#include <vector>

namespace sinew {

/** A force and free moment on a segment, applied at `point`. Force and torque are expressed in
 * the axes of segment forceFrame, the point in the frame of segment pointFrame (-1: ground, as
 * OpenSim's ExternalForce force_expressed_in_body and point_expressed_in_body); a body frame is
 * taken at the Workspace's pose wherever the load is applied. */
struct ExternalLoad {
  int segment = -1;
  Eigen::Vector3d force = Eigen::Vector3d::Zero();   // N
  Eigen::Vector3d point = Eigen::Vector3d::Zero();   // m, where the force acts
  Eigen::Vector3d torque = Eigen::Vector3d::Zero();  // N·m, free moment
  int forceFrame = -1;
  int pointFrame = -1;
};

/** Generalised forces (nu) that produce accelerations udot (nu) at the Workspace's state, in full
 * coordinates: the constraints of Model::couplings() are ignored (as OpenSim's inverse dynamics
 * does) except that udot of a dependent coordinate follows its independent one (model/coupling.h);
 * reduceGeneralizedForces gives the torques the independent coordinates must carry. */
Eigen::VectorXd calcInverseDynamics(const Model& model, const Workspace& ws,
                                    const Eigen::VectorXd& udot,
                                    const std::vector<ExternalLoad>& loads = {});

/** The generalised forces Σ J_Pᵀ F (nu, full coordinates) that the loads do work through at the
 * Workspace's pose: what they add to the right-hand side of the equations of motion (actuators'
 * columns, model/actuators.h). Reduce with reduceGeneralizedForces for the independent ones. */
Eigen::VectorXd calcLoadGeneralizedForces(const Model& model, const Workspace& ws,
                                          const std::vector<ExternalLoad>& loads);

/** Forward dynamics: udot (nu) from generalised forces tau (nu) applied at the coordinates.
 * Realizes the Workspace's State to Dynamics (articulated-body inertias). With couplings, the
 * independent accelerations solve Jᵀ M J u̇ = Jᵀ (τ − bias) (model/coupling.h) and the dependent
 * ones follow; tau may be full or already reduced. */
Eigen::VectorXd calcForwardDynamics(const Model& model, Workspace& ws, const Eigen::VectorXd& tau,
                                    const std::vector<ExternalLoad>& loads = {});

/** Joint-space mass matrix M(q) (nu x nu). */
Eigen::MatrixXd calcMassMatrix(const Model& model, const Workspace& ws);

/** M(q) v (nu) in O(n) without forming M (Simbody's multiplyByM). */
Eigen::VectorXd calcMassMatrixTimes(const Model& model, const Workspace& ws,
                                    const Eigen::VectorXd& v);

}  // namespace sinew
