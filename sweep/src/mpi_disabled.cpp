// Built instead of mpi_transport.cpp when ROCKSWEEP_ENABLE_MPI is OFF: same interface, no MPI.
#include <rocksweep/sweep/mpi_transport.hpp>

#include <cstdlib>
#include <stdexcept>

namespace rocksweep::sweep::mpi {

bool launchedByMpi() { return std::getenv("OMPI_COMM_WORLD_SIZE") || std::getenv("PMI_SIZE") || std::getenv("PMIX_RANK"); }
bool available() { return false; }
Session::Session() { throw std::runtime_error("this rocksweep was built without MPI (ROCKSWEEP_ENABLE_MPI=OFF)"); }
Session::~Session() = default;
std::unique_ptr<MasterTransport> makeMasterTransport(Session&) {
  throw std::runtime_error("this rocksweep was built without MPI");
}
void serveAsWorker(Session&, const JobFunction&) { throw std::runtime_error("this rocksweep was built without MPI"); }

}  // namespace rocksweep::sweep::mpi
