// Issue 30's traps 1-9 and its output folder, each run as a new user ran it: the exit code, the
// message, and what is (not) left on disk.
#include <gtest/gtest.h>

#include <filesystem>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "support/cli_run.hpp"
#include "support/files.hpp"
#include "support/specs.hpp"
#include "support/store_rows.hpp"
#include "support/temp_dir.hpp"

namespace issue30 {

using namespace rocksweep::testing;
using nlohmann::json;
namespace fs = std::filesystem;

const fs::path kSource = ROCKSWEEP_SOURCE_DIR;
const fs::path kExamples = kSource / "schemas/examples";
const fs::path kBuild = ROCKSWEEP_CLI_BUILD_DIR;

bool has(const CliResult& r, const std::string& text) { return r.output.find(text) != std::string::npos; }

json lab() {
  return {
      {"d_ref_m", 0.005}, {"e_min_ref_J_kg", 100}, {"selection_S_kg_J", 0.002}, {"t10_max_pct", 47.5}, {"d_min_fraction", 0.2}};
}

// A cheap rockfall sweep that breaks: a 0.2 m block from `heights`, 1 replicate, 4 ms simulated.
json breakingSpec(const std::string& name, const json& heights) {
  return {{"name", name},
          {"base_scene",
           {{"materials", {{"rock", {{"youngs_modulus_Pa", 5e10}, {"poisson_ratio", 0.25}, {"density_kg_m3", 2700}}}}},
            {"block", {{"diameter_m", 0.2}}},
            {"drop_height_m", 1},
            {"breakage", lab()},
            {"numerics", {{"end_time_s", 0.004}}}}},
          {"parameters", json::array({{{"path", "drop_height_m"}, {"values", heights}}})}};
}

fs::path runInto(const TempDir& dir, const json& spec, const std::string& db_name) {
  writeFile(dir / (spec["name"].get<std::string>() + ".json"), spec.dump());
  const auto r =
      runCli({"run", (dir / (spec["name"].get<std::string>() + ".json")).string(), "--db", (dir / db_name).string(), "--quiet"});
  EXPECT_EQ(r.exit_code, 0) << r.output;
  return dir / db_name;
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

std::vector<std::string> entries(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

// `plan` and `run` both refuse the spec with exit 2 and `message`, and no store is written.
void expectPlanAndRunRefuse(const TempDir& dir, const json& spec, const std::string& message) {
  writeFile(dir / "spec.json", spec.dump());
  for (const std::string cmd : {"plan", "run"}) {
    const auto r = runCli({cmd, (dir / "spec.json").string(), "--db", (dir / "s.db").string()});
    EXPECT_EQ(r.exit_code, 2) << cmd << ": " << r.output;
    EXPECT_TRUE(has(r, message)) << cmd << ": " << r.output;
  }
  EXPECT_FALSE(fs::exists(dir / "s.db"));
}

// Trap 1: without a breakage block no block breaks and every downstream command fails on the
// whole store; the sweep is refused before anything is written.
TEST(Issue30, T1RockfallSweepWithoutBreakageIsRefusedAtPlan) {
  TempDir dir;
  json spec = breakingSpec("nobreak", {5, 10});
  spec["base_scene"].erase("breakage");
  expectPlanAndRunRefuse(dir, spec, "rocksweep: error: $.base_scene.breakage: ");
}

// Trap 2: a misspelled material fails every job; it is refused at plan and run, naming the path.
TEST(Issue30, T2UnknownMaterialIsRefusedAtPlanAndRunAndWritesNothing) {
  TempDir dir;
  json spec = breakingSpec("granit", {5});
  spec["base_scene"]["materials"] = {{"granite", spec["base_scene"]["materials"]["rock"]}};
  spec["base_scene"]["block"]["material"] = "granit";
  expectPlanAndRunRefuse(dir, spec, "rocksweep: error: $.base_scene.block.material: unknown material \"granit\"");
  // A swept material is blamed on the value that names it.
  spec["base_scene"]["block"]["material"] = "granite";
  spec["parameters"].push_back({{"path", "block.material"}, {"values", {"granite", "granit"}}});
  expectPlanAndRunRefuse(dir, spec, "rocksweep: error: $.parameters[1].values[1]: ");
}

// Trap 3: a second spec in one store is announced, and charts do not pool two specs silently.
TEST(Issue30, T3AStoreOfAnotherSweepIsNamedAndChartsRefuseToPoolUnlessAsked) {
  TempDir dir;
  const fs::path db = runInto(dir, breakingSpec("first", {5}), "s.db");
  const json second = breakingSpec("second", {10});
  writeFile(dir / "second.json", second.dump());
  const auto plan = runCli({"plan", (dir / "second.json").string(), "--db", db.string()});
  EXPECT_EQ(plan.exit_code, 0) << plan.output;
  EXPECT_TRUE(has(plan, "holds 1 other sweep: 1 'first'")) << plan.output;
  const auto run = runCli({"run", (dir / "second.json").string(), "--db", db.string()});
  EXPECT_EQ(run.exit_code, 0) << run.output;
  EXPECT_TRUE(has(run, "holds 1 other sweep: 1 'first'")) << run.output;

  const auto pooled = runCli({"charts", "--db", db.string(), "--out", (dir / "c").string(), "--no-render"});
  EXPECT_EQ(pooled.exit_code, 2) << pooled.output;
  EXPECT_TRUE(has(pooled, "rocksweep: error: --db: ")) << pooled.output;
  EXPECT_TRUE(has(pooled, "--sweep-id")) << pooled.output;
  EXPECT_TRUE(has(pooled, "--pool")) << pooled.output;
  EXPECT_FALSE(fs::exists(dir / "c"));
  const auto one = runCli({"charts", "--db", db.string(), "--sweep-id", "2", "--out", (dir / "c2").string(), "--no-render"});
  EXPECT_EQ(one.exit_code, 0) << one.output;
  const auto asked = runCli({"charts", "--db", db.string(), "--pool", "--out", (dir / "c").string(), "--no-render"});
  EXPECT_EQ(asked.exit_code, 0) << asked.output;
  EXPECT_TRUE(has(asked, "charts: 2 jobs")) << asked.output;
}

// Trap 4: a refused command leaves no folder, no store and no lock file.
TEST(Issue30, T4RefusedChartsAndMergeCreateNoFiles) {
  TempDir dir;
  const fs::path db = runInto(dir, breakingSpec("four", {5}), "s.db");
  const auto charts = runCli({"charts", "--db", db.string(), "--formats", "jpg", "--out", (dir / "c").string()});
  EXPECT_EQ(charts.exit_code, 2) << charts.output;
  EXPECT_TRUE(has(charts, "rocksweep: error: --formats: ")) << charts.output;
  EXPECT_FALSE(fs::exists(dir / "c"));
  const auto merge = runCli({"merge", (dir / "m.db").string(), (dir / "missing.db").string()});
  EXPECT_EQ(merge.exit_code, 2) << merge.output;
  for (const char* f : {"m.db", "m.db-lock", "m.db-wal", "m.db-shm"}) EXPECT_FALSE(fs::exists(dir / f)) << f;
}

// Trap 5: plain `validate` runs the set the default charts show; `report` refuses a validation
// of another set.
TEST(Issue30, T5PlainValidateRunsTheChartedSetAndReportRefusesAnotherSet) {
  const json charted = json::parse(readFile(kExamples / "default.json"))["base_scene"]["breakage"];
  const json validated = json::parse(readFile(kExamples / "validation_table3.json"))["base_scene"]["breakage"];
  EXPECT_EQ(validated, charted) << "schemas/examples/validation_table3.json must validate the default sweep's set";

  TempDir dir;
  json v = json::parse(readFile(kExamples / "validation_table3.json"));
  v.erase("protocol");  // plain validate does not read it
  v["seeds"] = 1;
  v["cases"] = json::array({{{"name", "tiny"},
                             {"block_volume_m3", 0.01},
                             {"drop_height_m", 10.0},
                             {"min_measured_volume_m3", 1e-4},
                             {"measured_count", 5}}});
  writeFile(dir / "v.json", v.dump());
  const auto val = runCli({"validate", (dir / "v.json").string(), "--out", (dir / "v").string(), "--quiet"});
  ASSERT_EQ(val.exit_code, 0) << val.output;
  const fs::path db = runInto(dir, breakingSpec("five", {5}), "s.db");  // the lab set, not the validated field set
  const auto r = runCli(
      {"report", "--db", db.string(), "--validation", (dir / "v/validation.json").string(), "--out", (dir / "r.html").string()});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(has(r, "rocksweep: error: --validation: ")) << r.output;
  EXPECT_TRUE(has(r, "selection_S_kg_J")) << r.output;
  EXPECT_FALSE(fs::exists(dir / "r.html"));
}

// Trap 6: every refusal is one line "rocksweep: error: WHERE: WHAT", CLI11's own included.
TEST(Issue30, T6EveryMessageHasTheOneForm) {
  TempDir dir;
  json scene = breakingSpec("six", {5})["base_scene"];
  scene["block"]["volume_m3"] = 0.004;
  writeFile(dir / "both.json", scene.dump());
  writeFile(dir / "spec.json", breakingSpec("six", {5}).dump());
  struct Case {
    std::vector<std::string> args;
    std::string where, what;
  };
  const std::vector<Case> cases = {
      {{"status"}, "--db", "required"},
      {{"predict", "--db", "x.db", "--block-diameter-m", "70cm", "--drop-height-m", "10"}, "--block-diameter-m", "70cm"},
      {{"run", (dir / "spec.json").string(), "--workers", "0"}, "--workers", "0"},
      {{"status", "--db", "x.db", "extra"}, "status", "extra"},
      {{"simulate", (dir / "both.json").string()}, "$.block", "volume_m3"},
      {{"simulate", (dir / "spec.json").string()}, "$", "sweep spec"},
  };
  for (const auto& c : cases) {
    const auto r = runCli(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args[0] << ": " << r.output;
    const auto ls = lines(r.output);
    ASSERT_EQ(ls.size(), 1u) << c.args[0] << ": " << r.output;
    EXPECT_EQ(ls[0].rfind("rocksweep: error: " + c.where + ": ", 0), 0u) << ls[0];
    EXPECT_NE(ls[0].find(c.what), std::string::npos) << ls[0];
  }
  const auto both = runCli({"simulate", (dir / "both.json").string()});
  EXPECT_TRUE(has(both, "diameter_m")) << both.output;
  EXPECT_FALSE(has(both, "'not' constraint")) << both.output;
  const auto sweep = runCli({"simulate", (dir / "spec.json").string()});
  EXPECT_TRUE(has(sweep, "rocksweep run")) << sweep.output;
}

// Trap 7: values that look like another unit warn (and the command still runs).
TEST(Issue30, T7ValuesInAnotherUnitWarn) {
  TempDir dir;
  json spec = breakingSpec("seven", {5});
  spec["base_scene"]["materials"]["rock"]["density_kg_m3"] = 2.7;
  spec["base_scene"]["materials"]["rock"]["youngs_modulus_Pa"] = 50e3;
  spec["base_scene"]["breakage"]["t10_max_pct"] = 0.04;
  writeFile(dir / "spec.json", spec.dump());
  const auto r = runCli({"plan", (dir / "spec.json").string(), "--db", (dir / "s.db").string()});
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(has(r, "rocksweep: warning: $.base_scene.materials.rock.density_kg_m3: 2.7")) << r.output;
  EXPECT_TRUE(has(r, "rocksweep: warning: $.base_scene.materials.rock.youngs_modulus_Pa: 50000")) << r.output;
  EXPECT_TRUE(has(r, "rocksweep: warning: $.base_scene.breakage.t10_max_pct: 0.04")) << r.output;
  json two = json::parse(twoSphereSpec("s", {.velocities = 1, .radii = 1, .replicates = 1, .end_time_s = 0.001}))["base_scene"];
  two["materials"]["rock"]["density_kg_m3"] = 2.6;
  writeFile(dir / "scene.json", two.dump());
  const auto sim = runShell("'" + rocksweepBinary() + "' simulate '" + (dir / "scene.json").string() + "' 2>&1 >/dev/null");
  EXPECT_EQ(sim.exit_code, 0) << sim.output;
  EXPECT_TRUE(has(sim, "rocksweep: warning: $.materials.rock.density_kg_m3: 2.6")) << sim.output;
}

// Trap 8: the man page has no build paths and documents `completion`; help shows no default of
// a required option; option values complete from their allowed values.
TEST(Issue30, T8ManPageHelpAndCompletionSayWhatIsTrue) {
  const auto help = runCli({"--help"});
  EXPECT_TRUE(has(help, "completion")) << help.output;
  EXPECT_FALSE(has(help, kBuild.string())) << help.output;
  const auto predict = runCli({"predict", "--help"});
  EXPECT_FALSE(has(predict, "--block-diameter-m FLOAT=0")) << predict.output;
  EXPECT_FALSE(has(predict, "--drop-height-m FLOAT=0")) << predict.output;
  EXPECT_TRUE(has(predict, "REQUIRED")) << predict.output;
  if (runShell("command -v help2man").exit_code == 0) {
    const std::string page = readFile(kBuild / "rocksweep.1");
    ASSERT_FALSE(page.empty());
    EXPECT_EQ(page.find(kBuild.string()), std::string::npos) << "the man page names the build folder";
    EXPECT_NE(page.find(".SS completion"), std::string::npos);
  }
  const fs::path script = kBuild / "rocksweep.bash";
  auto complete = [&](const std::string& words, int cword) {
    return runProgram("bash", {"-c", "source '" + script.string() + "'; COMP_WORDS=(" + words +
                                         "); COMP_CWORD=" + std::to_string(cword) + "; _rocksweep; echo \"${COMPREPLY[*]}\""})
        .output;
  };
  EXPECT_EQ(complete("rocksweep charts --ultimate ''", 3), "paper fractal\n");
  EXPECT_EQ(complete("rocksweep predict --db x.db --ultimate f", 5), "fractal\n");
  EXPECT_EQ(complete("rocksweep charts --formats p", 3), "png pdf\n");
  EXPECT_NE(complete("rocksweep stability --case ''", 3).find("stiff"), std::string::npos);
  EXPECT_EQ(complete("rocksweep run spec.json --wor", 3), "--workers\n");
}

// Trap 9: progress and exit codes say what happened.
TEST(Issue30, T9FailedJobsAreNotCountedDoneAndTheEtaIsUnknownUntilModelled) {
  TempDir dir;
  json spec = json::parse(twoSphereSpec("fail", {.velocities = 2, .radii = 1, .replicates = 1, .end_time_s = 0.02}));
  spec["base_scene"]["numerics"]["energy_tolerance"] = 1e-12;  // any energy error is a divergence
  writeFile(dir / "spec.json", spec.dump());
  const auto r = runCli({"run", (dir / "spec.json").string(), "--db", (dir / "s.db").string(), "--workers", "1"});
  EXPECT_EQ(r.exit_code, 3) << r.output;
  std::vector<std::string> progress;
  for (const auto& l : lines(r.output))
    if (l.rfind("progress: ", 0) == 0) progress.push_back(l);
  ASSERT_GE(progress.size(), 2u) << r.output;
  EXPECT_NE(progress.front().find("ETA unknown"), std::string::npos) << progress.front();
  EXPECT_NE(progress.back().find("0/2 done, 2 failed"), std::string::npos) << progress.back();
}

TEST(Issue30, T9StatusPrintsStandardErrorsWithFewDigits) {
  TempDir dir;
  json spec = json::parse(twoSphereSpec("se", {.velocities = 1, .radii = 1, .replicates = 1, .end_time_s = 0.001}));
  spec["replicates"] = {{"min", 2}, {"max", 2}, {"target", {{"quantity", "result.test_value"}, {"standard_error", 0.01}}}};
  const fs::path db = runInto(dir, spec, "s.db");
  // Two replicates 0.1 and 0.3: standard error 0.1, which prints as 0.09999999999999999 in full.
  execSql(db,
          "UPDATE results SET result_json = json_set(result_json, '$.test_value', 0.1) WHERE rowid = 1;"
          "UPDATE results SET result_json = json_set(result_json, '$.test_value', 0.3) WHERE rowid = 2;");
  const auto r = runCli({"status", "--db", db.string()});
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(has(r, "standard error 0.1")) << r.output;
  EXPECT_FALSE(has(r, "0.0999999")) << r.output;
}

TEST(Issue30, T9SimulateExitsThreeOnAFailedRun) {
  TempDir dir;
  json scene = json::parse(twoSphereSpec("f", {.velocities = 1, .radii = 1, .replicates = 1, .end_time_s = 0.02}))["base_scene"];
  scene["numerics"]["energy_tolerance"] = 1e-12;
  writeFile(dir / "scene.json", scene.dump());
  const auto r = runCli({"simulate", (dir / "scene.json").string(), "--out", (dir / "r.json").string()});
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_EQ(json::parse(readFile(dir / "r.json")).at("status"), "failed");  // the result is still written
  EXPECT_TRUE(has(r, "rocksweep: the run failed")) << r.output;
}

TEST(Issue30, T9SmokeExampleStatesTheOverlapGuardItRunsWith) {
  const std::string text = json::parse(readFile(kExamples / "smoke.json")).at("description");
  const json schema = json::parse(readFile(kSource / "schemas/scene.schema.json"));
  const double guard = schema["properties"]["numerics"]["properties"]["max_overlap_fraction"]["default"];
  std::smatch m;
  ASSERT_TRUE(std::regex_search(text, m, std::regex(R"(([0-9.]+)-radius overlap)"))) << text;
  EXPECT_EQ(std::stod(m[1]), guard) << text;
}

// Outputs go to out/ (not into the results library's source folder), and a finished run leaves
// only the store behind: no -wal, -shm or -lock file.
TEST(Issue30, OutputsGoToOutAndAFinishedRunLeavesOnlyTheStore) {
  TempDir dir;
  writeFile(dir / "spec.json", breakingSpec("outs", {5}).dump());
  RunLimits in_dir;
  in_dir.cwd = dir.path();
  const auto run = runCli({"run", "spec.json", "--quiet"}, in_dir);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_FALSE(fs::exists(dir / "results"));
  EXPECT_EQ(entries(dir / "out"), std::vector<std::string>{"outs.db"});
  for (const std::vector<std::string>& args : {std::vector<std::string>{"status", "--db", "out/outs.db"},
                                               {"check", "--db", "out/outs.db"},
                                               {"plan", "spec.json"},
                                               {"run", "spec.json", "--quiet"},
                                               {"charts", "--db", "out/outs.db", "--out", "out/charts", "--no-render"},
                                               {"report", "--db", "out/outs.db", "--out", "out/report.html"}}) {
    const auto r = runCli(args, in_dir);
    EXPECT_EQ(r.exit_code, 0) << args[0] << ": " << r.output;
  }
  EXPECT_EQ(entries(dir / "out"), (std::vector<std::string>{"charts", "outs.db", "report.html"}));
  const std::string job = readFile(kSource / "scripts/main-job.sh");
  EXPECT_NE(job.find("db=out/default.db"), std::string::npos);
  EXPECT_EQ(job.find("results/"), std::string::npos) << "scripts/main-job.sh still writes into results/";
  const auto help = runCli({"run", "--help"});
  EXPECT_TRUE(has(help, "out/<name>.db")) << help.output;
}

}  // namespace issue30
