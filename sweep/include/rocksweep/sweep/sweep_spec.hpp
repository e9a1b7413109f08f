#pragma once
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <rocksweep/common/unit_warnings.hpp>

namespace rocksweep::sweep {

// One job of a sweep: a fully resolved scene (seed included) and where it sits in the sweep.
struct PlannedJob {
  std::string job_id;      // jobId(scene, kModelVersion), 64 hex digits
  nlohmann::json scene;    // canonical (see common/canonical_json.hpp), validated against scene.schema.json
  std::string scene_json;  // canonicalDump(scene): the exact text stored and hashed
  std::uint64_t seed = 0;  // == scene["seed"]
  nlohmann::json params;   // swept values, e.g. {"block.diameter_m":1,"drop_height_m":20,"replicate":0}
  nlohmann::json derived;  // derived quantities of this job, e.g. {"froude":40}
  std::size_t point = 0;   // parameter point (all replicates share it), numbered 0.. in plan order
};

// Replicates by precision (spec "replicates": {"min", "max", "target": {"quantity",
// "standard_error"}}); the rule is in adaptive_replicates.hpp.
struct ReplicateTarget {
  std::int64_t min = 3, max = 3;
  std::string quantity;       // br | d50_m | h_over_d50 | n_fragments | largest_fragment_fraction | result.KEY
  double standard_error = 0;  // of the mean over a point's replicates, in the quantity's unit
  // "incidence": a two-outcome rule (the block fragments or not). Set: the Wilson half-width
  // target of the incidence, and `standard_error` applies to the fragmented replicates only.
  // Defaults: sweep.schema.json (parseIncidence reads them).
  struct Incidence {
    double half_width = 0;
    double fragmented_share = 0;      // largest piece / block below it: fragmented
    std::int64_t min_fragmented = 0;  // before the standard error over them is required
  };
  std::optional<Incidence> incidence;
};

// The spec's "replicates.incidence" object with the schema's defaults filled in (validated input).
ReplicateTarget::Incidence parseIncidence(const nlohmann::json& incidence);

// A parameter point of the plan: its scene without seed (what replicate seeds derive from).
struct PlanPoint {
  nlohmann::json scene;   // canonical, no "seed"
  nlohmann::json params;  // swept values without "replicate"
};

// A validated, expanded sweep spec. Building one touches no file other than reading the spec
// and its base scene, so a bad spec leaves every store untouched.
struct SweepPlan {
  std::string name;
  nlohmann::json spec;           // the spec with its base scene inlined (self-contained)
  std::string spec_json;         // canonicalDump(spec)
  std::string spec_hash;         // SHA-256 of spec_json + model version
  std::vector<PlannedJob> jobs;  // in grid order (first axis slowest), replicates innermost
  std::size_t grid_jobs = 0;     // jobs before constraints
  // Replicates by precision: `jobs` holds each point's first `min` replicates; make_replicate
  // builds replicate r of point p exactly as planSweep would (seed, params, derived, job id).
  std::optional<ReplicateTarget> adaptive;
  std::vector<PlanPoint> points;  // index = PlannedJob::point
  std::function<PlannedJob(std::size_t point, std::int64_t replicate)> make_replicate;
  // Values that look like another unit (common/unit_warnings.hpp), at their place in the spec:
  // the base scene or the swept value; each once. The callers print them.
  std::vector<common::UnitWarning> warnings;
};

// Validates (schema, then semantic rules) and expands. Throws common::InputError naming the JSON
// path of the spec ("$.parameters[1].range.num") and the rule broken. What would fail every job is
// refused here, before a store is touched: every point's scene passes the engine's own checks
// (engine::checkScene: materials, set-up), and a rockfall scene needs a breakage block (without
// one no block breaks and the charts, report, predict and export have nothing to show).
SweepPlan planSweep(const nlohmann::json& spec, const std::filesystem::path& spec_dir);
SweepPlan planSweepFile(const std::filesystem::path& spec_path);

}  // namespace rocksweep::sweep
