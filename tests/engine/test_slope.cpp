// A tilted ground (ground.slope_deg, docs/MODEL.md §8, Slope) against analytic motion on an
// incline: sliding at g (sin t - mu cos t), rolling without slip at 5/7 g sin t, the normal
// restitution against the tilted normal, the exact parabola of a free flight with a downslope
// part; the rockfall set-up, the held-force rule, breakage on a slope and the refusals.
#include <rocksweep/common/input_error.hpp>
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

constexpr double kG = 9.81;
double rad(double deg) { return deg * std::numbers::pi / 180.0; }

// One body on a slope of theta degrees, starting at rest and touching the plane.
json slopeScene(double theta_deg, double mu, const json& body, double end_time_s) {
  json s;
  s["materials"]["rock"] = rock(0.5, mu);
  s["ground"] = {{"slope_deg", theta_deg}};
  s["particles"] = json::array({body});
  s["numerics"] = {{"end_time_s", end_time_s}};
  return s;
}

// Mean downslope acceleration between t1 and t2 (after the landing transient), m/s^2.
double downslopeAcceleration(const json& scene, double t1, double t2) {
  Simulation sim(parseScene(scene));
  double v1 = 0.0;
  bool have1 = false;
  double t_at1 = 0.0;
  while (sim.time_s() < t2) {
    sim.step();
    EXPECT_FALSE(sim.failed()) << sim.failure();
    if (!have1 && sim.time_s() >= t1) v1 = sim.particles().velocity()[0].x(), t_at1 = sim.time_s(), have1 = true;
  }
  EXPECT_NEAR(sim.particles().velocity()[0].y(), 0.0, 1e-9);  // no sideways drift
  return (sim.particles().velocity()[0].x() - v1) / (sim.time_s() - t_at1);
}

}  // namespace

TEST(Slope, ASphereSlidesAtGTimesSinMinusMuCos) {
  // tan 30 deg > 3.5 mu: the contact slips throughout (the spin-up, 5/2 mu g cos t / r, never
  // catches up with the sliding speed).
  const double theta = 30.0, mu = 0.1;
  const double a = downslopeAcceleration(slopeScene(theta, mu, particle(0, 0, 0.05, 0.05), 0.3), 0.05, 0.3);
  const double expected = kG * (std::sin(rad(theta)) - mu * std::cos(rad(theta)));
  EXPECT_NEAR(a, expected, 0.01 * expected);
}

TEST(Slope, ABoxSlidesAtGTimesSinMinusMuCos) {
  // A flat box (no rolling, no tipping: tan 30 deg < its width over height) on its face's four corners.
  const double theta = 30.0, mu = 0.3;
  const json box = boxParticle(Eigen::Vector3d(0.2, 0.2, 0.1), Eigen::Vector3d(0, 0, 0.05));
  const double a = downslopeAcceleration(slopeScene(theta, mu, box, 0.3), 0.05, 0.3);
  const double expected = kG * (std::sin(rad(theta)) - mu * std::cos(rad(theta)));
  EXPECT_NEAR(a, expected, 0.01 * expected);
}

TEST(Slope, ASphereRollsWithoutSlipAtFiveSeventhsGSin) {
  // mu above 2/7 tan t: the sphere rolls without slip, a = g sin t / (1 + I / (m r^2)).
  const double theta = 30.0;
  const json scene = slopeScene(theta, 0.5, particle(0, 0, 0.05, 0.05), 0.3);
  const double a = downslopeAcceleration(scene, 0.05, 0.3);
  const double expected = 5.0 / 7.0 * kG * std::sin(rad(theta));
  EXPECT_NEAR(a, expected, 0.01 * expected);
  Simulation sim(parseScene(scene));
  sim.run();
  const double v = sim.particles().velocity()[0].x(), w = sim.particles().angularVelocity()[0].y();
  EXPECT_NEAR(w * 0.05, v, 0.01 * v);  // rolling: v = w r
  EXPECT_LT(std::abs(sim.energy().balanceError()), 1e-2);
}

TEST(Slope, ABounceKeepsTheNormalRestitutionAgainstTheTiltedNormal) {
  // A sphere falling vertically (world) onto a 30 deg slope: in the slope frame its velocity is
  // V (sin t, 0, -cos t); it leaves with e V cos t along the slope's normal.
  for (const double e : {0.3, 0.5, 0.8}) {
    const double theta = 30.0, speed = 3.0;
    json s =
        slopeScene(theta, 0.5, particle(0, 0, 0.05, 0.05, speed * std::sin(rad(theta)), 0, -speed * std::cos(rad(theta))), 1.0);
    s["materials"]["rock"]["restitution"] = e;
    s["numerics"]["dt_fraction"] = 0.02;
    Simulation sim(parseScene(s));
    bool touched = false;
    for (int k = 0; k < 200000; ++k) {
      sim.step();
      touched = touched || sim.host().touchesGround(0);
      if (touched && !sim.host().touchesGround(0)) break;
    }
    ASSERT_TRUE(touched);
    const double vn = sim.particles().velocity()[0].z();
    const double expected = e * speed * std::cos(rad(theta));
    EXPECT_NEAR(vn, expected, 0.01 * expected) << "e = " << e;
  }
}

TEST(Slope, AFreeFlightFollowsTheTiltedParabolaExactly) {
  // High above the plane (no contact before the end): the free-flight jump carries the sphere
  // along x0 + v t + g t^2 / 2 with g = g (sin t, 0, -cos t), and the ledger stays closed.
  const double theta = 25.0, t_end = 0.4;
  const json s = slopeScene(theta, 0.5, particle(0, 0, 5.0, 0.05, 1.0, 2.0, 0.5), t_end);
  Simulation sim(parseScene(s));
  sim.run();
  EXPECT_GE(sim.ballisticJumps(), 1u);
  const double t = sim.time_s();
  const auto x = sim.particles().position()[0];
  EXPECT_NEAR(x.x(), 1.0 * t + 0.5 * kG * std::sin(rad(theta)) * t * t, 1e-9);
  EXPECT_NEAR(x.y(), 2.0 * t, 1e-9);
  EXPECT_NEAR(x.z(), 5.0 + 0.5 * t - 0.5 * kG * std::cos(rad(theta)) * t * t, 1e-9);
  EXPECT_LT(std::abs(sim.energy().balanceError()), 1e-10);
}

namespace {
json slopeRockfall(double theta_deg, double mu, const json& block, double H) {
  json s;
  s["materials"]["rock"] = rock(0.3, mu);
  s["ground"] = {{"slope_deg", theta_deg}};
  s["block"] = block;
  s["drop_height_m"] = H;
  return s;
}
}  // namespace

TEST(Slope, TheRockfallBlockMeetsTheSurfaceAtTheStatedAngleAndAzimuth) {
  json s = slopeRockfall(30.0, 0.6, {{"diameter_m", 0.4}, {"impact_angle_deg", 30.0}}, 5.0);
  s["ground"]["slope_azimuth_deg"] = 90.0;
  const SceneConfig c = parseScene(s);
  const double v = std::sqrt(2.0 * kG * 5.0);
  const Vec3 u = c.particles[0].velocity_m_s;
  EXPECT_NEAR(u.norm(), v, 1e-12);
  EXPECT_NEAR(std::acos(-u.z() / v) * 180.0 / std::numbers::pi, 30.0, 1e-9);  // from the surface normal
  EXPECT_NEAR(u.x(), 0.0, 1e-12);                                             // across the slope
  EXPECT_NEAR(u.y(), v * 0.5, 1e-12);
  // Azimuth 0 with the angle equal to the slope: a vertical fall, parallel to gravity.
  s["ground"]["slope_azimuth_deg"] = 0.0;
  const SceneConfig d = parseScene(s);
  EXPECT_NEAR((d.particles[0].velocity_m_s.normalized() - d.gravity.vector_m_s2().normalized()).norm(), 0.0, 1e-12);
  // The cap's bounces feel g cos t: 2 * 2 e v / (g cos t (1 - e)) + 1 s.
  const double e = 0.3;
  EXPECT_NEAR(*d.numerics.end_time_s, 2.0 * 2.0 * e * v / (kG * std::cos(rad(30.0)) * (1.0 - e)) + 1.0, 1e-12);
}

TEST(Slope, ABoxComesToRestBelowTheFrictionAngleAndSlidesOnAboveIt) {
  const json box = {{"shape", {{"type", "box"}, {"size_m", {0.3, 0.3, 0.15}}}}};
  // tan 20 deg = 0.36 < mu 0.6: held by friction, at rest.
  json held = runScene(slopeRockfall(20.0, 0.6, box, 0.3));
  ASSERT_EQ(held.at("status"), "ok") << held.dump();
  EXPECT_EQ(held.at("stop_reason"), "at_rest");
  EXPECT_EQ(held.at("slope").at("frame"), "slope");
  // tan 40 deg = 0.84 > mu 0.6: it slides on (net force 0.16 of its weight, under the flat
  // half-weight rule, which would have called it held), to the cap.
  json s = slopeRockfall(40.0, 0.6, box, 0.3);
  s["numerics"] = {{"end_time_s", 1.0}};
  s["output"] = {{"particles", true}};
  json sliding = runScene(s);
  ASSERT_EQ(sliding.at("status"), "ok") << sliding.dump();
  EXPECT_EQ(sliding.at("stop_reason"), "end_time");
  EXPECT_EQ(sliding.at("numerics").at("sleeping_particles"), 0);
  EXPECT_GT(sliding.at("particles")[0].at("velocity_m_s")[0].get<double>(),
            0.5 * kG * (std::sin(rad(40)) - 0.6 * std::cos(rad(40))));
}

TEST(Slope, FragmentsOfSphereAndPolyhedralBlocksLandOnTheSlopeWithTheLedgerClosed) {
  const json breakage = table2Breakage({{"d_min_fraction", 0.2}, {"laguerre_iterations", 5}});
  for (const json& block :
       {json{{"diameter_m", 0.3}, {"impact_angle_deg", 30.0}},
        json{{"diameter_m", 0.3}, {"impact_angle_deg", 30.0}, {"shape", {{"type", "box"}, {"size_m", {1, 1, 1}}}}}}) {
    json s = slopeRockfall(30.0, 0.6, block, 12.0);
    s["materials"]["rock"]["rolling_friction"] = 0.2;
    s["breakage"] = breakage;
    // dt_fraction 0.1: the breaking box at 0.2 grows the ledger by 1.6 % on flat ground as on the
    // slope (a face landing's step error, docs/POLYHEDRA.md §11), past the 1 % tolerance.
    s["numerics"] = {{"end_time_s", 1.0}, {"dt_fraction", 0.1}};
    s["output"] = {{"particles", true}};
    s["seed"] = 3;
    const json r = runScene(s);
    ASSERT_EQ(r.at("status"), "ok") << r.dump();
    EXPECT_GT(r.at("n_fragments").get<int>(), 1) << block.dump();
    EXPECT_LT(std::abs(r.at("energy").at("balance_error").get<double>()), 1e-2);
    EXPECT_EQ(r.at("slope").at("no_further_breakage"), "unbounded");
    std::size_t landed = 0;
    for (const json& p : r.at("particles")) {
      // On or above the plane z = 0 (at most a contact's overlap inside it), moving downslope.
      EXPECT_GT(p.at("position_m")[2].get<double>(), 0.0);
      landed += p.at("position_m")[2].get<double>() < p.at("radius_m").get<double>() ? 1 : 0;
      EXPECT_GT(p.at("position_m")[0].get<double>(), 0.0);
    }
    EXPECT_GT(landed, 0u) << block.dump();
  }
}

TEST(Slope, OutOfRangeSlopesABedOnASlopeAndASlopeWithoutGroundAreRefused) {
  const json base = slopeRockfall(30.0, 0.6, {{"diameter_m", 0.4}}, 5.0);
  for (const double bad : {80.0, 85.0, -1.0}) {
    json s = base;
    s["ground"]["slope_deg"] = bad;
    try {
      (void)parseScene(s);
      ADD_FAILURE() << "slope " << bad << " accepted";
    } catch (const rocksweep::common::InputError& e) {
      EXPECT_NE(std::string(e.what()).find("$.ground.slope_deg"), std::string::npos) << e.what();
    }
  }
  json bed = base;
  bed["ground"]["bed"] = {{"thickness_m", 0.1}, {"grain_diameter_m", 0.05}};
  try {
    (void)parseScene(bed);
    ADD_FAILURE() << "a bed on a slope accepted";
  } catch (const rocksweep::common::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("$.ground.bed"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("flat ground"), std::string::npos) << e.what();
  }
  json none = slopeScene(10.0, 0.5, particle(0, 0, 1.0, 0.05), 0.1);
  none["ground"]["type"] = "none";
  EXPECT_THROW((void)parseScene(none), rocksweep::common::InputError);
  // Flat ground with an azimuth: nothing to turn, the untilted set-up.
  json flat = base;
  flat["ground"] = {{"slope_azimuth_deg", 90.0}};
  flat["block"]["impact_angle_deg"] = 20.0;
  const SceneConfig c = parseScene(flat);
  EXPECT_FALSE(c.gravity.tilted());
  EXPECT_EQ(c.particles[0].velocity_m_s.y(), 0.0);
}

TEST(Slope, NoFurtherBreakageNeverStopsARunOnASlopeWhileAPieceCanBreak) {
  // A block far too weak a drop to break (E_min,ref 1e5 J/kg): on flat ground the bound (kinetic +
  // potential energy above the plane) stops the run at once; on a slope it is unbounded, and the
  // block rolls to rest (tan 10 deg < mu_r 0.2) instead, the rule never having held.
  json s = slopeRockfall(0.0, 0.6, {{"diameter_m", 0.3}}, 0.5);
  s["materials"]["rock"]["rolling_friction"] = 0.2;
  s["breakage"] = table2Breakage({{"e_min_ref_J_kg", 1e5}, {"d_min_fraction", 0.2}});
  const json flat = runScene(s);
  ASSERT_EQ(flat.at("status"), "ok") << flat.dump();
  EXPECT_EQ(flat.at("stop_reason"), "no_further_breakage");
  EXPECT_FALSE(flat.contains("slope"));
  s["ground"]["slope_deg"] = 10.0;
  s["block"]["impact_angle_deg"] = 10.0;
  const json sloped = runScene(s);
  ASSERT_EQ(sloped.at("status"), "ok") << sloped.dump();
  EXPECT_EQ(sloped.at("stop_reason"), "at_rest");
  EXPECT_EQ(sloped.at("numerics").at("no_further_breakage_time_s"), -1.0);
  EXPECT_EQ(sloped.at("slope").at("no_further_breakage"), "unbounded");
  EXPECT_GT(sloped.at("numerics").at("breakage_active_steps").get<std::uint64_t>(), 0u);
}
