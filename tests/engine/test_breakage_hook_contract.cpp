// What the engine promises a breakage hook: loading work split by compliance share, the contact
// point, one call per step, replace() from inside afterStep(), the rockfall stop rule.
#include <rocksweep/engine/breakage_hook.hpp>
#include <rocksweep/engine/result_writer.hpp>
#include <rocksweep/engine/scene_config.hpp>
#include <rocksweep/engine/simulation.hpp>

#include <gtest/gtest.h>

#include "support/scenes.hpp"

using namespace rocksweep::engine;
using namespace rocksweep::testing;
using nlohmann::json;

namespace {

// Records the loading work per stable id; optionally splits particle 0 once.
class RecordingHook final : public BreakageHook {
 public:
  std::vector<double> work;  // by stable id
  std::vector<Vec3> point;
  std::uint64_t calls = 0;
  bool split_once = false;
  bool may_break = true;
  std::size_t column = 0;

  void initialize(BreakageHost& host) override {
    column = host.particles().addColumn("cum_work_J");
    work.assign(host.particles().size() + 8, 0.0);
    point.assign(work.size(), Vec3::Zero());
  }
  void afterStep(BreakageHost& host, const BreakageStepData& step) override {
    ++calls;
    auto& p = host.particles();
    ASSERT_EQ(step.loading_work_J.size(), p.size());
    for (std::size_t i = 0; i < p.size(); ++i) {
      work[p.id()[i]] += step.loading_work_J[i];
      p.column(column)[i] += step.loading_work_J[i];
      if (step.loading_work_J[i] > 0.0) point[p.id()[i]] = step.max_contact_point_m[i];
    }
    if (split_once && step.loading_work_J[0] > 0.0) {
      split_once = false;
      Replacement rep{0, {}, false, {}};
      const double r = p.radius()[0] / std::cbrt(2.0);
      for (double dy : {-1.01 * r, 1.01 * r}) {
        ParticleInit f;
        f.position_m = p.position()[0] + Vec3(0, dy, 0);
        f.velocity_m_s = p.velocity()[0];
        f.radius_m = r;
        f.mass_kg = 0.5 * p.mass()[0];
        f.generation = p.generation()[0] + 1;
        rep.fragments.push_back(f);
      }
      const double before = host.kineticEnergy_J(std::vector<std::size_t>{0});
      const auto idx = host.replace(std::span<const Replacement>(&rep, 1));
      ASSERT_EQ(idx[0].size(), 2u);
      EXPECT_NEAR(host.kineticEnergy_J(idx[0]), before, 1e-9 * before);
      host.addBreakageEnergy(0.0);
    }
  }
  bool mayStillBreak(std::size_t, const BreakageHost&) const override { return may_break; }
  bool anyCanBreak(double, const BreakageHost&) const override { return true; }
  void writeResult(json& result, const BreakageHost&) const override { result["hook_calls"] = calls; }
};

}  // namespace

TEST(BreakageHook, EqualSpheresShareLoadingWorkEqually) {
  // Head-on: the loading phase (overlap growing) absorbs the whole relative kinetic energy
  // 1/2 m* v^2, whatever e is (damping work during loading included).
  Simulation sim(parseScene(headOnScene(0.5, 10.0)));
  auto hook = std::make_unique<RecordingHook>();
  RecordingHook* h = hook.get();
  sim.setBreakageHook(std::move(hook));
  for (int k = 0; k < 4000; ++k) sim.step();
  const double m_eff = 0.5 * sphereMass(0.05);
  const double ke_rel = 0.5 * m_eff * 100.0;
  EXPECT_NEAR(h->work[0], 0.5 * ke_rel, 0.02 * ke_rel);
  EXPECT_NEAR(h->work[1], h->work[0], 1e-9 * ke_rel);
  EXPECT_NEAR(h->point[0].x(), 0.0, 1e-3);  // the contact point sits between the spheres
  EXPECT_EQ(h->calls, 4000u);
  EXPECT_EQ(sim.particles().column(h->column)[0], h->work[0]);
}

TEST(BreakageHook, ComplianceShareBetweenMaterialsAndTheGroundsSplit) {
  json s;
  s["materials"]["rock"] = rock();
  s["materials"]["steel"] = steelMaterial();
  s["ground"] = {{"material", "rock"}};
  s["gravity_m_s2"] = 0.0;
  json a = particle(0, 0, 0.5, 0.05, 0, 0, -5.0);
  a["material"] = "steel";
  json b = particle(0, 0, 0.4, 0.05);
  b["material"] = "rock";
  json c = particle(1, 0, 0.05, 0.05, 0, 0, -5.0);  // hits the ground
  c["material"] = "rock";
  s["particles"] = {a, b, c};
  s["numerics"] = {{"end_time_s", 0.004}, {"dt_fraction", 0.02}};
  const double ke = 0.5 * sphereMass(0.05) * 25.0;
  // The ground's loading-work split: `particle` gives the particle all of it, 1/2 m v^2 (m* = m);
  // the default `compliance` splits it as between two particles (same rock: half).
  for (const char* split : {"particle", "compliance"}) {
    s["ground"] = {{"material", "rock"}, {"loading_work_split", split}};
    Simulation sim(parseScene(s));
    auto hook = std::make_unique<RecordingHook>();
    RecordingHook* h = hook.get();
    sim.setBreakageHook(std::move(hook));
    for (int k = 0; k < 200 && h->work[1] == 0.0; ++k) sim.step();
    sim.run();
    const double c_steel = (1 - kSteelPoissonRatio * kSteelPoissonRatio) / kSteelYoungsModulus_Pa,
                 c_rock = (1 - kRockPoissonRatio * kRockPoissonRatio) / kRockYoungsModulus_Pa;
    ASSERT_GT(h->work[1], 0.0);
    EXPECT_NEAR(h->work[0] / (h->work[0] + h->work[1]), c_steel / (c_steel + c_rock), 1e-9);
    const double share = std::string(split) == "particle" ? 1.0 : 0.5;
    EXPECT_NEAR(h->work[2], share * ke, 0.02 * share * ke) << split;
    EXPECT_NEAR(h->point[2].z(), 0.0, 1e-9);  // on the ground plane
  }
}

TEST(BreakageHook, ARigidToolTakesNoShareOfTheLoadingWork) {
  // A rock sphere hit by a rigid tool (same stiffness) takes the whole relative kinetic energy as
  // loading work (the drop-weight test's convention: all input energy is the particle's); two
  // rock spheres split it, whether or not one of them can break.
  json s;
  s["materials"]["rock"] = rock(0.5, 0.5);
  s["materials"]["tool"] = rock(0.5, 0.5);
  s["materials"]["tool"]["rigid_tool"] = true;
  s["ground"] = {{"type", "none"}};
  s["gravity_m_s2"] = 0.0;
  s["numerics"] = {{"end_time_s", 0.004}, {"dt_fraction", 0.02}};
  const double m_eff = 0.5 * sphereMass(0.05), ke = 0.5 * m_eff * 4.0 * 4.0;
  for (bool tool : {true, false}) {
    json a = particle(-0.05, 0, 0, 0.05, 2.0, 0, 0), b = particle(0.05, 0, 0, 0.05, -2.0, 0, 0);
    a["material"] = "rock";
    b["material"] = tool ? "tool" : "rock";
    b["breakable"] = false;
    s["particles"] = {a, b};
    Simulation sim(parseScene(s));
    auto hook = std::make_unique<RecordingHook>();
    RecordingHook* h = hook.get();
    sim.setBreakageHook(std::move(hook));
    sim.run();
    const double share = tool ? 1.0 : 0.5;
    EXPECT_NEAR(h->work[0], share * ke, 0.02 * share * ke);
    EXPECT_NEAR(h->work[1], (1.0 - share) * ke, 0.02 * ke);
  }
}

TEST(BreakageHook, ReplaceFromInsideTheStepAndStopRule) {
  json s;
  s["materials"]["rock"] = rock(0.5, 0.5);
  s["block"] = {{"diameter_m", 0.4}};
  s["drop_height_m"] = 2.0;
  s["numerics"] = {{"stiffness_scale", 0.05}, {"end_time_s", 0.2}, {"dt_fraction", 0.05}};
  Simulation sim(parseScene(s));
  auto hook = std::make_unique<RecordingHook>();
  RecordingHook* h = hook.get();
  h->split_once = true;
  h->may_break = false;
  sim.setBreakageHook(std::move(hook));
  sim.run();
  ASSERT_FALSE(sim.failed()) << sim.failure();
  EXPECT_EQ(sim.particles().size(), 2u);
  EXPECT_EQ(sim.particles().generation()[0], 1);
  // Nothing may break and nothing moves toward the ground any more: stopped before the cap.
  EXPECT_EQ(sim.stopReason(), StopReason::kNoFurtherBreakage);
  EXPECT_LT(sim.time_s(), 0.2);
  for (const auto& v : sim.particles().velocity()) EXPECT_GT(v.z(), -1e-3 * std::sqrt(2 * 9.81 * 2.0));
  const json r = makeResult(sim);
  EXPECT_EQ(r.at("hook_calls"), h->calls);
  EXPECT_EQ(r.at("features").at("breakage"), true);
}
