// Held-out validation under a registered protocol, on rigged outcomes: a split never sees its
// held-out case, a case never chooses its own parameters, a winner on the grid's edge is reported
// and the grid extended by the protocol's rule, predictions are given fragmentation, and the
// report validates against its schema.
#include <rocksweep/studies/held_out.hpp>

#include <rocksweep/common/input_error.hpp>
#include <rocksweep/common/json_validation.hpp>

#include <gtest/gtest.h>

#include "support/held_out_rig.hpp"

#include <cmath>
#include <string>

using nlohmann::json;
using namespace rocksweep::studies;
using namespace rocksweep::testing;

TEST(HeldOut, ChooseOnTrainingGivesTheWinnerTheRunnerUpAndTheMargin) {
  // training[k][candidate]: candidate 2 is best on these two cases, then 1.
  const std::vector<std::vector<double>> t = {{2.0, 1.5, 0.1, INFINITY}, {2.0, 1.5, 0.3, 0.0}};
  const Choice c = chooseOnTraining(t);
  EXPECT_EQ(c.winner, 2u);
  EXPECT_EQ(c.runner_up, 1u);
  EXPECT_DOUBLE_EQ(c.objective, 0.2);
  EXPECT_DOUBLE_EQ(c.margin, 1.3) << "a set not eligible on one case (3) is never the runner-up either";
  const Choice one = chooseOnTraining({{INFINITY, 1.0}});
  EXPECT_EQ(one.winner, 1u);
  EXPECT_EQ(one.runner_up, std::numeric_limits<std::size_t>::max()) << "no eligible runner-up";
  EXPECT_THROW(chooseOnTraining({{INFINITY, 1.0}, {2.0, INFINITY}}), std::runtime_error) << "nothing eligible: refused";
  const auto d = distributionOf({9, 10, 11, 12}, 10);
  EXPECT_DOUBLE_EQ(d.median, 10.5);
  EXPECT_DOUBLE_EQ(d.measured_percentile, 37.5);  // 1 below, 1 equal of 4
  EXPECT_NEAR(d.p10, 9.3, 1e-12);
}

TEST(HeldOut, RiggedGridNeverLetsACaseChooseItsOwnParametersAndPredictsGivenFragmentation) {
  json doc = protocolDoc({1e-5, 2e-5}, 10, 10, 0);
  doc["lab_set"] = {
      {"name", "lab"}, {"set", {{"breakage.selection_S_kg_J", 0.002}, {"breakage.t10_max_pct", 47.5}}}, {"seeds_per_case", 5}};
  doc["resolution"] = {{"seeds_per_case", 4}};
  const json r = runHeldOut(file3(), protocolFromJson(doc, 3, ""), rigOptions(rigged));
  rocksweep::common::validateAgainstSchema(r, "held_out_report");
  // The lab set is reported beside on the prediction seeds (rigged: S >= 1.5e-5 behaves as B), and
  // the in-sample set at half d_min_fraction on the first 4 of them.
  ASSERT_TRUE(r["lab_set"].is_object());
  EXPECT_EQ(r["lab_set"]["predictions"][0]["runs"], 5) << "the lab set's first 5 prediction seeds";
  EXPECT_DOUBLE_EQ(r["lab_set"]["predictions"][0]["count"]["mean"].get<double>(), 100.0);
  ASSERT_TRUE(r["resolution"].is_object());
  EXPECT_DOUBLE_EQ(r["resolution"]["half_d_min_fraction"].get<double>(), 0.0125);
  EXPECT_EQ(r["resolution"]["cases"][0]["at_d_min"]["runs"], 4);
  EXPECT_EQ(r["resolution"]["cases"][0]["at_half_d_min"]["runs"], 4);
  const std::string a = "breakage.selection_S_kg_J=1e-05", b = "breakage.selection_S_kg_J=2e-05";
  ASSERT_EQ(r["held_out"].size(), 3u);
  EXPECT_EQ(r["held_out"][0]["candidate"], b) << "case I chosen on II and III only";
  EXPECT_EQ(r["held_out"][0]["training_cases"], json::array({"II", "III"}));
  EXPECT_EQ(r["held_out"][1]["candidate"], a);
  EXPECT_EQ(r["held_out"][2]["candidate"], a);
  EXPECT_EQ(r["in_sample"]["candidate"], a) << "on all cases, case I's own fit wins";
  // Split I: B scores |ln 1.4| on II and III, A |ln 2|: margin ln 2 - ln 1.4.
  EXPECT_EQ(r["splits"][0]["winner"], b);
  EXPECT_EQ(r["splits"][0]["runner_up"], a);
  EXPECT_NEAR(r["splits"][0]["margin"].get<double>(), std::log(2.0) - std::log(1.4), 1e-9);
  EXPECT_TRUE(r["splits"][3]["held_out_case"].is_null()) << "the last choice is the in-sample one";
  // Given fragmentation: 8 of the 10 prediction seeds fragment (seed % 5 == 0 leaves the block whole),
  // and their count is B's 10x on case I; over all runs the two whole blocks pull the mean down.
  const json& i = r["held_out"][0];
  EXPECT_EQ(i["fragmented_runs"], 8);
  EXPECT_DOUBLE_EQ(i["incidence"]["share"].get<double>(), 0.8);
  EXPECT_LT(i["incidence"]["low"].get<double>(), 0.8);
  EXPECT_GT(i["incidence"]["high"].get<double>(), 0.8);
  EXPECT_TRUE(i["incidence"]["measured"].is_null()) << "Table 3 says nothing about incidence";
  EXPECT_DOUBLE_EQ(i["count"]["mean"].get<double>(), 100.0);
  EXPECT_EQ(i["count"]["measured_percentile"], 0.0) << "every fragmented run counts more than the measured 10";
  EXPECT_DOUBLE_EQ(i["count_all_runs"]["mean"].get<double>(), 0.8 * 100 + 0.2 * 1);
  EXPECT_DOUBLE_EQ(i["largest_m3"]["median"].get<double>(), 0.05);
  EXPECT_DOUBLE_EQ(r["in_sample"]["predictions"][0]["count"]["mean"].get<double>(), 10.0);
  // The curve N(>= V): at the smallest measured volume it is the count, at the largest 1.
  EXPECT_DOUBLE_EQ(i["curve"][0]["mean"].get<double>(), 100.0);
  EXPECT_DOUBLE_EQ(i["curve"][0]["measured"].get<double>(), 10.0);
  EXPECT_DOUBLE_EQ(i["curve"].back()["mean"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(i["curve"].back()["measured"].get<double>(), 1.0);
  EXPECT_TRUE(i["curve"][2]["measured"].is_null());
  EXPECT_FALSE(r["registration_rules_met"].get<bool>()) << "10 prediction seeds is a smoke run";
  const std::string md = heldOutMarkdown(r);
  EXPECT_LT(md.find("## Given fragmentation: held-out and in-sample side by side"), md.find("## Every choice")) << md;
  EXPECT_NE(md.find("SMOKE RUN"), std::string::npos);
  EXPECT_NE(md.find("not in Table 3"), std::string::npos);
}

TEST(HeldOut, ASplitNeverSeesItsHeldOutCase) {
  // The same study twice; the second time every selection run of case I (only its selection
  // seeds) returns something else entirely. Split I (chosen on II and III) must not move at all;
  // the in-sample choice, which reads case I, does.
  const Protocol p = protocolFromJson(protocolDoc({1e-5, 2e-5}, 10, 10, 0), 3, "");
  const json clean = runHeldOut(file3(), p, rigOptions(rigged));
  const json poisoned = runHeldOut(file3(), p, rigOptions([](const json& scene) {
                                     const auto seed = scene.at("seed").get<std::uint64_t>();
                                     const bool selection_of_case_i = seed >= kSelectionFirst && seed < kSelectionFirst + kStride;
                                     if (!selection_of_case_i) return rigged(scene);
                                     const double block = scene.at("block").at("volume_m3").get<double>();
                                     // A's count 30x off on I, B's exact: on all cases B would now win.
                                     return scene.at("breakage").at("selection_S_kg_J").get<double>() < 1.5e-5
                                                ? outcome(300, 0.05, block)
                                                : outcome(10, 0.05, block);
                                   }));
  EXPECT_EQ(withoutTimes(poisoned["splits"][0]), withoutTimes(clean["splits"][0])) << "split I read case I's runs";
  EXPECT_EQ(withoutTimes(poisoned["held_out"][0]), withoutTimes(clean["held_out"][0]));
  EXPECT_NE(poisoned["selection"][0]["case_errors"][0], clean["selection"][0]["case_errors"][0]) << "the poison took";
  EXPECT_NE(poisoned["in_sample"]["candidate"], clean["in_sample"]["candidate"]) << "the in-sample choice reads case I";
  EXPECT_NE(withoutTimes(poisoned["splits"][1]), withoutTimes(clean["splits"][1])) << "split II reads case I";
}

TEST(HeldOut, AWinnerOnTheGridsEdgeIsReportedAndTheGridExtendedByTheProtocolsRule) {
  // The count is off by the factor exp|ln(S / 2.5e-6)| on every case: the optimum lies 4x below the
  // registered grid's lowest S (1e-5).
  auto run = [](const json& scene) {
    const double s = scene.at("breakage").at("selection_S_kg_J").get<double>();
    const double block = scene.at("block").at("volume_m3").get<double>();
    const double measured[] = {10, 20, 30};
    return outcome(std::lround(measured[caseOf(scene)] * std::exp(std::abs(std::log(s / 2.5e-6)))), 0.1 * block, block);
  };
  const json grid = {1e-5, 2e-5, 4e-5};
  // No extension allowed: the winner sits on the low edge and the report says so.
  const json none = runHeldOut(file3(), protocolFromJson(protocolDoc(grid, 3, 3, 0), 3, ""), rigOptions(run));
  rocksweep::common::validateAgainstSchema(none, "held_out_report");
  for (const auto& s : none["splits"]) {
    ASSERT_EQ(s["on_edge"].size(), 1u) << s.dump();
    EXPECT_EQ(s["on_edge"][0]["side"], "low");
    EXPECT_NE(s["on_edge"][0]["reason"].get<std::string>().find("rounds exhausted"), std::string::npos);
  }
  EXPECT_FALSE(none["registration_rules_met"].get<bool>());
  EXPECT_NE(heldOutMarkdown(none).find("**breakage.selection_S_kg_J low"), std::string::npos);
  // One round: 5e-6 is added (the ratio 1/2 continued) and wins, still on the edge.
  const json one = runHeldOut(file3(), protocolFromJson(protocolDoc(grid, 3, 3, 1), 3, ""), rigOptions(run));
  ASSERT_EQ(one["grid"]["extensions"].size(), 1u);
  EXPECT_EQ(one["grid"]["extensions"][0]["side"], "low");
  EXPECT_DOUBLE_EQ(one["grid"]["extensions"][0]["value"].get<double>(), 5e-6);
  EXPECT_EQ(one["in_sample"]["candidate"], "breakage.selection_S_kg_J=5e-06");
  EXPECT_EQ(one["splits"][3]["on_edge"].size(), 1u);
  // Enough rounds: 5e-6, 2.5e-6, 1.25e-6 are added; 2.5e-6 wins inside the grid, on every split.
  const json three = runHeldOut(file3(), protocolFromJson(protocolDoc(grid, 3, 3, 5), 3, ""), rigOptions(run));
  rocksweep::common::validateAgainstSchema(three, "held_out_report");
  EXPECT_EQ(three["grid"]["extensions"].size(), 3u);
  EXPECT_EQ(three["candidates"].size(), 6u);
  for (const auto& s : three["splits"]) {
    EXPECT_EQ(s["winner"], "breakage.selection_S_kg_J=2.5e-06");
    EXPECT_TRUE(s["on_edge"].empty()) << s.dump();
  }
  EXPECT_EQ(three["grid"]["registered"][0]["values"], grid) << "the registered grid is kept beside the extended one";
  EXPECT_NEAR(three["held_out"][0]["count"]["mean"].get<double>(), 10.0, 1e-9);
}

TEST(HeldOut, AProtocolIsCheckedBeforeAnythingRuns) {
  auto refused = [](const json& doc) -> std::string {
    try {
      protocolFromJson(doc, 3, "p.json");
    } catch (const rocksweep::common::InputError& e) {
      return e.jsonPath();
    }
    return "accepted";
  };
  const json ok = protocolDoc({1e-5, 2e-5}, 3, 3, 0);
  EXPECT_EQ(refused(ok), "accepted");
  // The registered protocol reads, for Table 3's three cases, with at least 100 prediction seeds.
  const Protocol registered =
      readProtocol(std::string(ROCKSWEEP_SOURCE_DIR) + "/schemas/examples/validation_protocol.json", 3, "--protocol");
  EXPECT_EQ(registered.sha256.size(), 64u);
  EXPECT_GE(registered.prediction.per_case, registered.min_prediction_seeds);
  EXPECT_LE(registered.grid.size(), 3u);
  json d = ok;
  d["grid"] = json::array();
  EXPECT_EQ(refused(d), "$.grid");
  d = ok;
  d["grid"][0]["values"] = json::array();
  EXPECT_EQ(refused(d), "$.grid[0].values");
  d = ok;
  d["seeds"]["selection"]["colour"] = 1;
  EXPECT_EQ(refused(d), "$.seeds.selection.colour");
  d = ok;
  d["grid"][0]["values"] = {2e-5, 1e-5};
  EXPECT_EQ(refused(d), "$.grid[0].values[1]") << "a numeric axis ascends";
  d = ok;
  d["grid"] = json::array({ok["grid"][0], ok["grid"][0]});
  EXPECT_EQ(refused(d), "$.grid[1].path") << "one axis per path";
  d = ok;
  d["grid"] = json::array({ok["grid"][0], ok["grid"][0], ok["grid"][0], ok["grid"][0]});
  EXPECT_EQ(refused(d), "$.grid") << "three cases determine at most three free parameters";
  d = ok;
  d["seeds"]["prediction"]["first"] = kSelectionFirst + 2 * kStride;  // case III's selection seeds
  EXPECT_EQ(refused(d), "$.seeds.prediction");
  d = ok;
  d["seeds"]["used_before"] =
      json::array({{{"first", kPredictionFirst + kStride}, {"last", kPredictionFirst + kStride}, {"what", "x"}}});
  EXPECT_EQ(refused(d), "$.seeds.prediction") << "seeds an earlier tuning used";
  d = ok;
  d["seeds"]["selection"]["per_case"] = kStride + 1;
  EXPECT_EQ(refused(d), "$.seeds.selection.per_case");
}
