// `rocksweep calibrate` end to end on a small drop-weight spec (real engine runs per trial).
#include <gtest/gtest.h>

#include "support/temp_dir.hpp"

#include <cmath>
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

TEST(CalibrateCli, TheSimulatedDropWeightTestReproducesItsT10Law) {
  // Table 2 on the 10 mm grain at P(E) = 0.2, 0.5 and 0.85, 60 seeded trials each: the t10 of
  // everything that came out of the broken grains is within 10 % of t10 = A P(E) (the law the
  // parameters come from), and the measured P brackets P(E).
  const rocksweep::testing::TempDir tmp;
  const fs::path dir = tmp.path();
  json spec = json::parse(std::ifstream(fs::path(ROCKSWEEP_SOURCE_DIR) / "schemas/examples/calibrate_table2.json"));
  spec["specific_energies_J_kg"] = {15, 106, 223, 524};
  spec["trials_per_energy"] = 60;
  spec["repeated_impacts"] = 0;
  std::ofstream(dir / "spec.json") << spec.dump();
  ASSERT_EQ(run("calibrate " + (dir / "spec.json").string() + " --out " + (dir / "out").string()), 0);
  const json summary = json::parse(std::ifstream(dir / "out" / "calibration.json"));
  ASSERT_EQ(summary.size(), 4u);
  EXPECT_EQ(summary[0].at("broken").get<int>(), 0) << "15 J/kg is below E_min(10 mm) = 50 J/kg";
  for (std::size_t k = 1; k < summary.size(); ++k) {
    const json& row = summary[k];
    EXPECT_TRUE(row.at("t10_within_10pct").get<bool>()) << row.dump();
    EXPECT_LE(std::abs(row.at("t10_rel_error").get<double>()), 0.1) << row.dump();
    EXPECT_GT(row.at("received_ratio").get<double>(), 0.9) << "the grain receives the input energy";
    // 99.9 % interval (3.3 sigma) of the binomial count: a seeded run either passes or fails.
    const double p = row.at("p_analytic").get<double>(), n = row.at("trials").get<double>();
    EXPECT_NEAR(row.at("broken").get<double>(), p * n, 3.3 * std::sqrt(n * p * (1.0 - p))) << row.dump();
  }
  const auto rows = readCsv(dir / "out" / "calibration_probability.csv");
  ASSERT_EQ(rows.size(), 5u);
  EXPECT_EQ(rows[0][0], "energy_J_kg");
  EXPECT_EQ(rows[0][9], "t10_product_pct");
  EXPECT_TRUE(fs::exists(dir / "out" / "calibration_sizes.csv"));
  EXPECT_TRUE(fs::exists(dir / "out" / "t10.gp"));
  // Bad spec: exit code 2 with nothing run.
  std::ofstream(dir / "bad.json") << R"({"rock": {}})";
  EXPECT_EQ(WEXITSTATUS(run("calibrate " + (dir / "bad.json").string() + " --out " + (dir / "out2").string())), 2);
  EXPECT_FALSE(fs::exists(dir / "out2"));
}

TEST(CalibrateCli, ResultsDoNotDependOnTheWorkerCount) {
  const rocksweep::testing::TempDir tmp;
  const fs::path dir = tmp.path();
  json spec = json::parse(std::ifstream(fs::path(ROCKSWEEP_SOURCE_DIR) / "schemas/examples/calibrate_table2.json"));
  spec["specific_energies_J_kg"] = {223, 524};
  spec["trials_per_energy"] = 5;
  spec["repeated_impacts"] = 2;
  spec["repeated_trials_per_energy"] = 2;
  std::ofstream(dir / "spec.json") << spec.dump();
  const std::string base = "calibrate " + (dir / "spec.json").string() + " --out ";
  ASSERT_EQ(run(base + (dir / "one").string() + " --workers 1"), 0);
  ASSERT_EQ(run(base + (dir / "three").string() + " --workers 3"), 0);
  for (const char* f : {"calibration.json", "calibration_probability.csv", "calibration_sizes.csv"}) {
    std::ifstream a(dir / "one" / f), b(dir / "three" / f);
    const std::string sa((std::istreambuf_iterator<char>(a)), {}), sb((std::istreambuf_iterator<char>(b)), {});
    EXPECT_FALSE(sa.empty()) << f;
    EXPECT_EQ(sa, sb) << f;
  }
}
