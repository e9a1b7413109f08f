// A crushed particle's chain unloads with it (issue 25, docs/MODEL.md §6 "Crushing"): the piece it
// pressed into the ground is not thrown out of that contact when the load is gone.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include <rocksweep/engine/simulate.hpp>

#include "support/scenes.hpp"

using nlohmann::json;
using rocksweep::engine::runScene;
using rocksweep::testing::rock;
using rocksweep::testing::table2Breakage;

namespace {

// A 0.3 m body lands at 7 m/s on a 6 cm pebble (breakable) that rests on a 2.5 cm pebble at the
// resolution limit (unbreakable) on the ground: the upper pebble is squeezed and crushed into one
// fragment and fines, as in the main job's fastest runs (MODEL §12), and the run ends just after.
json chainScene(const std::string& crushed_chain) {
  json s;
  s["materials"]["rock"] = rock();
  const double rb = 0.0125, ra = 0.03, eps = 1.25e-6;
  s["particles"] = {{{"position_m", {0.0, 0.0, rb - eps}}, {"radius_m", rb}, {"breakable", false}},
                    {{"position_m", {0.0, 0.0, 2 * rb + ra - eps}}, {"radius_m", ra}, {"breakable", true}},
                    {{"position_m", {0.0, 0.0, 2 * rb + 2 * ra + 0.3 - 1e-4}},
                     {"radius_m", 0.3},
                     {"velocity_m_s", {0.0, 0.0, -7.0}},
                     {"breakable", false}}};
  s["breakage"] = table2Breakage({{"selection_S_kg_J", 0.02},
                                  {"t10_max_pct", 20.0},
                                  {"d_min_m", 0.02},
                                  {"laguerre_iterations", 5},
                                  {"crushed_chain", crushed_chain}});
  s["numerics"] = {{"end_time_s", 2e-4}, {"dt_fraction", 0.1}};
  s["output"] = {{"particles", true}};
  s["seed"] = 1;
  const double t_first = runScene(s).at("breakage").at("first_event_time_s").get<double>();
  EXPECT_GT(t_first, 0.0);
  s["numerics"]["end_time_s"] = t_first + 2e-5;
  return s;
}

// Speed of the lowest particle (the pebble on the ground).
double lowestSpeed(const json& r) {
  double z = 1e300, speed = 0.0;
  for (const json& p : r.at("particles")) {
    if (p.at("position_m")[2].get<double>() >= z) continue;
    z = p.at("position_m")[2].get<double>();
    const json& v = p.at("velocity_m_s");
    speed = std::hypot(v[0].get<double>(), v[1].get<double>(), v[2].get<double>());
  }
  return speed;
}

}  // namespace

TEST(CrushedChain, ThePebbleACrushedParticlePressedIsNotThrownOutOfItsGroundContact) {
  const json r = runScene(chainScene("relax"));
  ASSERT_EQ(r.at("status"), "ok") << r.value("failure", "");
  ASSERT_EQ(r.at("breakage_events").get<int>(), 1);
  ASSERT_EQ(r.at("breakage").at("crushed_particles").get<int>(), 1);
  EXPECT_EQ(r.at("breakage").at("chain_relaxed_partners").get<int>(), 1);
  EXPECT_GT(r.at("breakage").at("max_chain_shift_m").get<double>(), 0.0);
  EXPECT_LT(lowestSpeed(r), 3.5);  // half the impact speed; 1.8 m/s measured
  // The spring energy the pebble gives back is booked as crushing, to round-off.
  EXPECT_LT(r.at("energy").at("breakage_itemisation_error").get<double>(), 1e-12);
  EXPECT_LT(std::abs(r.at("energy").at("balance_error").get<double>()), 0.01);
  EXPECT_LT(std::abs(r.at("energy").at("unbooked_error").get<double>()), 1e-6);
}

TEST(CrushedChain, HoldingTheChainThrowsThePebbleFasterThanTheImpact) {
  // engine 0.11.0's crush (`hold`): the pebble keeps its ground overlap when the load is gone and
  // leaves at 2.8 times the impact speed (19.6 m/s measured).
  const json r = runScene(chainScene("hold"));
  ASSERT_EQ(r.at("status"), "ok") << r.value("failure", "");
  ASSERT_EQ(r.at("breakage").at("crushed_particles").get<int>(), 1);
  EXPECT_EQ(r.at("breakage").at("chain_relaxed_partners").get<int>(), 0);
  EXPECT_GT(lowestSpeed(r), 14.0);
}
