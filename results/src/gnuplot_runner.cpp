#include "gnuplot_runner.hpp"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace rocksweep::results::detail {
namespace {

bool isExecutable(const std::filesystem::path& p) {
  std::error_code ec;
  return std::filesystem::is_regular_file(p, ec) && ::access(p.c_str(), X_OK) == 0;
}

std::string tail(const std::filesystem::path& log) {
  std::ifstream in(log);
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  constexpr std::size_t kMax = 2000;
  return text.size() > kMax ? "..." + text.substr(text.size() - kMax) : text;
}

}  // namespace

std::filesystem::path findGnuplot() {
  if (const char* env = std::getenv("ROCKSWEEP_GNUPLOT"); env != nullptr && *env != '\0') {
    if (isExecutable(env)) return env;
    throw std::runtime_error(std::string("ROCKSWEEP_GNUPLOT='") + env +
                             "' is not an executable file; unset it or point it at gnuplot");
  }
  if (const char* path = std::getenv("PATH"); path != nullptr) {
    std::stringstream dirs(path);
    std::string dir;
    while (std::getline(dirs, dir, ':')) {
      if (dir.empty()) continue;
      const std::filesystem::path candidate = std::filesystem::path(dir) / "gnuplot";
      if (isExecutable(candidate)) return candidate;
    }
  }
  throw std::runtime_error(
      "gnuplot not found on PATH: charts need gnuplot 5 with the pngcairo/pdfcairo/svg "
      "terminals (Debian: apt-get install gnuplot-nox); rerun with --no-render to write only the "
      "CSVs and .gp scripts");
}

void runGnuplot(const std::filesystem::path& gnuplot, const std::filesystem::path& dir, const std::string& script,
                const std::vector<std::string>& formats) {
  std::string fmt_list;
  for (const auto& f : formats) fmt_list += (fmt_list.empty() ? "" : " ") + f;
  const std::string assign = "formats=\"" + fmt_list + "\"";
  const std::filesystem::path log = dir / "gnuplot.log";

  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error("cannot start gnuplot: fork failed");
  if (pid == 0) {
    // Child: only async-signal-safe calls until exec.
    if (::chdir(dir.c_str()) != 0) ::_exit(126);
    const int fd = ::open("gnuplot.log", O_WRONLY | O_CREAT | O_APPEND, 0644);
    if (fd >= 0) {
      ::dup2(fd, STDOUT_FILENO);
      ::dup2(fd, STDERR_FILENO);
      ::close(fd);
    }
    const char* argv[] = {gnuplot.c_str(), "-e", assign.c_str(), script.c_str(), nullptr};
    ::execv(gnuplot.c_str(), const_cast<char* const*>(argv));
    ::_exit(127);
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) throw std::runtime_error("waiting for gnuplot failed");
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    throw std::runtime_error("gnuplot failed on " + (dir / script).string() + " (exit " + std::to_string(code) +
                             "); gnuplot.log:\n" + tail(log));
  }
}

}  // namespace rocksweep::results::detail
