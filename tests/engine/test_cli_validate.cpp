// `rocksweep validate`: the Table 3 field validation prints the table (and the counts given
// fragmentation), refuses a counting threshold below the simulated minimum fragment size (that
// count would silently miss mass), and --held-out runs under a registered protocol file whose
// hash the report carries, resuming from its run cache (a corrupt one is exit 2).
#include <gtest/gtest.h>

#include <array>
#include <functional>
#include <vector>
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

TEST(CliValidate, ReportsIncidenceAndTheCountsGivenFragmentationAndAtHalfDMin) {
  TempDir dir;
  const fs::path out = dir / "out";
  const auto r =
      runCli({"validate", write(dir, smallValidation(), "v.json").string(), "--half-d-min", "--quiet", "--out", out.string()});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("Given fragmentation"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("tiny half"), std::string::npos) << r.output;
  const json j = json::parse(std::ifstream(out / "validation.json"));
  const json& g = j["cases"][0]["given_fragmentation"];
  EXPECT_EQ(g["runs"], 2);
  EXPECT_TRUE(g["incidence"]["measured"].is_null()) << "Table 3 says nothing about incidence";
  EXPECT_EQ(g["count"]["n"], g["fragmented_runs"]);
  EXPECT_EQ(j["cases"][0]["half_d_min"]["runs"], 2);
  EXPECT_DOUBLE_EQ(j["half_d_min_fraction"].get<double>(), 0.05);
}

namespace {
// Two small blocks under a protocol file, stopped 0.07 s after the impact with a coarse d_min (about
// 0.05 s a run; 0.2 s at half d_min): the fragments' later flight, which costs seconds, is not
// what these tests check.
json tinyHeldOut() {
  json v = smallValidation();
  v["cases"] = json::array({{{"name", "a"},
                             {"block_volume_m3", 0.05},
                             {"drop_height_m", 3},
                             {"min_measured_volume_m3", 1e-4},
                             {"max_measured_volume_m3", 0.02},
                             {"measured_count", 10}},
                            {{"name", "b"},
                             {"block_volume_m3", 0.08},
                             {"drop_height_m", 3},
                             {"min_measured_volume_m3", 1e-4},
                             {"max_measured_volume_m3", 0.03},
                             {"measured_count", 15}}});
  v["base_scene"]["breakage"]["d_min_fraction"] = 0.1;  // 0.054 m at most, below the 1e-4 m3 threshold's 0.058 m
  v["base_scene"]["breakage"]["t10_max_pct"] = 1.0;
  v["base_scene"]["numerics"] = {{"end_time_s", 0.85}};
  v["protocol"] = "p.json";
  return v;
}
json tinyProtocol() {
  json p = json::parse(std::ifstream(fs::path(ROCKSWEEP_SOURCE_DIR) / "schemas/examples/validation_protocol.json"));
  p["grid"] = json::array({{{"path", "breakage.selection_S_kg_J"}, {"values", {1e-3, 2e-3}}}});
  p["extend"]["max_rounds"] = 0;
  p["min_fragmented_runs"] = 1;
  p["seeds"]["selection"]["per_case"] = 1;
  p["seeds"]["prediction"]["per_case"] = 2;
  p["resolution"]["seeds_per_case"] = 1;
  p["lab_set"]["seeds_per_case"] = 1;
  return p;
}
}  // namespace

TEST(CliValidate, HeldOutReportCarriesTheProtocolsHashAndTheCommit) {
  TempDir dir;
  write(dir, tinyProtocol(), "p.json");
  const fs::path out = dir / "out";
  const auto r = runCli({"validate", write(dir, tinyHeldOut(), "v.json").string(), "--held-out", "--workers", "2", "--quiet",
                         "--out", out.string()});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("## Given fragmentation: held-out and in-sample side by side"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("SMOKE RUN"), std::string::npos) << "2 prediction seeds are not a validation";
  for (const char* f : {"held_out.json", "held_out.md", "held_out.dat", "held_out.gp"}) EXPECT_TRUE(fs::exists(out / f)) << f;
  const json report = json::parse(std::ifstream(out / "held_out.json"));
  const auto sum = runShell("sha256sum '" + (dir / "p.json").string() + "'");
  ASSERT_EQ(sum.exit_code, 0) << sum.output;
  EXPECT_EQ(report["protocol"]["sha256"].get<std::string>(), sum.output.substr(0, 64)) << "the hash of the file that ran";
  EXPECT_EQ(report["protocol"]["file"].get<std::string>(), (dir / "p.json").string());
  // The commit the binary was built from: a commit of this repository (or "unknown" outside git).
  const std::string commit = report["source_commit"];
  if (commit != "unknown") {
    const std::string sha = commit.substr(0, commit.find('+'));
    ASSERT_EQ(sha.size(), 40u) << commit;
    EXPECT_EQ(runShell("git -C '" + std::string(ROCKSWEEP_SOURCE_DIR) + "' cat-file -e " + sha + "^{commit}").exit_code, 0)
        << sha;
  }
  EXPECT_EQ(report["held_out"].size(), 2u);
  EXPECT_EQ(report["lab_set"]["predictions"].size(), 2u);
  EXPECT_EQ(report["lab_set"]["predictions"][0]["runs"], 1);
  EXPECT_EQ(report["resolution"]["cases"].size(), 2u);
  // --protocol names another file; its hash follows.
  json other = tinyProtocol();
  other["name"] = "another";
  write(dir, other, "q.json");
  const auto r2 = runCli({"validate", (dir / "v.json").string(), "--held-out", "--protocol", (dir / "q.json").string(), "--json",
                          "--quiet", "--workers", "2"});
  ASSERT_EQ(r2.exit_code, 0) << r2.output;
  const json report2 = json::parse(r2.output);
  EXPECT_EQ(report2["protocol"]["name"], "another");
  EXPECT_EQ(report2["protocol"]["sha256"].get<std::string>(),
            runShell("sha256sum '" + (dir / "q.json").string() + "'").output.substr(0, 64));
}

TEST(CliValidate, AProtocolWithAnUnknownKeyOrAnEmptyGridIsExitTwoWithItsPathAndNothingRuns) {
  struct Case {
    std::string what, path;
    std::function<void(json&)> edit;
  };
  const std::vector<Case> cases = {
      {"unknown key", "$.seeds.selection.colour", [](json& p) { p["seeds"]["selection"]["colour"] = "grey"; }},
      {"unknown top-level key", "$.grids", [](json& p) { p["grids"] = p["grid"]; }},
      {"empty grid", "$.grid", [](json& p) { p["grid"] = json::array(); }},
      {"empty axis", "$.grid[0].values", [](json& p) { p["grid"][0]["values"] = json::array(); }},
  };
  for (const Case& c : cases) {
    TempDir dir;
    json p = tinyProtocol();
    c.edit(p);
    write(dir, p, "p.json");
    const fs::path out = dir / "out";
    const auto r = runCli({"validate", write(dir, tinyHeldOut(), "v.json").string(), "--held-out", "--out", out.string()});
    EXPECT_EQ(r.exit_code, 2) << c.what << ": " << r.output;
    EXPECT_NE(r.output.find(c.path), std::string::npos) << c.what << ": " << r.output;
    EXPECT_NE(r.output.find("p.json"), std::string::npos) << c.what << ": the message names the protocol file: " << r.output;
    EXPECT_FALSE(fs::exists(out)) << c.what << ": nothing is written for bad input";
  }
  TempDir dir;
  json v = tinyHeldOut();
  v.erase("protocol");
  const auto r = runCli({"validate", write(dir, v, "v.json").string(), "--held-out"});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("$.protocol"), std::string::npos) << r.output;
}

TEST(CliValidate, HeldOutRerunTakesEveryRunFromItsRunCacheAndACorruptCacheIsExitTwoNamingCache) {
  TempDir dir;
  write(dir, tinyProtocol(), "p.json");
  const fs::path v = write(dir, tinyHeldOut(), "v.json");
  // Garbage where a cache should be, named by --cache or the default one in --out: refused
  // before any run, naming --cache, and left byte for byte as it was.
  std::string garbage;
  for (int k = 0; k < 3000; ++k) garbage.push_back(static_cast<char>((k * 7919) % 251));
  writeFile(dir / "bad.db", garbage);
  fs::create_directory(dir / "old");
  writeFile(dir / "old" / "held_out_runs.db", garbage);
  const std::vector<std::vector<std::string>> corrupt = {{"--cache", (dir / "bad.db").string(), "--out", (dir / "o1").string()},
                                                         {"--out", (dir / "old").string()}};
  for (const auto& extra : corrupt) {
    std::vector<std::string> args = {"validate", v.string(), "--held-out", "--quiet", "--workers", "2"};
    args.insert(args.end(), extra.begin(), extra.end());
    const auto r = runCli(args);
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find("--cache: "), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("not a readable rocksweep run cache"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir / "o1" / "held_out.json")) << "nothing ran";
  }
  EXPECT_EQ(readFile(dir / "bad.db"), garbage);
  EXPECT_EQ(readFile(dir / "old" / "held_out_runs.db"), garbage);
  EXPECT_FALSE(fs::exists(dir / "old" / "held_out.json"));
  // Only --held-out keeps a run cache.
  const auto plain = runCli({"validate", v.string(), "--cache", (dir / "x.db").string()});
  EXPECT_EQ(plain.exit_code, 2) << plain.output;
  EXPECT_NE(plain.output.find("--cache: only --held-out"), std::string::npos) << plain.output;
  EXPECT_FALSE(fs::exists(dir / "x.db"));
  const auto both = runCli({"validate", v.string(), "--held-out", "--cache", (dir / "x.db").string(), "--no-cache"});
  EXPECT_EQ(both.exit_code, 2) << both.output;
  EXPECT_NE(both.output.find("--no-cache: "), std::string::npos) << both.output;
  EXPECT_FALSE(fs::exists(dir / "x.db"));

  // A study into --out keeps its runs in --out/held_out_runs.db; the same command again runs
  // nothing and writes the same report, CPU sums included, with every run counted as cached.
  const fs::path out = dir / "out";
  const std::vector<std::string> args = {"validate",  v.string(), "--held-out", "--quiet",
                                         "--workers", "2",        "--out",      out.string()};
  const auto first = runCli(args);
  ASSERT_EQ(first.exit_code, 0) << first.output;
  ASSERT_TRUE(fs::exists(out / "held_out_runs.db"));
  json r1 = json::parse(std::ifstream(out / "held_out.json"));
  const auto runs = r1["cost"]["runs"].get<long>();
  EXPECT_EQ(r1["cost"]["cached_runs"], 0);
  EXPECT_EQ(r1["cost"]["run_commits"], json({{r1["source_commit"].get<std::string>(), runs}}));
  const auto second = runCli(args);
  ASSERT_EQ(second.exit_code, 0) << second.output;
  json r2 = json::parse(std::ifstream(out / "held_out.json"));
  EXPECT_EQ(r2["cost"]["cached_runs"], runs);
  for (json* r : {&r1, &r2}) {
    (*r)["cost"].erase("wall_s");
    (*r)["cost"].erase("cached_runs");
  }
  EXPECT_EQ(json::diff(r1, r2), json::array());
  // --no-cache: every run runs, no cache file.
  const auto off =
      runCli({"validate", v.string(), "--held-out", "--quiet", "--workers", "2", "--out", (dir / "off").string(), "--no-cache"});
  ASSERT_EQ(off.exit_code, 0) << off.output;
  EXPECT_EQ(json::parse(std::ifstream(dir / "off" / "held_out.json"))["cost"]["cached_runs"], 0);
  EXPECT_FALSE(fs::exists(dir / "off" / "held_out_runs.db"));
}
