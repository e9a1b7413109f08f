#pragma once
#include <chrono>
#include <functional>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include <rocksweep/sweep/job_event.hpp>

namespace rocksweep::sweep {

// The job function a worker runs: scene in, result document out. Default: engine::runScene.
// Injectable so the scheduler, store and resume logic are tested without the DEM engine.
using JobFunction = std::function<nlohmann::json(const nlohmann::json& scene)>;

// Runs one job: parses the scene, calls `fn`, times it, and turns the result into stored text.
// A result with "status": "failed" or an exception is a failed outcome with its reason; never throws.
// Volatile fields (numerics.wall_time_s) are moved out of the result so that result_json is a
// pure function of the job id (bit-identical across runs, resumes and worker counts).
JobOutcome executeJob(const JobFunction& fn, const JobAssignment& job, const std::string& worker);

// A message from a worker to the scheduler: "ready for work", carrying the outcome of its last
// job if it had one.
struct WorkerMessage {
  int worker = 0;
  std::optional<JobOutcome> outcome;
};

// Scheduler side of master-worker self-scheduling: each worker asks, the scheduler answers
// with a job or a stop. Implementations: local threads (local_transport.hpp) and Open MPI ranks
// (mpi_transport.hpp; MPI calls live only in sweep/src/mpi_*.cpp).
class MasterTransport {
 public:
  virtual ~MasterTransport() = default;
  virtual int workerCount() const = 0;
  // The next message, or std::nullopt if none came within `timeout`.
  virtual std::optional<WorkerMessage> receive(std::chrono::milliseconds timeout) = 0;
  virtual void assign(int worker, const JobAssignment& job) = 0;
  virtual void stop(int worker) = 0;  // no more work: the worker ends its loop
  virtual std::string workerName(int worker) const = 0;
};

}  // namespace rocksweep::sweep
