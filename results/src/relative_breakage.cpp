#include <rocksweep/results/relative_breakage.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace rocksweep::results {

void UltimateCurve::validate() const {
  if (kind == Kind::kPaperBand) {
    if (!(band_lower_fraction > 0.0 && band_lower_fraction <= band_upper_fraction && band_upper_fraction < 1.0)) {
      throw std::invalid_argument("ultimate band needs 0 < lower <= upper < 1 (fractions of d_i)");
    }
  } else {
    if (!(fractal_lower_fraction > 0.0 && fractal_lower_fraction < 1.0)) {
      throw std::invalid_argument("fractal lower limit d_m/d_i must lie in (0, 1)");
    }
    if (!(fractal_dimension > 0.0 && fractal_dimension < 3.0)) {
      throw std::invalid_argument("fractal dimension alpha must lie in (0, 3)");
    }
  }
}

double UltimateCurve::lowerLimitFraction() const {
  return kind == Kind::kPaperBand ? band_lower_fraction : fractal_lower_fraction;
}

double UltimateCurve::passing(double x) const {
  if (x >= 1.0) return 1.0;
  if (kind == Kind::kFractal) return std::clamp(std::pow(x, 3.0 - fractal_dimension), 0.0, 1.0);
  if (x >= band_upper_fraction) return 1.0;
  if (x < band_lower_fraction) return 0.0;
  if (band_upper_fraction == band_lower_fraction) return 1.0;
  return std::log(x / band_lower_fraction) / std::log(band_upper_fraction / band_lower_fraction);
}

std::string UltimateCurve::describe() const {
  std::ostringstream s;
  if (kind == Kind::kPaperBand) {
    s << "paper band: F_u holds all mass between " << band_lower_fraction << " and " << band_upper_fraction
      << " d_i (uniform in ln d); integration over [" << band_lower_fraction << " d_i, d_i]";
  } else {
    s << "fractal: F_u = (d/d_i)^(3-" << fractal_dimension << "); integration over [" << fractal_lower_fraction << " d_i, d_i]";
  }
  return s.str();
}

BreakageIntegrals relativeBreakage(const PsdCurve& current, double initial_size_m, const UltimateCurve& ultimate,
                                   std::size_t n_steps) {
  ultimate.validate();
  if (!(initial_size_m > 0.0)) throw std::invalid_argument("initial size must be > 0");
  const double d_m = ultimate.lowerLimitFraction() * initial_size_m;
  const double d_M = initial_size_m;

  // Nodes: the log grid, the band corners of F_u, and each PSD breakpoint, so that between two
  // nodes F is constant (a step) or linear in ln d: the midpoint rule is then exact for F (a jump
  // sits on a node and costs nothing; an unbroken block's B is exactly 0) and the trapezoid for F_u.
  std::vector<double> nodes = logSpacedSizes(d_m, d_M, std::max<std::size_t>(n_steps, 1) + 1);
  const auto grid_end = static_cast<std::ptrdiff_t>(nodes.size());
  if (ultimate.kind == UltimateCurve::Kind::kPaperBand) {
    nodes.push_back(ultimate.band_upper_fraction * initial_size_m);
  }
  for (const double s : current.sizes_m()) {
    if (s > d_m && s < d_M) nodes.push_back(s);
  }
  // The grid is sorted already: sort the few extra nodes and merge (a full sort of the ~2000
  // nodes was 30 % of the store writer's time per job, bench/sweep_overhead.md).
  std::sort(nodes.begin() + grid_end, nodes.end());
  std::inplace_merge(nodes.begin(), nodes.begin() + grid_end, nodes.end());
  nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());

  // F_0 (the vertical line at d_i) is 0 on [d_m, d_M) and adds nothing to either integral.
  auto f_at = [&](double d) { return std::clamp(current.passingAt(d), 0.0, 1.0); };
  auto fu_at = [&](double d) { return ultimate.passing(d / initial_size_m); };

  BreakageIntegrals out;
  for (std::size_t i = 0; i + 1 < nodes.size(); ++i) {
    const double a = nodes[i];
    const double b = nodes[i + 1];
    const double w = 0.5 * std::log(b / a);
    out.breakage += 2.0 * w * f_at(std::sqrt(a * b));
    out.breakage_potential += w * (fu_at(a) + fu_at(b));
  }
  out.relative_breakage = out.breakage / out.breakage_potential;
  return out;
}

}  // namespace rocksweep::results
