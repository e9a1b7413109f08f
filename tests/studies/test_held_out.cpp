// Held-out validation: a case never chooses its own parameters (rigged outcomes where its own
// data would pick another set), the report validates against its schema, and a small real grid
// runs through the CLI in seconds.
#include <rocksweep/studies/held_out.hpp>

#include <rocksweep/common/json_validation.hpp>

#include <gtest/gtest.h>

#include "support/scenes.hpp"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <sys/wait.h>
#include <unistd.h>

namespace fs = std::filesystem;
using nlohmann::json;
using namespace rocksweep::studies;

namespace {

json threeCases() {
  json cases = json::array();
  const char* names[] = {"I", "II", "III"};
  const double volumes[] = {0.5, 4.2, 10.7};
  const int measured[] = {10, 20, 30};
  for (int i = 0; i < 3; ++i)
    cases.push_back({{"name", names[i]},
                     {"block_volume_m3", volumes[i]},
                     {"drop_height_m", 10},
                     {"min_measured_volume_m3", 0.001},
                     {"max_measured_volume_m3", 0.1 * volumes[i]},
                     {"measured_count", measured[i]}});
  return cases;
}

json rockfallBase() {
  json s = json::parse(R"({"block": {"volume_m3": 1.0}, "drop_height_m": 10,
    "breakage": {"d_ref_m": 0.005, "e_min_ref_J_kg": 100, "selection_S_kg_J": 4e-05, "t10_max_pct": 2.75, "d_min_m": 0.00025,
                 "d_min_fraction": 0.025}})");
  s["materials"]["limestone"] = rocksweep::testing::rock();
  return s;
}

// Candidate A (S = 1e-5) hits case I exactly but is 2x high on II and III; B (S = 2e-5) is 10x
// high on I and 1.4x high on II and III. On the other cases B wins for I, A for II and III; on
// all cases A wins. So a held-out choice for I that peeked at I would pick A.
json rigged(const json& scene) {
  const double s = scene.at("breakage").at("selection_S_kg_J").get<double>();
  const double v = scene.at("block").at("volume_m3").get<double>();
  const int c = v < 1 ? 0 : v < 5 ? 1 : 2;
  const double measured[] = {10, 20, 30};
  const double factor = s < 1.5e-5 ? (c == 0 ? 1.0 : 2.0) : (c == 0 ? 10.0 : 1.4);
  const long n =
      std::lround(measured[c] * factor) + static_cast<long>(scene.at("seed").get<std::uint64_t>() % 3) - 1;  // mean exact
  json frags = json::array();
  for (long k = 0; k < n; ++k) frags.push_back({{"volume_m3", 0.01}});
  return {{"status", "ok"}, {"fragments", frags}};
}

// A validation file over the rigged candidates A (S = 1e-5) and B (S = 2e-5).
json riggedFile(const std::string& name, int seeds, int prediction_seeds) {
  return {{"name", name},
          {"base_scene", rockfallBase()},
          {"cases", threeCases()},
          {"seeds", seeds},
          {"held_out",
           {{"prediction_seeds", prediction_seeds},
            {"candidates", {{"grid", {{{"path", "breakage.selection_S_kg_J"}, {"values", {1e-5, 2e-5}}}}}}}}}};
}

}  // namespace

TEST(HeldOut, ChooseUsesOnlyTheTrainingCases) {
  // errors[candidate][case]
  const std::vector<std::vector<double>> e = {{0.0, 2.0, 2.0}, {10.0, 1.5, 1.5}, {INFINITY, 0.1, 0.1}};
  EXPECT_EQ(chooseCandidate(e, {1, 2}), 2u) << "lowest on II and III";
  EXPECT_EQ(chooseCandidate({e[0], e[1]}, {1, 2}), 1u);
  EXPECT_EQ(chooseCandidate({e[0], e[1]}, {0, 1, 2}), 0u);
  EXPECT_EQ(chooseCandidate(e, {0, 1, 2}), 0u) << "a set that failed on one case never wins where that case counts";
  // Nothing eligible: refused, never the first set by default.
  EXPECT_THROW(chooseCandidate({{INFINITY, 1.0}, {2.0, INFINITY}}, {0, 1}), std::runtime_error);
  const auto d = distributionOf({9, 10, 11, 12}, 10);
  EXPECT_DOUBLE_EQ(d.mean, 10.5);
  EXPECT_DOUBLE_EQ(d.median, 10.5);
  EXPECT_DOUBLE_EQ(d.measured_percentile, 37.5);  // 1 below, 1 equal of 4
  EXPECT_NEAR(d.p10, 9.3, 1e-12);
  EXPECT_NEAR(d.p90, 11.7, 1e-12);
}

TEST(HeldOut, RiggedGridNeverLetsACaseChooseItsOwnParametersAndTheReportValidates) {
  json file = riggedFile("rigged", 3, 6);
  rocksweep::common::validateAgainstSchema(file, "validation");
  HeldOutOptions o;
  o.workers = 2;
  o.run = rigged;
  const json r = runHeldOut(file, o);
  rocksweep::common::validateAgainstSchema(r, "held_out_report");
  const std::string a = "breakage.selection_S_kg_J=1e-05", b = "breakage.selection_S_kg_J=2e-05";
  ASSERT_EQ(r["held_out"].size(), 3u);
  EXPECT_EQ(r["held_out"][0]["candidate"], b) << "case I chosen on II and III only";
  EXPECT_EQ(r["held_out"][0]["training_cases"], json::array({"II", "III"}));
  EXPECT_EQ(r["held_out"][1]["candidate"], a);
  EXPECT_EQ(r["held_out"][2]["candidate"], a);
  EXPECT_EQ(r["in_sample"]["candidate"], a) << "on all cases, case I's own fit wins";
  // The held-out prediction of case I is B's: 10x the measured count, far outside its interval.
  EXPECT_NEAR(r["held_out"][0]["count"]["mean"].get<double>(), 100.0, 1.0);
  EXPECT_EQ(r["held_out"][0]["count"]["measured_percentile"], 0.0);
  EXPECT_NEAR(r["in_sample"]["predictions"][0]["count"]["mean"].get<double>(), 10.0, 1.0);
  EXPECT_EQ(r["held_out"][0]["count"]["n"], 6);
  EXPECT_EQ(r["model_version"].get<std::string>().empty(), false);
  const std::string md = heldOutMarkdown(r);
  EXPECT_LT(md.find("## Held-out"), md.find("## In-sample")) << "held-out first";
}

TEST(HeldOut, AFewFailedRunsAreLeftOutAndASetFailingTooOftenIsNotEligible) {
  // The rigged outcomes, but one seed in 4 fails for every set (the sphere runs' overlap-guard
  // rate), and set B fails every run on case II. A is scored on its ok runs and still wins where
  // it did; B, failing on II, can be chosen only where II does not count (for II itself).
  json file = riggedFile("rigged-failures", 8, 8);
  HeldOutOptions o;
  o.workers = 2;
  o.run = [](const json& scene) {
    const auto seed = scene.at("seed").get<std::uint64_t>();
    const bool b = scene.at("breakage").at("selection_S_kg_J").get<double>() > 1.5e-5;
    const double v = scene.at("block").at("volume_m3").get<double>();
    if (seed % 4 == 1 || (b && v > 1 && v < 5)) return json{{"status", "failed"}, {"failure", "overlap"}};
    return rigged(scene);
  };
  const json r = runHeldOut(file, o);
  rocksweep::common::validateAgainstSchema(r, "held_out_report");
  const std::string a = "breakage.selection_S_kg_J=1e-05", b = "breakage.selection_S_kg_J=2e-05";
  EXPECT_EQ(r["held_out"][0]["candidate"], a) << "B is not eligible on II, so I is chosen by A";
  EXPECT_EQ(r["held_out"][1]["candidate"], a);
  EXPECT_EQ(r["in_sample"]["candidate"], a);
  EXPECT_TRUE(r["selection"][1]["case_errors"][1].is_null());
  EXPECT_FALSE(r["selection"][0]["case_errors"][1].is_null()) << "A's few failures leave it eligible";
  EXPECT_EQ(r["selection"][1]["case_failed_runs"][1], 8);
  EXPECT_GT(r["selection"][0]["case_failed_runs"][0].get<int>(), 0);
  EXPECT_GT(r["held_out"][0]["failed_runs"].get<int>(), 0);
  EXPECT_NE(heldOutMarkdown(r).find("failed)"), std::string::npos);
  // Every set failing on a choosing case: refused with a reason, not the first set by default.
  o.run = [](const json& scene) {
    if (scene.at("block").at("volume_m3").get<double>() > 1) return json{{"status", "failed"}, {"failure", "overlap"}};
    return rigged(scene);
  };
  EXPECT_THROW(runHeldOut(file, o), std::runtime_error);
}

TEST(HeldOut, SmallRealGridThroughTheCliInSeconds) {
  const fs::path dir = fs::temp_directory_path() / ("rocksweep_held_out_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  json file = json::parse(std::ifstream(fs::path(ROCKSWEEP_SOURCE_DIR) / "schemas/examples/validation_table3.json"));
  // Two small blocks (about 0.3 s a run) instead of Table 3's three field blocks.
  file["cases"] = json::array({{{"name", "a"},
                                {"block_volume_m3", 0.1},
                                {"drop_height_m", 5},
                                {"min_measured_volume_m3", 1e-4},
                                {"max_measured_volume_m3", 0.03},
                                {"measured_count", 10}},
                               {{"name", "b"},
                                {"block_volume_m3", 0.2},
                                {"drop_height_m", 8},
                                {"min_measured_volume_m3", 1e-4},
                                {"max_measured_volume_m3", 0.05},
                                {"measured_count", 15}}});
  file["held_out"] = {{"selection_seeds", 1},
                      {"prediction_seeds", 2},
                      {"candidates", json::array({{{"name", "S 4e-5"}, {"set", {{"breakage.selection_S_kg_J", 4e-5}}}},
                                                  {{"name", "S 8e-5"}, {"set", {{"breakage.selection_S_kg_J", 8e-5}}}}})}};
  std::ofstream(dir / "v.json") << file.dump();
  const std::string cmd = std::string("'") + ROCKSWEEP_BINARY + "' validate '" + (dir / "v.json").string() +
                          "' --held-out --workers 2 --out '" + (dir / "out").string() + "' > '" + (dir / "log").string() +
                          "' 2>&1";
  const int status = std::system(cmd.c_str());
  std::stringstream log;
  log << std::ifstream(dir / "log").rdbuf();
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << log.str();
  EXPECT_NE(log.str().find("## Held-out"), std::string::npos) << log.str();
  for (const char* f : {"held_out.json", "held_out.md", "held_out.dat", "held_out.gp"})
    EXPECT_TRUE(fs::exists(dir / "out" / f)) << f;
  const json r = json::parse(std::ifstream(dir / "out" / "held_out.json"));
  rocksweep::common::validateAgainstSchema(r, "held_out_report");
  EXPECT_EQ(r["held_out"].size(), 2u);
  EXPECT_EQ(r["prediction_seeds"], 2);

  file["held_out"]["candidates"][1]["set"] = {{"breakage.selection_S_kg_J", -1}};  // an invalid scene: refused, nothing runs
  std::ofstream(dir / "bad.json") << file.dump();
  const std::string bad = std::string("'") + ROCKSWEEP_BINARY + "' validate '" + (dir / "bad.json").string() +
                          "' --held-out > '" + (dir / "log2").string() + "' 2>&1";
  const int bs = std::system(bad.c_str());
  std::stringstream log2;
  log2 << std::ifstream(dir / "log2").rdbuf();
  EXPECT_TRUE(WIFEXITED(bs) && WEXITSTATUS(bs) == 2) << log2.str();
  EXPECT_NE(log2.str().find("$.held_out.candidates"), std::string::npos) << log2.str();
  fs::remove_all(dir);
}
