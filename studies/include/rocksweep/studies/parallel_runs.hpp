#pragma once
#include <cstddef>
#include <functional>

namespace rocksweep::studies {

// Runs task(0) .. task(n - 1) on `workers` threads (>= 1), each index exactly once. Results are
// written by index by the task itself, so the outcome does not depend on the thread count.
// The first exception thrown by a task is rethrown after every worker has stopped.
void forEachIndex(std::size_t n, unsigned workers, const std::function<void(std::size_t)>& task);

}  // namespace rocksweep::studies
