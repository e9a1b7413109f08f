// Rockfall scene set-up (issue 4): the block starts at first contact with the ground (or bed)
// with the free-fall speed sqrt(2 g H): the ballistic flight is not integrated.
#include <rocksweep/common/input_error.hpp>
#include <rocksweep/engine/scene_config.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "shape_input.hpp"

namespace rocksweep::engine {

namespace {
constexpr std::size_t kMaxBedGrains = 200000;
constexpr double kMaxRockfallTime_s = 120.0;

double sphereMass(double rho, double r) { return rho * 4.0 / 3.0 * std::numbers::pi * r * r * r; }
}  // namespace

void setUpRockfall(const nlohmann::json& scene, SceneConfig& c) {
  const auto& block = scene.at("block");
  if (!c.has_ground) throw common::InputError("$.ground.type", "a rockfall scene needs the ground plane");
  if (!(c.gravity_m_s2 > 0.0)) throw common::InputError("$.gravity_m_s2", "a rockfall scene needs gravity > 0");
  // The block material (the parser already checked the name exists, or that only one is defined).
  int block_material = 0;
  if (block.contains("material")) {
    const auto name = block.at("material").get<std::string>();
    for (std::size_t i = 0; i < c.materials.size(); ++i) {
      if (c.materials[i].name == name) block_material = static_cast<int>(i);
    }
  }
  const Material& rock = c.materials[static_cast<std::size_t>(block_material)];

  RockfallInfo& info = c.rockfall_info;
  ShapeCache shapes;
  ShapeInput shape = parseShapeInput(block, "$.block", shapes);
  if (block.contains("diameter_m")) {
    info.block_diameter_m = block.at("diameter_m").get<double>();
  } else if (block.contains("volume_m3")) {
    const double vol = block.at("volume_m3").get<double>();
    info.block_diameter_m = common::equivalentDiameter_m(vol);
  } else if (shape.polyhedron) {
    info.block_diameter_m = 2.0 * shape.polyhedron->equivalentRadius_m();
  } else {
    throw common::InputError("$.block", "a sphere needs `diameter_m` or `volume_m3`");
  }
  double rb = 0.5 * info.block_diameter_m;
  info.block_volume_m3 = 4.0 / 3.0 * std::numbers::pi * rb * rb * rb;
  if (shape.polyhedron) {
    // The shape scaled to the given size (its equal-volume diameter), or as it is.
    const double scale = info.block_diameter_m / (2.0 * shape.polyhedron->equivalentRadius_m());
    if (std::abs(scale - 1.0) > 1e-15)
      shape.polyhedron = std::make_shared<const shape::ConvexPolyhedron>(shape.polyhedron->scaled(scale));
    info.block_volume_m3 = shape.polyhedron->volume_m3();
    info.block_shape = shape.type;
  }
  info.block_mass_kg = rock.density_kg_m3 * info.block_volume_m3;
  info.drop_height_m = scene.at("drop_height_m").get<double>();
  info.impact_speed_m_s = std::sqrt(2.0 * c.gravity_m_s2 * info.drop_height_m);
  info.impact_angle_deg = block.value("impact_angle_deg", sceneDefault<double>("/properties/block/properties/impact_angle_deg"));
  c.initial_block_diameter_m = info.block_diameter_m;

  double contact_z = c.ground_z_m;
  const auto& ground = scene.value("ground", nlohmann::json::object());
  if (ground.contains("bed")) {
    const auto& bed = ground.at("bed");
    const double dg = bed.at("grain_diameter_m").get<double>();
    const double thickness = bed.at("thickness_m").get<double>();
    const double half_width =
        bed.value("extent_factor", sceneDefault<double>("/properties/ground/properties/bed/properties/extent_factor")) *
        info.block_diameter_m;
    int bed_material = block_material;
    if (bed.contains("material")) {
      const auto name = bed.at("material").get<std::string>();
      bed_material = -1;
      for (std::size_t i = 0; i < c.materials.size(); ++i) {
        if (c.materials[i].name == name) bed_material = static_cast<int>(i);
      }
      if (bed_material < 0) throw common::InputError("$.ground.bed.material", "unknown material \"" + name + "\"");
    }
    if (thickness < dg) throw common::InputError("$.ground.bed.thickness_m", "must be at least one grain diameter");
    // Square layers stacked in the hollows of the layer below (FCC-like, layer pitch d/sqrt 2):
    // touching grains, stable under gravity, no initial overlap.
    const double pitch = dg / std::numbers::sqrt2;
    const int layers = 1 + static_cast<int>(std::floor((thickness - dg) / pitch + 1e-9));
    const int per_side = 2 * static_cast<int>(std::floor(half_width / dg)) + 1;
    const double n_est = static_cast<double>(layers) * per_side * per_side;
    if (n_est > static_cast<double>(kMaxBedGrains)) {
      throw common::InputError("$.ground.bed.grain_diameter_m",
                               "bed would hold " + std::to_string(static_cast<long long>(n_est)) + " grains (at most " +
                                   std::to_string(kMaxBedGrains) +
                                   "): use larger grains, a thinner bed or a smaller extent_factor");
    }
    const double rg = 0.5 * dg;
    const int top = layers - 1;
    for (int k = 0; k < layers; ++k) {
      // Offsets chosen so that a top-layer grain sits right under the block's centre.
      const double shift = ((k - top) % 2 != 0) ? 0.5 * dg : 0.0;
      const double z = c.ground_z_m + rg + k * pitch;
      for (int iy = 0; iy < per_side; ++iy) {
        for (int ix = 0; ix < per_side; ++ix) {
          const double x = (ix - per_side / 2) * dg + shift;
          const double y = (iy - per_side / 2) * dg + shift;
          if (std::abs(x) > half_width || std::abs(y) > half_width) continue;
          ParticleInit g;
          g.position_m = Vec3(x, y, z);
          g.radius_m = rg;
          g.mass_kg = sphereMass(c.materials[static_cast<std::size_t>(bed_material)].density_kg_m3, rg);
          g.material = bed_material;
          g.breakable = false;  // the bed is ground, not part of the falling block's fragments
          c.particles.push_back(g);
        }
      }
    }
    info.bed_grains = c.particles.size();
    contact_z = c.ground_z_m + rg + top * pitch + rg;
  }
  info.bed_top_z_m = contact_z;

  const double theta = info.impact_angle_deg * std::numbers::pi / 180.0;
  ParticleInit b;
  if (shape.polyhedron) {
    b.polyhedron = shape.polyhedron;
    b.orientation = shape.orientation;
    rb = -lowestVertexZ_m(*shape.polyhedron, shape.orientation);  // the lowest vertex touches
  }
  b.position_m = Vec3(0.0, 0.0, contact_z + rb);  // touching: gap 0
  b.velocity_m_s = info.impact_speed_m_s * Vec3(std::sin(theta), 0.0, -std::cos(theta));
  if (c.gravity.tilted()) {
    // The angle is from the slope's normal (the frame's z); the travel along the surface turns by
    // the azimuth from downslope (+x) about the normal (docs/MODEL.md §8, Slope).
    const double phi = c.slope_azimuth_deg * std::numbers::pi / 180.0;
    b.velocity_m_s =
        info.impact_speed_m_s * Vec3(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), -std::cos(theta));
  }
  if (block.contains("angular_velocity_rad_s")) {
    const auto& w = block.at("angular_velocity_rad_s");
    b.angular_velocity_rad_s = Vec3(w[0].get<double>(), w[1].get<double>(), w[2].get<double>());
  }
  b.radius_m = shape.polyhedron ? shape.polyhedron->boundingRadius_m() : rb;
  b.mass_kg = info.block_mass_kg;
  b.material = block_material;
  b.generation = 0;
  b.breakable = true;
  // The block goes first: index 0 until breakage replaces it.
  c.particles.insert(c.particles.begin(), b);

  if (!c.numerics.end_time_s && !c.numerics.max_steps) {
    // The stop rules end a rockfall run (nothing can break any more, or all at rest); this cap
    // only bounds it: twice the flight time of a ball bouncing from the impact speed with the
    // block-ground restitution e, 2 * 2 e v / (g (1 - e)), plus 1 s, at most 120 s (docs/MODEL.md §8).
    const double e = std::min(c.pairs.at(block_material, c.ground_material).restitution, 0.999);
    // On a slope the bounces are set by the normal gravity g cos(theta) (flat: g).
    const double flights = 2.0 * e * info.impact_speed_m_s / (c.gravity.normal_m_s2() * (1.0 - e));
    c.numerics.end_time_s = std::min(kMaxRockfallTime_s, 2.0 * flights + 1.0);
    c.rockfall_time_cap = true;
  }
  c.rest_speed_m_s = 1e-3 * info.impact_speed_m_s;
}

}  // namespace rocksweep::engine
