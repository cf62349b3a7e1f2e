// text_fields.cpp: see text_fields.h.
#include "capture/io/text_fields.h"

#include "base/shortest_double.h"

#include <vector>

namespace sinew::io_detail {

void setSamples(TimeSeries& series, const std::vector<double>& values, int nc,
                const std::vector<int>& rowLines, const std::string& source) {
  const auto ns = static_cast<Eigen::Index>(rowLines.size());
  if (ns == 0) {  // no rows: no Map over an empty vector's null data (UB, found by sto_fuzzer)
    series.time.resize(0);
    series.data.resize(0, nc - 1);
    validateTimeSeries(series, source, rowLines);
    return;
  }
  const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>
      table(values.data(), ns, nc);
  series.time = table.col(0);
  series.data = table.rightCols(nc - 1);
  validateTimeSeries(series, source, rowLines);
}

void writeTable(std::ostream& out, const TimeSeries& series, char separator) {
  out << "time";
  for (const auto& label : series.labels) out << separator << label;
  out << "\n";
  std::vector<char> line(static_cast<size_t>(series.numColumns() + 1) * kMaxFieldChars);
  for (int i = 0; i < series.numSamples(); ++i) {
    const char* end = formatRow(line.data(), series.time(i), series.data.data() + i,
                                series.numColumns(), series.data.outerStride(), separator);
    out.write(line.data(), end - line.data());
  }
}

char* formatRow(char* out, double time, const double* values, long n, long stride, char separator) {
  // each field gets kMaxFieldChars - 1 >= text::kMaxShortestChars characters of room
  static_assert(kMaxFieldChars - 1 >= text::kMaxShortestChars);
  out = text::writeShortest(out, time);
  for (long k = 0; k < n; ++k) {
    *out++ = separator;
    out = text::writeShortest(out, values[k * stride]);
  }
  *out++ = '\n';
  return out;
}

}  // namespace sinew::io_detail
