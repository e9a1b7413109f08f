// The polyhedral breakage event on the main job's scene that showed its fast pieces (issue 25,
// docs/POLYHEDRA.md §9): a 1 m cube with polyhedral fragments from 10 m, the field set. Seconds of
// rockfall, so integration-labelled (not under the sanitizers' unit label).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

#include <nlohmann/json.hpp>

#include <rocksweep/engine/simulate.hpp>

using nlohmann::json;
using rocksweep::engine::runScene;

namespace {

// schemas/examples/default_cubes.json's base scene with a 1 m cube (seed 6 of the cube benchmark,
// bench/run_cube_vs_sphere.sh).
json fieldCube(double size_m = 1.0, double height_m = 10.0, std::uint64_t seed = 6) {
  json s;
  s["materials"]["limestone"] = {{"youngs_modulus_Pa", 52e9}, {"poisson_ratio", 0.25}, {"density_kg_m3", 2930},
                                 {"restitution", 0.5},        {"friction", 0.5},       {"rolling_friction", 0.2}};
  s["block"] = {{"shape", {{"type", "box"}, {"size_m", {size_m, size_m, size_m}}}}};
  s["drop_height_m"] = height_m;
  s["breakage"] = {{"d_min_fraction", 0.025},       {"d_min_m", 0.00025},         {"d_ref_m", 0.005},
                   {"e_min_ref_J_kg", 100},         {"selection_S_kg_J", 1.6e-4}, {"t10_max_pct", 0.25},
                   {"fragment_shape", "polyhedron"}};
  s["seed"] = seed;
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
  // (15.7 kJ here; 211 J in a clang build, whose run takes another path: the rule, not its amount.)
  EXPECT_GT(e.at("breakage_by_cause_J").at("crushing").get<double>(), 0.0);
  EXPECT_GE(r.at("breakage").at("crushed_particles").get<int>(), 1);
  EXPECT_LT(std::abs(e.at("breakage_by_cause_J").at("new_contact_elastic").get<double>()), 1e-3 * e0);
  EXPECT_EQ(r.at("breakage").at("audit_corrections").get<int>(), 0);
  EXPECT_GE(r.at("breakage").at("room_shrunk_cells").get<int>(), 1);
  EXPECT_LT(r.at("launch").at("max_fragment_speed_ratio").get<double>(), 3.0);
  EXPECT_LT(r.at("numerics").at("neighbor_builds").get<int>(), 1000);
  EXPECT_LT(e.at("breakage_itemisation_error").get<double>(), 1e-12);
  EXPECT_LT(r.at("breakage").at("max_event_angular_momentum_error_rel").get<double>(), 1e-12);
}

TEST(PolyhedralEvent, AParentThatTheReplayDrivesBeyondItsStoredEnergyIsCrushed) {
  // The fastest piece of the main job with cubes on engine 0.14.0 (its 1.5 m point from 20 m is a
  // cube of the 1.5 m sphere's volume): a 0.77 kg cell between the ground and two landing
  // fragments (3.4 t at 8.2 m/s, 1.6 t at 3.1 m/s) broke while their contact forces did not yet
  // cancel, and the unloading's replay, still closing them in, squirted it out at 329 m/s (16.6x
  // the impact speed) with 41.8 kJ, its contacts holding 1.65 kJ. Crushed instead, 4.2x.
  json scene = fieldCube(1.0, 20.0, 7135431716968300ull);
  scene["block"]["diameter_m"] = 1.5;          // the box takes this sphere's volume
  scene["numerics"] = {{"end_time_s", 2.05}};  // the event is at 2.012 s
  const json r = runScene(scene);
  ASSERT_EQ(r.at("status"), "ok") << r.value("failure", "");
  EXPECT_GE(r.at("breakage").at("driven_crushes").get<int>(), 1);
  EXPECT_LT(r.at("launch").at("max_fragment_speed_ratio").get<double>(), 6.0);
  EXPECT_LT(r.at("energy").at("breakage_itemisation_error").get<double>(), 1e-12);
}
