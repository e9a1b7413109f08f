#pragma once
#include <filesystem>
#include <string>
#include <vector>

namespace rocksweep::studies {

// Writes `text` to `path` (parents created). Throws std::runtime_error naming the path on failure.
void writeTextFile(const std::filesystem::path& path, const std::string& text);

// One CSV field: quoted (RFC 4180) only when it holds a comma, quote or newline.
std::string csvField(const std::string& value);
std::string csvRow(const std::vector<std::string>& fields);

// Shortest round-trip text of a double ("nan"/"inf" spelled out) for CSV and tables.
std::string num(double value);
// Fixed significant digits for printed tables (e.g. 3 -> "0.0123").
std::string sig(double value, int digits = 3);

// Runs `gnuplot script` when gnuplot is on PATH. Returns false (and renders nothing) when it is
// not installed or fails; the script file is kept either way so the chart can be drawn later.
bool runGnuplot(const std::filesystem::path& script);

}  // namespace rocksweep::studies
