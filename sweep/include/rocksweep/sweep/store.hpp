#pragma once
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <SQLiteCpp/Database.h>

#include <rocksweep/sweep/job_event.hpp>
#include <rocksweep/sweep/sweep_spec.hpp>

namespace rocksweep::sweep {

// The SQLite store (schema documented in sweep/STORE.md; PRAGMA user_version = kStoreSchemaVersion).
// WAL journal, synchronous=NORMAL: a crash of the process (kill -9) loses nothing committed; a power
// loss can lose the last few commits, which only sends those jobs back to pending (they are
// recomputed bit-identically), never a half-written result read as done. Every write is one
// BEGIN IMMEDIATE transaction, and a job's result and its `done` state share one.
// Not thread-safe: one thread owns a Store (the writer thread during a run).
inline constexpr int kStoreSchemaVersion = 4;

struct QueuedJob {
  std::string job_id;
  std::string scene_json;
};

// A sweeps row.
struct StoredSweep {
  std::int64_t sweep_id = 0;
  std::string name, spec_json, spec_hash, created_at;
};

// Everything a store holds about one job of a sweep (jobs + sweep_jobs + results rows): what
// `rocksweep merge` moves between stores. Optional fields are SQL NULLs.
struct StoredJob {
  std::string job_id, scene_json, model_version, state, params_json, derived_json;
  std::int64_t seed = 0, ordinal = 0;
  int attempts = 0;
  std::optional<std::string> worker, started_at, finished_at, failure_reason, result_json, result_sha256;
  std::optional<double> wall_time_s;
};

// A runs row (its run_id is renumbered when imported).
struct StoredRun {
  std::optional<std::int64_t> pid;
  std::optional<int> workers;
  std::int64_t jobs_done = 0, jobs_failed = 0;
  std::optional<std::string> host, mode, started_at, finished_at, outcome;
};

struct RecentFailure {
  std::string job_id, worker, finished_at, reason;
  int attempts = 0;
};

// The latest runs row, with how long it ran (so far, if still running) and how many jobs finished
// since it started.
struct LatestRun {
  std::int64_t run_id = 0;
  std::string mode, started_at, finished_at, outcome;  // finished_at "" while running
  int workers = 0;
  double elapsed_s = 0.0;
  std::int64_t jobs_finished = 0;
};

// A finished job as the readers (charts, predict, export, report) take it: one row per done job
// with a result, in its latest sweep (sweep_id 0, params "{}" when it is in none).
struct FinishedJob {
  std::string job_id, scene_json, result_json, model_version, params_json, derived_json;
  std::int64_t seed = 0, sweep_id = 0, ordinal = 0;
  double wall_time_s = 0.0;
};

// A sweep_jobs row with its job's scene (nullopt when the job row is missing), for `check`.
struct SweepLink {
  std::int64_t sweep_id = 0;
  std::string job_id, params_json;
  std::optional<std::string> scene_json;
};

class Store {
 public:
  enum class Mode { ReadOnly, ReadWrite };
  // ReadWrite creates the file if needed and migrates it to kStoreSchemaVersion. Throws
  // common::InputError with an empty path and a message naming the file when it is missing
  // (ReadOnly), a folder, not an SQLite database, someone else's database, or of another schema
  // version; the command adds the option that named the file (cli: storeOption).
  Store(const std::filesystem::path& path, Mode mode);
  ~Store();
  Store(const Store&) = delete;
  Store& operator=(const Store&) = delete;

  // Records the sweep and its jobs (new jobs as pending); returns sweep_id. Idempotent.
  std::int64_t registerSweep(const SweepPlan& plan);
  // Jobs left `running` by a killed run go back to `pending`; returns how many.
  int requeueRunning();
  // Done jobs of the sweep whose result is missing or no longer matches its result_sha256 (a
  // damaged store) lose that result and go back to `pending`, so a damaged result is never read
  // as done; returns their ids. Costs one SHA-256 per done result.
  std::vector<std::string> requeueDamagedResults(std::int64_t sweep_id);
  // The sweep's jobs still to run, in plan order: pending (and failed when retry_failed).
  std::vector<QueuedJob> jobsToRun(std::int64_t sweep_id, bool retry_failed);
  // Applies events in one transaction (group commit).
  void apply(const std::vector<JobEvent>& events);

  std::int64_t beginRun(std::int64_t sweep_id, const std::string& mode, int workers);
  void endRun(std::int64_t run_id, const std::string& outcome, int done, int failed);

  // State of each job id that is in the store (absent ids are not returned).
  std::map<std::string, std::string> statesOf(const std::vector<std::string>& job_ids);
  std::map<std::string, std::int64_t> countsByState(std::optional<std::int64_t> sweep_id = std::nullopt);
  std::vector<RecentFailure> recentFailures(int limit);

  // For `rocksweep merge` (sweep/src/store_import.cpp).
  std::vector<StoredSweep> sweeps();
  std::vector<StoredJob> sweepJobs(std::int64_t sweep_id);  // by ordinal
  std::vector<StoredRun> sweepRuns(std::int64_t sweep_id);
  // Adds jobs the sweep's plan does not list (adaptive replicates) to the sweep as pending, then
  // sets the state, bookkeeping and result of every job in `jobs` as given; one transaction.
  void importJobs(std::int64_t sweep_id, const std::vector<StoredJob>& jobs);
  void importRuns(std::int64_t sweep_id, const std::vector<StoredRun>& runs);
  // State and result_json (if any) of each job id in the store (absent ids are not returned).
  std::map<std::string, std::pair<std::string, std::optional<std::string>>> statesAndResults(
      const std::vector<std::string>& job_ids);
  int schemaVersion();

  // The `metrics` table (schema 2, sweep/STORE.md): one row per done job (NULLs where it is not a
  // rockfall job with an ok result), results::summaryMetrics of its result at results::kMetricsVersion. refreshMetrics() computes
  // the rows that are missing or of another metrics version (run by every ReadWrite open, so a migrated store is backfilled);
  // returns how many it wrote. storedMetrics() reads them (empty before schema 2): job id -> column -> value.
  std::size_t refreshMetrics();
  std::map<std::string, std::map<std::string, double>> storedMetrics();
  // Done jobs whose metrics row is missing or of another metrics version (all of them in a store
  // of schema < 3): what `check` reports and the next ReadWrite open recomputes.
  std::size_t staleMetricsCount();

  // For the readers (sweep/src/store_queries.cpp): status, check, export, charts.
  std::optional<StoredSweep> sweep(std::int64_t sweep_id);
  std::optional<LatestRun> latestRun();
  // Done jobs with a result, ordered by sweep, ordinal, job id; only those of `sweep_id` if given.
  std::vector<FinishedJob> finishedJobs(std::optional<std::int64_t> sweep_id = std::nullopt);
  // SQLite's integrity_check lines other than "ok".
  std::vector<std::string> integrityProblems();
  // Every job (state, scene, result; params empty), and every sweep_jobs row, streamed.
  void forEachJob(const std::function<void(const StoredJob&)>& fn);
  void forEachSweepLink(const std::function<void(const SweepLink&)>& fn);

  // The connection itself, for tests that inspect or damage a store; production code asks the
  // methods above.
  SQLite::Database& database() noexcept { return *db_; }

 private:
  void migrate();
  std::size_t refreshMetricsInTransaction();
  struct Statements;
  std::unique_ptr<SQLite::Database> db_;
  std::unique_ptr<Statements> stmts_;
};

// Current UTC time as ISO 8601 with milliseconds, "2026-12-12T05:00:00.123Z" (julianday() reads it).
std::string utcNow();

}  // namespace rocksweep::sweep
