// The quick stability suite (issue 7): every case must pass every criterion. A failure names the
// criterion and its measured value; it is a finding about the engine, not a flaky test.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include <rocksweep/engine/simulate.hpp>
#include <rocksweep/studies/stability.hpp>

namespace rs = rocksweep::studies;

namespace {

class QuickStability : public ::testing::TestWithParam<std::string> {};

rs::StabilityCase caseNamed(const std::string& name) {
  for (const auto& c : rs::stabilitySuite(true)) {
    if (c.name == name) return c;
  }
  throw std::runtime_error("no case " + name);
}

TEST_P(QuickStability, MeetsEveryCriterion) {
  const rs::StabilityOutcome o = rs::runStabilityCase(caseNamed(GetParam()));
  for (const auto& k : o.criteria) EXPECT_TRUE(k.passed) << k.name << ": " << k.detail;
  EXPECT_TRUE(o.passed);
  EXPECT_GT(o.steps, 0.0);
}

std::vector<std::string> quickNames() {
  std::vector<std::string> n;
  for (const auto& c : rs::stabilitySuite(true)) n.push_back(c.name);
  return n;
}

INSTANTIATE_TEST_SUITE_P(Suite, QuickStability, ::testing::ValuesIn(quickNames()), [](const auto& info) {
  std::string s = info.param;
  for (char& ch : s) ch = std::isalnum(static_cast<unsigned char>(ch)) ? ch : '_';
  return s;
});

TEST(StabilitySuite, FullAndQuickHoldTheSameCases) {
  const auto q = rs::stabilitySuite(true), f = rs::stabilitySuite(false);
  ASSERT_EQ(q.size(), f.size());
  for (std::size_t i = 0; i < q.size(); ++i) EXPECT_EQ(q[i].name, f[i].name);
  EXPECT_EQ(q.size(), 13u);  // 3 stiff + 4 corners + 6 extreme
}

// The criteria must catch what they claim to: corrupt a good result and see each one fail.
TEST(StabilityCriteria, DetectCorruptedResults) {
  const rs::StabilityCase c = caseNamed("restitution_0.999");
  nlohmann::json scene = c.scene;
  scene["output"]["particles"] = true;
  const nlohmann::json good = rocksweep::engine::runScene(scene);
  auto failed = [&](const nlohmann::json& r, const std::string& name) {
    for (const auto& k : rs::checkStabilityResult(c, scene, r).criteria) {
      if (k.name == name) return !k.passed;
    }
    ADD_FAILURE() << "criterion " << name << " not checked";
    return false;
  };
  EXPECT_FALSE(failed(good, "mass"));
  EXPECT_FALSE(failed(good, "speed_drop_bound"));
  nlohmann::json r = good;
  r["particles"][0]["mass_kg"] = r["particles"][0]["mass_kg"].get<double>() * (1.0 + 1e-9);
  EXPECT_TRUE(failed(r, "mass"));
  r = good;
  r["particles"][0]["velocity_m_s"][2] = 20.0;  // faster than the 9.9 m/s impact
  EXPECT_TRUE(failed(r, "speed_drop_bound"));
  EXPECT_TRUE(failed(r, "speed_energy_bound"));
  r = good;
  r["particles"][0]["position_m"][2] = -0.01;
  EXPECT_TRUE(failed(r, "ground"));
  r = good;
  r["particles"][0]["velocity_m_s"][0] = std::nan("");
  EXPECT_TRUE(failed(r, "finite"));
  r = good;
  r["numerics"]["dt_s"] = 2.0 * r["numerics"]["dt_rayleigh_s"].get<double>();
  EXPECT_TRUE(failed(r, "dt_bounds"));
  r = good;
  r["energy"]["balance_error"] = 0.05;
  EXPECT_TRUE(failed(r, "energy_ledger"));
}

}  // namespace
