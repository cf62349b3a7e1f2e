// output.cpp: see output.h.
#include "app/output.h"

#include "capture/io/text_fields.h"
#include "model/errors.h"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <iostream>

namespace sinew::app {

void makeDirectory(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw InputError(dir + ": cannot create output directory: " + ec.message());
}

TimeSeries table(const std::string& name, const Eigen::VectorXd& time,
                 const std::vector<std::string>& labels, const Eigen::MatrixXd& data) {
  TimeSeries ts;
  ts.name = name;
  ts.labels = labels;
  ts.time = time;
  ts.data = data;
  return ts;
}

nlohmann::json toJson(const Eigen::VectorXd& v) {
  return std::vector<double>(v.data(), v.data() + v.size());
}

namespace {

std::string padded(std::string s) {
  s.resize(std::max<size_t>(s.size(), 24), ' ');
  return s;
}

}  // namespace

StoStream::StoStream(const std::string& path, const std::string& name,
                     const std::vector<std::string>& labels)
    : m_path(path), m_out(path, std::ios::out | std::ios::trunc) {
  if (!m_out) throw InputError(path + ": cannot open for writing");
  m_out << name << "\nversion=1\n";
  m_rowsAt = m_out.tellp();
  m_out << padded("status=running") << "\nnColumns=" << labels.size() + 1
        << "\ninDegrees=no\nendheader\ntime";
  for (const std::string& l : labels) m_out << "\t" << l;
  m_out << "\n" << std::flush;
}

void StoStream::append(double time, const Eigen::VectorXd& row) {
  // shortest round-trip digits, as writeSto: reading the file back gives the solver's doubles
  // (the Python package returns what it reads, bit for bit what was solved)
  m_out << io_detail::formatDouble(time);
  for (Eigen::Index k = 0; k < row.size(); ++k) m_out << "\t" << io_detail::formatDouble(row[k]);
  m_out << "\n" << std::flush;
  ++m_rows;
}

void StoStream::finish() {
  m_out.seekp(m_rowsAt);
  m_out << padded("nRows=" + std::to_string(m_rows));
  m_out.close();
  if (!m_out) throw InputError(m_path + ": write failed");
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::pair<double, double> parsePair(const std::string& text, const std::string& option,
                                    const std::string& expected) {
  const auto comma = text.find(',');
  try {
    if (comma == std::string::npos) throw std::invalid_argument("no comma");
    const double a = std::stod(text.substr(0, comma));
    const double b = std::stod(text.substr(comma + 1));
    return {a, b};
  } catch (const std::exception&) {
    throw InputError(option + " expects " + expected + ", got '" + text + "'");
  }
}

void parseTimeRange(const std::string& text, double& t0, double& t1) {
  std::tie(t0, t1) = parsePair(text, "--time", "T0,T1 in seconds");
  if (!(t1 > t0)) throw InputError("--time " + text + ": T1 must exceed T0");
}

bool drawFigures(const std::string& kind, const std::string& dir) {
  const std::string python = "/usr/bin/python3";
  const std::string script = std::string(SINEW_SOURCE_DIR) + "/scripts/plot.py";
  if (!std::filesystem::exists(python) || !std::filesystem::exists(script)) {
    std::cerr << "sinew: warning: figures skipped (" << python << " or " << script << " missing)\n";
    return false;
  }
  const std::string cmd = python + " '" + script + "' " + kind + " '" + dir + "'";
  if (std::system(cmd.c_str()) != 0) {
    std::cerr << "sinew: warning: figures skipped: '" << cmd
              << "' failed (is python3-matplotlib installed?)\n";
    return false;
  }
  return true;
}

}  // namespace sinew::app
