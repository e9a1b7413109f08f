#pragma once
// Facts about scenes that several modules need, each defined once here.
#include <optional>

#include <nlohmann/json.hpp>

namespace rocksweep::common {

// Equivalent-sphere diameter of a volume, d = (6 V / pi)^(1/3) (the PSD size of every fragment
// and of a block given by volume_m3).
double equivalentDiameter_m(double volume_m3);
// The same of a mass at a density, (6 m / (pi rho))^(1/3).
double equivalentDiameter_m(double mass_kg, double density_kg_m3);

// Volume of a sphere of diameter d, pi d^3 / 6.
double sphereVolume_m3(double diameter_m);

// Gravity of a scene without `gravity_m_s2`: the scene schema's default.
double defaultGravity_m_s2();

// Initial block size of a rockfall scene: block.diameter_m, or the equivalent diameter of
// block.volume_m3; nullopt when the scene has no block (or neither key is a number).
std::optional<double> blockDiameter_m(const nlohmann::json& scene);

}  // namespace rocksweep::common
