#pragma once
// Test helper: a small CSV reader for the charts' output (no quoted cells are written there).
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace rocksweep::testing {

struct Csv {
  std::map<std::string, std::size_t> column;
  std::vector<std::vector<std::string>> rows;
  double num(std::size_t row, const std::string& name) const { return std::stod(rows.at(row).at(column.at(name))); }
  const std::string& str(std::size_t row, const std::string& name) const { return rows.at(row).at(column.at(name)); }
};

inline Csv readCsv(const std::filesystem::path& path) {
  std::ifstream in(path);
  Csv csv;
  std::string line;
  bool header = true;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) cells.push_back(cell);
    if (header) {
      for (std::size_t i = 0; i < cells.size(); ++i) csv.column[cells[i]] = i;
      header = false;
    } else {
      csv.rows.push_back(cells);
    }
  }
  return csv;
}

}  // namespace rocksweep::testing
