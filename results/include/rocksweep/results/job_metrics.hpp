#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <rocksweep/results/fragment_fits.hpp>
#include <rocksweep/results/interval.hpp>
#include <rocksweep/results/psd.hpp>
#include <rocksweep/results/relative_breakage.hpp>
#include <rocksweep/results/job_record.hpp>

namespace rocksweep::results {

// What one job contributes to the charts.
struct JobMetrics {
  std::string job_id;
  double block_diameter_m = 0.0;
  double drop_height_m = 0.0;
  std::uint64_t seed = 0;
  std::string model_version;               // the engine model the job ran on ("" when unknown)
  std::optional<std::int64_t> replicate;   // the sweep's replicate index (none for explicit seeds)
  double froude = 0.0;                     // v^2 / (g d_i) = 2 H / d_i (dimensionless)
  BreakageIntegrals breakage;              // B, B_p, B_r (paper eq. 4)
  double d50_m = 0.0;                      // mass median size: common::sizeAtPassing (the median piece)
  double characteristic_length = 0.0;      // H_i / d50 (dimensionless)
  std::int64_t n_fragments = 0;            // result n_fragments (else fragment list length)
  double largest_fragment_fraction = 0.0;  // V_max / V_0: the survival ratio (largest piece / block)
  // Mass in particles / breakable mass (the result's key; else 1 - fines fraction): how much of
  // the PSD the engine resolved rather than spread along a progeny curve below d_min.
  double resolved_mass_fraction = 1.0;
  double fines_fraction = 0.0;  // fines mass / (fragments + fines) mass
  double d_min_m = 0.0;         // the result's breakage.d_min_m (0 when absent)
  bool d50_resolved = true;     // d50 at or above d_min: a simulated size, not the fines' curve
  PsdCurve analysis_psd;        // exact above d_min, the stored psd below (see computeJobMetrics)
  PsdCurve plot_psd;            // the engine's stored `psd` (else analysis_psd), drawn in Fig. 5
  FragmentFits fits;            // number-volume power law and Rosin-Rammler of the fragment list
};

// The default `fragmented_share` (sweep.schema.json /definitions/fragmented_share): a job counts
// as fragmented when its largest piece holds less than this share of the block (docs/MODEL.md,
// "Fragmented").
double defaultFragmentedShare();
// Refuses a share outside (0, 1) with an InputError naming `where`.
void checkFragmentedShare(double share, const std::string& where);
inline bool isFragmented(double survival_ratio, double fragmented_share) { return survival_ratio < fragmented_share; }
inline bool isFragmented(const JobMetrics& m, double fragmented_share) {
  return isFragmented(m.largest_fragment_fraction, fragmented_share);
}
// The survival ratio of one result (largest piece / block): its largest_fragment_fraction, else
// the largest fragment's share of the fragments' and fines' mass (volume where a fragment has no
// mass); nullopt for a result with neither. computeJobMetrics reads it here.
std::optional<double> survivalRatio(const nlohmann::json& result);

// Derives the metrics of one job. The analysis PSD is exact at and above the minimum fragment
// size d_min (the result's breakage.d_min_m, else the scene's): the step CDF of the stored
// fragments with all fines below d_min. Below d_min, where the engine spreads the fines along
// their progeny curves, it follows the stored `psd` (without a psd: fines lumped at d_min).
// Results without `fragments` use the stored `psd` throughout. Throws
// rocksweep::common::InputError (path "--db", names the job) when the result has neither, or
// holds inconsistent data.
JobMetrics computeJobMetrics(const JobRecord& job, const UltimateCurve& ultimate);

// What one job is summarised by wherever a single number per job is shown (simulate's result,
// the store's `metrics` table, the HDF5 export's /metrics): {froude, relative_breakage (paper
// band F_u), relative_breakage_fractal (Einav's fractal F_u), d50_m, H_over_d50, fines_fraction,
// resolved_mass_fraction, n_fragments, largest_fragment_fraction, survival_ratio, fragmented (0/1
// at the default share)}, both F_u with their default parameters. resolved_mass_fraction is the result's own key when the engine
// writes it, else 1 - fines_fraction. Throws like computeJobMetrics.
nlohmann::json summaryMetrics(const JobRecord& job);

// Version of what summaryMetrics computes: bump it when a definition changes, so stores recompute
// their `metrics` rows (sweep::Store::refreshMetrics) instead of keeping the old numbers.
// 2: d50 is the median piece (was interpolated between pieces), B exact for steps, survival_ratio
// and fragmented.
inline constexpr int kMetricsVersion = 2;

// Version of the charts' output files (CSV columns, charts.json; results/README.md; history in
// CHANGELOG.md): 4 adds incidence and the quantities given fragmentation.
inline constexpr int kChartsFormatVersion = 4;

// Mean, sample standard deviation (0 for one value), min and max.
struct Spread {
  double mean = 0.0;
  double stddev = 0.0;
  double min = 0.0;
  double max = 0.0;
  static Spread of(const std::vector<double>& values);  // requires a non-empty list
};

// Replicates of one (d_i, H_i) point.
struct GroupSummary {
  double block_diameter_m = 0.0;
  double drop_height_m = 0.0;
  double froude = 0.0;
  std::vector<std::size_t> members;  // indices into the JobMetrics list, sorted by seed
  Spread relative_breakage;
  Spread d50_m;
  Spread characteristic_length;
  Spread n_fragments;
  Spread largest_fragment_fraction;
  Spread resolved_mass_fraction;
  std::size_t d50_resolved = 0;  // members whose d50 is at or above their d_min
  // Incidence and intensity (issue 24): the members that fragmented (largest piece below
  // `fragmented_share` of the block), the share that did with its 95 % Wilson interval, and the
  // quantities over the fragmented members only (zero Spreads when none did). The expected B_r is
  // incidence x B_r given fragmentation; its interval joins the two at 97.5 % each (Bonferroni), so
  // it holds at >= 95 % and stays inside [0, 1].
  std::vector<std::size_t> fragmented_members;
  double incidence = 0.0;
  Interval incidence_95;
  Spread survival_ratio;  // over all members
  Spread br_fragmented, d50_fragmented_m, h_over_d50_fragmented, n_fragments_fragmented;
  Interval br_fragmented_95;            // Student t over the fragmented members, inside [0, 1]
  double br_not_fragmented_mean = 0.0;  // what the unfragmented (chipped or intact) blocks left out
  double expected_br = 0.0;
  Interval expected_br_95;
  // Over the members whose fit exists (n_* of them; the Spread is zero when none): the power law's
  // exponent and ln coefficient, Rosin–Rammler's ln(size / d_i) and uniformity.
  std::size_t n_power_law = 0, n_rosin_rammler = 0;
  Spread power_law_exponent, power_law_ln_coefficient, rosin_rammler_ln_relative_size, rosin_rammler_uniformity;
};

// Groups jobs by (d_i, H_i) (equal to 1e-9 relative), sorted by d_i then H_i; a member is
// fragmented when its survival ratio is below `fragmented_share`.
std::vector<GroupSummary> groupReplicates(const std::vector<JobMetrics>& jobs, double fragmented_share);
std::vector<GroupSummary> groupReplicates(const std::vector<JobMetrics>& jobs);  // at the default share

}  // namespace rocksweep::results
