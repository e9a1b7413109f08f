#include <rocksweep/sweep/local_transport.hpp>
#include <rocksweep/sweep/scheduler.hpp>

#include "support/sweep_plans.hpp"

#include <SQLiteCpp/Statement.h>
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

using namespace rocksweep::sweep;
using rocksweep::testing::fakeResult;
using rocksweep::testing::smallPlan;
using rocksweep::testing::TempDir;

namespace {

// (job_id, state, result_json) of every job, ordered: what must be identical across runs.
std::vector<std::string> dumpStore(Store& store) {
  std::vector<std::string> rows;
  SQLite::Statement q(store.database(),
                      "SELECT j.job_id, j.state, coalesce(r.result_json, ''), coalesce(j.failure_reason, '') "
                      "FROM jobs j LEFT JOIN results r USING(job_id) ORDER BY j.job_id");
  while (q.executeStep())
    rows.push_back(q.getColumn(0).getString() + "|" + q.getColumn(1).getString() + "|" + q.getColumn(2).getString() + "|" +
                   q.getColumn(3).getString());
  return rows;
}

std::vector<std::string> runAll(const std::filesystem::path& db, const SweepPlan& plan, int workers, JobFunction fn) {
  Store store(db, Store::Mode::ReadWrite);
  const auto sweep = store.registerSweep(plan);
  auto transport = makeLocalTransport(workers, std::move(fn));
  const auto summary = runScheduler(store, store.jobsToRun(sweep, false), *transport, {});
  EXPECT_FALSE(summary.interrupted);
  EXPECT_EQ(summary.progress.done + summary.progress.failed, plan.jobs.size());
  return dumpStore(store);
}

}  // namespace

TEST(Scheduler, OneAndManyWorkersStoreIdenticalResults) {
  TempDir dir;
  const auto plan = smallPlan(10, 3);
  const auto one = runAll(dir / "one.db", plan, 1, fakeResult);
  const auto many = runAll(dir / "many.db", plan, 7, fakeResult);
  ASSERT_EQ(one.size(), 30u);
  EXPECT_EQ(one, many);
  for (const auto& row : one) {
    EXPECT_NE(row.find("|done|"), std::string::npos);
    EXPECT_EQ(row.find("wall_time_s"), std::string::npos);  // volatile timing kept out of result_json
  }
}

TEST(Scheduler, FailuresKeepReasonExceptionsIncluded) {
  TempDir dir;
  const auto plan = smallPlan(4, 1);
  auto fn = [](const nlohmann::json& scene) -> nlohmann::json {
    const double h = scene["drop_height_m"].get<double>();
    if (h == 2) throw std::runtime_error("boom");
    if (h == 3) return {{"status", "failed"}, {"failure", "energy blow-up"}};
    return fakeResult(scene);
  };
  const auto rows = runAll(dir / "f.db", plan, 2, fn);
  int failed = 0;
  for (const auto& r : rows)
    if (r.find("|failed|") != std::string::npos) {
      ++failed;
      EXPECT_TRUE(r.find("exception: boom") != std::string::npos || r.find("energy blow-up") != std::string::npos) << r;
    }
  EXPECT_EQ(failed, 2);
}

TEST(Scheduler, StopSignalFinishesRunningJobsAndAssignsNoMore) {
  TempDir dir;
  const auto plan = smallPlan(20, 1);
  Store store(dir / "s.db", Store::Mode::ReadWrite);
  const auto sweep = store.registerSweep(plan);
  std::atomic<int> signals{0};
  std::atomic<int> calls{0};
  auto fn = [&](const nlohmann::json& scene) {
    if (++calls == 3) signals = 1;  // "Ctrl-C" while the third job runs
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    return fakeResult(scene);
  };
  auto transport = makeLocalTransport(2, fn);
  SchedulerOptions opts;
  opts.stop_signals = &signals;
  const auto summary = runScheduler(store, store.jobsToRun(sweep, false), *transport, opts);
  EXPECT_TRUE(summary.interrupted);
  EXPECT_FALSE(summary.abandoned);
  const auto counts = store.countsByState();
  EXPECT_EQ(counts.at("running"), 0);  // every started job was finished and stored
  EXPECT_EQ(counts.at("done"), calls.load());
  EXPECT_LE(counts.at("done"), 4);
  EXPECT_EQ(counts.at("pending"), 20 - counts.at("done"));
  // The next run does only what is missing.
  signals = 0;
  auto t2 = makeLocalTransport(3, fakeResult);
  const auto rest = runScheduler(store, store.jobsToRun(sweep, false), *t2, {});
  EXPECT_EQ(rest.progress.done, static_cast<std::size_t>(20 - calls.load()));
  EXPECT_EQ(store.countsByState().at("done"), 20);
}

TEST(Scheduler, MoreWorkersThanJobsAndNoJobs) {
  TempDir dir;
  const auto plan = smallPlan(2, 1);
  EXPECT_EQ(runAll(dir / "a.db", plan, 16, fakeResult).size(), 2u);
  Store store(dir / "b.db", Store::Mode::ReadWrite);
  auto transport = makeLocalTransport(3, fakeResult);
  EXPECT_EQ(runScheduler(store, {}, *transport, {}).progress.total, 0u);
}

TEST(Scheduler, StoreWriteFailureStopsTheRunAndLosesNothing) {
  TempDir dir;
  const auto plan = smallPlan(30, 1);
  Store store(dir / "s.db", Store::Mode::ReadWrite);
  const auto sweep = store.registerSweep(plan);
  // Simulate the disk filling up after a few results: every later result insert fails.
  store.database().exec(
      "CREATE TRIGGER full BEFORE INSERT ON results WHEN (SELECT count(*) FROM results) >= 5 "
      "BEGIN SELECT RAISE(ABORT, 'database or disk is full (simulated)'); END");
  auto slow = [](const nlohmann::json& scene) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    return fakeResult(scene);
  };
  auto transport = makeLocalTransport(2, slow);
  EXPECT_THROW(runScheduler(store, store.jobsToRun(sweep, false), *transport, {}), std::exception);
  // The failed batch was rolled back as a whole: no job is done without its result.
  EXPECT_EQ(store.database()
                .execAndGet("SELECT count(*) FROM jobs WHERE state='done' AND job_id NOT IN (SELECT job_id FROM results)")
                .getInt(),
            0);
  EXPECT_LT(store.countsByState().at("done"), 30);
  store.database().exec("DROP TRIGGER full");
  // The next run (after freeing space) re-queues and finishes everything.
  store.requeueRunning();
  auto t2 = makeLocalTransport(2, fakeResult);
  runScheduler(store, store.jobsToRun(sweep, false), *t2, {});
  EXPECT_EQ(store.countsByState().at("done"), 30);
}
