// live_bench.cpp: the viewer's live mode (server/live.h) on the wholebody model (114 DOF, 300
// muscles), one thread: posture control and static optimisation at 100 Hz, CVODES between.
//   BM_Live/standing/push/stiffness
//                           1 s of simulated time per iteration from the default standing pose,
//                           pelvis fixed (0) or standing on the floor (1), at rest (0) or with
//                           the right wrist pulled 8 cm forward by the cursor spring (1), at the
//                           least-effort setting (1) or with the impedance problem asking for
//                           muscle stiffness of twice the controller's on every joint (3), with
//                           self-collision on. Counters: real_time_factor, simulated seconds per
//                           wall second (>= 1 is real time, the target);
//                           cpu_real_time_factor, per CPU second of this thread (what the
//                           machine's load does not change); help_share, the non-muscle share of
//                           the generalised forces at the end; self_contacts, segment contacts at
//                           the end; collision_pairs, segment pairs that may collide.
// Run with --benchmark_format=json; scripts/bench stores the JSON in results/bench/.
#include "model/kinematics.h"
#include "model/model_yaml.h"
#include "server/live.h"

#include <benchmark/benchmark.h>

#include <chrono>
#include <ctime>
#include <memory>

namespace sinew {
namespace {

double threadCpuSeconds() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

const Model& wholebody() {
  static const std::unique_ptr<Model> model = loadModel("wholebody");
  return *model;
}

void BM_Live(benchmark::State& state) {
  const Model& model = wholebody();
  LiveOptions options;
  options.standing = state.range(0) != 0;
  LiveSimulation live(model, model.defaultQ(), options);
  live.setStiffness(static_cast<double>(state.range(2)));
  if (state.range(1) != 0) {
    Workspace ws(model);
    calcPositionKinematics(model, ws, live.q(), live.u());
    Push push;
    push.segment = model.findSegment("carpus_r");
    push.target = calcPointPosition(ws, push.segment, push.p_B) + Eigen::Vector3d(0.08, 0, 0);
    live.setPush(push);
  }
  double simulated = 0.0, wall = 0.0, cpu = 0.0;
  long failures = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = threadCpuSeconds();
    if (!live.advance(1.0)) ++failures;
    cpu += threadCpuSeconds() - c0;
    wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    simulated += 1.0;
  }
  state.counters["real_time_factor"] = simulated / wall;
  state.counters["cpu_real_time_factor"] = simulated / cpu;
  state.counters["self_contacts"] = static_cast<double>(live.selfContacts().size());
  state.counters["collision_pairs"] = live.selfCollision() ? live.selfCollision()->numPairs() : 0.0;
  state.counters["failures"] = static_cast<double>(failures);
  state.counters["help_share"] = live.helpShare();
  const IntegratorStats st = live.integratorStats();
  state.counters["rhs_per_s"] = static_cast<double>(st.rhsEvaluations) / simulated;
  state.counters["steps_per_s"] = static_cast<double>(st.steps) / simulated;
  state.counters["jacobians_per_s"] = static_cast<double>(st.jacobianEvaluations) / simulated;
  state.counters["newton_failures_per_s"] = static_cast<double>(st.newtonFailures) / simulated;
  state.counters["cvodes_cpu_fraction"] = st.cpuSeconds / simulated;
}
BENCHMARK(BM_Live)
    ->ArgsProduct({{0, 1}, {0, 1}, {1, 3}})
    ->ArgNames({"standing", "push", "stiffness"})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3);

}  // namespace
}  // namespace sinew

BENCHMARK_MAIN();
