// text.cpp: see text.h.
#include "base/text.h"

#include "base/errors.h"
#include "base/shortest_double.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <utility>

namespace sinew::text {

bool readLine(std::istream& in, std::string& line) {
  if (!std::getline(in, line)) return false;
  if (!line.empty() && line.back() == '\r') line.pop_back();
  return true;
}

std::string trim(const std::string& s) {
  const auto isSpace = [](unsigned char c) { return std::isspace(c) != 0; };
  auto begin = std::find_if_not(s.begin(), s.end(), isSpace);
  auto end = std::find_if_not(s.rbegin(), s.rend(), isSpace).base();
  return begin < end ? std::string(begin, end) : std::string();
}

std::vector<std::string> splitFields(const std::string& line, char separator) {
  std::vector<std::string> fields;
  std::string::size_type start = 0;
  while (true) {
    const auto pos = line.find(separator, start);
    if (pos == std::string::npos) {
      fields.push_back(line.substr(start));
      return fields;
    }
    fields.push_back(line.substr(start, pos - start));
    start = pos + 1;
  }
}

std::vector<std::string> splitWhitespace(const std::string& line) {
  std::vector<std::string> fields;
  std::string::size_type pos = 0;
  while (true) {
    pos = line.find_first_not_of(" \t", pos);
    if (pos == std::string::npos) return fields;
    const auto end = line.find_first_of(" \t", pos);
    fields.push_back(line.substr(pos, end == std::string::npos ? std::string::npos : end - pos));
    if (end == std::string::npos) return fields;
    pos = end;
  }
}

bool parseDouble(const std::string& token, double& out) {
  const std::string t = trim(token);
  if (t.empty()) return false;
  char* end = nullptr;
  out = std::strtod(t.c_str(), &end);
  return end == t.c_str() + t.size();
}

void requireUtf8(const std::string& text, const std::string& where, const std::string& what) {
  const auto* s = reinterpret_cast<const unsigned char*>(text.data());
  const size_t n = text.size();
  for (size_t i = 0; i < n;) {
    const unsigned c = s[i];
    size_t len = 0;
    unsigned cp = 0, min = 0;
    if (c < 0x80) {
      ++i;
      continue;
    } else if ((c & 0xE0) == 0xC0) {
      len = 2, cp = c & 0x1F, min = 0x80;
    } else if ((c & 0xF0) == 0xE0) {
      len = 3, cp = c & 0x0F, min = 0x800;
    } else if ((c & 0xF8) == 0xF0) {
      len = 4, cp = c & 0x07, min = 0x10000;
    }
    bool ok = len > 0 && i + len <= n;
    for (size_t k = 1; ok && k < len; ++k) {
      ok = (s[i + k] & 0xC0) == 0x80;
      cp = (cp << 6) | (s[i + k] & 0x3F);
    }
    ok = ok && cp >= min && cp <= 0x10FFFF && !(cp >= 0xD800 && cp <= 0xDFFF);
    if (!ok) {
      char byte[8];
      std::snprintf(byte, sizeof byte, "0x%02X", c);
      throw InputError(where + ": " + what + " is not UTF-8 text (byte " + byte + " at offset " +
                       std::to_string(i) + ")");
    }
    i += len;
  }
}

void requireUniqueLabels(const std::vector<std::string>& labels, const std::string& where) {
  std::vector<std::pair<std::string, size_t>> sorted;
  for (size_t j = 0; j < labels.size(); ++j) sorted.emplace_back(labels[j], j);
  std::sort(sorted.begin(), sorted.end());
  for (size_t k = 1; k < sorted.size(); ++k)
    if (sorted[k].first == sorted[k - 1].first)
      throw InputError(where + ": label '" + sorted[k].first + "' appears twice (fields " +
                       std::to_string(sorted[k - 1].second + 1) + " and " +
                       std::to_string(sorted[k].second + 1) + ")");
}

void checkSampleMagnitude(double v, const std::string& where, const std::string& what) {
  if (std::isfinite(v) && std::abs(v) > kMaxSampleMagnitude) {
    char text[32];
    std::snprintf(text, sizeof text, "%.6g", v);
    throw InputError(where + ": " + what + " is implausible: " + text +
                     " exceeds 1e15 in magnitude (a spike or a corrupt sample)");
  }
}

std::string formatDouble(double x) {
  char buffer[kMaxShortestChars];
  return std::string(buffer, writeShortest(buffer, x));
}

namespace {
int editDistance(const std::string& a, const std::string& b) {
  std::vector<int> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = static_cast<int>(j);
  for (size_t i = 1; i <= a.size(); ++i) {
    int diagonal = row[0];
    row[0] = static_cast<int>(i);
    for (size_t j = 1; j <= b.size(); ++j) {
      const bool same = std::tolower(static_cast<unsigned char>(a[i - 1])) ==
                        std::tolower(static_cast<unsigned char>(b[j - 1]));
      const int next = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (same ? 0 : 1)});
      diagonal = row[j];
      row[j] = next;
    }
  }
  return row[b.size()];
}
}  // namespace

std::string nearestNames(const std::string& name, const std::vector<std::string>& candidates,
                         int count) {
  std::vector<std::pair<int, size_t>> ranked;  // (distance, index) keeps file order among ties
  for (size_t i = 0; i < candidates.size(); ++i) {
    ranked.emplace_back(editDistance(name, candidates[i]), i);
  }
  std::sort(ranked.begin(), ranked.end());
  std::string list;
  for (size_t i = 0; i < ranked.size() && static_cast<int>(i) < count; ++i) {
    if (!list.empty()) list += ", ";
    list += "'" + candidates[ranked[i].second] + "'";
  }
  return list;
}

std::ifstream openForReading(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open file for reading");
  return in;
}

double unitsPerMetre(const std::string& units, const std::string& where) {
  if (units == "mm") return 1e3;
  if (units == "cm") return 1e2;
  if (units == "m") return 1.0;
  throw InputError(where + ": units must be mm, cm or m, got '" + units + "'");
}

}  // namespace sinew::text
