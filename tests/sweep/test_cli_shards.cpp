// The real executable: `run --shard K/N` into per-shard stores, a shard killed and resumed, and
// `rocksweep merge` giving the uninterrupted run's store; a refused merge exits 2.
#include "support/cli_run.hpp"
#include "support/files.hpp"
#include "support/specs.hpp"
#include "support/store_rows.hpp"
#include "support/temp_dir.hpp"
#include "support/sweep_plans.hpp"

#include <SQLiteCpp/Database.h>
#include <SQLiteCpp/Statement.h>
#include <rocksweep/sweep/mpi_transport.hpp>

#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <fstream>
#include <thread>

using namespace rocksweep::testing;
using namespace rocksweep::testing;

namespace {

std::vector<std::string> rows(const std::filesystem::path& db) { return rocksweep::testing::storeRows(db); }

long long doneIn(const std::filesystem::path& db) {
  try {
    if (std::filesystem::exists(db)) return countRows(db, "SELECT count(*) FROM jobs WHERE state='done'");
  } catch (const std::exception&) {
  }
  return 0;
}

}  // namespace

TEST(SweepCli, ShardsKilledResumedAndMergedEqualTheUninterruptedRun) {
  TempDir dir;
  writeFile(dir / "spec.json", twoSphereSpec("shards", {.end_time_s = 1.0}));  // 24 jobs, 8 points of 3 replicates, ~40 ms a job
  const auto spec = (dir / "spec.json").string();
  ASSERT_EQ(runCli({"run", spec, "--db", (dir / "full.db").string(), "--workers", "2", "--quiet"}).exit_code, 0);

  const auto s1 = dir / "s1.db", s2 = dir / "s2.db", s3 = dir / "s3.db";
  const auto r1 = runCli({"run", spec, "--shard", "1/3", "--db", s1.string(), "--workers", "2"});
  ASSERT_EQ(r1.exit_code, 0) << r1.output;
  EXPECT_NE(r1.output.find("shard 1/3: 9 of 24 jobs"), std::string::npos) << r1.output;  // points 0, 3, 6
  // Shard 2 is killed mid-run and resumed, as a Slurm array task cut off at its time limit.
  const pid_t pid = startCli({"run", spec, "--shard", "2/3", "--db", s2.string(), "--workers", "1"}, dir / "s2.log");
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (doneIn(s2) < 2 && std::chrono::steady_clock::now() < until) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ASSERT_EQ(kill(pid, SIGKILL), 0);
  EXPECT_EQ(waitCli(pid), 128 + SIGKILL);
  EXPECT_LT(doneIn(s2), 9) << "shard 2 finished before the kill; make the jobs slower";
  const auto resumed = runCli({"run", spec, "--shard", "2/3", "--db", s2.string(), "--workers", "2"});
  ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
  ASSERT_EQ(runCli({"run", spec, "--shard", "3/3", "--db", s3.string(), "--workers", "2", "--quiet"}).exit_code, 0);

  const auto merged = dir / "merged.db";
  const auto m = runCli({"merge", merged.string(), s1.string(), s2.string(), s3.string()});
  ASSERT_EQ(m.exit_code, 0) << m.output;
  EXPECT_NE(m.output.find("24 jobs: 24 done, 0 failed, 0 pending"), std::string::npos) << m.output;
  EXPECT_EQ(rows(merged), rows(dir / "full.db"));  // job ids, states and result bytes
  EXPECT_EQ(runCli({"check", "--db", merged.string()}).exit_code, 0);
  EXPECT_EQ(runCli({"run", spec, "--db", merged.string()}).output.find("running 0 on") != std::string::npos, true);

  // Another spec's shard: refused with exit 2 naming it, the merged store untouched.
  auto other = nlohmann::json::parse(twoSphereSpec("shards", {.end_time_s = 0.01}));
  writeFile(dir / "other.json", other.dump());
  const auto o1 = dir / "o1.db";
  ASSERT_EQ(runCli({"run", (dir / "other.json").string(), "--shard", "1/3", "--db", o1.string(), "--quiet"}).exit_code, 0);
  const auto before = readFile(merged);
  const auto bad = runCli({"merge", merged.string(), s1.string(), o1.string()});
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find(o1.string() + ": is a store of sweep 'shards' with spec_hash"), std::string::npos) << bad.output;
  EXPECT_EQ(readFile(merged), before);
  const auto malformed = runCli({"run", spec, "--shard", "4/3", "--db", (dir / "x.db").string()});
  EXPECT_EQ(malformed.exit_code, 2);
  EXPECT_NE(malformed.output.find("--shard: '4/3': need 1 <= K <= N"), std::string::npos) << malformed.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "x.db"));
}

TEST(SweepCli, ReplicatesByPrecisionUnderMpiEqualTheLocalRun) {
  if (!rocksweep::sweep::mpi::available()) GTEST_SKIP() << "built with ROCKSWEEP_ENABLE_MPI=OFF";
  TempDir dir;
  auto spec = nlohmann::json::parse(std::ifstream(std::filesystem::path(ROCKSWEEP_SOURCE_DIR) / "schemas/examples/smoke.json"));
  spec["name"] = "precision";
  spec["parameters"] = nlohmann::json::array({{{"path", "drop_height_m"}, {"values", {10, 25}}}});
  // A target B_r cannot meet in 4 replicates: both points grow from 2 to the maximum.
  spec["replicates"] = {{"min", 2}, {"max", 4}, {"target", {{"quantity", "br"}, {"standard_error", 1e-6}}}};
  writeFile(dir / "spec.json", spec.dump());
  const auto s = (dir / "spec.json").string();
  const auto local = runCli({"run", s, "--db", (dir / "local.db").string(), "--workers", "2"});
  ASSERT_EQ(local.exit_code, 0) << local.output;
  EXPECT_NE(local.output.find("running 4 (more as points need them)"), std::string::npos) << local.output;
  EXPECT_EQ(rows(dir / "local.db").size(), 8u);
  const auto mpi = runMpi(3, {"run", s, "--db", (dir / "mpi.db").string()});
  ASSERT_EQ(mpi.exit_code, 0) << mpi.output;
  EXPECT_EQ(rows(dir / "mpi.db"), rows(dir / "local.db"));
  const auto status = runCli({"status", "--db", (dir / "mpi.db").string()});
  EXPECT_NE(status.output.find("2 points, 0 met, 2 at the maximum without meeting it"), std::string::npos) << status.output;
}
