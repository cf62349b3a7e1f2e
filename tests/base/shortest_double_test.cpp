// shortest_double_test.cpp: writeShortest against its two references: std::to_chars (the same
// characters: C++17 fixes the digits, shortest then nearest, and the notation) and strtod (the
// text reads back to the identical bits, -0 included). Millions of doubles: uniform bit patterns
// (every exponent, subnormals, inf, NaN), the fast path's exponent range and its edges, powers
// of ten and of two with their neighbours, whole numbers around 2^53, and decimals one digit past
// the shortest length that end in 5 (the nearest-candidate rounding). Exact equality throughout:
// both references are exact.
#include "base/shortest_double.h"

#include <gtest/gtest.h>

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>

namespace sinew {
namespace {

std::uint64_t bitsOf(double x) {
  std::uint64_t b;
  std::memcpy(&b, &x, sizeof b);
  return b;
}

double fromBits(std::uint64_t b) {
  double x;
  std::memcpy(&x, &b, sizeof x);
  return x;
}

/** Empty when writeShortest(x) is to_chars' text and reads back to x's bits; else what differs. */
std::string check(double x) {
  char ours[text::kMaxShortestChars + 8], theirs[64];
  std::memset(ours, '#', sizeof ours);
  char* end = text::writeShortest(ours, x);
  const std::string got(ours, end), want(theirs, std::to_chars(theirs, theirs + 64, x).ptr);
  if (got.size() > static_cast<size_t>(text::kMaxShortestChars)) return "too long: " + got;
  if (ours[text::kMaxShortestChars] != '#') return "wrote past kMaxShortestChars: " + got;
  if (got != want) return "wrote " + got + ", std::to_chars " + want;
  if (std::isnan(x)) return "";
  const double back = std::strtod(got.c_str(), nullptr);
  if (bitsOf(back) != bitsOf(x)) return got + " reads back as another double";
  return "";
}

/** Runs check over `count` doubles from next(), failing on (and naming) the first few misses. */
template <class Next>
void checkMany(long count, Next next) {
  int failures = 0;
  for (long i = 0; i < count && failures < 5; ++i) {
    const double x = next();
    const std::string what = check(x);
    if (!what.empty()) {
      char hex[40];
      std::snprintf(hex, sizeof hex, "%a", x);
      ADD_FAILURE() << hex << ": " << what;
      ++failures;
    }
  }
}

TEST(ShortestDouble, UniformBitPatterns) {
  // every exponent equally: mostly the to_chars fallback, whose boundaries are checked here
  std::mt19937_64 rng(1);
  checkMany(1000000, [&] { return fromBits(rng()); });
}

TEST(ShortestDouble, TheExactRangeAndItsEdges) {
  // binary exponents -52 ... 60: the 128-bit path (-49 ... 56) and a few either side
  std::mt19937_64 rng(2);
  checkMany(2000000, [&] {
    const std::uint64_t e = 1023 - 52 + rng() % 113;
    return fromBits((rng() & 0x800fffffffffffffULL) | (e << 52));
  });
}

TEST(ShortestDouble, SolverOutputsAndRoundNumbers) {
  // what sinew writes: activations, forces, torques, times on a grid, and short decimals
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> force(-2000.0, 2000.0), unit(0.0, 1.0);
  long i = 0;
  checkMany(1000000, [&] {
    switch (i++ % 4) {
      case 0:
        return force(rng);
      case 1:
        return unit(rng);
      case 2:
        return 0.005 * static_cast<double>(rng() % 100000);
      default:
        return static_cast<double>(static_cast<std::int64_t>(rng() % 2000001) - 1000000) / 1000.0;
    }
  });
}

TEST(ShortestDouble, PowersAndTheirNeighbours) {
  int failures = 0;
  auto around = [&](double x) {
    double below = x, above = x;
    for (int k = 0; k < 4 && failures < 5; ++k) {
      for (double v : {below, above, -below, -above}) {
        const std::string what = check(v);
        if (!what.empty()) {
          ADD_FAILURE() << what;
          ++failures;
        }
      }
      below = std::nextafter(below, 0.0);
      above = std::nextafter(above, INFINITY);
    }
  };
  for (int k = -323; k <= 308; ++k)
    around(std::strtod(("1e" + std::to_string(k)).c_str(), nullptr));
  for (int k = -1074; k <= 1023; ++k) around(std::ldexp(1.0, k));
  around(0.0);
  around(std::numeric_limits<double>::max());
  around(std::numeric_limits<double>::min());  // the smallest normal, and subnormals below
}

TEST(ShortestDouble, WholeNumbersAroundTwoToThe53) {
  // above 2^53 not every integer is a double and fixed notation prints the exact value
  std::mt19937_64 rng(4);
  checkMany(1000000, [&] {
    const int e = 50 + static_cast<int>(rng() % 12);
    return std::ldexp(1.0, e) + static_cast<double>(rng() % (std::uint64_t{1} << e));
  });
}

TEST(ShortestDouble, DecimalsEndingInFivePastTheShortestLength) {
  // d.ddd...d5 with 16 or 17 digits before the 5: x sits near the middle between two shortest
  // candidates, where the nearest one must be chosen (an exact tie cannot occur for a double: it
  // would need x ≡ 5·10^(j−1) mod 10^j with ulp >= 10^j, impossible as 2^j then divides x)
  std::mt19937_64 rng(5);
  checkMany(500000, [&] {
    std::string s = std::to_string(1 + rng() % 9) + ".";
    const int digits = 15 + static_cast<int>(rng() % 2);
    for (int k = 0; k < digits; ++k) s += static_cast<char>('0' + rng() % 10);
    s += "5e" + std::to_string(static_cast<int>(rng() % 40) - 20);
    return std::strtod(s.c_str(), nullptr);
  });
}

TEST(ShortestDouble, RandomBytesProperty) {
  // fuzz-style: doubles from arbitrary byte strings (bit patterns, ratios of integers, scaled
  // integers), each checked for the two properties
  std::mt19937_64 rng(6);
  long i = 0;
  checkMany(1000000, [&] {
    const std::uint64_t a = rng(), b = rng() | 1;
    switch (i++ % 3) {
      case 0:
        return fromBits(a);
      case 1:
        return static_cast<double>(a >> (a % 64)) / static_cast<double>(b >> (b % 64));
      default:
        return std::ldexp(static_cast<double>(a >> 11), static_cast<int>(b % 200) - 150);
    }
  });
}

}  // namespace
}  // namespace sinew
