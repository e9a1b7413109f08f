// Rockfall scene set-up (issue 4, engine side): ballistic start, bed, stop rules, snapshots.
#include <rocksweep/common/input_error.hpp>
#include <rocksweep/engine/scene_config.hpp>
#include <rocksweep/engine/simulate.hpp>
#include <rocksweep/engine/simulation.hpp>

#include <gtest/gtest.h>

#include "support/temp_dir.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>

#include "support/scenes.hpp"

using namespace rocksweep::engine;
using namespace rocksweep::common;
using namespace rocksweep::testing;
using nlohmann::json;

namespace {
json rockfall(double d, double H, double e = 0.5) {
  json s;
  s["materials"]["limestone"] = rock(e, 0.6);
  s["block"] = {{"diameter_m", d}};
  s["drop_height_m"] = H;
  // 5 % of the rock modulus: overlaps stay < 10 % of R at these heights (1e-3 gives > 20 %).
  // dt_fraction 0.05 keeps the ledger within 1e-3 (the default 0.2 gives ~6e-3 here).
  s["numerics"] = {{"stiffness_scale", 0.05}, {"dt_fraction", 0.05}};
  return s;
}
}  // namespace

TEST(Rockfall, BallisticStartAtFirstContact) {
  json s = rockfall(0.5, 5.0);
  s["block"]["impact_angle_deg"] = 30.0;
  const SceneConfig c = parseScene(s);
  ASSERT_EQ(c.particles.size(), 1u);
  const double v = std::sqrt(2.0 * 9.81 * 5.0);
  EXPECT_DOUBLE_EQ(c.rockfall_info.impact_speed_m_s, v);
  EXPECT_DOUBLE_EQ(c.particles[0].position_m.z(), 0.25);  // touching the ground: gap 0
  EXPECT_NEAR(c.particles[0].velocity_m_s.x(), v * 0.5, 1e-12);
  EXPECT_NEAR(c.particles[0].velocity_m_s.z(), -v * std::sqrt(3.0) / 2.0, 1e-12);
  EXPECT_FALSE(c.output_particles);
  // No end time given: the documented cap, twice the bounce series' flight time plus 1 s.
  EXPECT_TRUE(c.rockfall_time_cap);
  EXPECT_NEAR(*c.numerics.end_time_s, 2.0 * 2.0 * 0.5 * v / (9.81 * 0.5) + 1.0, 1e-9);
}

TEST(Rockfall, VolumeGivesEquivalentDiameter) {
  json s = rockfall(1.0, 5.0);
  s["block"] = {{"volume_m3", 4.2}};
  const SceneConfig c = parseScene(s);
  EXPECT_NEAR(c.rockfall_info.block_diameter_m, std::cbrt(6.0 * 4.2 / std::numbers::pi), 1e-12);
  EXPECT_NEAR(c.rockfall_info.block_volume_m3, 4.2, 1e-12);
}

TEST(Rockfall, BlockReboundsWithRestitutionAndLedgerCloses) {
  // The first bounce only (0.2 s): the block is on its way up again.
  json s = rockfall(0.5, 16.5);
  s["numerics"]["end_time_s"] = 0.2;
  const json r = runScene(s);
  ASSERT_EQ(r.at("status"), "ok") << r.dump(1);
  EXPECT_EQ(r.at("features").at("ballistic_start"), true);
  EXPECT_EQ(r.at("features").at("reduced_stiffness"), true);
  EXPECT_FALSE(r.contains("particles"));
  EXPECT_EQ(r.at("stop_reason"), "end_time");
  EXPECT_LT(r.at("energy").at("balance_error").get<double>(), 1e-3);
  // Rebound energy: e^2 of the impact kinetic energy is left (minus a little gravity work).
  const double e0 = r.at("energy").at("initial_J").get<double>();
  const double lost = r.at("energy").at("damping_J").get<double>() + r.at("energy").at("friction_J").get<double>();
  const double ke0 = 0.5 * r.at("rockfall").at("block_mass_kg").get<double>() * 2.0 * 9.81 * 16.5;
  EXPECT_NEAR(lost / ke0, 1.0 - 0.25, 0.02);
  EXPECT_GT(e0, ke0);
  EXPECT_LT(r.at("numerics").at("wall_time_s").get<double>(), 1.0);
}

TEST(Rockfall, GranularBedOfTouchingGrains) {
  json s = rockfall(0.5, 5.0);
  s["ground"] = {{"bed", {{"thickness_m", 0.2}, {"grain_diameter_m", 0.1}, {"extent_factor", 1.0}}}};
  s["numerics"]["stiffness_scale"] = 1.0;  // grains squeezed under the block need the real modulus
  s["numerics"]["end_time_s"] = 0.02;
  const SceneConfig c = parseScene(s);
  // Square layers 0.1 m apart in-plane, pitch d/sqrt(2) vertically: 2 layers fit in 0.2 m.
  EXPECT_EQ(c.rockfall_info.bed_grains, c.particles.size() - 1);
  EXPECT_GT(c.rockfall_info.bed_grains, 100u);
  EXPECT_NEAR(c.rockfall_info.bed_top_z_m, 0.1 + 0.1 / std::numbers::sqrt2, 1e-12);
  EXPECT_NEAR(c.particles[0].position_m.z(), c.rockfall_info.bed_top_z_m + 0.25, 1e-12);
  for (std::size_t i = 1; i < c.particles.size(); ++i) EXPECT_FALSE(c.particles[i].breakable);
  const json r = runScene(s);
  ASSERT_EQ(r.at("status"), "ok") << r.dump(1);
  EXPECT_EQ(r.at("features").at("granular_bed"), true);
  EXPECT_LT(r.at("energy").at("balance_error").get<double>(), 1e-3);
}

TEST(Rockfall, SettlesAndStopsAtRest) {
  json s = rockfall(0.3, 0.01, 0.1);
  s["numerics"]["end_time_s"] = 5.0;
  const json r = runScene(s);
  ASSERT_EQ(r.at("status"), "ok");
  EXPECT_EQ(r.at("stop_reason"), "at_rest");
  EXPECT_LT(r.at("numerics").at("simulated_time_s").get<double>(), 5.0);
}

TEST(Rockfall, SnapshotsWriteHdf5AndXdmf) {
  const rocksweep::testing::TempDir tmp;
  const auto dir = tmp / "snapshots";
  json s = rockfall(0.5, 5.0);
  s["output"] = {{"snapshots", {{"path", (dir / "run.h5").string()}, {"every_s", 0.01}}}, {"particles", true}};
  const json r = runScene(s);
  ASSERT_EQ(r.at("status"), "ok");
  ASSERT_TRUE(std::filesystem::exists(dir / "run.h5"));
  ASSERT_TRUE(std::filesystem::exists(dir / "run.xdmf"));
  std::ifstream in(dir / "run.xdmf");
  std::stringstream text;
  text << in.rdbuf();
  const std::string x = text.str();
  EXPECT_NE(x.find("Polyvertex"), std::string::npos);
  EXPECT_NE(x.find("run.h5:/step_000000/position_m"), std::string::npos);
  std::size_t frames = 0;
  for (std::size_t p = x.find("<Time "); p != std::string::npos; p = x.find("<Time ", p + 1)) ++frames;
  const double t_end = r.at("numerics").at("simulated_time_s").get<double>();
  EXPECT_GE(frames, static_cast<std::size_t>(t_end / 0.01));
  EXPECT_EQ(r.at("particles").size(), 1u);
  std::filesystem::remove_all(dir);
}

TEST(Rockfall, BreakageBlockIsHandledNotIgnored) {
  json s = rockfall(0.05, 0.5);  // below the breakage threshold: only the wiring is tested here
  s["numerics"]["end_time_s"] = 0.01;
  s["breakage"] = {{"d_ref_m", 0.005}, {"e_min_ref_J_kg", 100.0}, {"selection_S_kg_J", 0.002}, {"t10_max_pct", 47.5}};
  // Either the breakage module is linked (the result says so) or the scene is refused.
  try {
    const json r = runScene(s);
    EXPECT_EQ(r.at("features").at("breakage"), true);
  } catch (const InputError& e) {
    EXPECT_EQ(e.jsonPath(), "$.breakage");
  }
}
