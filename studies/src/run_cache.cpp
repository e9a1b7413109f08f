#include <rocksweep/studies/run_cache.hpp>

#include <rocksweep/common/canonical_json.hpp>
#include <rocksweep/common/input_error.hpp>
#include <rocksweep/common/output_paths.hpp>
#include <rocksweep/common/sha256.hpp>
#include <rocksweep/engine/version.hpp>

#include <cmath>
#include <limits>
#include <stdexcept>

#include <SQLiteCpp/Database.h>
#include <SQLiteCpp/Statement.h>
#include <SQLiteCpp/Transaction.h>
#include <sqlite3.h>

namespace rocksweep::studies {
namespace {

using common::InputError;
using nlohmann::json;

// PRAGMA application_id of a run cache ("RSRC"): tells our file from any other SQLite file (a
// sweep store included) before anything is written to it.
constexpr int kApplicationId = 0x52535243;
constexpr int kSchemaVersion = 1;  // PRAGMA user_version
constexpr const char* kSchema = R"sql(
CREATE TABLE runs(key TEXT PRIMARY KEY, model_version TEXT NOT NULL, source_commit TEXT NOT NULL,
  outcome_json TEXT NOT NULL, finished_at TEXT NOT NULL);
)sql";

// JSON has no NaN or infinity (nlohmann would write null): they are spelled as strings.
json exactNumber(double v) {
  if (std::isfinite(v)) return v;
  if (std::isnan(v)) return "NaN";
  return v > 0 ? "Infinity" : "-Infinity";
}

double numberOf(const json& v) {
  if (v.is_number()) return v.get<double>();
  if (v == "NaN") return std::numeric_limits<double>::quiet_NaN();
  if (v == "Infinity") return std::numeric_limits<double>::infinity();
  if (v == "-Infinity") return -std::numeric_limits<double>::infinity();
  throw std::runtime_error("not a number: " + v.dump());
}

}  // namespace

std::string runCacheKey(const json& scene, const json& field_case, double fragmented_share) {
  const json input = {
      {"scene", scene}, {"case", field_case}, {"fragmented_share", fragmented_share}, {"model_version", engine::kModelVersion}};
  return common::sha256Hex(common::canonicalDump(input));
}

json outcomeJson(const RunOutcome& o) {
  json curve = json::array();
  for (double v : o.curve) curve.push_back(exactNumber(v));
  return {{"ok", o.ok},
          {"failure", o.failure},
          {"fragmented", o.fragmented},
          {"survival_ratio", exactNumber(o.survival_ratio)},
          {"count", exactNumber(o.count)},
          {"largest_m3", exactNumber(o.largest_m3)},
          {"curve", curve},
          {"cpu_s", exactNumber(o.cpu_s)}};
}

RunOutcome outcomeFromJson(const json& j) {
  static const char* const kKeys[] = {"ok", "failure", "fragmented", "survival_ratio", "count", "largest_m3", "curve", "cpu_s"};
  if (!j.is_object() || j.size() != std::size(kKeys)) throw std::runtime_error("not a run outcome: " + j.dump());
  try {
    RunOutcome o;
    o.ok = j.at("ok").get<bool>();
    o.failure = j.at("failure").get<std::string>();
    o.fragmented = j.at("fragmented").get<bool>();
    o.survival_ratio = numberOf(j.at("survival_ratio"));
    o.count = numberOf(j.at("count"));
    o.largest_m3 = numberOf(j.at("largest_m3"));
    for (const json& v : j.at("curve")) o.curve.push_back(numberOf(v));
    o.cpu_s = numberOf(j.at("cpu_s"));
    return o;
  } catch (const json::exception& e) {
    throw std::runtime_error(std::string("not a run outcome: ") + e.what());
  }
}

RunCache::RunCache(const std::filesystem::path& path, const std::string& option) {
  const std::string name = "'" + path.string() + "'";
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InputError(option, name + " is a folder, not a run cache");
  if (!std::filesystem::exists(path, ec)) common::requireOutputFile(path, option);
  try {
    db_ = std::make_unique<SQLite::Database>(path, SQLite::OPEN_READWRITE | SQLite::OPEN_CREATE, 10000);
    // Everything is read and checked before the first write, so a file that is refused is left
    // byte for byte as it was (PRAGMA journal_mode=WAL would rewrite its header).
    if (sqlite3_db_readonly(db_->getHandle(), "main") == 1) throw InputError(option, name + " is not writable");
    const std::string check = db_->execAndGet("PRAGMA quick_check").getString();
    if (check != "ok") throw InputError(option, name + " is a damaged run cache: " + check);
    const int application_id = db_->execAndGet("PRAGMA application_id").getInt();
    const int version = db_->execAndGet("PRAGMA user_version").getInt();
    const int objects = db_->execAndGet("SELECT count(*) FROM sqlite_master").getInt();
    const bool fresh = application_id == 0 && version == 0 && objects == 0;
    if (!fresh && application_id != kApplicationId)
      throw InputError(option, name + " is an SQLite file that is not a rocksweep run cache");
    if (version > kSchemaVersion)
      throw InputError(option, name + " has run-cache schema version " + std::to_string(version) +
                                   ", newer than this rocksweep (" + std::to_string(kSchemaVersion) + "); upgrade rocksweep");
    if (!fresh) {
      SQLite::Statement rows(*db_, "SELECT key, outcome_json FROM runs");
      while (rows.executeStep()) {
        try {
          (void)outcomeFromJson(json::parse(rows.getColumn(1).getString()));
        } catch (const std::exception& e) {
          throw InputError(option, name + " is a damaged run cache: the row of key " + rows.getColumn(0).getString() +
                                       " does not read (" + e.what() + ")");
        }
      }
    }
    db_->exec("PRAGMA journal_mode=WAL");    // a reader never waits for a worker's commit
    db_->exec("PRAGMA synchronous=NORMAL");  // in WAL: a killed process loses no commit
    if (fresh) {
      SQLite::Transaction tx(*db_, SQLite::TransactionBehavior::IMMEDIATE);
      db_->exec(kSchema);
      db_->exec("PRAGMA application_id=" + std::to_string(kApplicationId));
      db_->exec("PRAGMA user_version=" + std::to_string(kSchemaVersion));
      tx.commit();
    }
  } catch (const SQLite::Exception& e) {
    // "file is not a database", "no such table: runs", "unable to open database file", ...
    throw InputError(option, name + " is not a readable rocksweep run cache: " + e.what());
  }
}

RunCache::~RunCache() = default;

std::optional<RunCache::Hit> RunCache::find(const std::string& key) {
  const std::lock_guard lock(mutex_);
  SQLite::Statement q(*db_, "SELECT outcome_json, source_commit FROM runs WHERE key=? AND model_version=?");
  q.bind(1, key);
  q.bind(2, std::string(engine::kModelVersion));
  if (!q.executeStep()) return std::nullopt;
  return Hit{outcomeFromJson(json::parse(q.getColumn(0).getString())), q.getColumn(1).getString()};
}

void RunCache::put(const std::string& key, const RunOutcome& outcome, const std::string& source_commit) {
  const std::lock_guard lock(mutex_);
  SQLite::Transaction tx(*db_, SQLite::TransactionBehavior::IMMEDIATE);
  SQLite::Statement ins(*db_,
                        "INSERT OR REPLACE INTO runs(key, model_version, source_commit, outcome_json, finished_at) "
                        "VALUES(?, ?, ?, ?, strftime('%Y-%m-%dT%H:%M:%fZ', 'now'))");
  ins.bind(1, key);
  ins.bind(2, std::string(engine::kModelVersion));
  ins.bind(3, source_commit);
  ins.bind(4, outcomeJson(outcome).dump());
  ins.exec();
  tx.commit();
}

std::size_t RunCache::size() {
  const std::lock_guard lock(mutex_);
  SQLite::Statement q(*db_, "SELECT count(*) FROM runs WHERE model_version=?");
  q.bind(1, std::string(engine::kModelVersion));
  q.executeStep();
  return static_cast<std::size_t>(q.getColumn(0).getInt64());
}

}  // namespace rocksweep::studies
