#include <rocksweep/sweep/store.hpp>
#include <rocksweep/sweep/store_check.hpp>
#include <rocksweep/sweep/store_lock.hpp>

#include "support/sweep_plans.hpp"

#include <SQLiteCpp/Database.h>
#include <gtest/gtest.h>

using namespace rocksweep::sweep;
using rocksweep::testing::smallPlan;
using rocksweep::testing::TempDir;

namespace {
JobEvent started(const std::string& id) { return {JobEvent::Kind::Started, id, "w0", utcNow(), {}, {}}; }
JobEvent finished(const std::string& id, bool failed, const std::string& result) {
  JobEvent e{JobEvent::Kind::Finished, id, "w0", utcNow(), {}, {}};
  e.outcome = {id, "w0", failed, failed ? "diverged" : "", result, 0.5};
  return e;
}
}  // namespace

TEST(Store, CreatesVersionedWalSchema) {
  TempDir dir;
  Store store(dir / "s.db", Store::Mode::ReadWrite);
  EXPECT_EQ(store.schemaVersion(), kStoreSchemaVersion);
  EXPECT_EQ(store.database().execAndGet("PRAGMA journal_mode").getString(), "wal");
  // The contract's tables and columns, queried as the results module does.
  EXPECT_NO_THROW(store.database().exec(
      "SELECT j.job_id, j.scene_json, s.params_json, r.result_json FROM jobs j JOIN results r USING(job_id) "
      "LEFT JOIN sweep_jobs s USING(job_id) WHERE j.state='done'"));
}

TEST(Store, RefusesNewerSchemaAndForeignFiles) {
  TempDir dir;
  {
    SQLite::Database db((dir / "new.db").string(), SQLite::OPEN_READWRITE | SQLite::OPEN_CREATE);
    db.exec("PRAGMA user_version=99");
    SQLite::Database other((dir / "other.db").string(), SQLite::OPEN_READWRITE | SQLite::OPEN_CREATE);
    other.exec("CREATE TABLE t(x)");
  }
  EXPECT_THROW(Store(dir / "new.db", Store::Mode::ReadWrite), std::runtime_error);
  EXPECT_THROW(Store(dir / "other.db", Store::Mode::ReadWrite), std::runtime_error);
  EXPECT_THROW(Store(dir / "missing.db", Store::Mode::ReadOnly), std::runtime_error);
  EXPECT_FALSE(std::filesystem::exists(dir / "missing.db"));
}

TEST(Store, RegisterIsIdempotentAndSharesJobsAcrossSweeps) {
  TempDir dir;
  Store store(dir / "s.db", Store::Mode::ReadWrite);
  const auto a = smallPlan(3, 2, "a");
  const auto id1 = store.registerSweep(a);
  EXPECT_EQ(store.registerSweep(a), id1);
  EXPECT_EQ(store.countsByState().at("pending"), 6);
  const auto b = smallPlan(4, 2, "b");  // a superset: 2 new jobs
  const auto id2 = store.registerSweep(b);
  EXPECT_NE(id1, id2);
  EXPECT_EQ(store.countsByState().at("pending"), 8);
  EXPECT_EQ(store.jobsToRun(id2, false).size(), 8u);
  EXPECT_EQ(store.database().execAndGet("SELECT count(*) FROM sweep_jobs").getInt(), 14);
}

TEST(Store, LifecycleRequeueFailureAndRetry) {
  TempDir dir;
  Store store(dir / "s.db", Store::Mode::ReadWrite);
  const auto plan = smallPlan(2, 1);
  const auto sweep = store.registerSweep(plan);
  const std::string a = plan.jobs[0].job_id, b = plan.jobs[1].job_id;
  store.apply({started(a), started(b), finished(a, false, R"({"status":"ok"})")});
  EXPECT_EQ(store.statesOf({a, b}).at(a), "done");
  EXPECT_EQ(store.statesOf({a, b}).at(b), "running");
  EXPECT_EQ(store.requeueRunning(), 1);  // as after kill -9
  auto todo = store.jobsToRun(sweep, false);
  ASSERT_EQ(todo.size(), 1u);
  EXPECT_EQ(todo[0].job_id, b);
  EXPECT_EQ(todo[0].scene_json, plan.jobs[1].scene_json);

  store.apply({started(b), finished(b, true, R"({"status":"failed","failure":"diverged"})")});
  EXPECT_TRUE(store.jobsToRun(sweep, false).empty());
  ASSERT_EQ(store.jobsToRun(sweep, true).size(), 1u);
  auto failures = store.recentFailures(5);
  ASSERT_EQ(failures.size(), 1u);
  EXPECT_EQ(failures[0].reason, "diverged");
  EXPECT_EQ(failures[0].attempts, 2);  // the killed attempt counts too

  store.apply({started(b), finished(b, false, R"({"status":"ok"})")});
  EXPECT_EQ(store.countsByState(sweep).at("done"), 2);
  EXPECT_EQ(store.database().execAndGet("SELECT attempts FROM jobs WHERE job_id='" + b + "'").getInt(), 3);
  EXPECT_TRUE(store.database().execAndGet("SELECT failure_reason FROM jobs WHERE job_id='" + b + "'").isNull());
}

TEST(Store, CheckFindsTamperedRows) {
  TempDir dir;
  const auto path = dir / "s.db";
  const auto plan = smallPlan(3, 1);
  {
    Store store(path, Store::Mode::ReadWrite);
    store.registerSweep(plan);
    std::vector<JobEvent> ev;
    for (const auto& j : plan.jobs) {
      ev.push_back(started(j.job_id));
      ev.push_back(finished(j.job_id, false, R"({"status":"ok","n":1})"));
    }
    store.apply(ev);
  }
  EXPECT_TRUE(checkStore(path)["ok"].get<bool>());
  {
    SQLite::Database db(path.string(), SQLite::OPEN_READWRITE);
    db.exec("UPDATE results SET result_json='{\"status\":\"ok\",\"n\":2}' WHERE job_id='" + plan.jobs[0].job_id + "'");
    db.exec("UPDATE jobs SET scene_json=replace(scene_json, '\"drop_height_m\":2', '\"drop_height_m\":9') WHERE job_id='" +
            plan.jobs[1].job_id + "'");
    db.exec("DELETE FROM results WHERE job_id='" + plan.jobs[2].job_id + "'");
  }
  const auto report = checkStore(path);
  EXPECT_FALSE(report["ok"].get<bool>());
  EXPECT_EQ(report["checks"][1]["problems"], 2);  // sha mismatch + done without result
  EXPECT_EQ(report["checks"][2]["problems"], 1);  // id no longer the scene's hash
  EXPECT_EQ(report["checks"][4]["problems"], 1);  // drop_height_m 9 in the scene, 2 in params_json
}

TEST(StoreLock, SecondHolderRefusedAndReleased) {
  TempDir dir;
  const auto path = dir / "s.db";
  EXPECT_FALSE(StoreLock::holder(path).has_value());
  {
    StoreLock lock(path);
    // flock is per open file description: a second open in this process conflicts like another process.
    EXPECT_THROW(StoreLock second(path), StoreBusy);
    auto who = StoreLock::holder(path);
    ASSERT_TRUE(who.has_value());
    EXPECT_NE(who->find("pid " + std::to_string(getpid())), std::string::npos);
  }
  EXPECT_FALSE(StoreLock::holder(path).has_value());
  EXPECT_NO_THROW(StoreLock again(path));
}
