#pragma once
// Drives the real `rocksweep` executable (ROCKSWEEP_BINARY) for the hardening tests: runs with
// resource limits, peak-RSS measurement, a wall-clock cap, background runs to kill, and store dumps.
#include <chrono>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <sys/types.h>

namespace rocksweep::hardening {

class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

struct RunLimits {
  std::optional<long long> file_size_bytes;  // RLIMIT_FSIZE; SIGXFSZ ignored so writes fail with EFBIG
  std::optional<unsigned> run_as_uid;        // drop root to this uid/gid (permission tests)
  std::chrono::seconds timeout{120};         // SIGKILL after this; timed_out is set
  std::vector<std::string> env;              // extra NAME=value
  std::optional<std::filesystem::path> cwd;
  std::optional<std::filesystem::path> rss_file;  // set by runProgram: /usr/bin/time -o target
};

struct CliResult {
  int exit_code = -1;       // 128 + signal when killed
  std::string output;       // stdout + stderr
  long peak_rss_kib = 0;    // peak RSS of the program (via /usr/bin/time when installed)
  double wall_s = 0.0;
  bool timed_out = false;
};

// Runs `program args...` to completion (program "" = ROCKSWEEP_BINARY).
CliResult runProgram(const std::string& program, const std::vector<std::string>& args, const RunLimits& limits = {});
inline CliResult runCli(const std::vector<std::string>& args, const RunLimits& limits = {}) { return runProgram("", args, limits); }

// Starts `rocksweep args...` in the background, output to `log`; returns its pid.
pid_t startCli(const std::vector<std::string>& args, const std::filesystem::path& log, const RunLimits& limits = {});
// Waits for a started process; exit code, 128 + signal when killed.
int waitCli(pid_t pid);

// Every job of a store as "job_id state result_json" (result_json "-" when absent), by job id.
std::vector<std::string> storeRows(const std::filesystem::path& db);
long long countRows(const std::filesystem::path& db, const std::string& sql);
// countRows, or -1 when the store is missing or has no such table yet (polling a starting run).
long long tryCountRows(const std::filesystem::path& db, const std::string& sql);
// Runs SQL on a store (read-write, outside rocksweep): the corruption tools.
void execSql(const std::filesystem::path& db, const std::string& sql);

void writeFile(const std::filesystem::path& path, const std::string& text);
std::string readFile(const std::filesystem::path& path);

// A cheap free sweep: two spheres in head-on collision (no gravity, no ground), dt = 1 us,
// `velocities` velocities x `replicates` replicates; each job simulates `end_time_s`.
std::string twoSphereSpec(const std::string& name, int velocities, int replicates, double end_time_s);

}  // namespace rocksweep::hardening
