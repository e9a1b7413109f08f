// SIGKILL at many random points of a real run (start-up, between and inside commits), resuming after each: the final store must
// equal an uninterrupted run's (job ids, states, result_json bytes), and after every kill `rocksweep check` passes (no done job
// without its complete result) and the done count never goes down.
#include "support/cli_run.hpp"
#include "support/files.hpp"
#include "support/specs.hpp"
#include "support/store_rows.hpp"
#include "support/temp_dir.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <csignal>
#include <random>
#include <thread>

#include <unistd.h>

using namespace rocksweep::testing;

namespace {

// Uniform in [0, 1) from the raw bits (bit-identical everywhere, unlike std::uniform_real_distribution).
double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

}  // namespace

TEST(KillResume, SigkillAtRandomPointsThenResumeEqualsUninterruptedRun) {
  TempDir dir;
  const auto spec = dir / "spec.json";
  writeFile(spec, twoSphereSpec("killed",
                                {.velocities = 10, .radii = 1, .replicates = 3, .end_time_s = 0.2}));  // 30 jobs of 200k steps
  const auto clean = dir / "clean.db", killed = dir / "killed.db";
  const auto c = runCli({"run", spec.string(), "--db", clean.string(), "--workers", "2", "--quiet"});
  ASSERT_EQ(c.exit_code, 0) << c.output;
  const auto expected = storeRows(clean);
  ASSERT_EQ(expected.size(), 30u);

  // Start-up cost of a run with nothing left to do (plan, open, register).
  const auto noop = runCli({"run", spec.string(), "--db", clean.string(), "--workers", "2", "--quiet"});
  ASSERT_EQ(noop.exit_code, 0) << noop.output;
  const double job_s = std::max(1e-3, (c.wall_s - noop.wall_s) / 15.0);  // one job on one of 2 workers
  // Every 4th kill lands at a uniform time in start-up (schema creation, registration, re-queue);
  // the others wait until 1-3 more jobs are done, then kill at a uniform time within the next job
  // (between or inside commits). Seeded, so the kill schedule is the same on every run.
  std::mt19937_64 rng(20261212);
  long long done_before = 0;
  int kills = 0, finished_early = 0, startup_kills = 0;
  constexpr int kKills = 20;
  for (int k = 0; k < kKills; ++k) {
    const bool startup = k % 4 == 0 || done_before >= 28;
    const long long target = done_before + 1 + static_cast<long long>(uniform01(rng) * 3.0);
    const auto delay = std::chrono::microseconds(static_cast<long long>(uniform01(rng) * 1e6 * (startup ? noop.wall_s : job_s)));
    const pid_t pid = startCli({"run", spec.string(), "--db", killed.string(), "--workers", "2", "--quiet"}, dir / "run.log");
    if (!startup) {
      const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(60);
      while (tryCountRows(killed, "SELECT count(*) FROM jobs WHERE state='done'") < target &&
             std::chrono::steady_clock::now() < until)
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    startup_kills += startup;
    std::this_thread::sleep_for(delay);
    ASSERT_EQ(kill(pid, SIGKILL), 0);
    const int rc = waitCli(pid);
    if (rc == 0)
      ++finished_early;
    else
      ASSERT_EQ(rc, 128 + SIGKILL) << readFile(dir / "run.log");
    ++kills;
    if (!std::filesystem::exists(killed)) continue;  // killed before the store was created
    const auto check = runCli({"check", "--db", killed.string()});
    // A store killed before its schema commit has no tables yet: `check` refuses it (exit 1) and
    // the next run creates them; any other store must pass.
    if (countRows(killed, "SELECT count(*) FROM sqlite_master WHERE name='jobs'") == 1) {
      EXPECT_EQ(check.exit_code, 0) << "after kill " << k << " at " << delay.count() << " us:\n" << check.output;
      EXPECT_EQ(countRows(killed,
                          "SELECT count(*) FROM jobs j LEFT JOIN results r USING(job_id) "
                          "WHERE j.state='done' AND r.job_id IS NULL"),
                0);
      const long long done = countRows(killed, "SELECT count(*) FROM jobs WHERE state='done'");
      EXPECT_GE(done, done_before) << "a kill lost committed results";
      done_before = done;
    }
  }
  const auto resumed = runCli({"run", spec.string(), "--db", killed.string(), "--workers", "1", "--quiet"});
  ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
  EXPECT_EQ(storeRows(killed), expected);  // identical ids, states and result bytes: nothing lost
  EXPECT_EQ(countRows(killed, "SELECT count(*) FROM results"), 30);
  EXPECT_EQ(runCli({"check", "--db", killed.string()}).exit_code, 0);
  // Every start of a job counts as an attempt; killed attempts show up there, never as results.
  EXPECT_GE(countRows(killed, "SELECT sum(attempts) FROM jobs"), 30);
  RecordProperty("kills", kills);
  RecordProperty("runs_finished_before_their_kill", finished_early);
  std::printf(
      "[kill-resume] %d kills (%d in start-up, %d runs finished before their kill), clean run %.3f s, no-op run %.3f s, "
      "done before the final resume %lld/30, job starts %lld\n",
      kills, startup_kills, finished_early, c.wall_s, noop.wall_s, done_before,
      countRows(killed, "SELECT sum(attempts) FROM jobs"));
}
