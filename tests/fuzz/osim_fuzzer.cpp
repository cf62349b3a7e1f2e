// osim_fuzzer.cpp: the OpenSim .osim importer and Model::build on arbitrary bytes; refusals must
// be InputError.
#include "model/model.h"
#include "model/osim_reader.h"

#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return sinew::fuzz::expectOnlyInputErrors(
      [&] { sinew::Model model(sinew::parseOsim(sinew::fuzz::text(data, size), "fuzz.osim")); });
}
