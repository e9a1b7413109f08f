#pragma once
// The progress line of long commands (run, validate) on stderr: a redrawn bar on a terminal, a
// plain line every 10 s otherwise (logs).
#include <chrono>
#include <cstddef>
#include <iosfwd>
#include <map>
#include <string>
#include <vector>

namespace rocksweep::common {

struct ProgressCounts {
  std::size_t total = 0, done = 0, failed = 0, running = 0;  // done: finished ok (failed ones apart)
  double elapsed_s = 0.0;
  double eta_s = -1.0;         // from an EtaModel; < 0: unknown
  bool more_may_come = false;  // jobs may be added (replicates by precision): the ETA covers the queued ones
};

// The ETA of jobs that differ in cost (a sweep's jobs by 1000x), from a cost model of the plan.
// Each job belongs to a group whose jobs cost alike (a parameter point and its replicates; a field
// case and its seeds), described by features (its swept numbers, on a log scale where positive).
// A measured group costs the mean wall time of its finished jobs. An unmeasured one costs what a
// least-squares fit of log(cost) over the features of the measured groups predicts, or, without
// features, the mean of the measured groups (each group once, so the cheap jobs that finish first
// do not stand for all). A running job still needs its group's cost less what it has run.
// Unknown (< 0) until `workers` jobs have finished, and while the measured groups span at most half
// the range of a feature the queued groups vary in: a plan runs in order, its first points are
// often its cheapest, and a fit of them alone would extrapolate from one corner.
class EtaModel {
 public:
  explicit EtaModel(std::size_t workers) : workers_(workers ? workers : 1) {}
  // One more job of `group` to run (the same number of features for every group).
  void queued(const std::string& group, const std::vector<double>& features = {});
  void started(const std::string& job, const std::string& group, double now_s);
  void finished(const std::string& job, double now_s);
  // Seconds until the queued jobs, `unannounced` more (never queued(): costed at the mean of the
  // measured groups) and the running ones are done on the workers; < 0: unknown.
  double etaSeconds(double now_s, std::size_t unannounced = 0) const;

 private:
  struct Running {
    std::string group;
    double start_s;
  };
  struct Group {
    std::vector<double> features;
    double sum_s = 0.0;
    std::size_t n = 0;       // finished jobs
    std::size_t queued = 0;  // announced, not started
  };
  std::size_t workers_;
  std::size_t finished_ = 0;
  std::map<std::string, Running> running_;
  std::map<std::string, Group> groups_;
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
