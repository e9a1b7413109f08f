#include <rocksweep/results/interval.hpp>

#include <boost/math/distributions/normal.hpp>
#include <boost/math/distributions/students_t.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>

namespace rocksweep::results {

Interval wilsonInterval(std::size_t k, std::size_t n, double level) {
  if (n == 0) return {0.0, 1.0};
  const double z = boost::math::quantile(boost::math::normal(), 0.5 + 0.5 * level);
  const double nn = static_cast<double>(n);
  const double p = static_cast<double>(k) / nn;
  const double z2 = z * z;
  const double centre = (p + z2 / (2.0 * nn)) / (1.0 + z2 / nn);
  const double half = z / (1.0 + z2 / nn) * std::sqrt(p * (1.0 - p) / nn + z2 / (4.0 * nn * nn));
  // Exact ends at k = 0 and k = n (the formula gives them up to round-off).
  return {k == 0 ? 0.0 : std::max(0.0, centre - half), k == n ? 1.0 : std::min(1.0, centre + half)};
}

double studentTQuantile(double dof, double level) {
  return boost::math::quantile(boost::math::students_t(dof), 0.5 + 0.5 * level);
}

std::optional<Interval> meanInterval(double value, double stddev, std::size_t n, double level) {
  if (n < 2) return std::nullopt;
  const double h = studentTQuantile(static_cast<double>(n - 1), level) * stddev / std::sqrt(static_cast<double>(n));
  return Interval{value - h, value + h};
}

Interval meanTInterval(const std::vector<double>& values, double level, double lo, double hi) {
  if (values.size() < 2) return {lo, hi};
  const double n = static_cast<double>(values.size());
  const double mean = std::accumulate(values.begin(), values.end(), 0.0) / n;
  double ss = 0.0;
  for (const double v : values) ss += (v - mean) * (v - mean);
  const double se = std::sqrt(ss / (n - 1.0)) / std::sqrt(n);
  const double t = studentTQuantile(n - 1.0, level);
  return {std::clamp(mean - t * se, lo, hi), std::clamp(mean + t * se, lo, hi)};
}

}  // namespace rocksweep::results
