#pragma once
// What a field case's runs predict, given fragmentation (issue 26, docs/FIELD_VALIDATION.md): the
// Table 3 inventories are of rockfalls that fragmented, so the count, the largest fragment and
// the cumulative number-volume curve are compared over the runs that fragmented (largest piece
// below `fragmented_share` of the block, results::isFragmented), and the share of runs that
// fragmented (the incidence) is reported beside them with its Wilson interval, which Table 3 says
// nothing about.
#include <cstddef>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <rocksweep/results/interval.hpp>

namespace rocksweep::studies {

// Summary of a predictive distribution and where the measured value falls in it.
struct Distribution {
  std::size_t n = 0;
  double mean = 0, median = 0, p10 = 0, p90 = 0;  // quantiles: linear interpolation (type 7)
  double measured = 0;                            // NaN: not measured
  double measured_percentile = 0;                 // 100 x (share below + half the share equal); NaN when not measured
};
Distribution distributionOf(std::vector<double> values, double measured);
nlohmann::json distributionJson(const Distribution& d);

// What one run of a field case contributes.
struct RunOutcome {
  bool ok = false;
  std::string failure;      // the engine's reason when !ok
  bool fragmented = false;  // survival ratio < fragmented_share
  double survival_ratio = 1.0;
  double count = 0.0;         // fragments larger than the case's min_measured_volume_m3
  double largest_m3 = 0.0;    // the largest fragment's volume
  std::vector<double> curve;  // N(>= V) at curveVolumes(case)
  double cpu_s = 0.0;         // CPU seconds of the run (thread time)
};

// The volumes at which the cumulative number-volume curve N(>= V) is reported: 6 log-spaced from
// the case's smallest to its largest measured volume (to the block's volume without a largest).
// Table 3 measures the curve at its two ends only: N(>= V_min) = measured_count and N(>= V_max) = 1.
std::vector<double> curveVolumes(const nlohmann::json& field_case);
// The measured N(>= V) at curveVolumes(case)[k]; NaN where Table 3 does not give it.
double measuredCurveAt(const nlohmann::json& field_case, std::size_t k);

// The outcome of one engine result of `field_case` (status "ok" or failed).
RunOutcome outcomeOf(const nlohmann::json& result, const nlohmann::json& field_case, double fragmented_share, double cpu_s);

// A case's runs summarised: incidence over the ok runs, the count, the largest fragment and the
// curve over the runs that fragmented, and (for continuity with the all-run tables of earlier
// validations) the count and largest over every ok run.
struct CaseSummary {
  std::size_t runs = 0, failed = 0, fragmented = 0;
  double incidence = 0.0;  // fragmented / ok runs (NaN without ok runs)
  results::Interval incidence_95;
  Distribution count, largest_m3;  // given fragmentation
  std::vector<double> curve_volumes_m3;
  std::vector<Distribution> curve;  // given fragmentation, at curve_volumes_m3
  Distribution count_all_runs, largest_all_runs_m3;
  double cpu_s_per_run = 0.0;  // mean over every run, failed ones included
  std::string first_failure;
};
CaseSummary summariseCase(const std::vector<RunOutcome>& runs, const nlohmann::json& field_case);
nlohmann::json caseSummaryJson(const CaseSummary& s);

// The objective's term of one case (docs/FIELD_VALIDATION.md, "The objective"): over the runs
// that fragmented, |ln(mean count / measured count)| + |ln(median largest / max measured volume)|.
// Infinite (not eligible) when more than `max_failed_share` of the runs failed or fewer than
// `min_fragmented_runs` fragmented.
double givenFragmentationError(const CaseSummary& s, const nlohmann::json& field_case, double max_failed_share,
                               std::size_t min_fragmented_runs);

// The incidence cell of a table ("7 of 8, 0.88 [0.53, 0.98]") and a distribution's
// ("mean / median / p10-p90 / pct").
std::string incidenceCell(const nlohmann::json& summary);
std::string distributionCell(const nlohmann::json& distribution);

}  // namespace rocksweep::studies
