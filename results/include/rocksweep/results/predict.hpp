#pragma once
#include <vector>

#include <rocksweep/results/job_metrics.hpp>

namespace rocksweep::results {

// One stored (d_i, H_i) point that a prediction leans on, with its interpolation weight.
struct PredictionSupport {
  double block_diameter_m = 0.0;
  double drop_height_m = 0.0;
  double weight = 0.0;
  std::size_t n_replicates = 0;
  double relative_breakage_mean = 0.0;  // over all replicates
  double d50_mean_m = 0.0;              // over all replicates (an unbroken block counts d_i)
  std::size_t n_fragmented = 0;
  double incidence = 0.0;
};

struct Prediction {
  double block_diameter_m = 0.0;
  double drop_height_m = 0.0;
  double froude = 0.0;                         // 2 H / D
  double relative_breakage = 0.0;              // interpolated replicate mean
  double relative_breakage_uncertainty = 0.0;  // interpolated replicate standard deviation
  double d50_m = 0.0;                          // interpolated in ln d50
  double d50_uncertainty_m = 0.0;              // interpolated replicate standard deviation
  std::size_t min_replicates = 0;              // fewest replicates among the supports
  // Incidence and intensity (issue 24), each interpolated with the same weights: the share that
  // fragmented and its Wilson interval's ends; B_r and d50 given fragmentation (only when every
  // support has a fragmented replicate: else `given_fragmentation` is false); the expected B_r
  // (incidence x B_r given fragmentation) and its interval's ends, inside [0, 1].
  double incidence = 0.0;
  Interval incidence_95;
  bool given_fragmentation = false;
  double br_given_fragmentation = 0.0;
  Interval br_given_fragmentation_95;
  double d50_given_fragmentation_m = 0.0;  // interpolated in ln d50
  double expected_br = 0.0;
  Interval expected_br_95;
  std::vector<PredictionSupport> support;
};

// B_r and d50 at (D, H) from the replicate means of a sweep: bilinear in (ln d_i, ln H) between
// the two swept block sizes that bracket D and, at each, the two swept heights that bracket H
// (the swept heights may differ per block size, e.g. under a Froude constraint). A swept value
// is hit exactly within 1e-9 relative. Uncertainty: the replicates' standard deviations
// interpolated with the same weights (0 when every support has one replicate).
// Throws rocksweep::common::InputError ("--block-diameter-m" / "--drop-height-m") when D or H
// lies outside the swept range, naming the range.
Prediction predict(const std::vector<GroupSummary>& groups, double block_diameter_m, double drop_height_m);

}  // namespace rocksweep::results
