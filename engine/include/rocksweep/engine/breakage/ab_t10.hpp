#pragma once
// Ab-T10 breakage rule (Vogel & Peukert 2004, Shi & Kojovic 2007; Rocky "instantaneous breakage"):
// size-scaled threshold, breakage probability and fineness t10 (docs/MODEL.md §3).

namespace rocksweep::engine::breakage {

// Material parameters of the rule (paper Table 2 for the lab limestone:
// d_ref 5 mm, E_min,ref 100 J/kg, S 0.002 kg/J, A 47.5 %).
struct AbT10Params {
  double d_ref_m = 0.005;           // reference size (> 0)
  double e_min_ref_J_kg = 100.0;    // minimum specific energy at d_ref (>= 0)
  double selection_S_kg_J = 0.002;  // selection-function coefficient S (> 0)
  double t10_max_pct = 47.5;        // A: t10 at P = 1, percent in (0, 100]
};

// E_min(d) = E_min,ref * d_ref / d  [J/kg]; d > 0.
double minSpecificEnergy(const AbT10Params& p, double diameter_m);

// P = 1 - exp[-S (d/d_ref)(E - E_min(d))] for E > E_min(d), else 0. In [0, 1).
double breakageProbability(const AbT10Params& p, double diameter_m, double specific_energy_J_kg);

// t10 = A * P  [percent].
double t10Percent(const AbT10Params& p, double breakage_probability);

// Cumulative specific energy of one particle with Rocky's reset rule (§1.2, our reading):
// each step, with e_c the particle's current specific contact energy (loading work of its
// contacts per unit mass), if e_c > max(e_min, e_max) then
//   e_cum += e_c - max(e_c_prev, e_max, e_min) and e_max = e_c;
// if e_c < e_min then e_max = 0 (the particle was unloaded; the next loading counts afresh).
// So e_cum is the excess over e_min summed over loading episodes, sum_k (E_k - E_min) (Vogel &
// Peukert's k (E - E_min)); the probability after them is breakageProbability(d, e_cum + E_min(d)).
// Invariant: e_cum never decreases.
struct CumulativeEnergy {
  double e_cum_J_kg = 0.0;
  double e_max_J_kg = 0.0;
  double e_prev_J_kg = 0.0;

  void update(double e_c_J_kg, double e_min_J_kg);
};

}  // namespace rocksweep::engine::breakage
