// csv_fuzzer.cpp: the .csv tables reader on arbitrary bytes; refusals must be InputError.
#include "capture/io/csv.h"

#include "tests/fuzz/fuzz_input.h"

#include <sstream>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return sinew::fuzz::expectOnlyInputErrors([&] {
    std::istringstream in(sinew::fuzz::text(data, size));
    sinew::parseCsv(in, "fuzz.csv");
  });
}
