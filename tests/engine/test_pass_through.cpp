// Pass-through pairs (Replacement::siblings_pass_through): fragments that overlap at insertion
// exert no force on each other and store no energy until they first separate; then they are an
// ordinary pair. Fragments of a fragment inherit pass-through with what their parent passed through.
#include <rocksweep/engine/breakage_hook.hpp>
#include <rocksweep/engine/simulation.hpp>

#include <gtest/gtest.h>

#include "support/scenes.hpp"

using namespace rocksweep::engine;
using namespace rocksweep::testing;
using nlohmann::json;

namespace {

constexpr double kR = 0.05;  // m

// At its first call splits particle 0 into two spheres of radius kR whose centres are `gap_m`
// apart (overlapping when gap < 2 kR), moving apart along x at +-speed; optionally later splits
// fragment 0 again (into one sphere of the same size at the same place).
class SplitHook final : public BreakageHook {
 public:
  bool pass_through = true;
  double gap_m = 0.05, speed_m_s = 0.2;
  bool resplit = false;
  std::size_t calls = 0;
  std::vector<std::size_t> fragments;
  std::vector<std::size_t> resplit_partners;

  void initialize(BreakageHost&) override {}
  void afterStep(BreakageHost& host, const BreakageStepData&) override {
    ++calls;
    const ParticleStore& p = host.particles();
    if (calls == 1) {
      Replacement rep{0, {}, pass_through, {}};
      for (double sign : {-1.0, 1.0}) {
        ParticleInit f;
        f.position_m = p.position()[0] + Vec3(0.5 * sign * gap_m, 0, 0);
        f.velocity_m_s = Vec3(sign * speed_m_s, 0, 0);
        f.radius_m = kR;
        f.mass_kg = 0.5 * p.mass()[0];
        f.generation = 1;
        rep.fragments.push_back(f);
      }
      fragments = host.replace(std::span<const Replacement>(&rep, 1))[0];
    } else if (calls == 2 && resplit) {
      Replacement rep{fragments[0], {}, true, {}};
      ParticleInit f;
      f.position_m = p.position()[fragments[0]];
      f.velocity_m_s = p.velocity()[fragments[0]];
      f.radius_m = kR;
      f.mass_kg = p.mass()[fragments[0]];
      f.generation = 2;
      rep.fragments.push_back(f);
      const auto idx = host.replace(std::span<const Replacement>(&rep, 1));
      fragments = {0, idx[0][0]};  // the untouched sibling moved to index 0 (stable compaction)
      resplit_partners = host.passThroughPartners(idx[0][0]);
    }
  }
  bool mayStillBreak(std::size_t, const BreakageHost&) const override { return false; }
  bool anyCanBreak(double, const BreakageHost&) const override { return true; }
  void writeResult(json&, const BreakageHost&) const override {}
};

json freeScene() {
  json s;
  s["materials"]["rock"] = rock(0.5, 0.5);
  s["ground"] = {{"type", "none"}};
  s["gravity_m_s2"] = 0.0;
  s["particles"] = nlohmann::json::array({particle(0, 0, 0, 2 * kR)});
  s["numerics"] = {{"end_time_s", 1.0}, {"dt_fraction", 0.1}};
  return s;
}

}  // namespace

TEST(PassThrough, OverlappingSiblingsFeelNoForceStoreNoEnergyAndAreNoContacts) {
  Simulation sim(parseScene(freeScene()));
  auto hook = std::make_unique<SplitHook>();
  SplitHook* h = hook.get();
  sim.setBreakageHook(std::move(hook));
  sim.step();  // the split happens here
  ASSERT_EQ(sim.particles().size(), 2u);
  const auto& f = h->fragments;
  EXPECT_EQ(sim.host().passThroughPartners(f[0]), std::vector<std::size_t>{f[1]});
  EXPECT_EQ(sim.host().contactPartners(f[0]).size(), 0u);
  EXPECT_EQ(sim.contactCount(), 0u);
  EXPECT_EQ(sim.energy().elastic_J, 0.0);
  // Overlap 0.05 m shrinks at 0.4 m/s: they separate after 0.125 s, with their speed unchanged.
  while (sim.time_s() < 0.1) {
    sim.step();
    EXPECT_DOUBLE_EQ(sim.particles().velocity()[f[1]].x(), h->speed_m_s);
  }
  while (sim.time_s() < 0.2) sim.step();
  EXPECT_DOUBLE_EQ(sim.particles().velocity()[f[1]].x(), h->speed_m_s);
  EXPECT_TRUE(sim.host().passThroughPartners(f[0]).empty()) << "separated: an ordinary pair again";
  EXPECT_FALSE(sim.failed()) << sim.failure();
}

TEST(PassThrough, AfterSeparatingTheyCollideAsAnyPair) {
  Simulation sim(parseScene(freeScene()));
  auto hook = std::make_unique<SplitHook>();
  SplitHook* h = hook.get();
  sim.setBreakageHook(std::move(hook));
  sim.step();
  while (sim.time_s() < 0.2) sim.step();
  ASSERT_TRUE(sim.host().passThroughPartners(h->fragments[0]).empty());
  // Send them back toward each other: now they must bounce (restitution 0.5).
  auto v = sim.particles().velocity();
  v[h->fragments[0]] = Vec3(0.2, 0, 0);
  v[h->fragments[1]] = Vec3(-0.2, 0, 0);
  while (sim.time_s() < 0.6) sim.step();
  EXPECT_NEAR(sim.particles().velocity()[h->fragments[1]].x(), 0.5 * 0.2, 0.01);
  EXPECT_FALSE(sim.failed()) << sim.failure();
}

TEST(PassThrough, WithoutTheFlagOverlappingFragmentsRepelAtOnce) {
  // The same insertion as an ordinary replacement: the overlap (half a radius) pushes them apart
  // hard (and trips the 20 % overlap guard), which is what pass-through avoids.
  Simulation sim(parseScene(freeScene()));
  auto hook = std::make_unique<SplitHook>();
  SplitHook* h = hook.get();
  h->pass_through = false;
  sim.setBreakageHook(std::move(hook));
  sim.step();
  EXPECT_GT(sim.energy().elastic_J, 0.0);
  sim.step();
  EXPECT_TRUE(sim.failed() || sim.particles().velocity()[h->fragments[1]].x() > 1.01 * h->speed_m_s);
}

TEST(PassThrough, FragmentsOfAFragmentInheritPassThroughWithItsSiblings) {
  Simulation sim(parseScene(freeScene()));
  auto hook = std::make_unique<SplitHook>();
  SplitHook* h = hook.get();
  h->resplit = true;
  sim.setBreakageHook(std::move(hook));
  sim.step();
  sim.step();  // fragment 0 is replaced while it still overlaps its sibling
  ASSERT_EQ(sim.particles().size(), 2u);
  EXPECT_EQ(h->resplit_partners, std::vector<std::size_t>{h->fragments[0]});
  EXPECT_EQ(sim.energy().elastic_J, 0.0);
  for (int k = 0; k < 20; ++k) sim.step();
  EXPECT_DOUBLE_EQ(sim.particles().velocity()[h->fragments[0]].x(), h->speed_m_s);   // the sibling
  EXPECT_DOUBLE_EQ(sim.particles().velocity()[h->fragments[1]].x(), -h->speed_m_s);  // its niece
}
