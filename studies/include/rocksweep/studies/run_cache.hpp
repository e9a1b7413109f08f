#pragma once
// The run cache of a long study (`rocksweep validate --held-out --cache FILE`): one SQLite row per
// finished run, written as soon as the run ends, so a study killed after hours resumes with only
// its runs in flight lost and no run done twice. A row holds the outcome (RunOutcome, every double
// exactly), the engine model version and the source commit of the binary that ran it; its key
// hashes everything the outcome depends on. Rows of another model version are never used.
#include <cstddef>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include <rocksweep/studies/given_fragmentation.hpp>

namespace SQLite {
class Database;
}

namespace rocksweep::studies {

// SHA-256 (64 hex digits) of the canonical JSON (common/canonical_json.hpp) of the full scene given
// to the engine, the field case (its thresholds and curve volumes), the fragmented share and
// engine::kModelVersion: equal keys, equal outcomes (the engine is deterministic).
std::string runCacheKey(const nlohmann::json& scene, const nlohmann::json& field_case, double fragmented_share);

// A RunOutcome as JSON and back, every double bit for bit (finite ones as the shortest decimal that
// round-trips, NaN and the infinities as the strings "NaN", "Infinity", "-Infinity").
// outcomeFromJson throws std::runtime_error on a document of another shape.
nlohmann::json outcomeJson(const RunOutcome& o);
RunOutcome outcomeFromJson(const nlohmann::json& j);

class RunCache {
 public:
  struct Hit {
    RunOutcome outcome;
    std::string source_commit;  // of the binary that ran it
  };

  // Opens the cache at `path`, creating it when missing (its folder must exist). Throws
  // common::InputError naming `option` when the file is unreadable, damaged (a row that does not
  // read included), of a newer cache schema, or an SQLite file that is not a run cache; the file is
  // then left as it was.
  RunCache(const std::filesystem::path& path, const std::string& option);
  ~RunCache();
  RunCache(const RunCache&) = delete;
  RunCache& operator=(const RunCache&) = delete;

  // The row of `key` run under the current engine model version; nullopt when there is none.
  std::optional<Hit> find(const std::string& key);
  // Stores one finished run in its own transaction (replacing a row of the same key). Safe to call
  // from several threads: one connection, one lock.
  void put(const std::string& key, const RunOutcome& outcome, const std::string& source_commit);
  // Rows of the current model version.
  std::size_t size();

 private:
  std::mutex mutex_;
  std::unique_ptr<SQLite::Database> db_;
};

}  // namespace rocksweep::studies
