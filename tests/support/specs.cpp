#include "support/specs.hpp"

#include <nlohmann/json.hpp>

namespace rocksweep::testing {

std::string twoSphereSpec(const std::string& name, const TwoSphereGrid& g) {
  using nlohmann::json;
  json velocities = json::array(), radii = json::array();
  for (int i = 0; i < g.velocities; ++i) velocities.push_back({0.5 + 0.25 * i, 0, 0});
  for (int i = 0; i < g.radii; ++i) radii.push_back(0.01 + 0.002 * i);
  json parameters = json::array({{{"path", "particles[0].velocity_m_s"}, {"values", velocities}}});
  if (g.radii > 1) parameters.push_back({{"path", "particles[1].radius_m"}, {"values", radii}});
  const json spec = {
      {"name", name},
      {"base_scene",
       {{"materials",
         {{"rock", {{"youngs_modulus_Pa", 1e9}, {"poisson_ratio", 0.25}, {"density_kg_m3", 2600}, {"restitution", 0.9}}}}},
        {"ground", {{"type", "none"}}},
        {"gravity_m_s2", 0},
        {"particles", json::array({{{"position_m", {0, 0, 0}}, {"radius_m", 0.01}, {"velocity_m_s", {1, 0, 0}}},
                                   {{"position_m", {0.03, 0, 0}}, {"radius_m", 0.01}, {"velocity_m_s", {-1, 0, 0}}}})},
        {"numerics", {{"end_time_s", g.end_time_s}, {"dt_s", 1e-6}, {"energy_tolerance", 0.5}, {"ballistic_flight", false}}}}},
      {"parameters", parameters},
      {"replicates", g.replicates}};
  return spec.dump(2);
}

}  // namespace rocksweep::testing
