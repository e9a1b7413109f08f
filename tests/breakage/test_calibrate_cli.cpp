// `rocksweep calibrate` end to end on a small drop-weight spec (real engine runs per trial).
#include <gtest/gtest.h>

#include "support/temp_dir.hpp"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::vector<std::vector<std::string>> readCsv(const fs::path& p) {
  std::ifstream f(p);
  std::vector<std::vector<std::string>> rows;
  for (std::string line; std::getline(f, line);) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    rows.push_back(cells);
  }
  return rows;
}

int run(const std::string& args) {
  return std::system((std::string(ROCKSWEEP_BINARY) + " " + args + " > /dev/null 2>&1").c_str());
}

}  // namespace

TEST(CalibrateCli, DropWeightTestWritesProbabilitiesAndSizes) {
  const rocksweep::testing::TempDir tmp;
  const fs::path dir = tmp.path();
  json spec = json::parse(std::ifstream(fs::path(ROCKSWEEP_SOURCE_DIR) / "schemas/examples/calibrate_table2.json"));
  // 10 mm grain, E_min = 50 J/kg: 15 J/kg cannot break it, 800 J/kg breaks ~95 %.
  spec["specific_energies_J_kg"] = {15, 800};
  spec["trials_per_energy"] = 40;
  spec["repeated_trials_per_energy"] = 3;
  spec["stiffness_scale"] = 1.0;
  std::ofstream(dir / "spec.json") << spec.dump();
  ASSERT_EQ(run("calibrate " + (dir / "spec.json").string() + " --out " + (dir / "out").string()), 0);
  const auto rows = readCsv(dir / "out" / "calibration_probability.csv");
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0][0], "energy_J_kg");
  EXPECT_EQ(std::stoi(rows[1][3]), 0) << "below the threshold nothing breaks";
  EXPECT_EQ(std::stod(rows[1][7]), 0.0);
  const int broken = std::stoi(rows[2][3]);
  EXPECT_GE(broken, 28) << "P(800 J/kg) = 0.95";
  const double lo = std::stod(rows[2][5]), hi = std::stod(rows[2][6]);
  EXPECT_LT(lo, std::stod(rows[2][4]));
  EXPECT_GT(hi, std::stod(rows[2][4]));
  EXPECT_GT(std::stod(rows[2][9]), 0.0);  // measured t10 of broken grains
  EXPECT_TRUE(fs::exists(dir / "out" / "calibration_sizes.csv"));
  EXPECT_TRUE(fs::exists(dir / "out" / "probability.gp"));
  EXPECT_TRUE(fs::exists(dir / "out" / "sizes.gp"));
  // Bad spec: exit code 2 with nothing run.
  std::ofstream(dir / "bad.json") << R"({"rock": {}})";
  EXPECT_EQ(WEXITSTATUS(run("calibrate " + (dir / "bad.json").string() + " --out " + (dir / "out2").string())), 2);
  EXPECT_FALSE(fs::exists(dir / "out2"));
}
