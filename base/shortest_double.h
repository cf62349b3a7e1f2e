// shortest_double.h: a double in the shortest decimal text that reads back to it, fast.
// writeShortest writes exactly the characters std::to_chars(first, last, x) writes (C++17
// [charconv.to.chars]: the fewest significant digits that round-trip under round-to-nearest-even,
// of those the closest to x; then fixed or scientific notation, whichever is shorter, fixed on a
// tie), in about three quarters of libstdc++'s time (bench/sto_writer_bench.cpp).
// The method is exact integer arithmetic, not an approximation with a proof: for
// 2^-49 <= |x| < 2^57 (1.8e-15 to 1.4e17) the rounding interval of x = c·2^q, scaled by 10^s
// into [1e16, 2e17), has bounds c'·5^s / 2^(−q−s) whose numerators fit 128 bits (c' < 2^55,
// 5^s < 2^72 for s <= 31), so the digit search (the largest power of ten with a multiple inside
// the interval, the shortest-output property of Steele and White 1990 and of Ryu, Adams 2018)
// compares exact integers. Other magnitudes (rare in sinew's outputs), zero, subnormals, inf and
// NaN go to std::to_chars.
#pragma once

namespace sinew::text {

/** The most characters writeShortest writes ("-2.2250738585072014e-308"). */
inline constexpr int kMaxShortestChars = 24;

/** Writes x at first as std::to_chars(first, last, x) would and returns the end of the text.
 * first must have room for kMaxShortestChars: all of them may be written (one fixed-size copy),
 * whatever the text's length. */
char* writeShortest(char* first, double x);

}  // namespace sinew::text
