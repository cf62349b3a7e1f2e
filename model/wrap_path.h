// wrap_path.h: one straight path segment p1 -> p2 over one wrap object, in the object's frame
// (metres), computed as OpenSim 4.3 defines the wrapped path (WrapCylinder, WrapSphere,
// WrapEllipsoid with the "hybrid" method): its rules for when a segment wraps (an end inside the
// surface, the straight line missing it, the quadrant), its tangent points, and its length over
// the surface, which on the ellipsoid is a chord sum over the curve where a plane through p1, p2
// and a constructed surface point cuts the ellipsoid (not the shortest path; see README
// "Wrapping"). The length's gradient in p1 and p2 is exact (forward-mode differentiation through
// the construction): OpenSim's paths are not stationary, so moment arms need it.
// Not here: which segment of a path a wrap takes and the repeated passes over several wraps
// (model/moment_arms.cpp).
#pragma once

#include "model/model.h"

#include <Eigen/Core>

namespace sinew {

struct WrapPath {
  bool wrapped = false;    ///< the segment goes over the surface
  bool mandatory = false;  ///< OpenSim's "mandatoryWrap": the straight line cut the surface
  bool inside = false;     ///< an end point is inside the surface (OpenSim's "insideRadius")
  Eigen::Vector3d t1 = Eigen::Vector3d::Zero();     ///< where the path meets the surface
  Eigen::Vector3d t2 = Eigen::Vector3d::Zero();     ///< and where it leaves
  double arc = 0.0;                                 ///< m, along the surface from t1 to t2
  double length = 0.0;                              ///< m, p1 -> t1 -> t2 -> p2
  Eigen::Vector3d grad1 = Eigen::Vector3d::Zero();  ///< ∂length/∂p1
  Eigen::Vector3d grad2 = Eigen::Vector3d::Zero();  ///< ∂length/∂p2
};

/** The path from p1 to p2 (object frame) over wrap object `w`. */
WrapPath calcWrapPath(const WrapObject& w, const Eigen::Vector3d& p1, const Eigen::Vector3d& p2);

}  // namespace sinew
