// Typo suggestions behind "did you mean" in CLI and schema errors.
#include <rocksweep/common/suggest.hpp>

#include <gtest/gtest.h>

using rocksweep::common::didYouMean;
using rocksweep::common::nearestName;

TEST(Suggest, PrefixAndOneEditFindTheIntendedName) {
  const std::vector<std::string> commands{"simulate", "plan", "run", "status", "export", "check", "charts", "predict"};
  EXPECT_EQ(nearestName("chart", commands), "charts");
  EXPECT_EQ(nearestName("stauts", commands), "status");  // swapped neighbours
  EXPECT_EQ(nearestName("--worker", {"--workers", "--db", "--quiet"}), "--workers");
  EXPECT_EQ(nearestName("drop_hieght_m", {"drop_height_m", "block", "seed"}), "drop_height_m");
}

TEST(Suggest, NothingCloseGivesNoSuggestion) {
  EXPECT_EQ(nearestName("xyz", {"charts", "predict"}), "");
  EXPECT_EQ(nearestName("", {"charts"}), "");
  EXPECT_EQ(didYouMean("banana", {"charts"}), "");
  EXPECT_EQ(didYouMean("chrats", {"charts"}), " (did you mean 'charts'?)");
}
