// The store's metrics table and views (schema 2): written with each result, backfilled when a
// schema-1 store is migrated, and the SQL examples of sweep/STORE.md run by the sqlite3 CLI.
#include <rocksweep/results/job_metrics.hpp>
#include <rocksweep/results/job_record.hpp>
#include <rocksweep/sweep/store.hpp>

#include "support/cli_run.hpp"
#include "support/files.hpp"
#include "support/sweep_plans.hpp"

#include <SQLiteCpp/Database.h>
#include <SQLiteCpp/Statement.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>

using namespace rocksweep::sweep;
using rocksweep::testing::smallPlan;
using rocksweep::testing::TempDir;

namespace {

// A rockfall result in the engine's shape: a 1 m block (2930 kg/m^3) broken into k equal spheres
// of a quarter of its mass in total plus fines, the PSD at 5 sizes.
nlohmann::json rockfallResult(double drop_height_m, int k) {
  const double d_i = 1.0, rho = 2930.0;
  const double block_kg = rho * std::numbers::pi / 6.0;
  const double piece_kg = 0.75 * block_kg / k;
  const double piece_d = std::cbrt(6.0 * piece_kg / rho / std::numbers::pi);
  nlohmann::json frags = nlohmann::json::array();
  for (int i = 0; i < k; ++i) frags.push_back({{"volume_m3", piece_kg / rho}, {"mass_kg", piece_kg}, {"diameter_m", piece_d}});
  nlohmann::json psd = nlohmann::json::array();
  for (double s : {0.01, 0.05, 0.1, 0.5, 1.0}) psd.push_back({{"size_m", s}, {"passing", s >= piece_d ? 1.0 : 0.25}});
  return {{"status", "ok"},
          {"fragments", frags},
          {"fines_mass_kg", 0.25 * block_kg},
          {"psd", psd},
          {"n_fragments", k},
          {"breakage", {{"d_min_m", 0.1 * d_i}}},
          {"rockfall", {{"block_diameter_m", d_i}, {"drop_height_m", drop_height_m}}}};
}

JobEvent finished(const std::string& id, bool failed, const std::string& result) {
  JobEvent e{JobEvent::Kind::Finished, id, "w0", utcNow(), {}, {}};
  e.outcome = {id, "w0", failed, failed ? "diverged" : "", result, 0.5};
  return e;
}

// Runs every job of a 3-height x 2-replicate plan: job i gets 2 + i fragments; the last fails.
std::vector<QueuedJob> fillStore(Store& store) {
  const auto id = store.registerSweep(smallPlan(3, 2, "metrics"));
  const auto jobs = store.jobsToRun(id, false);
  std::vector<JobEvent> events;
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    const double h = nlohmann::json::parse(jobs[i].scene_json).at("drop_height_m").get<double>();
    const bool fail = i + 1 == jobs.size();
    events.push_back(finished(jobs[i].job_id, fail, fail ? "" : rockfallResult(h, 2 + static_cast<int>(i)).dump()));
  }
  store.apply(events);
  return jobs;
}

nlohmann::json expectedMetrics(const QueuedJob& job, Store& store) {
  SQLite::Statement q(store.database(), "SELECT result_json FROM results WHERE job_id=?");
  q.bind(1, job.job_id);
  EXPECT_TRUE(q.executeStep());
  const auto rec = rocksweep::results::makeJobRecord(job.job_id, nlohmann::json::parse(job.scene_json), nullptr,
                                                     nlohmann::json::parse(q.getColumn(0).getString()));
  EXPECT_TRUE(rec.has_value());
  return rocksweep::results::summaryMetrics(*rec);
}

void expectMetricsRows(Store& store, const std::vector<QueuedJob>& jobs) {
  const auto stored = store.storedMetrics();
  ASSERT_EQ(stored.size(), jobs.size() - 1);  // the failed job has none
  for (std::size_t i = 0; i + 1 < jobs.size(); ++i) {
    const auto& row = stored.at(jobs[i].job_id);
    const auto want = expectedMetrics(jobs[i], store);
    for (auto it = want.begin(); it != want.end(); ++it)
      EXPECT_DOUBLE_EQ(row.at(it.key()), it->get<double>()) << it.key() << " of job " << i;
    EXPECT_EQ(row.at("n_fragments"), 2.0 + static_cast<double>(i));
    EXPECT_EQ(row.at("block_diameter_m"), 1.0);
  }
  EXPECT_EQ(stored.count(jobs.back().job_id), 0u);
}

}  // namespace

TEST(StoreMetrics, WrittenWithEachResultAndDroppedWhenAJobFails) {
  TempDir dir;
  Store store(dir / "s.db", Store::Mode::ReadWrite);
  const auto jobs = fillStore(store);
  expectMetricsRows(store, jobs);
  // Every value column of the table is a summaryMetrics key or the record's size and height.
  const auto want = expectedMetrics(jobs[0], store);
  for (auto it = want.begin(); it != want.end(); ++it)
    EXPECT_TRUE(store.storedMetrics().begin()->second.count(it.key())) << it.key();
  // A job retried and failed loses its metrics with its result.
  store.apply({finished(jobs[0].job_id, true, "")});
  EXPECT_EQ(store.storedMetrics().count(jobs[0].job_id), 0u);
  EXPECT_EQ(
      store.database()
          .execAndGet("SELECT count(*) FROM metrics WHERE metrics_version=" + std::to_string(rocksweep::results::kMetricsVersion))
          .getInt(),
      static_cast<int>(jobs.size()) - 2);
}

TEST(StoreMetrics, ASchemaOneStoreIsReadableAndBackfilledByTheNextWriter) {
  TempDir dir;
  std::vector<QueuedJob> jobs;
  {
    Store store(dir / "s.db", Store::Mode::ReadWrite);
    jobs = fillStore(store);
    // Back to what rocksweep 1 left: no metrics table, no views, user_version 1.
    store.database().exec("DROP VIEW v_jobs; DROP VIEW v_psd; DROP VIEW v_fragments; DROP TABLE metrics; PRAGMA user_version=1");
  }
  {
    Store reader(dir / "s.db", Store::Mode::ReadOnly);
    EXPECT_EQ(reader.schemaVersion(), 1);
    EXPECT_TRUE(reader.storedMetrics().empty());
    EXPECT_EQ(reader.finishedJobs().size(), jobs.size() - 1);
  }
  Store store(dir / "s.db", Store::Mode::ReadWrite);
  EXPECT_EQ(store.schemaVersion(), kStoreSchemaVersion);
  expectMetricsRows(store, jobs);
  // Rows of another metrics version are recomputed.
  store.database().exec("UPDATE metrics SET metrics_version = 0, d50_m = -1");
  EXPECT_EQ(store.refreshMetrics(), jobs.size() - 1);
  expectMetricsRows(store, jobs);
  EXPECT_EQ(store.refreshMetrics(), 0u);
}

// The "Views" examples of sweep/STORE.md, run as documented (sqlite3 CLI) on a filled store: each
// query's header must be the columns its `# columns:` line documents.
TEST(StoreMetrics, StoreMdViewExamplesRunWithTheSqlite3Cli) {
  if (rocksweep::testing::runShell("command -v sqlite3").exit_code != 0)
    GTEST_SKIP() << "sqlite3 (Debian package sqlite3) is not installed; scripts/install-deps.sh installs it";
  TempDir dir;
  std::vector<QueuedJob> jobs;
  {
    Store store(dir / "default.db", Store::Mode::ReadWrite);
    jobs = fillStore(store);
  }
  const std::string doc = rocksweep::testing::readFile(std::filesystem::path(ROCKSWEEP_SOURCE_DIR) / "sweep" / "STORE.md");
  const std::string marker = "<!-- tests/sweep/test_store_metrics.cpp runs this block -->";
  const auto at = doc.find(marker);
  ASSERT_NE(at, std::string::npos) << "STORE.md lost its tested examples";
  const auto open = doc.find("```sh\n", at);
  const auto close = doc.find("\n```", open + 6);
  ASSERT_TRUE(open != std::string::npos && close != std::string::npos);
  std::string script = doc.substr(open + 6, close - open - 6);
  std::vector<std::string> headers;
  {
    std::istringstream lines(script);
    for (std::string line; std::getline(lines, line);)
      if (line.rfind("# columns: ", 0) == 0) headers.push_back(line.substr(11));
  }
  ASSERT_GE(headers.size(), 3u);
  const std::string example_db = "out/default.db", test_db = (dir / "default.db").string();
  for (auto p = script.find(example_db); p != std::string::npos; p = script.find(example_db, p + test_db.size()))
    script.replace(p, example_db.size(), test_db);
  rocksweep::testing::writeFile(dir / "examples.sh", "set -eu\n" + script + "\n");
  const auto run = rocksweep::testing::runShell("bash " + (dir / "examples.sh").string() + " 2>&1");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  std::size_t from = 0;
  for (const auto& h : headers) {
    const auto found = run.output.find(h + "\n", from);
    ASSERT_NE(found, std::string::npos) << "header '" << h << "' not printed in order; output:\n" << run.output;
    from = found + h.size();
  }
  // The numbers are the stored ones: B_r of job 0 from v_jobs equals the metrics table's.
  Store store(dir / "default.db", Store::Mode::ReadOnly);
  const double br = store.storedMetrics().at(jobs[0].job_id).at("relative_breakage");
  const auto q = rocksweep::testing::runShell("sqlite3 " + (dir / "default.db").string() +
                                              " \"SELECT relative_breakage FROM v_jobs WHERE job_id='" + jobs[0].job_id + "'\"");
  EXPECT_NEAR(std::stod(q.output), br, 1e-13 * br) << q.output;  // the CLI prints 15 digits
  // v_psd: one row per stored PSD point of every done job.
  const auto n = rocksweep::testing::runShell("sqlite3 " + (dir / "default.db").string() + " \"SELECT count(*) FROM v_psd\"");
  EXPECT_EQ(n.output, std::to_string(5 * (jobs.size() - 1)) + "\n");
}
