#pragma once
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <rocksweep/results/job_metrics.hpp>
#include <rocksweep/results/job_record.hpp>
#include <rocksweep/results/parameter_set.hpp>
#include <rocksweep/results/relative_breakage.hpp>

namespace rocksweep::results {

// Everything the charts and predict need, derived from one read of the store.
struct StoreAnalysis {
  std::vector<JobMetrics> jobs;      // sorted by (d_i, H_i, seed)
  std::vector<GroupSummary> groups;  // replicate groups, sorted by (d_i, H_i)
  std::size_t skipped_failed = 0;
  std::size_t skipped_not_rockfall = 0;
  std::size_t scene_variants = 0;                    // distinct scenes besides size/height/seed (1 = clean sweep)
  std::map<std::string, std::size_t> jobs_by_state;  // the whole store (pending jobs = incomplete)
  ParameterSet parameter_set;                        // names, breakage values, model versions of `jobs`
};

// Computes every job's metrics from what a store reader gave (sweep::readFinishedJobs). Throws
// InputError when there is no finished rockfall job (under `option`, the store's option), or for
// an invalid F_u ("--ultimate").
// Jobs count as fragmented below `fragmented_share` (checked: InputError "--fragmented-share").
StoreAnalysis analyseStore(const StoreContents& contents, const UltimateCurve& ultimate, const std::string& option = "--db",
                           double fragmented_share = defaultFragmentedShare());

struct ChartOptions {
  UltimateCurve ultimate;
  std::vector<std::string> formats{"png", "svg", "pdf"};  // any of png, svg, pdf
  bool render = true;                                     // false: write CSVs and .gp scripts only (no gnuplot needed)
  double fragmented_share = defaultFragmentedShare();     // a job fragmented: largest piece below this share of the block
};

struct ChartReport {
  std::size_t n_jobs = 0;
  std::size_t n_groups = 0;
  std::size_t scene_variants = 0;
  std::map<std::string, std::size_t> jobs_by_state;
  std::size_t points_above_ultimate = 0;  // points whose mean B_r > 1 (PSD finer than F_u)
  std::string parameter_set;              // ParameterSet::text() of the store
  std::string compare_parameter_set;      // of the compared store ("" without one)
  std::size_t compare_jobs = 0, compare_points = 0;
  std::vector<std::filesystem::path> files;  // everything written, relative to the out dir
  double seconds = 0.0;                      // wall time of the whole call
};

// Writes into out_dir (created if needed):
//   jobs.csv                    one row per job (B, B_p, B_r, d50, Fr, H/d50, counts)
//   fig5_psd.csv / .gp          Fig. 5: PSD families, one panel per d_i, one curve per H_i
//   fig6_relative_breakage.csv  replicate means and min/max of B_r, d50, H/d50 per (d_i, H_i)
//   fig6a_br_froude.gp          Fig. 6a: B_r against Fr = 2 H_i / d_i
//   fig6b_br_length.gp          Fig. 6b: B_r against H_i / d50
//   charts.json                 provenance: store, parameter set, F_u definition, counts
// and, when options.render, runs gnuplot on each script to produce fig*.{png,svg,pdf}.
// With `compare` (a second store, `charts --compare`), Figs. 6a and 6b also draw its points
// (dashed, open markers), written to compare_relative_breakage.csv and charts.json "compare";
// both stores are analysed before anything is written (an empty one: InputError "--compare").
// Throws std::runtime_error when gnuplot is missing or fails (the CSVs and scripts stay).
// The gnuplot executable is looked up on PATH, or taken from $ROCKSWEEP_GNUPLOT when set.
ChartReport writeCharts(const StoreContents& contents, const std::filesystem::path& out_dir, const ChartOptions& options,
                        const std::optional<StoreContents>& compare = std::nullopt);

}  // namespace rocksweep::results
