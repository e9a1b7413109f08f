// CLI of the studies: exit codes (0 done, 1 a failing case, 2 bad input) and the files written.
#include <gtest/gtest.h>

#include "support/cli_run.hpp"
#include "support/files.hpp"
#include "support/scenes.hpp"
#include "support/temp_dir.hpp"

#include <nlohmann/json.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

namespace fs = std::filesystem;

namespace {

using namespace rocksweep::testing;

int run(const std::vector<std::string>& args, std::string* out = nullptr) {
  const CliResult r = runCli(args);
  if (out) *out = r.output;
  return r.exit_code;
}

nlohmann::json cheapRockfall() {
  return {{"materials", {{"limestone", rockMaterial()}}},
          {"block", {{"diameter_m", 0.5}}},
          {"drop_height_m", 5},
          {"breakage", table2Breakage()},
          {"numerics", {{"end_time_s", 0.005}}}};
}

TEST(StudyCli, StabilityOneQuickCaseWritesReports) {
  TempDir tmp;
  const fs::path dir = tmp / "stability";
  std::string out;
  ASSERT_EQ(run({"stability", "--quick", "--case", "too_low_drop", "--out", dir.string()}, &out), 0) << out;
  EXPECT_NE(out.find("1/1 cases pass"), std::string::npos) << out;
  EXPECT_TRUE(fs::exists(dir / "stability.md"));
  EXPECT_TRUE(fs::exists(dir / "stability.csv"));
  EXPECT_EQ(run({"stability", "--quick", "--case", "no_such_case", "--out", dir.string()}), 2);
}

TEST(StudyCli, ConvergenceRunsTheDefaultLadderAndRejectsBadInput) {
  TempDir tmp;
  const fs::path scene = tmp / "scene.json", dir = tmp / "convergence";
  writeFile(scene, cheapRockfall().dump());
  std::string out;
  // Coarse reference fragments keep the 21-setting default ladder cheap.
  ASSERT_EQ(run({"convergence", scene.string(), "--out", dir.string(), "--seeds", "1", "--reference-d-min", "0.3", "--jobs", "2"},
                &out),
            0)
      << out;
  EXPECT_NE(out.find("Reference: dt_fraction=0.1"), std::string::npos) << out;
  std::ifstream csv(dir / "convergence.csv");
  std::string line;
  int lines = 0;
  while (std::getline(csv, line)) ++lines;
  EXPECT_EQ(lines, 22);  // header + 21 settings

  const fs::path no_breakage = tmp / "nobreak.json";
  nlohmann::json without_breakage = cheapRockfall();
  without_breakage.erase("breakage");
  without_breakage.erase("numerics");
  writeFile(no_breakage, without_breakage.dump());
  EXPECT_EQ(run({"convergence", no_breakage.string(), "--out", dir.string()}), 2);
  EXPECT_EQ(run({"convergence", scene.string(), "--out", dir.string(), "--seeds", "0"}), 2);
  EXPECT_EQ(run({"convergence", scene.string(), "--out", dir.string(), "--tolerance", "-1"}), 2);
}

}  // namespace

TEST(StudyCli, SensitivityRunsEachChoiceAgainstTheBaselineAndRejectsUnknownChoices) {
  TempDir tmp;
  // Coarse fragments (d_min 30 % of the block) keep each run to a tenth of a second.
  auto scene = cheapRockfall();
  scene["breakage"]["d_min_fraction"] = 0.3;
  std::ofstream(tmp / "scene.json") << scene.dump();
  std::ofstream(tmp / "spec.json") << R"({"scene": "scene.json", "points": [[0.5, 5.0]], "seeds": 2,
                                          "choices": ["t10_rule_strength", "ground_rigid"]})";
  const fs::path dir = tmp / "sensitivity";
  std::string out;
  ASSERT_EQ(run({"sensitivity", (tmp / "spec.json").string(), "--out", dir.string(), "--json"}, &out), 0) << out;
  const auto report = nlohmann::json::parse(std::ifstream(dir / "sensitivity.json"));
  ASSERT_EQ(report.at("choices").size(), 3u);
  EXPECT_EQ(report.at("choices")[0].at("label"), "baseline");
  EXPECT_EQ(report.at("choices")[2].at("label"), "ground_rigid");
  for (const auto& c : report.at("choices")) {
    ASSERT_EQ(c.at("points").size(), 1u);
    EXPECT_EQ(c.at("points")[0].at("failed"), 0);
    EXPECT_GT(c.at("points")[0].at("br")[0].get<double>(), 0.0) << c.dump();
  }
  EXPECT_TRUE(fs::exists(dir / "sensitivity.md"));
  EXPECT_TRUE(fs::exists(dir / "sensitivity.csv"));
  std::ofstream(tmp / "bad.json") << R"({"scene": "scene.json", "points": [[0.5, 5.0]], "choices": ["no_such_choice"]})";
  EXPECT_EQ(run({"sensitivity", (tmp / "bad.json").string(), "--out", (tmp / "bad").string()}, &out), 2) << out;
  EXPECT_NE(out.find("$.choices[0]"), std::string::npos) << out;
}
