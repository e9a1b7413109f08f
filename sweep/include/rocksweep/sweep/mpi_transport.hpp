#pragma once
#include <memory>
#include <optional>
#include <string>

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

// How this process takes part in a run, decided once at start.
struct Role {
  std::optional<Session> session;              // held for the whole run when launched by MPI
  std::unique_ptr<MasterTransport> transport;  // rank 0 of several: the MPI master; else null (local)
  std::string mode = "local";                  // "local" or "mpi"
};
// Under mpirun with more than one rank, ranks >= 1 serve jobs with `fn` until released and this
// returns true (the caller then exits); rank 0 gets the master transport in `role`. Otherwise
// (no launcher, one rank, or a build without MPI) `role` stays local and this returns false.
inline bool joinMpiIfLaunched(Role& role, const JobFunction& fn) {
  if (!launchedByMpi() || !available()) return false;
  role.session.emplace();
  if (role.session->size() <= 1) return false;
  if (role.session->rank() != 0) {
    serveAsWorker(*role.session, fn);
    return true;
  }
  role.transport = makeMasterTransport(*role.session);
  role.mode = "mpi";
  return false;
}

}  // namespace rocksweep::sweep::mpi
