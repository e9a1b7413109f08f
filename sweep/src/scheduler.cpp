#include <rocksweep/sweep/scheduler.hpp>

#include <condition_variable>
#include <exception>
#include <mutex>
#include <set>
#include <thread>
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

}  // namespace

RunSummary runScheduler(Store& store, JobSource& jobs, MasterTransport& transport, const SchedulerOptions& options) {
  RunSummary summary;
  Progress& p = summary.progress;
  p.total = jobs.queued();
  const auto t0 = std::chrono::steady_clock::now();
  auto last_report = t0;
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
      options.on_progress(p);
      last_report = now;
    }
    if (msg) {
      if (msg->outcome) {
        --p.running;
        (msg->outcome->failed ? p.failed : p.done) += 1;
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
  if (options.on_progress) options.on_progress(p);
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
