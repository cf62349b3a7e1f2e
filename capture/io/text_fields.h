// text_fields.h: line and field helpers shared by the .sto/.mot, .trc and .csv readers and writers.
// Internal to capture/io (namespace sinew::io_detail): callers use the readers, not these.
// Numbers are parsed with strtod in the C locale sense ("nan" and "inf" parse, so readers can
// report them by name instead of calling them garbage) and written in the shortest form that reads
// back to the same double, so every writer round-trips exactly.
#pragma once

#include "capture/io/time_series.h"

#include <fstream>
#include <string>
#include <vector>

namespace sinew::io_detail {

// Reads one line, dropping a trailing '\r' (files written on Windows). False at end of file.
bool readLine(std::istream& in, std::string& line);

std::string trim(const std::string& s);
// Fields between separators, empty ones kept: "a\t\tb" -> {"a", "", "b"}.
std::vector<std::string> splitFields(const std::string& line, char separator);
// Runs of spaces and tabs separate fields; no empty fields.
std::vector<std::string> splitWhitespace(const std::string& line);

// True if the whole trimmed token is a number (including nan/inf); out holds it.
bool parseDouble(const std::string& token, double& out);
// Shortest decimal text that parses back to exactly x.
std::string formatDouble(double x);

// Fills series.time and series.data from row-major values (time first, nc per row) and validates
// the series; rowLines holds each row's 1-based file line for messages.
void setSamples(TimeSeries& series, const std::vector<double>& values, int nc,
                const std::vector<int>& rowLines, const std::string& source);

// The label row ("time" first) and every sample of a series, `separator` between fields.
void writeTable(std::ostream& out, const TimeSeries& series, char separator);

// Up to `count` candidates closest to `name` (edit distance, case-insensitive), quoted and
// comma-separated, for "did you mean" messages.
std::string nearestNames(const std::string& name, const std::vector<std::string>& candidates,
                         int count = 3);

// Length units per metre for "mm", "cm" and "m" (readers divide by it: exact for 1000 and 100,
// unlike multiplying by 1e-3); InputError starting with `where` for any other unit.
double unitsPerMetre(const std::string& units, const std::string& where);

// Throw InputError naming the path when the file cannot be opened.
std::ifstream openForReading(const std::string& path);
std::ofstream openForWriting(const std::string& path);

}  // namespace sinew::io_detail
