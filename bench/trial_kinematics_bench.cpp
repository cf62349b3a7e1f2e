// trial_kinematics_bench.cpp: the trial-kinematics stage of `sinew solve wholebody demo` (901
// frames, 114 coordinates, 10 three-axis accelerometers), whole and by part. Target: ≤ 50 µs per
// frame for the whole stage (issue 15).
// - BM_TrialKinematics/fusion:1: calcTrialKinematics as `sinew solve` runs it (us_per_frame);
//   fusion:0 the same without the accelerometers (filter and splines only).
// - BM_FusionFrame: one frame's calcKinematics + estimateAccelerations (with its diagnostics).
// - BM_FusionSolve: estimateAccelerations alone at a realised frame; diagnostics:1 with the
//   posterior variance and the rank, diagnostics:0 as trial kinematics runs it.
// The trial is synthesised once, outside the timings. Run with --benchmark_format=json;
// scripts/bench stores the JSON in results/bench/.
#include "capture/accelerometers.h"
#include "capture/demo_trial.h"
#include "capture/trial_kinematics.h"
#include "model/kinematics.h"
#include "model/model_yaml.h"

#include <benchmark/benchmark.h>

#include <memory>

namespace sinew {
namespace {

struct Setup {
  std::unique_ptr<Model> model;
  Trial trial;
  TrialKinematics kinematics;
};

const Setup& setup() {
  static const Setup s = [] {
    Setup out;
    out.model = loadModel("wholebody");
    out.trial = makeDemoTrial(*out.model);
    TrialKinematicsOptions noFusion;
    noFusion.useAccelerometers = false;
    out.kinematics = calcTrialKinematics(*out.model, out.trial, noFusion);
    return out;
  }();
  return s;
}

void BM_TrialKinematics(benchmark::State& state) {
  const Setup& s = setup();
  TrialKinematicsOptions options;
  options.useAccelerometers = state.range(0) != 0;
  int frames = 0;
  for (auto _ : state) {
    const TrialKinematics k = calcTrialKinematics(*s.model, s.trial, options);
    frames = k.numFrames();
    benchmark::DoNotOptimize(k.udot.data());
  }
  state.counters["frames"] = frames;
  state.counters["us_per_frame"] = benchmark::Counter(
      1e-6 * frames, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_TrialKinematics)->ArgName("fusion")->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond);

/** Frame k's accelerometer readings (the trial's samples at the frame times). */
Eigen::VectorXd readings(const Setup& s, int k) {
  return s.trial.accelerometers.data
      .row(k + s.trial.accelerometers.time.size() / 2 - s.kinematics.numFrames() / 2)
      .transpose();
}

void BM_FusionFrame(benchmark::State& state) {
  const Setup& s = setup();
  Workspace ws(*s.model);
  const int k = s.kinematics.numFrames() / 2;
  const Eigen::VectorXd q = s.kinematics.q.row(k).transpose(),
                        u = s.kinematics.u.row(k).transpose(),
                        udot = s.kinematics.udot.row(k).transpose(), r = readings(s, k);
  for (auto _ : state) {
    calcKinematics(*s.model, ws, q, u);
    benchmark::DoNotOptimize(estimateAccelerations(*s.model, ws, r, udot, FusionOptions{}).udot);
  }
}
BENCHMARK(BM_FusionFrame)->Unit(benchmark::kMicrosecond);

void BM_FusionSolve(benchmark::State& state) {
  const Setup& s = setup();
  Workspace ws(*s.model);
  const int k = s.kinematics.numFrames() / 2;
  calcKinematics(*s.model, ws, s.kinematics.q.row(k).transpose(),
                 s.kinematics.u.row(k).transpose());
  const Eigen::VectorXd udot = s.kinematics.udot.row(k).transpose(), r = readings(s, k);
  FusionOptions options;
  options.diagnostics = state.range(0) != 0;
  for (auto _ : state)
    benchmark::DoNotOptimize(estimateAccelerations(*s.model, ws, r, udot, options).udot);
}
BENCHMARK(BM_FusionSolve)->ArgName("diagnostics")->Arg(1)->Arg(0)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace sinew

BENCHMARK_MAIN();
