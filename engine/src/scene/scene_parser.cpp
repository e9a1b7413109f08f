// Scene document -> SceneConfig: schema validation, then the checks a schema cannot express
// (names that must exist, required combinations), each reported with its JSON path.
#include <rocksweep/common/input_error.hpp>
#include <rocksweep/common/json_validation.hpp>
#include <rocksweep/engine/scene_config.hpp>

#include "shape_input.hpp"

#include <cmath>
#include <map>
#include <numbers>
#include <string>

namespace rocksweep::engine {

namespace {

using nlohmann::json;

Vec3 vec3(const json& a) { return Vec3(a.at(0).get<double>(), a.at(1).get<double>(), a.at(2).get<double>()); }

class MaterialIndex {
 public:
  explicit MaterialIndex(const std::vector<Material>& m) {
    for (std::size_t i = 0; i < m.size(); ++i) index_[m[i].name] = static_cast<int>(i);
    only_ = m.size() == 1;
  }
  // Resolves `obj[key]` (a material name) at `path`; the key may be omitted when one material exists.
  int resolve(const json& obj, const char* key, const std::string& path, int fallback = -1) const {
    if (obj.is_object() && obj.contains(key)) {
      const auto name = obj.at(key).get<std::string>();
      const auto it = index_.find(name);
      if (it == index_.end()) throw common::InputError(path + "." + key, "unknown material \"" + name + "\"" + known());
      return it->second;
    }
    if (fallback >= 0) return fallback;
    if (only_) return 0;
    throw common::InputError(path + "." + key, "required when more than one material is defined" + known());
  }
  int byName(const std::string& name, const std::string& path) const {
    const auto it = index_.find(name);
    if (it == index_.end()) throw common::InputError(path, "unknown material \"" + name + "\"" + known());
    return it->second;
  }

 private:
  std::string known() const {
    std::string s = " (defined:";
    for (const auto& [k, v] : index_) s += " " + k;
    return s + ")";
  }
  std::map<std::string, int> index_;
  bool only_ = false;
};

void parseNumerics(const json& scene, SceneConfig& c) {
  if (!scene.contains("numerics")) return;
  const json& n = scene.at("numerics");
  NumericsConfig& o = c.numerics;
  o.dt_fraction = n.value("dt_fraction", o.dt_fraction);
  if (n.contains("dt_s")) o.dt_s = n.at("dt_s").get<double>();
  if (n.contains("end_time_s")) o.end_time_s = n.at("end_time_s").get<double>();
  if (n.contains("max_steps")) o.max_steps = n.at("max_steps").get<std::uint64_t>();
  o.skin_fraction = n.value("skin_fraction", o.skin_fraction);
  o.stiffness_scale = n.value("stiffness_scale", o.stiffness_scale);
  o.energy_tolerance = n.value("energy_tolerance", o.energy_tolerance);
  o.max_overlap_fraction = n.value("max_overlap_fraction", o.max_overlap_fraction);
  if (n.contains("sleep_speed_m_s")) o.sleep_speed_m_s = n.at("sleep_speed_m_s").get<double>();
  o.ballistic_flight = n.value("ballistic_flight", o.ballistic_flight);
  if (n.contains("stop_rule")) o.stop_when_no_further_breakage = stopsWhenNoFurtherBreakage(n.at("stop_rule").get<std::string>());
}

}  // namespace

SceneConfig parseScene(const json& scene) {
  common::validateAgainstSchema(scene, "scene");
  SceneConfig c;
  parseNumerics(scene, c);

  for (const auto& [name, m] : scene.at("materials").items()) {
    Material mt;  // its defaults are the schema's
    mt.name = name;
    mt.unscaled_youngs_modulus_Pa = m.at("youngs_modulus_Pa").get<double>();
    mt.youngs_modulus_Pa = mt.unscaled_youngs_modulus_Pa * c.numerics.stiffness_scale;
    mt.poisson_ratio = m.at("poisson_ratio").get<double>();
    mt.density_kg_m3 = m.at("density_kg_m3").get<double>();
    mt.friction = m.value("friction", mt.friction);
    mt.restitution = m.value("restitution", mt.restitution);
    mt.rolling_friction = m.value("rolling_friction", mt.rolling_friction);
    mt.rigid_tool = m.value("rigid_tool", mt.rigid_tool);
    c.materials.push_back(mt);
  }
  const MaterialIndex mats(c.materials);
  const int nm = static_cast<int>(c.materials.size());

  // Pair defaults: mean friction, smaller restitution; then explicit overrides.
  struct PairChoice {
    double e, mu, mur;
  };
  std::vector<PairChoice> choice(static_cast<std::size_t>(nm * nm));
  for (int a = 0; a < nm; ++a) {
    for (int b = 0; b < nm; ++b) {
      const Material& ma = c.materials[static_cast<std::size_t>(a)];
      const Material& mb = c.materials[static_cast<std::size_t>(b)];
      choice[static_cast<std::size_t>(a * nm + b)] = {std::min(ma.restitution, mb.restitution), 0.5 * (ma.friction + mb.friction),
                                                      0.5 * (ma.rolling_friction + mb.rolling_friction)};
    }
  }
  if (scene.contains("interactions")) {
    const json& list = scene.at("interactions");
    for (std::size_t k = 0; k < list.size(); ++k) {
      const std::string path = "$.interactions[" + std::to_string(k) + "]";
      const json& it = list[k];
      const int a = mats.byName(it.at("materials")[0].get<std::string>(), path + ".materials[0]");
      const int b = mats.byName(it.at("materials")[1].get<std::string>(), path + ".materials[1]");
      for (auto [p, q] : {std::pair{a, b}, std::pair{b, a}}) {
        auto& ch = choice[static_cast<std::size_t>(p * nm + q)];
        ch.e = it.value("restitution", ch.e);
        ch.mu = it.value("friction", ch.mu);
        ch.mur = it.value("rolling_friction", ch.mur);
      }
    }
  }
  c.pairs.n = nm;
  c.pairs.table.resize(static_cast<std::size_t>(nm * nm));
  for (int a = 0; a < nm; ++a) {
    for (int b = 0; b < nm; ++b) {
      const auto& ch = choice[static_cast<std::size_t>(a * nm + b)];
      c.pairs.at(a, b) = makePairCoefficients(c.materials[static_cast<std::size_t>(a)], c.materials[static_cast<std::size_t>(b)],
                                              ch.e, ch.mu, ch.mur);
      if (ch.mur > 0.0) c.rolling_resistance = true;
    }
  }

  c.gravity_m_s2 = scene.value("gravity_m_s2", c.gravity_m_s2);
  c.seed = scene.value("seed", c.seed);
  c.rockfall = scene.contains("block");
  const bool has_particles = scene.contains("particles");
  if (c.rockfall && has_particles) {
    throw common::InputError("$.particles", "a rockfall scene (`block`) cannot also list `particles`");
  }
  if (!c.rockfall && !has_particles) {
    throw common::InputError("$", "a scene needs either `particles` (free scene) or `block` + `drop_height_m` (rockfall scene)");
  }
  if (c.rockfall && !scene.contains("drop_height_m")) {
    throw common::InputError("$.drop_height_m", "required with `block`");
  }
  if (!c.rockfall && scene.contains("drop_height_m")) {
    throw common::InputError("$.drop_height_m", "only allowed with `block`");
  }

  const json ground = scene.value("ground", json::object());
  if (ground.contains("type")) c.has_ground = ground.at("type") == "plane";
  c.ground_z_m = ground.value("z_m", c.ground_z_m);
  const int block_material = c.rockfall ? mats.resolve(scene.at("block"), "material", "$.block") : -1;
  c.ground_material = c.has_ground ? mats.resolve(ground, "material", "$.ground", block_material) : 0;
  if (ground.contains("loading_work_split"))
    c.ground_work_split = groundWorkSplitNamed(ground.at("loading_work_split").get<std::string>());
  if (ground.contains("bed") && !c.rockfall) {
    throw common::InputError("$.ground.bed", "a granular bed is only available in rockfall scenes (`block`)");
  }
  c.slope_deg = ground.value("slope_deg", c.slope_deg);
  c.slope_azimuth_deg = ground.value("slope_azimuth_deg", c.slope_azimuth_deg);
  if (c.slope_deg != 0.0 && !c.has_ground)
    throw common::InputError("$.ground.slope_deg", "a slope tilts the ground plane: it needs `ground.type` \"plane\"");
  if (c.slope_deg != 0.0 && ground.contains("bed")) {
    // The bed is a finite patch of loose grains: on a slope its grains slide and its edges roll
    // off under the tangential gravity before the block arrives, so its state at impact would be
    // an artefact of its size and of the time it was given (docs/MODEL.md §8, Slope).
    throw common::InputError("$.ground.bed",
                             "a granular bed needs flat ground (slope_deg 0): its finite patch of loose grains "
                             "would slide and spill down a slope before the impact");
  }
  c.gravity = Gravity::onSlope(c.gravity_m_s2, c.slope_deg);

  if (has_particles) {
    const json& list = scene.at("particles");
    c.particles.reserve(list.size());
    double r_max = 0.0;
    ShapeCache shapes;
    for (std::size_t k = 0; k < list.size(); ++k) {
      const std::string path = "$.particles[" + std::to_string(k) + "]";
      const json& p = list[k];
      ParticleInit pi;
      pi.material = mats.resolve(p, "material", path);
      pi.position_m = vec3(p.at("position_m"));
      if (p.contains("velocity_m_s")) pi.velocity_m_s = vec3(p.at("velocity_m_s"));
      if (p.contains("angular_velocity_rad_s")) pi.angular_velocity_rad_s = vec3(p.at("angular_velocity_rad_s"));
      const ShapeInput shape = parseShapeInput(p, path, shapes);
      const double rho = c.materials[static_cast<std::size_t>(pi.material)].density_kg_m3;
      double size_r = 0.0, lowest = 0.0;  // equal-volume radius; lowest point below the centre
      if (shape.polyhedron) {
        if (p.contains("radius_m"))
          throw common::InputError(path + ".radius_m", "only for a sphere (a " + shape.type + " has its own size)");
        pi.polyhedron = shape.polyhedron;
        pi.orientation = shape.orientation;
        pi.radius_m = shape.polyhedron->boundingRadius_m();
        pi.mass_kg = rho * shape.polyhedron->volume_m3();
        size_r = shape.polyhedron->equivalentRadius_m();
        lowest = -lowestVertexZ_m(*shape.polyhedron, shape.orientation);
      } else {
        if (!p.contains("radius_m")) throw common::InputError(path + ".radius_m", "required for a sphere");
        pi.radius_m = p.at("radius_m").get<double>();
        pi.mass_kg = rho * 4.0 / 3.0 * std::numbers::pi * pi.radius_m * pi.radius_m * pi.radius_m;
        size_r = lowest = pi.radius_m;
      }
      pi.breakable = p.value("breakable", sceneDefault<bool>("/properties/particles/items/properties/breakable"));
      if (c.has_ground) {
        const double pen = c.ground_z_m - (pi.position_m.z() - lowest);
        if (pen > c.numerics.max_overlap_fraction * size_r) {
          throw common::InputError(path + ".position_m",
                                   "particle starts " + std::to_string(pen) + " m inside the ground (at most " +
                                       std::to_string(c.numerics.max_overlap_fraction) + " of its radius allowed)");
        }
      }
      // The reference of breakage.d_min_fraction: the largest particle that can break (a
      // drop-weight ball is not one).
      if (pi.breakable) r_max = std::max(r_max, size_r);
      c.particles.push_back(pi);
    }
    c.initial_block_diameter_m = 2.0 * r_max;
    if (!c.numerics.end_time_s && !c.numerics.max_steps) {
      throw common::InputError("$.numerics", "a particles scene needs `end_time_s` or `max_steps`");
    }
  } else {
    setUpRockfall(scene, c);
  }

  // A fixed step with a long end time could ask for 10^14 steps: refuse it rather than run for days.
  constexpr double kMaxImpliedSteps = 1e9;  // the schema's own max_steps ceiling
  if (c.numerics.dt_s && c.numerics.end_time_s && !c.numerics.max_steps &&
      *c.numerics.end_time_s / *c.numerics.dt_s > kMaxImpliedSteps) {
    throw common::InputError("$.numerics.end_time_s", "end_time_s / dt_s asks for " +
                                                          std::to_string(*c.numerics.end_time_s / *c.numerics.dt_s) +
                                                          " steps (at most 1e9 allowed; set max_steps to cap a run)");
  }

  const json output = scene.value("output", json::object());
  c.output_particles = output.value("particles", !c.rockfall);
  if (output.contains("snapshots")) {
    SnapshotConfig s;
    s.path = output.at("snapshots").at("path").get<std::string>();
    s.every_s = output.at("snapshots").value("every_s", 0.0);
    c.snapshots = s;
  }
  if (scene.contains("breakage")) c.breakage = scene.at("breakage");
  return c;
}

}  // namespace rocksweep::engine
