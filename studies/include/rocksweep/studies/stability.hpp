#pragma once
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace rocksweep::studies {

// One case of the fixed stability suite (stiff and extreme scenes).
struct StabilityCase {
  std::string name;
  std::string description;
  nlohmann::json scene;  // a full scene document; output.particles is forced on when run
  // Regime checks, so a case fails when it no longer exercises what it is named for.
  bool expect_breakage = true;     // at least one breakage event
  std::int64_t min_fragments = 0;  // at least this many fragments at the end
  // Single unbroken body dropped on the ground: its speed may never exceed the speed that
  // energy conservation allows from the impact speed, sqrt(v_imp^2 + 2 g (z_0 - z)).
  bool single_body_drop = false;
  // > 0: a vertical drop without breakage; the bounce's apparent restitution
  // sqrt(v^2 + 2 g (z - z_0)) / v_imp must not exceed it by more than kRestitutionSlack (and,
  // for e >= 0.5, where the block is surely in flight at the end, not fall short of it either).
  double expected_restitution = -1.0;
};

// The suite of issue 7. quick = small versions (coarse fragments, short runs) for ctest.
std::vector<StabilityCase> stabilitySuite(bool quick);

// One criterion and its outcome; `detail` states the measured value against the limit.
struct CriterionResult {
  std::string name;
  bool passed = false;
  std::string detail;
};

struct StabilityOutcome {
  std::string name;
  std::string status;  // engine result status ("ok" / "failed")
  double dt_s = 0.0;
  double steps = 0.0;
  double wall_time_s = 0.0;  // the single-threaded run
  double cpu_time_s = 0.0;   // its thread CPU time (wall time on a loaded machine is not cost)
  double max_overlap_fraction = 0.0;
  double energy_error = 0.0;  // |energy.balance_error|
  double energy_tolerance = 0.0;
  double mass_error = 0.0;  // |M_end - M_0| / M_0, fines included
  double n_fragments = 0.0;
  std::vector<CriterionResult> criteria;
  bool passed = false;          // every criterion passed
  std::string failed_criteria;  // names of the failed ones, ';'-separated
};

// Limits used by the criteria (stated in docs/NUMERICS.md and in the report).
inline constexpr double kMassTolerance = 1e-12;         // relative
inline constexpr double kSpeedTolerance = 1e-3;         // relative slack on the speed bounds
inline constexpr double kRestitutionSlack = 0.02;       // absolute, on e
inline constexpr double kGroundPenetrationLimit = 0.2;  // overlap / radius at the end (engine's limit)

// Runs the case once alone (timed) and twice more concurrently on two threads, and checks
// every criterion; the three results must be byte-identical apart from wall-clock fields.
StabilityOutcome runStabilityCase(const StabilityCase& c);

// Checks the criteria on one result (no thread check). Exposed for tests.
StabilityOutcome checkStabilityResult(const StabilityCase& c, const nlohmann::json& scene, const nlohmann::json& result);

// stability.csv and stability.md into `dir`; returns the Markdown table.
std::string writeStabilityReport(const std::vector<StabilityOutcome>& outcomes, bool quick, const std::filesystem::path& dir);

}  // namespace rocksweep::studies
