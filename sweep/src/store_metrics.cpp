// The store's `metrics` table: what results::summaryMetrics makes of each done rockfall job, kept
// beside its result so plain SQL (the v_jobs view) reads B_r, d50 and the rest without the
// results module. The table is derived data: refreshMetrics() can always rebuild it.
#include "store_metrics.hpp"

#include <rocksweep/sweep/store.hpp>

#include <rocksweep/results/job_metrics.hpp>
#include <rocksweep/results/job_record.hpp>
#include <rocksweep/results/launch_metrics.hpp>

#include <exception>
#include <iterator>

#include <SQLiteCpp/Statement.h>
#include <SQLiteCpp/Transaction.h>

namespace rocksweep::sweep {
namespace {

// The metrics table's value columns, in insert order; each is a summaryMetrics key or the record's
// block size and drop height. Schema 2 has the first 11, schema 3 adds survival_ratio and
// fragmented, schema 4 the launch keys (results::launchMetricKeys).
const std::vector<std::string>& valueColumns() {
  static const std::vector<std::string> cols = [] {
    std::vector<std::string> c = {"block_diameter_m",
                                  "drop_height_m",
                                  "froude",
                                  "relative_breakage",
                                  "relative_breakage_fractal",
                                  "d50_m",
                                  "H_over_d50",
                                  "fines_fraction",
                                  "resolved_mass_fraction",
                                  "n_fragments",
                                  "largest_fragment_fraction",
                                  "survival_ratio",
                                  "fragmented"};
    for (const std::string& k : results::launchMetricKeys()) c.push_back(k);
    return c;
  }();
  return cols;
}

std::size_t columnsOfSchema(int schema) {
  if (schema < 3) return 11;
  if (schema < 4) return 13;
  return valueColumns().size();
}

}  // namespace

nlohmann::json metricsRow(const std::string& job_id, const std::string& scene_json, const std::string& result_json) {
  try {
    const auto scene = nlohmann::json::parse(scene_json);
    if (!scene.is_object() || !scene.contains("drop_height_m")) return nlohmann::json::object();  // not a rockfall scene
    auto result = nlohmann::json::parse(result_json);
    if (!result.is_object() || result.value("status", std::string("ok")) != "ok") return nlohmann::json::object();
    const auto rec = results::makeJobRecord(job_id, scene, nullptr, std::move(result));
    if (!rec) return nlohmann::json::object();
    nlohmann::json m = results::summaryMetrics(*rec);
    m["block_diameter_m"] = rec->block_diameter_m;
    m["drop_height_m"] = rec->drop_height_m;
    return m;
  } catch (const std::exception&) {
    // A result the metrics cannot read (no PSD, no fragments) gets a row of NULLs;
    // `charts` reports such a job with its reason.
    return nlohmann::json::object();
  }
}

std::string metricsInsertSql() {
  std::string cols = "job_id, metrics_version", marks = "?, ?";
  for (const std::string& c : valueColumns()) {
    cols += ", " + c;
    marks += ", ?";
  }
  return "INSERT OR REPLACE INTO metrics(" + cols + ") VALUES(" + marks + ")";
}

void bindMetricsRow(SQLite::Statement& put, const std::string& job_id, const nlohmann::json& m) {
  put.bind(1, job_id);
  put.bind(2, results::kMetricsVersion);
  int k = 3;
  for (const std::string& c : valueColumns()) {
    const auto it = m.find(c);
    if (it == m.end() || !it->is_number())
      put.bind(k);
    else if (it->is_number_integer())
      put.bind(k, it->get<std::int64_t>());
    else
      put.bind(k, it->get<double>());
    ++k;
  }
}

std::size_t Store::refreshMetricsInTransaction() {
  SQLite::Statement stale(*db_,
                          "SELECT j.job_id, j.scene_json, r.result_json FROM jobs j JOIN results r USING(job_id) "
                          "LEFT JOIN metrics m USING(job_id) WHERE j.state='done' AND "
                          "(m.job_id IS NULL OR m.metrics_version != ?)");
  stale.bind(1, results::kMetricsVersion);
  SQLite::Statement put(*db_, metricsInsertSql());
  std::size_t written = 0;
  while (stale.executeStep()) {
    const std::string id = stale.getColumn(0).getString();
    bindMetricsRow(put, id, metricsRow(id, stale.getColumn(1).getString(), stale.getColumn(2).getString()));
    put.exec();
    put.reset();
    ++written;
  }
  // Rows of jobs that are no longer done (re-queued, retried and failed) go.
  db_->exec("DELETE FROM metrics WHERE job_id NOT IN (SELECT job_id FROM jobs WHERE state='done')");
  return written;
}

std::size_t Store::refreshMetrics() {
  SQLite::Transaction tx(*db_, SQLite::TransactionBehavior::IMMEDIATE);
  const std::size_t n = refreshMetricsInTransaction();
  tx.commit();
  return n;
}

std::size_t Store::staleMetricsCount() {
  if (schemaVersion() < 3)
    return static_cast<std::size_t>(db_->execAndGet("SELECT count(*) FROM jobs WHERE state='done'").getInt64());
  SQLite::Statement q(*db_,
                      "SELECT count(*) FROM jobs j LEFT JOIN metrics m USING(job_id) WHERE j.state='done' AND "
                      "(m.job_id IS NULL OR m.metrics_version != ?)");
  q.bind(1, results::kMetricsVersion);
  q.executeStep();
  return static_cast<std::size_t>(q.getColumn(0).getInt64());
}

std::map<std::string, std::map<std::string, double>> Store::storedMetrics() {
  std::map<std::string, std::map<std::string, double>> out;
  if (schemaVersion() < 2) return out;
  std::string cols = "job_id";
  // A store of an older schema (read-only, not yet migrated) has only its schema's columns.
  const std::size_t n_cols = columnsOfSchema(schemaVersion());
  for (std::size_t i = 0; i < n_cols; ++i) cols += ", " + valueColumns()[i];
  SQLite::Statement q(*db_, "SELECT " + cols + " FROM metrics");
  while (q.executeStep()) {
    auto& row = out[q.getColumn(0).getString()];
    for (std::size_t i = 0; i < n_cols; ++i) {
      const int k = static_cast<int>(i) + 1;
      if (!q.getColumn(k).isNull()) row[valueColumns()[i]] = q.getColumn(k).getDouble();
    }
  }
  return out;
}

}  // namespace rocksweep::sweep
