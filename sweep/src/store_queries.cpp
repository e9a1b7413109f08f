// The Store's read queries for status, check, export and the results readers: every SQL text a
// reader needs lives here, next to the schema it reads (store.cpp).
#include <rocksweep/sweep/store.hpp>

#include <SQLiteCpp/Statement.h>

namespace rocksweep::sweep {
namespace {

std::optional<std::string> text(const SQLite::Column& c) {
  return c.isNull() ? std::nullopt : std::optional<std::string>(c.getString());
}

}  // namespace

std::optional<StoredSweep> Store::sweep(std::int64_t sweep_id) {
  for (auto& s : sweeps())
    if (s.sweep_id == sweep_id) return s;
  return std::nullopt;
}

std::optional<LatestRun> Store::latestRun() {
  SQLite::Statement q(
      *db_,
      "SELECT run_id, coalesce(mode,''), coalesce(workers,0), coalesce(started_at,''), coalesce(finished_at,''), "
      "coalesce(outcome,''), "
      "(julianday(coalesce(finished_at, strftime('%Y-%m-%dT%H:%M:%fZ','now'))) - julianday(started_at)) * 86400.0, "
      "(SELECT count(*) FROM jobs WHERE finished_at >= r.started_at) "
      "FROM runs r ORDER BY run_id DESC LIMIT 1");
  if (!q.executeStep()) return std::nullopt;
  LatestRun r;
  r.run_id = q.getColumn(0).getInt64();
  r.mode = q.getColumn(1).getString();
  r.workers = q.getColumn(2).getInt();
  r.started_at = q.getColumn(3).getString();
  r.finished_at = q.getColumn(4).getString();
  r.outcome = q.getColumn(5).getString();
  r.elapsed_s = q.getColumn(6).getDouble();
  r.jobs_finished = q.getColumn(7).getInt64();
  return r;
}

std::vector<FinishedJob> Store::finishedJobs(std::optional<std::int64_t> sweep_id) {
  // A job in several sweeps is read once, with its link to the latest sweep (or the one asked for).
  const std::string link = sweep_id ? "JOIN sweep_jobs s ON s.job_id = j.job_id AND s.sweep_id = ?1 "
                                    : "LEFT JOIN sweep_jobs s ON s.job_id = j.job_id AND s.sweep_id = "
                                      "(SELECT max(sweep_id) FROM sweep_jobs x WHERE x.job_id = j.job_id) ";
  SQLite::Statement q(*db_,
                      "SELECT j.job_id, j.scene_json, r.result_json, j.model_version, coalesce(s.params_json, '{}'), "
                      "coalesce(s.derived_json, '{}'), j.seed, coalesce(s.sweep_id, 0), coalesce(s.ordinal, 0), "
                      "coalesce(j.wall_time_s, 0) FROM jobs j JOIN results r USING(job_id) " +
                          link + "WHERE j.state = 'done' ORDER BY s.sweep_id, s.ordinal, j.job_id");
  if (sweep_id) q.bind(1, *sweep_id);
  std::vector<FinishedJob> out;
  while (q.executeStep()) {
    FinishedJob f;
    f.job_id = q.getColumn(0).getString();
    f.scene_json = q.getColumn(1).getString();
    f.result_json = q.getColumn(2).getString();
    f.model_version = q.getColumn(3).getString();
    f.params_json = q.getColumn(4).getString();
    f.derived_json = q.getColumn(5).getString();
    f.seed = q.getColumn(6).getInt64();
    f.sweep_id = q.getColumn(7).getInt64();
    f.ordinal = q.getColumn(8).getInt64();
    f.wall_time_s = q.getColumn(9).getDouble();
    out.push_back(std::move(f));
  }
  return out;
}

std::vector<std::string> Store::integrityProblems() {
  SQLite::Statement q(*db_, "PRAGMA integrity_check");
  std::vector<std::string> out;
  while (q.executeStep())
    if (q.getColumn(0).getString() != "ok") out.push_back(q.getColumn(0).getString());
  return out;
}

void Store::forEachSweepLink(const std::function<void(const SweepLink&)>& fn) {
  SQLite::Statement q(
      *db_, "SELECT s.sweep_id, s.job_id, s.params_json, j.scene_json FROM sweep_jobs s LEFT JOIN jobs j USING(job_id)");
  while (q.executeStep())
    fn({q.getColumn(0).getInt64(), q.getColumn(1).getString(), q.getColumn(2).getString(), text(q.getColumn(3))});
}

}  // namespace rocksweep::sweep
