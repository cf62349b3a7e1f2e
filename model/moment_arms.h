// moment_arms.h: muscle path lengths, lengthening speeds and moment arms, all muscles at once.
// Each path is straight between consecutive points (origin, via points, insertion). With unit
// tension a path applies f_k = e_k − e_{k−1} at point k (e_k the unit vector from point k to k+1),
// and the moment arm about coordinate j is the generalised force of those point forces,
//   r_j = −∂l/∂q_j = Σ_{P distal of j} f_P · (ω_j × (p_P − o_j) + v_j),
// with (ω_j, v_j) the hinge column of j at its body origin o_j. Analytic, O(points × crossings).
// OpenSim paths (osim_reader.h): an inactive ConditionalPathPoint is skipped; a MovingPathPoint
// adds its own motion f_P · R_GB ∂p_B/∂q_j (its location taken at the coordinate clamped to its
// range, as OpenSim does: path_force.h); an engaged wrap (model/wrap_path.h, placed as OpenSim's
// GeometryPath places it) inserts two tangent points on the wrap's segment joined by OpenSim's
// arc, and applies the exact gradient of the wrapped segment's length at its two ends (the
// reaction on the wrap body). Along a coupling q_d = f(q_i) (model/coupling.h)
// the moment arms are those of the constrained path: r_i + f'·r_d on the independent coordinate
// (which every muscle crossing the dependent one crosses) and 0 on the dependent one.
#pragma once

#include "model/workspace.h"

namespace sinew {

/** Writes muscleLength, muscleSpeed (= −rᵀu), momentArmValues, pointPositions, pointForces (zero
 * for an inactive conditional point; wrap tangent points are not stored).
 * Reads R_GB, p_GB, hinge columns and u from calcKinematics. Throws InputError naming the muscle if
 * two consecutive path points coincide. */
void calcMuscleKinematics(const Model& model, Workspace& ws);

}  // namespace sinew
