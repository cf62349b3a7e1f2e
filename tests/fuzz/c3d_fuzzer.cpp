// c3d_fuzzer.cpp: libFuzzer target for the C3D reader (capture/io/c3d.h) and the force plates
// read from what it returns (capture/io/c3d_force_plates.h). Any input must either parse or throw
// InputError: a crash, hang, sanitizer report or any other exception is a bug. Seeds:
// tests/fuzz/corpus/c3d/ (small files from the writer in every processor format and storage,
// and a truncated copy of a real file).
#include "capture/io/c3d.h"
#include "capture/io/c3d_force_plates.h"
#include "model/errors.h"

#include <cstddef>
#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const sinew::C3dData c3d = sinew::parseC3d(data, size, "fuzz.c3d");
    for (const auto& plate : sinew::readForcePlates(c3d)) {
      sinew::calcForcePlateSeries(c3d, plate);
    }
  } catch (const sinew::InputError&) {
    // bad input, reported as it should be
  }
  return 0;
}
