#pragma once
// The whole fragment size distribution and its fitted parameters at (D, H), interpolated with
// the weights of predict() (results/predict.hpp) and carrying the replicates' spread.
#include <cstddef>
#include <optional>
#include <vector>

#include <nlohmann/json.hpp>

#include <rocksweep/results/charts.hpp>
#include <rocksweep/results/interval.hpp>
#include <rocksweep/results/predict.hpp>

namespace rocksweep::results {

// An interpolated replicate mean, its interpolated replicate standard deviation and the 95 %
// interval of the mean (meanInterval with the fewest replicates among the supports; none below 2).
struct PredictedValue {
  double value = 0.0;
  double stddev = 0.0;
  std::size_t min_replicates = 0;
  std::optional<Interval> interval_95;
};

struct DistributionPrediction {
  // The PSD given fragmentation at sizes x * D for 41 relative sizes x from 1e-3 to 1 (log-spaced):
  // each support's mean over its fragmented replicates of their analysis PSD at x * d_i, combined
  // with predict()'s weights. Empty when a support has no fragmented replicate (an unbroken block's
  // PSD is a step at d_i; a mean with it would mix the two outcomes).
  std::vector<double> sizes_m;
  std::vector<PredictedValue> passing_fraction;
  // N(>= V) = a (V / 1 m^3)^(-b): b linear, ln a linear. Rosin–Rammler: ln(size / d_i) linear,
  // scaled by D; uniformity linear. Absent when a support point has no replicate with that fit.
  std::optional<PredictedValue> power_law_exponent, power_law_coefficient;
  std::optional<PredictedValue> rosin_rammler_size_m, rosin_rammler_uniformity;
};

// Uses the support points and weights of `p` (from predict on a.groups).
DistributionPrediction predictDistribution(const StoreAnalysis& a, const Prediction& p);

// As `predict --json` prints it (units in the key names; intervals as [low, high]).
nlohmann::json distributionJson(const DistributionPrediction& d);

}  // namespace rocksweep::results
