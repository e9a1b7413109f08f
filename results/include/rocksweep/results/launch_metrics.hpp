#pragma once
// One job's fragment launch and shape numbers, read from its result (the engine's `launch` block and
// fragments[] launch/shape keys, schemas/result.schema.json; issue 29): the per-job metrics the
// store, the HDF5 export and the exports show.
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

namespace rocksweep::results {

// The summaryMetrics keys of the launch block, in the store's column order (sweep/STORE.md):
// launch_speed_ratio_mean / _median / _p90 / _max, launch_angle_from_normal_mean_deg,
// launch_cone_half_angle_90_deg, launch_first_impact_mass_fraction (first impact); the same
// mean and cone over all fragments (launch_all_*); max_fragment_speed_m_s and _ratio; the first
// impact's energy fractions launch_fracture_fraction, launch_fragments_kinetic_fraction,
// launch_dissipated_fraction.
const std::vector<std::string>& launchMetricKeys();

// The keys above that the result has (none without a `launch` block: a job that did not break).
nlohmann::json launchMetrics(const nlohmann::json& result);

// One fragment as the exports list it: launch (NaN where the result has none) and shape.
struct FragmentRecord {
  double mass_kg = 0.0, volume_m3 = 0.0, diameter_m = 0.0;
  int generation = -1;                     // -1: the result has no generation key
  std::string shape;                       // "sphere", "polyhedron" or "" (not written)
  double a_m = 0.0, b_m = 0.0, c_m = 0.0;  // principal dimensions (polyhedra; 0 otherwise)
  bool has_launch = false, free = false, first_impact = false;
  double vx_m_s = 0.0, vy_m_s = 0.0, vz_m_s = 0.0, speed_m_s = 0.0, speed_ratio = 0.0, angle_deg = 0.0, azimuth_deg = 0.0;
};
// Every fragments[] entry of a result, in its order (NaN for a null angle or azimuth).
std::vector<FragmentRecord> fragmentRecords(const nlohmann::json& result);

}  // namespace rocksweep::results
