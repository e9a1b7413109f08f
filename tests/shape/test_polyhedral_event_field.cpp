// The polyhedral breakage event on the main job's scene that showed its fast pieces (issue 25,
// docs/POLYHEDRA.md §9): a 1 m cube with polyhedral fragments from 10 m, the field set. Seconds of
// rockfall, so integration-labelled (not under the sanitizers' unit label).
#include <gtest/gtest.h>

#include <cmath>

#include <nlohmann/json.hpp>

#include <rocksweep/engine/simulate.hpp>

using nlohmann::json;
using rocksweep::engine::runScene;

namespace {

// schemas/examples/default_cubes.json's base scene with a 1 m cube (seed 6 of the cube benchmark,
// bench/run_cube_vs_sphere.sh).
json fieldCube() {
  json s;
  s["materials"]["limestone"] = {{"youngs_modulus_Pa", 52e9}, {"poisson_ratio", 0.25}, {"density_kg_m3", 2930},
                                 {"restitution", 0.5},        {"friction", 0.5},       {"rolling_friction", 0.2}};
  s["block"] = {{"shape", {{"type", "box"}, {"size_m", {1.0, 1.0, 1.0}}}}};
  s["drop_height_m"] = 10;
  s["breakage"] = {{"d_min_fraction", 0.025},       {"d_min_m", 0.00025},         {"d_ref_m", 0.005},
                   {"e_min_ref_J_kg", 100},         {"selection_S_kg_J", 1.6e-4}, {"t10_max_pct", 0.25},
                   {"fragment_shape", "polyhedron"}};
  s["seed"] = 6;
  return s;
}

}  // namespace

TEST(PolyhedralEvent, ASqueezedCubeFragmentIsCrushedAndItsCellsStartClearOfWhatPressedIt) {
  // Engine 0.13.0 on this scene: a squeezed polyhedral parent was replayed, not crushed (crushing
  // 0 J), and its cells inherited its overlaps with what pressed it (38.7 kJ of new contact energy,
  // 13 % of the initial energy, 22 audit corrections): a 46 g cell left at 7.2x the impact speed
  // (100 m/s, 2,300 rad/s) and skimmed the ground for 2.7 s; the ballistic-jump attempts beside it
  // rebuilt the neighbour list 20,810 times. Now: crushed like a sphere, cells shrunk to their
  // room, the fastest piece 1.65x, 79 rebuilds.
  const json r = runScene(fieldCube());
  ASSERT_EQ(r.at("status"), "ok") << r.value("failure", "");
  const json& e = r.at("energy");
  const double e0 = e.at("initial_J").get<double>();
  EXPECT_GT(e.at("breakage_by_cause_J").at("crushing").get<double>(), 1e-3 * e0);
  EXPECT_GE(r.at("breakage").at("crushed_particles").get<int>(), 1);
  EXPECT_LT(std::abs(e.at("breakage_by_cause_J").at("new_contact_elastic").get<double>()), 1e-3 * e0);
  EXPECT_EQ(r.at("breakage").at("audit_corrections").get<int>(), 0);
  EXPECT_GE(r.at("breakage").at("room_shrunk_cells").get<int>(), 1);
  EXPECT_LT(r.at("launch").at("max_fragment_speed_ratio").get<double>(), 3.0);
  EXPECT_LT(r.at("numerics").at("neighbor_builds").get<int>(), 1000);
  EXPECT_LT(e.at("breakage_itemisation_error").get<double>(), 1e-12);
  EXPECT_LT(r.at("breakage").at("max_event_angular_momentum_error_rel").get<double>(), 1e-12);
}
