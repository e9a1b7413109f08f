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
  double block_diameter_m = 0.0;   // block.diameter_m, or (6 V / pi)^(1/3) from block.volume_m3
  double drop_height_m = 0.0;      // drop_height_m
  double gravity_m_s2 = 9.81;      // gravity_m_s2 (schema default 9.81)
  // Scene minimum fragment size max(d_min_m, d_min_fraction * d_i); 0 when the scene has no
  // breakage block. Fines (finer mass) are lumped at this size.
  double min_fragment_size_m = 0.0;
  std::uint64_t seed = 0;
  nlohmann::json params;           // sweep_jobs.params_json (null when the job is in no sweep)
  nlohmann::json result;           // results.result_json
  std::string scene_variant;       // canonical scene without seed, size, height: groups variants
};

struct StoreContents {
  std::vector<JobRecord> jobs;        // state 'done', result status "ok", rockfall scenes
  std::size_t skipped_failed = 0;     // done but result status != "ok"
  std::size_t skipped_not_rockfall = 0;  // scenes without block + drop_height_m
  std::map<std::string, std::size_t> jobs_by_state;  // every job of the store, by state
};

// Reads every finished job of the store (read-only; never writes, never runs a simulation).
// `sweep_id` restricts to one sweep. Throws rocksweep::engine::InputError (path "--db") when the
// file is missing, is not a rocksweep store, has another schema version, or holds malformed JSON.
StoreContents readStore(const std::filesystem::path& db_path,
                        std::optional<std::int64_t> sweep_id = std::nullopt);

}  // namespace rocksweep::results
