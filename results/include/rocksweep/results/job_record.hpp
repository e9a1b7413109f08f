#pragma once
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace rocksweep::results {

// One finished rockfall job as read from the store (scene + result), nothing derived yet.
struct JobRecord {
  std::string job_id;
  double block_diameter_m = 0.0;  // the result's rockfall.block_diameter_m (else the scene's block)
  double drop_height_m = 0.0;     // the result's rockfall.drop_height_m (else the scene's)
  std::uint64_t seed = 0;
  std::string model_version;  // jobs.model_version (set by the store reader; "" elsewhere)
  nlohmann::json params;      // sweep_jobs.params_json (null when the job is in no sweep)
  std::int64_t sweep_id = 0;  // the sweep it was read with (its latest, or the one asked for); 0: none
  nlohmann::json result;      // results.result_json
  std::string scene_variant;  // canonical scene without seed, size, height: groups variants
};

// The record of one job from its scene and result: the block size and drop height the engine
// reports in the result's `rockfall` section (the scene's block and drop_height_m for results
// without one). nullopt when the job is not a rockfall scene. Throws nlohmann::json::exception
// on a malformed scene.
std::optional<JobRecord> makeJobRecord(std::string job_id, const nlohmann::json& scene, nlohmann::json params,
                                       nlohmann::json result);

// A sweep of the store, as far as the charts name it.
struct SweepName {
  std::string name;           // the spec's "name"
  std::string parameter_set;  // the spec's "parameter_set" ("" when it names none)
};

// What a reader of a store (sweep/store_contents.hpp) hands to the charts, predict and reports.
struct StoreContents {
  std::string store;                                 // where the jobs came from (charts.json provenance, messages)
  std::optional<std::int64_t> sweep_id;              // the one sweep read, if restricted
  std::vector<JobRecord> jobs;                       // state 'done', result status "ok", rockfall scenes
  std::size_t skipped_failed = 0;                    // done but result status != "ok"
  std::size_t skipped_not_rockfall = 0;              // scenes without block + drop_height_m
  std::map<std::string, std::size_t> jobs_by_state;  // every job of the store, by state
  std::map<std::int64_t, SweepName> sweeps;          // the sweeps `jobs` were read with, by sweep_id
};

}  // namespace rocksweep::results
