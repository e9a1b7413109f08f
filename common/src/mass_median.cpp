#include <rocksweep/common/mass_median.hpp>

#include <algorithm>
#include <stdexcept>

namespace rocksweep::common {

double sizeAtPassing(std::vector<Piece> pieces, double fines_mass_kg, double fraction,
                     const std::function<double(double)>& fines_size_at) {
  if (!(fraction > 0.0 && fraction <= 1.0)) throw std::invalid_argument("passing fraction outside (0, 1]");
  double total = std::max(0.0, fines_mass_kg);
  for (const Piece& p : pieces) total += p.mass_kg;
  if (!(total > 0.0)) throw std::invalid_argument("passing size of a product with no mass");
  const double target = fraction * total;
  if (fines_mass_kg > 0.0 && fines_mass_kg >= target) return fines_size_at(target / fines_mass_kg);
  std::sort(pieces.begin(), pieces.end(), [](const Piece& a, const Piece& b) { return a.diameter_m < b.diameter_m; });
  double cumulative = std::max(0.0, fines_mass_kg);
  // Relative slack so that a fraction reached exactly (1.0, or two equal halves) is met despite
  // the order in which the masses were summed.
  const double slack = 1e-12 * total;
  for (const Piece& p : pieces) {
    cumulative += p.mass_kg;
    if (cumulative + slack >= target) return p.diameter_m;
  }
  return pieces.empty() ? fines_size_at(1.0) : pieces.back().diameter_m;
}

}  // namespace rocksweep::common
