#pragma once
// The drop-weight calibration of the breakage model (paper §2.2 / Fig. 2, `rocksweep calibrate`).
// A steel ball falls on a rock grain resting on a steel anvil; each trial is one seeded engine run
// (runScene), so the calibration exercises exactly the breakage model the sweeps use. Per input
// energy: the breakage probability with its Wilson interval against P(E), the t10 of the broken
// grains' product against the law t10 = A P(E), and their size distribution against the progeny
// curve (single and repeated impacts).
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <rocksweep/engine/breakage/fragmentation.hpp>

namespace rocksweep::studies {

// The sieve sizes d_grain / n of the size comparison.
inline constexpr std::array<double, 6> kCalibrationSieveN{2, 4, 10, 25, 50, 75};

// One input energy's tallies.
struct CalibrationRow {
  double energy_J_kg = 0.0, height_m = 0.0;
  int trials = 0, broken = 0, failed = 0;  // trials: those that did not fail
  double p_analytic = 0.0, p_received = 0.0, t10_predicted = 0.0, received_ratio = 0.0;
  std::vector<double> t10_broken;  // t10 of each broken grain's whole product, %
  std::array<double, 6> passing_single{}, passing_repeated{};
  int repeated_broken = 0;
  std::vector<std::string> failures;  // why each failed single-impact trial diverged, in trial order
};

struct CalibrationReport {
  engine::breakage::BreakageParams params;  // the spec's breakage block
  double grain_diameter_m = 0.0;
  std::vector<CalibrationRow> rows;  // one per energy, in the spec's order
};

// The scene of one trial: `balls` steel balls stacked above the grain, falling from
// `drop_height_m` (the speed at the first impact).
nlohmann::json calibrationTrialScene(const nlohmann::json& spec, double drop_height_m, int balls, std::uint64_t seed);

// Checks the spec (schemas/calibrate.schema.json, and one trial scene against the scene schema:
// common::InputError before anything runs), then runs every trial on `workers` threads and
// tallies them in trial order, so the numbers do not depend on the worker count.
CalibrationReport runCalibration(const nlohmann::json& spec, unsigned workers);

// calibration_probability.csv, calibration_sizes.csv, calibration.json and the gnuplot scripts
// probability.gp, sizes.gp, t10.gp in `dir` (created), then the charts. Returns false when
// gnuplot did not render them (the CSVs and scripts are the product, the PNGs a convenience).
bool writeCalibrationFiles(const CalibrationReport& report, const std::filesystem::path& dir);

// The per-energy summary (calibration.json, `calibrate --json`) and the printed table.
nlohmann::json calibrationSummary(const CalibrationReport& report);
std::string formatCalibrationTable(const CalibrationReport& report);

}  // namespace rocksweep::studies
