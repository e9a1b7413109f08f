// `rocksweep simulate`: result to stdout or --out, exit 2 on bad input.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "scene_helpers.hpp"

namespace fs = std::filesystem;

namespace {
int run(const std::string& args) {
  const int status = std::system((std::string(ROCKSWEEP_BINARY) + " " + args).c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}
fs::path writeScene(const nlohmann::json& s, const std::string& name) {
  const fs::path p = fs::temp_directory_path() / name;
  std::ofstream(p) << s.dump();
  return p;
}
}  // namespace

TEST(CliSimulate, WritesResultAndMapsBadInputToExitTwo) {
  auto scene = rocksweep::test::headOnScene(0.5, 1.0);
  scene["numerics"]["end_time_s"] = 1e-3;
  const fs::path in = writeScene(scene, "rocksweep_cli_scene.json");
  const fs::path out = fs::temp_directory_path() / "rocksweep_cli_result.json";
  fs::remove(out);
  ASSERT_EQ(run("simulate " + in.string() + " --out " + out.string()), 0);
  std::ifstream f(out);
  const auto result = nlohmann::json::parse(f);
  EXPECT_EQ(result.at("status"), "ok");
  EXPECT_EQ(result.at("particles").size(), 2u);

  const fs::path captured = fs::temp_directory_path() / "rocksweep_cli_stdout.json";
  ASSERT_EQ(run("simulate " + in.string() + " > " + captured.string()), 0);
  std::ifstream g(captured);
  EXPECT_EQ(nlohmann::json::parse(g).at("status"), "ok");

  scene["particles"][1]["material"] = "granite";
  const fs::path bad = writeScene(scene, "rocksweep_cli_bad.json");
  EXPECT_EQ(run("simulate " + bad.string() + " 2>/dev/null"), 2);
  EXPECT_EQ(run("simulate /nonexistent/scene.json 2>/dev/null"), 2);
  for (const auto& p : {in, out, captured, bad}) fs::remove(p);
}
