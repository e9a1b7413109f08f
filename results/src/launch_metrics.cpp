#include <rocksweep/results/launch_metrics.hpp>

#include <cmath>
#include <limits>

namespace rocksweep::results {
namespace {

double numberAt(const nlohmann::json& j, const nlohmann::json::json_pointer& p) {
  return j.contains(p) && j.at(p).is_number() ? j.at(p).get<double>() : std::numeric_limits<double>::quiet_NaN();
}

// (metric key, pointer into the result's `launch` block)
const std::vector<std::pair<std::string, std::string>>& sources() {
  static const std::vector<std::pair<std::string, std::string>> s = {
      {"launch_speed_ratio_mean", "/first_impact/speed_ratio/mean"},
      {"launch_speed_ratio_median", "/first_impact/speed_ratio/median"},
      {"launch_speed_ratio_p90", "/first_impact/speed_ratio/p90"},
      {"launch_speed_ratio_max", "/first_impact/speed_ratio/max"},
      {"launch_angle_from_normal_mean_deg", "/first_impact/angle_from_normal_deg/mean"},
      {"launch_cone_half_angle_90_deg", "/first_impact/cone_half_angle_90_deg"},
      {"launch_first_impact_mass_fraction", "/first_impact/mass_fraction_of_block"},
      {"launch_all_speed_ratio_mean", "/all/speed_ratio/mean"},
      {"launch_all_cone_half_angle_90_deg", "/all/cone_half_angle_90_deg"},
      {"max_fragment_speed_m_s", "/max_fragment_speed_m_s"},
      {"max_fragment_speed_ratio", "/max_fragment_speed_ratio"},
      {"launch_fracture_fraction", "/first_impact/energy_split/fractions/fracture"},
      {"launch_fragments_kinetic_fraction", "/first_impact/energy_split/fractions/fragments_launch_kinetic"},
      {"launch_dissipated_fraction", "/first_impact/energy_split/fractions/dissipated"}};
  return s;
}

}  // namespace

const std::vector<std::string>& launchMetricKeys() {
  static const std::vector<std::string> keys = [] {
    std::vector<std::string> k;
    for (const auto& [key, pointer] : sources()) k.push_back(key);
    return k;
  }();
  return keys;
}

nlohmann::json launchMetrics(const nlohmann::json& result) {
  nlohmann::json m = nlohmann::json::object();
  if (!result.contains("launch") || !result.at("launch").is_object()) return m;
  const nlohmann::json& l = result.at("launch");
  for (const auto& [key, pointer] : sources())
    if (const double v = numberAt(l, nlohmann::json::json_pointer(pointer)); std::isfinite(v)) m[key] = v;
  return m;
}

std::vector<FragmentRecord> fragmentRecords(const nlohmann::json& result) {
  std::vector<FragmentRecord> out;
  if (!result.contains("fragments") || !result.at("fragments").is_array()) return out;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const auto num = [&](const nlohmann::json& f, const char* k) {
    return f.contains(k) && f.at(k).is_number() ? f.at(k).get<double>() : nan;
  };
  for (const nlohmann::json& f : result.at("fragments")) {
    FragmentRecord r;
    r.mass_kg = num(f, "mass_kg");
    r.volume_m3 = num(f, "volume_m3");
    r.diameter_m = num(f, "diameter_m");
    r.generation = f.contains("generation") ? f.at("generation").get<int>() : -1;
    r.shape = f.value("shape", std::string());
    if (f.contains("principal_dimensions_m")) {
      const auto& d = f.at("principal_dimensions_m");
      r.a_m = d.at(0).get<double>(), r.b_m = d.at(1).get<double>(), r.c_m = d.at(2).get<double>();
    }
    if (f.contains("launch_velocity_m_s")) {
      r.has_launch = true;
      const auto& v = f.at("launch_velocity_m_s");
      r.vx_m_s = v.at(0).get<double>(), r.vy_m_s = v.at(1).get<double>(), r.vz_m_s = v.at(2).get<double>();
      r.speed_m_s = num(f, "launch_speed_m_s");
      r.speed_ratio = num(f, "launch_speed_ratio");
      r.angle_deg = num(f, "launch_angle_from_normal_deg");
      r.azimuth_deg = num(f, "launch_azimuth_deg");
      r.free = f.value("launch_free", false);
      r.first_impact = f.value("first_impact", false);
    }
    out.push_back(std::move(r));
  }
  return out;
}

}  // namespace rocksweep::results
