#pragma once
// Fitted block-size distributions of one job's fragments, the forms rockfall trajectory codes take:
// the number–volume power law of a rockfall block size distribution (RBSD; Ruiz-Carulla &
// Corominas fit the cumulative number of blocks against volume with a power law) and Rosin–Rammler
// on the mass passing. Both are fitted to the simulated fragments only (at and above d_min), by
// least squares on their linearised forms; results/README.md ("Fragments export") gives the details.
#include <cstddef>
#include <vector>

namespace rocksweep::results {

// N(>= V) = coefficient * (V / 1 m^3)^(-exponent): the number of fragments of volume V or more.
// coefficient is a count (dimensionless, the N at V = 1 m^3), exponent is dimensionless.
struct PowerLawFit {
  bool ok = false;  // false with fewer than 3 distinct fragment volumes
  double coefficient = 0.0;
  double exponent = 0.0;
  double r_squared = 0.0;  // of ln N against ln V
  std::size_t n_points = 0;
  double volume_min_m3 = 0.0;  // the fitted range
  double volume_max_m3 = 0.0;
};

// F(d) = 1 - exp(-(d / size_m)^uniformity): mass fraction passing size d (fines included in F).
struct RosinRammlerFit {
  bool ok = false;          // false with fewer than 2 points strictly between F = 0 and F = 1
  double size_m = 0.0;      // d at F = 1 - 1/e (63.2 % passing)
  double uniformity = 0.0;  // dimensionless
  double r_squared = 0.0;   // of ln(-ln(1 - F)) against ln d
  std::size_t n_points = 0;
};

struct FragmentFits {
  PowerLawFit number_volume;
  RosinRammlerFit mass;
};

// Fits one job's fragment list: volumes (m^3, for the power law), equivalent diameters (m) and
// masses (kg), plus the fines mass below d_min_m (0: no fines point). The power law uses every
// fragment (N(>= V_k) = rank of V_k among the volumes, largest first); Rosin–Rammler the mass CDF
// at every distinct diameter (where F < 1) and, with fines, at d_min (F = fines fraction).
FragmentFits fitFragments(const std::vector<double>& volumes_m3, const std::vector<double>& diameters_m,
                          const std::vector<double>& masses_kg, double fines_mass_kg, double d_min_m);

// Least-squares line y = intercept + slope x with its r^2 (x, y of equal length >= 2).
struct LineFit {
  double intercept = 0.0, slope = 0.0, r_squared = 0.0;
};
LineFit fitLine(const std::vector<double>& x, const std::vector<double>& y);

// The line with the 95 % Student-t intervals (n - 2 degrees of freedom) of its intercept and slope
// from the residual variance, and the fitted x range (the trajectory export's laws). Needs three
// points or more with two distinct x (else throws std::invalid_argument).
struct LineFitIntervals {
  LineFit line;
  std::size_t n = 0;
  double intercept_low = 0.0, intercept_high = 0.0, slope_low = 0.0, slope_high = 0.0;
  double x_min = 0.0, x_max = 0.0;
};
LineFitIntervals fitLineWithIntervals(const std::vector<double>& x, const std::vector<double>& y);

}  // namespace rocksweep::results
