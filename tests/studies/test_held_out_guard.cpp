// Guard of the committed held-out validation (docs/validation/held_out.json, docs/FIELD_VALIDATION.md):
// it must be of a model version whose sphere results are the current engine's, and a few fresh seeds of the set it chose on all
// cases must still land inside its committed predictive intervals. A model change that moves the field numbers fails here until
// the validation is re-run and committed.
#include <rocksweep/studies/field_validation.hpp>
#include <rocksweep/studies/held_out.hpp>

#include <rocksweep/engine/simulate.hpp>
#include <rocksweep/engine/version.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <future>
#include <vector>

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

json readJson(const fs::path& p) {
  std::ifstream in(p);
  EXPECT_TRUE(in.good()) << p;
  return json::parse(in);
}

// The set the report chose on all cases (its in-sample candidate); null if the report names none.
json chosenSet(const json& report) {
  const std::string chosen = report.at("in_sample").at("candidate");
  for (const auto& c : report.at("candidates"))
    if (c.at("name") == chosen) return c.at("set");
  return nullptr;
}

}  // namespace

TEST(HeldOutGuard, CommittedValidationIsTheCurrentModelsAndFreshSeedsStayInsideItsIntervals) {
  const fs::path src(ROCKSWEEP_SOURCE_DIR);
  const json report = readJson(src / "docs/validation/held_out.json");
  const json file = readJson(src / "schemas/examples/validation_table3.json");
  // The validation's scenes are spheres only, so a report of any version since the last change to
  // sphere results stands (versions compare as major.minor.patch).
  ASSERT_FALSE(file.at("base_scene").dump().find("\"shape\"") != std::string::npos) << "sphere-only scenes expected";
  auto parts = [](const std::string& v) {
    int a = 0, b = 0, c = 0;
    std::sscanf(v.c_str(), "%d.%d.%d", &a, &b, &c);
    return std::array<int, 3>{a, b, c};
  };
  const auto at = parts(report.at("model_version").get<std::string>());
  ASSERT_TRUE(at >= parts(rocksweep::engine::kSphereResultsSince) && at <= parts(rocksweep::engine::kModelVersion))
      << "sphere results changed since the committed report (" << report.at("model_version").get<std::string>()
      << "): re-run scripts/validation-protocol.sh (validate schemas/examples/validation_table3.json --held-out --out "
         "docs/validation) and update docs/FIELD_VALIDATION.md";
  const json set = chosenSet(report);
  ASSERT_FALSE(set.is_null()) << report.at("in_sample").at("candidate");
  const json& cases = file.at("cases");
  const json& preds = report.at("in_sample").at("predictions");
  ASSERT_EQ(preds.size(), cases.size());
  // Fresh seeds 7e9 + 10 case + s, none of the report's (the protocol lists them in used_before).
  // Format 2 reports (issue 26) predict given fragmentation: the fresh runs that fragmented are
  // compared (at the report's fragmented_share); a format-1 report (no "format") predicted over
  // every ok run. Given fragmentation 6 seeds per case: at an incidence near 0.6, 4 would leave a
  // case without a fragmented run one time in 40.
  const bool given_fragmentation = report.value("format", 1) >= 2;
  const double share = report.value("fragmented_share", 0.0);
  const int kSeeds = given_fragmentation ? 6 : 4;
  std::vector<std::future<json>> runs;
  for (std::size_t i = 0; i < cases.size(); ++i)
    for (int s = 0; s < kSeeds; ++s)
      runs.push_back(std::async(std::launch::async, [&, i, s] {
        return rocksweep::engine::runScene(
            rocksweep::studies::heldOutCaseScene(file.at("base_scene"), set, cases[i], 7'000'000'000ull + 10 * i + s));
      }));
  for (std::size_t i = 0; i < cases.size(); ++i) {
    std::vector<double> counts, largest;
    for (int s = 0; s < kSeeds; ++s) {
      const json r = runs[i * kSeeds + static_cast<std::size_t>(s)].get();
      const auto o = rocksweep::studies::outcomeOf(r, cases[i], share, 0.0);
      if (!o.ok) continue;  // failures are counted by the report, not here
      if (given_fragmentation && !o.fragmented) continue;
      counts.push_back(o.count);
      largest.push_back(o.largest_m3);
    }
    ASSERT_GE(counts.size(), given_fragmentation ? 1u : 2u)
        << "case " << cases[i].at("name") << ": too few fresh seeds ended ok" << (given_fragmentation ? " and fragmented" : "");
    double mean = 0;
    for (double c : counts) mean += c / static_cast<double>(counts.size());
    std::sort(largest.begin(), largest.end());
    const double med = largest[largest.size() / 2];
    const json& cnt = preds[i].at("count");
    const json& big = preds[i].at("largest_m3");
    EXPECT_GE(mean, cnt.at("p10").get<double>()) << "case " << cases[i].at("name");
    EXPECT_LE(mean, cnt.at("p90").get<double>()) << "case " << cases[i].at("name");
    EXPECT_GE(med, big.at("p10").get<double>() * (1 - 1e-9)) << "case " << cases[i].at("name");
    EXPECT_LE(med, big.at("p90").get<double>() * (1 + 1e-9)) << "case " << cases[i].at("name");
  }
}

// The charts of the main job are only as validated as their parameters: the default sweep must use
// the set the committed held-out validation chose on all three cases, with the validation's other
// breakage parameters, and say which set it is.
TEST(HeldOutGuard, TheDefaultSweepUsesTheSetTheValidationChose) {
  const fs::path src(ROCKSWEEP_SOURCE_DIR);
  const json report = readJson(src / "docs/validation/held_out.json");
  const json validation = readJson(src / "schemas/examples/validation_table3.json");
  const json sweep = readJson(src / "schemas/examples/default.json");
  const json set = chosenSet(report);
  ASSERT_FALSE(set.is_null()) << report.at("in_sample").at("candidate");
  json expected = validation.at("base_scene").at("breakage");
  for (const auto& [path, value] : set.items()) {
    ASSERT_EQ(path.rfind("breakage.", 0), 0u) << "a candidate outside breakage: " << path;
    expected[path.substr(9)] = value;
  }
  const json& got = sweep.at("base_scene").at("breakage");
  EXPECT_EQ(got, expected) << "default.json breakage " << got.dump() << " against the validated " << expected.dump();
  EXPECT_EQ(sweep.at("base_scene").at("materials"), validation.at("base_scene").at("materials"));
  EXPECT_NE(sweep.at("parameter_set").get<std::string>().find("held-out"), std::string::npos)
      << "the charts' parameter_set should say the set is the held-out validation's";
}
