// CLI of the studies: exit codes (0 done, 1 a failing case, 2 bad input) and the files written.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

namespace fs = std::filesystem;

namespace {

int run(const std::string& args, std::string* out = nullptr) {
  // ctest runs the cases of this file as separate processes at once: one log per process.
  const fs::path log = fs::temp_directory_path() / ("rocksweep_study_cli_" + std::to_string(::getpid()) + ".log");
  const std::string cmd = std::string("'") + ROCKSWEEP_BINARY + "' " + args + " > '" + log.string() + "' 2>&1";
  const int status = std::system(cmd.c_str());
  if (out) {
    std::ifstream in(log);
    std::stringstream s;
    s << in.rdbuf();
    *out = s.str();
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

fs::path writeScene(const std::string& name, const std::string& text) {
  const fs::path p = fs::temp_directory_path() / name;
  std::ofstream(p) << text;
  return p;
}

const char* kCheapRockfall = R"({
  "materials": { "limestone": { "youngs_modulus_Pa": 52e9, "poisson_ratio": 0.25, "density_kg_m3": 2930 } },
  "block": { "diameter_m": 0.5 }, "drop_height_m": 5,
  "breakage": { "d_ref_m": 0.005, "e_min_ref_J_kg": 100, "selection_S_kg_J": 0.002, "t10_max_pct": 47.5 },
  "numerics": { "end_time_s": 0.005 } })";

TEST(StudyCli, StabilityOneQuickCaseWritesReports) {
  const fs::path dir = fs::temp_directory_path() / "rocksweep_stability_cli";
  fs::remove_all(dir);
  std::string out;
  ASSERT_EQ(run("stability --quick --case too_low_drop --out '" + dir.string() + "'", &out), 0) << out;
  EXPECT_NE(out.find("1/1 cases pass"), std::string::npos) << out;
  EXPECT_TRUE(fs::exists(dir / "stability.md"));
  EXPECT_TRUE(fs::exists(dir / "stability.csv"));
  EXPECT_EQ(run("stability --quick --case no_such_case --out '" + dir.string() + "'"), 2);
  fs::remove_all(dir);
}

TEST(StudyCli, ConvergenceRunsTheDefaultLadderAndRejectsBadInput) {
  const fs::path scene = writeScene("rocksweep_conv_cli_scene.json", kCheapRockfall);
  const fs::path dir = fs::temp_directory_path() / "rocksweep_convergence_cli";
  fs::remove_all(dir);
  std::string out;
  // Coarse reference fragments keep the 21-setting default ladder cheap.
  ASSERT_EQ(run("convergence '" + scene.string() + "' --out '" + dir.string() +
                    "' --seeds 1 --reference-d-min 0.3 --jobs 2",
                &out),
            0)
      << out;
  EXPECT_NE(out.find("Reference: dt_fraction=0.1"), std::string::npos) << out;
  std::ifstream csv(dir / "convergence.csv");
  std::string line;
  int lines = 0;
  while (std::getline(csv, line)) ++lines;
  EXPECT_EQ(lines, 22);  // header + 21 settings
  fs::remove_all(dir);

  const fs::path no_breakage = writeScene("rocksweep_conv_cli_nobreak.json", R"({
    "materials": { "limestone": { "youngs_modulus_Pa": 52e9, "poisson_ratio": 0.25, "density_kg_m3": 2930 } },
    "block": { "diameter_m": 0.5 }, "drop_height_m": 5 })");
  EXPECT_EQ(run("convergence '" + no_breakage.string() + "' --out '" + dir.string() + "'"), 2);
  EXPECT_EQ(run("convergence '" + scene.string() + "' --out '" + dir.string() + "' --seeds 0"), 2);
  EXPECT_EQ(run("convergence '" + scene.string() + "' --out '" + dir.string() + "' --tolerance -1"), 2);
  fs::remove(scene);
  fs::remove(no_breakage);
}

}  // namespace
