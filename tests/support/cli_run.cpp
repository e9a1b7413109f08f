#include "support/cli_run.hpp"

#include "support/files.hpp"

#include <csignal>
#include <stdexcept>
#include <thread>

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

namespace rocksweep::testing {

std::string rocksweepBinary() { return ROCKSWEEP_BINARY; }

namespace {

// In the child between fork and exec: limits, identity, output, then exec. Never returns.
[[noreturn]] void execChild(const std::string& program, const std::vector<std::string>& args, const RunLimits& limits,
                            int out_fd) {
  setpgid(0, 0);  // own process group: a timeout kills the program and /usr/bin/time together
  if (out_fd >= 0) {
    dup2(out_fd, 1);
    dup2(out_fd, 2);
  }
  if (limits.cwd && chdir(limits.cwd->c_str()) != 0) _exit(126);
  if (limits.file_size_bytes) {
    signal(SIGXFSZ, SIG_IGN);  // survives exec: a write past the limit fails with EFBIG, like a full disk
    const rlimit r{static_cast<rlim_t>(*limits.file_size_bytes), static_cast<rlim_t>(*limits.file_size_bytes)};
    if (setrlimit(RLIMIT_FSIZE, &r) != 0) _exit(126);
  }
  if (limits.run_as_uid) {
    if (setgid(*limits.run_as_uid) != 0 || setuid(*limits.run_as_uid) != 0) _exit(126);
  }
  for (const auto& e : limits.env) putenv(const_cast<char*>(e.c_str()));
  std::vector<std::string> argv_s;
  if (limits.rss_file) argv_s = {"/usr/bin/time", "-f", "%M", "-o", limits.rss_file->string()};
  argv_s.push_back(program.empty() ? rocksweepBinary() : program);
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  execvp(argv[0], argv.data());
  _exit(127);
}

int decode(int status) { return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status); }

}  // namespace

CliResult runProgram(const std::string& program, const std::vector<std::string>& args, const RunLimits& limits_in) {
  // Peak RSS through /usr/bin/time when present: a fresh small process forks the program, so the
  // figure is the program's own. (wait4's ru_maxrss would include this test process's footprint,
  // which the child shares until exec: ~350 MiB under ASan.)
  RunLimits limits = limits_in;
  std::string rss_tmpl = (std::filesystem::temp_directory_path() / "rocksweep-rss-XXXXXX").string();
  const bool use_time = !limits.run_as_uid && ::access("/usr/bin/time", X_OK) == 0;  // a dropped uid cannot write the -o file
  if (use_time) {
    const int rfd = mkstemp(rss_tmpl.data());
    if (rfd >= 0) {
      close(rfd);
      limits.rss_file = rss_tmpl;
    }
  }
  std::string tmpl = (std::filesystem::temp_directory_path() / "rocksweep-out-XXXXXX").string();
  const int fd = mkstemp(tmpl.data());
  if (fd < 0) throw std::runtime_error("mkstemp failed");
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) execChild(program, args, limits, fd);
  close(fd);
  CliResult r;
  int status = 0;
  rusage usage{};
  for (;;) {
    const pid_t w = wait4(pid, &status, WNOHANG, &usage);
    if (w == pid) break;
    if (std::chrono::steady_clock::now() - t0 > limits.timeout && !r.timed_out) {
      r.timed_out = true;
      kill(-pid, SIGKILL);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.exit_code = decode(status);
  r.peak_rss_kib = usage.ru_maxrss;
  r.output = readFile(tmpl);
  std::filesystem::remove(tmpl);
  if (limits.rss_file) {
    // /usr/bin/time writes "Command exited with non-zero status N" before %M when N != 0.
    const std::string text = readFile(*limits.rss_file);
    const auto last = text.find_last_of("0123456789");
    if (last != std::string::npos) {
      const auto first = text.find_last_not_of("0123456789", last);
      r.peak_rss_kib = std::stol(
          text.substr(first == std::string::npos ? 0 : first + 1, last - (first == std::string::npos ? 0 : first + 1) + 1));
    }
    std::filesystem::remove(*limits.rss_file);
  }
  return r;
}

pid_t startCli(const std::vector<std::string>& args, const std::filesystem::path& log, const RunLimits& limits) {
  const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) execChild("", args, limits, fd);
  if (fd >= 0) close(fd);
  return pid;
}

int waitCli(pid_t pid) {
  int status = 0;
  if (waitpid(pid, &status, 0) != pid) return -1;
  return decode(status);
}

CliResult runMpi(int ranks, const std::vector<std::string>& args, const RunLimits& limits_in) {
  RunLimits limits = limits_in;
  for (const char* e : {"OMPI_ALLOW_RUN_AS_ROOT=1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1", "OMPI_MCA_rmaps_base_oversubscribe=1"})
    limits.env.emplace_back(e);
  std::vector<std::string> a{"-n", std::to_string(ranks), "--oversubscribe", rocksweepBinary()};
  a.insert(a.end(), args.begin(), args.end());
  return runProgram("mpirun", a, limits);
}

CliResult runShell(const std::string& command, const RunLimits& limits) { return runProgram("sh", {"-c", command}, limits); }

}  // namespace rocksweep::testing
