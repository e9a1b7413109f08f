#pragma once
// What each remaining model choice does to the charts and to the field counts
// (`rocksweep sensitivity`, issue 12 item 5): every choice is a patch on the default sweep's scene
// and on the field-validation scene, run over the same seeds as the baseline.
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <rocksweep/common/embedded_schemas.hpp>

namespace rocksweep::studies {

struct ModelChoice {
  std::string label;
  std::string what;            // one line for the table
  nlohmann::json patch;        // JSON merge patch (RFC 7386) on the sweep scene
  nlohmann::json field_patch;  // the same on the field scenes; null: the choice is not run there
  bool granular_bed = false;   // ground.bed of the block's own rock, sized from each block
};

// Baseline first, then one choice changed at a time: fragment velocity factor 0.485, t10 rule
// "strength", no fracture work, d_min_fraction 0.05 (field: half its own), proxies shrinking
// instead of passing through, a rigid ground (all work to the block), a granular bed of the same
// rock, rolling resistance 0.1 and 0.3.
std::vector<ModelChoice> defaultModelChoices();

struct SensitivityOptions {
  nlohmann::json sweep_scene;                     // a rockfall breakage scene (the default sweep's base)
  std::vector<std::pair<double, double>> points;  // (block diameter m, drop height m)
  nlohmann::json field;                           // a validation file (schemas/validation.schema.json); null: skip
  // The sensitivity schema's defaults (a spec's seeds / field_seeds).
  int seeds = common::schemaDefault("sensitivity", "/properties/seeds").get<int>();
  int field_seeds = common::schemaDefault("sensitivity", "/properties/field_seeds").get<int>();
  unsigned workers = 1;
  std::vector<ModelChoice> choices = defaultModelChoices();
};

struct Spread {
  double mean = 0.0, stddev = 0.0;
};

struct PointOutcome {
  double diameter_m = 0.0, height_m = 0.0;
  int failed = 0;
  std::string first_failure;
  Spread br, d50_m, resolved, largest_fraction, cpu_s;
  double d50_resolved_share = 0.0;  // share of seeds whose d50 is a simulated size
};

struct FieldOutcome {
  std::string name;
  double measured = 0.0;
  int failed = 0;
  Spread count, largest_m3;
};

struct ChoiceOutcome {
  ModelChoice choice;
  std::vector<PointOutcome> points;
  std::vector<FieldOutcome> field;
};

struct SensitivityReport {
  int seeds = 0, field_seeds = 0;
  std::vector<ChoiceOutcome> choices;  // choices[0] is the baseline
};

// Throws common::InputError for a scene without `block` + `breakage`, no points, seeds < 1, or
// an invalid patched scene (its path names the choice).
SensitivityReport runSensitivity(const SensitivityOptions& options);

// sensitivity.md (the table, baseline first), sensitivity.csv and sensitivity.json in `dir`;
// returns the Markdown table.
std::string writeSensitivityReport(const SensitivityReport& report, const std::filesystem::path& dir);

}  // namespace rocksweep::studies
