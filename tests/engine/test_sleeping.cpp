// Sleeping (numerics.sleep_speed_m_s): settled particles that can no longer break are frozen and
// cost nothing until an approaching body touches them; results match a run without sleeping.
#include <rocksweep/engine/result_writer.hpp>
#include <rocksweep/engine/simulate.hpp>
#include <rocksweep/engine/simulation.hpp>

#include <gtest/gtest.h>

#include <fstream>

#include "support/scenes.hpp"

using namespace rocksweep::engine;
using namespace rocksweep::testing;
using nlohmann::json;

namespace {

json droppedSpheres(double sleep_speed_m_s, bool second_arrives) {
  json s;
  s["materials"]["rock"] = rock(0.3, 0.5, kRockYoungsModulus_Pa * 1e-3);
  s["particles"] = nlohmann::json::array({particle(0, 0, 0.06, 0.05, 0, 0, -1.0)});
  // A second sphere falls onto the first one after the first has settled.
  if (second_arrives) s["particles"].push_back(particle(0.01, 0, 1.5, 0.05));
  s["numerics"] = {{"end_time_s", 0.8}, {"dt_fraction", 0.1}, {"sleep_speed_m_s", sleep_speed_m_s}};
  return s;
}

}  // namespace

TEST(Sleeping, ASettledSphereSleepsAndTheLedgerStillCloses) {
  Simulation sim(parseScene(droppedSpheres(1e-3, false)));
  sim.run();
  ASSERT_FALSE(sim.failed()) << sim.failure();
  EXPECT_EQ(sim.sleepingCount(), 1u);
  EXPECT_GT(sim.sleepingParticleSteps(), sim.steps() / 2);
  EXPECT_EQ(sim.particles().velocity()[0].norm(), 0.0);
  EXPECT_LT(std::abs(sim.energy().balanceError()), 1e-3);
  // Resting on the ground: the same height as without sleeping, to a fraction of the overlap.
  Simulation ref(parseScene(droppedSpheres(0.0, false)));
  ref.run();
  EXPECT_EQ(ref.sleepingCount(), 0u);
  EXPECT_EQ(ref.sleepingParticleSteps(), 0u);
  const double overlap = 0.05 - ref.particles().position()[0].z();
  EXPECT_NEAR(sim.particles().position()[0].z(), ref.particles().position()[0].z(), 0.05 * overlap);
}

TEST(Sleeping, AnArrivingBodyWakesTheSleeper) {
  // The first sphere settles and sleeps long before the second one arrives (t = 0.53 s).
  Simulation sim(parseScene(droppedSpheres(1e-3, true)));
  sim.run();
  ASSERT_FALSE(sim.failed()) << sim.failure();
  EXPECT_GT(sim.sleepingParticleSteps(), 1000u);
  EXPECT_GE(sim.wakeUps(), 1u);
  // Hit off-centre, the lower sphere was pushed aside: it moved after waking.
  EXPECT_GT(std::abs(sim.particles().position()[0].x()), 1e-4);
}

TEST(Sleeping, TheGranularBedSleepsUntilHitAndTheBlockEndsWhereItWouldAwake) {
  std::ifstream in(std::string(ROCKSWEEP_SOURCE_DIR) + "/schemas/examples/scene_rockfall_bed.json");
  ASSERT_TRUE(in.good());
  json scene = json::parse(in);
  const json asleep = runScene(scene);
  scene["numerics"]["sleep_speed_m_s"] = 0.0;
  const json awake = runScene(scene);
  ASSERT_EQ(asleep.at("status"), "ok") << asleep.value("failure", "");
  ASSERT_EQ(awake.at("status"), "ok") << awake.value("failure", "");
  EXPECT_TRUE(asleep.at("features").at("sleeping").get<bool>());
  EXPECT_FALSE(awake.at("features").at("sleeping").get<bool>());
  const auto& n = asleep.at("numerics");
  const double particle_steps = n.at("steps").get<double>() * asleep.at("n_particles").get<double>();
  EXPECT_GT(n.at("sleeping_particle_steps").get<double>(), 0.3 * particle_steps);
  // The ledger closes as tightly, and the energy the block lost is the same to 5 %.
  EXPECT_LT(std::abs(asleep.at("energy").at("balance_error").get<double>()), 1e-3);
  const double lost_awake = awake.at("energy").at("damping_J").get<double>() + awake.at("energy").at("friction_J").get<double>();
  const double lost_asleep =
      asleep.at("energy").at("damping_J").get<double>() + asleep.at("energy").at("friction_J").get<double>();
  EXPECT_NEAR(lost_asleep, lost_awake, 0.05 * lost_awake);
}
