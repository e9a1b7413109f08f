// Polyhedra in the scene (block.shape, particles[].shape, orientation) and polyhedral breakage
// through the engine (issue 14 phase B; docs/POLYHEDRA.md §8-§9).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include <rocksweep/common/input_error.hpp>
#include <rocksweep/engine/breakage/polyhedral_breakage.hpp>
#include <rocksweep/engine/scene_config.hpp>
#include <rocksweep/engine/shape/narrow_phase.hpp>
#include <rocksweep/engine/simulate.hpp>

#include "support/scenes.hpp"

using namespace rocksweep::engine;
using namespace rocksweep::testing;
using Eigen::Quaterniond;
using Eigen::Vector3d;
using nlohmann::json;

namespace {

std::string errorPath(const json& scene) {
  try {
    parseScene(scene);
  } catch (const rocksweep::common::InputError& e) {
    return e.jsonPath();
  }
  return "<no error>";
}

json boxScene(const json& particle) { return polyScene(json::array({particle}), 0.01); }

json rockfallBox(const json& block_extra, double height = 10.0) {
  json s;
  s["materials"]["limestone"] = rock(0.5, 0.5);
  s["block"] = {{"shape", {{"type", "box"}, {"size_m", {1.0, 1.0, 1.0}}}}};
  for (const auto& [k, v] : block_extra.items()) s["block"][k] = v;
  s["drop_height_m"] = height;
  s["breakage"] = {{"d_ref_m", 0.005},    {"e_min_ref_J_kg", 100}, {"selection_S_kg_J", 0.002},
                   {"t10_max_pct", 47.5}, {"d_min_fraction", 0.1}, {"laguerre_iterations", 5}};
  s["seed"] = 3;
  s["numerics"] = {{"end_time_s", 0.02}};  // the event is at 0.3 ms; the pile's settling is not tested here
  return s;
}

// A turned 1 x 0.6 x 0.4 m box, moving and spinning, as the parent of a cut (the lab set).
struct TiltedBox {
  explicit TiltedBox(double angle_rad) {
    p.rule.d_ref_m = 0.005;
    p.rule.e_min_ref_J_kg = 100;
    p.rule.selection_S_kg_J = 0.002;
    p.rule.t10_max_pct = 47.5;
    p.laguerre_iterations = 10;
    parent.shape = shape.get();
    parent.mass_kg = kRockDensity_kg_m3 * shape->volume_m3();
    parent.position_m = Vector3d(3.0, -2.0, 1.0);
    parent.orientation = Quaterniond(Eigen::AngleAxisd(angle_rad, Vector3d(0.2, 1, 0.4).normalized()));
    parent.velocity_m_s = Vector3d(1.0, 0.5, -3.0);
    parent.angular_velocity_rad_s = Vector3d(2.0, -1.0, 4.0);
    r = parent.orientation.toRotationMatrix();
    i_parent = r * (kRockDensity_kg_m3 * shape->principalInertiaPerDensity_m5()).asDiagonal() * r.transpose();
    parent.spin_momentum_kg_m2_s = i_parent * parent.angular_velocity_rad_s;
  }
  std::shared_ptr<const shape::ConvexPolyhedron> shape =
      std::make_shared<const shape::ConvexPolyhedron>(shape::ConvexPolyhedron::box({1.0, 0.6, 0.4}));
  breakage::BreakageParams p;
  breakage::PolyhedralParent parent;
  Eigen::Matrix3d r, i_parent;
};

}  // namespace

TEST(PolyhedraScene, BadShapeInputNamesItsPath) {
  const auto box = boxParticle({1, 1, 1}, {0, 0, 0.5});
  auto p = box;
  p["shape"].erase("size_m");
  EXPECT_EQ(errorPath(boxScene(p)), "$.particles[0].shape");  // the schema: "Missing required property 'size_m'"
  p = box;
  p["shape"] = {{"type", "polyhedron"}, {"vertices_m", {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}}}};  // flat
  EXPECT_EQ(errorPath(boxScene(p)), "$.particles[0].shape.vertices_m");
  p = box;
  p["orientation"] = {1.0, 0.1, 0.0, 0.0};  // not a unit quaternion
  EXPECT_EQ(errorPath(boxScene(p)), "$.particles[0].orientation");
  p = box;
  p["radius_m"] = 0.5;
  EXPECT_EQ(errorPath(boxScene(p)), "$.particles[0].radius_m");
  p = box;
  p["shape"]["vertices_m"] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  EXPECT_EQ(errorPath(boxScene(p)), "$.particles[0].shape.vertices_m");
  json sphere = {{"position_m", {0, 0, 1}}};
  EXPECT_EQ(errorPath(boxScene(sphere)), "$.particles[0].radius_m");
  sphere["radius_m"] = 0.1;
  sphere["orientation"] = {1.0, 0.0, 0.0, 0.0};
  EXPECT_EQ(errorPath(boxScene(sphere)), "$.particles[0].orientation");
  p = box;
  p["shape"]["type"] = "cylinder";
  EXPECT_NE(errorPath(boxScene(p)).find("$.particles[0].shape"), std::string::npos);
  p = box;
  p["position_m"] = {0.0, 0.0, 0.1};  // 0.4 m inside the ground: more than max_overlap_fraction (0.5) x 0.62 m
  EXPECT_EQ(errorPath(boxScene(p)), "$.particles[0].position_m");
  json s = rockfallBox(json::object());
  s["block"].erase("shape");
  EXPECT_EQ(errorPath(s), "$.block");
  s = rockfallBox({{"diameter_m", 1.0}, {"volume_m3", 0.5}});
  EXPECT_NE(errorPath(s).find("$.block"), std::string::npos);
}

TEST(PolyhedraScene, BoxBlockIsScaledToItsVolumeAndStartsTouching) {
  const Quaterniond q(Eigen::AngleAxisd(0.3, Vector3d(1, 1, 0).normalized()));
  json s = rockfallBox({{"volume_m3", 0.5}, {"orientation", quatJson(q)}});
  s["block"]["shape"]["size_m"] = {1.0, 2.0, 3.0};
  const SceneConfig c = parseScene(s);
  ASSERT_EQ(c.particles.size(), 1u);
  const ParticleInit& b = c.particles[0];
  ASSERT_TRUE(b.polyhedron);
  EXPECT_NEAR(b.polyhedron->volume_m3(), 0.5, 1e-12);
  EXPECT_NEAR(c.rockfall_info.block_volume_m3, 0.5, 1e-12);
  EXPECT_EQ(c.rockfall_info.block_shape, "box");
  EXPECT_NEAR(b.mass_kg, kRockDensity_kg_m3 * 0.5, 1e-9);
  double lowest = 1e9;
  for (const Vector3d& v : b.polyhedron->vertices()) lowest = std::min(lowest, (b.position_m + b.orientation * v).z());
  EXPECT_NEAR(lowest, 0.0, 1e-12);
  EXPECT_LT(b.orientation.angularDistance(q), 1e-12);  // a box keeps its edges as its frame
}

TEST(PolyhedraScene, CutPolyhedronTilesTheParentAndConservesMotion) {
  const TiltedBox box(0.8);
  const auto& [parent_shape, p, parent, r, i_parent] = box;
  std::mt19937_64 rng(7);
  const Vector3d contact = parent.position_m + r * Vector3d(0.0, 0.0, -0.2);
  const double d_min = 0.05;
  const auto cut = breakage::cutPolyhedron(p, d_min, parent, contact, 0.6, Vector3d::Zero(), 9.81, 0.0, rng);
  ASSERT_GT(cut.fragments.size(), 5u);
  const double s3 = std::pow(cut.cell_scale, 3), s5 = std::pow(cut.cell_scale, 5);
  // Mass: fragments + fines = parent; fragments at the rock's density.
  double m = cut.fines.mass_kg, cell_volume = 0.0;
  Vector3d mom = cut.fines_momentum_kg_m_s, ang = cut.fines_angular_momentum_kg_m2_s, first = Vector3d::Zero();
  Eigen::Matrix3d cells_inertia = Eigen::Matrix3d::Zero();  // of the unscaled cells, about the parent's centre
  double ke = cut.fines_kinetic_J;
  for (const ParticleInit& f : cut.fragments) {
    ASSERT_TRUE(f.polyhedron);
    m += f.mass_kg;
    EXPECT_NEAR(f.mass_kg, kRockDensity_kg_m3 * f.polyhedron->volume_m3(), 1e-9 * f.mass_kg);
    cell_volume += f.polyhedron->volume_m3() / s3;
    const Vector3d c = f.position_m - parent.position_m;
    first += f.polyhedron->volume_m3() / s3 * c;
    const Eigen::Matrix3d rk = f.orientation.toRotationMatrix();
    const Eigen::Matrix3d jk =
        rk * (kRockDensity_kg_m3 * f.polyhedron->principalInertiaPerDensity_m5()).asDiagonal() * rk.transpose();
    cells_inertia += jk / s5 + f.mass_kg / s3 * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
    mom += f.mass_kg * f.velocity_m_s;
    ang += f.position_m.cross(f.mass_kg * f.velocity_m_s) + jk * f.angular_velocity_rad_s;
    ke += 0.5 * f.mass_kg * f.velocity_m_s.squaredNorm() + 0.5 * f.angular_velocity_rad_s.dot(jk * f.angular_velocity_rad_s);
    // The rigid motion of the parent at the cell.
    EXPECT_LT((f.velocity_m_s - (parent.velocity_m_s + parent.angular_velocity_rad_s.cross(c))).norm(), 1e-12);
  }
  EXPECT_NEAR(m, parent.mass_kg, 1e-12 * parent.mass_kg);
  if (cut.small_cells == 0) {
    // The cells tile the parent: volume, centroid and inertia are the parent's.
    EXPECT_NEAR(cell_volume, parent_shape->volume_m3(), 1e-12 * parent_shape->volume_m3());
    EXPECT_LT(first.norm(), 1e-12);
    EXPECT_LT((cells_inertia - i_parent).norm(), 1e-10 * i_parent.norm());
  }
  const Vector3d p0 = parent.mass_kg * parent.velocity_m_s;
  EXPECT_LT((mom - p0).norm(), 1e-12 * p0.norm());
  const Vector3d l0 = parent.position_m.cross(p0) + parent.spin_momentum_kg_m2_s;
  EXPECT_LT((ang - l0).norm(), 1e-12 * (l0.norm() + parent.position_m.norm() * p0.norm()));
  const double ke0 = 0.5 * p0.dot(parent.velocity_m_s) + 0.5 * parent.angular_velocity_rad_s.dot(parent.spin_momentum_kg_m2_s);
  EXPECT_NEAR(ke, ke0, 1e-12 * ke0);
  EXPECT_GE(cut.fines_kinetic_J, 0.0);
  // No two siblings overlap by more than 1e-6 of their size; every fragment lies inside the parent.
  shape::NarrowPhase np;
  std::vector<shape::WorldPolyhedron> w;
  for (const ParticleInit& f : cut.fragments) w.emplace_back(*f.polyhedron, f.position_m, f.orientation);
  for (std::size_t a = 0; a < w.size(); ++a) {
    for (std::size_t b = a + 1; b < w.size(); ++b) {
      shape::SeparationCache cache;
      const auto g = np.polyhedronPolyhedron(w[a], w[b], cache);
      const double size = std::min(w[a].shape().volume_m3(), w[b].shape().volume_m3());
      EXPECT_LE(g.volume_m3, 1e-6 * size) << a << " " << b;
    }
    for (const Vector3d& arm : w[a].arms()) {
      const Vector3d body = r.transpose() * (w[a].centre_m() + arm - parent.position_m);
      for (const shape::Plane& pl : parent_shape->planes()) EXPECT_LE(pl.signedDistance(body), 1e-9);
    }
  }
}

TEST(PolyhedraScene, CutPolyhedronShrinksCellsToTheRoomItsContactsLeaveAndConservesMotion) {
  // A tilted box pressed 2 cm into a body below and one above (the push can clear neither): the
  // cells at either face would start 2 cm deep in what pressed the parent. Each is shrunk about
  // its centroid, mass kept, until it stays behind both surfaces; momentum, angular momentum and
  // the energy books stay exact.
  const TiltedBox box(0.3);
  const auto& [parent_shape, p, parent, r, i_parent] = box;
  std::vector<breakage::RoomPlane> room;
  for (const Vector3d& b : {Vector3d(0, 0, -1), Vector3d(0, 0, 1)}) {
    double reach = -1e300;
    for (const Vector3d& v : parent_shape->vertices()) reach = std::max(reach, b.dot(r * v));
    room.push_back({b, reach - 0.02});
  }
  std::mt19937_64 rng(7);
  const Vector3d contact = parent.position_m + r * Vector3d(0.0, 0.0, -0.2);
  const auto cut = breakage::cutPolyhedron(p, 0.05, parent, contact, 0.6, Vector3d::Zero(), 9.81, 0.0, rng, room);
  ASSERT_GT(cut.fragments.size(), 5u);
  EXPECT_GE(cut.room_shrunk_cells, 2u);
  EXPECT_LT(cut.min_room_scale, 1.0);
  EXPECT_GT(cut.min_room_scale, 0.0);
  double m = cut.fines.mass_kg, ke = cut.fines_kinetic_J + cut.push_spin_J;
  Vector3d mom = cut.fines_momentum_kg_m_s, ang = cut.fines_angular_momentum_kg_m2_s;
  for (const ParticleInit& f : cut.fragments) {
    m += f.mass_kg;
    const double rho = f.mass_kg / f.polyhedron->volume_m3();
    EXPECT_GE(rho, kRockDensity_kg_m3 * (1.0 - 1e-12));  // shrunk cells keep their mass
    const Eigen::Matrix3d rk = f.orientation.toRotationMatrix();
    const Eigen::Matrix3d jk = rk * (rho * f.polyhedron->principalInertiaPerDensity_m5()).asDiagonal() * rk.transpose();
    mom += f.mass_kg * f.velocity_m_s;
    ang += f.position_m.cross(f.mass_kg * f.velocity_m_s) + jk * f.angular_velocity_rad_s;
    ke += 0.5 * f.mass_kg * f.velocity_m_s.squaredNorm() + 0.5 * f.angular_velocity_rad_s.dot(jk * f.angular_velocity_rad_s);
    for (const Vector3d& v : f.polyhedron->vertices())
      for (const breakage::RoomPlane& plane : room)
        EXPECT_LE(plane.normal.dot(f.position_m + rk * v - parent.position_m), plane.offset_m + 1e-12);
  }
  EXPECT_NEAR(m, parent.mass_kg, 1e-12 * parent.mass_kg);
  const Vector3d p0 = parent.mass_kg * parent.velocity_m_s;
  EXPECT_LT((mom - p0).norm(), 1e-12 * p0.norm());
  const Vector3d l0 = parent.position_m.cross(p0) + parent.spin_momentum_kg_m2_s;
  EXPECT_LT((ang - l0).norm(), 1e-12 * (l0.norm() + parent.position_m.norm() * p0.norm()));
  const double ke0 = 0.5 * p0.dot(parent.velocity_m_s) + 0.5 * parent.angular_velocity_rad_s.dot(parent.spin_momentum_kg_m2_s);
  EXPECT_NEAR(ke, ke0, 1e-12 * ke0);  // the fragments' kinetic energy + fines + the booked spin change
}

TEST(PolyhedraScene, ACubeTheUnloadingReplayWouldSquirtOutIsCrushed) {
  // A 6 cm breakable cube on the ground, struck on its top edge by a 0.3 m sphere at 7 m/s, 30
  // degrees from the vertical. It breaks at once (P >= 0.99) while the sphere's force is still
  // small, so the static squeeze test does not fire; the unloading's replay let the sphere go on
  // closing in and sent the fragments out at 24.7 m/s (engine 0.14.0). The replay gives the cube
  // more kinetic energy than its contacts held, so it is crushed: fragments at most 9.3 m/s.
  json s;
  s["materials"]["rock"] = rock();
  const double a = 30.0 * std::numbers::pi / 180.0, r = 0.3, reach = r + 1e-4;
  s["particles"] = {
      {{"position_m", {0.0, 0.0, 0.03}}, {"shape", {{"type", "box"}, {"size_m", {0.06, 0.06, 0.06}}}}, {"breakable", true}},
      {{"position_m", {0.03 + reach * std::sin(a), 0.0, 0.06 + reach * std::cos(a)}},
       {"radius_m", r},
       {"velocity_m_s", {-7.0 * std::sin(a), 0.0, -7.0 * std::cos(a)}},
       {"breakable", false}}};
  s["breakage"] =
      table2Breakage({{"selection_S_kg_J", 0.2}, {"t10_max_pct", 20.0}, {"d_min_m", 0.01}, {"laguerre_iterations", 5}});
  s["numerics"] = {{"end_time_s", 1e-3}, {"dt_fraction", 0.1}};
  s["seed"] = 1;
  const json result = runScene(s);
  ASSERT_EQ(result.at("status"), "ok") << result.value("failure", "");
  const json& b = result.at("breakage");
  EXPECT_EQ(result.at("breakage_events").get<int>(), 1);
  EXPECT_EQ(b.at("driven_crushes").get<int>(), 1);
  EXPECT_EQ(b.at("crushed_particles").get<int>(), 1);
  EXPECT_LT(result.at("launch").at("max_fragment_speed_m_s").get<double>(), 1.5 * 7.0);  // 24.7 on 0.14.0
  EXPECT_LT(result.at("energy").at("breakage_itemisation_error").get<double>(), 1e-12);
}

TEST(PolyhedraScene, BoxBlockBreaksIntoPolyhedraThroughTheEngine) {
  const json result = runScene(rockfallBox(json::object()));
  ASSERT_EQ(result.at("status"), "ok") << result.dump(1);
  EXPECT_TRUE(result.at("features").at("polyhedra").get<bool>());
  EXPECT_EQ(result.at("rockfall").at("block_shape"), "box");
  const json& b = result.at("breakage");
  ASSERT_GE(b.at("polyhedral_events").get<int>(), 1);
  EXPECT_GT(result.at("n_fragments").get<int>(), 1);
  EXPECT_LT(b.at("mass_balance_error").get<double>(), 1e-12);
  EXPECT_LT(b.at("max_event_momentum_error_rel").get<double>(), 1e-12);
  EXPECT_LT(b.at("max_event_angular_momentum_error_rel").get<double>(), 1e-12);  // the push-out off the ground included
  EXPECT_EQ(b.at("trapped_fragments_to_fines").get<int>(), 0);
  EXPECT_LT(result.at("energy").at("balance_error").get<double>(), 0.01);
  EXPECT_LT(result.at("energy").at("breakage_itemisation_error").get<double>(), 1e-9);
}

TEST(PolyhedraScene, BoxBlockBreaksIntoSphereProxiesWhenAsked) {
  json s = rockfallBox(json::object());
  s["breakage"]["fragment_shape"] = "sphere";
  const json result = runScene(s);
  ASSERT_EQ(result.at("status"), "ok") << result.dump(1);
  const json& b = result.at("breakage");
  EXPECT_FALSE(b.contains("polyhedral_events"));
  EXPECT_GE(b.at("cascade_generations").get<int>(), 1);
  EXPECT_LT(b.at("mass_balance_error").get<double>(), 1e-12);
  EXPECT_LT(b.at("max_event_momentum_error_rel").get<double>(), 1e-12);
  EXPECT_LT(b.at("max_event_angular_momentum_error_rel").get<double>(), 1e-9);
  EXPECT_LT(result.at("energy").at("balance_error").get<double>(), 0.01);
}
