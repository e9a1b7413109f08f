#pragma once
#include <cstddef>
#include <string>

#include <rocksweep/results/psd.hpp>

namespace rocksweep::results {

// The ultimate gradation F_u of Einav's relative breakage (paper eq. 4), as a function of
// x = d / d_i. Two choices:
//
// kPaperBand (default) — the paper's §3.2 reading: "the ultimate curve F_u is considered as
//   those fragments that are within the range 5-15 % of the initial size". F_u puts all of the
//   block's mass in fragments between band_lower·d_i and band_upper·d_i, spread uniformly in
//   ln d: F_u = 0 below band_lower, rises linearly in ln d to 1 at band_upper, and is 1 above.
//   The integration runs over [d_m, d_M] = [band_lower·d_i, d_i]. band_lower == band_upper
//   gives a vertical F_u (every fragment exactly at the minimum size).
//   Closed form: B_p = ln(1/band_upper) + ln(band_upper/band_lower)/2 (2.4464 for 5-15 %).
//
// kFractal — Einav (2007): F_u = x^(3 - alpha), alpha the fractal dimension (2.5 default,
//   2.6 in pacMan), integrated over [fractal_lower·d_i, d_i].
//   Closed form: B_p = (1 - r^(3-alpha)) / (3 - alpha), r = fractal_lower.
//
// Invariants: 0 < band_lower <= band_upper < 1; 0 < fractal_lower < 1; 0 < alpha < 3.
struct UltimateCurve {
  enum class Kind { kPaperBand, kFractal };
  Kind kind = Kind::kPaperBand;
  double band_lower_fraction = 0.05;
  double band_upper_fraction = 0.15;
  double fractal_dimension = 2.5;
  double fractal_lower_fraction = 0.05;

  // Throws std::invalid_argument when an invariant above is broken.
  void validate() const;
  // d_m / d_i, the lower integration limit.
  double lowerLimitFraction() const;
  // F_u at x = d / d_i (x > 0); 1 for x >= 1.
  double passing(double size_ratio) const;
  // One line for reports and chart metadata, e.g. "paper band: all mass in 0.05-0.15 d_i ...".
  std::string describe() const;
};

// The three integrals of eq. 4 (dimensionless; integrals in ln d).
struct BreakageIntegrals {
  double breakage = 0.0;            // B   = integral of (F - F_0) over [d_m, d_M]
  double breakage_potential = 0.0;  // B_p = integral of (F_u - F_0) over [d_m, d_M]
  double relative_breakage = 0.0;   // B_r = B / B_p
};

// Einav relative breakage of `current` for a block of initial size d_i (F_0 a vertical line at
// d_i, d_M = d_i, so F_0 = 0 inside the integration range). Trapezoid rule in ln d on a grid of
// `n_steps` log-spaced intervals, refined with the curve's own breakpoints (both sides of each
// step) so step and log-linear PSDs integrate exactly. F and F_u are clipped to [0, 1]; mass
// finer than d_m counts as passing d_m. B_r is 0 for an unbroken block and 1 when F = F_u; it
// can exceed 1 slightly only if a PSD is finer than the ultimate curve itself.
BreakageIntegrals relativeBreakage(const PsdCurve& current, double initial_size_m, const UltimateCurve& ultimate,
                                   std::size_t n_steps = 2000);

}  // namespace rocksweep::results
