// Every sweep in schemas/examples/ validates and expands; smoke.json runs for real.
#include "support/cli_run.hpp"
#include "support/files.hpp"
#include "support/specs.hpp"
#include "support/store_rows.hpp"
#include "support/temp_dir.hpp"
#include "support/sweep_plans.hpp"

#include <rocksweep/common/embedded_schemas.hpp>
#include <rocksweep/common/json_validation.hpp>
#include <rocksweep/sweep/sweep_spec.hpp>

#include <gtest/gtest.h>

using namespace rocksweep::testing;
using namespace rocksweep::testing;

namespace {
const std::filesystem::path kExamples = std::filesystem::path(ROCKSWEEP_SOURCE_DIR) / "schemas" / "examples";
// Examples of other documents are named <schema>_*.json (scene_, calibrate_, validation_); every
// other example is a sweep spec.
bool isSweep(const std::filesystem::path& p) {
  if (p.extension() != ".json") return false;
  const auto name = p.filename().string();
  const auto prefix = name.substr(0, name.find('_'));
  if (prefix == name || prefix == "sweep") return true;
  try {
    rocksweep::common::schemaText(prefix);
    return false;
  } catch (const std::logic_error&) {
    return true;
  }
}
}  // namespace

TEST(SweepExamples, EverySweepExampleValidates) {
  int n = 0;
  for (const auto& entry : std::filesystem::directory_iterator(kExamples)) {
    if (!isSweep(entry.path())) continue;
    SCOPED_TRACE(entry.path().string());
    const auto plan = rocksweep::sweep::planSweepFile(entry.path());
    EXPECT_FALSE(plan.jobs.empty());
    ++n;
  }
  EXPECT_GE(n, 2);  // smoke.json and default.json at least
}

TEST(SweepExamples, SmokeIsAboutTwentyJobsAndDefaultFollowsTable4) {
  // The whole Table 4 grid (56 points at 3 replicates to start) is table4_field.json; the main job
  // is its quick subset with the same scene.
  const auto full = rocksweep::sweep::planSweepFile(kExamples / "table4_field.json");
  EXPECT_EQ(full.jobs.size(), 56u * 3u);
  const auto smoke = rocksweep::sweep::planSweepFile(kExamples / "smoke.json");
  EXPECT_GE(smoke.jobs.size(), 16u);
  EXPECT_LE(smoke.jobs.size(), 24u);
  const auto def = rocksweep::sweep::planSweepFile(kExamples / "default.json");
  for (const auto& j : def.jobs) {
    const double d = j.params["block.diameter_m"].get<double>(), h = j.params["drop_height_m"].get<double>();
    EXPECT_GE(d, 0.5);
    EXPECT_LE(d, 4);
    EXPECT_GE(h, 5);
    EXPECT_LE(h, 200);
    EXPECT_GE(2 * h / d, 2.5);
    EXPECT_LE(2 * h / d, 100);
  }
}

TEST(SweepExamples, SmokeSweepRunsExportsAndChecks) {
  TempDir dir;
  const auto db = dir / "smoke.db";
  const auto r = runCli({"run", (kExamples / "smoke.json").string(), "--db", db.string(), "--workers", "2"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(countRows(db, "SELECT count(*) FROM jobs"), 20);
  // The first sweep a user runs must work: every job done, with a PSD and fragments.
  EXPECT_EQ(countRows(db, "SELECT count(*) FROM jobs WHERE state='done'"), 20) << r.output;
  EXPECT_EQ(countRows(db,
                      "SELECT count(*) FROM results WHERE json_array_length(result_json, '$.psd') > 0 "
                      "AND json_array_length(result_json, '$.fragments') > 0"),
            20);
  const auto check = runCli({"check", "--db", db.string()});
  EXPECT_EQ(check.exit_code, 0) << check.output;
  const auto status = runCli({"status", "--db", db.string(), "--json"});
  EXPECT_EQ(status.exit_code, 0) << status.output;
  EXPECT_NE(status.output.find("\"total\": 20"), std::string::npos) << status.output;
}

TEST(SweepExamples, SlopeIsDxHxSlopeAndASlopeSweepOverGroundMaterialRunsAndCharts) {
  // slope.json: 2 d x 2 H x (flat, 30 deg), the block falling vertically (angle = slope).
  const auto plan = rocksweep::sweep::planSweepFile(kExamples / "slope.json");
  ASSERT_EQ(plan.jobs.size(), 8u);
  int tilted = 0;
  for (const auto& j : plan.jobs) {
    EXPECT_EQ(j.params["ground.slope_deg"], j.params["block.impact_angle_deg"]);
    tilted += j.params["ground.slope_deg"].get<double>() > 0.0 ? 1 : 0;
  }
  EXPECT_EQ(tilted, 4);
  // The same spec cut short (one small point, 0.3 s) with the ground material as an axis too.
  auto spec = nlohmann::json::parse(readFile(kExamples / "slope.json"));
  spec["base_scene"]["materials"]["weak_rock"] = spec["base_scene"]["materials"]["limestone"];
  spec["base_scene"]["materials"]["weak_rock"]["youngs_modulus_Pa"] = 10e9;
  spec["base_scene"]["block"]["material"] = "limestone";
  spec["base_scene"]["numerics"] = {{"end_time_s", 0.3}};
  spec["parameters"][0]["values"] = {0.3};
  spec["parameters"][1]["values"] = {5};
  spec["parameters"].push_back({{"path", "ground.material"}, {"values", {"limestone", "weak_rock"}}});
  TempDir dir;
  writeFile(dir / "spec.json", spec.dump());
  const auto db = dir / "slope.db";
  const auto r = runCli({"run", (dir / "spec.json").string(), "--db", db.string(), "--workers", "2"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(countRows(db, "SELECT count(*) FROM jobs WHERE state='done'"), 4) << r.output;
  EXPECT_EQ(countRows(db, "SELECT count(*) FROM results WHERE json_extract(result_json, '$.slope.slope_deg') = 30"), 2);
  EXPECT_EQ(countRows(db, "SELECT count(*) FROM results WHERE json_extract(result_json, '$.slope') IS NULL"), 2);
  const auto charts = runCli({"charts", "--db", db.string(), "--out", (dir / "charts").string(), "--no-render"});
  EXPECT_EQ(charts.exit_code, 0) << charts.output;
  EXPECT_TRUE(std::filesystem::exists(dir / "charts" / "charts.json"));
}
