#pragma once
#include <cstdint>
#include <string>

namespace rocksweep::sweep {

// A job handed to a worker: its id and the exact scene text stored for it.
struct JobAssignment {
  std::string job_id;
  std::string scene_json;
};

// What a worker reports back for one job.
struct JobOutcome {
  std::string job_id;
  std::string worker;  // "host:pid:t3" (thread) or "host:pid:r2" (MPI rank)
  bool failed = false;
  std::string failure_reason;  // empty unless failed
  std::string result_json;     // the result document; empty when the job threw
  double wall_time_s = 0;      // measured around the job function
};

// A job a run adds to its sweep (replicates by precision): registered as pending before it runs.
struct NewJob {
  std::int64_t sweep_id = 0;
  std::string job_id, scene_json, params_json, derived_json;
  std::uint64_t seed = 0;
};

// A state change the store writer applies; all events come from the scheduler thread, in order.
struct JobEvent {
  enum class Kind { Started, Finished, Added } kind = Kind::Started;
  std::string job_id;
  std::string worker;
  std::string at_utc;  // started_at for Started, finished_at for Finished
  JobOutcome outcome;  // Finished only
  NewJob added;        // Added only
};

}  // namespace rocksweep::sweep
