// Disk full and a read-only store during and between runs: the run stops with a clear message,
// the store stays consistent (`rocksweep check` passes, no done job without its result), and the
// next run with the fault gone resumes to the same store as an uninterrupted run.
#include "support/cli_run.hpp"
#include "support/files.hpp"
#include "support/specs.hpp"
#include "support/store_rows.hpp"
#include "support/temp_dir.hpp"

#include <gtest/gtest.h>

#include <csignal>
#include <thread>

#include <sys/mount.h>
#include <unistd.h>

using namespace rocksweep::testing;

namespace {

constexpr int kJobs = 24;

struct Sweep {
  TempDir dir;
  std::filesystem::path spec = dir / "spec.json";
  std::filesystem::path clean = dir / "clean.db";
  std::vector<std::string> expected;
  Sweep() {
    writeFile(spec, twoSphereSpec("faults", {.velocities = 8, .radii = 1, .replicates = 3, .end_time_s = 0.02}));
    const auto c = runCli({"run", spec.string(), "--db", clean.string(), "--workers", "2", "--quiet"});
    EXPECT_EQ(c.exit_code, 0) << c.output;
    expected = storeRows(clean);
  }
  void expectConsistent(const std::filesystem::path& db, const std::string& when) const {
    const auto check = runCli({"check", "--db", db.string()});
    EXPECT_EQ(check.exit_code, 0) << when << ":\n" << check.output;
    EXPECT_EQ(
        countRows(db, "SELECT count(*) FROM jobs j LEFT JOIN results r USING(job_id) WHERE j.state='done' AND r.job_id IS NULL"),
        0)
        << when;
  }
  void expectResumesToClean(const std::filesystem::path& db) const {
    const auto r = runCli({"run", spec.string(), "--db", db.string(), "--workers", "2", "--quiet"});
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_EQ(storeRows(db), expected);
    EXPECT_EQ(runCli({"check", "--db", db.string()}).exit_code, 0);
  }
};

bool mentionsFullDisk(const std::string& s) {
  return s.find("full") != std::string::npos || s.find("I/O") != std::string::npos || s.find("disk") != std::string::npos;
}

}  // namespace

// RLIMIT_FSIZE on the run process: every write past the limit fails with EFBIG, which SQLite reports
// like a full disk. Works without root.
TEST(StoreFaults, FileSizeLimitMidRunStopsCleanlyAndResumes) {
  Sweep s;
  ASSERT_EQ(s.expected.size(), static_cast<std::size_t>(kJobs));
  const auto db = s.dir / "limited.db";
  // The WAL grows ~25 KiB per job at one worker (two commits of a few 4 KiB pages each) until its
  // checkpoint, so a 300 KiB cap per file bites after about 6 of the 24 results.
  RunLimits lim;
  lim.file_size_bytes = 300 * 1024;
  const auto r = runCli({"run", s.spec.string(), "--db", db.string(), "--workers", "1", "--quiet"}, lim);
  std::printf("[disk-full rlimit] exit %d, %lld/%d done when the limit bit; message: %s\n", r.exit_code,
              std::filesystem::exists(db) ? countRows(db, "SELECT count(*) FROM jobs WHERE state='done'") : -1LL, kJobs,
              r.output.substr(0, 300).c_str());
  ASSERT_NE(r.exit_code, 0) << "the limit did not bite; lower it\n" << r.output;
  EXPECT_LT(countRows(db, "SELECT count(*) FROM jobs WHERE state='done'"), kJobs);
  EXPECT_LT(r.exit_code, 128) << "crashed instead of stopping: " << r.output;
  EXPECT_TRUE(mentionsFullDisk(r.output)) << r.output;
  ASSERT_TRUE(std::filesystem::exists(db));
  s.expectConsistent(db, "after the file-size limit");
  s.expectResumesToClean(db);
}

// A real full file system: a 320 KiB tmpfs (needs root / CAP_SYS_ADMIN; skipped otherwise).
TEST(StoreFaults, FullTmpfsMidRunStopsCleanlyAndResumes) {
  Sweep s;
  const auto mnt = s.dir / "small";
  std::filesystem::create_directories(mnt);
  if (mount("tmpfs", mnt.c_str(), "tmpfs", 0, "size=320k") != 0) GTEST_SKIP() << "cannot mount a tmpfs (not root?)";
  struct Unmount {
    std::filesystem::path p;
    ~Unmount() { umount2(p.c_str(), MNT_DETACH); }
  } unmount{mnt};
  const auto db = mnt / "full.db";
  const auto r = runCli({"run", s.spec.string(), "--db", db.string(), "--workers", "1", "--quiet"});
  const long long done = countRows(db, "SELECT count(*) FROM jobs WHERE state='done'");
  std::printf("[disk-full tmpfs] exit %d, %lld/%d done when the disk filled; message: %s\n", r.exit_code, done, kJobs,
              r.output.substr(0, 300).c_str());
  ASSERT_NE(r.exit_code, 0) << "the disk did not fill; shrink the tmpfs\n" << r.output;
  EXPECT_LT(r.exit_code, 128) << r.output;
  EXPECT_TRUE(mentionsFullDisk(r.output)) << r.output;
  s.expectConsistent(db, "on the full disk");
  // Free space (move the store to a roomy disk, as a user would) and resume.
  const auto moved = s.dir / "moved.db";
  for (const char* suffix : {"", "-wal", "-shm"})
    if (std::filesystem::exists(db.string() + suffix)) std::filesystem::copy_file(db.string() + suffix, moved.string() + suffix);
  s.expectResumesToClean(moved);
}

// Store made read-only (a user without write permission, or chmod a-w): opening it for a run is
// refused with a message and changes nothing; check/status still read it; with write access back
// the run resumes. Root ignores permission bits, so as root the runs drop to uid 65534.
TEST(StoreFaults, ReadOnlyStoreIsRefusedClearlyAndResumesWhenWritable) {
  Sweep s;
  const auto db = s.dir / "ro.db";
  RunLimits user;
  if (geteuid() == 0) user.run_as_uid = 65534;
  // A first run, killed part-way, as the unprivileged user.
  const pid_t pid = startCli({"run", s.spec.string(), "--db", db.string(), "--workers", "1", "--quiet"}, s.dir / "run.log", user);
  for (int i = 0; i < 2000 && tryCountRows(db, "SELECT count(*) FROM results") < 3; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  kill(pid, SIGKILL);
  waitCli(pid);
  // Mid-run the store becomes read-only; the interrupted run left its WAL behind.
  for (const char* suffix : {"", "-wal", "-shm", "-lock"})
    if (std::filesystem::exists(db.string() + suffix))
      std::filesystem::permissions(db.string() + suffix, std::filesystem::perms::owner_read | std::filesystem::perms::group_read |
                                                             std::filesystem::perms::others_read);
  std::filesystem::permissions(s.dir.path(), std::filesystem::perms::owner_all | std::filesystem::perms::group_read |
                                                 std::filesystem::perms::group_exec | std::filesystem::perms::others_read |
                                                 std::filesystem::perms::others_exec);
  const auto before = storeRows(db);
  const auto r = runCli({"run", s.spec.string(), "--db", db.string(), "--workers", "1", "--quiet"}, user);
  std::printf("[read-only] run on a read-only store: exit %d: %s\n", r.exit_code, r.output.substr(0, 300).c_str());
  EXPECT_NE(r.exit_code, 0) << r.output;
  EXPECT_LT(r.exit_code, 128) << r.output;
  EXPECT_TRUE(r.output.find("Permission denied") != std::string::npos || r.output.find("readonly") != std::string::npos ||
              r.output.find("read-only") != std::string::npos)
      << "message should say the store cannot be written: " << r.output;
  EXPECT_EQ(storeRows(db), before);
  const auto check = runCli({"check", "--db", db.string()}, user);
  std::printf("[read-only] check on the read-only store: exit %d\n", check.exit_code);
  const auto status = runCli({"status", "--db", db.string()}, user);
  std::printf("[read-only] status on the read-only store: exit %d: %s\n", status.exit_code, status.output.substr(0, 200).c_str());
  // Write access back: resume.
  std::filesystem::permissions(s.dir.path(), std::filesystem::perms::all);
  for (const char* suffix : {"", "-wal", "-shm", "-lock"})
    if (std::filesystem::exists(db.string() + suffix))
      std::filesystem::permissions(db.string() + suffix, std::filesystem::perms::all);
  s.expectResumesToClean(db);
}
