// osim_reader.h: imports an OpenSim model file (.osim, OpenSim 4 and the 3.x layout) into a
// ModelDescription that Model builds into the same Simbody system as our YAML models.
// Bodies, ground and gravity; WeldJoint, PinJoint (z), SliderJoint (x), UniversalJoint (x, y),
// GimbalJoint (x-y-z), BallJoint (as a gimbal, with a warning), FreeJoint, PlanarJoint (rz, tx, ty)
// and CustomJoint (SpatialTransform with Constant, LinearFunction, PolynomialFunction, SimmSpline,
// NaturalCubicSpline, PiecewiseLinearFunction, MultiplierFunction: JointType::Custom); coordinates
// keep their OpenSim names, ranges, defaults, locked and clamped flags. Thelen2003Muscle and
// Millard2012EquilibriumMuscle (their shared parameters; passive spring/damper take the defaults of
// muscle_mechanics.h; other muscle classes, e.g. RigidTendonMuscle, DeGrooteFregly2016Muscle and
// the 3.x Schutte1993Muscle and Delp1990Muscle, with those parameters and a warning), PathPoint,
// ConditionalPathPoint, MovingPathPoint, WrapCylinder, WrapSphere, WrapEllipsoid,
// CoordinateActuator, PointActuator and TorqueActuator (ModelDescription::bodyActuators, with
// OpenSim's defaults: direction x, axis z, torque_is_global true), SpringGeneralizedForce and
// CoordinateLimitForce (passive ModelDescription::coordinateForces, applied with the joint
// springs; a CoordinateLimitForce on a rotational coordinate converts its degrees, N·m/degree and
// N·m/(degree/s) to SI; every property but its compute_dissipation_energy is required),
// ExpressionBasedCoordinateForce (its expression of q and qdot, model/expression.h), PathActuator
// (a BodyActuator of Type::Path: optimal_force, control bounds, a path of points without wrapping)
// and Ligament (resting_length, pcsa_force, force_length_curve or OpenSim's default curve);
// contact forces are skipped with a warning saying so, every other force class refused by name
// (a disabled one is skipped with a warning, so <appliesForce>false runs without it), Marker,
// CoordinateCouplerConstraint with one independent coordinate (ModelDescription::couplings; other
// constraint types are refused, disabled ones skipped with a warning). Muscles' min_control and
// max_control become their activation bounds (clamped to [0, 1]; a Thelen2003Muscle or
// Millard2012EquilibriumMuscle stating no min_control takes 0.01, its minimum_activation default,
// as OpenSim 4 builds it), CoordinateActuators keep theirs. Every property an object omits is taken
// from the <defaults> object of its type (3.x files: OpenSim builds each object from it), else
// from OpenSim's built-in default: 0 for offsets, locations, mass center, inertia products and
// default_value, false for locked and clamped, pennation 0, max_contraction_velocity 10, control
// bounds [0, 1] for muscles and ±Inf for actuators, optimal_force 1; a coordinate without a range
// is unbounded (OpenSim's [-10, 10] binds only clamped coordinates). A body's mass, a muscle's
// max_isometric_force, optimal_fiber_length and tendon_slack_length and a wrap surface's size
// have no usable built-in value and are refused by name when absent. The 2.x layout (doc v20300)
// is read too: its muscles name pennation `pennation_angle` and the maximum contraction velocity
// `Vmax`. An OpenSim 3.0 Millard muscle's ForceVelocityInverseCurve is named in a warning as not
// read. Everything else is named in
// ModelDescription::warnings, or refused with an InputError naming it when the model would be wrong
// without it (other constraints, unknown joints, reversed joints, unknown functions, unsupported
// wrap objects a muscle uses). Malformed XML is an InputError with file and line. Things attached
// to ground go on a segment "ground_frame" welded to ground; massless bodies get 1e-6 kg, and
// singular inertias or ones violating the triangle inequality (point masses, thin rods: OpenSim
// takes them) the least increase of their principal moments that makes them physical (each said
// in a warning). Angles in .osim files are radians already (but for CoordinateLimitForce).
#pragma once

#include "model/model.h"

#include <string>

namespace sinew {

/** Parses .osim XML text; `file` names it in messages. */
ModelDescription parseOsim(const std::string& xml, const std::string& file);
/** Reads and parses an .osim file. */
ModelDescription readOsim(const std::string& path);

}  // namespace sinew
