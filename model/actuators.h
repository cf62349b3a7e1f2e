// actuators.h: the generalised-force column of an actuator that pushes on bodies (OpenSim
// PointActuator, TorqueActuator, PathActuator: model.h BodyActuator). Its generalised force at
// control c is c·column, column = Jᵀ f with f its force (or torque) at unit control, so a problem
// that takes per-coordinate reserves takes these as one more column (static optimisation, the
// impedance problems, optimal control, the replay).
// CoordinateActuators need none of this: their column is optimalForce on their coordinate.
#pragma once

#include "model/dynamics.h"

#include <vector>

namespace sinew {

/** The load actuator a applies at unit control (two for a TorqueActuator between two bodies);
 * not for a PathActuator, whose loads follow its path at each pose. */
std::vector<ExternalLoad> bodyActuatorLoads(const BodyActuator& a);

/** Generalised force (nu, full coordinates; reduceGeneralizedForces reduces it) of actuator a at
 * unit control, at the Workspace's pose (after calcKinematics); for a PathActuator optimalForce
 * times its path's moment arms (model/path_force.h). */
Eigen::VectorXd calcBodyActuatorColumn(const Model& model, const Workspace& ws,
                                       const BodyActuator& a);

/** Coordinates, ascending, whose motion moves a's body (or bodyB): its column is zero elsewhere.
 * A body welded to ground gives none. */
std::vector<int> bodyActuatorCoordinates(const Model& model, const BodyActuator& a);

}  // namespace sinew
