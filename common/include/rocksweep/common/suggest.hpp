#pragma once
#include <string>
#include <vector>

namespace rocksweep::common {

// The candidate closest to `word` by edit distance (insert, delete, substitute, swap of two
// neighbours), or "" when none is close enough to be a plausible typo (at most a third of the
// word's length, at least 1, and a prefix match counts as close: "chart" -> "charts").
std::string nearestName(const std::string& word, const std::vector<std::string>& candidates);

// " (did you mean 'x'?)" or "" — for appending to a message.
std::string didYouMean(const std::string& word, const std::vector<std::string>& candidates);

}  // namespace rocksweep::common
