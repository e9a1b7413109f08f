#pragma once
// `rocksweep report`: one self-contained HTML file (inline SVG charts, no script or style from
// the network) with everything a reviewer needs to judge a sweep: parameter set, model version,
// spec hash, job counts and failures, the charts, the fit tables, the validation table and the
// resolved-mass and precision status of every point.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <rocksweep/results/job_record.hpp>

namespace rocksweep::results {

// What the store says beyond its finished jobs (filled by the CLI from sweep::Store).
struct ReportSweep {
  std::int64_t sweep_id = 0;
  std::string name, spec_hash, created_at;
  nlohmann::json spec;  // the stored self-contained spec
};
struct ReportFailure {
  std::string job_id, reason;
  int attempts = 0;
};
struct ReportInputs {
  StoreContents contents;
  std::vector<ReportSweep> sweeps;           // every sweep of the store (or the one asked for)
  std::vector<ReportFailure> failures;       // failed jobs, newest first (a bounded list)
  std::string rocksweep_version;             // the engine model version of this rocksweep
  std::optional<nlohmann::json> validation;  // the JSON `rocksweep validate --out` writes (validation.json)
  std::string validation_source;             // its file name, for the page
  nlohmann::json precision;                  // sweep::replicatePrecision of the sweep (null: fixed replicates)
};

struct ReportSummary {
  std::size_t n_jobs = 0, n_points = 0, n_charts = 0;
  double seconds = 0.0;
};

// Writes `out_html` (its folder must exist). Draws the charts with gnuplot's SVG terminal in a
// temporary folder and inlines them. Throws InputError for a store with no finished rockfall job
// or a validation file of the wrong shape ("--validation"), std::runtime_error when gnuplot is
// missing or fails.
ReportSummary writeReport(const ReportInputs& inputs, const std::filesystem::path& out_html);

}  // namespace rocksweep::results
