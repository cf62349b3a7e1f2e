// shortest_double_fuzzer.cpp: text::writeShortest on every double libFuzzer can make of 8 bytes
// (each 8-byte group of the input is one double's bits): its text must be std::to_chars' and read
// back through strtod to the same bits (-0 and NaN's sign included); a miss aborts with both texts.
#include "base/shortest_double.h"

#include <charconv>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  for (size_t at = 0; at + 8 <= size; at += 8) {
    std::uint64_t bits;
    std::memcpy(&bits, data + at, sizeof bits);
    double x;
    std::memcpy(&x, &bits, sizeof x);
    char ours[sinew::text::kMaxShortestChars], theirs[64];
    const std::string got(ours, sinew::text::writeShortest(ours, x));
    const std::string want(theirs, std::to_chars(theirs, theirs + sizeof theirs, x).ptr);
    const double back = std::strtod(got.c_str(), nullptr);
    std::uint64_t backBits;
    std::memcpy(&backBits, &back, sizeof backBits);
    if (got != want || (x == x && backBits != bits)) {
      std::fprintf(stderr, "writeShortest(%a) wrote '%s', std::to_chars '%s'\n", x, got.c_str(),
                   want.c_str());
      std::abort();
    }
  }
  return 0;
}
