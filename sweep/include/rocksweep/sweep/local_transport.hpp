#pragma once
#include <memory>

#include <rocksweep/sweep/transport.hpp>

namespace rocksweep::sweep {

// `workers` threads in this process, each running `fn` on the jobs it is assigned. The threads
// start at construction and are joined at destruction (after every worker was stopped); a job
// function still running at destruction is waited for.
std::unique_ptr<MasterTransport> makeLocalTransport(int workers, JobFunction fn);

}  // namespace rocksweep::sweep
