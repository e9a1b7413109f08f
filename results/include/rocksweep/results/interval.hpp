#pragma once
// Intervals of the charts: a closed range, the binomial (Wilson) interval of a share, and the
// Student-t interval of a mean.
#include <cstddef>
#include <optional>
#include <vector>

namespace rocksweep::results {

struct Interval {
  double low = 0.0, high = 0.0;
};

// Wilson score interval of k successes in n trials at two-sided confidence `level` (Wilson 1927;
// Brown, Cai & DasGupta 2001 recommend it over the Wald interval, which collapses to a point at
// k = 0 or k = n). Always inside [0, 1]; [0, 1] for n = 0.
Interval wilsonInterval(std::size_t k, std::size_t n, double level = 0.95);

// value +- t(n-1) stddev / sqrt(n) at two-sided confidence `level` (an interpolated replicate
// mean: n the fewest replicates among the supports); std::nullopt for n < 2.
std::optional<Interval> meanInterval(double value, double stddev, std::size_t n, double level = 0.95);

// Mean +- t(n-1) s / sqrt(n) of `values` at two-sided confidence `level`, clipped to [lo, hi] (the
// quantity's own range, e.g. [0, 1] for B_r); {lo, hi} for fewer than two values.
Interval meanTInterval(const std::vector<double>& values, double level, double lo, double hi);

// The two-sided Student-t quantile t(dof) at confidence `level` (0.95: t_0.975).
double studentTQuantile(double dof, double level);

}  // namespace rocksweep::results
