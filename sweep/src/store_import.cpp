// The Store's queries for `rocksweep merge` (reading a sweep's rows whole and writing them into
// another store), for replicates by precision (what the store holds of a list of jobs) and for
// `check` (every job).
#include <rocksweep/sweep/store.hpp>

#include <SQLiteCpp/Statement.h>
#include <SQLiteCpp/Transaction.h>

namespace rocksweep::sweep {
namespace {

std::optional<std::string> text(const SQLite::Column& c) {
  return c.isNull() ? std::nullopt : std::optional<std::string>(c.getString());
}
template <class T>
void bindOpt(SQLite::Statement& st, int i, const std::optional<T>& v) {
  if (v)
    st.bind(i, *v);
  else
    st.bind(i);
}

// The jobs + results columns of a StoredJob, in the order jobFromRow reads them.
constexpr const char* kJobColumns =
    "j.job_id, j.scene_json, j.model_version, j.seed, j.state, j.attempts, j.worker, j.started_at, j.finished_at, j.wall_time_s, "
    "j.failure_reason, r.result_json, r.result_sha256";
constexpr int kJobColumnCount = 13;

StoredJob jobFromRow(SQLite::Statement& q) {
  StoredJob j;
  j.job_id = q.getColumn(0).getString();
  j.scene_json = q.getColumn(1).getString();
  j.model_version = q.getColumn(2).getString();
  j.seed = q.getColumn(3).getInt64();
  j.state = q.getColumn(4).getString();
  j.attempts = q.getColumn(5).getInt();
  j.worker = text(q.getColumn(6));
  j.started_at = text(q.getColumn(7));
  j.finished_at = text(q.getColumn(8));
  if (!q.getColumn(9).isNull()) j.wall_time_s = q.getColumn(9).getDouble();
  j.failure_reason = text(q.getColumn(10));
  j.result_json = text(q.getColumn(11));
  j.result_sha256 = text(q.getColumn(12));
  return j;
}

}  // namespace

std::vector<StoredSweep> Store::sweeps() {
  SQLite::Statement q(*db_,
                      "SELECT sweep_id, coalesce(name,''), spec_json, coalesce(spec_hash,''), coalesce(created_at,'') FROM "
                      "sweeps ORDER BY sweep_id");
  std::vector<StoredSweep> out;
  while (q.executeStep())
    out.push_back({q.getColumn(0).getInt64(), q.getColumn(1).getString(), q.getColumn(2).getString(), q.getColumn(3).getString(),
                   q.getColumn(4).getString()});
  return out;
}

std::vector<StoredJob> Store::sweepJobs(std::int64_t sweep_id) {
  SQLite::Statement q(*db_, std::string("SELECT ") + kJobColumns +
                                ", s.params_json, s.derived_json, s.ordinal FROM sweep_jobs s JOIN jobs j USING(job_id) "
                                "LEFT JOIN results r USING(job_id) WHERE s.sweep_id=? ORDER BY s.ordinal, j.job_id");
  q.bind(1, sweep_id);
  std::vector<StoredJob> out;
  while (q.executeStep()) {
    StoredJob j = jobFromRow(q);
    j.params_json = q.getColumn(kJobColumnCount).getString();
    j.derived_json = q.getColumn(kJobColumnCount + 1).getString();
    j.ordinal = q.getColumn(kJobColumnCount + 2).getInt64();
    out.push_back(std::move(j));
  }
  return out;
}

void Store::forEachJob(const std::function<void(const StoredJob&)>& fn) {
  SQLite::Statement q(*db_, std::string("SELECT ") + kJobColumns + " FROM jobs j LEFT JOIN results r USING(job_id)");
  while (q.executeStep()) fn(jobFromRow(q));
}

std::vector<StoredRun> Store::sweepRuns(std::int64_t sweep_id) {
  SQLite::Statement q(*db_,
                      "SELECT pid, host, mode, workers, started_at, finished_at, outcome, jobs_done, jobs_failed FROM runs "
                      "WHERE sweep_id=? ORDER BY run_id");
  q.bind(1, sweep_id);
  std::vector<StoredRun> out;
  while (q.executeStep()) {
    StoredRun r;
    if (!q.getColumn(0).isNull()) r.pid = q.getColumn(0).getInt64();
    r.host = text(q.getColumn(1));
    r.mode = text(q.getColumn(2));
    if (!q.getColumn(3).isNull()) r.workers = q.getColumn(3).getInt();
    r.started_at = text(q.getColumn(4));
    r.finished_at = text(q.getColumn(5));
    r.outcome = text(q.getColumn(6));
    r.jobs_done = q.getColumn(7).getInt64();
    r.jobs_failed = q.getColumn(8).getInt64();
    out.push_back(std::move(r));
  }
  return out;
}

void Store::importJobs(std::int64_t sweep_id, const std::vector<StoredJob>& jobs) {
  SQLite::Transaction tx(*db_, SQLite::TransactionBehavior::IMMEDIATE);
  SQLite::Statement add_job(
      *db_, "INSERT OR IGNORE INTO jobs(job_id, scene_json, model_version, seed, state) VALUES(?, ?, ?, ?, 'pending')");
  SQLite::Statement add_link(*db_,
                             "INSERT OR IGNORE INTO sweep_jobs(sweep_id, job_id, params_json, derived_json, ordinal) "
                             "VALUES(?, ?, ?, ?, (SELECT coalesce(max(ordinal), -1) + 1 FROM sweep_jobs WHERE sweep_id=?))");
  SQLite::Statement set_job(*db_,
                            "UPDATE jobs SET state=?, attempts=?, worker=?, started_at=?, finished_at=?, wall_time_s=?, "
                            "failure_reason=? WHERE job_id=?");
  SQLite::Statement put_result(*db_, "INSERT OR REPLACE INTO results(job_id, result_json, result_sha256) VALUES(?, ?, ?)");
  for (const auto& j : jobs) {
    add_job.bind(1, j.job_id);
    add_job.bind(2, j.scene_json);
    add_job.bind(3, j.model_version);
    add_job.bind(4, j.seed);
    add_job.exec();
    add_job.reset();
    add_link.bind(1, sweep_id);
    add_link.bind(2, j.job_id);
    add_link.bind(3, j.params_json);
    add_link.bind(4, j.derived_json);
    add_link.bind(5, sweep_id);
    add_link.exec();
    add_link.reset();
    set_job.bind(1, j.state);
    set_job.bind(2, j.attempts);
    bindOpt(set_job, 3, j.worker);
    bindOpt(set_job, 4, j.started_at);
    bindOpt(set_job, 5, j.finished_at);
    bindOpt(set_job, 6, j.wall_time_s);
    bindOpt(set_job, 7, j.failure_reason);
    set_job.bind(8, j.job_id);
    set_job.exec();
    set_job.reset();
    if (j.result_json) {
      put_result.bind(1, j.job_id);
      put_result.bind(2, *j.result_json);
      bindOpt(put_result, 3, j.result_sha256);
      put_result.exec();
      put_result.reset();
    }
  }
  refreshMetricsInTransaction();
  tx.commit();
}

void Store::importRuns(std::int64_t sweep_id, const std::vector<StoredRun>& runs) {
  SQLite::Transaction tx(*db_, SQLite::TransactionBehavior::IMMEDIATE);
  SQLite::Statement ins(*db_,
                        "INSERT INTO runs(sweep_id, pid, host, mode, workers, started_at, finished_at, outcome, jobs_done, "
                        "jobs_failed) VALUES(?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  for (const auto& r : runs) {
    ins.bind(1, sweep_id);
    bindOpt(ins, 2, r.pid);
    bindOpt(ins, 3, r.host);
    bindOpt(ins, 4, r.mode);
    bindOpt(ins, 5, r.workers);
    bindOpt(ins, 6, r.started_at);
    bindOpt(ins, 7, r.finished_at);
    bindOpt(ins, 8, r.outcome);
    ins.bind(9, r.jobs_done);
    ins.bind(10, r.jobs_failed);
    ins.exec();
    ins.reset();
  }
  tx.commit();
}

std::map<std::string, std::pair<std::string, std::optional<std::string>>> Store::statesAndResults(
    const std::vector<std::string>& job_ids) {
  std::map<std::string, std::pair<std::string, std::optional<std::string>>> out;
  SQLite::Statement q(*db_, "SELECT j.state, r.result_json FROM jobs j LEFT JOIN results r USING(job_id) WHERE j.job_id=?");
  for (const auto& id : job_ids) {
    q.bind(1, id);
    if (q.executeStep()) out[id] = {q.getColumn(0).getString(), text(q.getColumn(1))};
    q.reset();
  }
  return out;
}

}  // namespace rocksweep::sweep
