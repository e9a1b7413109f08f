#pragma once
// Runs the real `rocksweep` executable (ROCKSWEEP_BINARY) for the integration tests.
#include <filesystem>
#include <string>
#include <vector>

#include <sys/types.h>

namespace rocksweep::sweep::testing {

struct CliResult {
  int exit_code = -1;
  std::string output;  // stdout + stderr
};

// Runs `rocksweep <args>` to completion.
CliResult runCli(const std::vector<std::string>& args);
// Runs `mpirun -n <ranks> --oversubscribe rocksweep <args>` (root-safe environment).
CliResult runMpi(int ranks, const std::vector<std::string>& args);
// Starts `rocksweep <args>` in the background (output to `log`); returns its pid.
pid_t startCli(const std::vector<std::string>& args, const std::filesystem::path& log);
// Waits for a started process; returns its exit code (128 + signal when killed).
int waitCli(pid_t pid);

// SHA-256 of a file's bytes ("" if missing).
std::string fileHash(const std::filesystem::path& path);
// Job id + result_json of every done job, ordered by job id; and row counts.
std::vector<std::string> doneResults(const std::filesystem::path& db);
long long countRows(const std::filesystem::path& db, const std::string& sql);

void writeFile(const std::filesystem::path& path, const std::string& text);
// A small free scene (two spheres colliding, no gravity, no ground) taking about `end_time_s`
// of simulated time at dt = 1 us; `jobs` = 4 velocities x 2 radii x 3 replicates = 24.
std::string twoSphereSpec(const std::string& name, double end_time_s);

}  // namespace rocksweep::sweep::testing
