#pragma once
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace rocksweep::results {

// The SQLite store's schema version this reader understands (`PRAGMA user_version`).
inline constexpr int kStoreSchemaVersion = 1;

// One finished rockfall job as read from the store (scene + result), nothing derived yet.
struct JobRecord {
  std::string job_id;
  double block_diameter_m = 0.0;   // the result's rockfall.block_diameter_m (else the scene's block)
  double drop_height_m = 0.0;      // the result's rockfall.drop_height_m (else the scene's)
  std::uint64_t seed = 0;
  nlohmann::json params;           // sweep_jobs.params_json (null when the job is in no sweep)
  nlohmann::json result;           // results.result_json
  std::string scene_variant;       // canonical scene without seed, size, height: groups variants
};

// The record of one job from its scene and result: the block size and drop height the engine
// reports in the result's `rockfall` section (the scene's block and drop_height_m for results
// without one). nullopt when the job is not a rockfall scene. Throws nlohmann::json::exception
// on a malformed scene.
std::optional<JobRecord> makeJobRecord(std::string job_id, const nlohmann::json& scene, nlohmann::json params,
                                       nlohmann::json result);

struct StoreContents {
  std::vector<JobRecord> jobs;        // state 'done', result status "ok", rockfall scenes
  std::size_t skipped_failed = 0;     // done but result status != "ok"
  std::size_t skipped_not_rockfall = 0;  // scenes without block + drop_height_m
  std::map<std::string, std::size_t> jobs_by_state;  // every job of the store, by state
};

// Reads every finished job of the store (read-only; never writes, never runs a simulation).
// `sweep_id` restricts to one sweep. Throws rocksweep::common::InputError (path "--db") when the
// file is missing, is not a rocksweep store, has another schema version, or holds malformed JSON.
StoreContents readStore(const std::filesystem::path& db_path,
                        std::optional<std::int64_t> sweep_id = std::nullopt);

}  // namespace rocksweep::results
