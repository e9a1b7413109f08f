// The real executable: SIGKILL mid-sweep and resume, worker counts and MPI, the store lock,
// Ctrl-C, editing a spec, and the HDF5 export.
#include "support/cli_run.hpp"
#include "support/files.hpp"
#include "support/specs.hpp"
#include "support/store_rows.hpp"
#include "support/temp_dir.hpp"
#include "support/sweep_plans.hpp"

#include <rocksweep/sweep/mpi_transport.hpp>
#include <rocksweep/sweep/store_lock.hpp>

#include <gtest/gtest.h>
#include <hdf5.h>

#include <chrono>
#include <csignal>
#include <thread>

using nlohmann::json;
using namespace rocksweep::testing;
using namespace rocksweep::testing;

namespace {

// Polls the store (read-only, as `status` does) until `done` jobs are done or `timeout` passes.
bool waitForDone(const std::filesystem::path& db, long long done, std::chrono::seconds timeout) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < until) {
    try {
      if (std::filesystem::exists(db) && countRows(db, "SELECT count(*) FROM jobs WHERE state='done'") >= done) return true;
    } catch (const std::exception&) {
      // The store may not have its tables yet.
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

}  // namespace

TEST(SweepCli, SigkillMidSweepThenResumeEqualsUninterruptedRun) {
  TempDir dir;
  writeFile(dir / "spec.json", twoSphereSpec("resume", {.end_time_s = 1.0}));  // 10^6 steps, ~40 ms per job, 24 jobs
  const auto clean = dir / "clean.db", killed = dir / "killed.db";
  ASSERT_EQ(runCli({"run", (dir / "spec.json").string(), "--db", clean.string(), "--workers", "2", "--quiet"}).exit_code, 0);

  const pid_t pid = startCli({"run", (dir / "spec.json").string(), "--db", killed.string(), "--workers", "1"}, dir / "run.log");
  ASSERT_TRUE(waitForDone(killed, 3, std::chrono::seconds(60)));
  ASSERT_EQ(kill(pid, SIGKILL), 0);
  EXPECT_EQ(waitCli(pid), 128 + SIGKILL);
  const long long done_at_kill = countRows(killed, "SELECT count(*) FROM jobs WHERE state='done'");
  EXPECT_LT(done_at_kill, 24) << "the run finished before the kill; make the jobs slower";
  EXPECT_EQ(countRows(killed, "SELECT count(*) FROM jobs WHERE state='done' AND job_id NOT IN (SELECT job_id FROM results)"), 0);

  const auto resumed = runCli({"run", (dir / "spec.json").string(), "--db", killed.string(), "--workers", "2"});
  ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
  EXPECT_NE(resumed.output.find("running " + std::to_string(24 - done_at_kill)), std::string::npos) << resumed.output;

  const auto a = doneResults(clean), b = doneResults(killed);
  ASSERT_EQ(a.size(), 24u);
  EXPECT_EQ(a, b);  // identical result_json bytes, none lost
  for (const auto& db : {clean, killed}) {
    EXPECT_EQ(countRows(db, "SELECT count(*) FROM results"), 24);  // no duplicates
    EXPECT_EQ(countRows(db, "SELECT count(*) FROM sweep_jobs"), 24);
    EXPECT_EQ(countRows(db, "SELECT count(*) FROM jobs WHERE state != 'done'"), 0);
  }
  const auto check = runCli({"check", "--db", killed.string()});
  EXPECT_EQ(check.exit_code, 0) << check.output;
}

TEST(SweepCli, OneWorkerManyWorkersAndMpiStoreIdenticalResults) {
  if (!rocksweep::sweep::mpi::available()) GTEST_SKIP() << "built with ROCKSWEEP_ENABLE_MPI=OFF";
  TempDir dir;
  writeFile(dir / "spec.json", twoSphereSpec("same", {.end_time_s = 0.2}));
  const auto spec = (dir / "spec.json").string();
  ASSERT_EQ(runCli({"run", spec, "--db", (dir / "w1.db").string(), "--workers", "1", "--quiet"}).exit_code, 0);
  ASSERT_EQ(runCli({"run", spec, "--db", (dir / "w4.db").string(), "--workers", "4", "--quiet"}).exit_code, 0);
  const auto mpi = runMpi(3, {"run", spec, "--db", (dir / "mpi.db").string()});
  ASSERT_EQ(mpi.exit_code, 0) << mpi.output;
  EXPECT_NE(mpi.output.find("2 MPI worker ranks"), std::string::npos) << mpi.output;
  const auto w1 = doneResults(dir / "w1.db");
  ASSERT_EQ(w1.size(), 24u);
  EXPECT_EQ(w1, doneResults(dir / "w4.db"));
  EXPECT_EQ(w1, doneResults(dir / "mpi.db"));
  EXPECT_EQ(countRows(dir / "mpi.db", "SELECT count(DISTINCT worker) FROM jobs"), 2);  // both worker ranks took jobs
  EXPECT_EQ(countRows(dir / "mpi.db", "SELECT count(*) FROM runs WHERE mode='mpi'"), 1);
}

TEST(SweepCli, MpiBadSpecExitsTwoOnEveryRank) {
  if (!rocksweep::sweep::mpi::available()) GTEST_SKIP() << "built with ROCKSWEEP_ENABLE_MPI=OFF";
  TempDir dir;
  writeFile(dir / "bad.json", R"({"name": "bad", "base_scene": {}, "parameters": [], "replicates": 0})");
  const auto r = runMpi(2, {"run", (dir / "bad.json").string(), "--db", (dir / "b.db").string()});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("$.replicates"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "b.db"));
}

TEST(SweepCli, SecondRunRefusedStatusLiveAndCtrlCStopsCleanly) {
  TempDir dir;
  writeFile(dir / "spec.json", twoSphereSpec("lock", {.end_time_s = 3.0}));
  const auto db = dir / "s.db";
  const pid_t pid = startCli({"run", (dir / "spec.json").string(), "--db", db.string(), "--workers", "1"}, dir / "run.log");
  ASSERT_TRUE(waitForDone(db, 1, std::chrono::seconds(60)));

  const auto second = runCli({"run", (dir / "spec.json").string(), "--db", db.string()});
  EXPECT_NE(second.exit_code, 0);
  EXPECT_NE(second.output.find("is in use by another rocksweep run (pid " + std::to_string(pid)), std::string::npos)
      << second.output;

  const auto status = runCli({"status", "--db", db.string(), "--json"});
  ASSERT_EQ(status.exit_code, 0) << status.output;
  const auto s = json::parse(status.output);
  EXPECT_TRUE(s["run"]["in_progress"].get<bool>());
  EXPECT_GE(s["counts"]["done"].get<int>(), 1);
  EXPECT_EQ(s["counts"]["total"], 24);

  ASSERT_EQ(kill(pid, SIGINT), 0);
  EXPECT_EQ(waitCli(pid), 130);
  EXPECT_EQ(countRows(db, "SELECT count(*) FROM jobs WHERE state='running'"), 0);  // the running job was finished and stored
  EXPECT_EQ(countRows(db, "SELECT count(*) FROM runs WHERE outcome='interrupted'"), 1);
  EXPECT_FALSE(rocksweep::sweep::StoreLock::holder(db).has_value());
  const auto check = runCli({"check", "--db", db.string()});
  EXPECT_EQ(check.exit_code, 0) << check.output;
}

TEST(SweepCli, EditedSpecRunsOnlyNewJobsAndPlanCountsDone) {
  TempDir dir;
  auto spec = json::parse(twoSphereSpec("edit", {.end_time_s = 0.01}));
  writeFile(dir / "spec.json", spec.dump());
  const auto db = (dir / "s.db").string();
  ASSERT_EQ(runCli({"run", (dir / "spec.json").string(), "--db", db, "--quiet"}).exit_code, 0);
  spec["replicates"] = 4;  // 8 new jobs
  writeFile(dir / "spec.json", spec.dump());
  // stdout only: the note that the store holds the spec's earlier version goes to stderr.
  const auto plan =
      runShell("'" + rocksweepBinary() + "' plan '" + (dir / "spec.json").string() + "' --db '" + db + "' --json 2>/dev/null");
  ASSERT_EQ(plan.exit_code, 0) << plan.output;
  const auto p = json::parse(plan.output);
  EXPECT_EQ(p["jobs"], 32);
  EXPECT_EQ(p["states"]["done"], 24);
  EXPECT_EQ(p["states"]["new"], 8);
  const auto r = runCli({"run", (dir / "spec.json").string(), "--db", db});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("running 8 on"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("sweep 1 is an earlier version of this spec"), std::string::npos) << r.output;
  EXPECT_EQ(countRows(db, "SELECT count(*) FROM jobs WHERE state='done'"), 32);
  EXPECT_EQ(countRows(db, "SELECT sum(attempts) FROM jobs"), 32);  // nothing ran twice
}

TEST(SweepCli, ExportWritesOneTablePerQuantity) {
  TempDir dir;
  writeFile(dir / "spec.json", twoSphereSpec("export", {.end_time_s = 0.01}));
  const auto db = (dir / "s.db").string(), h5 = (dir / "out.h5").string();
  ASSERT_EQ(runCli({"run", (dir / "spec.json").string(), "--db", db, "--quiet"}).exit_code, 0);
  const auto r = runCli({"export", "--db", db, "--hdf5", h5});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const hid_t f = H5Fopen(h5.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  auto length = [&](const char* name) -> long long {
    const hid_t d = H5Dopen2(f, name, H5P_DEFAULT);
    if (d < 0) return -1;
    const hid_t sp = H5Dget_space(d);
    hsize_t n = 0;
    H5Sget_simple_extent_dims(sp, &n, nullptr);
    H5Sclose(sp);
    H5Dclose(d);
    return static_cast<long long>(n);
  };
  EXPECT_EQ(length("/jobs/job_id"), 24);
  EXPECT_EQ(length("/parameters/replicate"), 24);
  EXPECT_EQ(length("/parameters/particles[1].radius_m"), 24);
  EXPECT_EQ(length("/summary/n_particles"), 24);
  EXPECT_EQ(length("/psd/offsets"), 25);
  std::vector<double> radius(24);
  const hid_t d = H5Dopen2(f, "/parameters/particles[1].radius_m", H5P_DEFAULT);
  H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, radius.data());
  H5Dclose(d);
  H5Fclose(f);
  for (double x : radius) EXPECT_TRUE(x == 0.01 || x == 0.012) << x;
}

TEST(SweepCli, SecondCtrlCQuitsAtOnceAndTheNextRunFinishes) {
  TempDir dir;
  writeFile(dir / "spec.json", twoSphereSpec("quit", {.end_time_s = 2.0}));  // ~80 ms a job
  const auto db = dir / "s.db";
  const pid_t pid = startCli({"run", (dir / "spec.json").string(), "--db", db.string(), "--workers", "2"}, dir / "run.log");
  ASSERT_TRUE(waitForDone(db, 1, std::chrono::seconds(60)));
  ASSERT_EQ(kill(pid, SIGINT), 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_EQ(kill(pid, SIGINT), 0);
  EXPECT_EQ(waitCli(pid), 130);
  EXPECT_EQ(countRows(db, "SELECT count(*) FROM jobs WHERE state='done' AND job_id NOT IN (SELECT job_id FROM results)"), 0);
  const auto resumed = runCli({"run", (dir / "spec.json").string(), "--db", db.string(), "--workers", "2", "--quiet"});
  ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
  EXPECT_EQ(countRows(db, "SELECT count(*) FROM jobs WHERE state='done'"), 24);
  EXPECT_EQ(runCli({"check", "--db", db.string()}).exit_code, 0);
}

TEST(SweepCli, FailedJobsKeepReasonAndRetryFailedRunsThemAgain) {
  TempDir dir;
  auto spec = json::parse(twoSphereSpec("fail", {.end_time_s = 0.02}));
  spec["base_scene"]["numerics"]["energy_tolerance"] = 1e-12;  // any energy error is a divergence
  writeFile(dir / "spec.json", spec.dump());
  const auto db = (dir / "s.db").string();
  const auto first = runCli({"run", (dir / "spec.json").string(), "--db", db});
  ASSERT_EQ(first.exit_code, 3) << first.output;  // finished, but jobs failed: exit 3
  EXPECT_NE(first.output.find("24 of 24 jobs failed"), std::string::npos) << first.output;
  EXPECT_EQ(countRows(db, "SELECT count(*) FROM jobs WHERE state='failed' AND attempts=1 AND failure_reason LIKE 'energy%'"), 24);
  // Without --retry-failed nothing runs again; with it every failed job runs once more.
  EXPECT_NE(runCli({"run", (dir / "spec.json").string(), "--db", db}).output.find("running 0 on"), std::string::npos);
  const auto retry = runCli({"run", (dir / "spec.json").string(), "--db", db, "--retry-failed"});
  EXPECT_NE(retry.output.find("running 24 on"), std::string::npos) << retry.output;
  EXPECT_EQ(countRows(db, "SELECT count(*) FROM jobs WHERE state='failed' AND attempts=2 AND failure_reason LIKE 'energy%'"), 24);
  const auto status = runCli({"status", "--db", db});
  EXPECT_NE(status.output.find("recent failures:"), std::string::npos) << status.output;
  EXPECT_NE(status.output.find("attempts 2"), std::string::npos) << status.output;
}
