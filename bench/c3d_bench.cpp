// c3d_bench.cpp: reading a C3D file (issue 17 item 4: walking2.c3d in <= 20 ms; OpenSim's test
// budgets 200 ms). BM_ReadWalking2 reads the file from disk and decodes it (1249 frames, 44
// markers, 12 analog channels at 2000 Hz); BM_ParseWalking2 decodes bytes already in memory;
// BM_ForcePlatesWalking2 computes both plates' force, moments and COP over every analog sample.
// Data: ../shared/data/c3d/walking2.c3d (opensim-core, Apache-2.0).
#include "capture/io/c3d.h"
#include "capture/io/c3d_force_plates.h"

#include <benchmark/benchmark.h>

#include <fstream>
#include <iterator>

namespace {

const std::string kWalking2 = std::string(SINEW_SOURCE_DIR) + "/../shared/data/c3d/walking2.c3d";

void BM_ReadWalking2(benchmark::State& state) {
  for (auto _ : state) {
    const sinew::C3dData data = sinew::readC3d(kWalking2);
    benchmark::DoNotOptimize(data.points.data());
  }
}
BENCHMARK(BM_ReadWalking2)->Unit(benchmark::kMillisecond);

void BM_ParseWalking2(benchmark::State& state) {
  std::ifstream in(kWalking2, std::ios::binary);
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                        std::istreambuf_iterator<char>());
  for (auto _ : state) {
    const sinew::C3dData data = sinew::parseC3d(bytes.data(), bytes.size(), "walking2.c3d");
    benchmark::DoNotOptimize(data.points.data());
  }
  state.counters["bytes"] = static_cast<double>(bytes.size());
}
BENCHMARK(BM_ParseWalking2)->Unit(benchmark::kMillisecond);

void BM_ForcePlatesWalking2(benchmark::State& state) {
  const sinew::C3dData data = sinew::readC3d(kWalking2);
  const auto plates = sinew::readForcePlates(data);
  for (auto _ : state) {
    for (const auto& plate : plates) {
      const auto series = sinew::calcForcePlateSeries(data, plate);
      benchmark::DoNotOptimize(series.cop.data());
    }
  }
  state.counters["samples"] = static_cast<double>(data.analog.rows());
}
BENCHMARK(BM_ForcePlatesWalking2)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
