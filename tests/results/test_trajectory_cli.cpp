// `rocksweep export --trajectory` through the real executable (issue 29): an unknown format and an
// empty store are refused with exit 2 and nothing written; a synthetic store gives every file.
#include "support/cli_run.hpp"
#include "support/synthetic_store.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>

namespace rocksweep::results {
namespace {

using testing::freshTempDir;
using testing::runCli;

TEST(TrajectoryCli, AnUnknownFormatOrAnEmptyStoreIsRefusedWithExit2AndNothingWritten) {
  const auto dir = freshTempDir("traj-refuse");
  testing::buildSyntheticStore(dir / "s.db", {{0.5, 10, 3}, {0.5, 20, 3}});
  const auto bad = runCli({"export", "--db", (dir / "s.db").string(), "--trajectory", "hystone", "--out", (dir / "t").string()});
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("--trajectory"), std::string::npos) << bad.output;
  EXPECT_NE(bad.output.find("rockgis, rocfall, rockyfor3d, all"), std::string::npos) << bad.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "t"));
  testing::createStore(dir / "empty.db");
  const auto empty =
      runCli({"export", "--db", (dir / "empty.db").string(), "--trajectory", "all", "--out", (dir / "e").string()});
  EXPECT_EQ(empty.exit_code, 2) << empty.output;
  EXPECT_NE(empty.output.find("--db"), std::string::npos) << empty.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "e"));
  const auto no_out = runCli({"export", "--db", (dir / "s.db").string(), "--trajectory", "all"});
  EXPECT_EQ(no_out.exit_code, 2) << no_out.output;
  EXPECT_NE(no_out.output.find("--out"), std::string::npos) << no_out.output;
}

TEST(TrajectoryCli, AStoreGivesEveryFileOfItsFormat) {
  const auto dir = freshTempDir("traj-files");
  testing::buildSyntheticStore(dir / "s.db", {{0.5, 10, 4}, {0.5, 20, 4}, {1.0, 10, 4}, {1.0, 20, 4}});
  const auto r =
      runCli({"export", "--db", (dir / "s.db").string(), "--trajectory", "rocfall", "--out", (dir / "t").string(), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* f : {"trajectory.json", "trajectory_parameters.csv", "rocfall_seeder.csv"})
    EXPECT_TRUE(std::filesystem::exists(dir / "t" / f)) << f;
  EXPECT_FALSE(std::filesystem::exists(dir / "t" / "rockyfor3d_blocks.csv"));
  const auto j = nlohmann::json::parse(r.output.substr(r.output.find('{')));
  EXPECT_EQ(j.at("trajectory").at("jobs"), 16);
}

}  // namespace
}  // namespace rocksweep::results
