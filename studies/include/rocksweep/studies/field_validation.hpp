#pragma once
// The field validation of paper Table 3 (`rocksweep validate`): one breakage parameter set (the
// file's base_scene) runs on every field case over several seeds; the mean number of fragments
// larger than the case's smallest measured volume is compared with the measured count and with the
// paper's own estimate.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <rocksweep/studies/given_fragmentation.hpp>
#include <rocksweep/studies/parallel_runs.hpp>

namespace rocksweep::studies {

struct ValidationCaseResult {
  nlohmann::json input;            // the case as given in the file
  std::vector<double> counts;      // fragments above min_measured_volume_m3, per ok seed
  std::vector<double> largest_m3;  // largest fragment volume, per ok seed
  std::vector<double> wall_s;      // engine wall time, per ok seed
  int failed = 0;                  // seeds whose run failed
  std::string first_failure;
  double count_mean = 0.0, count_std = 0.0;
  double count_error = 0.0;  // (mean - measured) / measured
  double paper_error = 0.0;  // (paper estimate - measured) / measured, NaN without one
  double largest_mean_m3 = 0.0, largest_std_m3 = 0.0;
  bool within_goal = false;               // no failure and |count_error| <= goal
  CaseSummary given;                      // incidence, and count / largest / curve given fragmentation
  std::optional<CaseSummary> half_d_min;  // the same seeds at half d_min_fraction (--half-d-min)
};

struct ValidationReport {
  std::string name;
  int seeds = 0;
  double goal_relative_error = 0.0;
  std::vector<ValidationCaseResult> cases;
  bool all_within_goal = false;
  nlohmann::json breakage;           // the base scene's breakage block: the parameter set validated
  double fragmented_share = 0.0;     // the sweep schema's default (results::defaultFragmentedShare)
  double half_d_min_fraction = 0.0;  // 0 without --half-d-min
};

// The minimum fragment size the engine applies to a rockfall breakage scene: breakage.d_min_m of
// a one-step run of it (the engine's own rule, not re-derived). Throws common::InputError
// ("$.base_scene.breakage") when the scene has no breakage block.
double resolvedFragmentSize_m(const nlohmann::json& scene);

// The scene of one field case: `base` with the case's block volume and drop height, and `seed`.
nlohmann::json fieldCaseScene(const nlohmann::json& base, const nlohmann::json& field_case, std::uint64_t seed);

// What a field survey counts in one result: fragments larger than `min_volume_m3`, and the
// largest fragment's volume.
struct FragmentCount {
  double above = 0.0;
  double largest_m3 = 0.0;
};
FragmentCount countFragments(const nlohmann::json& result, double min_volume_m3);

// Progress of the runs: each start and finish; a run's group is its field case.
using ValidationProgress = RunProgress;

// Reads and checks a validation file (schemas/validation.schema.json), then runs every case.
// Throws common::InputError before any run for bad input, including a counting threshold below the
// minimum fragment size the engine applies to that case (read from a one-step probe run's
// breakage.d_min_m), since such a count would silently miss mass booked as fines. With
// `half_d_min`, every seed also runs at half the base scene's breakage.d_min_fraction (an
// InputError when the base scene states none).
ValidationReport runFieldValidation(const nlohmann::json& spec, unsigned workers, const ValidationProgress& progress = {},
                                    bool half_d_min = false);

// The printed table, the CSV (one row per case) and the JSON form of a report.
std::string formatValidationTable(const ValidationReport& report);
std::string validationCsv(const ValidationReport& report);
nlohmann::json validationJson(const ValidationReport& report);

// How the parameter set of a validation (validation.json's "breakage") differs from a sweep's
// (its spec's base_scene.breakage): one "KEY VALIDATED (validation) vs SWEPT (sweep)" per key,
// a key absent on one side taken at its schema default; keys the sweep varies (parameters on
// "breakage.KEY") are not compared. nullopt when the spec holds no base_scene.breakage (the set
// cannot be told).
std::optional<std::vector<std::string>> parameterSetDifferences(const nlohmann::json& validated_breakage,
                                                                const nlohmann::json& sweep_spec);

}  // namespace rocksweep::studies
