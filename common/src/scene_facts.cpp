#include <rocksweep/common/embedded_schemas.hpp>
#include <rocksweep/common/scene_facts.hpp>

#include <cmath>
#include <numbers>

namespace rocksweep::common {

double equivalentDiameter_m(double volume_m3) { return std::cbrt(6.0 * volume_m3 / std::numbers::pi); }
double equivalentDiameter_m(double mass_kg, double density_kg_m3) {
  return std::cbrt(6.0 * mass_kg / (std::numbers::pi * density_kg_m3));
}

double sphereVolume_m3(double diameter_m) { return std::numbers::pi / 6.0 * diameter_m * diameter_m * diameter_m; }

double defaultGravity_m_s2() {
  static const double g = schemaDefault("scene", "/properties/gravity_m_s2").get<double>();
  return g;
}

std::optional<double> blockDiameter_m(const nlohmann::json& scene) {
  if (!scene.is_object()) return std::nullopt;
  const auto b = scene.find("block");
  if (b == scene.end() || !b->is_object()) return std::nullopt;
  if (const auto d = b->find("diameter_m"); d != b->end() && d->is_number()) return d->get<double>();
  if (const auto v = b->find("volume_m3"); v != b->end() && v->is_number()) return equivalentDiameter_m(v->get<double>());
  return std::nullopt;
}

}  // namespace rocksweep::common
