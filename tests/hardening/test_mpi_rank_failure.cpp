// Under MPI a worker rank that dies (kill -9) takes the whole job down: Open MPI's default error
// handling (errors are fatal, and mpirun aborts every rank when one exits abnormally) ends the run.
// The store, written only by rank 0 in committed transactions, keeps every finished result; the
// next run (MPI or local) re-queues the jobs left running and ends with the uninterrupted store.
#include "support/cli_run.hpp"
#include "support/files.hpp"
#include "support/specs.hpp"
#include "support/store_rows.hpp"
#include "support/temp_dir.hpp"

#include <gtest/gtest.h>

#include <csignal>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <thread>

#include <dirent.h>
#include <unistd.h>

using namespace rocksweep::testing;

namespace {

std::string procFile(pid_t pid, const char* name) {
  std::ifstream f("/proc/" + std::to_string(pid) + "/" + name, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

// The pid of the process running rocksweep on `db` as MPI rank `rank` (0 if none yet).
pid_t findRank(const std::filesystem::path& db, int rank) {
  DIR* d = opendir("/proc");
  if (!d) return 0;
  pid_t found = 0;
  while (dirent* e = readdir(d)) {
    const pid_t pid = static_cast<pid_t>(std::atoi(e->d_name));
    if (pid <= 0) continue;
    const std::string cmd = procFile(pid, "cmdline");
    if (cmd.find(db.string()) == std::string::npos || cmd.find("mpirun") != std::string::npos) continue;
    const std::string env = procFile(pid, "environ");
    if (env.find(std::string("OMPI_COMM_WORLD_RANK=") + std::to_string(rank) + '\0') != std::string::npos) {
      found = pid;
      break;
    }
  }
  closedir(d);
  return found;
}

long long doneCount(const std::filesystem::path& db) {
  return std::max(0LL, tryCountRows(db, "SELECT count(*) FROM jobs WHERE state='done'"));
}

}  // namespace

TEST(MpiRankFailure, KilledWorkerRankAbortsTheJobAndTheNextRunResumesWithNothingLost) {
  if (std::system("command -v mpirun >/dev/null 2>&1") != 0) GTEST_SKIP() << "no mpirun";
  TempDir dir;
  const auto spec = dir / "spec.json";
  writeFile(spec, twoSphereSpec("mpi-kill",
                                {.velocities = 10, .radii = 1, .replicates = 3, .end_time_s = 0.3}));  // 30 jobs of 300k steps
  const auto clean = dir / "clean.db", db = dir / "mpi.db";
  ASSERT_EQ(runCli({"run", spec.string(), "--db", clean.string(), "--workers", "2", "--quiet"}).exit_code, 0);
  const auto expected = storeRows(clean);

  // Inherited by both mpirun calls below (CI runs as root).
  setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 1);
  setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 1);
  setenv("OMPI_MCA_rmaps_base_oversubscribe", "1", 1);
  const std::string cmd = "mpirun -n 3 --oversubscribe '" + std::string(ROCKSWEEP_BINARY) + "' run '" + spec.string() +
                          "' --db '" + db.string() + "' --quiet > '" + (dir / "mpi.log").string() + "' 2>&1";
  const auto t0 = std::chrono::steady_clock::now();
  std::thread mpi([&] { (void)std::system(cmd.c_str()); });
  pid_t victim = 0;
  while (std::chrono::steady_clock::now() - t0 < std::chrono::seconds(60)) {
    if (doneCount(db) >= 3 && (victim = findRank(db, 2)) != 0) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_NE(victim, 0) << "rank 2 never showed up:\n" << readFile(dir / "mpi.log");
  const long long done_at_kill = doneCount(db);
  ASSERT_EQ(kill(victim, SIGKILL), 0);
  mpi.join();  // mpirun returns once Open MPI has torn the job down
  const double teardown_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const std::string log = readFile(dir / "mpi.log");
  std::printf("[mpi] killed rank 2 (pid %d) with %lld/30 done; mpirun returned after %.2f s; log:\n%s\n", victim, done_at_kill,
              teardown_s, log.substr(0, 600).c_str());
  EXPECT_EQ(findRank(db, 0), 0) << "rank 0 outlived the job";
  EXPECT_EQ(findRank(db, 1), 0) << "rank 1 outlived the job";
  const long long done_after = doneCount(db);
  EXPECT_LT(done_after, 30) << "the job was not aborted";
  EXPECT_GE(done_after, done_at_kill);
  const auto check = runCli({"check", "--db", db.string()});
  EXPECT_EQ(check.exit_code, 0) << check.output;

  // Resume under MPI; the result bytes equal the uninterrupted local run's.
  const auto resumed =
      runProgram("mpirun", {"-n", "3", "--oversubscribe", ROCKSWEEP_BINARY, "run", spec.string(), "--db", db.string()});
  ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
  EXPECT_NE(resumed.output.find("re-queued"), std::string::npos) << resumed.output;
  EXPECT_EQ(storeRows(db), expected);
  EXPECT_EQ(runCli({"check", "--db", db.string()}).exit_code, 0);
}
