#include <rocksweep/results/store_reader.hpp>

#include <rocksweep/common/input_error.hpp>
#include <rocksweep/common/json_validation.hpp>
#include <rocksweep/common/scene_facts.hpp>

#include <SQLiteCpp/SQLiteCpp.h>

#include <unordered_set>

namespace rocksweep::results {
namespace {

using rocksweep::common::InputError;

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
    return rocksweep::common::parseJsonText(c.getString(), what);
  } catch (const InputError& e) {
    throw InputError("--db", e.what());
  }
}

}  // namespace

std::optional<JobRecord> makeJobRecord(std::string job_id, const nlohmann::json& scene, nlohmann::json params,
                                       nlohmann::json result) {
  if (!scene.is_object() || !scene.contains("drop_height_m")) return std::nullopt;
  JobRecord rec;
  rec.job_id = std::move(job_id);
  const auto rockfall = result.is_object() ? result.find("rockfall") : result.end();
  if (result.is_object() && rockfall != result.end() && rockfall->is_object()) {
    rec.block_diameter_m = rockfall->at("block_diameter_m").get<double>();
    rec.drop_height_m = rockfall->at("drop_height_m").get<double>();
  } else {
    const auto d = common::blockDiameter_m(scene);
    if (!d) return std::nullopt;
    rec.block_diameter_m = *d;
    rec.drop_height_m = scene.at("drop_height_m").get<double>();
  }
  rec.seed = scene.contains("seed") ? scene.at("seed").get<std::uint64_t>() : 0;
  nlohmann::json variant = scene;
  variant.erase("seed");
  variant.erase("drop_height_m");
  if (variant.contains("block")) {
    variant["block"].erase("diameter_m");
    variant["block"].erase("volume_m3");
  }
  rec.scene_variant = variant.dump();  // nlohmann objects are key-sorted: canonical
  rec.params = std::move(params);
  rec.result = std::move(result);
  if (!(rec.block_diameter_m > 0.0 && rec.drop_height_m > 0.0)) return std::nullopt;
  return rec;
}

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
    if (sweep_id) {
      SQLite::Statement sweeps(db, "SELECT sweep_id, coalesce(name, '') FROM sweeps ORDER BY sweep_id");
      std::string list;
      SQLite::Statement linked(db, "SELECT count(*) FROM sweep_jobs WHERE sweep_id=?");
      linked.bind(1, *sweep_id);
      bool found = linked.executeStep() && linked.getColumn(0).getInt64() > 0;
      while (sweeps.executeStep()) {
        found = found || sweeps.getColumn(0).getInt64() == *sweep_id;
        list += (list.empty() ? "" : ", ") + sweeps.getColumn(0).getString() + " (" + sweeps.getColumn(1).getString() + ")";
      }
      if (!found)
        throw InputError("--sweep-id", "store '" + db_path.string() + "' has no sweep " + std::to_string(*sweep_id) +
                                           " (its sweeps: " + (list.empty() ? std::string("none") : list) + ")");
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
      const std::string job_id = q.getColumn(0).getString();
      if (!seen.insert(job_id).second) continue;
      const nlohmann::json scene = parseColumn(q.getColumn(1), "scene_json of job " + job_id);
      nlohmann::json params = parseColumn(q.getColumn(2), "params_json of job " + job_id);
      nlohmann::json result = parseColumn(q.getColumn(3), "result_json of job " + job_id);
      if (!result.is_object() || result.value("status", std::string("ok")) != "ok") {
        ++out.skipped_failed;
        continue;
      }
      try {
        auto rec = makeJobRecord(job_id, scene, std::move(params), std::move(result));
        if (!rec) {
          ++out.skipped_not_rockfall;
          continue;
        }
        out.jobs.push_back(std::move(*rec));
      } catch (const nlohmann::json::exception& e) {
        throw InputError("--db", "scene or result of job " + job_id + ": " + e.what());
      }
    }
  } catch (const SQLite::Exception& e) {
    throw InputError("--db", "'" + db_path.string() + "' is not a readable rocksweep store: " +
                                 e.what());
  }
  return out;
}

}  // namespace rocksweep::results
