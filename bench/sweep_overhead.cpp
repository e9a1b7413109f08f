// Scheduler + store overhead: a sweep of N tiny jobs (default 10,000) through the real plan ->
// SQLite store -> scheduler -> writer path, with a trivial injected job function, so the time
// measured is rocksweep's own cost per job. Goal: < 1 ms per job.
//
//   sweep_overhead_bench [--jobs N] [--workers W] [--db PATH]
//   mpirun -n K sweep_overhead_bench [--jobs N]        (rank 0 schedules, K-1 worker ranks)
//
// Prints one line per phase and a JSON summary line ("bench: {...}").
#include <rocksweep/sweep/local_transport.hpp>
#include <rocksweep/sweep/mpi_transport.hpp>
#include <rocksweep/sweep/scheduler.hpp>
#include <rocksweep/sweep/store.hpp>
#include <rocksweep/sweep/sweep_spec.hpp>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>
#include <thread>

#include <unistd.h>

using namespace rocksweep::sweep;
using Clock = std::chrono::steady_clock;

namespace {

double secondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// A result of realistic shape but trivial cost (a few hundred bytes, like a small PSD).
nlohmann::json tinyJob(const nlohmann::json& scene) {
  const auto seed = scene.at("seed").get<std::uint64_t>();
  nlohmann::json psd = nlohmann::json::array();
  for (int i = 0; i < 8; ++i) psd.push_back({{"size_m", 0.01 * (i + 1)}, {"passing", (i + 1) / 8.0}});
  return {{"status", "ok"}, {"n_fragments", static_cast<int>(seed % 97)}, {"psd", psd}, {"numerics", {{"steps", 1}}}};
}

nlohmann::json benchSpec(int jobs) {
  // 100 heights x (jobs / 100) replicates of a rockfall scene: seeds make every job distinct.
  nlohmann::json heights = nlohmann::json::array();
  for (int i = 0; i < 100; ++i) heights.push_back(5.0 + i);
  return {{"name", "bench"},
          {"base_scene", nlohmann::json::parse(R"({"materials": {"rock": {"youngs_modulus_Pa": 5.2e10, "poisson_ratio": 0.25,
                                                   "density_kg_m3": 2930}}, "block": {"diameter_m": 1}})")},
          {"parameters", nlohmann::json::array({{{"path", "drop_height_m"}, {"values", heights}}})},
          {"replicates", std::max(1, jobs / 100)},
          {"max_jobs", 1000000}};
}

}  // namespace

int main(int argc, char** argv) {
  int jobs = 10000, workers = 2;
  std::optional<std::filesystem::path> db_arg;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--jobs"))
      jobs = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--workers"))
      workers = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--db"))
      db_arg = argv[i + 1];
  }
  mpi::Role role;
  if (mpi::joinMpiIfLaunched(role, tinyJob)) return 0;
  auto& transport = role.transport;
  const std::string& mode = role.mode;

  const auto db =
      db_arg.value_or(std::filesystem::temp_directory_path() / ("rocksweep-bench-" + std::to_string(getpid()) + ".db"));
  std::filesystem::remove(db);
  std::filesystem::remove(db.string() + "-wal");
  std::filesystem::remove(db.string() + "-shm");

  auto t = Clock::now();
  const SweepPlan plan = planSweep(benchSpec(jobs), ".");
  const double plan_s = secondsSince(t);

  Store store(db, Store::Mode::ReadWrite);
  t = Clock::now();
  const auto sweep_id = store.registerSweep(plan);
  const double register_s = secondsSince(t);

  const auto queued = store.jobsToRun(sweep_id, false);
  if (!transport) transport = makeLocalTransport(workers, tinyJob);
  t = Clock::now();
  const auto summary = runScheduler(store, queued, *transport, {});
  const double run_s = secondsSince(t);

  // Same job function called directly: the part of run_s that is not scheduler/store overhead.
  t = Clock::now();
  std::size_t bytes = 0;
  for (const auto& q : queued) bytes += tinyJob(nlohmann::json::parse(q.scene_json)).dump().size();
  const double job_only_s = secondsSince(t);

  const auto n = static_cast<double>(queued.size());
  const auto done = store.countsByState().at("done");
  const double per_job_ms = 1e3 * (run_s - job_only_s / std::max(1, transport->workerCount())) / n;
  std::cout << "mode " << mode << ", " << transport->workerCount() << " workers, " << queued.size() << " jobs (" << done
            << " done)\n"
            << "plan (expand + validate every scene): " << plan_s << " s = " << 1e3 * plan_s / n << " ms/job\n"
            << "register jobs in the store:          " << register_s << " s = " << 1e3 * register_s / n << " ms/job\n"
            << "run (scheduler + store + job):       " << run_s << " s = " << n / run_s << " jobs/s\n"
            << "job function alone (serial):         " << job_only_s << " s (" << bytes / queued.size() << " B result)\n"
            << "scheduler + store overhead per job:  " << per_job_ms << " ms (goal < 1 ms)\n";
  nlohmann::json j = {{"mode", mode},
                      {"workers", transport->workerCount()},
                      {"jobs", queued.size()},
                      {"done", done},
                      {"plan_s", plan_s},
                      {"register_s", register_s},
                      {"run_s", run_s},
                      {"jobs_per_s", n / run_s},
                      {"job_only_s", job_only_s},
                      {"overhead_ms_per_job", per_job_ms},
                      {"interrupted", summary.interrupted}};
  std::cout << "bench: " << j.dump() << "\n";
  if (!db_arg) {
    std::filesystem::remove(db);
  }
  return done == static_cast<std::int64_t>(queued.size()) ? 0 : 1;
}
