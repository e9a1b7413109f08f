// Particle insertion and removal: stable ids, stable compaction, extra columns, and the
// simulation-level replace() used by breakage.
#include <rocksweep/engine/particle_store.hpp>
#include <rocksweep/engine/scene_config.hpp>
#include <rocksweep/engine/simulation.hpp>

#include <gtest/gtest.h>

#include <algorithm>

#include "support/scenes.hpp"

using namespace rocksweep::engine;
using namespace rocksweep::testing;

namespace {
ParticleInit ball(double x, double r = 0.1) {
  ParticleInit p;
  p.position_m = Vec3(x, 0, 0);
  p.radius_m = r;
  p.mass_kg = 1.0;
  return p;
}
// 1200 spheres of radius 0.05 m on a 10 x 10 x 12 lattice of pitch `pitch_m` from height `z0_m`,
// listed in a shuffled order: particle k sits at lattice site (577 k) mod 1200.
nlohmann::json shuffledLattice(double pitch_m, double z0_m) {
  nlohmann::json s;
  s["materials"]["rock"] = rock(0.5, 0.5, 52e6);
  s["particles"] = nlohmann::json::array();
  for (int k = 0; k < 1200; ++k) {
    const int i = (k * 577) % 1200;
    s["particles"].push_back(particle(pitch_m * (i % 10), pitch_m * ((i / 10) % 10), z0_m + pitch_m * (i / 100), 0.05));
  }
  return s;
}
}  // namespace

TEST(ParticleStore, AppendRemoveKeepsIdsOrderAndColumns) {
  ParticleStore s;
  const auto strength = s.addColumn("strength", -1.0);
  for (int i = 0; i < 6; ++i) {
    const auto k = s.append(ball(i));
    s.column(strength)[k] = 10.0 * i;
  }
  EXPECT_EQ(s.addColumn("strength"), strength);  // idempotent
  EXPECT_EQ(s.findColumn("none"), -1);
  const std::vector<std::size_t> gone{4, 1, 4};
  const auto map = s.remove(gone);
  ASSERT_EQ(s.size(), 4u);
  EXPECT_EQ(map, (std::vector<std::int64_t>{0, -1, 1, 2, -1, 3}));
  EXPECT_EQ(std::vector<std::uint64_t>(s.id().begin(), s.id().end()), (std::vector<std::uint64_t>{0, 2, 3, 5}));
  EXPECT_EQ(s.position()[3].x(), 5.0);
  EXPECT_EQ(s.column(strength)[1], 20.0);
  const auto k = s.append(ball(9.0, 0.2));
  EXPECT_EQ(s.id()[k], 6u);  // ids are never reused
  EXPECT_EQ(s.column(strength)[k], -1.0);
  EXPECT_DOUBLE_EQ(s.invInertia()[k], 1.0 / (0.4 * 1.0 * 0.04));
  EXPECT_EQ(s.indexOf(5), 3);
  EXPECT_EQ(s.indexOf(1), -1);
  EXPECT_THROW(s.append(ball(0, 0.0)), std::invalid_argument);
  // Permutation moves every column together.
  const std::vector<std::uint32_t> order{4, 0, 3, 1, 2};
  const auto ids_before = std::vector<std::uint64_t>(s.id().begin(), s.id().end());
  const double strength3 = s.column(strength)[3];
  s.permute(order);
  for (std::size_t k = 0; k < order.size(); ++k) EXPECT_EQ(s.id()[k], ids_before[order[k]]);
  EXPECT_EQ(s.column(strength)[2], strength3);
  EXPECT_EQ(s.radius()[0], 0.2);
}

TEST(ParticleStore, TypedColumnsFollowAppendRemoveAndPermute) {
  // The engine keeps its per-particle state (ground contact, sleep flags, poses) in typed columns:
  // one permute or removal must carry them with the particle, and new particles get the default.
  ParticleStore s;
  const Column<Vec3> spring = s.addTypedColumn<Vec3>(Vec3(-1, -1, -1));
  for (int i = 0; i < 5; ++i) s.append(ball(i));
  const Column<std::uint8_t> flag = s.addTypedColumn<std::uint8_t>(7);  // registered late: every particle has it
  ASSERT_EQ(s.column(flag).size(), 5u);
  EXPECT_EQ(s.column(flag)[4], 7);
  for (std::size_t k = 0; k < 5; ++k)
    s.column(spring)[k] = Vec3(10.0 * static_cast<double>(k), 0, 0), s.column(flag)[k] = static_cast<std::uint8_t>(k);
  const std::vector<std::size_t> gone{1, 3};
  s.remove(gone);
  ASSERT_EQ(s.column(spring).size(), 3u);
  EXPECT_EQ(s.column(spring)[1].x(), 20.0);
  EXPECT_EQ(s.column(flag)[2], 4);
  const auto k = s.append(ball(9.0));
  EXPECT_EQ(s.column(spring)[k], Vec3(-1, -1, -1));
  EXPECT_EQ(s.column(flag)[k], 7);
  const std::vector<std::uint32_t> order{3, 2, 0, 1};
  s.permute(order);
  EXPECT_EQ(s.column(flag)[0], 7);
  EXPECT_EQ(s.column(flag)[1], 4);
  EXPECT_EQ(s.column(spring)[1].x(), 40.0);
  EXPECT_EQ(s.id()[1], 4u);  // the particle and its typed values moved together
  EXPECT_FALSE(Column<double>{}.valid());
}

TEST(SimulationSort, LargeSceneIsSortedInSpaceWithoutChangingThePhysics) {
  // 1200 particles in a shuffled order: the engine re-sorts them (cache locality); the ledger and
  // the set of ids must not notice.
  nlohmann::json s = shuffledLattice(0.105, 0.06);
  s["numerics"] = {{"end_time_s", 0.2}};
  Simulation sim(parseScene(s));
  sim.run();
  ASSERT_FALSE(sim.failed()) << sim.failure();
  EXPECT_LT(sim.energy().balanceError(), 1e-3);
  std::vector<std::uint64_t> ids(sim.particles().id().begin(), sim.particles().id().end());
  EXPECT_FALSE(std::is_sorted(ids.begin(), ids.end()));  // it was reordered
  std::sort(ids.begin(), ids.end());
  for (std::size_t k = 0; k < ids.size(); ++k) EXPECT_EQ(ids[k], k);
}

TEST(SimulationSort, ReSortingDuringAStepKeepsTheKickExact) {
  // 1200 spheres in free fall, stepped (no ballistic shortcut) and rebuilt at every skin crossing,
  // so the store is re-sorted in mid-step several times. Velocity Verlet is exact for a constant
  // force: each sphere must end on its parabola with no spin. (The second half kick once went to
  // the columns' old buffers after a re-sort.)
  nlohmann::json s = shuffledLattice(0.3, 100.0);
  s["numerics"] = {{"end_time_s", 0.3}, {"ballistic_flight", false}};
  auto cfg = parseScene(s);
  cfg.numerics.galilean_rebuild = false;
  Simulation sim(std::move(cfg));
  sim.run();
  ASSERT_FALSE(sim.failed()) << sim.failure();
  const auto ids = sim.particles().id();
  ASSERT_FALSE(std::is_sorted(ids.begin(), ids.end()));  // it was re-sorted
  const double t = sim.time_s(), g = 9.81;
  for (std::size_t k = 0; k < ids.size(); ++k) {
    const int i = static_cast<int>((ids[k] * 577) % 1200);
    const double z0 = 100.0 + 0.3 * (i / 100);
    ASSERT_NEAR(sim.particles().position()[k].z(), z0 - 0.5 * g * t * t, 1e-9) << "id " << ids[k];
    ASSERT_NEAR(sim.particles().velocity()[k].z(), -g * t, 1e-9) << "id " << ids[k];
    ASSERT_EQ(sim.particles().angularVelocity()[k].norm(), 0.0) << "id " << ids[k];
  }
}

TEST(SimulationReplace, SwapsParticlesRebuildsContactsAndKeepsOthersHistory) {
  // Spheres on the ground, 0 and 1 touching and sliding; replace sphere 2 by two smaller ones.
  nlohmann::json s;
  s["materials"]["rock"] = rock(0.5, 0.5, 52e6);
  s["particles"] = nlohmann::json::array();
  for (double x : {0.0, 0.0995, 0.4, 0.7, 1.0}) s["particles"].push_back(particle(x, 0, 0.0499, 0.05, 0.2));
  s["particles"][1]["velocity_m_s"] = {0.2, 0.05, 0.0};
  s["numerics"] = {{"end_time_s", 1.0}};
  Simulation sim(parseScene(s));
  for (int k = 0; k < 5; ++k) sim.step();
  ASSERT_FALSE(sim.failed());
  ASSERT_EQ(sim.host().contactPartners(0), (std::vector<std::size_t>{1}));
  const std::size_t n0 = sim.particles().size();
  const double m0 = sim.particles().mass()[2];
  const Vec3 x0 = sim.particles().position()[2];
  const Vec3 v0 = sim.particles().velocity()[2];
  const auto hist_before = sim.neighborList().history()[sim.neighborList().offsets()[0]].spring_m;
  ASSERT_GT(hist_before.norm(), 0.0);
  Replacement rep;
  rep.parent = 2;
  const double rf = 0.05 / std::cbrt(2.0);  // two halves of the parent's volume
  for (double dx : {-0.041, 0.041}) {
    ParticleInit f;
    f.position_m = Vec3(x0.x() + dx, x0.y(), rf - 1e-4);
    f.velocity_m_s = v0;
    f.radius_m = rf;
    f.mass_kg = 0.5 * m0;
    f.generation = 1;
    rep.fragments.push_back(f);
  }
  const double dt_before = sim.dt_s();
  const double stored_before = sim.energy().stored_J();
  const auto idx = sim.host().replace(std::span<const Replacement>(&rep, 1));
  // What the breakage model would book: the stored energy the replacement removed.
  sim.host().addBreakageEnergy(stored_before - sim.energy().stored_J());
  EXPECT_GT(sim.energy().breakage_J, 0.0);  // the halves sit lower: potential energy released
  ASSERT_EQ(idx.size(), 1u);
  ASSERT_EQ(idx[0].size(), 2u);
  EXPECT_EQ(sim.particles().size(), n0 + 1);
  EXPECT_EQ(idx[0][0], n0 - 1);  // fragments appended after the survivors
  EXPECT_EQ(sim.particles().generation()[idx[0][1]], 1);
  EXPECT_EQ(sim.particles().indexOf(2), -1);
  EXPECT_LT(sim.dt_s(), dt_before);  // smaller particles, smaller Rayleigh step
  EXPECT_EQ(sim.neighborList().history()[sim.neighborList().offsets()[0]].spring_m, hist_before);
  EXPECT_EQ(sim.host().contactPartners(0), (std::vector<std::size_t>{1}));
  EXPECT_TRUE(sim.host().contactPartners(idx[0][0]).empty());  // siblings do not touch
  EXPECT_TRUE(sim.host().touchesGround(idx[0][0]));
  double mass = 0.0;
  for (double m : sim.particles().mass()) mass += m;
  EXPECT_NEAR(mass, n0 * m0, 1e-12 * n0 * m0);
  // The fragments feel the ground right away (forces re-evaluated by replace()).
  EXPECT_GT(sim.particles().force()[idx[0][0]].z(), -sim.particles().mass()[idx[0][0]] * 9.81);
  for (int k = 0; k < 200; ++k) sim.step();
  EXPECT_FALSE(sim.failed()) << sim.failure();
  EXPECT_LT(sim.energy().balanceError(), 1e-3);
}

TEST(SimulationRebuild, GalileanCriterionSkipsRebuildsButMissesNoContact) {
  // A loose cluster (some spheres touching) flying and falling fast, no ground: the pair list
  // only needs rebuilding for relative motion. Same contacts, same summation order: identical
  // physics with far fewer rebuilds.
  auto make = [](bool galilean) {
    nlohmann::json s;
    s["materials"]["rock"] = rock(0.5, 0.5, 52e6);
    s["ground"] = {{"type", "none"}};
    s["particles"] = nlohmann::json::array();
    for (int i = 0; i < 400; ++i) {
      const double jig = 0.02 * ((i * 37) % 11 - 5) / 5.0;
      s["particles"].push_back(
          particle(0.101 * (i % 8), 0.101 * ((i / 8) % 8), 0.101 * (i / 64), 0.05, 20.0 + jig, -5.0, 3.0 - jig));
    }
    s["numerics"] = {{"end_time_s", 0.3}};
    SceneConfig c = parseScene(s);
    c.numerics.galilean_rebuild = galilean;
    auto sim = std::make_unique<Simulation>(std::move(c));
    sim->run();
    return sim;
  };
  const auto a = make(true), b = make(false);
  ASSERT_FALSE(a->failed());
  EXPECT_LT(a->neighborBuilds() * 3, b->neighborBuilds());
  for (std::size_t i = 0; i < a->particles().size(); ++i) {
    EXPECT_EQ(a->particles().position()[i], b->particles().position()[i]);
    EXPECT_EQ(a->particles().velocity()[i], b->particles().velocity()[i]);
  }
  EXPECT_GT(a->energy().damping_J, 0.0);  // there were contacts
}
