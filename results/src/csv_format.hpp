#pragma once
#include <string>
#include <vector>

namespace rocksweep::results::detail {

// Shortest decimal text that reads back to exactly `v` (so CSV values equal the store's).
std::string formatNumber(double v);

// One CSV line from already formatted cells (cells holding ',' or '"' are quoted).
std::string csvLine(const std::vector<std::string>& cells);

}  // namespace rocksweep::results::detail
