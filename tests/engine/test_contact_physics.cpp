// Contact law against analytic results: restitution, Hertz duration/overlap, energy, friction.
#include <rocksweep/engine/scene_config.hpp>
#include <rocksweep/engine/simulate.hpp>
#include <rocksweep/engine/simulation.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "support/scenes.hpp"

using namespace rocksweep::engine;
using namespace rocksweep::testing;
using nlohmann::json;

namespace {

struct Collision {
  double restitution;
  double duration_s;
  double max_overlap_m;
  EnergyLedger energy;
};

// Runs a two-body head-on collision until the spheres separate.
Collision collide(double e, double v, double E = kRockYoungsModulus_Pa) {
  Simulation sim(parseScene(headOnScene(e, v, 0.05, E)));
  const auto x = [&] { return sim.particles().position(); };
  Collision c{};
  double t_start = -1.0;
  for (int k = 0; k < 2000000; ++k) {
    sim.step();
    EXPECT_FALSE(sim.failed()) << sim.failure();
    const double gap = (x()[1] - x()[0]).norm() - 0.1;
    if (gap < 0.0) {
      if (t_start < 0.0) t_start = sim.time_s() - sim.dt_s();
      c.max_overlap_m = std::max(c.max_overlap_m, -gap);
    } else if (t_start >= 0.0) {
      // Interpolate the separation instant within the last step.
      c.duration_s = sim.time_s() - t_start;
      break;
    }
  }
  const auto vel = sim.particles().velocity();
  c.restitution = (vel[1] - vel[0]).x() / v;
  c.energy = sim.energy();
  return c;
}

}  // namespace

class Restitution : public ::testing::TestWithParam<std::tuple<double, double>> {};

TEST_P(Restitution, HeadOnMatchesTargetIndependentOfSpeed) {
  const auto [e, v] = GetParam();
  const Collision c = collide(e, v);
  EXPECT_NEAR(c.restitution, e, 0.01 * e) << "e=" << e << " v=" << v;
  EXPECT_LT(c.energy.balanceError(), 1e-3);
}

INSTANTIATE_TEST_SUITE_P(Grid, Restitution,
                         ::testing::Combine(::testing::Values(0.3, 0.5, 0.8), ::testing::Values(1.0, 10.0, 63.0)));

TEST(HertzContact, DurationAndEnergyConservationAtUnitRestitution) {
  for (double v : {1.0, 10.0, 63.0}) {
    const Collision c = collide(1.0, v);
    const double m = 0.5 * sphereMass(0.05), R = 0.025;
    const double E = 1.0 / (2.0 * (1.0 - kRockPoissonRatio * kRockPoissonRatio) / kRockYoungsModulus_Pa);
    EXPECT_NEAR(c.duration_s, hertzDuration(m, R, E, v), 0.02 * hertzDuration(m, R, E, v)) << v;
    EXPECT_NEAR(c.max_overlap_m, hertzMaxOverlap(m, R, E, v), 0.01 * hertzMaxOverlap(m, R, E, v)) << v;
    EXPECT_NEAR(c.restitution, 1.0, 1e-4) << v;
    EXPECT_LT(c.energy.balanceError(), 1e-4) << v;
    EXPECT_EQ(c.energy.damping_J, 0.0);
  }
}

TEST(HertzContact, SphereOnGroundMaxOverlap) {
  for (double v : {1.0, 20.0}) {
    nlohmann::json s;
    s["materials"]["rock"] = rock(1.0);
    s["gravity_m_s2"] = 0.0;
    s["particles"] = nlohmann::json::array({particle(0, 0, 0.05, 0.05, 0, 0, -v)});
    s["numerics"] = {{"end_time_s", 1.0}, {"dt_fraction", 0.02}};
    Simulation sim(parseScene(s));
    double max_ov = 0.0;
    for (int k = 0; k < 100000 && sim.particles().velocity()[0].z() <= 0.0; ++k) {
      sim.step();
      max_ov = std::max(max_ov, 0.05 - sim.particles().position()[0].z());
    }
    const double E = 1.0 / (2.0 * (1.0 - kRockPoissonRatio * kRockPoissonRatio) / kRockYoungsModulus_Pa);
    const double expected = hertzMaxOverlap(sphereMass(0.05), 0.05, E, v);
    EXPECT_NEAR(max_ov, expected, 0.02 * expected) << v;
  }
}

namespace {
struct Oblique {
  double vt0, vn0, vt, vn, w;
};
// A sphere (r = 0.05) hits the ground with normal speed vn0 and tangential speed vt0 along +x.
Oblique obliqueImpact(double mu, double e, double vt0, double vn0) {
  nlohmann::json s;
  s["materials"]["rock"] = rock(e, mu);
  s["gravity_m_s2"] = 0.0;
  s["particles"] = nlohmann::json::array({particle(0, 0, 0.05, 0.05, vt0, 0, -vn0)});
  s["numerics"] = {{"end_time_s", 1.0}, {"dt_fraction", 0.02}};
  Simulation sim(parseScene(s));
  for (int k = 0; k < 200000; ++k) {
    sim.step();
    if (sim.particles().position()[0].z() > 0.05 && sim.particles().velocity()[0].z() > 0.0) break;
  }
  const auto v = sim.particles().velocity()[0];
  return {vt0, vn0, v.x(), v.z(), sim.particles().angularVelocity()[0].y()};
}
}  // namespace

TEST(Friction, SlidingLimitGivesCoulombImpulse) {
  // Large tangential speed, small mu: the contact slides throughout, dv_t = mu J_n / m. Without
  // damping (e = 1) the normal force never pulls, so J_n = m (1 + e) v_n exactly.
  const double mu = 0.1;
  const Oblique o = obliqueImpact(mu, 1.0, 5.0, 1.0);
  EXPECT_NEAR(o.vn, o.vn0, 1e-3 * o.vn0);
  const double dvt = o.vt0 - o.vt;
  EXPECT_NEAR(dvt, mu * 2.0 * o.vn0, 0.005 * mu * 2.0 * o.vn0);
  // Spin from the friction torque: dw = m r dv_t / I = 2.5 dv_t / r (rolling along +x is w_y > 0).
  EXPECT_NEAR(o.w, 2.5 * dvt / 0.05, 0.01 * 2.5 * dvt / 0.05);
}

TEST(Friction, SlidingWithDampingStaysAtOrAboveCoulombImpulse) {
  // With damping the normal force turns tensile near separation (the price of a speed-independent
  // restitution); friction acts only while it pushes, so dv_t >= mu (1 + e) v_n, within ~15 %.
  const double mu = 0.1, e = 0.5;
  const Oblique o = obliqueImpact(mu, e, 5.0, 1.0);
  EXPECT_NEAR(o.vn, e * o.vn0, 0.01 * e * o.vn0);
  const double dvt = o.vt0 - o.vt;
  EXPECT_GE(dvt, mu * (1.0 + e) * o.vn0);
  EXPECT_LT(dvt, 1.15 * mu * (1.0 + e) * o.vn0);
  EXPECT_NEAR(o.w, 2.5 * dvt / 0.05, 0.01 * 2.5 * dvt / 0.05);
}

TEST(Friction, StickingLimitApproachesRolling) {
  // Small tangential speed, large mu: no gross sliding; the tangential impulse stays below the
  // Coulomb bound and the sphere leaves close to rolling (v_t = w r = 5/7 v_t0 for a rigid contact),
  // with the angular momentum about the contact point conserved.
  const double mu = 5.0, e = 0.5, r = 0.05;
  const Oblique o = obliqueImpact(mu, e, 0.5, 1.0);
  EXPECT_LT(o.vt0 - o.vt, mu * (1.0 + e) * o.vn0);
  const double L0 = r * o.vt0;                     // per unit mass
  const double L1 = r * o.vt + 0.4 * r * r * o.w;  // I/m = 0.4 r^2
  EXPECT_NEAR(L1, L0, 0.01 * L0);
  EXPECT_NEAR(o.vt, 5.0 / 7.0 * o.vt0, 0.1 * o.vt0);
  EXPECT_LT(std::abs(o.vt - o.w * r), 0.2 * o.vt0);
}

TEST(StiffContact, SteelBallOnRockAt63MetresPerSecondIsStable) {
  nlohmann::json s;
  s["materials"]["rock"] = rock(0.5, 0.5);
  s["materials"]["steel"] = steelMaterial({{"restitution", 0.5}, {"friction", 0.3}});
  s["ground"] = {{"material", "rock"}};
  s["particles"] = {
      {{"position_m", {0, 0, 0.025}}, {"radius_m", 0.025}, {"velocity_m_s", {3.0, 0, -63.0}}, {"material", "steel"}}};
  // dt_fraction 0.1: ~40 steps per contact keeps the ledger within 1e-3 (the default 0.2 gives
  // 2.6e-3, inside the default energy_tolerance of 1e-2).
  s["numerics"] = {{"end_time_s", 2e-3}, {"dt_fraction", 0.1}};
  Simulation sim(parseScene(s));
  sim.run();
  ASSERT_FALSE(sim.failed()) << sim.failure();
  EXPECT_EQ(sim.stopReason(), StopReason::kEndTime);
  const EnergyLedger e = sim.energy();
  EXPECT_LT(e.balanceError(), 1e-3);
  EXPECT_GT(sim.particles().velocity()[0].z(), 0.0);  // rebounded
  EXPECT_NEAR(sim.particles().velocity()[0].z(), 0.5 * 63.0, 0.01 * 0.5 * 63.0);
  EXPECT_LT(sim.maxOverlapFraction(), 0.2);
}

TEST(Gravity, FreeFallFollowsBallisticsExactly) {
  nlohmann::json s;
  s["materials"]["rock"] = rock();
  s["ground"] = {{"type", "none"}};
  s["particles"] = nlohmann::json::array({particle(0, 0, 10.0, 0.05, 1.0, 0, 2.0)});
  s["numerics"] = {{"dt_s", 1e-3}, {"end_time_s", 0.5}};
  Simulation sim(parseScene(s));
  sim.run();
  const double t = sim.time_s();
  EXPECT_NEAR(t, 0.5, 1e-9);
  EXPECT_NEAR(sim.particles().position()[0].z(), 10.0 + 2.0 * t - 0.5 * 9.81 * t * t, 1e-9);
  EXPECT_NEAR(sim.particles().position()[0].x(), t, 1e-12);
  EXPECT_LT(sim.energy().balanceError(), 1e-12);
}

// The overlap guard (numerics.max_overlap_fraction, docs/MODEL.md §12): a pebble wedged between
// the ground and a heavy ball is pressed past 0.2 of its radius while the energy ledger stays
// closed (the squeeze of an unbreakable piece under a heavy fragment); the run fails only past
// the guard, which a scene may set lower.
TEST(OverlapGuard, APebbleWedgedUnderAHeavyBallFailsTheRunOnlyPastTheGuard) {
  auto scene = [](double speed_m_s) {
    json s = json::parse(R"({
      "gravity_m_s2": 9.81,
      "particles": [{"position_m": [0, 0, 0.005], "radius_m": 0.005},
                    {"position_m": [0, 0, 0.2101], "radius_m": 0.2}],
      "numerics": {"end_time_s": 0.02, "dt_fraction": 0.1},
      "seed": 1})");
    s["materials"]["rock"] = rock();
    s["particles"][1]["velocity_m_s"] = json::array({0.0, 0.0, -speed_m_s});
    return s;
  };
  const json ok = rocksweep::engine::runScene(scene(2.0));
  ASSERT_EQ(ok.at("status"), "ok") << ok.value("failure", "");
  const double ov = ok.at("numerics").at("max_overlap_fraction").get<double>();
  EXPECT_GT(ov, 0.2);
  EXPECT_LT(ov, 0.5);
  EXPECT_LT(ok.at("energy").at("balance_error").get<double>(), 1e-6);
  json strict = scene(2.0);
  strict["numerics"]["max_overlap_fraction"] = 0.2;
  const json failed = rocksweep::engine::runScene(strict);
  EXPECT_EQ(failed.at("status"), "failed");
  EXPECT_NE(failed.value("failure", "").find("overlap exceeded 0.2 of the smaller radius"), std::string::npos)
      << failed.value("failure", "");
  const json crushed = rocksweep::engine::runScene(scene(6.0));
  EXPECT_EQ(crushed.at("status"), "failed");
  EXPECT_NE(crushed.value("failure", "").find("overlap exceeded 0.5 of the smaller radius"), std::string::npos)
      << crushed.value("failure", "");
}
