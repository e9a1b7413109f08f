// `rocksweep simulate`: result to stdout or --out, exit 2 on bad input.
#include <gtest/gtest.h>

#include <filesystem>

#include <nlohmann/json.hpp>

#include "support/scenes.hpp"
#include "support/cli_run.hpp"
#include "support/files.hpp"
#include "support/temp_dir.hpp"

using namespace rocksweep::testing;

TEST(CliSimulate, WritesResultAndMapsBadInputToExitTwo) {
  TempDir dir;
  auto scene = rocksweep::testing::headOnScene(0.5, 1.0);
  scene["numerics"]["end_time_s"] = 1e-3;
  writeFile(dir / "scene.json", scene.dump());
  const auto written = runCli({"simulate", (dir / "scene.json").string(), "--out", (dir / "result.json").string()});
  ASSERT_EQ(written.exit_code, 0) << written.output;
  const auto result = nlohmann::json::parse(readFile(dir / "result.json"));
  EXPECT_EQ(result.at("status"), "ok");
  EXPECT_EQ(result.at("particles").size(), 2u);

  const auto printed = runShell("'" + rocksweepBinary() + "' simulate '" + (dir / "scene.json").string() + "' 2>/dev/null");
  ASSERT_EQ(printed.exit_code, 0);
  EXPECT_EQ(nlohmann::json::parse(printed.output).at("status"), "ok");

  scene["particles"][1]["material"] = "granite";
  writeFile(dir / "bad.json", scene.dump());
  EXPECT_EQ(runCli({"simulate", (dir / "bad.json").string()}).exit_code, 2);
  EXPECT_EQ(runCli({"simulate", "/nonexistent/scene.json"}).exit_code, 2);
}

TEST(CliSimulate, PolyhedralParticlesRunAndBadShapesExitTwo) {
  TempDir dir;
  nlohmann::json scene;
  scene["materials"]["rock"] = rocksweep::testing::rock();
  scene["particles"] = nlohmann::json::array({{{"position_m", {0.0, 0.0, 0.5}},
                                               {"shape", {{"type", "box"}, {"size_m", {1.0, 1.0, 1.0}}}},
                                               {"orientation", {1.0, 0.0, 0.0, 0.0}}}});
  scene["numerics"] = {{"end_time_s", 1e-3}};
  writeFile(dir / "box.json", scene.dump());
  const auto ok = runCli({"simulate", (dir / "box.json").string(), "--out", (dir / "result.json").string()});
  ASSERT_EQ(ok.exit_code, 0) << ok.output;
  const auto result = nlohmann::json::parse(readFile(dir / "result.json"));
  EXPECT_EQ(result.at("particles").at(0).at("shape"), "polyhedron");
  EXPECT_TRUE(result.at("features").at("polyhedra").get<bool>());

  scene["particles"][0]["shape"].erase("size_m");
  writeFile(dir / "bad.json", scene.dump());
  const auto bad = runCli({"simulate", (dir / "bad.json").string()});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.output.find("$.particles[0].shape"), std::string::npos) << bad.output;
  EXPECT_NE(bad.output.find("size_m"), std::string::npos) << bad.output;
}

TEST(CliSimulate, ASlopeOutsideZeroToEightyDegreesExitsTwoNamingItsPathAndWritesNothing) {
  TempDir dir;
  nlohmann::json scene;
  scene["materials"]["rock"] = rock();
  scene["block"] = {{"diameter_m", 0.3}};
  scene["drop_height_m"] = 2.0;
  for (const double bad : {80.0, -5.0}) {
    scene["ground"] = {{"slope_deg", bad}};
    writeFile(dir / "slope.json", scene.dump());
    const auto r = runCli({"simulate", (dir / "slope.json").string(), "--out", (dir / "result.json").string()});
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find("$.ground.slope_deg"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("[0, 80)"), std::string::npos) << r.output;
    EXPECT_FALSE(std::filesystem::exists(dir / "result.json"));
  }
  // A sweep over the slope with one value out of range: refused before any store exists.
  nlohmann::json spec = {
      {"name", "slope"}, {"base_scene", scene}, {"parameters", {{{"path", "ground.slope_deg"}, {"values", {10, 85}}}}}};
  spec["base_scene"]["ground"] = {{"slope_deg", 10}};
  spec["base_scene"]["breakage"] = table2Breakage();
  writeFile(dir / "spec.json", spec.dump());
  const auto run = runCli({"run", (dir / "spec.json").string(), "--db", (dir / "slope.db").string()});
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("$.parameters[0].values[1]"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("$.ground.slope_deg"), std::string::npos) << run.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "slope.db"));
}
