// Polyhedra through the real engine (issue 14 phase B): scene JSON -> parseScene -> Simulation,
// the checks of the "done when" list (docs/POLYHEDRA.md §10).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include <rocksweep/engine/scene_config.hpp>
#include <rocksweep/engine/simulation.hpp>

#include "support/scenes.hpp"

using namespace rocksweep::engine;
using namespace rocksweep::testing;
using Eigen::Quaterniond;
using Eigen::Vector3d;

namespace {

// Angle between the body axis closest to vertical and the vertical, degrees.
double tiltDeg(const Quaterniond& q) {
  const Eigen::Matrix3d r = q.toRotationMatrix();
  double best = 0.0;
  for (int a = 0; a < 3; ++a) best = std::max(best, std::abs(r(2, a)));
  return std::acos(std::min(1.0, best)) * 180.0 / std::numbers::pi;
}

}  // namespace

TEST(PolyhedraEngine, CubeDroppedFlatReboundsAtRestitutionAndRestsFaceDown) {
  // A 1 m cube dropped flat from 1 m: it starts touching with the free-fall speed.
  const double v0 = std::sqrt(2.0 * 9.81 * 1.0);
  auto p = boxParticle({1, 1, 1}, {0, 0, 0.5});
  p["velocity_m_s"] = {0.0, 0.0, -v0};
  Simulation sim(parseScene(polyScene(nlohmann::json::array({p}), 3.5)));
  ASSERT_TRUE(sim.particles().isPolyhedron(0));
  double v_after = 0.0;
  bool touched = false;
  while (sim.time_s() < 1.5) {
    sim.step();
    ASSERT_FALSE(sim.failed()) << sim.failure();
    if (sim.contactCount() > 0) {
      touched = true;
    } else if (touched && v_after == 0.0) {
      v_after = sim.particles().velocity()[0].z();
    }
  }
  EXPECT_NEAR(v_after / v0, 0.5, 0.025);
  const Vector3d x1 = sim.particles().position()[0];
  sim.run();  // to 3.5 s: two more seconds at rest
  ASSERT_FALSE(sim.failed()) << sim.failure();
  const Vector3d x2 = sim.particles().position()[0];
  EXPECT_LT(tiltDeg(sim.particles().orientation()[0]), 1.0);
  EXPECT_LT((x2 - x1).norm(), 1e-3);
  EXPECT_NEAR(x2.z(), 0.5, 1e-3);  // face down on the ground
  EXPECT_LT(sim.particles().velocity()[0].norm(), 1e-3);
  EXPECT_GT(sim.contactCount(), 0u);             // resting on the ground, not hovering
  EXPECT_LT(sim.energy().balanceError(), 1e-2);  // the engine's own tolerance
}

TEST(PolyhedraEngine, ElasticFrictionlessTumblingBoxConservesEnergy) {
  // e = 1, mu = 0: no damping, no friction. A box 0.4 x 0.6 x 1 m thrown tumbling onto the ground.
  const Quaterniond q(Eigen::AngleAxisd(0.7, Vector3d(1, 2, 0.5).normalized()));
  auto p = boxParticle({0.4, 0.6, 1.0}, {0, 0, 1.0}, q);
  p["angular_velocity_rad_s"] = {2.0, -3.0, 1.0};
  auto scene = polyScene(nlohmann::json::array({p}), 2.0, 1.0, 0.0);
  scene["numerics"]["dt_s"] = 2.5e-5;  // ~1/40 of the impact duration, as the phase A test
  Simulation sim(parseScene(scene));
  const double e0 = sim.energy().stored_J();
  double worst = 0.0;
  std::uint64_t impacts = 0;
  while (sim.time_s() < 2.0) {
    sim.step();
    ASSERT_FALSE(sim.failed()) << sim.failure();
    worst = std::max(worst, std::abs(sim.energy().stored_J() - e0) / e0);
  }
  impacts = sim.groundImpacts();
  EXPECT_GE(impacts, 3u);
  EXPECT_LT(worst, 1e-3);
  EXPECT_EQ(sim.energy().damping_J, 0.0);
}

TEST(PolyhedraEngine, ElasticBoxesStrikingEdgeAcrossEdgeKeepTheirEnergy) {
  // e = 1, mu = 0, no gravity: a box with an edge up (along y) struck by a box with an edge down
  // (along x, turned a little off square). Edge across edge every line through a vertex of the
  // overlap has (nearly) no depth. Before the pair energy was made continuous (docs/POLYHEDRA.md
  // §3) the force fell to that of such slivers while the edges went on interpenetrating.
  const double pi = std::numbers::pi;
  for (const double twist : {0.0, 0.05, 0.3}) {
    const Quaterniond qa(Eigen::AngleAxisd(pi / 4, Vector3d::UnitY()));
    const Quaterniond qb(Eigen::AngleAxisd(twist, Vector3d::UnitZ()) * Eigen::AngleAxisd(pi / 4 + 0.01, Vector3d::UnitX()));
    auto a = boxParticle({0.5, 0.5, 0.5}, {0, 0, 0});
    a["orientation"] = quatJson(qa);
    auto b = boxParticle({0.4, 0.4, 0.4}, {0.01, -0.02, 0.75});
    b["orientation"] = quatJson(qb);
    b["velocity_m_s"] = {0.0, 0.0, -3.0};
    auto scene = polyScene(nlohmann::json::array({a, b}), 0.3, 1.0, 0.0);
    scene["ground"] = {{"type", "none"}};
    scene["gravity_m_s2"] = 0.0;
    scene["numerics"]["dt_s"] = 1e-6;
    Simulation sim(parseScene(scene));
    const double e0 = sim.energy().stored_J();
    double worst = 0.0, deepest = 0.0;
    while (sim.time_s() < 0.3) {
      sim.step();
      ASSERT_FALSE(sim.failed()) << sim.failure();
      worst = std::max(worst, std::abs(sim.energy().stored_J() - e0) / e0);
      deepest = std::max(deepest, sim.maxOverlapFraction());
    }
    EXPECT_GT(sim.particles().velocity()[1].z(), 0.0) << "twist " << twist;  // the upper box bounced back
    std::printf("twist %.2f: worst relative energy error %.3e, max overlap %.4f, vz %.3f %.3f\n", twist, worst, deepest,
                sim.particles().velocity()[0].z(), sim.particles().velocity()[1].z());
    EXPECT_LT(worst, 1e-3) << "twist " << twist;
  }
}

TEST(PolyhedraEngine, TorqueFreeBoxFlipsAboutItsIntermediateAxis) {
  // Dzhanibekov: 0.1 x 0.2 x 0.3 m box spun about its intermediate axis (y) with a small
  // perturbation, no gravity, no ground. Stepped, and in one free flight.
  auto p = boxParticle({0.1, 0.2, 0.3}, {0, 0, 0});
  p["angular_velocity_rad_s"] = {0.01, 10.0, 0.01};
  auto scene = polyScene(nlohmann::json::array({p}), 10.0);
  scene["ground"] = {{"type", "none"}};
  scene["gravity_m_s2"] = 0.0;
  scene["numerics"]["dt_s"] = 1e-4;
  scene["numerics"]["ballistic_flight"] = false;
  Simulation sim(parseScene(scene));
  const Vector3d l0 = sim.particles().angularMomentum()[0];
  const double e0 = sim.energy().kinetic_J();
  int flips = 0;
  double sign = 1.0, l_err = 0.0, e_err = 0.0;
  while (sim.time_s() < 10.0 - 1e-9) {
    sim.step();
    if (sim.steps() % 50 != 0) continue;
    const Vector3d y_axis = sim.particles().orientation()[0] * Vector3d::UnitY();
    const double s = y_axis.dot(l0) >= 0.0 ? 1.0 : -1.0;
    if (s != sign) ++flips, sign = s;
    l_err = std::max(l_err, (sim.particles().angularMomentum()[0] - l0).norm() / l0.norm());
    e_err = std::max(e_err, std::abs(sim.energy().kinetic_J() - e0) / e0);
  }
  EXPECT_GE(flips, 3);
  EXPECT_LT(l_err, 1e-6);
  EXPECT_LT(e_err, 1e-6);
  const Quaterniond q_stepped = sim.particles().orientation()[0];

  scene["numerics"]["ballistic_flight"] = true;
  Simulation jump(parseScene(scene));
  jump.run();
  ASSERT_FALSE(jump.failed()) << jump.failure();
  EXPECT_GE(jump.ballisticJumps(), 1u);
  EXPECT_LT((jump.particles().angularMomentum()[0] - l0).norm() / l0.norm(), 1e-6);
  EXPECT_LT(std::abs(jump.energy().kinetic_J() - e0) / e0, 1e-6);
  EXPECT_LT(jump.particles().orientation()[0].angularDistance(q_stepped), 1e-2);
}

TEST(PolyhedraEngine, StackOfThreeCubesStands) {
  nlohmann::json list = nlohmann::json::array();
  for (int k = 0; k < 3; ++k) list.push_back(boxParticle({0.5, 0.5, 0.5}, {0, 0, 0.25 + 0.5 * k}));
  Simulation sim(parseScene(polyScene(list, 2.0)));
  const Vector3d top0 = sim.particles().position()[2];
  double worst = 0.0;  // the top cube's largest displacement over the run
  while (sim.time_s() < 2.0) {
    sim.step();
    ASSERT_FALSE(sim.failed()) << sim.failure();
    worst = std::max(worst, (sim.particles().position()[2] - top0).norm());
  }
  RecordProperty("top_displacement_m", std::to_string(worst));
  EXPECT_LT(worst, 1e-3);
  for (std::size_t k = 0; k < 3; ++k) EXPECT_LT(tiltDeg(sim.particles().orientation()[k]), 0.01) << "cube " << k;
}

namespace {

// A 0.5 m cube at rest on a heavy wedge (a triangular prism lying on the ground) whose top face
// is tilted at theta; returns how far the cube moved down the slope, relative to the wedge, in 1 s.
double slideOnWedge(double theta_deg, double mu) {
  const double th = theta_deg * std::numbers::pi / 180.0;
  const double len = 4.0, half_w = 1.5, h = len * std::tan(th);
  nlohmann::json verts = nlohmann::json::array();
  for (double y : {-half_w, half_w}) {
    verts.push_back({0.0, y, 0.0});
    verts.push_back({len, y, 0.0});
    verts.push_back({0.0, y, h});
  }
  nlohmann::json wedge = {{"position_m", {len / 3.0, 0.0, h / 3.0}},  // the prism's centroid
                          {"shape", {{"type", "polyhedron"}, {"vertices_m", verts}}}};
  const Vector3d n(std::sin(th), 0.0, std::cos(th));  // the slope's outward normal
  const Vector3d centre = Vector3d(0.5 * len, 0.0, 0.5 * h) + 0.25 * n;
  auto cube = boxParticle({0.5, 0.5, 0.5}, centre, Quaterniond(Eigen::AngleAxisd(th, Vector3d::UnitY())));
  Simulation sim(parseScene(polyScene({wedge, cube}, 1.0, 0.5, mu)));
  const Vector3d down(std::cos(th), 0.0, -std::sin(th));  // along the slope, downhill
  const Vector3d x0 = sim.particles().position()[1] - sim.particles().position()[0];
  sim.run();
  EXPECT_FALSE(sim.failed()) << sim.failure();
  return (sim.particles().position()[1] - sim.particles().position()[0] - x0).dot(down);
}

}  // namespace

TEST(PolyhedraEngine, BoxOnInclineHoldsBelowAndSlidesAboveFrictionAngle) {
  // mu = 0.5: atan(mu) = 26.6 degrees.
  const double held = slideOnWedge(20.0, 0.5);
  RecordProperty("slide_20deg_m", std::to_string(held));
  EXPECT_LT(std::abs(held), 1e-3);
  const double th = 35.0 * std::numbers::pi / 180.0;
  const double expected = 0.5 * 9.81 * (std::sin(th) - 0.5 * std::cos(th));  // g (sin - mu cos) t^2 / 2 = 0.80 m
  const double slid = slideOnWedge(35.0, 0.5);
  RecordProperty("slide_35deg_m", std::to_string(slid));
  EXPECT_NEAR(slid, expected, 0.02 * expected);
}

TEST(PolyhedraEngine, SphereComesToRestOnABox) {
  auto box = boxParticle({1.0, 1.0, 0.4}, {0, 0, 0.2});
  nlohmann::json ball = {{"position_m", {0.1, 0.0, 0.6}}, {"radius_m", 0.1}, {"velocity_m_s", {0.0, 0.0, -2.0}}};
  Simulation sim(parseScene(polyScene({box, ball}, 1.5)));
  sim.run();
  ASSERT_FALSE(sim.failed()) << sim.failure();
  EXPECT_NEAR(sim.particles().position()[1].z(), 0.5, 2e-3);
  EXPECT_LT(sim.particles().velocity()[1].norm(), 0.05);
  EXPECT_LT(sim.energy().balanceError(), 1e-2);
}

TEST(PolyhedraEngine, AFreeFlightNeverJumpsAPlateIntoTheGround) {
  // A 1 x 1 x 0.05 m plate 5 cm above the ground, slightly tilted and turning: its bounding sphere
  // (r 0.71 m) already reaches below the surface, so a jump bounded by that sphere alone overshot
  // the landing (engine 0.6.1). Elastic and frictionless: the run with free-flight jumps must
  // land, bounce and balance its energy as the run stepped all the way.
  const Quaterniond q(Eigen::AngleAxisd(0.02, Vector3d(1, 0, 0)));
  auto p = boxParticle({1.0, 1.0, 0.05}, {0, 0, 0.075}, q);
  p["angular_velocity_rad_s"] = {0.0, 0.3, 0.0};
  struct Outcome {
    double balance, z;
    std::uint64_t impacts, jumps;
  };
  auto run = [&](bool flight) {
    auto scene = polyScene(nlohmann::json::array({p}), 0.6, 1.0, 0.0);
    scene["numerics"]["ballistic_flight"] = flight;
    scene["numerics"]["dt_s"] = 2.5e-5;
    Simulation sim(parseScene(scene));
    sim.run();
    EXPECT_FALSE(sim.failed()) << sim.failure();
    return Outcome{std::abs(sim.energy().balanceError()), sim.particles().position()[0].z(), sim.groundImpacts(),
                   sim.ballisticJumps()};
  };
  const Outcome on = run(true), off = run(false);
  EXPECT_GT(on.jumps, 0u);  // the flights were jumped
  EXPECT_EQ(off.jumps, 0u);
  EXPECT_GE(off.impacts, 1u);
  EXPECT_EQ(on.impacts, off.impacts);
  EXPECT_LT(on.balance, 1e-3);
  EXPECT_LT(off.balance, 1e-3);
  EXPECT_NEAR(on.z, off.z, 1e-4);  // where the plate is at the end: the stepped run's place
}

TEST(PolyhedraEngine, PushOutOfAWedgedBodyIsNeverLongerThanItsDeepestContact) {
  // A prism whose two side faces lean 5 degrees inward, pressed 2 mm face on face by two cubes
  // flush with them: the contact normals are 170 degrees apart, so clearing both would take a
  // push of ~11 depths down their wedge (cyclic projections went there: a Table-3 cube run pushed
  // a fragment set 5.4 cm into a third body).
  const double a = 0.2, h = 0.1, w0 = 0.1, overlap = 2e-3, th = 5.0 * std::numbers::pi / 180.0, t = std::tan(th);
  nlohmann::json verts = nlohmann::json::array();
  for (double z : {-h, h})
    for (double y : {-0.1, 0.1})
      for (double sx : {-1.0, 1.0}) verts.push_back({sx * (w0 - z * t), y, z});
  nlohmann::json mid = {{"position_m", {0, 0, 10}}, {"shape", {{"type", "polyhedron"}, {"vertices_m", verts}}}};
  // Each cube's face on the prism's face (the prism is placed by its centroid, 2.9 mm below its
  // box centre: the faces shift by 0.25 mm, so the overlaps are 2 mm +- 0.25).
  const Vector3d n_left(std::cos(th), 0, -std::sin(th)), n_right(-std::cos(th), 0, -std::sin(th));
  const Vector3d c(0, 0, 10);
  auto left = boxParticle({a, a, a}, c + Vector3d(-w0, 0, 0) - (0.5 * a - overlap) * n_left,
                          Quaterniond(Eigen::AngleAxisd(th, Vector3d::UnitY())));
  auto right = boxParticle({a, a, a}, c + Vector3d(w0, 0, 0) - (0.5 * a - overlap) * n_right,
                           Quaterniond(Eigen::AngleAxisd(-th, Vector3d::UnitY())));
  Simulation sim(parseScene(polyScene(nlohmann::json::array({left, mid, right}), 0.01)));
  sim.step();
  ASSERT_EQ(sim.contactCount(), 2u);
  const Vec3 push = sim.host().pushOut_m(1);
  RecordProperty("push_m", std::to_string(push.norm()));
  std::printf("push %.3g m (%.3g, %.3g, %.3g)\n", push.norm(), push.x(), push.y(), push.z());
  EXPECT_GT(push.norm(), 0.0);
  EXPECT_LE(push.norm(), 2.5e-3);  // the deepest contact (2 mm + 0.25 mm)
}
