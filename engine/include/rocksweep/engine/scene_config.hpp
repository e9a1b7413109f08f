#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <rocksweep/common/scene_facts.hpp>
#include <rocksweep/engine/contact_law.hpp>
#include <rocksweep/engine/gravity.hpp>
#include <rocksweep/engine/material.hpp>
#include <rocksweep/engine/particle_store.hpp>
#include <rocksweep/engine/scene_defaults.hpp>

namespace rocksweep::engine {

// numerics.stop_rule: "no_further_breakage" or "at_rest".
inline bool stopsWhenNoFurtherBreakage(const std::string& stop_rule) { return stop_rule == "no_further_breakage"; }

// Defaults: the scene schema's (scene_defaults.hpp).
struct NumericsConfig {
  double dt_fraction = numericsDefault<double>("dt_fraction");  // of min(Rayleigh step, Hertz time)
  std::optional<double> dt_s;                                   // fixed step, s (overrides dt_fraction)
  std::optional<double> end_time_s;                             // time cap, s
  std::optional<std::uint64_t> max_steps;
  double skin_fraction =
      numericsDefault<double>("skin_fraction");  // Verlet skin / largest radius (initial; updated by replace())
  double stiffness_scale = numericsDefault<double>("stiffness_scale");    // already applied to the materials
  double energy_tolerance = numericsDefault<double>("energy_tolerance");  // relative energy growth that fails the run
  // Overlap / smaller radius that fails the run (docs/MODEL.md §12).
  double max_overlap_fraction = numericsDefault<double>("max_overlap_fraction");
  bool galilean_rebuild = true;  // also skip rebuilds while particles move together
  // Sleeping: a particle slower than this (|v| + |w| r, m/s) that touches something and can no
  // longer break, at two stop checks in a row, is frozen until a touching body moves 4x faster.
  // Unset: 5e-3 x the impact speed in rockfall scenes, off (0) otherwise.
  std::optional<double> sleep_speed_m_s;
  // Free flight: while no awake particle touches anything, all particles are advanced along
  // their exact ballistic paths to just before the first possible contact (docs/MODEL.md §10).
  bool ballistic_flight = numericsDefault<bool>("ballistic_flight");
  // Rockfall scenes stop once nothing can break any more (docs/MODEL.md §8); false
  // (`numerics.stop_rule: "at_rest"`) runs on to rest or the cap, for run-out and for checking the rule.
  bool stop_when_no_further_breakage = stopsWhenNoFurtherBreakage(numericsDefault<std::string>("stop_rule"));
};

// Who takes the loading work of a contact with the ground plane (breakage energy, docs/MODEL.md §3).
enum class GroundWorkSplit {
  kParticle,    // the particle takes all of it: a rigid base (a drop-weight test's anvil)
  kCompliance,  // split by compliance as between two particles: a deformable surface of its material
};
// ground.loading_work_split: "particle" or "compliance".
inline GroundWorkSplit groundWorkSplitNamed(const std::string& name) {
  return name == "particle" ? GroundWorkSplit::kParticle : GroundWorkSplit::kCompliance;
}

struct SnapshotConfig {
  std::string path;      // HDF5 file; XDMF is written next to it (same stem, .xdmf)
  double every_s = 0.0;  // 0: one snapshot at the start and one at the end
};

// Rockfall set-up facts reported in the result (issue 4).
struct RockfallInfo {
  double block_diameter_m = 0.0;
  double block_volume_m3 = 0.0;
  double block_mass_kg = 0.0;
  double drop_height_m = 0.0;
  double impact_speed_m_s = 0.0;  // sqrt(2 g H)
  double impact_angle_deg = 0.0;
  std::size_t bed_grains = 0;
  double bed_top_z_m = 0.0;
  std::string block_shape = "sphere";  // "box" or "polyhedron": a rigid polyhedral block
};

// A validated, resolved scene: names replaced by indices, defaults filled in, the rockfall block
// (and bed) already turned into particles. Built by parseScene(); consumed by Simulation.
struct SceneConfig {
  std::vector<Material> materials;
  PairTable pairs;  // (n_materials x n_materials)
  bool has_ground = sceneDefault<std::string>("/properties/ground/properties/type") == "plane";
  double ground_z_m = sceneDefault<double>("/properties/ground/properties/z_m");
  int ground_material = 0;
  GroundWorkSplit ground_work_split =
      groundWorkSplitNamed(sceneDefault<std::string>("/properties/ground/properties/loading_work_split"));
  double gravity_m_s2 = common::defaultGravity_m_s2();  // magnitude
  // Tilted ground (docs/MODEL.md §8, Slope): the plane stays z = ground_z_m and gravity turns
  // (slope frame: x downslope, z along the surface normal).
  double slope_deg = sceneDefault<double>("/properties/ground/properties/slope_deg");
  double slope_azimuth_deg = sceneDefault<double>("/properties/ground/properties/slope_azimuth_deg");
  Gravity gravity{common::defaultGravity_m_s2()};  // gravity_m_s2 along the slope frame's axes
  std::vector<ParticleInit> particles;
  NumericsConfig numerics;
  bool output_particles = true;
  std::optional<SnapshotConfig> snapshots;
  std::uint64_t seed = sceneDefault<std::uint64_t>("/properties/seed");
  bool rockfall = false;
  RockfallInfo rockfall_info;
  double initial_block_diameter_m = 0.0;
  bool rolling_resistance = false;  // any pair with rolling_friction > 0
  double rest_speed_m_s = 0.0;      // "at rest" below this speed (rockfall stop rule); 0 = never
  bool rockfall_time_cap = false;   // end_time_s is the rockfall scene's default cap, not the scene's
  nlohmann::json breakage;          // the scene's `breakage` block, null if absent
};

// Validates (schema + semantic checks) and resolves a scene document. Throws InputError with the
// JSON path of the offending value.
SceneConfig parseScene(const nlohmann::json& scene);

// Turns `block` + `drop_height_m` (+ `ground.bed`) into particles of `config` (rockfall set-up).
void setUpRockfall(const nlohmann::json& scene, SceneConfig& config);

}  // namespace rocksweep::engine
