#include <rocksweep/engine/breakage/fragment_sizes.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>

#include <rocksweep/engine/breakage/random.hpp>

namespace rocksweep::engine::breakage {
namespace {

constexpr double kClassesPerDecade = 12.0;

// Class edges (size ratios), descending from 1 to x_min, with the t_n knots included so that each
// class lies on one piece of the piecewise curve.
std::vector<double> classEdges(double x_min) {
  std::vector<double> edges;
  const double decades = -std::log10(x_min);
  const auto n = static_cast<std::size_t>(std::max(1.0, std::ceil(decades * kClassesPerDecade)));
  for (std::size_t i = 0; i <= n; ++i)
    edges.push_back(std::pow(10.0, -decades * static_cast<double>(i) / static_cast<double>(n)));
  for (double knot : {2.0, 4.0, 10.0, 25.0, 50.0, 75.0})
    if (1.0 / knot > x_min) edges.push_back(1.0 / knot);
  std::sort(edges.begin(), edges.end(), std::greater<>());
  edges.erase(std::unique(edges.begin(), edges.end(), [](double a, double b) { return std::abs(a - b) <= 1e-12 * a; }),
              edges.end());
  edges.back() = x_min;
  return edges;
}

// Draws a size ratio in [a, c] whose ln has density proportional to exp(k ln x).
double drawPowerLaw(double a, double c, double k, double u) {
  if (c <= a) return a;
  if (std::abs(k) < 1e-12) return a * std::pow(c / a, u);
  const double ak = std::pow(a, k), ck = std::pow(c, k);
  return std::pow(ak + u * (ck - ak), 1.0 / k);
}

}  // namespace

bool canBreak(double diameter_m, double d_min_m) { return diameter_m > std::cbrt(2.0) * d_min_m; }

SampledVolumes sampleFragmentVolumes(const ProgenyCurve& curve, double parent_diameter_m, double d_min_m,
                                     std::size_t max_fragments, std::mt19937_64& rng) {
  const double v_parent = std::numbers::pi / 6.0 * std::pow(parent_diameter_m, 3);
  const double x_min = std::min(1.0, d_min_m / parent_diameter_m);
  SampledVolumes out;
  out.fines_cutoff_ratio = x_min;
  if (x_min >= 1.0) {
    out.fines_volume_m3 = v_parent;
    out.fines_cutoff_ratio = 1.0;
    return out;
  }
  const std::vector<double> edges = classEdges(x_min);
  // Number density per ln x is (dF/dln x) / x^3: exponent -3 on the linear-in-ln-x pieces and
  // m - 3 on the power-law tail below 1/75.
  const double tail_m = curve.tailExponent();
  double pool = 0.0;                    // volume the current class may still spend (negative: borrowed from below)
  const double phase = uniform01(rng);  // acceptance threshold, one per event (see header)
  for (std::size_t b = 0; b + 1 < edges.size(); ++b) {
    const double hi = edges[b], lo = edges[b + 1];
    pool += v_parent * (curve.passing(hi) - curve.passing(lo));
    const double k = (lo < 1.0 / 75.0 * (1.0 - 1e-12)) ? tail_m - 3.0 : -3.0;
    // Simulated mass still available below this class (fines below d_min are never borrowed).
    const double below = v_parent * (curve.passing(lo) - curve.passing(x_min));
    while (pool > 0.0) {
      const double c = std::min(hi, std::cbrt(std::max(0.0, pool + below) / v_parent));
      if (c < lo) break;
      const double x = drawPowerLaw(lo, c, k, uniform01(rng));
      const double v = v_parent * x * x * x;
      // Error diffusion with a random phase: a fragment is made once the pool holds `phase` of
      // its volume; the debt or excess carries on. One phase per event keeps the cumulative mass
      // within one fragment of the curve and unbiased over events, and lets a single large chip
      // exist even when no class alone holds its volume.
      if (pool < phase * v) break;
      if (out.volumes_m3.size() >= max_fragments) {
        out.fines_volume_m3 = pool + v_parent * curve.passing(lo);
        out.cap_volume_m3 = std::max(0.0, out.fines_volume_m3 - v_parent * curve.passing(x_min));
        out.fines_cutoff_ratio = hi;
        std::sort(out.volumes_m3.begin(), out.volumes_m3.end(), std::greater<>());
        return out;
      }
      out.volumes_m3.push_back(v);
      pool -= v;
    }
  }
  out.fines_volume_m3 = v_parent * curve.passing(x_min);
  std::sort(out.volumes_m3.begin(), out.volumes_m3.end(), std::greater<>());
  if (pool > 0.0) {
    const double v_min = std::numbers::pi / 6.0 * d_min_m * d_min_m * d_min_m;
    if (!out.volumes_m3.empty()) {
      out.volumes_m3.back() += pool;
      std::sort(out.volumes_m3.begin(), out.volumes_m3.end(), std::greater<>());
    } else if (pool >= v_min || uniform01(rng) * v_min < pool) {
      // Less than one smallest fragment above d_min: one of d_min with probability pool / v_min
      // (its extra volume comes out of the fines), so the resolved mass is unbiased over events.
      out.volumes_m3.push_back(std::max(pool, v_min));
      out.fines_volume_m3 -= std::max(pool, v_min) - pool;
    } else {
      out.fines_volume_m3 += pool;
    }
  }
  return out;
}

}  // namespace rocksweep::engine::breakage
