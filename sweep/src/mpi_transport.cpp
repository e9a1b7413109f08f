#include <rocksweep/sweep/mpi_transport.hpp>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <mpi.h>
#include <unistd.h>

namespace rocksweep::sweep::mpi {
namespace {

enum Tag : int { kReady = 1, kResult = 2, kJob = 3, kStop = 4 };

void check(int rc, const char* what) {
  if (rc != MPI_SUCCESS) throw std::runtime_error(std::string("MPI error in ") + what);
}

// Length-prefixed fields: results are arbitrary text and must arrive byte for byte.
void putField(std::string& buf, const std::string& s) {
  const std::uint64_t n = s.size();
  buf.append(reinterpret_cast<const char*>(&n), sizeof n);
  buf.append(s);
}
std::string getField(const std::vector<char>& buf, std::size_t& pos) {
  std::uint64_t n = 0;
  if (pos + sizeof n > buf.size()) throw std::runtime_error("truncated MPI message");
  std::memcpy(&n, buf.data() + pos, sizeof n);
  pos += sizeof n;
  if (pos + n > buf.size()) throw std::runtime_error("truncated MPI message");
  std::string s(buf.data() + pos, static_cast<std::size_t>(n));
  pos += static_cast<std::size_t>(n);
  return s;
}

std::string packOutcome(const JobOutcome& o) {
  std::string buf;
  putField(buf, o.job_id);
  putField(buf, o.worker);
  putField(buf, o.failed ? "1" : "0");
  putField(buf, o.failure_reason);
  putField(buf, o.result_json);
  buf.append(reinterpret_cast<const char*>(&o.wall_time_s), sizeof o.wall_time_s);
  return buf;
}
JobOutcome unpackOutcome(const std::vector<char>& buf) {
  std::size_t pos = 0;
  JobOutcome o;
  o.job_id = getField(buf, pos);
  o.worker = getField(buf, pos);
  o.failed = getField(buf, pos) == "1";
  o.failure_reason = getField(buf, pos);
  o.result_json = getField(buf, pos);
  if (pos + sizeof o.wall_time_s > buf.size()) throw std::runtime_error("truncated MPI message");
  std::memcpy(&o.wall_time_s, buf.data() + pos, sizeof o.wall_time_s);
  return o;
}

std::vector<char> receiveBytes(const MPI_Status& probed) {
  int count = 0;
  check(MPI_Get_count(&probed, MPI_BYTE, &count), "MPI_Get_count");
  std::vector<char> buf(static_cast<std::size_t>(count));
  check(MPI_Recv(buf.data(), count, MPI_BYTE, probed.MPI_SOURCE, probed.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE), "MPI_Recv");
  return buf;
}

void sendBytes(const std::string& bytes, int dest, int tag) {
  if (bytes.size() > static_cast<std::size_t>(INT32_MAX)) throw std::runtime_error("MPI message larger than 2 GiB");
  check(MPI_Send(bytes.data(), static_cast<int>(bytes.size()), MPI_BYTE, dest, tag, MPI_COMM_WORLD), "MPI_Send");
}

class MpiMasterTransport final : public MasterTransport {
 public:
  explicit MpiMasterTransport(Session& s) : size_(s.size()) {}
  int workerCount() const override { return size_ - 1; }
  std::string workerName(int worker) const override { return "rank " + std::to_string(worker + 1); }

  std::optional<WorkerMessage> receive(std::chrono::milliseconds timeout) override {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    int polls = 0;
    for (;;) {
      int flag = 0;
      MPI_Status st;
      check(MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st), "MPI_Iprobe");
      if (flag) {
        std::vector<char> buf = receiveBytes(st);
        WorkerMessage m;
        m.worker = st.MPI_SOURCE - 1;
        if (st.MPI_TAG == kResult) m.outcome = unpackOutcome(buf);
        return m;
      }
      if (std::chrono::steady_clock::now() >= deadline) return std::nullopt;
      // Spin briefly (tiny jobs answer within microseconds), then back off to spare the core.
      if (++polls > 1000) std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
  }
  void assign(int worker, const JobAssignment& job) override {
    std::string buf;
    putField(buf, job.job_id);
    putField(buf, job.scene_json);
    sendBytes(buf, worker + 1, kJob);
  }
  void stop(int worker) override { sendBytes(std::string(), worker + 1, kStop); }

 private:
  int size_;
};

}  // namespace

bool launchedByMpi() { return std::getenv("OMPI_COMM_WORLD_SIZE") || std::getenv("PMI_SIZE") || std::getenv("PMIX_RANK"); }
bool available() { return true; }

Session::Session() {
  int provided = 0;
  check(MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided), "MPI_Init_thread");
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
}
Session::~Session() { MPI_Finalize(); }

std::unique_ptr<MasterTransport> makeMasterTransport(Session& session) { return std::make_unique<MpiMasterTransport>(session); }

void serveAsWorker(Session& session, const JobFunction& fn) {
  char host[256] = {};
  gethostname(host, sizeof host - 1);
  const std::string name = std::string(host) + ":" + std::to_string(getpid()) + ":r" + std::to_string(session.rank());
  sendBytes(std::string(), 0, kReady);
  for (;;) {
    MPI_Status st;
    check(MPI_Probe(0, MPI_ANY_TAG, MPI_COMM_WORLD, &st), "MPI_Probe");
    std::vector<char> buf = receiveBytes(st);
    if (st.MPI_TAG == kStop) return;
    std::size_t pos = 0;
    JobAssignment job;
    job.job_id = getField(buf, pos);
    job.scene_json = getField(buf, pos);
    sendBytes(packOutcome(executeJob(fn, job, name)), 0, kResult);
  }
}

}  // namespace rocksweep::sweep::mpi
