// calibration_fuzzer.cpp: the calibration.json reader of `sinew solve --calibration` on
// arbitrary bytes, against the built-in arm2_6m model (built once); refusals must be InputError.
#include "app/calibration_file.h"
#include "model/model_yaml.h"

#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const auto model = sinew::loadModel("arm2_6m");
  return sinew::fuzz::expectOnlyInputErrors([&] {
    sinew::app::parseCalibrationFile(sinew::fuzz::text(data, size), "fuzz_calibration.json",
                                     *model);
  });
}
