// optimal_control_trial.cpp: collocation points, per-point dynamics, initial guess, solve, results.
#include "problems/optimal_control_trial.h"

#include "base/errors.h"
#include "model/coupling.h"
#include "model/dynamics.h"
#include "model/kinematics.h"
#include "model/moment_arms.h"
#include "problems/frame_pipeline.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <limits>
#include <map>
#include <memory>
#include <sstream>

namespace sinew {
namespace {

struct PointState {
  Eigen::VectorXd q, u, udot;
  std::vector<ExternalLoad> loads;
};

/** The prescribed motion at time t: a frame's own values at a frame time, else cubic Hermite q
 * (from q, u) and u (from u, u̇) and linear u̇ and loads between the two frames around t. */
PointState interpolateKinematics(const Model& model, const TrialKinematics& kin, double t) {
  const int nf = kin.numFrames();
  const double tol = 1e-9;
  int k = static_cast<int>(std::upper_bound(kin.time.data(), kin.time.data() + nf, t + tol) -
                           kin.time.data()) -
          1;
  k = std::clamp(k, 0, nf - 1);
  PointState s;
  if (std::abs(t - kin.time[k]) <= tol || k == nf - 1) {
    s.q = kin.q.row(k).transpose();
    s.u = kin.u.row(k).transpose();
    s.udot = kin.udot.row(k).transpose();
    s.loads = kin.loads[k];
    return s;
  }
  const double h = kin.time[k + 1] - kin.time[k], x = (t - kin.time[k]) / h;
  const double h00 = 2 * x * x * x - 3 * x * x + 1, h10 = x * x * x - 2 * x * x + x;
  const double h01 = -2 * x * x * x + 3 * x * x, h11 = x * x * x - x * x;
  const auto q0 = kin.q.row(k).transpose(), q1 = kin.q.row(k + 1).transpose();
  const auto u0 = kin.u.row(k).transpose(), u1 = kin.u.row(k + 1).transpose();
  const auto a0 = kin.udot.row(k).transpose(), a1 = kin.udot.row(k + 1).transpose();
  s.q = h00 * q0 + h10 * h * u0 + h01 * q1 + h11 * h * u1;
  s.u = h00 * u0 + h10 * h * a0 + h01 * u1 + h11 * h * a1;
  s.udot = (1 - x) * a0 + x * a1;
  applyCouplings(model, s.q, s.u);
  s.loads = kin.loads[k];
  for (size_t l = 0; l < s.loads.size() && l < kin.loads[k + 1].size(); ++l) {
    const ExternalLoad& b = kin.loads[k + 1][l];
    ExternalLoad& a = s.loads[l];
    a.force = (1 - x) * a.force + x * b.force;
    a.point = (1 - x) * a.point + x * b.point;
    a.torque = (1 - x) * a.torque + x * b.torque;
  }
  return s;
}

/** Central difference of column i of y over the point times (one-sided at the ends). */
double centralDifference(const Eigen::MatrixXd& y, const std::vector<CollocationPoint>& points,
                         int p, int i) {
  const int last = static_cast<int>(points.size()) - 1;
  const int a = std::max(0, p - 1), b = std::min(last, p + 1);
  return (y(b, i) - y(a, i)) / (points[b].time - points[a].time);
}

/** The rest of x0 from the static-optimisation guess (activations within bounds, tendon forces
 * over F_max: points x nm) and reserves already in x0, made consistent with the problem's own
 * dynamics so Ipopt starts near feasibility. Each compliant muscle keeps the guessed tendon force
 * and takes the activation its equilibrium needs (linear in a), at the slope of the forces; where
 * that activation is out of bounds it is clamped and the force solves the equilibrium instead
 * (two passes: at rate 0, then at the first pass's slope). Each excitation then inverts
 * ȧ = (e − a)/τ for the activations' slope (τ = τ_a(0.5 + 1.5a) rising, τ_d/(0.5 + 1.5a)
 * falling), and the kept reserves that act on one torque row alone close their row by least norm
 * (an eliminated one closes its row by definition). */
void completeInitialGuess(const OptimalControlProblem& problem, Eigen::MatrixXd activation,
                          const Eigen::MatrixXd& guessForce, Eigen::VectorXd& x0) {
  const OptimalControlOptions& o = problem.options();
  const std::vector<CollocationPoint>& points = problem.points();
  const int P = problem.numPoints(), nm = problem.numMuscles(), nres = problem.numReserves();
  Eigen::MatrixXd force = guessForce, rate = Eigen::MatrixXd::Zero(P, nm);
  const Eigen::MatrixXd guessActivation = activation;
  for (int pass = 0; pass < 2; ++pass) {
    for (int p = 0; p < P; ++p)
      for (int i = 0; i < nm; ++i) {
        if (!o.compliant[i]) continue;
        const DeGrooteFreglyMuscle& m = o.muscles[i];
        const double l = points[p].pathLength[i], v = points[p].pathSpeed[i];
        const double F = std::clamp(guessForce(p, i), 0.0, o.maxNormTendonForce);
        const TendonEquilibrium at0 = calcTendonEquilibrium(m, l, v, 0.0, F, rate(p, i));
        // R(a) = R(0) + a ∂R/∂a
        const double a =
            at0.gradient[0] < 0.0 ? -at0.residual / at0.gradient[0] : guessActivation(p, i);
        const double clamped = std::clamp(std::isfinite(a) ? a : guessActivation(p, i),
                                          o.minActivation[i], o.maxActivation[i]);
        activation(p, i) = clamped;
        force(p, i) =
            clamped == a ? F
                         : solveNormTendonForce(m, l, v, clamped, rate(p, i), o.maxNormTendonForce);
      }
    for (int p = 0; p < P; ++p)
      for (int i = 0; i < nm; ++i)
        if (o.compliant[i])
          rate(p, i) = std::clamp(centralDifference(force, points, p, i), -o.maxNormTendonForceRate,
                                  o.maxNormTendonForceRate);
  }
  const SmoothActivationDynamics& dyn = o.activation;
  for (int p = 0; p < P; ++p)
    for (int i = 0; i < nm; ++i) {
      const double a = activation(p, i), slope = centralDifference(activation, points, p, i);
      const double tau = slope > 0.0 ? dyn.activationTime * (0.5 + 1.5 * a)
                                     : dyn.deactivationTime / (0.5 + 1.5 * a);
      x0[problem.activation(p, i)] = a;
      x0[problem.excitation(p, i)] =
          std::clamp(a + slope * tau, o.minActivation[i], o.maxActivation[i]);
      if (!o.compliant[i]) continue;
      x0[problem.tendonForce(p, i)] = force(p, i);
      x0[problem.tendonForceRate(p, i)] = rate(p, i);
    }
  // reserves on a single row: least-norm correction of that row's residual
  const TorqueRows& rows = problem.torqueRows();
  std::vector<int> rowsOf(nres, 0);
  for (size_t e = 0; e < rows.cols.size(); ++e)
    if (rows.cols[e] >= nm) ++rowsOf[rows.cols[e] - nm];
  for (int p = 0; p < P; ++p) {
    const Eigen::VectorXd residual = problem.calcTorqueResiduals(x0, p);
    Eigen::VectorXd norm2 = Eigen::VectorXd::Zero(rows.numRows);
    for (size_t e = 0; e < rows.cols.size(); ++e) {
      const int k = rows.cols[e] - nm;
      if (k >= 0 && rowsOf[k] == 1)
        norm2[rows.rows[e]] += std::pow(points[p].torqueCoefficients[e], 2);
    }
    for (size_t e = 0; e < rows.cols.size(); ++e) {
      const int k = rows.cols[e] - nm, r = rows.rows[e];
      if (k < 0 || problem.isEliminated(k) || rowsOf[k] != 1 || !(norm2[r] > 0.0)) continue;
      double& c = x0[problem.reserve(p, k)];
      c = std::clamp(c - residual[r] * points[p].torqueCoefficients[e] / norm2[r], o.reserveMin[k],
                     o.reserveMax[k]);
    }
  }
}

double elapsed(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

}  // namespace

TendonCompliance parseTendonCompliance(const std::string& name) {
  if (name == "model") return TendonCompliance::AsModel;
  if (name == "rigid") return TendonCompliance::Rigid;
  if (name == "compliant") return TendonCompliance::Compliant;
  throw InputError("unknown tendon option '" + name +
                   "', expected 'model', 'rigid' or 'compliant'");
}

Eigen::VectorXd calcCollocationTimes(const TrialKinematics& kin, double meshInterval,
                                     TranscriptionScheme scheme) {
  const int nf = kin.numFrames();
  if (nf < 2)
    throw InputError("optimal control: the trial has " + std::to_string(nf) +
                     " frame(s); collocation needs at least two");
  const double t0 = kin.time[0], t1 = kin.time[nf - 1], T = t1 - t0;
  if (!(meshInterval > 0.0) || !std::isfinite(meshInterval))
    throw InputError("optimal control: the mesh interval must be > 0 s, got " +
                     std::to_string(meshInterval));
  if (meshInterval > T * (1.0 + 1e-9)) {
    std::ostringstream s;
    s << "optimal control: the mesh interval " << meshInterval << " s is longer than the trial ("
      << T << " s, from " << t0 << " to " << t1 << " s)";
    throw InputError(s.str());
  }
  const int n = std::max(1, static_cast<int>(std::lround(T / meshInterval)));
  const int perInterval = scheme == TranscriptionScheme::HermiteSimpson ? 2 : 1;
  Eigen::VectorXd times(n * perInterval + 1);
  for (int k = 0; k < times.size(); ++k)
    times[k] = t0 + T * static_cast<double>(k) / (n * perInterval);
  times[times.size() - 1] = t1;
  return times;
}

std::vector<char> selectCompliantTendons(const Model& model, TendonCompliance tendon) {
  const Muscles& m = model.muscles();
  std::vector<char> compliant(model.nm(), 0);
  for (int i = 0; i < model.nm(); ++i) {
    const bool hasTendon = m.tendonSlackLength[i] > 0.0;
    switch (tendon) {
      case TendonCompliance::Rigid:
        break;
      case TendonCompliance::Compliant:
        if (!hasTendon)
          throw InputError(m.where[i].str() + ": muscle '" + m.names[i] +
                           "' has no tendon slack length, so it cannot have a compliant tendon "
                           "(give tendon_slack_length or use --tendon rigid)");
        compliant[i] = 1;
        break;
      case TendonCompliance::AsModel:
        compliant[i] = m.opensim.empty() ? hasTendon : !m.opensim[i].ignoreTendonCompliance;
        if (compliant[i] && !hasTendon)
          throw InputError(m.where[i].str() + ": muscle '" + m.names[i] +
                           "' has a compliant tendon but no tendon slack length");
        break;
    }
  }
  return compliant;
}

OptimalControlTrialResult solveOptimalControl(const Model& model, const TrialKinematics& kin,
                                              const OptimalControlRunOptions& options,
                                              const Eigen::MatrixXd& emgTargets) {
  const auto setupStart = std::chrono::steady_clock::now();
  const int nm = model.nm(), nu = model.nu();
  options.activation.validate();
  options.problem.validate(model);
  if (!(options.convexHessianUntilBarrier >= 0.0))
    throw InputError(
        "optimal control: the barrier parameter ending the convexified Hessian must "
        "be >= 0, got " +
        std::to_string(options.convexHessianUntilBarrier));
  OptimalControlTrialResult out;
  const Eigen::VectorXd times = calcCollocationTimes(kin, options.meshInterval, options.scheme);
  const int P = static_cast<int>(times.size());
  out.meshIntervals = options.scheme == TranscriptionScheme::HermiteSimpson ? (P - 1) / 2 : P - 1;
  const bool emg = options.problem.emgWeight > 0.0;
  if (emg && (emgTargets.rows() != P || emgTargets.cols() != nm))
    throw InputError("optimal control: EMG targets are " + std::to_string(emgTargets.rows()) +
                     " x " + std::to_string(emgTargets.cols()) + ", expected " + std::to_string(P) +
                     " x " + std::to_string(nm));
  out.compliant = selectCompliantTendons(model, options.tendon);

  // the torque rows: static optimisation's structure with F = F_max (so its Jacobian is r F_max
  // on the muscles and s f' on the reserves, its targets the reduced τ)
  StaticOptimizationOptions rowOptions = options.problem;
  rowOptions.muscleModel = MuscleModel::MaxIsometric;
  rowOptions.forceScale.resize(0);
  rowOptions.emgWeight = 0.0;
  Workspace ws(model);
  std::unique_ptr<StaticOptimizationProblem> rows;
  std::vector<CollocationPoint> points(P);
  std::vector<StaticOptimizationFrame> frames(P);
  out.time = times;
  out.tau.resize(P, nu);
  for (int p = 0; p < P; ++p) {
    const double t = times[p];
    const PointState s = interpolateKinematics(model, kin, t);
    calcKinematics(model, ws, s.q, s.u);
    calcMuscleKinematics(model, ws);
    const Eigen::VectorXd tau = calcInverseDynamics(model, ws, s.udot, s.loads);
    updateFrameProblem(rows, model, ws, tau, rowOptions, t);
    CollocationPoint& c = points[p];
    c.time = t;
    c.pathLength = ws.muscleLength;
    c.pathSpeed = ws.muscleSpeed;
    c.torqueCoefficients.resize(rows->jacobianStructure().size());
    rows->jacobianValues(Eigen::VectorXd::Zero(rows->numVariables()), c.torqueCoefficients);
    c.target = rows->rowTarget();
    if (emg) c.emgTarget = emgTargets.row(p).transpose();
    out.tau.row(p) = rows->tau().transpose();
    out.maxUnactuatedTorque = std::max(out.maxUnactuatedTorque, rows->calcUnactuatedTorque());
    StaticOptimizationFrame& f = frames[p];
    f.time = t;
    f.q = s.q;
    f.u = s.u;
    f.udot = s.udot;
    f.tau = tau;
    f.loads = s.loads;
    f.emgTarget = c.emgTarget;
  }
  TorqueRows torqueRows;
  torqueRows.numRows = rows->numConstraints();
  torqueRows.rows = rows->jacobianStructure().rows;
  torqueRows.cols = rows->jacobianStructure().cols;
  out.rowCoordinates = rows->rowCoordinates();
  out.reserveCoordinates = rows->reserveCoordinates();
  out.unactuatedCoordinates = rows->unactuatedCoordinates();
  // the body actuators (PointActuator, TorqueActuator, PathActuator: the model's and the
  // setup's with --formulation opensim) are static optimisation's last variables, so the torque
  // rows' columns past the reserves are theirs: the problem takes them as further controls after
  // the reserves, within their control bounds, with their optimal force as strength
  const std::vector<BodyActuator>& body = rowOptions.bodyActuators;
  const int nbody = static_cast<int>(body.size());
  SINEW_ASSERT(rows->numBodyActuators() == nbody);
  const int nres = rows->numReserves() + nbody;
  Eigen::VectorXd strengths(nres);
  strengths.head(rows->numReserves()) = rows->reserveStrengths();
  for (int b = 0; b < nbody; ++b) strengths[rows->numReserves() + b] = body[b].optimalForce;

  // the problem's options: muscles, bounds (as static optimisation's), weights
  OptimalControlOptions o;
  o.scheme = options.scheme;
  o.activation = options.activation;
  o.compliant = out.compliant;
  for (int i = 0; i < nm; ++i) {
    DeGrooteFreglyMuscle m = makeDeGrooteFreglyMuscle(model.muscles(), i);
    m.passiveFiberForce = options.passiveFiberForces;
    m.fiberDamping = options.fiberDamping;
    o.muscles.push_back(m);
  }
  const Muscles& mus = model.muscles();
  const StaticOptimizationOptions& so = options.problem;
  o.minActivation = so.minActivation.size()    ? so.minActivation
                    : mus.minActivation.size() ? mus.minActivation
                                               : Eigen::VectorXd::Zero(nm);
  o.maxActivation = so.maxActivation.size()    ? so.maxActivation
                    : mus.maxActivation.size() ? mus.maxActivation
                                               : Eigen::VectorXd::Ones(nm);
  const double inf = std::numeric_limits<double>::infinity();
  o.reserveMin = Eigen::VectorXd::Constant(nres, -inf);
  o.reserveMax = Eigen::VectorXd::Constant(nres, inf);
  const std::vector<int>& root = model.rootCoordinates();
  for (int k = 0; k < rows->numReserves(); ++k) {
    const int j = out.reserveCoordinates[k];
    const bool isRoot = std::find(root.begin(), root.end(), j) != root.end();
    if (!isRoot && so.coordinateReserveMin.size() == nu) {
      o.reserveMin[k] = so.coordinateReserveMin[j];
      o.reserveMax[k] = so.coordinateReserveMax[j];
    }
  }
  for (int b = 0; b < nbody; ++b) {
    o.reserveMin[rows->numReserves() + b] = body[b].minControl;
    o.reserveMax[rows->numReserves() + b] = body[b].maxControl;
  }
  o.reserveWeight = so.reserveWeight;
  o.tendonForceRateWeight = options.tendonForceRateWeight;
  o.emgWeight = so.emgWeight;
  o.emgMask = so.emgMask;
  o.initialActivationFromExcitation = options.initialActivationFromExcitation;
  o.eliminateReserves = options.eliminateReserves;
  OptimalControlProblem problem(o, torqueRows, std::move(points));
  if (options.passiveFiberForces)
    for (int i = 0; i < nm; ++i) {
      double worst = 0.0;
      int at = 0;
      for (int p = 0; p < P; ++p) {
        const double l = calcRigidTendonForce(o.muscles[i], problem.points()[p].pathLength[i],
                                              problem.points()[p].pathSpeed[i])
                             .fiber.normLength;
        if (l > worst) worst = l, at = p;
      }
      if (!(worst > kOverstretchedFiberLength)) continue;
      const DeGrooteFreglyMuscle& m = o.muscles[i];
      std::ostringstream w;
      w << "muscle '" << model.muscles().names[i] << "': its fibre reaches " << worst
        << " optimal lengths at t = " << times[at] << " s even with a rigid tendon (path "
        << problem.points()[at].pathLength[i] << " m, tendon slack length " << m.tendonSlackLength
        << " m, optimal fibre length " << m.optimalFiberLength
        << " m), where the passive curve gives "
        << degroote::passiveForceLength(worst, m.passiveStrain).value
        << " F_max: the path or the tendon slack length is implausible, and its force with "
           "passive fibre forces is meaningless (fix the model or use --passive-fiber-forces off)";
      out.warnings.push_back(w.str());
    }

  // initial guess: static optimisation with the same curves, rigid tendons, at every point
  StaticOptimizationRunOptions guess;
  guess.problem = so;
  guess.problem.muscleModel = MuscleModel::DeGrooteFregly;
  guess.problem.passiveFiberForce = options.passiveFiberForces;
  guess.problem.activationExponent = 2.0;
  guess.solver.kind = SolverKind::Fast;
  guess.checkFeasibility = false;
  const StaticOptimizationTrialResult sor = solveStaticOptimization(model, frames, guess);
  out.staticActivation.resize(P, nm);
  Eigen::MatrixXd guessActivation(P, nm), guessForce = Eigen::MatrixXd::Zero(P, nm);
  Eigen::VectorXd x0 = Eigen::VectorXd::Zero(problem.numVariables());
  for (int p = 0; p < P; ++p) {
    const StaticOptimizationFrameResult& r = sor.frames[p];
    const bool usable = r.activations.size() == nm && r.activations.allFinite();
    for (int i = 0; i < nm; ++i) {
      out.staticActivation(p, i) = usable ? r.activations[i] : std::nan("");
      guessActivation(p, i) =
          std::clamp(usable ? r.activations[i] : 0.05, o.minActivation[i], o.maxActivation[i]);
      if (usable && r.forces.size() == nm)
        guessForce(p, i) = r.forces[i] / o.muscles[i].maxIsometricForce;
    }
    if (usable && r.reserves.size() + r.bodyActuators.size() == nres) {
      Eigen::VectorXd forces(nres);
      forces << r.reserves, r.bodyActuators;
      for (int k = 0; k < nres; ++k)
        if (!problem.isEliminated(k))
          x0[problem.reserve(p, k)] =
              std::clamp(forces[k] / strengths[k], o.reserveMin[k], o.reserveMax[k]);
    }
  }
  completeInitialGuess(problem, guessActivation, guessForce, x0);
  out.setupSeconds = elapsed(setupStart);

  // the solve
  const std::unique_ptr<Optimizer> ipopt = makeOptimizer("ipopt");
  const auto solveStart = std::chrono::steady_clock::now();
  const std::clock_t cpuStart = std::clock();
  SolveOptions solve = options.solve;
  const double convexUntil = options.convexHessianUntilBarrier;
  // Ipopt's derivative checker compares the Hessian with differences: it gets the exact one
  problem.setHessianMode(std::isinf(convexUntil) || options.solve.derivativeTest
                             ? HessianMode::Exact
                             : HessianMode::ConvexBlocks);
  solve.onIteration = [&](const IterationReport& report) {
    // Ipopt evaluates iteration k's Hessian before reporting k, so the switch acts from k + 1
    if (report.barrier < convexUntil) problem.setHessianMode(HessianMode::Exact);
    if (options.solve.onIteration) options.solve.onIteration(report);
  };
  out.solve = ipopt->solve(problem, x0, solve);
  out.solveCpuSeconds = static_cast<double>(std::clock() - cpuStart) / CLOCKS_PER_SEC;
  out.solveSeconds = elapsed(solveStart);

  // results per point
  const Eigen::VectorXd& x = out.solve.x;
  out.objective = problem.calcObjectiveParts(x);
  out.activation.resize(P, nm);
  out.excitation.resize(P, nm);
  out.tendonForce.resize(P, nm);
  out.normTendonForce.resize(P, nm);
  out.fiberLength.resize(P, nm);
  out.fiberVelocity.resize(P, nm);
  out.reserves.resize(P, nres);
  std::map<int, UnmatchedCoordinate> unmatched;
  for (int p = 0; p < P; ++p) {
    const Eigen::VectorXd force = problem.calcTendonForces(x, p);
    const std::vector<FiberState> fibers = problem.calcFibers(x, p);
    for (int i = 0; i < nm; ++i) {
      out.activation(p, i) = x[problem.activation(p, i)];
      out.excitation(p, i) = x[problem.excitation(p, i)];
      out.tendonForce(p, i) = force[i];
      out.normTendonForce(p, i) = force[i] / o.muscles[i].maxIsometricForce;
      out.fiberLength(p, i) = fibers[i].length;
      out.fiberVelocity(p, i) = fibers[i].velocity;
    }
    for (int k = 0; k < nres; ++k) out.reserves(p, k) = strengths[k] * problem.calcReserve(x, p, k);
    const Eigen::VectorXd res = problem.calcTorqueResiduals(x, p);
    for (Eigen::Index r = 0; r < res.size(); ++r) {
      const double v = std::abs(res[r]);
      out.maxTorqueResidual = std::max(out.maxTorqueResidual, v);
      if (!(v <= options.unmatchedTolerance)) {
        UnmatchedCoordinate& u = unmatched[out.rowCoordinates[r]];
        u.coordinate = out.rowCoordinates[r];
        u.times.push_back(times[p]);
        u.worst = std::max(u.worst, v);
      }
    }
  }
  for (const auto& entry : unmatched) out.unmatched.push_back(entry.second);
  out.maxEquilibriumResidual = problem.calcMaxEquilibriumResidual(x);
  return out;
}

}  // namespace sinew
