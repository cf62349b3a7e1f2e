// coordinate_force.cpp: see coordinate_force.h for the formulas.
#include "model/coordinate_force.h"

#include "model/expression.h"

#include <algorithm>
#include <cmath>

namespace sinew {

namespace {

struct Step {
  double value = 0.0, slope = 0.0;  // s and ds/dx
};

/** The quintic smooth step on [0, 1]: zero slope and curvature at both ends (C2). */
Step smoothStep(double x) {
  if (x <= 0.0) return {};
  if (x >= 1.0) return {1.0, 0.0};
  return {x * x * x * (10.0 + x * (6.0 * x - 15.0)), 30.0 * x * x * (1.0 - x) * (1.0 - x)};
}

}  // namespace

CoordinateForceValue coordinateForce(const CoordinateForce& f, double q, double u) {
  if (f.type == CoordinateForce::Type::Expression) {
    // the expression's partial derivatives by central differences (they only shape the
    // integrator's Newton iteration; the force itself is exact)
    const Expression& e = *f.expression;
    auto at = [&](double qq, double uu) { return e.value({qq, uu}); };
    const double hq = std::cbrt(2.2e-16) * std::max(1.0, std::abs(q));
    const double hu = std::cbrt(2.2e-16) * std::max(1.0, std::abs(u));
    return {at(q, u), (at(q + hq, u) - at(q - hq, u)) / (2 * hq),
            (at(q, u + hu) - at(q, u - hu)) / (2 * hu)};
  }
  if (f.type == CoordinateForce::Type::Spring)
    return {-f.stiffness * (q - f.restLength) - f.viscosity * u, -f.stiffness, -f.viscosity};
  const Step up = smoothStep((q - f.upperLimit) / f.transition);
  const Step lo = smoothStep((f.lowerLimit - q) / f.transition);
  const double dUp = up.slope / f.transition, dLo = -lo.slope / f.transition;  // ds/dq
  const double over = q - f.upperLimit, under = f.lowerLimit - q;
  CoordinateForceValue v;
  v.force = -f.upperStiffness * up.value * over + f.lowerStiffness * lo.value * under -
            f.damping * (up.value + lo.value) * u;
  v.dq = -f.upperStiffness * (dUp * over + up.value) + f.lowerStiffness * (dLo * under - lo.value) -
         f.damping * (dUp + dLo) * u;
  v.du = -f.damping * (up.value + lo.value);
  return v;
}

}  // namespace sinew
