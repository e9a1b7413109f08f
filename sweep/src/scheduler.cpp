#include <rocksweep/sweep/scheduler.hpp>

#include <rocksweep/common/progress.hpp>

#include <algorithm>

#include <condition_variable>
#include <exception>
#include <mutex>
#include <set>
#include <thread>
#include <unordered_map>
#include <utility>

namespace rocksweep::sweep {
namespace {

// The single writer: owns the store while the scheduler runs. Events queue up while a commit is
// in progress and go into the next transaction together (group commit), so store cost per job
// falls as the job rate rises.
class StoreWriter {
 public:
  explicit StoreWriter(Store& store) : store_(store), thread_([this] { loop(); }) {}
  ~StoreWriter() { close(); }
  StoreWriter(const StoreWriter&) = delete;
  StoreWriter& operator=(const StoreWriter&) = delete;

  void push(JobEvent e) {
    {
      std::lock_guard lock(mutex_);
      queue_.push_back(std::move(e));
    }
    cv_.notify_one();
  }
  bool failed() {
    std::lock_guard lock(mutex_);
    return error_ != nullptr;
  }
  // Writes everything queued, stops the thread; rethrows the first store error.
  void close() {
    {
      std::lock_guard lock(mutex_);
      closing_ = true;
    }
    cv_.notify_one();
    if (thread_.joinable()) thread_.join();
  }
  std::exception_ptr error() {
    std::lock_guard lock(mutex_);
    return error_;
  }

 private:
  void loop() {
    std::vector<JobEvent> batch;
    for (;;) {
      {
        std::unique_lock lock(mutex_);
        cv_.wait(lock, [this] { return !queue_.empty() || closing_; });
        if (queue_.empty() && closing_) return;
        batch.swap(queue_);
        if (error_) {
          batch.clear();  // the store is unusable; the scheduler is stopping
          continue;
        }
      }
      try {
        store_.apply(batch);
      } catch (...) {
        std::lock_guard lock(mutex_);
        error_ = std::current_exception();
      }
      batch.clear();
    }
  }

  Store& store_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::vector<JobEvent> queue_;
  bool closing_ = false;
  std::exception_ptr error_;
  std::thread thread_;  // last: starts after the members it uses
};

// The ETA's model of the jobs (common::EtaModel): each job's cost group is its scene without the
// seed (a parameter point: replicates cost alike), with the point's features.
class EtaTracker {
 public:
  EtaTracker(std::size_t workers, const SchedulerOptions& options) : model_(workers), features_(options.cost_features) {}
  void queued(const std::string& job_id, const std::string& scene_json) {
    auto scene = nlohmann::json::parse(scene_json, nullptr, false);
    std::vector<double> features;
    if (features_ && scene.is_object()) features = features_(scene);
    if (scene.is_object()) scene.erase("seed");
    const std::string group = scene.dump();
    model_.queued(group, features);
    group_of_[job_id] = group;
  }
  void started(const std::string& job_id, const std::string& scene_json, double now_s) {
    if (!group_of_.count(job_id)) queued(job_id, scene_json);
    model_.started(job_id, group_of_.at(job_id), now_s);
  }
  void finished(const std::string& job_id, double now_s) {
    model_.finished(job_id, now_s);
    group_of_.erase(job_id);
  }
  double etaSeconds(double now_s) const { return model_.etaSeconds(now_s); }

 private:
  common::EtaModel model_;
  std::function<std::vector<double>(const nlohmann::json&)> features_;
  std::unordered_map<std::string, std::string> group_of_;  // job id -> cost group, until it finishes
};

}  // namespace

RunSummary runScheduler(Store& store, JobSource& jobs, MasterTransport& transport, const SchedulerOptions& options) {
  RunSummary summary;
  Progress& p = summary.progress;
  p.total = jobs.queued();
  const auto t0 = std::chrono::steady_clock::now();
  auto last_report = t0 - options.progress_every;  // the first line at once: "ETA unknown" says the run has begun
  auto seconds = [&t0] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  EtaTracker eta(static_cast<std::size_t>(std::max(transport.workerCount(), 1)), options);
  if (options.on_progress) jobs.forEachWaiting([&eta](const QueuedJob& q) { eta.queued(q.job_id, q.scene_json); });
  auto report = [&] {
    p.elapsed_s = seconds();
    p.eta_s = eta.etaSeconds(p.elapsed_s);
    options.on_progress(p);
  };
  auto signals = [&] { return options.stop_signals ? options.stop_signals->load() : 0; };

  StoreWriter writer(store);
  int active = transport.workerCount();
  std::vector<int> waiting;  // workers with nothing to do until a running job adds more
  // Gives `worker` the next job, or stops it when there is none and none can come; else it waits.
  auto serve = [&](int worker) {
    if (signals() == 0 && !writer.failed()) {
      if (auto job = jobs.next()) {
        // Started goes into the writer queue before the job can finish: the FIFO keeps the order.
        writer.push({JobEvent::Kind::Started, job->job_id, transport.workerName(worker), utcNow(), {}, {}});
        if (options.on_progress) eta.started(job->job_id, job->scene_json, seconds());
        transport.assign(worker, {job->job_id, job->scene_json});
        ++p.running;
        return;
      }
      if (!jobs.exhausted()) {
        waiting.push_back(worker);
        return;
      }
    }
    transport.stop(worker);
    --active;
  };
  while (active > 0) {
    if (signals() >= 2) {
      summary.abandoned = true;
      break;
    }
    auto msg = transport.receive(std::chrono::milliseconds(50));
    const auto now = std::chrono::steady_clock::now();
    p.elapsed_s = std::chrono::duration<double>(now - t0).count();
    if (options.on_progress && now - last_report >= options.progress_every) {
      report();
      last_report = now;
    }
    if (msg) {
      if (msg->outcome) {
        --p.running;
        (msg->outcome->failed ? p.failed : p.done) += 1;
        if (options.on_progress) eta.finished(msg->outcome->job_id, seconds());
        auto added = jobs.finished(*msg->outcome);
        p.total = jobs.queued();
        JobEvent e;
        e.kind = JobEvent::Kind::Finished;
        e.job_id = msg->outcome->job_id;
        e.worker = msg->outcome->worker;
        e.at_utc = utcNow();
        e.outcome = std::move(*msg->outcome);
        writer.push(std::move(e));
        for (auto& job : added) {
          if (options.on_progress) eta.queued(job.job_id, job.scene_json);
          JobEvent a;
          a.kind = JobEvent::Kind::Added;
          a.job_id = job.job_id;
          a.added = std::move(job);
          writer.push(std::move(a));
        }
      }
      serve(msg->worker);
    }
    // Jobs added by a finished job, a stop signal or the end of the work: serve the waiting.
    for (auto pending = std::exchange(waiting, {}); !pending.empty(); pending.pop_back()) serve(pending.back());
  }
  summary.interrupted = signals() > 0;
  p.elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  writer.close();
  if (options.on_progress) report();
  if (auto err = writer.error()) std::rethrow_exception(err);
  return summary;
}

}  // namespace rocksweep::sweep

namespace rocksweep::sweep {
void stopAllWorkers(MasterTransport& transport) {
  for (int active = transport.workerCount(); active > 0;) {
    auto msg = transport.receive(std::chrono::milliseconds(100));
    if (!msg) continue;
    transport.stop(msg->worker);
    --active;
  }
}
}  // namespace rocksweep::sweep
