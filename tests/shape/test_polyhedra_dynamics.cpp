// Issue 14's dynamic checks on the shape kernels, driven by the test-only MiniWorld: the real rock
// (E = 52 GPa, nu = 0.25, rho = 2930 kg/m^3, mu = 0.5) on a ground of the same rock.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "mini_integrator.hpp"

using namespace rocksweep;
using namespace rocksweep::engine::shape;
using rocksweep::test::MiniWorld;

namespace {
constexpr double kG = 9.81, kRho = 2930.0;

engine::Material rock() {
  engine::Material m;
  m.name = "rock";
  m.youngs_modulus_Pa = m.unscaled_youngs_modulus_Pa = 52e9;
  m.poisson_ratio = 0.25;
  m.density_kg_m3 = kRho;
  return m;
}

engine::PairCoefficients coefficients(double e, double mu) { return engine::makePairCoefficients(rock(), rock(), e, mu, 0.0); }

// dt = 1/40 of the Hertz impact time at speed v with the mass lowered by beta (the bound for any
// eccentric impact of this shape).
double timeStep(const ConvexPolyhedron& s, double v) {
  const PolyhedralHertzLaw law(coefficients(0.5, 0.5));
  const double m = kRho * s.volume_m3() / s.rotationalMassFactor();
  return law.collisionTime_s(m, s.equivalentRadius_m(), v) / 40.0;
}

double tiltDeg(const Quat& q) {  // angle between the body z axis and the world z axis
  return std::acos(std::clamp((q * Vec3::UnitZ()).z(), -1.0, 1.0)) * 180.0 / M_PI;
}
}  // namespace

TEST(PolyhedraDynamics, CubeDroppedFlatReboundsWithRestitutionAndRests) {
  const ConvexPolyhedron cube = ConvexPolyhedron::box(Vec3(1, 1, 1));
  const double v_impact = std::sqrt(2.0 * kG * 1.0);
  const double dt = timeStep(cube, v_impact);
  MiniWorld w(coefficients(0.5, 0.5), coefficients(0.5, 0.5), Plane{Vec3::UnitZ(), 0.0}, kG, dt);
  w.add(cube, kRho, Vec3(0, 0, 1.5), Quat::Identity());  // lowest face 1 m above the ground
  double v_in = 0.0, v_out = 0.0;
  bool was = false;
  while (w.time() < 1.0 && v_out == 0.0) {
    const double vz = w.body(0).v.z();
    w.step();
    const bool is = w.groundContact(0);
    if (is && !was) v_in = vz;
    if (!is && was) v_out = w.body(0).v.z();
    was = is;
  }
  ASSERT_LT(v_in, 0.0);
  ASSERT_GT(v_out, 0.0);
  const double ratio = -v_out / v_in;
  RecordProperty("rebound_ratio", std::to_string(ratio));
  EXPECT_NEAR(ratio, 0.5, 0.025);
  while (w.time() < 1.5) w.step();
  const Vec3 x_rest = w.body(0).x;
  while (w.time() < 3.5) w.step();
  const double drift = (w.body(0).x - x_rest).norm();
  RecordProperty("drift_m", std::to_string(drift));
  EXPECT_LT(drift, 1e-3);
  EXPECT_LT(tiltDeg(w.body(0).q), 1.0);
  EXPECT_LT(w.body(0).v.norm(), 1e-3);
  EXPECT_TRUE(w.groundContact(0));
}

TEST(PolyhedraDynamics, TumblingElasticBoxConservesEnergy) {
  const ConvexPolyhedron box = ConvexPolyhedron::box(Vec3(0.4, 0.6, 1.0));
  const double dt = timeStep(box, 6.0);
  MiniWorld w(coefficients(1.0, 0.0), coefficients(1.0, 0.0), Plane{Vec3::UnitZ(), 0.0}, kG, dt);
  const Quat q0(Eigen::AngleAxisd(0.7, Vec3(1, 2, 0.3).normalized()));
  w.add(box, kRho, Vec3(0, 0, 1.5), q0, Vec3(0.3, 0, 0), Vec3(2.0, -3.0, 1.0));
  const double e0 = w.totalEnergy();
  double worst = 0.0;
  int impacts = 0;
  bool was = false;
  while (w.time() < 2.0) {
    w.step();
    worst = std::max(worst, std::abs(w.totalEnergy() - e0) / e0);
    if (w.groundContact(0) && !was) ++impacts;
    was = w.groundContact(0);
  }
  RecordProperty("max_energy_error", std::to_string(worst));
  RecordProperty("impacts", std::to_string(impacts));
  EXPECT_GE(impacts, 2);
  EXPECT_LT(worst, 1e-3);
}

TEST(PolyhedraDynamics, ElasticHullsCollidingInSpaceConserveEnergy) {
  // Six irregular hulls (0.2-0.4 m) thrown together with spin, no gravity, e = 1, mu = 0: the
  // pair law alone (edge, vertex and face contacts between arbitrary hulls). Its force is the
  // gradient of the energy it books, so only the O(dt^2) error of the integrator is left
  // (docs/POLYHEDRA.md §4; the law before engine 0.9.0 was not conservative).
  std::mt19937_64 rng(11);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::vector<ConvexPolyhedron> shapes;
  for (int k = 0; k < 6; ++k) {
    std::vector<Vec3> pts;
    const double size = 0.2 + 0.04 * k;
    for (int i = 0; i < 30; ++i) pts.push_back(size * Vec3(n01(rng), 0.7 * n01(rng), 1.2 * n01(rng)).normalized());
    shapes.push_back(ConvexPolyhedron::fromPoints(pts).shape);
  }
  double dt = 1.0;
  for (const auto& s : shapes) dt = std::min(dt, timeStep(s, 8.0));
  MiniWorld w(coefficients(1.0, 0.0), coefficients(1.0, 0.0), Plane{Vec3::UnitZ(), -100.0}, 0.0, dt);
  for (int k = 0; k < 6; ++k) {
    const Vec3 x(1.2 * std::cos(k * M_PI / 3), 1.2 * std::sin(k * M_PI / 3), 0.1 * (k % 2));
    w.add(shapes[static_cast<std::size_t>(k)], kRho, x, Quat(n01(rng), n01(rng), n01(rng), n01(rng)).normalized(),
          -4.0 * x.normalized() + Vec3(n01(rng), n01(rng), n01(rng)), 5.0 * Vec3(n01(rng), n01(rng), n01(rng)));
  }
  const auto kinetic = [&] {
    double k = 0.0;
    for (int i = 0; i < 6; ++i) {
      const auto& b = w.body(static_cast<std::size_t>(i));
      k += 0.5 * b.mass * b.v.squaredNorm() + 0.5 * b.angular_momentum.dot(b.omega());
    }
    return k;
  };
  const double e0 = w.totalEnergy();
  double worst = 0.0, stored = 0.0;
  int contact_steps = 0;
  while (w.time() < 0.6) {
    w.step();
    const double e = w.totalEnergy();
    worst = std::max(worst, std::abs(e - e0) / e0);
    const double u = e - kinetic();
    stored = std::max(stored, u / e0);
    contact_steps += u > 1e-9 * e0 ? 1 : 0;
  }
  RecordProperty("max_energy_error", std::to_string(worst));
  RecordProperty("steps", std::to_string(static_cast<long>(0.6 / dt)));
  std::printf("dt %.3g s, %d steps in contact, at most %.3g of the energy in contacts, max |dE|/E %.3g\n", dt, contact_steps,
              stored, worst);
  EXPECT_GT(contact_steps, 200);  // they met, and pressed each other hard
  EXPECT_GT(stored, 0.02);
  EXPECT_LT(worst, 1e-4);
}

TEST(PolyhedraDynamics, PairImpactsReboundAtTheRestitutionForEveryContactTypeAndSpeed) {
  // Two cubes meeting centrally in space, face on face and corner on face, e = 0.5, mu = 0: h is
  // proportional to the approach for each contact type, so the force goes as its 3/2 power (Hertz)
  // and the restitution damping gives e at any speed (docs/POLYHEDRA.md §4).
  const ConvexPolyhedron cube = ConvexPolyhedron::box(Vec3(0.5, 0.5, 0.5));
  const Quat corner_down = Quat::FromTwoVectors(Vec3(1, 1, 1).normalized(), -Vec3::UnitZ());
  for (const bool corner : {false, true}) {
    for (const double speed : {1.0, 5.0}) {
      const double dt = timeStep(cube, speed) / 2.0;
      MiniWorld w(coefficients(0.5, 0.0), coefficients(0.5, 0.0), Plane{Vec3::UnitZ(), -100.0}, 0.0, dt);
      const double gap = 0.01, half = corner ? 0.25 * std::sqrt(3.0) : 0.25;
      w.add(cube, kRho, Vec3::Zero(), Quat::Identity(), Vec3(0, 0, 0.5 * speed));
      w.add(cube, kRho, Vec3(0, 0, 0.25 + half + gap), corner ? corner_down : Quat::Identity(), Vec3(0, 0, -0.5 * speed));
      const double t_end = 2.0 * gap / speed + 0.02;
      while (w.time() < t_end) w.step();
      const double after = (w.body(1).v - w.body(0).v).z();
      const double ratio = after / speed;
      RecordProperty(std::string(corner ? "corner" : "face") + "_" + std::to_string(static_cast<int>(speed)) + "_m_s",
                     std::to_string(ratio));
      std::printf("%s on face at %.0f m/s: e = %.4f\n", corner ? "corner" : "face", speed, ratio);
      EXPECT_NEAR(ratio, 0.5, 0.025) << (corner ? "corner" : "face") << " at " << speed << " m/s";
    }
  }
}

TEST(PolyhedraDynamics, StackOfThreeCubesStands) {
  const double a = 0.5;
  const ConvexPolyhedron cube = ConvexPolyhedron::box(Vec3(a, a, a));
  const double dt = timeStep(cube, 1.0);
  MiniWorld w(coefficients(0.5, 0.5), coefficients(0.5, 0.5), Plane{Vec3::UnitZ(), 0.0}, kG, dt);
  for (int k = 0; k < 3; ++k) w.add(cube, kRho, Vec3(0, 0, a * (k + 0.5)), Quat::Identity());
  const Vec3 top0 = w.body(2).x;
  double worst = 0.0;
  while (w.time() < 2.0) {
    w.step();
    worst = std::max(worst, (w.body(2).x - top0).norm());
  }
  RecordProperty("top_displacement_m", std::to_string(worst));
  EXPECT_LT(worst, 1e-3);
  for (int k = 0; k < 3; ++k) EXPECT_LT(tiltDeg(w.body(static_cast<std::size_t>(k)).q), 0.01);
}

namespace {
// A cube resting on a plane tilted by theta about y, released from rest; returns the distance
// moved along the slope after `t_end` seconds.
double slideOnIncline(double theta_deg, double t_end) {
  const double a = 0.5, th = theta_deg * M_PI / 180.0;
  const ConvexPolyhedron cube = ConvexPolyhedron::box(Vec3(a, a, a));
  const Vec3 n(std::sin(th), 0.0, std::cos(th));
  const double dt = timeStep(cube, 1.0);
  MiniWorld w(coefficients(0.5, 0.5), coefficients(0.5, 0.5), Plane{n, 0.0}, kG, dt);
  w.add(cube, kRho, 0.5 * a * n, Quat::FromTwoVectors(Vec3::UnitZ(), n));
  const Vec3 x0 = w.body(0).x;
  const Vec3 down(std::cos(th), 0.0, -std::sin(th));  // along the slope, downhill
  while (w.time() < t_end) w.step();
  return (w.body(0).x - x0).dot(down);
}
}  // namespace

TEST(PolyhedraDynamics, BoxOnInclineHoldsBelowAndSlidesAboveFrictionAngle) {
  // atan(0.5) = 26.57 degrees.
  const double held = slideOnIncline(20.0, 1.0);
  RecordProperty("slide_20deg_m", std::to_string(held));
  EXPECT_LT(std::abs(held), 1e-3);
  const double t = 1.0, th = 35.0 * M_PI / 180.0;
  const double slid = slideOnIncline(35.0, t);
  const double expected = 0.5 * kG * (std::sin(th) - 0.5 * std::cos(th)) * t * t;  // 0.80 m
  RecordProperty("slide_35deg_m", std::to_string(slid));
  EXPECT_NEAR(slid, expected, 0.02 * expected);
}
