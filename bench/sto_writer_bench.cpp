// sto_writer_bench.cpp: writing the per-frame outputs of `sinew solve wholebody demo` (issue 15
// item 1: output writing <= 10 us per frame). BM_WholebodyOutputs writes the four files of a
// 901-frame solve (activations and forces of the 300 muscles, a reserve and a torque per
// coordinate) through StoWriter into a scratch folder, committed, as the command does;
// BM_WholebodyRowFormatting formats the same rows into memory only (shortest round-trip form,
// base/shortest_double.h), the floor of the former; BM_WholebodyValueFormatting/formatter:0 and
// :1 format the values alone by std::to_chars and by text::writeShortest. Values are full-precision
// doubles (17 significant digits, as solver output is), the costliest case for shortest-form
// formatting. us_per_frame is CPU time per frame (Google Benchmark divides rate counters by CPU
// time).
#include "base/shortest_double.h"
#include "base/text.h"
#include "capture/io/sto_writer.h"
#include "capture/io/text_fields.h"
#include "model/model_yaml.h"

#include <benchmark/benchmark.h>
#include <unistd.h>

#include <charconv>
#include <filesystem>
#include <random>

namespace {

constexpr int kFrames = 901;  // the demo trial's frames

struct Outputs {
  std::vector<std::string> muscles, coordinates;
  Eigen::MatrixXd activations, forces, reserves, torques;  // one column per frame
};

Outputs wholebodyOutputs() {
  const auto model = sinew::loadModel("wholebody");
  Outputs o;
  o.muscles = model->muscles().names;
  for (const auto& c : model->coordinates()) o.coordinates.push_back(c.name);
  std::mt19937 random(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto fill = [&](Eigen::Index rows, double scale) {
    Eigen::MatrixXd m(rows, kFrames);
    for (double& v : m.reshaped()) v = scale * (2.0 * unit(random) - 1.0);
    return m;
  };
  o.activations = fill(model->nm(), 1.0).cwiseAbs();
  o.forces = fill(model->nm(), 2000.0).cwiseAbs();
  o.reserves = fill(model->nu(), 5.0);
  o.torques = fill(model->nu(), 300.0);
  return o;
}

void BM_WholebodyOutputs(benchmark::State& state) {
  const Outputs o = wholebodyOutputs();
  const std::string dir =
      std::filesystem::temp_directory_path() / ("sinew_sto_bench_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  for (auto _ : state) {
    sinew::StoWriter activations(dir + "/activations.sto", {"activations"}, o.muscles);
    sinew::StoWriter forces(dir + "/forces.sto", {"forces"}, o.muscles);
    sinew::StoWriter reserves(dir + "/reserves.sto", {"reserves"}, o.coordinates);
    sinew::StoWriter torques(dir + "/torques.sto", {"inverse_dynamics"}, o.coordinates);
    for (int f = 0; f < kFrames; ++f) {
      const double t = 0.005 * f;
      activations.append(t, o.activations.col(f));
      forces.append(t, o.forces.col(f));
      reserves.append(t, o.reserves.col(f));
      torques.append(t, o.torques.col(f));
    }
    for (sinew::StoWriter* w : {&activations, &forces, &reserves, &torques}) w->finish();
  }
  std::filesystem::remove_all(dir);
  state.SetItemsProcessed(state.iterations() * kFrames);
  state.counters["values_per_frame"] =
      static_cast<double>(2 * o.muscles.size() + 2 * o.coordinates.size());
  state.counters["us_per_frame"] = benchmark::Counter(
      1e-6 * kFrames, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_WholebodyOutputs)->Unit(benchmark::kMillisecond);

void BM_WholebodyRowFormatting(benchmark::State& state) {
  const Outputs o = wholebodyOutputs();
  std::vector<char> line((o.muscles.size() + 1) * sinew::io_detail::kMaxFieldChars);
  size_t bytes = 0;
  for (auto _ : state) {
    for (int f = 0; f < kFrames; ++f) {
      const double t = 0.005 * f;
      for (const Eigen::MatrixXd* m : {&o.activations, &o.forces, &o.reserves, &o.torques}) {
        const char* end =
            sinew::io_detail::formatRow(line.data(), t, m->col(f).data(), m->rows(), 1, '\t');
        bytes += static_cast<size_t>(end - line.data());
      }
    }
    benchmark::DoNotOptimize(bytes);
  }
  state.SetItemsProcessed(state.iterations() * kFrames);
  state.counters["us_per_frame"] = benchmark::Counter(
      1e-6 * kFrames, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_WholebodyRowFormatting)->Unit(benchmark::kMillisecond);

/** The same frames' values one at a time, by std::to_chars (formatter:0) and by
 * text::writeShortest (formatter:1), which writes the same characters: what replacing the one by
 * the other saves per frame. */
void BM_WholebodyValueFormatting(benchmark::State& state) {
  const Outputs o = wholebodyOutputs();
  const bool ours = state.range(0) != 0;
  char buffer[64];
  size_t bytes = 0;
  for (auto _ : state) {
    for (int f = 0; f < kFrames; ++f) {
      for (const Eigen::MatrixXd* m : {&o.activations, &o.forces, &o.reserves, &o.torques}) {
        for (Eigen::Index k = 0; k < m->rows(); ++k) {
          const double v = (*m)(k, f);
          const char* end = ours ? sinew::text::writeShortest(buffer, v)
                                 : std::to_chars(buffer, buffer + sizeof buffer, v).ptr;
          bytes += static_cast<size_t>(end - buffer);
        }
      }
    }
    benchmark::DoNotOptimize(bytes);
  }
  state.SetItemsProcessed(state.iterations() * kFrames);
  state.counters["us_per_frame"] = benchmark::Counter(
      1e-6 * kFrames, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_WholebodyValueFormatting)
    ->ArgName("formatter")
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
