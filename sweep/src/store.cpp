#include <rocksweep/sweep/job_id.hpp>

#include <rocksweep/common/sha256.hpp>
#include <rocksweep/sweep/store.hpp>

#include "store_metrics.hpp"

#include <rocksweep/common/input_error.hpp>
#include <rocksweep/engine/version.hpp>

#include <chrono>
#include <cstdio>
#include <ctime>
#include <stdexcept>

#include <unistd.h>

#include <SQLiteCpp/Statement.h>
#include <SQLiteCpp/Transaction.h>
#include <sqlite3.h>

namespace rocksweep::sweep {
namespace {

// Schema migrations: kMigrations[v] takes a store from user_version v to v + 1. Append only.
const char* const kMigrations[] = {
    R"sql(
CREATE TABLE sweeps(sweep_id INTEGER PRIMARY KEY, name TEXT, spec_json TEXT NOT NULL, spec_hash TEXT UNIQUE,
  created_at TEXT);
CREATE TABLE jobs(job_id TEXT PRIMARY KEY, scene_json TEXT NOT NULL, model_version TEXT NOT NULL,
  seed INTEGER NOT NULL,
  state TEXT NOT NULL CHECK(state IN ('pending','running','done','failed')),
  attempts INTEGER NOT NULL DEFAULT 0, worker TEXT, started_at TEXT, finished_at TEXT, wall_time_s REAL,
  failure_reason TEXT);
CREATE TABLE sweep_jobs(sweep_id INTEGER NOT NULL REFERENCES sweeps(sweep_id), job_id TEXT NOT NULL REFERENCES jobs(job_id),
  params_json TEXT NOT NULL, derived_json TEXT NOT NULL DEFAULT '{}', ordinal INTEGER NOT NULL DEFAULT 0,
  PRIMARY KEY(sweep_id, job_id));
CREATE TABLE results(job_id TEXT PRIMARY KEY REFERENCES jobs(job_id), result_json TEXT NOT NULL, result_sha256 TEXT);
CREATE TABLE runs(run_id INTEGER PRIMARY KEY, sweep_id INTEGER REFERENCES sweeps(sweep_id), pid INTEGER, host TEXT,
  mode TEXT, workers INTEGER, started_at TEXT, finished_at TEXT, outcome TEXT, jobs_done INTEGER NOT NULL DEFAULT 0,
  jobs_failed INTEGER NOT NULL DEFAULT 0);
CREATE INDEX jobs_by_state ON jobs(state);
CREATE INDEX jobs_by_finished_at ON jobs(finished_at);
CREATE INDEX sweep_jobs_by_job ON sweep_jobs(job_id);
)sql",
    // 2: per-job metrics (results::summaryMetrics, filled by the writer) and the reading views.
    R"sql(
CREATE TABLE metrics(job_id TEXT PRIMARY KEY REFERENCES jobs(job_id), metrics_version INTEGER NOT NULL,
  block_diameter_m REAL, drop_height_m REAL, froude REAL, relative_breakage REAL, relative_breakage_fractal REAL,
  d50_m REAL, H_over_d50 REAL, fines_fraction REAL, resolved_mass_fraction REAL, n_fragments INTEGER,
  largest_fragment_fraction REAL);
CREATE VIEW v_jobs AS
  SELECT j.job_id, s.sweep_id, w.name AS sweep_name, j.state, j.model_version, CAST(j.seed AS TEXT) AS seed_text,
    json_extract(s.params_json, '$.replicate') AS replicate,
    coalesce(m.block_diameter_m, json_extract(s.params_json, '$."block.diameter_m"')) AS block_diameter_m,
    coalesce(m.drop_height_m, json_extract(s.params_json, '$.drop_height_m')) AS drop_height_m,
    s.params_json, s.derived_json, m.froude, m.relative_breakage, m.relative_breakage_fractal, m.d50_m, m.H_over_d50,
    m.fines_fraction, m.resolved_mass_fraction, m.n_fragments, m.largest_fragment_fraction, j.attempts, j.wall_time_s,
    j.failure_reason
  FROM jobs j
  LEFT JOIN sweep_jobs s ON s.job_id = j.job_id AND s.sweep_id = (SELECT max(x.sweep_id) FROM sweep_jobs x WHERE x.job_id = j.job_id)
  LEFT JOIN sweeps w ON w.sweep_id = s.sweep_id
  LEFT JOIN metrics m ON m.job_id = j.job_id;
CREATE VIEW v_psd AS
  SELECT r.job_id, CAST(p.key AS INTEGER) AS point, json_extract(p.value, '$.size_m') AS size_m,
    json_extract(p.value, '$.passing') AS passing_fraction
  FROM jobs j JOIN results r ON r.job_id = j.job_id, json_each(r.result_json, '$.psd') p
  WHERE j.state = 'done';
)sql",
    // 3: incidence per job (issue 24): survival_ratio (largest piece / block) and fragmented (0/1 at
    // the default fragmented_share); v_jobs shows both.
    R"sql(
ALTER TABLE metrics ADD COLUMN survival_ratio REAL;
ALTER TABLE metrics ADD COLUMN fragmented INTEGER;
UPDATE metrics SET metrics_version = 0;
DROP VIEW v_jobs;
CREATE VIEW v_jobs AS
  SELECT j.job_id, s.sweep_id, w.name AS sweep_name, j.state, j.model_version, CAST(j.seed AS TEXT) AS seed_text,
    json_extract(s.params_json, '$.replicate') AS replicate,
    coalesce(m.block_diameter_m, json_extract(s.params_json, '$."block.diameter_m"')) AS block_diameter_m,
    coalesce(m.drop_height_m, json_extract(s.params_json, '$.drop_height_m')) AS drop_height_m,
    s.params_json, s.derived_json, m.froude, m.relative_breakage, m.relative_breakage_fractal, m.d50_m, m.H_over_d50,
    m.fines_fraction, m.resolved_mass_fraction, m.n_fragments, m.largest_fragment_fraction, m.survival_ratio,
    m.fragmented, j.attempts, j.wall_time_s, j.failure_reason
  FROM jobs j
  LEFT JOIN sweep_jobs s ON s.job_id = j.job_id AND s.sweep_id = (SELECT max(x.sweep_id) FROM sweep_jobs x WHERE x.job_id = j.job_id)
  LEFT JOIN sweeps w ON w.sweep_id = s.sweep_id
  LEFT JOIN metrics m ON m.job_id = j.job_id;
)sql",
    // 4: fragment launch per job (issue 29; results::launchMetrics: NULL for a job that did not
    // break), v_jobs shows them, v_fragments lists every stored fragment with its launch and shape.
    R"sql(
ALTER TABLE metrics ADD COLUMN launch_speed_ratio_mean REAL;
ALTER TABLE metrics ADD COLUMN launch_speed_ratio_median REAL;
ALTER TABLE metrics ADD COLUMN launch_speed_ratio_p90 REAL;
ALTER TABLE metrics ADD COLUMN launch_speed_ratio_max REAL;
ALTER TABLE metrics ADD COLUMN launch_angle_from_normal_mean_deg REAL;
ALTER TABLE metrics ADD COLUMN launch_cone_half_angle_90_deg REAL;
ALTER TABLE metrics ADD COLUMN launch_first_impact_mass_fraction REAL;
ALTER TABLE metrics ADD COLUMN launch_all_speed_ratio_mean REAL;
ALTER TABLE metrics ADD COLUMN launch_all_cone_half_angle_90_deg REAL;
ALTER TABLE metrics ADD COLUMN max_fragment_speed_m_s REAL;
ALTER TABLE metrics ADD COLUMN max_fragment_speed_ratio REAL;
ALTER TABLE metrics ADD COLUMN launch_fracture_fraction REAL;
ALTER TABLE metrics ADD COLUMN launch_fragments_kinetic_fraction REAL;
ALTER TABLE metrics ADD COLUMN launch_dissipated_fraction REAL;
DROP VIEW v_jobs;
CREATE VIEW v_jobs AS
  SELECT j.job_id, s.sweep_id, w.name AS sweep_name, j.state, j.model_version, CAST(j.seed AS TEXT) AS seed_text,
    json_extract(s.params_json, '$.replicate') AS replicate,
    coalesce(m.block_diameter_m, json_extract(s.params_json, '$."block.diameter_m"')) AS block_diameter_m,
    coalesce(m.drop_height_m, json_extract(s.params_json, '$.drop_height_m')) AS drop_height_m,
    s.params_json, s.derived_json, m.froude, m.relative_breakage, m.relative_breakage_fractal, m.d50_m, m.H_over_d50,
    m.fines_fraction, m.resolved_mass_fraction, m.n_fragments, m.largest_fragment_fraction, m.survival_ratio,
    m.fragmented, j.attempts, j.wall_time_s, j.failure_reason,
    m.launch_speed_ratio_mean, m.launch_speed_ratio_median, m.launch_speed_ratio_p90, m.launch_speed_ratio_max, m.launch_angle_from_normal_mean_deg, m.launch_cone_half_angle_90_deg, m.launch_first_impact_mass_fraction, m.launch_all_speed_ratio_mean, m.launch_all_cone_half_angle_90_deg, m.max_fragment_speed_m_s, m.max_fragment_speed_ratio, m.launch_fracture_fraction, m.launch_fragments_kinetic_fraction, m.launch_dissipated_fraction
  FROM jobs j
  LEFT JOIN sweep_jobs s ON s.job_id = j.job_id AND s.sweep_id = (SELECT max(x.sweep_id) FROM sweep_jobs x WHERE x.job_id = j.job_id)
  LEFT JOIN sweeps w ON w.sweep_id = s.sweep_id
  LEFT JOIN metrics m ON m.job_id = j.job_id;
CREATE VIEW v_fragments AS
  SELECT r.job_id, CAST(f.key AS INTEGER) AS fragment, json_extract(f.value, '$.volume_m3') AS volume_m3,
    json_extract(f.value, '$.mass_kg') AS mass_kg, json_extract(f.value, '$.diameter_m') AS diameter_m,
    json_extract(f.value, '$.generation') AS generation, json_extract(f.value, '$.shape') AS shape,
    json_extract(f.value, '$.principal_dimensions_m[0]') AS a_m, json_extract(f.value, '$.principal_dimensions_m[1]') AS b_m,
    json_extract(f.value, '$.principal_dimensions_m[2]') AS c_m,
    json_extract(f.value, '$.launch_velocity_m_s[0]') AS launch_vx_m_s,
    json_extract(f.value, '$.launch_velocity_m_s[1]') AS launch_vy_m_s,
    json_extract(f.value, '$.launch_velocity_m_s[2]') AS launch_vz_m_s,
    json_extract(f.value, '$.launch_speed_m_s') AS launch_speed_m_s, json_extract(f.value, '$.launch_speed_ratio') AS launch_speed_ratio,
    json_extract(f.value, '$.launch_angle_from_normal_deg') AS launch_angle_from_normal_deg,
    json_extract(f.value, '$.launch_azimuth_deg') AS launch_azimuth_deg, json_extract(f.value, '$.launch_time_s') AS launch_time_s,
    json_extract(f.value, '$.launch_free') AS launch_free, json_extract(f.value, '$.first_impact') AS first_impact
  FROM jobs j JOIN results r ON r.job_id = j.job_id, json_each(r.result_json, '$.fragments') f
  WHERE j.state = 'done';
)sql",
};
constexpr int kMigrationCount = static_cast<int>(sizeof(kMigrations) / sizeof(kMigrations[0]));
static_assert(kMigrationCount == kStoreSchemaVersion);

std::string hostName() {
  char buf[256] = {};
  if (gethostname(buf, sizeof buf - 1) != 0) return "unknown";
  return buf;
}

}  // namespace

std::string utcNow() {
  const auto now = std::chrono::system_clock::now();
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count();
  const std::time_t secs = static_cast<std::time_t>(ms / 1000);
  std::tm tm{};
  gmtime_r(&secs, &tm);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900, tm.tm_mon + 1, tm.tm_mday, tm.tm_hour,
                tm.tm_min, tm.tm_sec, static_cast<int>(ms % 1000));
  return buf;
}

// Prepared once per store: a run of 10,000 tiny jobs must not re-parse SQL per event.
struct Store::Statements {
  explicit Statements(SQLite::Database& db)
      : started(db,
                "UPDATE jobs SET state='running', attempts=attempts+1, worker=?, started_at=?, finished_at=NULL, "
                "wall_time_s=NULL WHERE job_id=?"),
        finished(db, "UPDATE jobs SET state=?, worker=?, finished_at=?, wall_time_s=?, failure_reason=? WHERE job_id=?"),
        put_result(db, "INSERT OR REPLACE INTO results(job_id, result_json, result_sha256) VALUES(?, ?, ?)"),
        drop_result(db, "DELETE FROM results WHERE job_id=?"),
        add_job(db, "INSERT OR IGNORE INTO jobs(job_id, scene_json, model_version, seed, state) VALUES(?, ?, ?, ?, 'pending')"),
        add_link(db,
                 "INSERT OR IGNORE INTO sweep_jobs(sweep_id, job_id, params_json, derived_json, ordinal) "
                 "VALUES(?, ?, ?, ?, (SELECT coalesce(max(ordinal), -1) + 1 FROM sweep_jobs WHERE sweep_id=?))"),
        drop_metrics(db, "DELETE FROM metrics WHERE job_id=?"),
        scene_of(db, "SELECT scene_json FROM jobs WHERE job_id=?"),
        put_metrics(db, metricsInsertSql()) {}
  SQLite::Statement started, finished, put_result, drop_result, add_job, add_link, drop_metrics, scene_of, put_metrics;
  // After a failed step (disk full, I/O error) a statement must be reset before its next use.
  void resetAll() noexcept {
    started.tryReset();
    finished.tryReset();
    put_result.tryReset();
    drop_result.tryReset();
    add_job.tryReset();
    add_link.tryReset();
    drop_metrics.tryReset();
    scene_of.tryReset();
    put_metrics.tryReset();
  }
};

Store::Store(const std::filesystem::path& path, Mode mode) {
  const std::string name = "'" + path.string() + "'";
  std::error_code ec;
  if (mode == Mode::ReadOnly && !std::filesystem::exists(path, ec)) throw common::InputError("", "no store at " + name);
  if (std::filesystem::is_directory(path, ec)) throw common::InputError("", name + " is a folder, not a store");
  try {
    // A reader opens read-write too (SQLite falls back to read-only on a write-protected file) and
    // sets query_only: the last connection to close checkpoints the WAL and removes -wal and -shm,
    // which a read-only connection cannot, so `status` or `charts` would leave them behind.
    const int flags = mode == Mode::ReadOnly ? SQLite::OPEN_READWRITE : (SQLite::OPEN_READWRITE | SQLite::OPEN_CREATE);
    db_ = std::make_unique<SQLite::Database>(path, flags, 10000);  // busy_timeout: readers wait for a commit
    if (mode == Mode::ReadOnly) db_->exec("PRAGMA query_only=ON");
    int version = schemaVersion();
    if (version > kStoreSchemaVersion)
      throw common::InputError("", name + " has store schema version " + std::to_string(version) +
                                       ", newer than this rocksweep (" + std::to_string(kStoreSchemaVersion) +
                                       "); upgrade rocksweep");
    if (mode == Mode::ReadWrite) {
      db_->exec("PRAGMA journal_mode=WAL");
      db_->exec("PRAGMA synchronous=NORMAL");
      db_->exec("PRAGMA foreign_keys=ON");
      migrate();
      stmts_ = std::make_unique<Statements>(*db_);
      refreshMetrics();
    } else if (version < 1) {
      // Older schemas stay readable (readers need only version 1's tables); the next writer migrates.
      throw common::InputError("", name + " is not a rocksweep store (user_version " + std::to_string(version) + ")");
    }
  } catch (const SQLite::Exception& e) {
    // A damaged store of ours is a finding (`rocksweep check` reports it, exit 1); anything else
    // ("file is not a database", "unable to open database file") is bad input naming the file.
    if (e.getErrorCode() == SQLITE_CORRUPT) throw std::runtime_error(name + " is a damaged store: " + e.what());
    throw common::InputError("", name + " is not a readable rocksweep store: " + e.what());
  }
}

Store::~Store() = default;

int Store::schemaVersion() { return db_->execAndGet("PRAGMA user_version").getInt(); }

void Store::migrate() {
  SQLite::Transaction tx(*db_, SQLite::TransactionBehavior::IMMEDIATE);
  int version = schemaVersion();
  if (version == 0) {
    // A non-empty file with user_version 0 is someone else's database: do not add our tables to it.
    if (db_->execAndGet("SELECT count(*) FROM sqlite_master").getInt() != 0)
      throw common::InputError("", "'" + db_->getFilename() + "' is an SQLite file that is not a rocksweep store");
  }
  for (; version < kStoreSchemaVersion; ++version) {
    db_->exec(kMigrations[version]);
    db_->exec("PRAGMA user_version=" + std::to_string(version + 1));
  }
  tx.commit();
}

std::int64_t Store::registerSweep(const SweepPlan& plan) {
  SQLite::Transaction tx(*db_, SQLite::TransactionBehavior::IMMEDIATE);
  {
    SQLite::Statement ins(*db_, "INSERT OR IGNORE INTO sweeps(name, spec_json, spec_hash, created_at) VALUES(?, ?, ?, ?)");
    ins.bind(1, plan.name);
    ins.bind(2, plan.spec_json);
    ins.bind(3, plan.spec_hash);
    ins.bind(4, utcNow());
    ins.exec();
  }
  SQLite::Statement get(*db_, "SELECT sweep_id FROM sweeps WHERE spec_hash=?");
  get.bind(1, plan.spec_hash);
  if (!get.executeStep()) throw std::logic_error("sweep row vanished");
  const std::int64_t sweep_id = get.getColumn(0).getInt64();

  SQLite::Statement job(
      *db_, "INSERT OR IGNORE INTO jobs(job_id, scene_json, model_version, seed, state) VALUES(?, ?, ?, ?, 'pending')");
  SQLite::Statement existing(*db_, "SELECT scene_json FROM jobs WHERE job_id=?");
  SQLite::Statement link(
      *db_, "INSERT OR IGNORE INTO sweep_jobs(sweep_id, job_id, params_json, derived_json, ordinal) VALUES(?, ?, ?, ?, ?)");
  std::int64_t ordinal = 0;
  for (const auto& j : plan.jobs) {
    job.bind(1, j.job_id);
    job.bind(2, j.scene_json);
    job.bind(3, engine::kModelVersion);
    job.bind(4, static_cast<std::int64_t>(j.seed));
    if (job.exec() == 0) {
      // Same id already stored: it must be the same scene, or the store is corrupt.
      existing.bind(1, j.job_id);
      existing.executeStep();
      const std::string stored = existing.getColumn(0).getString();
      existing.reset();
      if (stored != j.scene_json)
        throw std::runtime_error("store holds job " + j.job_id + " with a different scene; run `rocksweep check`");
    }
    job.reset();
    link.bind(1, sweep_id);
    link.bind(2, j.job_id);
    link.bind(3, j.params.dump());
    link.bind(4, j.derived.dump());
    link.bind(5, ordinal++);
    link.exec();
    link.reset();
  }
  tx.commit();
  return sweep_id;
}

int Store::requeueRunning() {
  SQLite::Transaction tx(*db_, SQLite::TransactionBehavior::IMMEDIATE);
  const int n = db_->exec("UPDATE jobs SET state='pending' WHERE state='running'");
  tx.commit();
  return n;
}

std::vector<std::string> Store::requeueDamagedResults(std::int64_t sweep_id) {
  SQLite::Transaction tx(*db_, SQLite::TransactionBehavior::IMMEDIATE);
  std::vector<std::string> damaged;
  {
    SQLite::Statement q(*db_,
                        "SELECT j.job_id, r.result_json, r.result_sha256 FROM sweep_jobs s JOIN jobs j USING(job_id) "
                        "LEFT JOIN results r USING(job_id) WHERE s.sweep_id=? AND j.state='done'");
    q.bind(1, sweep_id);
    while (q.executeStep()) {
      const bool missing = q.getColumn(1).isNull();
      if (missing || q.getColumn(2).isNull() || common::sha256Hex(q.getColumn(1).getString()) != q.getColumn(2).getString())
        damaged.push_back(q.getColumn(0).getString());
    }
  }
  SQLite::Statement drop(*db_, "DELETE FROM results WHERE job_id=?");
  SQLite::Statement drop_metrics(*db_, "DELETE FROM metrics WHERE job_id=?");
  SQLite::Statement pend(*db_, "UPDATE jobs SET state='pending' WHERE job_id=?");
  for (const auto& id : damaged) {
    for (auto* st : {&drop, &drop_metrics, &pend}) {
      st->bind(1, id);
      st->exec();
      st->reset();
    }
  }
  tx.commit();
  return damaged;
}

std::vector<QueuedJob> Store::jobsToRun(std::int64_t sweep_id, bool retry_failed) {
  SQLite::Statement q(*db_, std::string("SELECT j.job_id, j.scene_json FROM sweep_jobs s JOIN jobs j USING(job_id) "
                                        "WHERE s.sweep_id=? AND j.state IN ('pending'") +
                                (retry_failed ? ",'failed'" : "") + ") ORDER BY s.ordinal");
  q.bind(1, sweep_id);
  std::vector<QueuedJob> out;
  while (q.executeStep()) out.push_back({q.getColumn(0).getString(), q.getColumn(1).getString()});
  return out;
}

void Store::apply(const std::vector<JobEvent>& events) {
  if (events.empty()) return;
  auto& s = *stmts_;
  s.resetAll();
  SQLite::Transaction tx(*db_, SQLite::TransactionBehavior::IMMEDIATE);
  for (const auto& e : events) {
    if (e.kind == JobEvent::Kind::Added) {
      const NewJob& n = e.added;
      s.add_job.bind(1, n.job_id);
      s.add_job.bind(2, n.scene_json);
      s.add_job.bind(3, engine::kModelVersion);
      s.add_job.bind(4, static_cast<std::int64_t>(n.seed));
      s.add_job.exec();
      s.add_job.reset();
      s.add_link.bind(1, n.sweep_id);
      s.add_link.bind(2, n.job_id);
      s.add_link.bind(3, n.params_json);
      s.add_link.bind(4, n.derived_json);
      s.add_link.bind(5, n.sweep_id);
      s.add_link.exec();
      s.add_link.reset();
      continue;
    }
    if (e.kind == JobEvent::Kind::Started) {
      s.started.bind(1, e.worker);
      s.started.bind(2, e.at_utc);
      s.started.bind(3, e.job_id);
      s.started.exec();
      s.started.reset();
      continue;
    }
    const JobOutcome& o = e.outcome;
    if (!o.result_json.empty()) {
      s.put_result.bind(1, e.job_id);
      s.put_result.bind(2, o.result_json);
      s.put_result.bind(3, common::sha256Hex(o.result_json));
      s.put_result.exec();
      s.put_result.reset();
    } else {
      s.drop_result.bind(1, e.job_id);
      s.drop_result.exec();
      s.drop_result.reset();
    }
    s.finished.bind(1, o.failed ? "failed" : "done");
    s.finished.bind(2, o.worker);
    s.finished.bind(3, e.at_utc);
    s.finished.bind(4, o.wall_time_s);
    if (o.failed)
      s.finished.bind(5, o.failure_reason);
    else
      s.finished.bind(5);
    s.finished.bind(6, e.job_id);
    s.finished.exec();
    s.finished.reset();
    // A done job's metrics are committed with its result; a failed one has none.
    s.drop_metrics.bind(1, e.job_id);
    s.drop_metrics.exec();
    s.drop_metrics.reset();
    if (!o.failed && !o.result_json.empty()) {
      s.scene_of.bind(1, e.job_id);
      if (s.scene_of.executeStep()) {
        const std::string scene = s.scene_of.getColumn(0).getString();
        bindMetricsRow(s.put_metrics, e.job_id, metricsRow(e.job_id, scene, o.result_json));
        s.put_metrics.exec();
        s.put_metrics.reset();
      }
      s.scene_of.reset();
    }
  }
  tx.commit();
}

std::int64_t Store::beginRun(std::int64_t sweep_id, const std::string& mode, int workers) {
  SQLite::Transaction tx(*db_, SQLite::TransactionBehavior::IMMEDIATE);
  SQLite::Statement ins(
      *db_, "INSERT INTO runs(sweep_id, pid, host, mode, workers, started_at, outcome) VALUES(?, ?, ?, ?, ?, ?, 'running')");
  ins.bind(1, sweep_id);
  ins.bind(2, static_cast<std::int64_t>(getpid()));
  ins.bind(3, hostName());
  ins.bind(4, mode);
  ins.bind(5, workers);
  ins.bind(6, utcNow());
  ins.exec();
  const std::int64_t id = db_->getLastInsertRowid();
  tx.commit();
  return id;
}

void Store::endRun(std::int64_t run_id, const std::string& outcome, int done, int failed) {
  SQLite::Transaction tx(*db_, SQLite::TransactionBehavior::IMMEDIATE);
  SQLite::Statement up(*db_, "UPDATE runs SET finished_at=?, outcome=?, jobs_done=?, jobs_failed=? WHERE run_id=?");
  up.bind(1, utcNow());
  up.bind(2, outcome);
  up.bind(3, done);
  up.bind(4, failed);
  up.bind(5, run_id);
  up.exec();
  tx.commit();
}

std::map<std::string, std::string> Store::statesOf(const std::vector<std::string>& job_ids) {
  std::map<std::string, std::string> out;
  SQLite::Statement q(*db_, "SELECT state FROM jobs WHERE job_id=?");
  for (const auto& id : job_ids) {
    q.bind(1, id);
    if (q.executeStep()) out[id] = q.getColumn(0).getString();
    q.reset();
  }
  return out;
}

std::map<std::string, std::int64_t> Store::countsByState(std::optional<std::int64_t> sweep_id) {
  std::map<std::string, std::int64_t> out{{"pending", 0}, {"running", 0}, {"done", 0}, {"failed", 0}};
  SQLite::Statement q(
      *db_, sweep_id ? "SELECT j.state, count(*) FROM sweep_jobs s JOIN jobs j USING(job_id) WHERE s.sweep_id=? GROUP BY j.state"
                     : "SELECT state, count(*) FROM jobs GROUP BY state");
  if (sweep_id) q.bind(1, *sweep_id);
  while (q.executeStep()) out[q.getColumn(0).getString()] = q.getColumn(1).getInt64();
  return out;
}

std::vector<RecentFailure> Store::recentFailures(int limit) {
  SQLite::Statement q(*db_,
                      "SELECT job_id, coalesce(worker,''), coalesce(finished_at,''), coalesce(failure_reason,''), attempts "
                      "FROM jobs WHERE state='failed' ORDER BY finished_at DESC LIMIT ?");
  q.bind(1, limit);
  std::vector<RecentFailure> out;
  while (q.executeStep())
    out.push_back({q.getColumn(0).getString(), q.getColumn(1).getString(), q.getColumn(2).getString(), q.getColumn(3).getString(),
                   q.getColumn(4).getInt()});
  return out;
}

}  // namespace rocksweep::sweep
