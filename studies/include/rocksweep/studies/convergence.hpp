#pragma once
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace rocksweep::studies {

// One rung of the ladder: numerical settings applied on top of the study's scene.
// Keys are the five knobs of the study; an absent knob keeps the scene's own value.
struct NumericalSetting {
  std::string label;
  std::optional<double> dt_fraction;       // numerics.dt_fraction
  std::optional<double> stiffness_scale;   // numerics.stiffness_scale
  std::optional<double> d_min_fraction;    // breakage.d_min_fraction
  std::optional<int> laguerre_iterations;  // breakage.laguerre_iterations
  std::optional<double> skin_fraction;     // numerics.skin_fraction

  nlohmann::json applyTo(const nlohmann::json& scene) const;  // returns a copy
  std::string describe() const;                               // "dt_fraction=0.1 stiffness_scale=1 ..."
};

// The default ladder: setting 0 is the reference (the finest of every knob: dt_fraction 0.1,
// stiffness 1, d_min_fraction `reference_d_min_fraction`, 40 Laguerre iterations, skin 0.2);
// then each knob changed alone from the reference (dt_fraction also finer, 0.05, and
// d_min_fraction at 2/3, 4/3 and 2 times the reference's, as checks of the reference itself),
// and the current scene/sweep default (dt 0.2, stiffness 1, d_min 0.1, 20 iterations, skin 0.1)
// with cheaper variants of it.
std::vector<NumericalSetting> defaultLadder(double reference_d_min_fraction = 0.075);

struct ConvergenceOptions {
  nlohmann::json scene;                                    // a rockfall scene with a breakage block
  int seeds = 4;                                           // seeds scene.seed + 0 .. seeds - 1 for every setting
  double tolerance = 0.05;                                 // on the combined error (see SettingSummary::combined_error)
  unsigned workers = 1;                                    // concurrent runs (timings are per run either way)
  std::vector<NumericalSetting> ladder = defaultLadder();  // ladder[0] is the reference
};

struct MeanStd {
  double mean = 0.0;
  double stddev = 0.0;  // sample standard deviation over the seeds (0 for one seed)
};

struct SettingSummary {
  NumericalSetting setting;
  int runs = 0;
  int failed = 0;             // runs whose result status is not "ok"
  std::string first_failure;  // the first failure reason, if any
  MeanStd wall_time_s;
  MeanStd cpu_time_s;  // the run's thread CPU time: the cost used below (load-proof)
  MeanStd steps;
  MeanStd relative_breakage;
  MeanStd d50_m;
  MeanStd n_fragments;
  // Errors of the ensemble means against the reference ensemble means.
  double br_abs_error = 0.0;  // |mean B_r - ref mean B_r|
  double br_rel_error = 0.0;  // br_abs_error / ref mean B_r
  double d50_rel_error = 0.0;
  double n_fragments_rel_error = 0.0;
  double psd_l1 = 0.0;  // L1 in ln d between the seed-mean passing curves
  // Significance: the B_r difference in units of its standard error
  // sqrt(s^2/n + s_ref^2/n_ref); below 2 the difference is within the stochastic spread.
  double br_z = 0.0;
  // max(br_rel_error, d50_rel_error, psd_l1): relative errors of the design-chart outputs
  // (psd_l1 is a mean relative size shift). The fragment count is reported, not included:
  // it is set by the smallest fragment allowed (a model choice) rather than by the numerics.
  double combined_error = 0.0;
  bool meets_tolerance = false;  // no failed run and combined_error <= tolerance
  bool pareto = false;           // no other setting is both cheaper (CPU time) and more accurate
};

struct ConvergenceReport {
  nlohmann::json scene;
  int seeds = 0;
  double tolerance = 0.0;
  std::vector<SettingSummary> settings;  // settings[0] is the reference
  // The reference's own seed spread: std of B_r, and the mean L1 of each seed's PSD from the
  // ensemble-mean PSD (the noise floor under which PSD differences mean nothing).
  double reference_br_std = 0.0;
  double reference_psd_l1_spread = 0.0;
  std::optional<std::size_t> cheapest_meeting;  // least mean CPU time within tolerance
};

// Runs every setting over every seed. Throws common::InputError when the scene is not a
// rockfall breakage scene, when seeds < 1, or when the reference itself fails.
ConvergenceReport runConvergence(const ConvergenceOptions& options);

// Writes convergence.csv, convergence.md, convergence.gp (+ convergence.png via gnuplot when
// installed), convergence_data.dat and convergence_pareto.dat into `dir`; returns the printed table.
std::string writeConvergenceReport(const ConvergenceReport& report, const std::filesystem::path& dir);

}  // namespace rocksweep::studies
