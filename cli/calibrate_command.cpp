// `rocksweep calibrate SPEC.json [--out DIR]`: the drop-weight test of paper §2.2 / Fig. 2.
// Option parsing and printing only; the study (trial scenes, runs, tallies, files) is
// studies/calibration.
#include "commands.hpp"

#include <algorithm>
#include <iostream>
#include <memory>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include <rocksweep/common/json_validation.hpp>
#include <rocksweep/studies/calibration.hpp>

namespace rocksweep::cli {
namespace {

int runCalibration(const std::string& spec_path, const std::string& out_dir, bool json_out, unsigned workers) {
  const studies::CalibrationReport report = studies::runCalibration(common::readJsonFile(spec_path), workers);
  for (const studies::CalibrationRow& row : report.rows) {
    for (const std::string& why : row.failures) std::cerr << "calibrate: trial failed: " << why << "\n";
    std::cerr << "calibrate: E = " << row.energy_J_kg << " J/kg: " << row.broken << "/" << row.trials + row.failed << " broken\n";
  }
  if (!studies::writeCalibrationFiles(report, out_dir))
    std::cerr << "calibrate: gnuplot unavailable; wrote the .gp scripts only\n";
  if (json_out) {
    std::cout << studies::calibrationSummary(report).dump(2) << '\n';
  } else {
    std::cout << studies::formatCalibrationTable(report);
  }
  return 0;
}

}  // namespace

void registerCalibrateCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("calibrate", "Drop-weight calibration of the breakage model (paper Fig. 2)");
  auto spec = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>("calibration_out");
  cmd->add_option("spec", *spec, "calibration spec (schemas/calibrate.schema.json)")->required();
  auto json_out = std::make_shared<bool>(false);
  cmd->add_option("--out", *out, "output directory for CSV, gnuplot scripts and charts")->capture_default_str();
  cmd->add_flag("--json", *json_out, "print the per-energy summary as JSON instead of the table");
  auto workers = std::make_shared<unsigned>(std::max(1u, std::thread::hardware_concurrency()));
  cmd->add_option("--workers", *workers, "trials run at once (results do not depend on it)")
      ->check(CLI::Range(1u, 4096u))
      ->capture_default_str();
  cmd->callback([spec, out, json_out, workers] {
    const int rc = runCalibration(*spec, *out, *json_out, *workers);
    if (rc != 0) throw CLI::RuntimeError(rc);
  });
}

}  // namespace rocksweep::cli
