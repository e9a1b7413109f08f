// The drop-weight calibration (calibration.hpp): trial scenes, the runs, the tallies per energy,
// Wilson and normal intervals, the CSVs, summary, table and gnuplot scripts.
#include <rocksweep/studies/calibration.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <numbers>

#include <rocksweep/common/embedded_schemas.hpp>
#include <rocksweep/common/json_validation.hpp>
#include <rocksweep/common/scene_facts.hpp>
#include <rocksweep/engine/breakage/ab_t10.hpp>
#include <rocksweep/engine/breakage/progeny_curve.hpp>
#include <rocksweep/engine/contact_law.hpp>
#include <rocksweep/engine/simulate.hpp>
#include <rocksweep/studies/parallel_runs.hpp>

namespace rocksweep::studies {

using nlohmann::json;

namespace {

namespace bk = rocksweep::engine::breakage;
const double kG = rocksweep::common::defaultGravity_m_s2();  // the scene default the trials use
constexpr const auto& kSieveN = kCalibrationSieveN;

// A calibration spec's value at `key`, or the calibrate schema's default for it.
template <class T>
T specValue(const json& spec, const char* key) {
  return spec.value(key, common::schemaDefault("calibrate", std::string("/properties/") + key).get<T>());
}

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

struct MeanInterval {
  double mean = 0.0, low = 0.0, high = 0.0;
};

// Mean with its normal 95 % interval (1.96 standard errors; n >= 200 in the calibration).
MeanInterval meanInterval(const std::vector<double>& x) {
  MeanInterval m;
  if (x.empty()) return m;
  for (double v : x) m.mean += v;
  m.mean /= static_cast<double>(x.size());
  double ss = 0.0;
  for (double v : x) ss += (v - m.mean) * (v - m.mean);
  const double se = x.size() > 1 ? std::sqrt(ss / static_cast<double>(x.size() - 1) / static_cast<double>(x.size())) : 0.0;
  m.low = m.mean - 1.96 * se, m.high = m.mean + 1.96 * se;
  return m;
}

// Within 10 % of the law where the law's P is at least 0.2 (below, t10 is a few percent and the
// check is about its absolute size: within 10 % of A, i.e. 4.75 points on Table 2).
bool t10Check(const CalibrationReport& report, const CalibrationRow& r, const MeanInterval& t) {
  const double tolerance = 0.1 * std::max(r.t10_predicted, r.p_analytic >= 0.2 ? 0.0 : report.params.rule.t10_max_pct);
  return r.broken > 0 && std::abs(t.mean - r.t10_predicted) <= tolerance;
}

void writeCharts(const std::filesystem::path& dir) {
  std::ofstream p(dir / "probability.gp");
  p << "reset\nset terminal pngcairo size 900,600\nset output 'probability.png'\nset datafile separator ','\n"
       "set logscale x\nset xlabel 'specific input energy E (J/kg)'\nset ylabel 'breakage probability'\n"
       "set key top left\nset yrange [0:1.05]\n"
       "plot 'calibration_probability.csv' skip 1 u 1:5:6:7 w yerrorbars t 'measured (Wilson 95%)', "
       "'' skip 1 u 1:8 w lp t 'P(E) analytic', '' skip 1 u 1:9 w lp t 'P at received energy (lower bound)'\n";
  std::ofstream t(dir / "t10.gp");
  t << "reset\nset terminal pngcairo size 900,600\nset output 't10.png'\nset datafile separator ','\n"
       "set logscale x\nset xlabel 'specific input energy E (J/kg)'\nset ylabel 't10 of the product (%)'\n"
       "set key top left\n"
       "plot 'calibration_probability.csv' skip 1 u 1:10:11:12 w yerrorbars t 'simulated, broken grains (95%)', "
       "'' skip 1 u 1:13 w lp t 't10 = A P(E)', '' skip 1 u 1:16 w p t 'simulated, all grains', '' skip 1 u 1:17 w l t 'A "
       "P(E)^2'\n";
  std::ofstream s(dir / "sizes.gp");
  s << "reset\nset terminal pngcairo size 900,600\nset output 'sizes.png'\nset datafile separator ','\n"
       "set xlabel 'predicted passing t_n (%)'\nset ylabel 'measured passing (%)'\nset key top left\n"
       "set xrange [0:100]\nset yrange [0:100]\n"
       "plot 'calibration_sizes.csv' skip 1 u ($1==0?$5:1/0):6 w p pt 7 t 'single impact', "
       "'' skip 1 u ($1==1?$5:1/0):6 w p pt 5 t 'repeated impacts', x w l t 'y = x'\n";
}

}  // namespace

json calibrationTrialScene(const json& spec, double drop_height_m, int balls, std::uint64_t seed) {
  const double rg = 0.5 * spec.at("grain_diameter_m").get<double>();
  const double rb = 0.5 * spec.at("ball_diameter_m").get<double>();
  const double v = std::sqrt(2.0 * kG * drop_height_m);
  // The ball-grain Hertz contact time.
  const json& rock = spec.at("rock");
  const json& steel = spec.at("steel");
  const double scale = specValue<double>(spec, "stiffness_scale");
  const auto c = [&](const json& m) {
    const double nu = m.at("poisson_ratio");
    return (1.0 - nu * nu) / (scale * m.at("youngs_modulus_Pa").get<double>());
  };
  const double e_star = 1.0 / (c(rock) + c(steel));
  const double mg = rock.at("density_kg_m3").get<double>() * 4.0 / 3.0 * std::numbers::pi * rg * rg * rg;
  const double mb = steel.at("density_kg_m3").get<double>() * 4.0 / 3.0 * std::numbers::pi * rb * rb * rb;
  const double m_star = mg * mb / (mg + mb), r_star = rg * rb / (rg + rb);
  const double tc = engine::hertzCollisionTime_s(m_star, r_star, e_star, v);
  json scene;
  scene["materials"] = {{"rock", spec.at("rock")}, {"steel", spec.at("steel")}};
  scene["materials"]["steel"]["rigid_tool"] = true;
  // The drop-weight test's specific energy E = m_ball g h / m_grain counts all input energy as
  // the grain's: the anvil is a rigid base and the ball a rigid tool (no share of the loading work).
  scene["ground"] = {{"type", "plane"}, {"z_m", 0.0}, {"material", "steel"}, {"loading_work_split", "particle"}};
  json particles = json::array();
  particles.push_back({{"position_m", {0.0, 0.0, rg}}, {"radius_m", rg}, {"material", "rock"}, {"breakable", true}});
  // Repeated impacts: balls stacked one behind another arrive 200 contact times apart (at most
  // four radii): the impact before is over, and a slow ball's long flight is not stepped through
  // at a stiff grain's time step (0.75 s of flight at 60 J/kg took > 40 s per trial).
  const double gap_m = std::min(4.0 * rb, v * 200.0 * tc);
  for (int b = 0; b < balls; ++b) {
    const double z = 2.0 * rg + rb * (1.0 + 1e-3) + (2.0 * rb + gap_m) * b;
    particles.push_back({{"position_m", {0.0, 0.0, z}},
                         {"velocity_m_s", {0.0, 0.0, -v}},
                         {"radius_m", rb},
                         {"material", "steel"},
                         {"breakable", false}});
  }
  scene["particles"] = particles;
  scene["breakage"] = spec.at("breakage");
  if (!scene["breakage"].contains("d_min_fraction"))
    scene["breakage"]["d_min_fraction"] = common::schemaDefault("calibrate", "/properties/breakage/properties/d_min_fraction");
  // Duration: the flight to the last impact plus ~20 contact times.
  const double flight = balls > 1 ? gap_m * (balls - 1) / v : 0.0;
  scene["numerics"] = {{"stiffness_scale", scale},
                       {"dt_fraction", specValue<double>(spec, "dt_fraction")},
                       {"end_time_s", flight * 1.5 + 20.0 * tc}};
  scene["output"] = {{"particles", false}};
  scene["seed"] = seed;
  return scene;
}

CalibrationReport runCalibration(const json& spec, unsigned workers) {
  common::validateAgainstSchema(spec, "calibrate");
  // The breakage block and materials must make a valid scene: check one trial scene up front so a
  // bad spec fails with exit code 2 before anything runs or is written.
  common::validateAgainstSchema(calibrationTrialScene(spec, 1.0, std::max(1, specValue<int>(spec, "repeated_impacts")), 0),
                                "scene");
  CalibrationReport report;
  report.params = bk::parseBreakageParams(spec.at("breakage"));
  const bk::BreakageParams& params = report.params;
  const double dg = spec.at("grain_diameter_m"), db = spec.at("ball_diameter_m");
  report.grain_diameter_m = dg;
  const double mg = spec.at("rock").at("density_kg_m3").get<double>() * std::numbers::pi / 6.0 * dg * dg * dg;
  const double mb = spec.at("steel").at("density_kg_m3").get<double>() * std::numbers::pi / 6.0 * db * db * db;
  std::vector<double> energies, heights;
  if (spec.contains("specific_energies_J_kg")) {
    for (double e : spec.at("specific_energies_J_kg")) energies.push_back(e), heights.push_back(e * mg / (mb * kG));
  } else {
    for (double h : spec.at("drop_heights_m")) heights.push_back(h), energies.push_back(mb * kG * h / mg);
  }
  const int trials = spec.at("trials_per_energy");
  const int repeated = specValue<int>(spec, "repeated_impacts");
  const int repeated_trials = specValue<int>(spec, "repeated_trials_per_energy");
  const std::uint64_t seed = specValue<std::uint64_t>(spec, "seed");
  // Every trial is its own seeded run: run them all on the workers, then tally in trial order,
  // so the numbers do not depend on the worker count.
  std::vector<json> single(energies.size() * static_cast<std::size_t>(trials));
  std::vector<json> multi(energies.size() * static_cast<std::size_t>(repeated > 0 ? repeated_trials : 0));
  const std::size_t per_energy_multi = repeated > 0 ? static_cast<std::size_t>(repeated_trials) : 0;
  forEachIndex(single.size() + multi.size(), workers, [&](std::size_t i) {
    if (i < single.size()) {
      const std::size_t k = i / static_cast<std::size_t>(trials), t = i % static_cast<std::size_t>(trials);
      single[i] = engine::runScene(calibrationTrialScene(spec, heights[k], 1, seed + 1000003ULL * k + t));
    } else {
      const std::size_t j = i - single.size(), k = j / per_energy_multi, t = j % per_energy_multi;
      multi[j] = engine::runScene(calibrationTrialScene(spec, heights[k], repeated, seed + 7777777ULL + 1000003ULL * k + t));
    }
  });
  for (std::size_t k = 0; k < energies.size(); ++k) {
    CalibrationRow row;
    row.energy_J_kg = energies[k], row.height_m = heights[k], row.trials = trials;
    row.p_analytic = bk::breakageProbability(params.rule, dg, energies[k]);
    row.t10_predicted = bk::t10Percent(params.rule, row.p_analytic);
    const double e_min = bk::minSpecificEnergy(params.rule, dg);
    for (int t = 0; t < trials; ++t) {
      const json& r = single[k * static_cast<std::size_t>(trials) + static_cast<std::size_t>(t)];
      if (r.at("status") != "ok") {
        // A diverged trial is reported, not counted as broken or unbroken.
        ++row.failed;
        row.failures.push_back(r.value("failure", std::string{}));
        continue;
      }
      // Energy the grain actually received (loading work), as the excess over E_min.
      const double excess = r.at("breakage").at("max_initial_e_cum_J_kg");
      row.p_received += bk::breakageProbability(params.rule, dg, excess + e_min);
      row.received_ratio += (excess + e_min) / energies[k];
      if (r.at("breakage_events").get<int>() == 0) continue;
      ++row.broken;
      // The fineness of everything that came out of the grain (cascades included).
      const json& tn = r.at("product_tn_pct");
      row.t10_broken.push_back(tn.at("t10").get<double>());
      for (std::size_t n = 0; n < kSieveN.size(); ++n)
        row.passing_single[n] += tn.at("t" + std::to_string(static_cast<int>(kSieveN[n]))).get<double>();
    }
    row.trials = trials - row.failed;
    if (row.trials > 0) row.p_received /= row.trials, row.received_ratio /= row.trials;
    if (row.broken > 0)
      for (double& p : row.passing_single) p /= row.broken;
    for (int t = 0; repeated > 0 && t < repeated_trials; ++t) {
      const json& r = multi[k * per_energy_multi + static_cast<std::size_t>(t)];
      if (r.at("status") != "ok" || r.at("breakage_events").get<int>() == 0) continue;
      ++row.repeated_broken;
      const json& tn = r.at("product_tn_pct");
      for (std::size_t n = 0; n < kSieveN.size(); ++n)
        row.passing_repeated[n] += tn.at("t" + std::to_string(static_cast<int>(kSieveN[n]))).get<double>();
    }
    if (row.repeated_broken > 0)
      for (double& p : row.passing_repeated) p /= row.repeated_broken;
    report.rows.push_back(row);
  }
  return report;
}

json calibrationSummary(const CalibrationReport& report) {
  json summary = json::array();
  for (const auto& r : report.rows) {
    const Interval ci = r.trials > 0 ? wilson(r.broken, r.trials) : Interval{0.0, 1.0};
    const MeanInterval t = meanInterval(r.t10_broken);
    summary.push_back({{"energy_J_kg", r.energy_J_kg},
                       {"drop_height_m", r.height_m},
                       {"trials", r.trials},
                       {"broken", r.broken},
                       {"failed", r.failed},
                       {"p_measured", r.trials > 0 ? static_cast<double>(r.broken) / r.trials : 0.0},
                       {"ci_95", {ci.low, ci.high}},
                       {"p_analytic", r.p_analytic},
                       {"p_analytic_received", r.p_received},
                       {"received_ratio", r.received_ratio},
                       {"t10_product_pct", t.mean},
                       {"t10_product_ci_95_pct", {t.low, t.high}},
                       {"t10_law_pct", r.t10_predicted},
                       {"t10_rel_error", r.t10_predicted > 0.0 ? (t.mean - r.t10_predicted) / r.t10_predicted : 0.0},
                       {"t10_within_10pct", t10Check(report, r, t)},
                       {"t10_pooled_pct", r.trials > 0 ? t.mean * r.broken / r.trials : 0.0},
                       {"t10_pooled_law_pct", r.t10_predicted * r.p_analytic}});
  }
  return summary;
}

bool writeCalibrationFiles(const CalibrationReport& report, const std::filesystem::path& dir) {
  const double dg = report.grain_diameter_m;
  std::filesystem::create_directories(dir);
  {
    std::ofstream f(dir / "calibration_probability.csv");
    // t10_product_pct: mean t10 of the whole product of the broken grains, with its 95 %
    // interval, against the law t10 = A P(E) at the input energy (t10_law_pct). pooled: all
    // trials, unbroken grains at t10 = 0, against A P(E)^2. received_ratio: the grain's loading
    // work over the input energy.
    f << "energy_J_kg,drop_height_m,trials,broken,p_measured,ci_low,ci_high,p_analytic,p_analytic_received,"
         "t10_product_pct,t10_ci_low_pct,t10_ci_high_pct,t10_law_pct,t10_rel_error,t10_within_10pct,"
         "t10_pooled_pct,t10_pooled_law_pct,received_ratio,failed\n";
    f.precision(10);
    for (const auto& r : report.rows) {
      const Interval ci = r.trials > 0 ? wilson(r.broken, r.trials) : Interval{0.0, 1.0};
      const MeanInterval t = meanInterval(r.t10_broken);
      const double pooled = r.trials > 0 ? t.mean * r.broken / r.trials : 0.0;
      f << r.energy_J_kg << ',' << r.height_m << ',' << r.trials << ',' << r.broken << ','
        << (r.trials > 0 ? static_cast<double>(r.broken) / r.trials : 0.0) << ',' << ci.low << ',' << ci.high << ','
        << r.p_analytic << ',' << r.p_received << ',' << t.mean << ',' << t.low << ',' << t.high << ',' << r.t10_predicted << ','
        << (r.t10_predicted > 0.0 ? (t.mean - r.t10_predicted) / r.t10_predicted : 0.0) << ',' << (t10Check(report, r, t) ? 1 : 0)
        << ',' << pooled << ',' << r.t10_predicted * r.p_analytic << ',' << r.received_ratio << ',' << r.failed << '\n';
    }
  }
  {
    std::ofstream f(dir / "calibration_sizes.csv");
    f << "repeated,energy_J_kg,n,size_m,predicted_pct,measured_pct\n";
    f.precision(10);
    for (const auto& r : report.rows) {
      // The law's progeny curve at t10 = A P(E) against the broken grains' mean product.
      const bk::ProgenyCurve curve(r.t10_predicted, report.params.family);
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
  std::ofstream(dir / "calibration.json") << calibrationSummary(report).dump(2) << '\n';
  // Charts need gnuplot; the CSVs and scripts are the product, the PNGs a convenience.
  const std::string cmd = "cd '" + dir.string() + "' && gnuplot probability.gp sizes.gp t10.gp > /dev/null 2>&1";
  return std::system(cmd.c_str()) == 0;
}

std::string formatCalibrationTable(const CalibrationReport& report) {
  std::string out;
  char line[512];
  std::snprintf(line, sizeof line, "%10s %7s %9s %18s %9s %8s %7s\n", "E (J/kg)", "broken", "P(E)", "t10 product (95%)", "A P(E)",
                "error", "ok");
  out += line;
  for (const CalibrationRow& r : report.rows) {
    const MeanInterval t = meanInterval(r.t10_broken);
    std::snprintf(line, sizeof line, "%10.1f %3d/%-3d %9.3f %6.2f [%5.2f,%5.2f] %9.2f %+7.1f%% %7s\n", r.energy_J_kg, r.broken,
                  r.trials, r.p_analytic, t.mean, t.low, t.high, r.t10_predicted,
                  r.t10_predicted > 0.0 ? 100.0 * (t.mean - r.t10_predicted) / r.t10_predicted : 0.0,
                  t10Check(report, r, t) ? "yes" : "NO");
    out += line;
  }
  return out;
}

}  // namespace rocksweep::studies
