#pragma once
#include <atomic>
#include <chrono>
#include <functional>
#include <optional>
#include <vector>

#include <rocksweep/sweep/store.hpp>
#include <rocksweep/sweep/transport.hpp>

namespace rocksweep::sweep {

struct Progress {
  std::size_t total = 0;    // jobs queued for this run
  std::size_t done = 0;     // finished ok in this run
  std::size_t failed = 0;   // finished failed in this run
  std::size_t running = 0;  // assigned, not yet reported
  double elapsed_s = 0;
  double eta_s = -1;  // common::EtaModel over the jobs' parameter points; < 0 while unknown
};

struct SchedulerOptions {
  // Incremented by the SIGINT/SIGTERM handler. 1: stop assigning, let running jobs finish and
  // store them. 2 or more: return at once (running jobs stay `running` in the store and are
  // re-queued by the next run).
  const std::atomic<int>* stop_signals = nullptr;
  std::function<void(const Progress&)> on_progress;  // called from the scheduler thread
  std::chrono::milliseconds progress_every{250};
  // The ETA's features of a job (common::EtaModel): its swept numbers, from its scene. Empty: none
  // (each parameter point then costs what it measured, an unmeasured one the mean of the measured).
  std::function<std::vector<double>(const nlohmann::json& scene)> cost_features;
};

struct RunSummary {
  Progress progress;
  bool interrupted = false;  // a stop signal arrived
  bool abandoned = false;    // returned with jobs still running (second signal)
};

// What the scheduler hands out. A source may add jobs when others finish (replicates by
// precision, adaptive_replicates.hpp); a worker that asks while none is ready but more may come
// waits for them.
class JobSource {
 public:
  virtual ~JobSource() = default;
  virtual std::optional<QueuedJob> next() = 0;
  // Nothing to hand out and nothing can come any more (no job whose finishing may add one).
  virtual bool exhausted() const = 0;
  // A job finished; returns jobs to register in the store, which next() then hands out.
  virtual std::vector<NewJob> finished(const JobOutcome&) { return {}; }
  virtual std::size_t queued() const = 0;  // jobs queued so far (the progress total)
  // Calls fn for each job queued and not handed out yet, in order (the ETA's view of the plan).
  virtual void forEachWaiting(const std::function<void(const QueuedJob&)>& fn) const = 0;
};

// A fixed list, in order.
class JobList final : public JobSource {
 public:
  explicit JobList(const std::vector<QueuedJob>& jobs) : jobs_(jobs) {}
  std::optional<QueuedJob> next() override {
    if (next_ >= jobs_.size()) return std::nullopt;
    return jobs_[next_++];
  }
  bool exhausted() const override { return next_ >= jobs_.size(); }
  std::size_t queued() const override { return jobs_.size(); }
  void forEachWaiting(const std::function<void(const QueuedJob&)>& fn) const override {
    for (std::size_t i = next_; i < jobs_.size(); ++i) fn(jobs_[i]);
  }

 private:
  const std::vector<QueuedJob>& jobs_;
  std::size_t next_ = 0;
};

// Dynamic self-scheduling over `transport`: each worker that reports gets the next job in
// order. One writer thread owns `store` for the duration and applies Started/Finished events
// in batches (one BEGIN IMMEDIATE transaction per batch, result + state together). Returns when
// every worker has been stopped (or when abandoned). Rethrows a store error after stopping
// the workers.
RunSummary runScheduler(Store& store, JobSource& jobs, MasterTransport& transport, const SchedulerOptions& options);
inline RunSummary runScheduler(Store& store, const std::vector<QueuedJob>& jobs, MasterTransport& transport,
                               const SchedulerOptions& options) {
  JobList list(jobs);
  return runScheduler(store, list, transport, options);
}

}  // namespace rocksweep::sweep

namespace rocksweep::sweep {
// Answers every worker's next message with a stop (used when rank 0 fails before scheduling,
// e.g. on a bad spec, so that the worker ranks end instead of waiting forever).
void stopAllWorkers(MasterTransport& transport);
}  // namespace rocksweep::sweep
