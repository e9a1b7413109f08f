#include <rocksweep/results/store_reader.hpp>

#include <rocksweep/engine/input_error.hpp>
#include <rocksweep/engine/json_validation.hpp>

#include <SQLiteCpp/SQLiteCpp.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <unordered_set>

namespace rocksweep::results {
namespace {

using rocksweep::engine::InputError;

// The store contract's read query (shared with the sweep engineer; see results/README.md).
constexpr const char* kDoneJobsQuery =
    "SELECT j.job_id, j.scene_json, s.params_json, r.result_json, s.sweep_id FROM jobs j "
    "JOIN results r USING(job_id) LEFT JOIN sweep_jobs s USING(job_id) WHERE j.state='done' "
    "ORDER BY j.job_id";

nlohmann::json parseColumn(const SQLite::Column& c, const std::string& what) {
  if (c.isNull()) return nullptr;
  // The same size/depth limits as every other JSON input (a damaged store's 10^5-deep scene would
  // overflow the stack later); the error names the store option.
  try {
    return rocksweep::engine::parseJsonText(c.getString(), what);
  } catch (const InputError& e) {
    throw InputError("--db", e.what());
  }
}

double number(const nlohmann::json& j, const char* key, double fallback) {
  const auto it = j.find(key);
  return (it != j.end() && it->is_number()) ? it->get<double>() : fallback;
}

// Fills the scene-derived fields; false when the scene is not a rockfall scene.
bool readScene(const nlohmann::json& scene, JobRecord& rec) {
  if (!scene.is_object() || !scene.contains("block") || !scene.contains("drop_height_m")) {
    return false;
  }
  const nlohmann::json& block = scene.at("block");
  if (block.contains("diameter_m")) {
    rec.block_diameter_m = block.at("diameter_m").get<double>();
  } else if (block.contains("volume_m3")) {
    rec.block_diameter_m = std::cbrt(6.0 * block.at("volume_m3").get<double>() / std::numbers::pi);
  } else {
    return false;
  }
  rec.drop_height_m = scene.at("drop_height_m").get<double>();
  rec.gravity_m_s2 = number(scene, "gravity_m_s2", 9.81);
  rec.seed = scene.contains("seed") ? scene.at("seed").get<std::uint64_t>() : 0;
  if (const auto b = scene.find("breakage"); b != scene.end() && b->is_object()) {
    const double absolute_m = number(*b, "d_min_m", 0.00025);  // schema default
    const double relative = number(*b, "d_min_fraction", 0.0);
    rec.min_fragment_size_m = std::max(absolute_m, relative * rec.block_diameter_m);
  }
  nlohmann::json variant = scene;
  variant.erase("seed");
  variant.erase("drop_height_m");
  variant["block"].erase("diameter_m");
  variant["block"].erase("volume_m3");
  rec.scene_variant = variant.dump();  // nlohmann objects are key-sorted: canonical
  return rec.block_diameter_m > 0.0 && rec.drop_height_m > 0.0;
}

}  // namespace

StoreContents readStore(const std::filesystem::path& db_path,
                        std::optional<std::int64_t> sweep_id) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(db_path, ec)) {
    throw InputError("--db", "no store at '" + db_path.string() + "'");
  }
  StoreContents out;
  try {
    SQLite::Database db(db_path.string(), SQLite::OPEN_READONLY);
    db.setBusyTimeout(5000);  // a sweep may be writing right now (WAL lets us read meanwhile)
    const int version = db.execAndGet("PRAGMA user_version").getInt();
    if (version != kStoreSchemaVersion) {
      throw InputError("--db", "'" + db_path.string() + "' has store schema version " +
                                   std::to_string(version) + ", this rocksweep reads version " +
                                   std::to_string(kStoreSchemaVersion));
    }
    SQLite::Statement states(db, "SELECT state, COUNT(*) FROM jobs GROUP BY state");
    while (states.executeStep()) {
      out.jobs_by_state[states.getColumn(0).getString()] =
          static_cast<std::size_t>(states.getColumn(1).getInt64());
    }
    SQLite::Statement q(db, kDoneJobsQuery);
    std::unordered_set<std::string> seen;  // a job in several sweeps appears once per sweep
    while (q.executeStep()) {
      if (sweep_id && (q.getColumn(4).isNull() || q.getColumn(4).getInt64() != *sweep_id)) continue;
      JobRecord rec;
      rec.job_id = q.getColumn(0).getString();
      if (!seen.insert(rec.job_id).second) continue;
      const nlohmann::json scene = parseColumn(q.getColumn(1), "scene_json of job " + rec.job_id);
      rec.params = parseColumn(q.getColumn(2), "params_json of job " + rec.job_id);
      rec.result = parseColumn(q.getColumn(3), "result_json of job " + rec.job_id);
      if (!rec.result.is_object() || rec.result.value("status", std::string("ok")) != "ok") {
        ++out.skipped_failed;
        continue;
      }
      try {
        if (!readScene(scene, rec)) {
          ++out.skipped_not_rockfall;
          continue;
        }
      } catch (const nlohmann::json::exception& e) {
        throw InputError("--db", "scene_json of job " + rec.job_id + ": " + e.what());
      }
      out.jobs.push_back(std::move(rec));
    }
  } catch (const SQLite::Exception& e) {
    throw InputError("--db", "'" + db_path.string() + "' is not a readable rocksweep store: " +
                                 e.what());
  }
  return out;
}

}  // namespace rocksweep::results
