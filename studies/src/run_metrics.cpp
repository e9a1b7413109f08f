#include <rocksweep/studies/run_metrics.hpp>

#include <chrono>
#include <ctime>
#include <cmath>
#include <stdexcept>

#include <rocksweep/common/input_error.hpp>
#include <rocksweep/engine/scene_defaults.hpp>
#include <rocksweep/engine/simulate.hpp>
#include <rocksweep/results/job_metrics.hpp>
#include <rocksweep/results/job_record.hpp>

namespace rocksweep::studies {

double threadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

TimedRun runTimed(const nlohmann::json& scene) {
  TimedRun run;
  const double c0 = threadCpuSeconds();
  const auto t0 = std::chrono::steady_clock::now();
  run.result = engine::runScene(scene);
  run.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  run.cpu_time_s = threadCpuSeconds() - c0;
  return run;
}

std::vector<double> psdGrid(double block_diameter_m, double lo_fraction, std::size_t n) {
  return results::logSpacedSizes(lo_fraction * block_diameter_m, block_diameter_m, n);
}

RunMetrics metricsOf(const nlohmann::json& scene, const TimedRun& run) {
  RunMetrics m;
  const nlohmann::json& r = run.result;
  m.wall_time_s = run.wall_time_s;
  m.cpu_time_s = run.cpu_time_s;
  m.steps = r.at("numerics").at("steps").get<double>();
  m.ok = r.value("status", "") == "ok";
  if (!m.ok) {
    m.failure = r.value("failure", "failed");
    return m;
  }
  if (!r.contains("rockfall"))
    throw common::InputError("$", "the convergence study needs a rockfall scene (block + drop_height_m)");
  const auto job = results::makeJobRecord(
      "seed " + std::to_string(scene.value("seed", engine::sceneDefault<int>("/properties/seed"))), scene, nullptr, r);
  if (!job) throw common::InputError("$", "the convergence study needs a rockfall scene (block + drop_height_m)");
  const results::JobMetrics jm = results::computeJobMetrics(*job, results::UltimateCurve{});
  m.relative_breakage = jm.breakage.relative_breakage;
  m.d50_m = jm.d50_m;
  m.n_fragments = static_cast<double>(jm.n_fragments);
  m.block_diameter_m = job->block_diameter_m;
  for (double d : psdGrid(job->block_diameter_m)) m.passing.push_back(jm.analysis_psd.passingAt(d));
  return m;
}

double psdL1(const std::vector<double>& sizes_m, const std::vector<double>& a, const std::vector<double>& b) {
  if (sizes_m.size() != a.size() || a.size() != b.size()) throw std::invalid_argument("psdL1: curves on different grids");
  double sum = 0.0;
  for (std::size_t i = 1; i < sizes_m.size(); ++i) {
    const double h = std::log(sizes_m[i] / sizes_m[i - 1]);
    sum += 0.5 * h * (std::abs(a[i] - b[i]) + std::abs(a[i - 1] - b[i - 1]));
  }
  return sum;
}

}  // namespace rocksweep::studies
