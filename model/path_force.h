// path_force.h: a force along a path of points that is not a muscle (OpenSim PathActuator,
// Ligament). The path is straight between its active points (an inactive ConditionalPathPoint is
// skipped, a MovingPathPoint follows its coordinate); unit tension pulls each point towards its
// neighbours, and those point forces through Jᵀ, plus a moving point's own motion, are the
// generalised force per unit tension, −∂l/∂q: the path's moment arms (as moment_arms.h computes
// them for muscles). Wrapping is not supported on these paths (the .osim reader refuses it).
#pragma once

#include "model/workspace.h"

#include <string>
#include <vector>

namespace sinew {

/** Point pp's position in its segment's frame at coordinates q. A MovingPathPoint's functions
 * take their coordinate clamped to its range, as OpenSim's MovingPathPoint::getLocation does
 * (its getdPointdQ, and so its moment arms and lengthening speeds, differentiates the function
 * at the unclamped value: movingPointDerivative does the same). */
Eigen::Vector3d pathPointLocation(const Model& model, const PathPoint& pp,
                                  const Eigen::VectorXd& q);
/** ∂(component k of pp's location)/∂q at coordinates q, OpenSim's getdPointdQ (0 unless moving). */
double movingPointDerivative(const PathPoint& pp, int k, const Eigen::VectorXd& q);

struct PathGeometry {
  double length = 0.0;     ///< m
  Eigen::VectorXd column;  ///< (nu, full coordinates) −∂l/∂q: generalised force per unit tension
};

/** Length and column of `path` at the Workspace's pose (after calcKinematics). Throws InputError
 * naming `what` when fewer than two points are active or two consecutive ones coincide. */
PathGeometry calcPathGeometry(const Model& model, const Workspace& ws,
                              const std::vector<PathPoint>& path, const std::string& what);

/** Generalised force (nu, full coordinates) of the model's ligaments at the Workspace's pose:
 * Σ tension·column, tension = pcsaForce·forceLength(l / restingLength) when l > restingLength. */
Eigen::VectorXd calcLigamentGeneralizedForces(const Model& model, const Workspace& ws);

/** Tension (N) of one ligament at path length l (m). */
double ligamentTension(const Ligament& ligament, double length);

}  // namespace sinew
