#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace rocksweep::studies {

// A scene run once through engine::runScene, timed from outside (scene parsing and breakage
// set-up included). The engine runs a scene on the calling thread, so that thread's CPU time is
// the run's cost even on a loaded machine, where wall time also counts time waiting for a core.
struct TimedRun {
  nlohmann::json result;
  double wall_time_s = 0.0;
  double cpu_time_s = 0.0;  // CLOCK_THREAD_CPUTIME_ID of the calling thread
};
TimedRun runTimed(const nlohmann::json& scene);
// CPU seconds the calling thread has used (CLOCK_THREAD_CPUTIME_ID): a run's cost on a loaded machine.
double threadCpuSeconds();

// What the convergence study compares between runs of a rockfall breakage scene. B_r, d50 and
// the PSD come from rocksweep_results (computeJobMetrics, paper-band F_u), not recomputed here.
struct RunMetrics {
  bool ok = false;      // result status "ok"
  std::string failure;  // engine failure reason when !ok
  double wall_time_s = 0.0;
  double cpu_time_s = 0.0;
  double steps = 0.0;
  double relative_breakage = 0.0;  // Einav B_r (dimensionless)
  double d50_m = 0.0;              // mass median size, m
  double n_fragments = 0.0;
  double block_diameter_m = 0.0;
  // Mass passing F(d) on the study's common grid (see psdGrid), dimensionless in [0, 1].
  std::vector<double> passing;
};

// The grid the PSD curves are compared on: `n` sizes log-spaced over [lo_fraction d_i, d_i].
std::vector<double> psdGrid(double block_diameter_m, double lo_fraction = 1e-3, std::size_t n = 400);

// Metrics of a finished rockfall result. A failed result gives ok = false and no metrics.
// Throws rocksweep::common::InputError when an ok result lacks what the metrics need.
RunMetrics metricsOf(const nlohmann::json& scene, const TimedRun& run);

// L1 distance between two mass-passing curves on the same log-spaced grid, integrated in ln d
// (trapezoid): the mean shift of the curves in ln d, so 0.05 ~ sizes off by ~5 %.
double psdL1(const std::vector<double>& sizes_m, const std::vector<double>& a, const std::vector<double>& b);

}  // namespace rocksweep::studies
