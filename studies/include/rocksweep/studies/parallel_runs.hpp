#pragma once
#include <cstddef>
#include <functional>
#include <string>

namespace rocksweep::studies {

// A run of a study starting or finishing, for a progress line and its ETA (common::EtaModel).
struct RunEvent {
  std::string run;        // unique among the study's runs
  std::string group;      // runs of one group cost alike (a field case, a candidate on a case)
  bool finished = false;  // false: the run starts
  bool failed = false;    // finished with status "failed"
  std::size_t total = 0;  // runs in the study, as far as known
  bool cached = false;    // finished without running: its outcome came from a run cache (run_cache.hpp); no start event
};
// Called from the worker threads, one call at a time (the study holds a lock around it).
using RunProgress = std::function<void(const RunEvent&)>;

// Runs task(0) .. task(n - 1) on `workers` threads (>= 1), each index exactly once. Results are
// written by index by the task itself, so the outcome does not depend on the thread count.
// The first exception thrown by a task is rethrown after every worker has stopped.
void forEachIndex(std::size_t n, unsigned workers, const std::function<void(std::size_t)>& task);

}  // namespace rocksweep::studies
