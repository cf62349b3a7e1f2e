// sto_compare.h: how the OpenSim comparisons measure a difference between two .sto files.
#pragma once

#include "capture/io/sto.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

namespace sinew::test {

/** Largest |ours − reference| over the columns both files have, at matching times (1e-4 s);
 * worstColumn, if given, receives the label where it occurs. Fails the test when fewer than 100
 * values were compared, so a renamed column cannot pass by being skipped. */
inline double maxStoDifference(const std::string& ours, const std::string& reference,
                               std::string* worstColumn = nullptr) {
  const TimeSeries a = readSto(ours), b = readSto(reference);
  double worst = 0.0;
  int compared = 0;
  for (int k = 0; k < a.numSamples(); ++k) {
    int r = 0;
    while (r < b.numSamples() && std::abs(b.time[r] - a.time[k]) > 1e-4) ++r;
    if (r == b.numSamples()) continue;
    for (int c = 0; c < a.numColumns(); ++c) {
      const int cb = b.findColumn(a.labels[c]);
      if (cb < 0) continue;
      const double d = std::abs(a.data(k, c) - b.data(r, cb));
      if (d > worst && worstColumn) *worstColumn = a.labels[c];
      worst = std::max(worst, d);
      ++compared;
    }
  }
  EXPECT_GT(compared, 100) << ours;
  return worst;
}

}  // namespace sinew::test
