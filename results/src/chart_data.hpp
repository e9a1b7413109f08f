#pragma once
#include <cstddef>
#include <vector>

#include <rocksweep/results/job_metrics.hpp>

namespace rocksweep::results::detail {

// One curve of Fig. 5: the replicates' PSDs of one (d_i, H_i) at common sizes.
struct PsdSeries {
  std::size_t panel = 0;   // 1-based index of d_i among the swept block sizes
  std::size_t series = 0;  // 1-based index of H_i among all swept heights (selects the CSV rows)
  const GroupSummary* group = nullptr;
  std::size_t n_curves = 0;  // replicates averaged (the fragmented ones)
  std::vector<double> sizes_m;
  std::vector<double> passing_mean;  // fractions in [0, 1]
  std::vector<double> passing_min;
  std::vector<double> passing_max;
};

// Common sizes: the stored psd sizes when every replicate has the same ones (values then equal
// the store's), else 80 log-spaced sizes from the smallest stored size to d_i. Fig. 5 draws the
// fragmented replicates only (issue 24: an unbroken replicate is a step at d_i that no mean of
// PSDs should blur); a point where none fragmented has no series.
std::vector<PsdSeries> buildPsdSeries(const std::vector<JobMetrics>& jobs, const std::vector<GroupSummary>& groups);

// Sorted distinct values (1e-9 relative), used for panel and series indices.
std::vector<double> distinctSorted(std::vector<double> values);
std::size_t indexOf(const std::vector<double>& sorted, double v);  // 1-based

}  // namespace rocksweep::results::detail
