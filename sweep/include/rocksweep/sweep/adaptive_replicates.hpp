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

// The per-job value of a replicate target's quantity from the job's scene and result: br, d50_m,
// h_over_d50, n_fragments, largest_fragment_fraction through results::computeJobMetrics (the
// charts' own numbers, paper ultimate band), or result.KEY (a numeric top-level result field).
// std::nullopt when the result does not give it (a failed job, a result without a PSD).
std::optional<double> replicateQuantity(const std::string& quantity, const nlohmann::json& scene, const nlohmann::json& result);

// Standard error of the mean of `values`: sample standard deviation / sqrt(n); infinite for n < 2.
double standardError(const std::vector<double>& values);

// The rule (sweep/README.md, "Replicates by precision"): how many replicates a point needs, given
// that its first `finished` replicates have all finished and gave `values` (failed ones give none).
// Returns `finished` when the point is complete: its standard error meets the target (with at
// least two values) or `finished` >= max. Otherwise more, at most max: at least one more, at most
// twice as many, and as many as the current spread says the target needs,
// ceil((s / target)^2 * finished / values) (so failures count against the estimate).
// A pure function of the results, so runs, resumes, worker counts, shards and MPI decide alike.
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
    std::optional<double> value;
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
// "max", "points", "met", "short": [{"params", "replicates", "values", "standard_error",
// "at_max"}]} where short lists the points not (yet) meeting the target.
nlohmann::json replicatePrecision(Store& store, std::int64_t sweep_id, const std::string& spec_json);

}  // namespace rocksweep::sweep
