#include <rocksweep/sweep/local_transport.hpp>

#include <condition_variable>
#include <deque>
#include <mutex>
#include <thread>
#include <vector>

#include <unistd.h>

namespace rocksweep::sweep {
namespace {

class LocalTransport final : public MasterTransport {
 public:
  LocalTransport(int workers, JobFunction fn) : fn_(std::move(fn)), slots_(static_cast<std::size_t>(workers)) {
    char host[256] = {};
    gethostname(host, sizeof host - 1);
    prefix_ = std::string(host) + ":" + std::to_string(getpid()) + ":t";
    for (int w = 0; w < workers; ++w) threads_.emplace_back([this, w] { workerLoop(w); });
  }
  ~LocalTransport() override {
    {
      std::lock_guard lock(mutex_);
      for (auto& s : slots_) s.stopped = true;
    }
    slot_cv_.notify_all();
    for (auto& t : threads_) t.join();
  }

  int workerCount() const override { return static_cast<int>(slots_.size()); }
  std::string workerName(int worker) const override { return prefix_ + std::to_string(worker); }

  std::optional<WorkerMessage> receive(std::chrono::milliseconds timeout) override {
    std::unique_lock lock(mutex_);
    if (!inbox_cv_.wait_for(lock, timeout, [this] { return !inbox_.empty(); })) return std::nullopt;
    WorkerMessage m = std::move(inbox_.front());
    inbox_.pop_front();
    return m;
  }
  void assign(int worker, const JobAssignment& job) override {
    {
      std::lock_guard lock(mutex_);
      slots_[static_cast<std::size_t>(worker)].job = job;
    }
    slot_cv_.notify_all();
  }
  void stop(int worker) override {
    {
      std::lock_guard lock(mutex_);
      slots_[static_cast<std::size_t>(worker)].stopped = true;
    }
    slot_cv_.notify_all();
  }

 private:
  struct Slot {
    std::optional<JobAssignment> job;
    bool stopped = false;
  };

  void post(WorkerMessage m) {
    {
      std::lock_guard lock(mutex_);
      inbox_.push_back(std::move(m));
    }
    inbox_cv_.notify_one();
  }

  void workerLoop(int w) {
    const std::string name = workerName(w);
    post({w, std::nullopt});
    for (;;) {
      JobAssignment job;
      {
        std::unique_lock lock(mutex_);
        auto& slot = slots_[static_cast<std::size_t>(w)];
        slot_cv_.wait(lock, [&] { return slot.job.has_value() || slot.stopped; });
        if (!slot.job) return;
        job = std::move(*slot.job);
        slot.job.reset();
      }
      post({w, executeJob(fn_, job, name)});
    }
  }

  JobFunction fn_;
  std::string prefix_;
  std::mutex mutex_;
  std::condition_variable inbox_cv_, slot_cv_;
  std::deque<WorkerMessage> inbox_;
  std::vector<Slot> slots_;
  std::vector<std::thread> threads_;
};

}  // namespace

std::unique_ptr<MasterTransport> makeLocalTransport(int workers, JobFunction fn) {
  return std::make_unique<LocalTransport>(workers, std::move(fn));
}

}  // namespace rocksweep::sweep
