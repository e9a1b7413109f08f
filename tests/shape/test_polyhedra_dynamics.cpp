// Issue 14's dynamic checks on polyhedra, run through the real engine (scene JSON -> parseScene ->
// Simulation): the real rock (E = 52 GPa, nu = 0.25, rho = 2930 kg/m^3) on a ground of the same
// rock. The drop, the tumbling box, the stack and the incline are in test_polyhedra_engine.cpp;
// here are the pair checks in space, with a fixed step of 1/40 of the impact time (so the
// restitution and the energy error are those of a resolved contact).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <rocksweep/engine/material.hpp>
#include <rocksweep/engine/scene_config.hpp>
#include <rocksweep/engine/shape/convex_polyhedron.hpp>
#include <rocksweep/engine/shape/polyhedral_contact_law.hpp>
#include <rocksweep/engine/simulation.hpp>

#include "support/scenes.hpp"

using namespace rocksweep::engine;
using namespace rocksweep::testing;
using Eigen::Quaterniond;
using Eigen::Vector3d;
using shape::ConvexPolyhedron;

namespace {

constexpr double kRho = kRockDensity_kg_m3;

// dt = 1/40 of the Hertz impact time at speed v with the mass lowered by beta (the bound for any
// eccentric impact of this shape), from the engine's own law.
double timeStep(const ConvexPolyhedron& s, double v) {
  Material rock;  // the scenes' rock (support/scenes.hpp)
  rock.youngs_modulus_Pa = rock.unscaled_youngs_modulus_Pa = kRockYoungsModulus_Pa;
  rock.poisson_ratio = kRockPoissonRatio;
  rock.density_kg_m3 = kRho;
  const shape::PolyhedralHertzLaw law(makePairCoefficients(rock, rock, 0.5, 0.5, 0.0));
  const double m = kRho * s.volume_m3() / s.rotationalMassFactor();
  return law.collisionTime_s(m, s.equivalentRadius_m(), v) / 40.0;
}

// A scene in space: no ground, no gravity, every step stepped (no free-flight jumps).
nlohmann::json spaceScene(const nlohmann::json& particles, double end_time_s, double dt_s, double e, double mu) {
  auto scene = polyScene(particles, end_time_s, e, mu);
  scene["ground"] = {{"type", "none"}};
  scene["gravity_m_s2"] = 0.0;
  scene["numerics"]["dt_s"] = dt_s;
  scene["numerics"]["ballistic_flight"] = false;
  return scene;
}

nlohmann::json vec(const Vector3d& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace

TEST(PolyhedraDynamics, ElasticHullsCollidingInSpaceConserveEnergy) {
  // Six irregular hulls (0.2-0.4 m) thrown together with spin, no gravity, e = 1, mu = 0: the
  // pair law alone (edge, vertex and face contacts between arbitrary hulls). Its force is the
  // gradient of the energy it books, so only the O(dt^2) error of the integrator is left
  // (docs/POLYHEDRA.md §4; the law before engine 0.9.0 was not conservative).
  std::mt19937_64 rng(11);
  std::normal_distribution<double> n01(0.0, 1.0);
  nlohmann::json particles = nlohmann::json::array();
  std::vector<nlohmann::json> hulls;
  double dt = 1.0;
  for (int k = 0; k < 6; ++k) {
    std::vector<Vector3d> pts;
    const double size = 0.2 + 0.04 * k;
    for (int i = 0; i < 30; ++i) pts.push_back(size * Vector3d(n01(rng), 0.7 * n01(rng), 1.2 * n01(rng)).normalized());
    dt = std::min(dt, timeStep(ConvexPolyhedron::fromPoints(pts).shape, 8.0));
    nlohmann::json verts = nlohmann::json::array();
    for (const Vector3d& p : pts) verts.push_back(vec(p));
    hulls.push_back({{"type", "polyhedron"}, {"vertices_m", verts}});
  }
  for (int k = 0; k < 6; ++k) {
    const Vector3d x(1.2 * std::cos(k * std::numbers::pi / 3), 1.2 * std::sin(k * std::numbers::pi / 3), 0.1 * (k % 2));
    const Quaterniond q = Quaterniond(n01(rng), n01(rng), n01(rng), n01(rng)).normalized();
    const Vector3d v = -4.0 * x.normalized() + Vector3d(n01(rng), n01(rng), n01(rng));
    const Vector3d w = 5.0 * Vector3d(n01(rng), n01(rng), n01(rng));
    particles.push_back({{"position_m", vec(x)},
                         {"shape", hulls[static_cast<std::size_t>(k)]},
                         {"orientation", quatJson(q)},
                         {"velocity_m_s", vec(v)},
                         {"angular_velocity_rad_s", vec(w)}});
  }
  Simulation sim(parseScene(spaceScene(particles, 0.6, dt, 1.0, 0.0)));
  const double e0 = sim.energy().stored_J();
  double worst = 0.0, stored = 0.0;
  int contact_steps = 0;
  while (sim.time_s() < 0.6) {
    sim.step();
    ASSERT_FALSE(sim.failed()) << sim.failure();
    const EnergyLedger e = sim.energy();
    worst = std::max(worst, std::abs(e.stored_J() - e0) / e0);
    const double u = e.stored_J() - e.kinetic_J();  // in the contacts (no gravity)
    stored = std::max(stored, u / e0);
    contact_steps += u > 1e-9 * e0 ? 1 : 0;
  }
  RecordProperty("max_energy_error", std::to_string(worst));
  RecordProperty("steps", std::to_string(sim.steps()));
  std::printf("dt %.3g s, %d steps in contact, at most %.3g of the energy in contacts, max |dE|/E %.3g\n", dt, contact_steps,
              stored, worst);
  EXPECT_GT(contact_steps, 200);  // they met, and pressed each other hard
  EXPECT_GT(stored, 0.02);
  EXPECT_LT(worst, 1e-4);
  EXPECT_EQ(sim.energy().damping_J, 0.0);
}

TEST(PolyhedraDynamics, PairImpactsReboundAtTheRestitutionForEveryContactTypeAndSpeed) {
  // Two cubes meeting centrally in space, face on face and corner on face, e = 0.5, mu = 0: h is
  // proportional to the approach for each contact type, so the force goes as its 3/2 power (Hertz)
  // and the restitution damping gives e at any speed (docs/POLYHEDRA.md §4).
  const ConvexPolyhedron cube = ConvexPolyhedron::box(Vector3d(0.5, 0.5, 0.5));
  const Quaterniond corner_down = Quaterniond::FromTwoVectors(Vector3d(1, 1, 1).normalized(), -Vector3d::UnitZ());
  for (const bool corner : {false, true}) {
    for (const double speed : {1.0, 5.0}) {
      const double dt = timeStep(cube, speed) / 2.0;
      const double gap = 0.01, half = corner ? 0.25 * std::sqrt(3.0) : 0.25;
      auto a = boxParticle({0.5, 0.5, 0.5}, {0, 0, 0});
      a["velocity_m_s"] = {0.0, 0.0, 0.5 * speed};
      auto b = boxParticle({0.5, 0.5, 0.5}, {0, 0, 0.25 + half + gap}, corner ? corner_down : Quaterniond::Identity());
      b["velocity_m_s"] = {0.0, 0.0, -0.5 * speed};
      const double t_end = 2.0 * gap / speed + 0.02;
      Simulation sim(parseScene(spaceScene(nlohmann::json::array({a, b}), t_end, dt, 0.5, 0.0)));
      bool touched = false;
      while (sim.time_s() < t_end) {
        sim.step();
        ASSERT_FALSE(sim.failed()) << sim.failure();
        touched = touched || sim.contactCount() > 0;
      }
      ASSERT_TRUE(touched);
      const double after = (sim.particles().velocity()[1] - sim.particles().velocity()[0]).z();
      const double ratio = after / speed;
      RecordProperty(std::string(corner ? "corner" : "face") + "_" + std::to_string(static_cast<int>(speed)) + "_m_s",
                     std::to_string(ratio));
      std::printf("%s on face at %.0f m/s: e = %.4f\n", corner ? "corner" : "face", speed, ratio);
      EXPECT_NEAR(ratio, 0.5, 0.025) << (corner ? "corner" : "face") << " at " << speed << " m/s";
    }
  }
}
