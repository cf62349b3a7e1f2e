// weld_joints.h: joints replaced by welds for an analysis (OpenSim Moco's
// ModOpReplaceJointsWithWelds, which MocoInverse's tests apply to the subtalar and mtp joints).
// sinew keeps the joint and locks its coordinates at their default values: the motion (held at the
// default pose, zero speed and acceleration, as Trial kinematics treats locked coordinates), the
// bodies and the muscle paths are those of a weld there, and no torque row is made for them.
#pragma once

#include "model/model.h"

#include <string>
#include <vector>

namespace sinew {

/** Locks every coordinate of the named joints; InputError naming an unknown joint (and the
 * model's joints) or one without coordinates. */
void weldJoints(ModelDescription& description, const std::vector<std::string>& joints);

}  // namespace sinew
