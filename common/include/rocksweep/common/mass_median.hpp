#pragma once
// The passing sizes of a fragment list (d50 and any other fraction), defined once for the engine's
// result and for the results module (issue 24: the charts had interpolated between pieces).
#include <functional>
#include <vector>

namespace rocksweep::common {

struct Piece {
  double diameter_m = 0.0;  // equivalent-sphere diameter
  double mass_kg = 0.0;
};

// The size at which the cumulative mass of a product first reaches `fraction` of its total: fines
// (mass below d_min, finer than every piece) count first, then the pieces from the smallest up. When
// a piece carries the cumulative mass across the fraction, the answer is that piece's size (the
// step CDF of a finite fragment list jumps there: the piece that holds the median mass is the
// median). When the fines alone reach it, the answer lies inside the fines' own curve:
// `fines_size_at(fraction_of_fines)` gives the size at which that fraction of the fines' mass passes
// (the engine's progeny curves, or the stored psd below d_min). An unbroken block gives its own
// size. Requires a positive total mass and 0 < fraction <= 1; pieces may come in any order.
double sizeAtPassing(std::vector<Piece> pieces, double fines_mass_kg, double fraction,
                     const std::function<double(double fraction_of_fines)>& fines_size_at);

}  // namespace rocksweep::common
