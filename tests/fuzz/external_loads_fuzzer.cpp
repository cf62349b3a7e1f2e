// external_loads_fuzzer.cpp: the OpenSim ExternalLoads XML reader on arbitrary bytes; refusals
// must be InputError.
#include "capture/opensim_data.h"

#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return sinew::fuzz::expectOnlyInputErrors(
      [&] { sinew::parseExternalLoads(sinew::fuzz::text(data, size), "fuzz_loads.xml"); });
}
