// shortest_double.cpp: see shortest_double.h. x = c·2^q with c < 2^53; the values that round to
// x under round-to-nearest-even fill [x − δ⁻, x + δ⁺], δ⁺ = 2^(q−1) and δ⁻ the same (half of
// 2^(q−1) when c = 2^52: the gap below a power of two is half as wide), both ends inside when c is
// even. With C = 4c the three points x − δ⁻, x, x + δ⁺ are (C − 2 or C − 1, C, C + 2)·2^(q−2),
// and times 10^s they are numerators (·5^s) over 2^S, S = −(q − 2 + s): exact in 128 bits.
#include "base/shortest_double.h"

#include <charconv>
#include <cstdint>
#include <cstring>

namespace sinew::text {
namespace {

__extension__ typedef unsigned __int128 Uint128;

/** 5^s for s = 0 ... 31 (5^31 < 2^72). */
struct Powers5 {
  Uint128 value[32];
  constexpr Powers5() : value() {
    Uint128 p = 1;
    for (int s = 0; s < 32; ++s, p *= 5) value[s] = p;
  }
};
constexpr Powers5 kPowers5;

/** "00" "01" ... "99": two digits per division by 100. */
struct DigitPairs {
  char text[200];
  constexpr DigitPairs() : text() {
    for (int k = 0; k < 100; ++k) {
      text[2 * k] = static_cast<char>('0' + k / 10);
      text[2 * k + 1] = static_cast<char>('0' + k % 10);
    }
  }
};
constexpr DigitPairs kDigitPairs;

/** Writes the decimal digits of m < 10^18 to end at `end` and returns where they start. The low
 * eight digits and the rest are two independent 32-bit division chains, cheaper than one 64-bit
 * chain. */
char* writeDigits(char* end, std::uint64_t m) {
  std::uint32_t high = static_cast<std::uint32_t>(m / 100000000);
  std::uint32_t low = static_cast<std::uint32_t>(m % 100000000);
  if (high > 0) {
    for (int k = 6; k >= 0; k -= 2, low /= 100)
      std::memcpy(end - 8 + k, kDigitPairs.text + 2 * (low % 100), 2);
    end -= 8;
    low = high;
  }
  for (; low >= 100; low /= 100) {
    end -= 2;
    std::memcpy(end, kDigitPairs.text + 2 * (low % 100), 2);
  }
  if (low >= 10) {
    end -= 2;
    std::memcpy(end, kDigitPairs.text + 2 * low, 2);
  } else {
    *--end = static_cast<char>('0' + low);
  }
  return end;
}

/** floor(e·log10 2) for |e| <= 1650 (78913 / 2^18 = 0.3010292..., the multiplier of Adams
 * 2018); a wrong value would show in the comparison with std::to_chars. */
constexpr int floorLog10Pow2(int e) { return (e * 78913) >> 18; }

// the binary exponents floor(log2 |x|) handled here: s = 16 − floor(e·log10 2) stays in 0 ... 31
// (5^s < 2^72, so that 4c·5^s < 2^127)
constexpr int kMinExponent = -49, kMaxExponent = 56;
static_assert(16 - floorLog10Pow2(kMinExponent) == 31 && 16 - floorLog10Pow2(kMaxExponent) == 0);
static_assert(floorLog10Pow2(kMinExponent - 1) == -16 && floorLog10Pow2(kMaxExponent + 1) == 17);

}  // namespace

char* writeShortest(char* first, double x) {
  std::uint64_t bits;
  std::memcpy(&bits, &x, sizeof bits);
  const int biased = static_cast<int>((bits >> 52) & 0x7ff);
  const int e2 = biased - 1023;
  // zero, subnormals, inf, NaN and the magnitudes outside the exact 128-bit range
  if (biased == 0 || e2 < kMinExponent || e2 > kMaxExponent)
    return std::to_chars(first, first + kMaxShortestChars, x).ptr;
  const std::uint64_t fraction = bits & ((std::uint64_t{1} << 52) - 1);
  const std::uint64_t c = fraction | (std::uint64_t{1} << 52);
  const bool inclusive = (c & 1) == 0;
  const int k10 = floorLog10Pow2(e2);
  const int s = 16 - k10;                // x·10^s in [1e16, 2e17): 17 digits always suffice
  const int shift = -(e2 - 52 - 2 + s);  // S: the numerators are over 2^S
  const Uint128 p5 = kPowers5.value[s];
  const Uint128 mid = static_cast<Uint128>(4 * c) * p5;
  const Uint128 low = mid - (fraction == 0 ? p5 : 2 * p5), high = mid + 2 * p5;

  // the integers [lo, hi] inside the scaled interval, x·10^s's integer part t and how its
  // fraction compares with 1/2 (-1, 0, 1)
  std::uint64_t lo, hi, t;
  int fractionVsHalf = -1;
  bool fractionZero = true;
  if (shift > 0) {
    const Uint128 mask = (Uint128{1} << shift) - 1;
    // ceil(low / 2^S) when inclusive, else floor + 1; floor(high / 2^S), else ceil − 1 (no
    // branch: the last bit of c is a coin toss)
    const Uint128 roundLow = inclusive ? mask : 0, roundHigh = inclusive ? 0 : mask;
    lo = static_cast<std::uint64_t>((low + roundLow) >> shift) + (inclusive ? 0 : 1);
    hi = static_cast<std::uint64_t>((high + roundHigh) >> shift) - (inclusive ? 0 : 1);
    t = static_cast<std::uint64_t>(mid >> shift);
    const Uint128 rest = mid & mask, half = Uint128{1} << (shift - 1);
    fractionZero = rest == 0;
    fractionVsHalf = rest < half ? -1 : rest == half ? 0 : 1;
  } else {
    lo = static_cast<std::uint64_t>(low << -shift) + (inclusive ? 0 : 1);
    hi = static_cast<std::uint64_t>(high << -shift) - (inclusive ? 0 : 1);
    t = static_cast<std::uint64_t>(mid << -shift);
  }

  // the largest 10^j with a multiple in [lo, hi] gives the fewest digits; a and b bound the
  // multiples (ceil(lo / 10^j), floor(hi / 10^j)), m = floor(t / 10^j), `last` the digit of t
  // removed last and restZero whether all below it (and the fraction) are zero
  std::uint64_t a = lo, b = hi, m = t;
  int j = 0;
  unsigned last = 0;
  bool restZero = fractionZero;
  for (;;) {
    const std::uint64_t a10 = a / 10 + (a % 10 != 0 ? 1 : 0), b10 = b / 10;
    if (a10 > b10) break;
    a = a10;
    b = b10;
    restZero = restZero && last == 0;
    last = static_cast<unsigned>(m % 10);
    m /= 10;
    ++j;
  }
  // the candidate nearest x (ties to even), kept inside the interval
  const int vsHalf = j == 0 ? fractionVsHalf : last > 5 ? 1 : last < 5 ? -1 : restZero ? 0 : 1;
  if (vsHalf > 0 || (vsHalf == 0 && (m & 1) != 0)) ++m;
  if (m < a) m = a;
  if (m > b) m = b;

  // m·10^k in std::to_chars' notation: fixed unless scientific is shorter (a tie is fixed),
  // built in `text` with fixed-size copies (the buffers leave room), then copied out at once
  char digitBuffer[40];
  char* const end = digitBuffer + 20;
  const char* d = writeDigits(end, m);
  const int n = static_cast<int>(end - d), k = j - s;
  const int exponent = k + n - 1;  // of the first digit, |exponent| <= 17 here
  const int scientificLength = n + (n > 1 ? 1 : 0) + 4;
  const int fixedLength = k >= 0 ? n + k : n + k > 0 ? n + 1 : 2 - k;
  char text[48];
  char* o = text;
  if (bits >> 63) *o++ = '-';
  int length;
  if (fixedLength <= scientificLength && k > 0) {
    // trailing zeros: std::to_chars prints x's exact integer value there, as printf's %.0f
    // would, with as many digits (x is an integer: below 2^53 the multiple of 10 inside x's
    // interval is a double, so it is x; above, every double is)
    const char* w = writeDigits(end, e2 >= 52 ? c << (e2 - 52) : c >> (52 - e2));
    std::memcpy(o, w, 20);
    length = static_cast<int>(end - w);
  } else if (fixedLength <= scientificLength && k == 0) {
    std::memcpy(o, d, 20);
    length = n;
  } else if (fixedLength <= scientificLength && n + k > 0) {
    const int whole = n + k;
    std::memcpy(o, d, 20);
    o[whole] = '.';
    std::memcpy(o + whole + 1, d + whole, 20);
    length = n + 1;
  } else if (fixedLength <= scientificLength) {
    // 0.000ddd: at most three zeros after the point, else scientific is shorter
    std::memcpy(o, "0.000", 5);
    std::memcpy(o + 2 - k - n, d, 20);
    length = 2 - k;
  } else {
    o[0] = d[0];
    o[1] = '.';
    std::memcpy(o + 2, d + 1, 20);
    char* e = o + (n > 1 ? n + 1 : 1);
    e[0] = 'e';
    e[1] = exponent < 0 ? '-' : '+';
    std::memcpy(e + 2, kDigitPairs.text + 2 * (exponent < 0 ? -exponent : exponent), 2);
    length = scientificLength;
  }
  length += static_cast<int>(o - text);
  std::memcpy(first, text, kMaxShortestChars);
  return first + length;
}

}  // namespace sinew::text
