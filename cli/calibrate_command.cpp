// `rocksweep calibrate SPEC.json [--out DIR]`: the drop-weight test of paper §2.2 / Fig. 2.
// A steel ball falls on a rock grain resting on a steel anvil; each trial is one seeded engine run
// (runScene), so the calibration exercises exactly the breakage model the sweeps use.
#include "commands.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <numbers>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <rocksweep/engine/breakage/ab_t10.hpp>
#include <rocksweep/engine/breakage/fragmentation.hpp>
#include <rocksweep/engine/breakage/progeny_curve.hpp>
#include <rocksweep/engine/json_validation.hpp>
#include <rocksweep/engine/simulate.hpp>

namespace rocksweep::cli {
namespace {

using nlohmann::json;
namespace bk = rocksweep::engine::breakage;
constexpr double kG = 9.81;
constexpr std::array<double, 6> kSieveN{2, 4, 10, 25, 50, 75};

struct Interval {
  double low, high;
};

// Wilson score interval (95 %) for k successes in n trials.
Interval wilson(int k, int n) {
  const double z = 1.96, p = static_cast<double>(k) / n, z2n = z * z / n;
  const double centre = (p + z2n / 2.0) / (1.0 + z2n);
  const double half = z * std::sqrt(p * (1.0 - p) / n + z2n / (4.0 * n)) / (1.0 + z2n);
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

// Mass passing (fraction) at `size` from a result's psd (linear in log size).
double passingAt(const json& psd, double size) {
  for (std::size_t i = 1; i < psd.size(); ++i) {
    const double s0 = psd[i - 1].at("size_m"), s1 = psd[i].at("size_m");
    if (size <= s1) {
      const double p0 = psd[i - 1].at("passing"), p1 = psd[i].at("passing");
      const double w = std::clamp(std::log(size / s0) / std::log(s1 / s0), 0.0, 1.0);
      return p0 + w * (p1 - p0);
    }
  }
  return psd.empty() ? 0.0 : psd.back().at("passing").get<double>();
}

json trialScene(const json& spec, double drop_height_m, int balls, std::uint64_t seed) {
  const double rg = 0.5 * spec.at("grain_diameter_m").get<double>();
  const double rb = 0.5 * spec.at("ball_diameter_m").get<double>();
  const double v = std::sqrt(2.0 * kG * drop_height_m);
  json scene;
  scene["materials"] = {{"rock", spec.at("rock")}, {"steel", spec.at("steel")}};
  scene["ground"] = {{"type", "plane"}, {"z_m", 0.0}, {"material", "steel"}};
  json particles = json::array();
  particles.push_back({{"position_m", {0.0, 0.0, rg}}, {"radius_m", rg}, {"material", "rock"}, {"breakable", true}});
  for (int b = 0; b < balls; ++b) {
    // Repeated impacts: balls stacked three diameters apart arrive one after another.
    const double z = 2.0 * rg + rb * (1.0 + 1e-3) + 6.0 * rb * b;
    particles.push_back({{"position_m", {0.0, 0.0, z}}, {"velocity_m_s", {0.0, 0.0, -v}}, {"radius_m", rb},
                         {"material", "steel"}, {"breakable", false}});
  }
  scene["particles"] = particles;
  scene["breakage"] = spec.at("breakage");
  if (!scene["breakage"].contains("d_min_fraction")) scene["breakage"]["d_min_fraction"] = 0.1;
  // Duration: the ball's flight to the last impact plus ~20 ball-grain Hertz contact times.
  const json& rock = spec.at("rock");
  const json& steel = spec.at("steel");
  const double scale = spec.value("stiffness_scale", 1.0);
  const auto c = [&](const json& m) {
    const double nu = m.at("poisson_ratio");
    return (1.0 - nu * nu) / (scale * m.at("youngs_modulus_Pa").get<double>());
  };
  const double e_star = 1.0 / (c(rock) + c(steel));
  const double mg = rock.at("density_kg_m3").get<double>() * 4.0 / 3.0 * std::numbers::pi * rg * rg * rg;
  const double mb = steel.at("density_kg_m3").get<double>() * 4.0 / 3.0 * std::numbers::pi * rb * rb * rb;
  const double m_star = mg * mb / (mg + mb), r_star = rg * rb / (rg + rb);
  const double tc = 2.87 * std::pow(m_star * m_star / (r_star * e_star * e_star * v), 0.2);
  const double flight = balls > 1 ? 6.0 * rb * (balls - 1) / v : 0.0;
  scene["numerics"] = {{"stiffness_scale", scale},
                       {"dt_fraction", spec.value("dt_fraction", 0.05)},
                       {"end_time_s", flight * 1.5 + 20.0 * tc}};
  scene["output"] = {{"particles", false}};
  scene["seed"] = seed;
  return scene;
}

struct EnergyRow {
  double energy_J_kg = 0.0, height_m = 0.0;
  int trials = 0, broken = 0, failed = 0;
  double p_analytic = 0.0, p_received = 0.0, t10_measured = 0.0, t10_predicted = 0.0;
  std::array<double, 6> passing_single{}, passing_repeated{};
  int repeated_broken = 0;
};

void writeCharts(const std::filesystem::path& dir) {
  std::ofstream p(dir / "probability.gp");
  p << "reset\nset terminal pngcairo size 900,600\nset output 'probability.png'\nset datafile separator ','\n"
       "set logscale x\nset xlabel 'specific input energy E (J/kg)'\nset ylabel 'breakage probability'\n"
       "set key top left\nset yrange [0:1.05]\n"
       "plot 'calibration_probability.csv' skip 1 u 1:5:6:7 w yerrorbars t 'measured (Wilson 95%)', "
       "'' skip 1 u 1:8 w lp t 'P(E) analytic', '' skip 1 u 1:9 w lp t 'P at received energy (lower bound)'\n";
  std::ofstream s(dir / "sizes.gp");
  s << "reset\nset terminal pngcairo size 900,600\nset output 'sizes.png'\nset datafile separator ','\n"
       "set xlabel 'predicted passing t_n (%)'\nset ylabel 'measured passing (%)'\nset key top left\n"
       "set xrange [0:100]\nset yrange [0:100]\n"
       "plot 'calibration_sizes.csv' skip 1 u ($1==0?$5:1/0):6 w p pt 7 t 'single impact', "
       "'' skip 1 u ($1==1?$5:1/0):6 w p pt 5 t 'repeated impacts', x w l t 'y = x'\n";
}

int runCalibration(const std::string& spec_path, const std::string& out_dir) {
  const json spec = engine::readJsonFile(spec_path);
  engine::validateAgainstSchema(spec, "calibrate");
  // The breakage block and materials must make a valid scene: check one trial scene up front so a
  // bad spec fails with exit code 2 before anything runs or is written.
  engine::validateAgainstSchema(trialScene(spec, 1.0, std::max(1, spec.value("repeated_impacts", 0)), 0), "scene");
  const bk::BreakageParams params = bk::parseBreakageParams(spec.at("breakage"));
  const double dg = spec.at("grain_diameter_m"), db = spec.at("ball_diameter_m");
  const double mg = spec.at("rock").at("density_kg_m3").get<double>() * std::numbers::pi / 6.0 * dg * dg * dg;
  const double mb = spec.at("steel").at("density_kg_m3").get<double>() * std::numbers::pi / 6.0 * db * db * db;
  std::vector<double> energies, heights;
  if (spec.contains("specific_energies_J_kg")) {
    for (double e : spec.at("specific_energies_J_kg")) energies.push_back(e), heights.push_back(e * mg / (mb * kG));
  } else {
    for (double h : spec.at("drop_heights_m")) heights.push_back(h), energies.push_back(mb * kG * h / mg);
  }
  const int trials = spec.at("trials_per_energy");
  const int repeated = spec.value("repeated_impacts", 0);
  const int repeated_trials = spec.value("repeated_trials_per_energy", 20);
  const std::uint64_t seed = spec.value("seed", std::uint64_t{0});
  std::vector<EnergyRow> rows;
  for (std::size_t k = 0; k < energies.size(); ++k) {
    EnergyRow row;
    row.energy_J_kg = energies[k], row.height_m = heights[k], row.trials = trials;
    row.p_analytic = bk::breakageProbability(params.rule, dg, energies[k]);
    row.t10_predicted = bk::t10Percent(params.rule, row.p_analytic);
    const double e_min = bk::minSpecificEnergy(params.rule, dg);
    for (int t = 0; t < trials; ++t) {
      const json r = engine::runScene(trialScene(spec, heights[k], 1, seed + 1000003ULL * k + static_cast<std::uint64_t>(t)));
      if (r.at("status") != "ok") {
        // A diverged trial is reported, not counted as broken or unbroken.
        ++row.failed;
        std::cerr << "calibrate: trial failed: " << r.value("failure", std::string{}) << "\n";
        continue;
      }
      // Energy the grain actually received (loading work), as the excess over E_min.
      const double excess = r.at("breakage").at("max_initial_e_cum_J_kg");
      row.p_received += bk::breakageProbability(params.rule, dg, excess + e_min);
      if (r.at("breakage_events").get<int>() == 0) continue;
      ++row.broken;
      row.t10_measured += 100.0 * passingAt(r.at("psd"), dg / 10.0);
      for (std::size_t n = 0; n < kSieveN.size(); ++n) row.passing_single[n] += 100.0 * passingAt(r.at("psd"), dg / kSieveN[n]);
    }
    row.trials = trials - row.failed;
    if (row.trials > 0) row.p_received /= row.trials;
    if (row.broken > 0) {
      row.t10_measured /= row.broken;
      for (double& p : row.passing_single) p /= row.broken;
    }
    for (int t = 0; repeated > 0 && t < repeated_trials; ++t) {
      const json r = engine::runScene(trialScene(spec, heights[k], repeated, seed + 7777777ULL + 1000003ULL * k + static_cast<std::uint64_t>(t)));
      if (r.at("status") != "ok" || r.at("breakage_events").get<int>() == 0) continue;
      ++row.repeated_broken;
      for (std::size_t n = 0; n < kSieveN.size(); ++n) row.passing_repeated[n] += 100.0 * passingAt(r.at("psd"), dg / kSieveN[n]);
    }
    if (row.repeated_broken > 0)
      for (double& p : row.passing_repeated) p /= row.repeated_broken;
    rows.push_back(row);
    std::cerr << "calibrate: E = " << row.energy_J_kg << " J/kg: " << row.broken << "/" << trials << " broken\n";
  }

  const std::filesystem::path dir(out_dir);
  std::filesystem::create_directories(dir);
  {
    std::ofstream f(dir / "calibration_probability.csv");
    // p_analytic_received: P at the loading work the grain received (a lower bound for broken
    // grains, which stop accumulating when they break). t10_instantaneous_pct = A P / 2: a grain
    // breaks as soon as P(e_cum) passes its strength U, so broken grains have t10 = A U with
    // U uniform below P.
    f << "energy_J_kg,drop_height_m,trials,broken,p_measured,ci_low,ci_high,p_analytic,p_analytic_received,"
         "t10_measured_pct,t10_predicted_pct,t10_instantaneous_pct,failed\n";
    f.precision(10);
    for (const auto& r : rows) {
      const Interval ci = r.trials > 0 ? wilson(r.broken, r.trials) : Interval{0.0, 1.0};
      f << r.energy_J_kg << ',' << r.height_m << ',' << r.trials << ',' << r.broken << ','
        << (r.trials > 0 ? static_cast<double>(r.broken) / r.trials : 0.0) << ',' << ci.low << ',' << ci.high << ',' << r.p_analytic << ','
        << r.p_received << ',' << r.t10_measured << ',' << r.t10_predicted << ',' << 0.5 * r.t10_predicted << ','
        << r.failed << '\n';
    }
  }
  {
    std::ofstream f(dir / "calibration_sizes.csv");
    f << "repeated,energy_J_kg,n,size_m,predicted_pct,measured_pct\n";
    f.precision(10);
    for (const auto& r : rows) {
      // Predicted passing from the t_n law at the t10 broken grains should have on average
      // (A P / 2, see above).
      const bk::ProgenyCurve curve(0.5 * r.t10_predicted, params.family);
      for (std::size_t n = 0; n < kSieveN.size(); ++n) {
        if (r.broken > 0)
          f << 0 << ',' << r.energy_J_kg << ',' << kSieveN[n] << ',' << dg / kSieveN[n] << ','
            << 100.0 * curve.passing(1.0 / kSieveN[n]) << ',' << r.passing_single[n] << '\n';
        if (r.repeated_broken > 0)
          f << 1 << ',' << r.energy_J_kg << ',' << kSieveN[n] << ',' << dg / kSieveN[n] << ','
            << 100.0 * curve.passing(1.0 / kSieveN[n]) << ',' << r.passing_repeated[n] << '\n';
      }
    }
  }
  writeCharts(dir);
  json summary = json::array();
  for (const auto& r : rows) {
    const Interval ci = r.trials > 0 ? wilson(r.broken, r.trials) : Interval{0.0, 1.0};
    summary.push_back({{"energy_J_kg", r.energy_J_kg}, {"drop_height_m", r.height_m}, {"trials", r.trials},
                       {"broken", r.broken}, {"failed", r.failed},
                       {"p_measured", r.trials > 0 ? static_cast<double>(r.broken) / r.trials : 0.0},
                       {"ci_95", {ci.low, ci.high}}, {"p_analytic", r.p_analytic},
                       {"p_analytic_received", r.p_received}, {"t10_measured_pct", r.t10_measured},
                       {"t10_predicted_pct", r.t10_predicted},
                       {"t10_instantaneous_pct", 0.5 * r.t10_predicted}});
  }
  std::ofstream(dir / "calibration.json") << summary.dump(2) << '\n';
  // Charts need gnuplot; the CSVs and scripts are the product, the PNGs a convenience.
  const std::string cmd = "cd '" + dir.string() + "' && gnuplot probability.gp sizes.gp > /dev/null 2>&1";
  if (std::system(cmd.c_str()) != 0) std::cerr << "calibrate: gnuplot unavailable; wrote the .gp scripts only\n";
  std::cout << summary.dump(2) << '\n';
  return 0;
}

}  // namespace

void registerCalibrateCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("calibrate", "Drop-weight calibration of the breakage model (paper Fig. 2)");
  auto spec = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>("calibration_out");
  cmd->add_option("spec", *spec, "calibration spec (schemas/calibrate.schema.json)")->required();
  cmd->add_option("--out", *out, "output directory for CSV, gnuplot scripts and charts");
  cmd->callback([spec, out] {
    const int rc = runCalibration(*spec, *out);
    if (rc != 0) throw CLI::RuntimeError(rc);
  });
}

}  // namespace rocksweep::cli
