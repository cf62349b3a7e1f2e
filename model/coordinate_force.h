// coordinate_force.h: the generalised force of a passive coordinate force element and its
// derivatives, for inverse and forward dynamics and the integrator's Newton terms.
//   Spring (OpenSim SpringGeneralizedForce): τ = −k (q − q_rest) − c q̇.
//   Limit (OpenSim CoordinateLimitForce, as its class documentation states: "constant
//   stiffnesses K_upper and K_lower, with a C2 continuous transition from 0 to K. The transition
//   parameter defines how far beyond the limit the stiffness becomes constant ... Damping factor
//   is also phased in through the transition region"; zero within the limits):
//     s_up = step((q − q_up)/Δ),  s_lo = step((q_lo − q)/Δ),  step(x) = x³(10 − 15x + 6x²) on [0,
//     1] (Simbody's stepUp, the smooth step of SimTK::Function::Step), 0 below and 1 above; τ =
//     −K_up s_up (q − q_up) + K_lo s_lo (q_lo − q) − c (s_up + s_lo) q̇.
//   Expression (OpenSim ExpressionBasedCoordinateForce): τ = expression(q, qdot) (expression.h),
//     its derivatives by central differences.
#pragma once

#include "model/model.h"

namespace sinew {

struct CoordinateForceValue {
  double force = 0.0;  ///< τ, N·m or N
  double dq = 0.0;     ///< ∂τ/∂q
  double du = 0.0;     ///< ∂τ/∂q̇
};

/** The element's generalised force on its coordinate at coordinate value q and speed u. */
CoordinateForceValue coordinateForce(const CoordinateForce& f, double q, double u);

}  // namespace sinew
