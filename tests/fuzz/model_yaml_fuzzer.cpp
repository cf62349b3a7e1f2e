// model_yaml_fuzzer.cpp: the YAML model reader and Model::build on arbitrary bytes. A document the
// reader accepts is built (validateDescription, then Simbody), so the plausibility bounds and
// every check between the reader and Simbody's own assertions are exercised; refusals must be
// InputError.
#include "model/model.h"
#include "model/model_yaml.h"

#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return sinew::fuzz::expectOnlyInputErrors([&] {
    sinew::Model model(sinew::parseModelYaml(sinew::fuzz::text(data, size), "fuzz.yaml"));
  });
}
