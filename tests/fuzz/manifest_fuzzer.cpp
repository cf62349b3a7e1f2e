// manifest_fuzzer.cpp: the trial manifest reader (capture/TRIAL_FORMAT.md) on arbitrary bytes.
// The manifest sits in tests/fuzz/corpus/manifest_files/, which holds small data files its seeds
// name, so accepted manifests reach the data readers too; refusals must be InputError.
#include "capture/trial.h"

#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return sinew::fuzz::expectOnlyInputErrors([&] {
    sinew::parseTrialManifest(
        sinew::fuzz::text(data, size),
        std::string(SINEW_SOURCE_DIR) + "/tests/fuzz/corpus/manifest_files/trial.yaml");
  });
}
