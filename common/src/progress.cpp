#include <rocksweep/common/progress.hpp>

#include <cstdio>
#include <ostream>

#include <unistd.h>

namespace rocksweep::common {

ProgressLine::ProgressLine(std::ostream& err, bool quiet, std::string suffix)
    : err_(err), quiet_(quiet), tty_(isatty(STDERR_FILENO) == 1), suffix_(std::move(suffix)) {}

std::chrono::milliseconds ProgressLine::every() const {
  return tty_ ? std::chrono::milliseconds(250) : std::chrono::milliseconds(10000);
}

std::string ProgressLine::clock(double s) {
  if (!(s >= 0) || s > 1e8) return "--:--";
  const auto t = static_cast<long long>(s + 0.5);
  char buf[48];
  std::snprintf(buf, sizeof buf, "%lld:%02lld:%02lld", t / 3600, (t / 60) % 60, t % 60);
  return buf;
}

void ProgressLine::show(const ProgressCounts& p) {
  if (quiet_) return;
  const std::size_t finished = p.done + p.failed;
  const double rate = p.elapsed_s > 0 ? static_cast<double>(finished) / p.elapsed_s : 0;
  const double eta = rate > 0 ? static_cast<double>(p.total - finished) / rate : -1;
  char line[256];
  std::snprintf(line, sizeof line, "%zu/%zu done, %zu failed, %zu running, %.3g jobs/s, elapsed %s, ETA %s", finished, p.total,
                p.failed, p.running, rate, clock(p.elapsed_s).c_str(), clock(eta).c_str());
  if (tty_) {
    constexpr int kWidth = 30;
    const int fill = p.total ? static_cast<int>(kWidth * finished / p.total) : kWidth;
    err_ << "\r[" << std::string(static_cast<std::size_t>(fill), '#') << std::string(static_cast<std::size_t>(kWidth - fill), '.')
         << "] " << line << "\033[K" << std::flush;
    drawn_ = true;
  } else {
    err_ << "progress: " << line << suffix_ << "\n" << std::flush;
  }
}

void ProgressLine::finish() {
  if (!quiet_ && tty_ && drawn_) err_ << "\n";
  drawn_ = false;
}

}  // namespace rocksweep::common
