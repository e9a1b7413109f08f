#include "chart_data.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace rocksweep::results::detail {

std::vector<double> distinctSorted(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  std::vector<double> out;
  for (const double v : values) {
    if (out.empty() || std::abs(v - out.back()) > 1e-9 * std::abs(v)) out.push_back(v);
  }
  return out;
}

std::size_t indexOf(const std::vector<double>& sorted, double v) {
  for (std::size_t i = 0; i < sorted.size(); ++i) {
    if (std::abs(v - sorted[i]) <= 1e-9 * std::abs(v)) return i + 1;
  }
  return 0;
}

std::vector<PsdSeries> buildPsdSeries(const std::vector<JobMetrics>& jobs, const std::vector<GroupSummary>& groups) {
  std::vector<double> sizes, heights;
  for (const auto& g : groups) {
    sizes.push_back(g.block_diameter_m);
    heights.push_back(g.drop_height_m);
  }
  const std::vector<double> panels = distinctSorted(sizes);
  const std::vector<double> series = distinctSorted(heights);

  std::vector<PsdSeries> out;
  for (const auto& g : groups) {
    const std::vector<std::size_t>& members = g.fragmented_members;
    if (members.empty()) continue;
    PsdSeries s;
    s.panel = indexOf(panels, g.block_diameter_m);
    s.series = indexOf(series, g.drop_height_m);
    s.group = &g;
    s.n_curves = members.size();
    const PsdCurve& first = jobs[members.front()].plot_psd;
    const bool shared =
        std::all_of(members.begin(), members.end(), [&](std::size_t i) { return jobs[i].plot_psd.sizes_m() == first.sizes_m(); });
    if (shared && !first.isStep()) {
      s.sizes_m = first.sizes_m();
    } else {
      double lo = std::numeric_limits<double>::max();
      for (const std::size_t i : members) {
        if (!jobs[i].plot_psd.sizes_m().empty()) lo = std::min(lo, jobs[i].plot_psd.sizes_m().front());
      }
      lo = std::min(lo, 0.999 * g.block_diameter_m);
      s.sizes_m = logSpacedSizes(lo, g.block_diameter_m, 80);
    }
    for (const double d : s.sizes_m) {
      std::vector<double> v;
      for (const std::size_t i : members) v.push_back(jobs[i].plot_psd.passingAt(d));
      const Spread sp = Spread::of(v);
      s.passing_mean.push_back(sp.mean);
      s.passing_min.push_back(sp.min);
      s.passing_max.push_back(sp.max);
    }
    out.push_back(std::move(s));
  }
  return out;
}

}  // namespace rocksweep::results::detail
