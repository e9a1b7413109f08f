// Conservative advancement of separated polyhedron pairs (docs/POLYHEDRA.md §13): a pair whose face
// test left a gap is not tested again until its bodies could have closed it. The skipped tests
// would have found the same separation, so a fresh narrow phase on the same poses must agree with
// the contacts' verdict at every step.
#include <gtest/gtest.h>

#include <cstdio>

#include <rocksweep/engine/contact/polyhedral_contacts.hpp>
#include <rocksweep/engine/scene_config.hpp>
#include <rocksweep/engine/simulation.hpp>

#include "support/scenes.hpp"

using namespace rocksweep::engine;
using namespace rocksweep::testing;
using Eigen::Vector3d;

namespace {
// Bodies in space (no gravity, no ground) at dt 2 us; each pair stays in the list while apart
// (skin_fraction 1), and the approach is stepped through (no ballistic flight).
nlohmann::json spaceScene(const nlohmann::json& bodies) {
  auto scene = polyScene(bodies, 0.2);
  scene["ground"] = {{"type", "none"}};
  scene["gravity_m_s2"] = 0.0;
  scene["numerics"]["dt_s"] = 2e-6;
  scene["numerics"]["skin_fraction"] = 1.0;
  scene["numerics"]["ballistic_flight"] = false;
  return scene;
}

struct Verdicts {
  int touching = 0, apart = 0, axis = 0;  // pair-steps touching, apart, and apart with an axis cached
};

// Steps sim to end_s; at every step a fresh narrow phase on the same poses must agree with each
// pair's verdict.
void stepCheckingVerdicts(Simulation& sim, double end_s, Verdicts& out) {
  shape::NarrowPhase fresh;
  while (sim.time_s() < end_s) {
    sim.step();
    ASSERT_FALSE(sim.failed()) << sim.failure();
    const ContactView cv = sim.contacts();
    ASSERT_NE(cv.polyhedra, nullptr);
    const auto world = cv.store.column(cv.cols.world);
    for (const ShapeContact& c : cv.polyhedra->pairs()) {
      shape::SeparationCache none;
      const bool touching = fresh.polyhedronPolyhedron(world[c.a], world[c.b], none, nullptr).touching;
      ASSERT_EQ(static_cast<bool>(c.touching), touching) << "step " << sim.steps();
      (touching ? out.touching : out.apart) += 1;
      out.axis += !touching && c.cache.kind == shape::SeparationCache::kAxis ? 1 : 0;
    }
  }
}
}  // namespace

TEST(SeparatedPairs, SkippingTheTestsOfAPairApartNeverMissesItsContact) {
  // No gravity, no ground: a 0.2 m box closes a gap on a 0.3 m box at 2 m/s, strikes it and flies
  // off; both spinning (the turn bound dominates), and both still (the travel bound alone, nearly
  // the true closing speed: a bound half as large misses the contact).
  for (const bool spin : {true, false}) {
    auto a = boxParticle({0.3, 0.3, 0.3}, {0, 0, 0});
    auto b = boxParticle({0.2, 0.25, 0.2}, {0.0, 0.0, 0.15 + 0.125 * 1.8 + 0.02});
    b["orientation"] = quatJson(Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Vector3d(1, 1, 0).normalized())));
    b["velocity_m_s"] = {0.1, 0.0, -2.0};
    if (spin) {
      a["angular_velocity_rad_s"] = {3.0, -5.0, 7.0};
      b["angular_velocity_rad_s"] = {-4.0, 6.0, 2.0};
    }
    Simulation sim(parseScene(spaceScene(nlohmann::json::array({a, b}))));
    Verdicts v;
    ASSERT_NO_FATAL_FAILURE(stepCheckingVerdicts(sim, 0.1, v)) << "spin " << spin;
    const int touching_steps = v.touching, apart_steps = v.apart;
    const std::uint64_t skipped = sim.contacts().polyhedra->skippedTests();
    std::printf("spin %d: touching %d, apart %d, skipped %llu\n", spin, touching_steps, apart_steps,
                static_cast<unsigned long long>(skipped));
    EXPECT_GT(touching_steps, 10) << "spin " << spin;         // they met
    EXPECT_GT(apart_steps, 1000) << "spin " << spin;          // before and after
    EXPECT_GT(skipped, apart_steps / 2u) << "spin " << spin;  // most of the apart steps were skipped
  }
}

TEST(SeparatedPairs, APairApartAlongAnEdgeAxisIsSkippedAndNeverMissesItsContact) {
  // Two cubes edge to edge: A turned 45 degrees about x (a top edge along x), B about y (a bottom
  // edge along y), B above A closing at 1 m/s. No face of either separates them once they are near,
  // only the cross product of the two edges (z): its gap must let the pair be skipped like a face's.
  for (const bool spin : {false, true}) {
    const Eigen::Quaterniond qa(Eigen::AngleAxisd(M_PI / 4, Vector3d::UnitX()));
    const Eigen::Quaterniond qb(Eigen::AngleAxisd(M_PI / 4, Vector3d::UnitY()));
    auto a = boxParticle({0.3, 0.3, 0.3}, {0, 0, 0}, qa);
    auto b = boxParticle({0.2, 0.2, 0.2}, {0.01, -0.02, 0.15 * M_SQRT2 + 0.1 * M_SQRT2 + 0.03}, qb);
    b["velocity_m_s"] = {0.0, 0.0, -1.0};
    if (spin) b["angular_velocity_rad_s"] = {0.0, 0.0, 0.5};  // about the axis: the edges keep crossing
    Simulation sim(parseScene(spaceScene(nlohmann::json::array({a, b}))));
    Verdicts v;
    ASSERT_NO_FATAL_FAILURE(stepCheckingVerdicts(sim, 0.06, v)) << "spin " << spin;
    const int touching_steps = v.touching, apart_steps = v.apart, axis_steps = v.axis;
    const std::uint64_t skipped = sim.contacts().polyhedra->skippedTests();
    std::printf("spin %d: touching %d, apart %d (axis %d), skipped %llu\n", spin, touching_steps, apart_steps, axis_steps,
                static_cast<unsigned long long>(skipped));
    EXPECT_GT(touching_steps, 10) << "spin " << spin;
    EXPECT_GT(axis_steps, apart_steps / 4) << "spin " << spin;  // the edge axis held them apart
    EXPECT_GT(skipped, axis_steps / 2u) << "spin " << spin;     // and its gap let most tests go
  }
}

TEST(SeparatedPairs, BodiesFlyingTogetherAreSkippedByTheirRelativeDisplacement) {
  // Two boxes 1 mm apart flying side by side at 10 m/s (a pair of siblings leaving an impact): the
  // gap closes only by their relative motion, which is none, so after the first test every step
  // is skipped (by their travels, each step would close 40 um of the 1 mm gap: 20 um each).
  auto a = boxParticle({0.3, 0.3, 0.3}, {0, 0, 0});
  auto b = boxParticle({0.2, 0.2, 0.2}, {0.25 + 0.001, 0.02, 0.0});
  a["velocity_m_s"] = b["velocity_m_s"] = {3.0, -4.0, 8.66};
  Simulation sim(parseScene(spaceScene(nlohmann::json::array({a, b}))));
  int steps = 0;
  while (sim.time_s() < 0.01) {
    sim.step();
    ASSERT_FALSE(sim.failed()) << sim.failure();
    for (const ShapeContact& c : sim.contacts().polyhedra->pairs()) ASSERT_FALSE(c.touching);
    ++steps;
  }
  const std::uint64_t skipped = sim.contacts().polyhedra->skippedTests();
  std::printf("steps %d, skipped %llu\n", steps, static_cast<unsigned long long>(skipped));
  EXPECT_GE(skipped + 5, static_cast<std::uint64_t>(steps));
}
