#include <rocksweep/engine/breakage/ab_t10.hpp>

#include <algorithm>
#include <cmath>

namespace rocksweep::engine::breakage {

double minSpecificEnergy(const AbT10Params& p, double diameter_m) { return p.e_min_ref_J_kg * p.d_ref_m / diameter_m; }

double breakageProbability(const AbT10Params& p, double diameter_m, double specific_energy_J_kg) {
  const double excess = specific_energy_J_kg - minSpecificEnergy(p, diameter_m);
  if (!(excess > 0.0)) return 0.0;
  // -expm1 keeps precision when the exponent is tiny (energies just above the threshold).
  return -std::expm1(-p.selection_S_kg_J * (diameter_m / p.d_ref_m) * excess);
}

double t10Percent(const AbT10Params& p, double breakage_probability) {
  return p.t10_max_pct * std::clamp(breakage_probability, 0.0, 1.0);
}

void CumulativeEnergy::update(double e_c_J_kg, double e_min_J_kg) {
  if (e_c_J_kg > std::max(e_min_J_kg, e_max_J_kg)) {
    e_cum_J_kg += std::max(0.0, e_c_J_kg - std::max({e_prev_J_kg, e_max_J_kg, e_min_J_kg}));
    e_max_J_kg = e_c_J_kg;
  }
  if (e_c_J_kg < e_min_J_kg) e_max_J_kg = 0.0;
  e_prev_J_kg = e_c_J_kg;
}

}  // namespace rocksweep::engine::breakage
