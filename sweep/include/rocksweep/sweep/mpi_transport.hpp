#pragma once
#include <memory>

#include <rocksweep/sweep/transport.hpp>

namespace rocksweep::sweep::mpi {

// True when this process was started by an MPI launcher (mpirun/srun set OMPI_COMM_WORLD_SIZE,
// PMI_SIZE or PMIX_RANK). Makes no MPI call.
bool launchedByMpi();
// Whether this build has the Open MPI transport (ROCKSWEEP_ENABLE_MPI).
bool available();

// MPI_Init_thread(MPI_THREAD_FUNNELED) .. MPI_Finalize. Only the thread that made the Session
// calls MPI (the scheduler thread on rank 0; the SQLite writer thread never does).
class Session {
 public:
  Session();
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;
  int rank() const noexcept { return rank_; }
  int size() const noexcept { return size_; }

 private:
  int rank_ = 0, size_ = 1;
};

// Rank 0: ranks 1..size-1 are the workers. Messages: worker -> master READY or RESULT (a result
// is also a request for more work), master -> worker JOB or STOP.
std::unique_ptr<MasterTransport> makeMasterTransport(Session& session);
// Ranks >= 1: asks rank 0 for jobs and runs them with `fn` until told to stop.
void serveAsWorker(Session& session, const JobFunction& fn);

}  // namespace rocksweep::sweep::mpi
