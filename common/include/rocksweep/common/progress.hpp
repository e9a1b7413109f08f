#pragma once
// The progress line of long commands (run, validate) on stderr: a redrawn bar on a terminal, a
// plain line every 10 s otherwise (logs).
#include <chrono>
#include <cstddef>
#include <iosfwd>
#include <string>

namespace rocksweep::common {

struct ProgressCounts {
  std::size_t total = 0, done = 0, failed = 0, running = 0;
  double elapsed_s = 0.0;
};

class ProgressLine {
 public:
  // `suffix` is added to plain (log) lines, e.g. " (12 done before this run)".
  ProgressLine(std::ostream& err, bool quiet, std::string suffix = {});
  // How often a caller should call show() (250 ms on a terminal, 10 s in a log).
  std::chrono::milliseconds every() const;
  bool terminal() const noexcept { return tty_; }
  void show(const ProgressCounts& c);
  // Ends a redrawn bar with a newline.
  void finish();
  // h:mm:ss, "--:--" when unknown.
  static std::string clock(double seconds);

 private:
  std::ostream& err_;
  bool quiet_, tty_;
  std::string suffix_;
  bool drawn_ = false;
};

}  // namespace rocksweep::common
