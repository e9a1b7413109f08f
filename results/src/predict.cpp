#include <rocksweep/results/predict.hpp>

#include <rocksweep/common/input_error.hpp>

#include "chart_data.hpp"
#include "csv_format.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace rocksweep::results {
namespace {

using detail::formatNumber;
using rocksweep::common::InputError;

constexpr double kTol = 1e-9;

bool same(double a, double b) { return std::abs(a - b) <= kTol * std::abs(b); }

// Bracketing pair of `sorted` around v and the weight of the upper one, linear in ln v.
// Returns false when v lies outside [front, back].
bool bracket(const std::vector<double>& sorted, double v, std::size_t& lo, std::size_t& hi, double& w_hi) {
  if (sorted.empty()) return false;
  for (std::size_t i = 0; i < sorted.size(); ++i) {
    if (same(v, sorted[i])) {
      lo = hi = i;
      w_hi = 0.0;
      return true;
    }
  }
  if (v < sorted.front() || v > sorted.back()) return false;
  hi = static_cast<std::size_t>(std::upper_bound(sorted.begin(), sorted.end(), v) - sorted.begin());
  lo = hi - 1;
  w_hi = std::log(v / sorted[lo]) / std::log(sorted[hi] / sorted[lo]);
  return true;
}

// Built with appends: GCC 12 flags `"[" + std::string` with a false -Wrestrict (bug 105329).
std::string range(const std::vector<double>& sorted) {
  std::string s("[");
  s.append(formatNumber(sorted.front())).append(", ").append(formatNumber(sorted.back())).append("] m");
  return s;
}

}  // namespace

Prediction predict(const std::vector<GroupSummary>& groups, double block_diameter_m, double drop_height_m) {
  if (!(block_diameter_m > 0.0)) throw InputError("--block-diameter-m", "must be > 0");
  if (!(drop_height_m > 0.0)) throw InputError("--drop-height-m", "must be > 0");
  std::vector<double> all_sizes;
  for (const auto& g : groups) all_sizes.push_back(g.block_diameter_m);
  const std::vector<double> sizes = detail::distinctSorted(all_sizes);
  std::size_t s_lo = 0, s_hi = 0;
  double ws_hi = 0.0;
  if (!bracket(sizes, block_diameter_m, s_lo, s_hi, ws_hi)) {
    throw InputError("--block-diameter-m",
                     formatNumber(block_diameter_m) + " m is outside the swept block sizes " + range(sizes));
  }

  Prediction p;
  bool all_fragmented = true;  // every support has a fragmented replicate
  p.block_diameter_m = block_diameter_m;
  p.drop_height_m = drop_height_m;
  p.froude = 2.0 * drop_height_m / block_diameter_m;
  const std::pair<std::size_t, double> size_weights[] = {{s_lo, 1.0 - ws_hi}, {s_hi, ws_hi}};
  for (const auto& [si, ws] : size_weights) {
    if (ws == 0.0) continue;  // exact size hit: one column only
    std::vector<const GroupSummary*> column;
    for (const auto& g : groups) {
      if (same(g.block_diameter_m, sizes[si])) column.push_back(&g);
    }
    std::sort(column.begin(), column.end(), [](const auto* a, const auto* b) { return a->drop_height_m < b->drop_height_m; });
    std::vector<double> heights;
    for (const auto* g : column) heights.push_back(g->drop_height_m);
    std::size_t h_lo = 0, h_hi = 0;
    double wh_hi = 0.0;
    if (!bracket(heights, drop_height_m, h_lo, h_hi, wh_hi)) {
      throw InputError("--drop-height-m", formatNumber(drop_height_m) + " m is outside the swept heights " + range(heights) +
                                              " for block size " + formatNumber(sizes[si]) + " m");
    }
    const std::pair<std::size_t, double> height_weights[] = {{h_lo, 1.0 - wh_hi}, {h_hi, wh_hi}};
    for (const auto& [hi, wh] : height_weights) {
      if (wh == 0.0) continue;
      const GroupSummary& g = *column[hi];
      const double w = ws * wh;
      PredictionSupport sup{
          g.block_diameter_m,          g.drop_height_m, w, g.members.size(), g.relative_breakage.mean, g.d50_m.mean,
          g.fragmented_members.size(), g.incidence};
      p.support.push_back(sup);
      p.incidence += w * g.incidence;
      p.incidence_95.low += w * g.incidence_95.low;
      p.incidence_95.high += w * g.incidence_95.high;
      p.expected_br += w * g.expected_br;
      p.expected_br_95.low += w * g.expected_br_95.low;
      p.expected_br_95.high += w * g.expected_br_95.high;
      if (!g.fragmented_members.empty()) {
        p.br_given_fragmentation += w * g.br_fragmented.mean;
        p.br_given_fragmentation_95.low += w * g.br_fragmented_95.low;
        p.br_given_fragmentation_95.high += w * g.br_fragmented_95.high;
        p.d50_given_fragmentation_m += w * std::log(g.d50_fragmented_m.mean);
      } else {
        all_fragmented = false;
      }
      p.relative_breakage += w * g.relative_breakage.mean;
      p.relative_breakage_uncertainty += w * g.relative_breakage.stddev;
      p.d50_m += w * std::log(g.d50_m.mean);
      p.d50_uncertainty_m += w * g.d50_m.stddev;
    }
  }
  p.d50_m = std::exp(p.d50_m);
  p.given_fragmentation = all_fragmented;
  if (all_fragmented) {
    p.d50_given_fragmentation_m = std::exp(p.d50_given_fragmentation_m);
  } else {
    p.br_given_fragmentation = 0.0, p.br_given_fragmentation_95 = {}, p.d50_given_fragmentation_m = 0.0;
  }
  p.min_replicates = p.support.front().n_replicates;
  for (const auto& s : p.support) p.min_replicates = std::min(p.min_replicates, s.n_replicates);
  return p;
}

}  // namespace rocksweep::results
