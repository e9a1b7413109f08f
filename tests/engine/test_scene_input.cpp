// runScene: bad input is an InputError naming the JSON path; good input gives a complete,
// deterministic result.
#include <rocksweep/common/input_error.hpp>
#include <rocksweep/engine/simulate.hpp>
#include <rocksweep/engine/version.hpp>

#include <gtest/gtest.h>

#include <random>

#include "support/scenes.hpp"

using namespace rocksweep::engine;
using namespace rocksweep::common;
using namespace rocksweep::testing;
using nlohmann::json;

namespace {

std::string pathOf(const json& scene) {
  try {
    runScene(scene);
  } catch (const InputError& e) {
    return e.jsonPath();
  }
  return "<no error>";
}

json smallPile(std::uint64_t seed, int n = 60) {
  std::mt19937_64 g(seed);
  auto u = [&] { return static_cast<double>(g() >> 11) * 0x1.0p-53; };
  json s;
  s["materials"]["rock"] = rock(0.5, 0.5, 52e6);
  s["materials"]["soft"] = rock(0.3, 0.7, 20e6);
  s["interactions"] = {{{"materials", {"rock", "soft"}}, {"restitution", 0.4}}};
  s["ground"] = {{"material", "rock"}};
  s["particles"] = json::array();
  for (int i = 0; i < n; ++i) {
    json p = particle(0.3 * u(), 0.3 * u(), 0.05 + 0.12 * i, 0.02 + 0.03 * u(), u() - 0.5, u() - 0.5, 0);
    p["material"] = i % 3 == 0 ? "soft" : "rock";
    s["particles"].push_back(p);
  }
  s["numerics"] = {{"end_time_s", 0.3}};
  s["seed"] = seed;
  return s;
}

}  // namespace

TEST(SceneInput, UnknownMaterialNamesItsPath) {
  json s = smallPile(1, 5);
  s["particles"][3]["material"] = "granite";
  EXPECT_EQ(pathOf(s), "$.particles[3].material");
  s = smallPile(1, 5);
  s["ground"] = {{"material", "granite"}};
  EXPECT_EQ(pathOf(s), "$.ground.material");
  s = smallPile(1, 5);
  s.erase("ground");  // two materials: the ground's must be named
  EXPECT_EQ(pathOf(s), "$.ground.material");
  s = smallPile(1, 5);
  s["interactions"][0]["materials"][1] = "granite";
  EXPECT_EQ(pathOf(s), "$.interactions[0].materials[1]");
}

TEST(SceneInput, MissingMaterialWithSeveralDefinedIsAnError) {
  json s = smallPile(1, 5);
  s["particles"][2].erase("material");
  EXPECT_EQ(pathOf(s), "$.particles[2].material");
}

TEST(SceneInput, SchemaViolationsNameThePathAndRange) {
  json s = smallPile(1, 5);
  s["materials"]["rock"]["poisson_ratio"] = 0.7;
  try {
    runScene(s);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.jsonPath(), "$.materials.rock.poisson_ratio");
    EXPECT_NE(std::string(e.what()).find("0.49"), std::string::npos) << e.what();
  }
  s = smallPile(1, 5);
  s["numerics"]["dt_fractoin"] = 0.1;  // typo: unknown key
  EXPECT_EQ(pathOf(s).rfind("$.numerics", 0), 0u) << pathOf(s);
}

TEST(SceneInput, CombinationRules) {
  json s = smallPile(1, 5);
  s["numerics"].erase("end_time_s");
  EXPECT_EQ(pathOf(s), "$.numerics");
  s = smallPile(1, 5);
  s["particles"][0]["position_m"] = {0, 0, 0.0};  // half buried
  EXPECT_EQ(pathOf(s), "$.particles[0].position_m");
  s = smallPile(1, 5);
  s["drop_height_m"] = 3.0;
  EXPECT_EQ(pathOf(s), "$.drop_height_m");
  json r;
  r["materials"]["rock"] = rock();
  r["block"] = {{"diameter_m", 1.0}};
  EXPECT_EQ(pathOf(r), "$.drop_height_m");
  r["drop_height_m"] = 5.0;
  r["ground"] = {{"type", "none"}};
  EXPECT_EQ(pathOf(r), "$.ground.type");
  json empty;
  empty["materials"]["rock"] = rock();
  EXPECT_EQ(pathOf(empty), "$");
}

TEST(SceneInput, FixedStepAskingForMoreThanABillionStepsIsRefused) {
  json s = smallPile(1, 5);
  s["numerics"]["dt_s"] = 1e-9;
  s["numerics"]["end_time_s"] = 1e5;  // 10^14 steps: would run for days
  EXPECT_EQ(pathOf(s), "$.numerics.end_time_s");
  s["numerics"]["max_steps"] = 10;  // an explicit cap makes it a bounded run
  EXPECT_EQ(pathOf(s), "<no error>");
}

TEST(SceneResult, HasTheDocumentedKeys) {
  const json r = runScene(smallPile(3, 20));
  EXPECT_EQ(r.at("status"), "ok");
  EXPECT_EQ(r.at("result_format_version"), kResultFormatVersion);
  EXPECT_EQ(r.at("engine_model_version"), kModelVersion);
  EXPECT_EQ(r.at("stop_reason"), "end_time");
  for (const char* k :
       {"initial_J", "kinetic_J", "potential_J", "elastic_J", "damping_J", "friction_J", "breakage_J", "balance_error"})
    EXPECT_TRUE(r.at("energy").contains(k)) << k;
  for (const char* k : {"dt_s", "dt_rayleigh_s", "dt_hertz_s", "steps", "simulated_time_s", "wall_time_s"})
    EXPECT_TRUE(r.at("numerics").contains(k)) << k;
  EXPECT_EQ(r.at("features").at("rolling_resistance"), false);
  EXPECT_EQ(r.at("features").at("ballistic_start"), false);
  EXPECT_EQ(r.at("particles").size(), 20u);
  EXPECT_LT(r.at("energy").at("balance_error").get<double>(), 1e-3);
  EXPECT_GT(r.at("energy").at("damping_J").get<double>(), 0.0);
  EXPECT_NEAR(r.at("numerics").at("simulated_time_s").get<double>(), 0.3, r.at("numerics").at("dt_s").get<double>());
}

TEST(SceneResult, SameSeedIsBitIdentical) {
  json a = runScene(smallPile(11));
  json b = runScene(smallPile(11));
  a["numerics"].erase("wall_time_s");
  b["numerics"].erase("wall_time_s");
  EXPECT_EQ(a.dump(), b.dump());
  EXPECT_GT(a.at("numerics").at("contacts").get<int>(), 0);
}

TEST(SceneResult, RollingResistanceIsOptInAndDissipates) {
  // A sphere rolling on the ground: without rolling resistance it keeps rolling, with it, it stops.
  auto scene = [](double mu_r) {
    json s;
    s["materials"]["rock"] = rock(0.5, 0.8, 52e6);
    if (mu_r > 0) s["materials"]["rock"]["rolling_friction"] = mu_r;
    json p = particle(0, 0, 0.0499, 0.05, 1.0);
    p["angular_velocity_rad_s"] = {0.0, 20.0, 0.0};  // rolling without slip: w r = v
    s["particles"] = nlohmann::json::array({p});
    s["numerics"] = {{"end_time_s", 1.0}};
    return runScene(s);
  };
  const json free = scene(0.0), rolling = scene(0.1);
  EXPECT_EQ(free.at("features").at("rolling_resistance"), false);
  EXPECT_EQ(rolling.at("features").at("rolling_resistance"), true);
  const double v_free = free.at("particles")[0].at("velocity_m_s")[0].get<double>();
  const double v_roll = rolling.at("particles")[0].at("velocity_m_s")[0].get<double>();
  EXPECT_GT(v_free, 0.95);
  EXPECT_LT(v_roll, 0.5);
  EXPECT_LT(rolling.at("energy").at("balance_error").get<double>(), 1e-2);
}

TEST(SceneResult, StiffnessScaleScalesTheTimeStep) {
  json s = smallPile(2, 5);
  const double dt1 = runScene(s).at("numerics").at("dt_rayleigh_s").get<double>();
  s["numerics"]["stiffness_scale"] = 0.01;
  const double dt2 = runScene(s).at("numerics").at("dt_rayleigh_s").get<double>();
  EXPECT_NEAR(dt2 / dt1, 10.0, 1e-9);  // Rayleigh step ~ E^-1/2
}
