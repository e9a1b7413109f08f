// The breakage hook inside the engine (runScene): events, the itemised breakage energy, exact
// mass bookkeeping, result keys, determinism, and no cost without a breakage block.
#include <gtest/gtest.h>

#include <cmath>

#include <nlohmann/json.hpp>

#include <rocksweep/engine/breakage/fragment_placement.hpp>
#include <rocksweep/engine/breakage/fragmentation.hpp>
#include <rocksweep/engine/breakage/psd.hpp>
#include <rocksweep/engine/simulate.hpp>

#include "support/scenes.hpp"

using nlohmann::json;
using namespace rocksweep::engine;
using rocksweep::testing::rock;
using rocksweep::testing::table2Breakage;

namespace {

json rockfallScene(double diameter_m, double height_m, double d_min_fraction, std::uint64_t seed) {
  json scene = json::parse(R"({
    "numerics": {"stiffness_scale": 0.1, "dt_fraction": 0.1, "end_time_s": 0.15},
    "output": {"particles": false, "counts_above_volume_m3": [1e-4, 1e-3]}
  })");
  scene["block"] = {{"diameter_m", diameter_m}};
  scene["drop_height_m"] = height_m;
  scene["seed"] = seed;
  scene["materials"]["rock"] = rock();
  scene["breakage"] = table2Breakage({{"d_min_fraction", d_min_fraction}});
  return scene;
}

}  // namespace

TEST(BreakageEngine, RockfallBreaksConservesMassAndCreatesNoEnergy) {
  const json r = runScene(rockfallScene(0.5, 5.0, 0.1, 3));
  ASSERT_EQ(r.at("status"), "ok") << r.value("failure", "");
  EXPECT_GE(r.at("breakage_events").get<int>(), 1);
  const json& b = r.at("breakage");
  EXPECT_LE(b.at("mass_balance_error").get<double>(), 1e-12);
  // The placement itself (rigid-body velocities, proxies clear of other bodies) creates no energy:
  // the audit never had to act.
  EXPECT_EQ(b.at("audit_corrections").get<int>(), 0);
  EXPECT_GT(r.at("energy").at("breakage_J").get<double>(), 0.0);
  // Every joule the events removed has its cause, and the causes add up to breakage_J.
  double causes = 0.0;
  for (const auto& [k, v] : r.at("energy").at("breakage_by_cause_J").items()) causes += v.get<double>();
  EXPECT_NEAR(causes, r.at("energy").at("breakage_J").get<double>(), 1e-9 * r.at("energy").at("breakage_J").get<double>());
  EXPECT_LE(r.at("energy").at("breakage_itemisation_error").get<double>(), 1e-12);
  // Result keys.
  const json& frags = r.at("fragments");
  EXPECT_EQ(frags.size(), r.at("n_fragments").get<std::size_t>());
  double mass = r.at("fines_mass_kg").get<double>();
  for (std::size_t i = 0; i < frags.size(); ++i) {
    mass += frags[i].at("mass_kg").get<double>();
    if (i > 0) {
      EXPECT_LE(frags[i].at("mass_kg").get<double>(), frags[i - 1].at("mass_kg").get<double>());
    }
    EXPECT_NEAR(frags[i].at("diameter_m").get<double>(), std::cbrt(6.0 * frags[i].at("volume_m3").get<double>() / M_PI), 1e-12);
  }
  const double block_mass = r.at("rockfall").at("block_mass_kg").get<double>();
  EXPECT_NEAR(mass / block_mass, 1.0, 1e-12);
  const json& psd = r.at("psd");
  ASSERT_GE(psd.size(), 10u);
  EXPECT_DOUBLE_EQ(psd.back().at("passing").get<double>(), 1.0);
  EXPECT_NEAR(psd.back().at("size_m").get<double>(), 0.5, 1e-12);
  for (std::size_t i = 1; i < psd.size(); ++i) EXPECT_GE(psd[i].at("passing"), psd[i - 1].at("passing"));
  EXPECT_GT(psd.front().at("passing").get<double>(), 0.0);  // fines spread below d_min
  EXPECT_EQ(r.at("counts_above_volume").size(), 2u);
  EXPECT_LE(r.at("largest_fragment_fraction").get<double>(), 1.0);
}

TEST(BreakageEngine, SameSeedSameFragmentsOtherSeedOtherFragments) {
  const json a = runScene(rockfallScene(0.3, 5.0, 0.2, 11));
  const json b = runScene(rockfallScene(0.3, 5.0, 0.2, 11));
  const json c = runScene(rockfallScene(0.3, 5.0, 0.2, 12));
  EXPECT_EQ(a.at("fragments"), b.at("fragments"));
  EXPECT_EQ(a.at("psd"), b.at("psd"));
  EXPECT_NE(a.at("fragments"), c.at("fragments"));
}

TEST(BreakageEngine, BelowThresholdNothingBreaks) {
  // 5 cm grain from 0.5 m: E = 4.9 J/kg < E_min(5 cm) = 10 J/kg.
  const json r = runScene(rockfallScene(0.05, 0.5, 0.1, 1));
  ASSERT_EQ(r.at("status"), "ok") << r.value("failure", "");
  EXPECT_EQ(r.at("breakage_events").get<int>(), 0);
  EXPECT_EQ(r.at("n_fragments").get<int>(), 1);
  EXPECT_DOUBLE_EQ(r.at("largest_fragment_fraction").get<double>(), 1.0);
  EXPECT_EQ(r.at("energy").at("breakage_J").get<double>(), 0.0);
}

TEST(BreakageEngine, NoBreakageBlockNoBreakageKeys) {
  json scene = rockfallScene(0.5, 5.0, 0.15, 3);
  scene.erase("breakage");
  const json r = runScene(scene);
  EXPECT_FALSE(r.contains("fragments"));
  EXPECT_FALSE(r.contains("psd"));
  EXPECT_FALSE(r.at("features").at("breakage").get<bool>());
}

TEST(FragmentPlacement, ProxiesOverlapNothing) {
  using namespace rocksweep::engine::breakage;
  std::vector<Eigen::Vector3d> c{{0, 0, 0.01}, {0.05, 0, 0.05}, {0.0, 0.04, 0.06}, {0.3, 0, 0.3}};
  std::vector<double> r_eq{0.03, 0.04, 0.04, 0.05};
  std::vector<SphereObstacle> obs{{{0.3, 0.0, 0.38}, 0.05}};
  const ProxyPlacement p = placeProxies(c, r_eq, obs, 0.0);
  for (std::size_t i = 0; i < c.size(); ++i) {
    EXPECT_GT(p.radius_m[i], 0.0);
    EXPECT_LE(p.radius_m[i], r_eq[i]);
    EXPECT_GE(p.position_m[i].z() - p.radius_m[i], -1e-15);  // ground
    EXPECT_GE((p.position_m[i] - obs[0].center_m).norm(), obs[0].radius_m + p.radius_m[i] - 1e-15);
    for (std::size_t j = i + 1; j < c.size(); ++j)
      EXPECT_GE((p.position_m[i] - p.position_m[j]).norm(), p.radius_m[i] + p.radius_m[j] - 1e-15);
  }
  // The first centroid was closer to the ground than half its radius: pushed up.
  EXPECT_NEAR(p.position_m[0].z(), 0.015, 1e-15);
}

TEST(Psd, FragmentsAndFinesCloseAtTheBlockSize) {
  using namespace rocksweep::engine::breakage;
  const std::vector<SizedMass> frags{{0.5, 3.0}, {0.2, 1.0}};
  const std::vector<FinesRecord> fines{{1.0, 1.0, 47.5, 0.05}};
  const auto q = massPassingCurve(frags, fines, TnFamily{}, 1e-3, 1.0, 31);
  EXPECT_DOUBLE_EQ(q.back().passing, 1.0);
  EXPECT_NEAR(q.front().passing,
              0.2 * ProgenyCurve(47.5, TnFamily{}).passing(1e-3) / ProgenyCurve(47.5, TnFamily{}).passing(0.05), 1e-12);
  // Just above 0.2 m: fines + the 0.2 m fragment = 2/5.
  for (const auto& p : q) {
    if (p.size_m > 0.21 && p.size_m < 0.49) {
      EXPECT_NEAR(p.passing, 0.4, 1e-12);
    }
  }
}

TEST(FragmentPlacement, RelaxationKeepsProxiesLargerAndStillSeparated) {
  using namespace rocksweep::engine::breakage;
  BreakageParams params;
  std::mt19937_64 rng(5);
  const BreakageOutcome out = fragmentParticle(params, 0.05, 1.0, 1000.0, {0, 0, -1}, 0.99, rng);
  std::vector<Eigen::Vector3d> c;
  std::vector<double> r_eq;
  for (const auto& f : out.fragments) c.push_back(f.offset_m), r_eq.push_back(f.equivalent_radius_m);
  PlacementOptions relaxed;
  relaxed.relax_iterations = 20;
  relaxed.container = SphereObstacle{{0, 0, 0}, 0.5};
  const ProxyPlacement plain = placeProxies(c, r_eq, {}, std::nullopt);
  const ProxyPlacement relax = placeProxies(c, r_eq, {}, std::nullopt, relaxed);
  double v_plain = 0.0, v_relax = 0.0, v_eq = 0.0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    v_plain += std::pow(plain.radius_m[i], 3), v_relax += std::pow(relax.radius_m[i], 3), v_eq += std::pow(r_eq[i], 3);
    EXPECT_LE(relax.position_m[i].norm(), 0.5);
    for (std::size_t j = i + 1; j < c.size(); ++j)
      ASSERT_GE((relax.position_m[i] - relax.position_m[j]).norm(), relax.radius_m[i] + relax.radius_m[j] - 1e-12);
  }
  EXPECT_GT(v_relax, 1.3 * v_plain);  // proxies keep more of their volume
  EXPECT_GT(v_relax / v_eq, 0.5);
}

TEST(BreakageEngine, BreakingOnNeighboursAuditsFragmentsAndNeighbours) {
  // A 0.3 m rock hits four unbreakable grains resting on the ground: its fragments are inserted
  // next to (and kept clear of) the neighbours it was pressing on.
  json scene = json::parse(R"({
    "particles": [
      {"position_m": [0.06, 0.06, 0.05], "radius_m": 0.05, "breakable": false},
      {"position_m": [-0.06, 0.06, 0.05], "radius_m": 0.05, "breakable": false},
      {"position_m": [0.06, -0.06, 0.05], "radius_m": 0.05, "breakable": false},
      {"position_m": [-0.06, -0.06, 0.05], "radius_m": 0.05, "breakable": false},
      {"position_m": [0.0, 0.0, 0.233], "radius_m": 0.15, "velocity_m_s": [0, 0, -10]}
    ],
    "breakage": {"d_ref_m": 0.005, "e_min_ref_J_kg": 100, "selection_S_kg_J": 0.002, "t10_max_pct": 47.5,
                 "d_min_fraction": 0.15},
    "numerics": {"stiffness_scale": 0.1, "dt_fraction": 0.1, "end_time_s": 0.02},
    "output": {"particles": false},
    "seed": 4
  })");
  scene["materials"]["rock"] = rock();
  const json r = runScene(scene);
  ASSERT_EQ(r.at("status"), "ok") << r.value("failure", "");
  EXPECT_GE(r.at("breakage_events").get<int>(), 1);
  EXPECT_EQ(r.at("n_particles").get<int>(), r.at("n_fragments").get<int>() + 4);  // the grains are not fragments
  EXPECT_EQ(r.at("breakage").at("audit_corrections").get<int>(), 0);
  EXPECT_GE(r.at("breakage").at("unloaded_contacts").get<int>(), 4);  // the grains it pressed on
  EXPECT_LE(r.at("energy").at("breakage_itemisation_error").get<double>(), 1e-12);
  EXPECT_LE(r.at("breakage").at("max_event_momentum_error_rel").get<double>(), 1e-12);
  EXPECT_LE(r.at("breakage").at("mass_balance_error").get<double>(), 1e-12);
  // The ledger stays closed with breakage_J booked.
  EXPECT_LT(r.at("energy").at("balance_error").get<double>(), 1e-3);
  EXPECT_GT(r.at("energy").at("breakage_J").get<double>(), 0.0);
}

namespace {
// d50 from the result's mass-passing curve, interpolated in log size.
double d50Of(const json& result) {
  const json& psd = result.at("psd");
  for (std::size_t i = 1; i < psd.size(); ++i) {
    const double p0 = psd[i - 1].at("passing"), p1 = psd[i].at("passing");
    if (p1 >= 0.5 && p0 < 0.5) {
      const double s0 = psd[i - 1].at("size_m"), s1 = psd[i].at("size_m");
      return s0 * std::pow(s1 / s0, (0.5 - p0) / (p1 - p0));
    }
  }
  return psd.back().at("size_m");
}
}  // namespace

// Issue 4: for the same block, a higher drop gives a finer PSD (lower d50), over a few seeds, at
// the real rock stiffness and the default sweep's numerics.
TEST(RockfallBreakage, HigherDropGivesLowerD50) {
  auto meanD50 = [](double height_m) {
    double sum = 0;
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      // The default sweep's scene: real stiffness, rolling resistance, runs to their physical end
      // (the higher drop breaks more in the later impacts too).
      // d_min 15 % of the block: 5 s for the six runs (10 %: 25 s), same ordering.
      json scene = rockfallScene(0.5, height_m, 0.15, seed);
      scene["numerics"] = {{"stiffness_scale", 1.0}};
      scene["materials"]["rock"]["rolling_friction"] = 0.2;
      scene["breakage"]["laguerre_iterations"] = 5;
      const json r = runScene(scene);
      EXPECT_EQ(r.at("status"), "ok") << r.value("failure", "");
      EXPECT_NEAR(r.at("psd").back().at("passing").get<double>(), 1.0, 1e-12);
      sum += d50Of(r);
    }
    return sum / 3;
  };
  const double low = meanD50(5.0), high = meanD50(40.0);
  EXPECT_LT(high, low) << "d50 at 40 m " << high << " m, at 5 m " << low << " m";
}

TEST(BreakageEngine, APieceAtTheResolutionLimitSurvivesA60MetrePerSecondImpactUnbroken) {
  // d = 4 cm with d_min = 3.5 cm (> 2^(-1/3) d): no two fragments fit above d_min, so it does not
  // break (LIGGGHTS-PFM's min_break_rad rule) however hard it is hit: driven into the ground at
  // 60 m/s (1800 J/kg >> E_min(4 cm) = 12.5 J/kg), its criterion is met but its mass stays resolved.
  json scene = json::parse(R"({
    "gravity_m_s2": 0.0,
    "particles": [{"position_m": [0, 0, 0.0201], "radius_m": 0.02, "velocity_m_s": [0, 0, -60]}],
    "numerics": {"end_time_s": 0.002, "dt_fraction": 0.1},
    "breakage": {"d_ref_m": 0.005, "e_min_ref_J_kg": 100, "selection_S_kg_J": 0.002, "t10_max_pct": 47.5,
                 "d_min_m": 0.035}
  })");
  scene["materials"]["rock"] = rock();
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    scene["seed"] = seed;
    const json r = runScene(scene);
    ASSERT_EQ(r.at("status"), "ok") << r.value("failure", "");
    EXPECT_EQ(r.at("breakage_events").get<int>(), 0);
    EXPECT_EQ(r.at("n_fragments").get<int>(), 1);
    EXPECT_DOUBLE_EQ(r.at("resolved_mass_fraction").get<double>(), 1.0);
    EXPECT_EQ(r.at("fines_mass_kg").get<double>(), 0.0);
    EXPECT_TRUE(r.at("d50_resolved").get<bool>());
    // Issue 24: an unbroken block's d50 is its own size, exactly (the piece that holds the mass).
    EXPECT_EQ(r.at("d50_m").get<double>(), r.at("fragments")[0].at("diameter_m").get<double>());
    // Nothing in the scene can break, so no breakage books were kept at all.
    EXPECT_EQ(r.at("numerics").at("breakage_active_steps").get<int>(), 0);
  }
}

TEST(FragmentPlacement, AProxyWithNoRoomForHalfItsRadiusIsTrapped) {
  using namespace rocksweep::engine::breakage;
  // A centroid in the 1 cm gap between the ground and a resting body (centre 6 cm, radius 5 cm):
  // a proxy of r_eq = 2 cm has no room for 1 cm there. The second one is free.
  const std::vector<Eigen::Vector3d> c{{0, 0, 0.005}, {0.5, 0, 0.1}};
  const std::vector<double> r_eq{0.02, 0.02};
  const std::vector<SphereObstacle> obs{{{0, 0, 0.06}, 0.05}};
  PlacementOptions opt;
  opt.container = SphereObstacle{{0, 0, 0.005}, 0.03};  // the parent sat in the gap: no room at its centre either
  opt.trapped_fraction = 0.5;
  opt.siblings_pass_through = true;
  const ProxyPlacement p = placeProxies(c, r_eq, obs, 0.0, opt);
  EXPECT_TRUE(p.trapped[0]);
  EXPECT_FALSE(p.trapped[1]);
  EXPECT_DOUBLE_EQ(p.radius_m[1], 0.02);  // full size, no sibling shrinking
  opt.trapped_fraction = 0.0;             // the old behaviour: a tiny proxy, never trapped
  const ProxyPlacement q = placeProxies(c, r_eq, obs, 0.0, opt);
  EXPECT_FALSE(q.trapped[0]);
  EXPECT_LT(q.radius_m[0], 0.01);
}

TEST(BreakageEngine, AVelocityFactorBelowOneIsBookedAndTheLedgerStillCloses) {
  // The sensitivity option f < 1 takes (1 - f^2) of the fragments' kinetic energy: booked under its
  // own cause; the default (1) books none.
  json a = rockfallScene(0.5, 10.0, 0.1, 2);
  json b = a;
  b["breakage"]["fragment_velocity_factor"] = 0.485;
  const json ra = runScene(a), rb = runScene(b);
  ASSERT_EQ(ra.at("status"), "ok") << ra.value("failure", "");
  ASSERT_EQ(rb.at("status"), "ok") << rb.value("failure", "");
  EXPECT_LE(std::abs(ra.at("energy").at("balance_error").get<double>()), 1e-2);
  EXPECT_LE(std::abs(rb.at("energy").at("balance_error").get<double>()), 1e-2);
  EXPECT_EQ(ra.at("energy").at("breakage_by_cause_J").at("velocity_factor").get<double>(), 0.0);
  EXPECT_GT(rb.at("energy").at("breakage_by_cause_J").at("velocity_factor").get<double>(), 0.0);
  const double per_event_a = ra.at("energy").at("breakage_J").get<double>() / ra.at("breakage_events").get<double>();
  const double per_event_b = rb.at("energy").at("breakage_J").get<double>() / rb.at("breakage_events").get<double>();
  EXPECT_GT(per_event_b, per_event_a);
}

TEST(BreakageEngine, ProgenyDoesNotDependOnTheTimeStep) {
  // The default rule breaks a particle at the end of its loading episode with t10 = A P of the
  // whole episode: the first impact's progeny is the same at dt_fraction 0.05, 0.1 and 0.2
  // (fines fraction within 0.02 over 6 seeds; at the first impact P saturates, so the fines are
  // set by t10 = A P(e) and the episode's energy, which the step must not change).
  json scene = json::parse(R"({
    "block": {"diameter_m": 1.0}, "drop_height_m": 10,
    "breakage": {"d_ref_m": 0.005, "e_min_ref_J_kg": 100, "selection_S_kg_J": 0.0002, "t10_max_pct": 47.5,
                 "d_min_fraction": 0.075, "laguerre_iterations": 5},
    "numerics": {"end_time_s": 0.01}
  })");
  scene["materials"]["rock"] = rock();
  double fines[3] = {0.0, 0.0, 0.0}, t10[3] = {0.0, 0.0, 0.0};
  int broken[3] = {0, 0, 0};
  const double dt_fraction[3] = {0.05, 0.1, 0.2};
  for (int k = 0; k < 3; ++k) {
    scene["numerics"]["dt_fraction"] = dt_fraction[k];
    for (std::uint64_t seed = 1; seed <= 6; ++seed) {
      scene["seed"] = seed;  // the block's strength U depends on the seed only
      const json r = runScene(scene);
      ASSERT_EQ(r.at("status"), "ok") << r.value("failure", "");
      if (r.at("breakage_events").get<int>() == 0) continue;
      ++broken[k];
      fines[k] += r.at("fines_mass_kg").get<double>() / r.at("rockfall").at("block_mass_kg").get<double>();
      t10[k] += r.at("breakage").at("max_t10_pct").get<double>();
    }
    ASSERT_GE(broken[k], 3);
    fines[k] /= broken[k], t10[k] /= broken[k];
  }
  EXPECT_EQ(broken[1], broken[0]);
  EXPECT_EQ(broken[2], broken[0]);
  // S = 2e-4 kg/J keeps P(e) = 0.7-0.8 below saturation here, so t10 follows the episode's energy.
  EXPECT_LT(t10[0], 0.95 * 47.5);
  for (int k = 1; k < 3; ++k) {
    EXPECT_NEAR(t10[k], t10[0], 0.01 * t10[0]) << "mean t10 at dt_fraction " << dt_fraction[k];
    EXPECT_NEAR(fines[k], fines[0], 0.02) << "fines fraction at dt_fraction " << dt_fraction[k];
  }
}
