#pragma once
// Runs the real `rocksweep` executable (and other programs) for the integration tests: resource
// limits, peak-RSS measurement, a wall-clock cap, background runs to kill.
#include <chrono>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <sys/types.h>

namespace rocksweep::testing {

struct RunLimits {
  std::optional<long long> file_size_bytes;  // RLIMIT_FSIZE; SIGXFSZ ignored so writes fail with EFBIG
  std::optional<unsigned> run_as_uid;        // drop root to this uid/gid (permission tests)
  std::chrono::seconds timeout{120};         // SIGKILL after this; timed_out is set
  std::vector<std::string> env;              // extra NAME=value
  std::optional<std::filesystem::path> cwd;
  std::optional<std::filesystem::path> rss_file;  // set by runProgram: /usr/bin/time -o target
};

struct CliResult {
  int exit_code = -1;     // 128 + signal when killed
  std::string output;     // stdout + stderr
  long peak_rss_kib = 0;  // peak RSS of the program (via /usr/bin/time when installed)
  double wall_s = 0.0;
  bool timed_out = false;
};

// The rocksweep executable under test.
std::string rocksweepBinary();

// Runs `program args...` to completion (program "" = the rocksweep executable).
CliResult runProgram(const std::string& program, const std::vector<std::string>& args, const RunLimits& limits = {});
inline CliResult runCli(const std::vector<std::string>& args, const RunLimits& limits = {}) {
  return runProgram("", args, limits);
}
// `mpirun -n ranks --oversubscribe rocksweep args...` with a root-safe environment.
CliResult runMpi(int ranks, const std::vector<std::string>& args, const RunLimits& limits = {});
// Runs a shell command line (sh -c), stdout + stderr captured.
CliResult runShell(const std::string& command, const RunLimits& limits = {});

// Starts `rocksweep args...` in the background, output to `log`; returns its pid.
pid_t startCli(const std::vector<std::string>& args, const std::filesystem::path& log, const RunLimits& limits = {});
// Waits for a started process; exit code, 128 + signal when killed.
int waitCli(pid_t pid);

}  // namespace rocksweep::testing
