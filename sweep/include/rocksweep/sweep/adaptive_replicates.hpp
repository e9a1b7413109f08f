#pragma once
#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <rocksweep/sweep/scheduler.hpp>
#include <rocksweep/sweep/store.hpp>
#include <rocksweep/sweep/sweep_spec.hpp>

namespace rocksweep::sweep {

// What one finished replicate gives the rule: the target quantity (br, d50_m, h_over_d50,
// n_fragments, largest_fragment_fraction through results::computeJobMetrics, the charts' own
// numbers, paper ultimate band; or result.KEY, a numeric top-level result field) and, for a
// rockfall result, whether it fragmented at `fragmented_share`. Both empty for a failed job or a
// result the charts cannot read.
struct ReplicateOutcome {
  std::optional<double> value;
  std::optional<bool> fragmented;
};
ReplicateOutcome replicateOutcome(const ReplicateTarget& target, const nlohmann::json& scene, const nlohmann::json& result);

// Standard error of the mean of `values`: sample standard deviation / sqrt(n); infinite for n < 2.
double standardError(const std::vector<double>& values);

// The rule (sweep/README.md, "Replicates by precision"): how many replicates a point needs, given
// that its first `finished` replicates have all finished with `outcomes` (failed ones give empty
// outcomes), and why it stops when it does (`needed` == finished).
// - Below `min`: min. At or past `max`: stop.
// - One quantity (no incidence): stop when the standard error of the values meets the target with
//   at least two values that are not all equal (identical outcomes never meet a target by
//   themselves: three unbroken blocks give a standard error of 0 and say nothing of the spread).
// - Incidence: stop when the 95 % Wilson interval of the share that fragmented is no wider than
//   +- half_width, and, once min_fragmented replicates fragmented, the standard error of the
//   quantity over them meets the target (values not all equal).
// Otherwise more: at least one, at most twice as many, as many as the current estimate says
// (Wilson: n >= z^2 p(1-p)/h^2 at p from the Agresti-Coull estimate; standard error:
// (s/target)^2 values, divided by the share that gives one). A pure function of the outcomes, so
// runs, resumes, worker counts, shards and MPI decide alike.
struct ReplicateDecision {
  std::int64_t needed = 0;
  std::string reason;  // why it stops, or what it is still short of
};
ReplicateDecision decideReplicates(const ReplicateTarget& target, std::int64_t finished,
                                   const std::vector<ReplicateOutcome>& outcomes);
std::int64_t replicatesNeeded(const ReplicateTarget& target, std::int64_t finished, const std::vector<double>& values);

// The job source of a sweep with replicates by precision. Built from the store at the start of a
// run, it replays every point's decisions from what the store holds (so a killed run resumes into
// the same decisions), links jobs the replay adds to the sweep (pending) before the run, and adds
// a point's next replicates when its outstanding ones finish.
class AdaptiveJobSource final : public JobSource {
 public:
  AdaptiveJobSource(const SweepPlan& plan, Store& store, std::int64_t sweep_id, bool retry_failed);
  std::optional<QueuedJob> next() override;
  bool exhausted() const override;
  std::vector<NewJob> finished(const JobOutcome& outcome) override;
  std::size_t queued() const override { return queued_total_; }
  void forEachWaiting(const std::function<void(const QueuedJob&)>& fn) const override {
    for (std::size_t i = head_; i < queue_.size(); ++i) fn(queue_[i]);
  }

 private:
  struct Point {
    std::int64_t target = 0;            // replicates decided so far
    std::set<std::string> outstanding;  // of those, not finished yet
  };
  struct Known {
    std::string state;  // in the store at the start (or "new")
    ReplicateOutcome outcome;
  };
  // Decides point p once none of its replicates is outstanding; queues the replicates it adds
  // and returns them, to be linked to the sweep in the store.
  std::vector<NewJob> decide(std::size_t p);
  const PlannedJob& replicate(std::size_t p, std::int64_t r);

  const SweepPlan& plan_;
  std::int64_t sweep_id_;
  std::vector<Point> points_;
  std::map<std::pair<std::size_t, std::int64_t>, PlannedJob> jobs_;    // built on demand
  std::map<std::string, std::pair<std::size_t, std::int64_t>> where_;  // job id -> (point, replicate)
  std::map<std::string, Known> known_;                                 // finished replicates (done values, failures)
  std::vector<QueuedJob> queue_;
  std::size_t head_ = 0, queued_total_ = 0;
};

// For `status`: the precision of every point of a sweep with replicates by precision, from the
// store alone (null when the sweep has integer replicates). {"quantity", "standard_error", "min",
// "max", "incidence" (its target, or null), "points", "met", "short": [...], "stopped": [...]}: each
// entry {"params", "replicates", "finished", "values", "standard_error", "fragmented",
// "incidence_95", "at_max", "reason"}; `short` lists the points not (yet) meeting the target,
// `stopped` those that are complete, with why.
nlohmann::json replicatePrecision(Store& store, std::int64_t sweep_id, const std::string& spec_json);

}  // namespace rocksweep::sweep
