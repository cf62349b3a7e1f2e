// sto_writer.cpp: see sto_writer.h. A row is formatted into one buffer (text::writeShortest, no
// locale, no stream state) and handed to the stream in one write: the per-frame outputs of a
// whole-body solve are a few hundred values a frame, which ostream's operator<< made a visible
// share of the run (bench/sto_writer_bench.cpp).
#include "capture/io/sto_writer.h"

#include "base/errors.h"
#include "base/text.h"
#include "capture/io/text_fields.h"

#include <algorithm>
#include <cmath>
#include <ostream>

namespace sinew {

namespace {

// the slot finish() overwrites holds the longest "nRows=N" (N < 1e9, as the reader takes)
constexpr size_t kRowsSlot = 24;
constexpr auto kFlushInterval = std::chrono::milliseconds(50);

std::string padded(std::string s) {
  s.resize(std::max(s.size(), kRowsSlot), ' ');
  return s;
}

}  // namespace

StoWriter::StoWriter(const std::string& path, const StoHeader& header,
                     const std::vector<std::string>& labels)
    : m_file(std::make_unique<OutputFile>(path)),
      m_out(&m_file->stream()),
      m_where("writing " + path),
      m_labels(labels),
      m_declaredRows(header.rows) {
  writeHeader(header, labels);
}

StoWriter::StoWriter(std::ostream& out, std::string where, const StoHeader& header,
                     const std::vector<std::string>& labels)
    : m_out(&out), m_where(std::move(where)), m_labels(labels), m_declaredRows(header.rows) {
  SINEW_ASSERT(header.rows >= 0);
  writeHeader(header, labels);
}

StoWriter::~StoWriter() = default;

void StoWriter::writeHeader(const StoHeader& header, const std::vector<std::string>& labels) {
  if (header.name.find_first_of("=\r\n") != std::string::npos)
    throw InputError(m_where + ": table name '" + header.name +
                     "' contains '=' or a line break (it would not read back)");
  std::ostream& out = *m_out;
  out << header.name << "\nversion=1\n";
  if (m_declaredRows >= 0) {
    out << "nRows=" << m_declaredRows;
  } else {
    m_rowsAt = out.tellp();
    out << padded("status=running");
  }
  out << "\nnColumns=" << labels.size() + 1 << "\ninDegrees=" << (header.inDegrees ? "yes" : "no")
      << "\n";
  for (const auto& [key, value] : header.extra)
    if (key != "version" && key != "nRows" && key != "nColumns" && key != "inDegrees")
      out << key << "=" << value << "\n";
  out << "endheader\ntime";
  for (const std::string& l : labels) out << "\t" << l;
  out << "\n";
  m_line.resize((labels.size() + 1) * io_detail::kMaxFieldChars);
  if (m_file) {
    m_file->flush();
    m_flushed = std::chrono::steady_clock::now();
  }
}

void StoWriter::refuse(double time, Eigen::Index column, double value) const {
  const std::string at = "row " + std::to_string(m_rows + 1) + ", time " + text::formatDouble(time);
  if (column < 0 && !std::isfinite(time))
    throw InputError(m_where + ": row " + std::to_string(m_rows + 1) + ": time is " +
                     text::formatDouble(time));
  if (column < 0)
    throw InputError(m_where + ": " + at + ": time not strictly increasing (" +
                     text::formatDouble(m_lastTime) + " then " + text::formatDouble(time) + ")");
  throw InputError(m_where + ": " + at + ": column '" + m_labels[column] + "' is " +
                   text::formatDouble(value));
}

void StoWriter::append(double time,
                       const Eigen::Ref<const Eigen::VectorXd, 0, Eigen::InnerStride<>>& row) {
  SINEW_ASSERT(row.size() == static_cast<Eigen::Index>(m_labels.size()));
  if (!std::isfinite(time) || (m_rows > 0 && !(time > m_lastTime))) refuse(time, -1, time);
  for (Eigen::Index k = 0; k < row.size(); ++k)
    if (!std::isfinite(row[k])) refuse(time, k, row[k]);
  const char* end =
      io_detail::formatRow(m_line.data(), time, row.data(), row.size(), row.innerStride(), '\t');
  m_out->write(m_line.data(), end - m_line.data());
  ++m_rows;
  m_lastTime = time;
  if (!m_file) return;
  // a failed write stops the run at this row, naming the file; what is written reaches the file
  // often enough that a reader (or a crash) sees the rows finished so far
  const auto now = std::chrono::steady_clock::now();
  if (!*m_out || now - m_flushed >= kFlushInterval) {
    m_file->flush();
    m_flushed = now;
  }
}

void StoWriter::finish() {
  SINEW_ASSERT(m_declaredRows < 0 || m_declaredRows == m_rows);
  if (m_declaredRows < 0) {
    m_out->seekp(m_rowsAt);
    *m_out << padded("nRows=" + std::to_string(m_rows));
  }
  if (m_file) m_file->commit();
}

}  // namespace sinew
