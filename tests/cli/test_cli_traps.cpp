// Issue 13's table: each trap a new user hit, run as the user ran it, with the exit code and the
// message that should have been there.
#include <gtest/gtest.h>

#include <filesystem>
#include <regex>
#include <string>

#include <nlohmann/json.hpp>

#include "support/cli_run.hpp"
#include "support/files.hpp"
#include "support/specs.hpp"
#include "support/temp_dir.hpp"

namespace {

using namespace rocksweep::testing;
using nlohmann::json;
namespace fs = std::filesystem;

const fs::path kExamples = fs::path(ROCKSWEEP_SOURCE_DIR) / "schemas/examples";

bool has(const CliResult& r, const std::string& text) { return r.output.find(text) != std::string::npos; }

// A rockfall sweep over drop heights, 1 small block, no breakage: cheap.
json rockfallSpec(const json& heights) {
  return {{"name", "traps"},
          {"base_scene",
           {{"materials", {{"rock", {{"youngs_modulus_Pa", 5e10}, {"poisson_ratio", 0.25}, {"density_kg_m3", 2700}}}}},
            {"block", {{"diameter_m", 0.2}}},
            {"drop_height_m", 1},
            {"numerics", {{"end_time_s", 0.002}}}}},
          {"parameters",
           json::array({{{"path", "block.diameter_m"}, {"values", {0.2}}}, {{"path", "drop_height_m"}, {"values", heights}}})},
          {"derived", {{"froude", "2 * drop_height_m / block_diameter_m"}}},
          {"constraints", json::array({{{"quantity", "froude"}, {"min", 2.5}}})}};
}

// One quick finished job in a store, for the store traps.
fs::path smallStore(const TempDir& dir) {
  writeFile(dir / "spec.json", twoSphereSpec("small", {.velocities = 1, .radii = 1, .replicates = 1, .end_time_s = 0.001}));
  const auto r = runCli({"run", (dir / "spec.json").string(), "--db", (dir / "s.db").string(), "--quiet"});
  EXPECT_EQ(r.exit_code, 0) << r.output;
  return dir / "s.db";
}

TEST(CliTraps, F1UnknownCommandSuggestsTheNearest) {
  const auto r = runCli({"chart", "--db", "x.db"});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(has(r, "unknown command 'chart' (did you mean 'charts'?)")) << r.output;
}

TEST(CliTraps, F2UnknownOptionSuggestsTheNearest) {
  const auto r = runCli({"run", (kExamples / "smoke.json").string(), "--worker", "2"});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(has(r, "unknown option '--worker' for 'run' (did you mean '--workers'?)")) << r.output;
}

TEST(CliTraps, F3UnknownSceneKeyIsNamedWithTheNearestKey) {
  TempDir dir;
  json scene = rockfallSpec({5})["base_scene"];
  scene["drop_hieght_m"] = 10;
  writeFile(dir / "scene.json", scene.dump());
  const auto r = runCli({"simulate", (dir / "scene.json").string()});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(has(r, "unknown key 'drop_hieght_m' at $; did you mean 'drop_height_m'?")) << r.output;
}

TEST(CliTraps, F4MisspelledSweepPathIsBlamedOnThePath) {
  TempDir dir;
  json spec = rockfallSpec({5, 10});
  spec["parameters"][1]["path"] = "drop_heigth_m";
  spec.erase("constraints");
  writeFile(dir / "spec.json", spec.dump());
  const auto r = runCli({"plan", (dir / "spec.json").string()});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(has(r, "$.parameters[1].path")) << r.output;
  EXPECT_TRUE(has(r, "did you mean 'drop_height_m'?")) << r.output;
}

TEST(CliTraps, F5InvalidValueIsAnErrorEvenWhereAConstraintWouldDropIt) {
  TempDir dir;
  writeFile(dir / "spec.json", rockfallSpec({-5, 10, 20}).dump());
  const auto r = runCli({"run", (dir / "spec.json").string(), "--db", (dir / "s.db").string()});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(has(r, "$.parameters[1].values[0]")) << r.output;
  EXPECT_TRUE(has(r, "allowed range")) << r.output;
  EXPECT_FALSE(fs::exists(dir / "s.db"));
}

TEST(CliTraps, F6MissingStoreIsExitTwoNamingOptionAndFileInEveryCommand) {
  TempDir dir;
  const std::string db = (dir / "missing.db").string();
  const std::vector<std::vector<std::string>> commands{
      {"status", "--db", db},
      {"check", "--db", db},
      {"export", "--db", db, "--hdf5", (dir / "x.h5").string()},
      {"charts", "--db", db, "--out", (dir / "charts").string()},
      {"predict", "--db", db, "--block-diameter-m", "1", "--drop-height-m", "10"}};
  for (const auto& c : commands) {
    const auto r = runCli(c);
    EXPECT_EQ(r.exit_code, 2) << c[0] << ": " << r.output;
    EXPECT_TRUE(has(r, "rocksweep: error: --db: no store at '" + db + "'")) << c[0] << ": " << r.output;
  }
}

TEST(CliTraps, F7OutputPathsInAMissingFolderAreRefusedNotCreated) {
  TempDir dir;
  const auto db = smallStore(dir);
  const fs::path missing = dir / "no" / "such";
  const auto run = runCli({"run", (dir / "spec.json").string(), "--db", (missing / "s.db").string()});
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_TRUE(has(run, "--db: the folder '" + missing.string() + "'")) << run.output;
  const auto exp = runCli({"export", "--db", db.string(), "--hdf5", (missing / "x.h5").string()});
  EXPECT_EQ(exp.exit_code, 2) << exp.output;
  EXPECT_TRUE(has(exp, "--hdf5: the folder")) << exp.output;
  const auto charts = runCli({"charts", "--db", db.string(), "--out", (missing / "charts").string()});
  EXPECT_EQ(charts.exit_code, 2) << charts.output;
  EXPECT_FALSE(fs::exists(dir / "no"));
}

TEST(CliTraps, F8Hdf5ErrorStackIsSilencedAndOurMessageKept) {
  TempDir dir;
  const auto db = smallStore(dir);
  const fs::path too_long = dir / (std::string(300, 'x') + ".h5");  // the OS refuses the name
  const auto r = runCli({"export", "--db", db.string(), "--hdf5", too_long.string()});
  EXPECT_NE(r.exit_code, 0) << r.output;
  EXPECT_LT(r.exit_code, 128) << r.output;
  EXPECT_FALSE(has(r, "HDF5-DIAG")) << r.output;
  EXPECT_TRUE(has(r, "HDF5: cannot create")) << r.output;
}

TEST(CliTraps, F9NotADatabaseNamesTheFileAndTheOption) {
  const std::string readme = (fs::path(ROCKSWEEP_SOURCE_DIR) / "README.md").string();
  const auto r = runCli({"status", "--db", readme});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(has(r, "rocksweep: error: --db: '" + readme + "' is not a readable rocksweep store")) << r.output;
}

TEST(CliTraps, F10UnknownSweepIdIsBlamedOnSweepId) {
  TempDir dir;
  const auto db = smallStore(dir);
  const auto r = runCli({"charts", "--db", db.string(), "--sweep-id", "9", "--out", (dir / "c").string(), "--no-render"});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(has(r, "rocksweep: error: --sweep-id: ")) << r.output;
  EXPECT_TRUE(has(r, "no sweep 9")) << r.output;
}

TEST(CliTraps, F11SnapshotsInASweepAreTemplatedPerJobOrRefused) {
  TempDir dir;
  json spec = json::parse(twoSphereSpec("snap", {.velocities = 2, .radii = 1, .replicates = 2, .end_time_s = 0.002}));
  spec["base_scene"]["output"] = {{"snapshots", {{"path", (dir / "snap.h5").string()}, {"every_s", 0.001}}}};
  writeFile(dir / "shared.json", spec.dump());
  const auto shared = runCli({"run", (dir / "shared.json").string(), "--db", (dir / "a.db").string()});
  EXPECT_EQ(shared.exit_code, 2) << shared.output;
  EXPECT_TRUE(has(shared, "$.base_scene.output.snapshots.path")) << shared.output;
  EXPECT_TRUE(has(shared, "{job_id}")) << shared.output;

  spec["base_scene"]["output"]["snapshots"]["path"] = (dir / "snap-{job_id}.h5").string();
  writeFile(dir / "templated.json", spec.dump());
  const auto ok = runCli({"run", (dir / "templated.json").string(), "--db", (dir / "b.db").string(), "--workers", "2"});
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir.path())) files += e.path().extension() == ".h5" ? 1 : 0;
  EXPECT_EQ(files, 4);  // one per job
}

TEST(CliTraps, F11RunExitsNonZeroWhenJobsFailAndSaysSoLast) {
  TempDir dir;
  json spec = json::parse(twoSphereSpec("fail", {.velocities = 2, .radii = 1, .replicates = 1, .end_time_s = 0.02}));
  spec["base_scene"]["numerics"]["energy_tolerance"] = 1e-12;  // any energy error is a divergence
  writeFile(dir / "spec.json", spec.dump());
  const auto r = runCli({"run", (dir / "spec.json").string(), "--db", (dir / "s.db").string(), "--quiet"});
  EXPECT_EQ(r.exit_code, 3) << r.output;
  std::string last = r.output.substr(0, r.output.size() - 1);
  last = last.substr(last.rfind('\n') + 1);
  EXPECT_NE(last.find("2 of 2 jobs failed (exit 3)"), std::string::npos) << r.output;
}

TEST(CliTraps, F13ValidateShowsProgress) {
  TempDir dir;
  json v = json::parse(readFile(kExamples / "validation_table3.json"));
  v["seeds"] = 2;
  v["cases"] = json::array({{{"name", "tiny"},
                             {"block_volume_m3", 0.01},
                             {"drop_height_m", 10.0},
                             {"min_measured_volume_m3", 1e-4},
                             {"measured_count", 5}}});
  writeFile(dir / "v.json", v.dump());
  const auto r = runCli({"validate", (dir / "v.json").string(), "--workers", "2"});
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(has(r, "progress: 2/2 done, 0 failed")) << r.output;
  // The first line comes at the first start, with the runs that are running (issue 30, trap 9).
  EXPECT_TRUE(std::regex_search(r.output, std::regex("progress: 0/2 done, 0 failed, [12] running"))) << r.output;
}

TEST(CliTraps, F14TheFirstExampleBreaksAndPrintsBrAndD50) {
  const auto r =
      runShell("'" + rocksweepBinary() + "' simulate '" + (kExamples / "scene_rockfall_block.json").string() + "' 2>&1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json result = json::parse(r.output);
  EXPECT_GT(result.at("n_fragments").get<int>(), 1) << "the README's first example must show breakage";
  const json& m = result.at("metrics");
  EXPECT_GT(m.at("relative_breakage").get<double>(), 0.0);
  EXPECT_GT(m.at("d50_m").get<double>(), 0.0);
  EXPECT_LT(m.at("d50_m").get<double>(), result.at("rockfall").at("block_diameter_m").get<double>());
}

}  // namespace
