// A breakage event carries the physics (issue 12): fragments leave with the parent's rigid-body
// motion, momentum and angular momentum are conserved, the parent's contacts give back what the
// intact particle would have, every joule removed has its cause, rebounds and later impacts are
// simulated, and a scene where nothing can break pays nothing for breakage.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include <rocksweep/common/input_error.hpp>
#include <rocksweep/engine/breakage/fragment_release.hpp>
#include <rocksweep/engine/simulate.hpp>

#include "support/scenes.hpp"

using nlohmann::json;
using namespace rocksweep::engine;
using namespace rocksweep::engine::breakage;
using rocksweep::testing::kRockDensity_kg_m3;
using rocksweep::testing::rock;
using rocksweep::testing::table2Breakage;

namespace {

json table2(double d_min_fraction = 0.1) {
  return table2Breakage({{"d_min_fraction", d_min_fraction}, {"laguerre_iterations", 5}});
}

double sumOfCauses(const json& r) {
  double s = 0.0;
  for (const auto& [k, v] : r.at("energy").at("breakage_by_cause_J").items()) s += v.get<double>();
  return s;
}

Eigen::Vector3d vec(const json& a) { return {a[0].get<double>(), a[1].get<double>(), a[2].get<double>()}; }

}  // namespace

TEST(FragmentRelease, FragmentsMoveWithTheParentsRigidBodyMotionAndConserveMomentum) {
  // A spinning parent cut into 12 bodies of random mass and offset (first moment zero), some
  // pushed out of place, 10 % of its mass to fines.
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  ReleaseInput in;
  in.parent_mass_kg = 100.0;
  in.parent_position_m = {3.0, -2.0, 1.5};
  in.velocity_m_s = {4.0, -1.0, -9.0};
  in.spin_rad_s = {2.0, 5.0, -3.0};
  in.parent_inertia_kg_m2 = 0.4 * 100.0 * 0.25;
  in.fines_mass_kg = 10.0;
  Eigen::Vector3d first = Eigen::Vector3d::Zero();
  for (int k = 0; k < 12; ++k) {
    ReleaseBody b;
    b.mass_kg = 7.5;
    b.offset_m = 0.3 * Eigen::Vector3d(u(rng), u(rng), u(rng));
    first += b.mass_kg * b.offset_m;
    b.inertia_kg_m2 = 0.02 + 0.01 * u(rng);
    in.bodies.push_back(b);
  }
  for (ReleaseBody& b : in.bodies) {
    b.offset_m -= first / 90.0;
    b.position_m = in.parent_position_m + b.offset_m + 0.01 * Eigen::Vector3d(u(rng), u(rng), u(rng));
  }
  const Release r = releaseFragments(in);
  Eigen::Vector3d p = r.fines_momentum_kg_m_s, l = r.fines_angular_momentum_kg_m2_s;
  double kinetic = r.fines_kinetic_J;
  for (std::size_t k = 0; k < in.bodies.size(); ++k) {
    const ReleaseBody& b = in.bodies[k];
    // The parent's rigid-body velocity at the cell's centroid.
    EXPECT_LE((r.velocity_m_s[k] - (in.velocity_m_s + in.spin_rad_s.cross(b.offset_m))).norm(), 1e-12);
    p += b.mass_kg * r.velocity_m_s[k];
    l += b.position_m.cross(b.mass_kg * r.velocity_m_s[k]) + b.inertia_kg_m2 * r.spin_rad_s[k];
    kinetic += 0.5 * b.mass_kg * r.velocity_m_s[k].squaredNorm() + 0.5 * b.inertia_kg_m2 * r.spin_rad_s[k].squaredNorm();
  }
  const Eigen::Vector3d p0 = in.parent_mass_kg * in.velocity_m_s;
  const Eigen::Vector3d l0 = in.parent_position_m.cross(p0) + in.parent_inertia_kg_m2 * in.spin_rad_s;
  EXPECT_LE((p - p0).norm(), 1e-12 * p0.norm());
  EXPECT_LE((l - l0).norm(), 1e-12 * l0.norm());
  // The kinetic energy the proxies' inertia and push-outs change is its own item.
  const double k0 =
      0.5 * in.parent_mass_kg * in.velocity_m_s.squaredNorm() + 0.5 * in.parent_inertia_kg_m2 * in.spin_rad_s.squaredNorm();
  EXPECT_NEAR(kinetic + r.proxy_spin_J, k0, 1e-12 * k0);
  EXPECT_EQ(r.velocity_factor_J, 0.0);
  // A velocity factor scales the motion and books what it removes.
  in.velocity_factor = 0.5;
  const Release h = releaseFragments(in);
  EXPECT_LE((h.velocity_m_s[0] - 0.5 * r.velocity_m_s[0]).norm(), 1e-12);
  EXPECT_GT(h.velocity_factor_J, 0.0);
}

TEST(BreakageEvent, HeadOnPairConservesMomentumThroughTheEventAndTheRun) {
  // No gravity, no ground: a 0.4 m block hits a 0.3 m one head-on at 30 m/s. Whatever breaks,
  // particles + fines keep the initial momentum.
  json s = rocksweep::testing::spinningPairScene(0.02);
  s["breakage"] = table2(0.2);
  s["numerics"] = {{"end_time_s", 0.01}, {"dt_fraction", 0.1}};
  s["output"] = {{"particles", true}};
  s["seed"] = 7;
  const json r = runScene(s);
  ASSERT_EQ(r.at("status"), "ok") << r.value("failure", "");
  ASSERT_GE(r.at("breakage_events").get<int>(), 1);
  const double m1 = kRockDensity_kg_m3 * 4.0 / 3.0 * M_PI * 0.008, m2 = kRockDensity_kg_m3 * 4.0 / 3.0 * M_PI * 0.003375;
  const Eigen::Vector3d p0 = m1 * Eigen::Vector3d(20.0, 1.0, 0.0) + m2 * Eigen::Vector3d(-10.0, 0.0, 0.0);
  Eigen::Vector3d p = vec(r.at("breakage").at("fines_momentum_kg_m_s"));
  for (const json& q : r.at("particles")) p += q.at("mass_kg").get<double>() * vec(q.at("velocity_m_s"));
  EXPECT_LE((p - p0).norm(), 1e-10 * p0.norm());
  EXPECT_LE(r.at("breakage").at("max_event_momentum_error_rel").get<double>(), 1e-12);
  EXPECT_LE(r.at("breakage").at("max_event_angular_momentum_error_rel").get<double>(), 1e-12);
  EXPECT_NEAR(sumOfCauses(r), r.at("energy").at("breakage_J").get<double>(),
              1e-9 * r.at("energy").at("breakage_J").get<double>());
  EXPECT_LT(r.at("energy").at("balance_error").get<double>(), 1e-3);
}

TEST(BreakageEvent, TheContactsGiveBackWhatTheIntactBlockWouldHave) {
  // No gravity: a block hits the rigid plane at 10 m/s. Broken at its largest overlap, its
  // fragments + fines leave with the momentum the intact block rebounds with (the virtual
  // unloading replays the contact law), within 1 %; with fracture work booked, a little less.
  json s;
  s["materials"]["rock"] = rock();
  s["gravity_m_s2"] = 0.0;
  s["ground"] = {{"loading_work_split", "particle"}};
  s["particles"] = {{{"position_m", {0.0, 0.0, 0.2501}}, {"radius_m", 0.25}, {"velocity_m_s", {0.0, 0.0, -10.0}}}};
  s["numerics"] = {{"end_time_s", 0.01}, {"dt_fraction", 0.05}};
  s["output"] = {{"particles", true}};
  s["seed"] = 2;
  const json intact = runScene(s);
  ASSERT_EQ(intact.at("status"), "ok");
  const double mass = intact.at("particles")[0].at("mass_kg").get<double>();
  const double p_intact = mass * intact.at("particles")[0].at("velocity_m_s")[2].get<double>();
  EXPECT_NEAR(p_intact / mass, 5.0, 0.1);  // e = 0.5
  for (const char* fracture : {"none", "threshold"}) {
    s["breakage"] = table2(0.2);
    s["breakage"]["fracture_energy"] = fracture;
    const json r = runScene(s);
    ASSERT_EQ(r.at("status"), "ok") << r.value("failure", "");
    ASSERT_EQ(r.at("breakage_events").get<int>(), 1);
    double p = r.at("breakage").at("fines_momentum_kg_m_s")[2].get<double>();
    for (const json& q : r.at("particles")) p += q.at("mass_kg").get<double>() * q.at("velocity_m_s")[2].get<double>();
    if (std::string(fracture) == "none") {
      EXPECT_NEAR(p, p_intact, 0.01 * p_intact);
      EXPECT_EQ(r.at("energy").at("breakage_by_cause_J").at("fracture").get<double>(), 0.0);
    } else {
      // m E_min(d) = 0.5 J m/kg / 0.5 m x 192 kg = 192 J, from ~2.4 kJ of rebound energy.
      EXPECT_NEAR(r.at("energy").at("breakage_by_cause_J").at("fracture").get<double>(), mass * 0.5 / 0.5, 1e-9 * mass);
      EXPECT_LT(p, p_intact);
      EXPECT_GT(p, 0.9 * p_intact);
    }
    EXPECT_GT(r.at("breakage").at("virtual_damping_J").get<double>(), 0.0);
  }
}

TEST(BreakageEvent, ABouncingBlockHitsTheGroundAgainAndComesToRest) {
  // Without breakage: a 0.5 m block dropped from 5 m with e = 0.5 bounces until it is at rest;
  // the flights between bounces are followed exactly (ballistic), not cut off.
  json s;
  s["materials"]["rock"] = rock();
  s["block"] = {{"diameter_m", 0.5}};
  s["drop_height_m"] = 5.0;
  s["numerics"] = {{"dt_fraction", 0.1}};
  const json r = runScene(s);
  ASSERT_EQ(r.at("status"), "ok") << r.value("failure", "");
  EXPECT_EQ(r.at("stop_reason"), "at_rest");
  EXPECT_GE(r.at("numerics").at("ground_impacts").get<int>(), 4);
  EXPECT_GE(r.at("numerics").at("ballistic_jumps").get<int>(), 3);
  // Flights of a ball bouncing with e = 0.5 from v: 2 e v / (g (1 - e)) in all.
  const double v = std::sqrt(2.0 * 9.81 * 5.0), flights = 2.0 * 0.5 * v / (9.81 * 0.5);
  EXPECT_GT(r.at("numerics").at("simulated_time_s").get<double>(), 0.9 * flights);
  EXPECT_GT(r.at("numerics").at("ballistic_time_s").get<double>(), 0.8 * flights);
  EXPECT_LT(r.at("energy").at("kinetic_J").get<double>(), 1e-3 * r.at("energy").at("initial_J").get<double>());
  EXPECT_LT(r.at("energy").at("balance_error").get<double>(), 1e-2);
}

TEST(BreakageEvent, FragmentsBreakAgainWhenTheyComeDown) {
  // Table 2 on a 1 m block from 20 m: the first impact breaks it; fragments rebound, fly, land
  // and break again in that later impact.
  json s;
  s["materials"]["rock"] = rock();
  s["materials"]["rock"]["rolling_friction"] = 0.2;
  s["block"] = {{"diameter_m", 1.0}};
  s["drop_height_m"] = 20.0;
  s["breakage"] = table2();
  s["seed"] = 4;
  const json r = runScene(s);
  ASSERT_EQ(r.at("status"), "ok") << r.value("failure", "");
  const double v = std::sqrt(2.0 * 9.81 * 20.0);
  const json& b = r.at("breakage");
  EXPECT_LT(b.at("first_event_time_s").get<double>(), 0.01);
  // The rebound flight lasts about 2 e v / g (e = 0.5): the later events come after it.
  EXPECT_GT(b.at("last_event_time_s").get<double>(), 0.8 * v / 9.81);
  EXPECT_GE(b.at("cascade_generations").get<int>(), 2);
  EXPECT_NE(r.at("stop_reason"), "end_time");
}

TEST(BreakageEvent, TheIssueScene1mFrom50mKeepsItsBooks) {
  // Issue 12's scene: d 1 m, H 50 m, the Table 2 set of the default sweep.
  json s;
  s["materials"]["rock"] = rock();
  s["materials"]["rock"]["rolling_friction"] = 0.2;
  s["block"] = {{"diameter_m", 1.0}};
  s["drop_height_m"] = 50.0;
  s["breakage"] = table2();
  s["seed"] = 1;
  const json r = runScene(s);
  ASSERT_EQ(r.at("status"), "ok") << r.value("failure", "");
  const double breakage = r.at("energy").at("breakage_J").get<double>();
  EXPECT_GT(breakage, 0.0);
  EXPECT_NEAR(sumOfCauses(r), breakage, 1e-9 * breakage);
  for (const char* k : {"fracture", "fines_kinetic", "fines_potential", "contact_tangential_elastic", "proxy_spin",
                        "velocity_factor", "push_out_potential", "new_contact_elastic", "audit_correction"})
    EXPECT_TRUE(r.at("energy").at("breakage_by_cause_J").contains(k)) << k;
  EXPECT_LE(r.at("breakage").at("max_event_momentum_error_rel").get<double>(), 1e-12);
  EXPECT_LE(r.at("breakage").at("max_event_angular_momentum_error_rel").get<double>(), 1e-12);
  const double resolved = r.at("resolved_mass_fraction").get<double>();
  EXPECT_GT(resolved, 0.0);
  EXPECT_LT(resolved, 1.0);
  const json& causes = r.at("fines_mass_by_cause_kg");
  const double fines =
      causes.at("below_d_min").get<double>() + causes.at("fragment_cap").get<double>() + causes.at("trapped").get<double>();
  EXPECT_NEAR(fines, r.at("fines_mass_kg").get<double>(), 1e-9 * fines);
  EXPECT_NEAR(resolved + fines / r.at("rockfall").at("block_mass_kg").get<double>(), 1.0, 1e-12);
  EXPECT_EQ(r.at("d50_resolved").get<bool>(), r.at("d50_m").get<double>() >= r.at("breakage").at("d_min_m").get<double>());
}

TEST(BreakageEvent, ASceneWhereNothingCanBreakPaysNothingForBreakage) {
  // A settling heap with a breakage block whose threshold no particle can reach even with all of
  // the heap's energy: no loading-work books are kept, and the motion is exactly that without the
  // block.
  json s;
  s["materials"]["rock"] = rock();
  json particles = json::array();
  for (int k = 0; k < 20; ++k)
    particles.push_back({{"position_m", {0.013 * (k % 3), 0.011 * (k % 2), 0.05 + 0.101 * k}}, {"radius_m", 0.05}});
  s["particles"] = particles;
  s["numerics"] = {{"end_time_s", 0.3}};
  s["output"] = {{"particles", true}};
  const json plain = runScene(s);
  s["breakage"] = table2();
  s["breakage"]["e_min_ref_J_kg"] = 1e7;  // E_min(0.1 m) = 5e5 J/kg; the heap holds ~10 J/kg
  const json with_block = runScene(s);
  ASSERT_EQ(with_block.at("status"), "ok");
  EXPECT_EQ(with_block.at("numerics").at("breakage_active_steps").get<int>(), 0);
  EXPECT_EQ(with_block.at("breakage_events").get<int>(), 0);
  EXPECT_EQ(with_block.at("particles"), plain.at("particles"));
}

TEST(BreakageEvent, BallisticFlightGivesTheBouncesThatSteppingGives) {
  json s;
  s["materials"]["rock"] = rock();
  s["particles"] = {{{"position_m", {0.0, 0.0, 1.05}}, {"radius_m", 0.05}, {"velocity_m_s", {0.3, 0.0, 0.0}}}};
  s["numerics"] = {{"end_time_s", 1.2}, {"dt_fraction", 0.1}};
  s["output"] = {{"particles", true}};
  const json jumped = runScene(s);
  s["numerics"]["ballistic_flight"] = false;
  const json stepped = runScene(s);
  EXPECT_GE(jumped.at("numerics").at("ballistic_jumps").get<int>(), 2);
  EXPECT_EQ(stepped.at("numerics").at("ballistic_jumps").get<int>(), 0);
  EXPECT_EQ(jumped.at("numerics").at("ground_impacts"), stepped.at("numerics").at("ground_impacts"));
  EXPECT_LT(jumped.at("numerics").at("steps").get<double>(), 0.2 * stepped.at("numerics").at("steps").get<double>());
  // Same trajectory to the integrator's accuracy (Verlet is exact for the parabola up to rounding;
  // the contacts are the same steps).
  const Eigen::Vector3d a = vec(jumped.at("particles")[0].at("position_m"));
  const Eigen::Vector3d b = vec(stepped.at("particles")[0].at("position_m"));
  EXPECT_LT((a - b).norm(), 5e-3);  // the contacts start at another phase of the step: ~0.1 % of the path
  EXPECT_LT(jumped.at("energy").at("balance_error").get<double>(), 1e-2);
}

TEST(BreakageEvent, AFragmentCloudAtTheTopOfItsReboundIsNotAtRest) {
  // Engine 0.5.0 took slow particles in mid-air for rest: stepped through (no free-flight jump),
  // this scene's fragments, all rising at the same speed, stopped the run at 1.02 s, the top of
  // their rebound, before they came down and broke again.
  json s;
  s["materials"]["rock"] = rock();
  s["materials"]["rock"]["rolling_friction"] = 0.2;
  s["block"] = {{"diameter_m", 1.0}};
  s["drop_height_m"] = 20.0;
  s["breakage"] = table2();
  s["seed"] = 4;
  s["numerics"] = {{"ballistic_flight", false}};
  const json r = runScene(s);
  ASSERT_EQ(r.at("status"), "ok") << r.value("failure", "");
  const double v = std::sqrt(2.0 * 9.81 * 20.0);
  EXPECT_GT(r.at("numerics").at("simulated_time_s").get<double>(), 2.0 * 0.5 * v / 9.81);
  EXPECT_GT(r.at("breakage").at("last_event_time_s").get<double>(), 0.8 * v / 9.81);
}

TEST(BreakageEvent, ASqueezedParticleIsCrushedNotUnloadedIntoItsNeighbours) {
  // The scene behind issue 25's fast pieces, distilled: a heavy body lands at 7 m/s on a breakable
  // pebble that sits on another pebble on the ground. Replaying the squeezed pebble's contacts
  // flung the pebble below into the ground at 9.3 m/s (faster than the impact) and the fragments
  // with it; crushed, nothing takes an impulse from it and its contacts' energy is `crushing`.
  json s;
  s["materials"]["rock"] = rock();
  s["particles"] = {
      {{"position_m", {0.0, 0.0, 0.0299}}, {"radius_m", 0.03}, {"breakable", false}},
      {{"position_m", {0.0, 0.0, 0.0897}}, {"radius_m", 0.03}, {"breakable", true}},
      {{"position_m", {0.0, 0.0, 0.4196}}, {"radius_m", 0.3}, {"velocity_m_s", {0.0, 0.0, -7.0}}, {"breakable", false}}};
  s["breakage"] =
      table2Breakage({{"selection_S_kg_J", 0.2}, {"t10_max_pct", 20.0}, {"d_min_m", 0.003}, {"laguerre_iterations", 5}});
  s["numerics"] = {{"end_time_s", 2e-4}, {"dt_fraction", 0.1}};
  s["output"] = {{"particles", true}};
  s["seed"] = 1;
  const double t_first = runScene(s).at("breakage").at("first_event_time_s").get<double>();
  ASSERT_GT(t_first, 0.0);
  s["numerics"]["end_time_s"] = t_first + 2e-5;  // just after the first event
  const json r = runScene(s);
  ASSERT_EQ(r.at("status"), "ok") << r.value("failure", "");
  ASSERT_EQ(r.at("breakage_events").get<int>(), 1);
  EXPECT_EQ(r.at("breakage").at("crushed_particles").get<int>(), 1);
  EXPECT_GT(r.at("energy").at("breakage_by_cause_J").at("crushing").get<double>(), 0.0);
  EXPECT_LT(r.at("energy").at("breakage_itemisation_error").get<double>(), 1e-12);
  double below = 1e300, z_below = 1e300, largest_fragment_speed = 0.0, largest_fragment_mass = 0.0;
  for (const json& p : r.at("particles")) {
    const double speed = vec(p.at("velocity_m_s")).norm(), z = p.at("position_m")[2].get<double>();
    if (z < z_below) z_below = z, below = speed;  // the pebble on the ground
    if (z > 0.06 && z < 0.12 && p.at("mass_kg").get<double>() > largest_fragment_mass)
      largest_fragment_mass = p.at("mass_kg").get<double>(), largest_fragment_speed = speed;
  }
  EXPECT_LT(below, 0.7);                   // was 9.3 m/s
  EXPECT_LT(largest_fragment_speed, 7.0);  // was 9.6 m/s
}

TEST(BreakageEvent, ARunThatLosesEnergyWithoutACauseFailsLikeOneThatGains) {
  // A 1 m block bouncing on the ground from 10 m ends about 0.34 % short at dt_fraction 0.2: the
  // time integration's error of the Hertz contact (O(dt^2), booked as energy.integration_J). It is
  // numerical, so it counts against the tolerance: below 0.34 % the run fails and says which way
  // the books went and how much of it the integration explains.
  json s;
  s["materials"]["rock"] = rock();
  s["block"] = {{"diameter_m", 1.0}};
  s["drop_height_m"] = 10.0;
  s["numerics"] = {{"energy_tolerance", 0.002}};
  const json r = runScene(s);
  EXPECT_EQ(r.at("status"), "failed");
  EXPECT_NE(r.value("failure", "").find("energy was lost without a physical cause"), std::string::npos) << r.value("failure", "");
  EXPECT_NE(r.value("failure", "").find("the time integration's error -0.00"), std::string::npos) << r.value("failure", "");
  s["numerics"]["energy_tolerance"] = 0.01;
  EXPECT_EQ(runScene(s).at("status"), "ok");
  // Three times the step: about 2.9 % short, beyond the default tolerance.
  s["numerics"] = {{"dt_fraction", 0.6}};
  const json coarse = runScene(s);
  EXPECT_EQ(coarse.at("status"), "failed");
  EXPECT_NE(coarse.value("failure", "").find("energy was lost without a physical cause by 0.02"), std::string::npos)
      << coarse.value("failure", "");
}

TEST(BreakageEvent, SurfaceFractureWorkIsGriffithsEnergyOfTheNewCracks) {
  // fracture_energy surface: the fracture item is G_c = K_IC^2 (1 - nu^2) / E times the event's new
  // crack area (the rock's own E: stiffness_scale does not change it); threshold charges m E_min(d).
  json s;
  s["materials"]["rock"] = rock();
  s["gravity_m_s2"] = 0.0;
  s["ground"] = {{"loading_work_split", "particle"}};
  s["particles"] = {{{"position_m", {0.0, 0.0, 0.2501}}, {"radius_m", 0.25}, {"velocity_m_s", {0.0, 0.0, -10.0}}}};
  s["numerics"] = {{"end_time_s", 0.01}, {"dt_fraction", 0.05}, {"stiffness_scale", 0.5}};
  s["breakage"] = table2(0.2);
  s["breakage"]["fracture_energy"] = "surface";
  s["breakage"]["fracture_toughness_Pa_sqrt_m"] = 1.2e6;
  s["seed"] = 2;
  const json r = runScene(s);
  ASSERT_EQ(r.at("status"), "ok") << r.value("failure", "");
  ASSERT_EQ(r.at("breakage_events").get<int>(), 1);
  const double crack = r.at("breakage").at("crack_area_m2").get<double>();
  const json& m = rock();
  const double nu = m.at("poisson_ratio").get<double>(), e = m.at("youngs_modulus_Pa").get<double>();
  EXPECT_GT(crack, std::numbers::pi * 0.25 * 0.25);  // more than one cut through the block
  EXPECT_NEAR(r.at("energy").at("breakage_by_cause_J").at("fracture").get<double>(), 1.44e12 * (1.0 - nu * nu) / e * crack,
              1e-9 * crack);
  EXPECT_EQ(r.at("breakage").at("fracture_energy"), "surface");
}

TEST(BreakageEvent, SurfaceFractureWorkIsRefusedForPolyhedralFragments) {
  // A polyhedral parent is unloaded before it is cut, so its crack area is not known in time.
  json s;
  s["materials"]["rock"] = rock();
  s["block"] = {{"diameter_m", 0.5}, {"shape", {{"type", "box"}, {"size_m", {1.0, 1.0, 1.0}}}}};
  s["drop_height_m"] = 5.0;
  s["breakage"] = table2();
  s["breakage"]["fracture_energy"] = "surface";
  try {
    runScene(s);
    FAIL() << "accepted";
  } catch (const rocksweep::common::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("$.breakage.fracture_energy"), std::string::npos) << e.what();
  }
  s["breakage"]["fragment_shape"] = "sphere";
  s["numerics"] = {{"end_time_s", 1e-4}};  // accepted: the refusal is the polyhedral fragments' only
  EXPECT_EQ(runScene(s).at("status"), "ok");
}
