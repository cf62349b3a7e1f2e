// text_fields.h: the time-series table helpers shared by the .sto/.mot, .trc and .csv readers and
// writers. Internal to capture/io (namespace sinew::io_detail): callers use the readers, not these.
// The generic line, field and number helpers they build on are in base/text.h.
#pragma once

#include "capture/io/time_series.h"

#include <ostream>
#include <string>
#include <vector>

namespace sinew::io_detail {

// Fills series.time and series.data from row-major values (time first, nc per row) and validates
// the series; rowLines holds each row's 1-based file line for messages.
void setSamples(TimeSeries& series, const std::vector<double>& values, int nc,
                const std::vector<int>& rowLines, const std::string& source);

// The label row ("time" first) and every sample of a series, `separator` between fields.
void writeTable(std::ostream& out, const TimeSeries& series, char separator);

// The most characters a double takes in its shortest round-trip form ("-2.2250738585072014e-308")
// plus its separator.
inline constexpr int kMaxFieldChars = 25;
// Writes time and the n values at values[0], values[stride], ... in their shortest round-trip
// form (text::writeShortest: std::to_chars' characters, faster), `separator` between fields, then
// '\n', at out, which has room for (n + 1) * kMaxFieldChars characters (each field may scribble
// up to text::kMaxShortestChars past its start); returns the end of what was written.
char* formatRow(char* out, double time, const double* values, long n, long stride, char separator);

}  // namespace sinew::io_detail
