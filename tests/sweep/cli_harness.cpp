#include "cli_harness.hpp"

#include <rocksweep/sweep/job_id.hpp>

#include <SQLiteCpp/Database.h>
#include <SQLiteCpp/Statement.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

namespace rocksweep::sweep::testing {
namespace {

std::string quote(const std::string& s) {
  // Single-quoted for sh; an embedded ' becomes '\''.
  std::string out(1, '\'');
  for (char c : s) {
    if (c == '\'') out.append("'\\''");
    else out.push_back(c);
  }
  out.push_back('\'');
  return out;
}

CliResult runShell(const std::string& cmd) {
  CliResult r;
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  if (!p) throw std::runtime_error("popen failed");
  std::array<char, 4096> buf{};
  std::size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.output.append(buf.data(), n);
  const int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return r;
}

std::string joined(const std::vector<std::string>& args) {
  std::string cmd = quote(ROCKSWEEP_BINARY);
  for (const auto& a : args) {
    cmd.push_back(' ');
    cmd.append(quote(a));
  }
  return cmd;
}

}  // namespace

CliResult runCli(const std::vector<std::string>& args) { return runShell(joined(args)); }

CliResult runMpi(int ranks, const std::vector<std::string>& args) {
  return runShell("OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1 mpirun -n " +
                  std::to_string(ranks) + " --oversubscribe " + joined(args));
}

pid_t startCli(const std::vector<std::string>& args, const std::filesystem::path& log) {
  std::vector<std::string> argv_s{ROCKSWEEP_BINARY};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      dup2(fd, 1);
      dup2(fd, 2);
    }
    std::vector<char*> argv;
    for (auto& a : argv_s) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  return pid;
}

int waitCli(pid_t pid) {
  int status = 0;
  if (waitpid(pid, &status, 0) != pid) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

std::string fileHash(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return "";
  std::ostringstream s;
  s << in.rdbuf();
  return sha256Hex(s.str());
}

std::vector<std::string> doneResults(const std::filesystem::path& db) {
  SQLite::Database d(db.string(), SQLite::OPEN_READONLY);
  SQLite::Statement q(d, "SELECT j.job_id, r.result_json FROM jobs j JOIN results r USING(job_id) WHERE j.state='done' ORDER BY j.job_id");
  std::vector<std::string> out;
  while (q.executeStep()) out.push_back(q.getColumn(0).getString() + " " + q.getColumn(1).getString());
  return out;
}

long long countRows(const std::filesystem::path& db, const std::string& sql) {
  SQLite::Database d(db.string(), SQLite::OPEN_READONLY);
  return d.execAndGet(sql).getInt64();
}

void writeFile(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

std::string twoSphereSpec(const std::string& name, double end_time_s) {
  return R"({
  "name": ")" + name + R"(",
  "base_scene": {
    "materials": {"rock": {"youngs_modulus_Pa": 1e9, "poisson_ratio": 0.25, "density_kg_m3": 2600, "restitution": 0.9}},
    "ground": {"type": "none"},
    "gravity_m_s2": 0,
    "particles": [
      {"position_m": [0, 0, 0], "radius_m": 0.01, "velocity_m_s": [1, 0, 0]},
      {"position_m": [0.03, 0, 0], "radius_m": 0.01, "velocity_m_s": [-1, 0, 0]}
    ],
    "numerics": {"end_time_s": )" + std::to_string(end_time_s) + R"(, "dt_s": 1e-6, "energy_tolerance": 0.5}
  },
  "parameters": [
    {"path": "particles[0].velocity_m_s", "values": [[1, 0, 0], [2, 0, 0], [3, 0, 0], [1.5, 0, 0]]},
    {"path": "particles[1].radius_m", "values": [0.01, 0.012]}
  ],
  "replicates": 3
})";
}

}  // namespace rocksweep::sweep::testing
