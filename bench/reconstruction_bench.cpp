// reconstruction_bench.cpp: forward reconstruction of the wholebody demo (114 DOF, 300 muscles)
// from its static-optimisation solution, and the right-hand side's parts.
//   BM_DemoReplay/contact/feedback   the replay of sinew reconstruct --forces recomputed --rtol
//                    1e-4 --atol 1e-6 (forces from activations at the reconstructed state), open
//                    loop or with feedback 10000,200, with the trial's loads (contact 0) or
//                    foot-ground contact (1), over the first 1 s or until the run stops. Counters:
//                    cpu_per_trial_second (CVODES' CPU seconds over the trial seconds integrated: <
//                    1 is faster than real time), trial_seconds, rhs_evaluations, rhs_us (CPU per
//                    right-hand side including its share of the Newton work), and CVODES' steps,
//                    jacobian_evaluations (of M, K, D), newton_iterations, newton_failures and
//                    error_test_failures.
//   BM_DemoReplayCommandTolerances   the same with the command's defaults (rtol 1e-6, atol 1e-8),
//                    feedback 10000,200, the trial's loads, over the first 1 s
//   BM_DemoReplayWholeTrial   that replay over the demo's whole 4.5 s, as `sinew reconstruct
//                    wholebody demo SOLUTION --feedback 10000,200 --forces recomputed` runs it:
//                    issue 15 item 3's target, cpu_per_trial_second <= 0.5
//   BM_Rhs*          one right-hand-side evaluation's parts at a demo frame: realize to Velocity
//                    (calcKinematics), muscle kinematics, muscle forces from activations,
//                    forward dynamics (realize Dynamics + articulated-body solve), contact loads,
//                    the feedback's mass-matrix product, and the Newton terms (M and contact K, D).
// The solution is solved once, outside the timings. Run with --benchmark_format=json;
// scripts/bench stores the JSON in results/bench/.
#include "capture/demo_trial.h"
#include "capture/trial_kinematics.h"
#include "model/dynamics.h"
#include "model/ground_contact.h"
#include "model/kinematics.h"
#include "model/model_yaml.h"
#include "model/moment_arms.h"
#include "problems/muscle_force.h"
#include "problems/reconstruction.h"

#include <benchmark/benchmark.h>

#include <cmath>
#include <limits>
#include <memory>

namespace sinew {
namespace {

constexpr double kReplaySeconds = 1.0;

struct Setup {
  std::unique_ptr<Model> model;
  ReconstructionInput input;
};

/** The demo's solution up to endTime (the whole trial when infinite). */
Setup makeSetup(double endTime) {
  Setup out;
  out.model = loadModel("wholebody");
  const Trial trial = makeDemoTrial(*out.model);
  TrialKinematicsOptions ko;
  if (std::isfinite(endTime)) ko.endTime = endTime + 1e-9;
  const TrialKinematics k = calcTrialKinematics(*out.model, trial, ko);
  const StaticOptimizationTrialResult so =
      solveStaticOptimization(*out.model, makeFrames(k), StaticOptimizationRunOptions{});
  out.input = makeReconstructionInput(*out.model, k, so);
  return out;
}

const Setup& setup() {
  static const Setup s = makeSetup(kReplaySeconds);
  return s;
}

/** Replays the demo with `options` and reports the cost per trial second and CVODES' statistics,
 * as every replay benchmark does. */
void runReplay(benchmark::State& state, const ReconstructionOptions& options,
               const Setup& s = setup()) {
  ReconstructionResult r;
  for (auto _ : state) {
    r = reconstruct(*s.model, s.input, options);
    benchmark::DoNotOptimize(r.overallRmsErrorDeg);
  }
  const Eigen::Index reached = r.replay.time.size();
  const double seconds = reached > 1 ? r.replay.time[reached - 1] - r.replay.time[0] : 0.0;
  const IntegratorStats& st = r.replay.stats;
  state.counters["trial_seconds"] = seconds;
  state.counters["cpu_per_trial_second"] = seconds > 0 ? st.cpuSeconds / seconds : 0.0;
  state.counters["rhs_evaluations"] = static_cast<double>(st.rhsEvaluations);
  state.counters["jacobian_evaluations"] = static_cast<double>(st.jacobianEvaluations);
  state.counters["steps"] = static_cast<double>(st.steps);
  state.counters["newton_iterations"] = static_cast<double>(st.newtonIterations);
  state.counters["newton_failures"] = static_cast<double>(st.newtonFailures);
  state.counters["error_test_failures"] = static_cast<double>(st.errorTestFailures);
  state.counters["rhs_us"] =
      st.rhsEvaluations ? 1e6 * st.cpuSeconds / static_cast<double>(st.rhsEvaluations) : 0.0;
}

void BM_DemoReplay(benchmark::State& state) {
  ReconstructionOptions options;
  options.recomputeForces = true;
  options.contact = state.range(0) != 0;
  options.integrator.relativeTolerance = 1e-4;
  options.integrator.absoluteTolerance = 1e-6;
  if (state.range(1) != 0) {
    options.kp = 10000.0;
    options.kd = 200.0;
  }
  runReplay(state, options);
}
BENCHMARK(BM_DemoReplay)
    ->ArgNames({"contact", "feedback"})
    ->Args({0, 0})
    ->Args({1, 0})
    ->Args({0, 1})
    ->Args({1, 1})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

/** Issue 15 item 3 as `sinew reconstruct wholebody demo SOLUTION --feedback 10000,200 --forces
 * recomputed` runs it: the command's default tolerances (rtol 1e-6, atol 1e-8), the trial's loads,
 * over the first 1 s. Target cpu_per_trial_second ≤ 0.5. */
void BM_DemoReplayCommandTolerances(benchmark::State& state) {
  ReconstructionOptions options;
  options.recomputeForces = true;
  options.kp = 10000.0;
  options.kd = 200.0;
  runReplay(state, options);
}
BENCHMARK(BM_DemoReplayCommandTolerances)->Unit(benchmark::kMillisecond)->Iterations(1);

/** BM_DemoReplayCommandTolerances over the demo's whole 4.5 s (901 frames), the measure. */
void BM_DemoReplayWholeTrial(benchmark::State& state) {
  static const Setup whole = makeSetup(std::numeric_limits<double>::infinity());
  ReconstructionOptions options;
  options.recomputeForces = true;
  options.kp = 10000.0;
  options.kd = 200.0;
  runReplay(state, options, whole);
}
BENCHMARK(BM_DemoReplayWholeTrial)->Unit(benchmark::kMillisecond)->Iterations(1);

/** A demo frame's state in a Workspace, after calcKinematics. */
struct Frame {
  const Model& model;
  Workspace ws;
  Eigen::VectorXd q, u, a;
  explicit Frame(const Setup& s, Eigen::Index k = 100)
      : model(*s.model),
        ws(*s.model),
        q(s.input.qRef.row(k).transpose()),
        u(s.input.uRef.row(k).transpose()),
        a(s.input.activations.row(k).transpose()) {
    calcKinematics(model, ws, q, u);
    calcMuscleKinematics(model, ws);
  }
};

void BM_RhsKinematics(benchmark::State& state) {
  Frame f(setup());
  for (auto _ : state) calcKinematics(f.model, f.ws, f.q, f.u);
}
BENCHMARK(BM_RhsKinematics)->Unit(benchmark::kMicrosecond);

void BM_RhsMuscleKinematics(benchmark::State& state) {
  Frame f(setup());
  for (auto _ : state) calcMuscleKinematics(f.model, f.ws);
}
BENCHMARK(BM_RhsMuscleKinematics)->Unit(benchmark::kMicrosecond);

void BM_RhsMuscleForces(benchmark::State& state) {
  Frame f(setup());
  Eigen::VectorXd active, passive, tau(f.model.nu());
  for (auto _ : state) {
    calcMuscleForceCoefficients(f.model, f.ws, MuscleModel::Linear, active, passive);
    const Eigen::VectorXd F = f.a.cwiseProduct(active) + passive;
    tau.setZero();
    const auto& start = f.model.crossedStart();
    const auto& crossed = f.model.crossed();
    for (int i = 0; i < f.model.nm(); ++i)
      for (int e = start[i]; e < start[i + 1]; ++e)
        tau[crossed[e]] += f.ws.momentArmValues[e] * F[i];
    benchmark::DoNotOptimize(tau.data());
  }
}
BENCHMARK(BM_RhsMuscleForces)->Unit(benchmark::kMicrosecond);

void BM_RhsForwardDynamics(benchmark::State& state) {
  const Setup& s = setup();
  Frame f(s);
  const Eigen::VectorXd tau = Eigen::VectorXd::Zero(f.model.nu());
  const std::vector<ExternalLoad>& loads = s.input.loads[100];
  for (auto _ : state) {
    // the realize-to-Dynamics cache is per state: move q by nothing to invalidate it as CVODES does
    calcKinematics(f.model, f.ws, f.q, f.u);
    benchmark::DoNotOptimize(calcForwardDynamics(f.model, f.ws, tau, loads));
  }
  state.SetLabel("includes calcKinematics");
}
BENCHMARK(BM_RhsForwardDynamics)->Unit(benchmark::kMicrosecond);

void BM_RhsContactLoads(benchmark::State& state) {
  const Setup& s = setup();
  Frame f(s, 0);
  const GroundContact contact =
      fitGroundContact(f.model, f.ws, s.input.loads[0], ContactParameters{}).contact;
  for (auto _ : state) benchmark::DoNotOptimize(calcGroundContactLoads(f.model, f.ws, contact));
}
BENCHMARK(BM_RhsContactLoads)->Unit(benchmark::kMicrosecond);

void BM_RhsFeedbackMassMatrixProduct(benchmark::State& state) {
  Frame f(setup());
  const Eigen::VectorXd e = Eigen::VectorXd::Ones(f.model.nu());
  for (auto _ : state) benchmark::DoNotOptimize(calcMassMatrixTimes(f.model, f.ws, e));
}
BENCHMARK(BM_RhsFeedbackMassMatrixProduct)->Unit(benchmark::kMicrosecond);

void BM_NewtonTerms(benchmark::State& state) {
  const Setup& s = setup();
  Frame f(s, 0);
  const GroundContact contact =
      fitGroundContact(f.model, f.ws, s.input.loads[0], ContactParameters{}).contact;
  for (auto _ : state) {
    Eigen::MatrixXd M = calcMassMatrix(f.model, f.ws);
    Eigen::MatrixXd K = Eigen::MatrixXd::Zero(f.model.nu(), f.model.nu()), D = K;
    addGroundContactTerms(f.model, f.ws, contact, K, D);
    benchmark::DoNotOptimize(M.data());
  }
}
BENCHMARK(BM_NewtonTerms)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace sinew

BENCHMARK_MAIN();
