// `rocksweep validate`: the Table 3 field validation prints the table and refuses a counting
// threshold below the simulated minimum fragment size (that count would silently miss mass).
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "support/cli_run.hpp"
#include "support/files.hpp"
#include "support/temp_dir.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using namespace rocksweep::testing;

namespace {
json smallValidation() {
  json v = json::parse(std::ifstream(fs::path(ROCKSWEEP_SOURCE_DIR) / "schemas/examples/validation_table3.json"));
  v["seeds"] = 2;
  v["base_scene"]["breakage"]["d_min_fraction"] = 0.1;
  v["cases"] = json::array({{{"name", "tiny"},
                             {"block_volume_m3", 0.01},
                             {"drop_height_m", 10.0},
                             {"min_measured_volume_m3", 1e-4},
                             {"max_measured_volume_m3", 0.005},
                             {"measured_count", 5},
                             {"paper_estimate_count", 6}}});
  return v;
}
fs::path write(const TempDir& dir, const json& j, const std::string& name) {
  writeFile(dir / name, j.dump());
  return dir / name;
}
}  // namespace

TEST(CliValidate, PrintsTheTableAndWritesTheCsv) {
  TempDir dir;
  const fs::path out = dir / "out";
  const auto r = runCli({"validate", write(dir, smallValidation(), "v.json").string(), "--workers", "2", "--out", out.string()});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("tiny"), std::string::npos) << r.output;
  std::ifstream csv(out / "validation.csv");
  std::string header, row;
  std::getline(csv, header);
  std::getline(csv, row);
  EXPECT_EQ(header.rfind("case,block_volume_m3", 0), 0u);
  EXPECT_EQ(row.rfind("tiny,0.01,10,", 0), 0u) << row;
}

TEST(CliValidate, ThresholdBelowTheMinimumFragmentSizeIsExitTwoWithItsPath) {
  json v = smallValidation();
  v["cases"][0]["min_measured_volume_m3"] = 1e-7;  // 5.8 mm, below d_min = 0.1 x 0.27 m
  TempDir dir;
  const auto r = runCli({"validate", write(dir, v, "bad.json").string()});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("$.cases[0].min_measured_volume_m3"), std::string::npos) << r.output;
}

TEST(CliValidate, UnknownKeyIsExitTwo) {
  json v = smallValidation();
  v["cases"][0]["colour"] = "grey";
  TempDir dir;
  const auto r = runCli({"validate", write(dir, v, "key.json").string()});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("$.cases[0]"), std::string::npos) << r.output;
}
