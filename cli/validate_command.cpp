// `rocksweep validate FILE [--out DIR] [--workers N]`: the field validation of paper Table 3.
// One breakage parameter set (the file's base_scene) is run on every case over several seeds;
// the mean number of fragments larger than the case's smallest measured volume is compared with
// the measured count and the paper's own estimate.
#include "commands.hpp"

#include <rocksweep/common/input_error.hpp>
#include <rocksweep/common/json_validation.hpp>
#include <rocksweep/engine/simulate.hpp>
#include <rocksweep/studies/held_out.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <numbers>
#include <sstream>
#include <thread>
#include <vector>

namespace rocksweep::cli {
namespace {

using nlohmann::json;

struct CaseOutcome {
  std::vector<double> counts;          // per seed
  std::vector<double> largest_m3;      // per seed
  std::vector<double> wall_s;
  int failed = 0;
  std::string first_failure;
};

double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? std::nan("") : s / static_cast<double>(v.size());
}

double stddev(const std::vector<double>& v) {
  if (v.size() < 2) return 0.0;
  const double m = mean(v);
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}

double equivalentDiameter(double volume_m3) { return std::cbrt(6.0 * volume_m3 / std::numbers::pi); }

json caseScene(const json& base, const json& c, std::size_t case_index, int seed) {
  json scene = base;
  scene["block"] = scene.value("block", json::object());
  scene["block"].erase("diameter_m");
  scene["block"]["volume_m3"] = c.at("block_volume_m3");
  scene["drop_height_m"] = c.at("drop_height_m");
  scene["seed"] = static_cast<std::uint64_t>(case_index) * 100000u + static_cast<std::uint64_t>(seed);
  return scene;
}

// A count of fragments above V is meaningless if mass above V was booked as fines.
void checkMinimumSize(const json& base, const json& c, std::size_t i) {
  const json& b = base.at("breakage");
  const double d_block = equivalentDiameter(c.at("block_volume_m3").get<double>());
  const double d_min = std::max(b.value("d_min_m", 0.00025), b.value("d_min_fraction", 0.0) * d_block);
  const double d_count = equivalentDiameter(c.at("min_measured_volume_m3").get<double>());
  if (d_min > d_count)
    throw common::InputError("$.cases[" + std::to_string(i) + "].min_measured_volume_m3",
                             "counting threshold (equivalent diameter " + std::to_string(d_count) +
                                 " m) is below the simulated minimum fragment size " + std::to_string(d_min) +
                                 " m; lower $.base_scene.breakage.d_min_fraction");
}

void runValidate(const std::string& file, const std::string& out_dir, int workers) {
  const json spec = common::readJsonFile(file);
  common::validateAgainstSchema(spec, "validation");
  const json& cases = spec.at("cases");
  const int seeds = spec.value("seeds", 10);
  const double goal = spec.value("goal_relative_error", 0.1);
  for (std::size_t i = 0; i < cases.size(); ++i) {
    checkMinimumSize(spec.at("base_scene"), cases[i], i);
    try {
      common::validateAgainstSchema(caseScene(spec.at("base_scene"), cases[i], i, 0), "scene");
    } catch (const common::InputError& e) {
      throw common::InputError("$.base_scene", std::string("case ") + std::to_string(i) + ": " + e.what());
    }
  }

  std::vector<CaseOutcome> outcome(cases.size());
  std::vector<json> results(cases.size() * static_cast<std::size_t>(seeds));
  std::atomic<std::size_t> next{0};
  auto work = [&] {
    for (std::size_t k = next++; k < results.size(); k = next++) {
      const std::size_t ci = k / static_cast<std::size_t>(seeds);
      results[k] = engine::runScene(caseScene(spec.at("base_scene"), cases[ci], ci, static_cast<int>(k % seeds)));
    }
  };
  std::vector<std::jthread> pool;
  for (int w = 0; w < std::max(1, workers); ++w) pool.emplace_back(work);
  pool.clear();

  for (std::size_t k = 0; k < results.size(); ++k) {
    const std::size_t ci = k / static_cast<std::size_t>(seeds);
    const json& r = results[k];
    CaseOutcome& o = outcome[ci];
    if (r.value("status", "") != "ok") {
      if (o.failed++ == 0) o.first_failure = r.value("failure", "unknown");
      continue;
    }
    const double v_min = cases[ci].at("min_measured_volume_m3");
    double count = 0, largest = 0;
    for (const json& f : r.at("fragments")) {
      const double v = f.at("volume_m3");
      if (v > v_min) ++count;
      largest = std::max(largest, v);
    }
    o.counts.push_back(count);
    o.largest_m3.push_back(largest);
    o.wall_s.push_back(r.at("numerics").value("wall_time_s", 0.0));
  }

  std::ostringstream csv;
  csv << "case,block_volume_m3,drop_height_m,min_measured_volume_m3,measured_count,paper_estimate_count,"
         "simulated_count_mean,simulated_count_std,count_error,paper_error,largest_measured_m3,largest_simulated_mean_m3,"
         "largest_simulated_std_m3,seeds_ok,seeds_failed,mean_wall_s,within_goal\n";
  std::printf("Field validation (paper Table 3), %d seeds per case, goal |error| <= %.0f %%\n", seeds, goal * 100);
  std::printf("%-8s %7s %6s | %8s %6s %14s %7s %7s | %9s %15s | %s\n", "case", "V0 m3", "H m", "measured", "paper",
              "simulated", "error", "paper", "Vmax m3", "sim Vmax m3", "goal");
  bool all_ok = true;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const json& c = cases[i];
    const CaseOutcome& o = outcome[i];
    const double measured = c.at("measured_count");
    const double m = mean(o.counts), s = stddev(o.counts);
    const double err = (m - measured) / measured;
    const double paper = c.value("paper_estimate_count", 0);
    const double paper_err = paper > 0 ? (paper - measured) / measured : std::nan("");
    const bool ok = o.failed == 0 && std::abs(err) <= goal;
    all_ok = all_ok && ok;
    std::printf("%-8s %7.2f %6.1f | %8.0f %6.0f %8.1f ± %4.1f %+6.1f%% %+6.1f%% | %9.3g %8.3g ± %5.2g | %s%s\n",
                c.at("name").get<std::string>().c_str(), c.at("block_volume_m3").get<double>(),
                c.at("drop_height_m").get<double>(), measured, paper, m, s, 100 * err, 100 * paper_err,
                c.value("max_measured_volume_m3", std::nan("")), mean(o.largest_m3), stddev(o.largest_m3),
                ok ? "met" : "NOT met", o.failed ? (" (" + std::to_string(o.failed) + " failed: " + o.first_failure + ")").c_str() : "");
    csv << c.at("name").get<std::string>() << ',' << c.at("block_volume_m3").get<double>() << ','
        << c.at("drop_height_m").get<double>() << ',' << c.at("min_measured_volume_m3").get<double>() << ','
        << measured << ',' << paper << ',' << m << ',' << s << ',' << err << ',' << paper_err << ','
        << c.value("max_measured_volume_m3", std::nan("")) << ',' << mean(o.largest_m3) << ','
        << stddev(o.largest_m3) << ',' << o.counts.size() << ',' << o.failed << ',' << mean(o.wall_s) << ','
        << (ok ? "true" : "false") << '\n';
  }
  std::printf("one parameter set for all cases: %s\n", all_ok ? "goal met on every case" : "goal NOT met on every case");
  if (!out_dir.empty()) {
    std::filesystem::create_directories(out_dir);
    std::ofstream(std::filesystem::path(out_dir) / "validation.csv") << csv.str();
  }
}

// `--held-out`: the study is in rocksweep_studies (held_out.hpp); this prints and writes it.
void runHeldOutValidate(const std::string& file, const std::string& out_dir, int workers) {
  const json spec = common::readJsonFile(file);
  common::validateAgainstSchema(spec, "validation");
  if (!spec.contains("held_out")) throw common::InputError("$.held_out", "--held-out needs a \"held_out\" block (candidate grid) in the file");
  studies::HeldOutOptions o;
  o.workers = static_cast<unsigned>(workers);
  o.progress = [](std::size_t done, std::size_t total) { std::fprintf(stderr, "\rheld-out validation: %zu/%zu runs", done, total); };
  const json report = studies::runHeldOut(spec, o);
  std::fprintf(stderr, "\n");
  std::cout << studies::heldOutMarkdown(report);
  if (!out_dir.empty())
    for (const auto& f : studies::writeHeldOutFiles(report, out_dir)) std::cout << "wrote " << f.string() << "\n";
}

}  // namespace

void registerValidateCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("validate", "Field validation against the paper's Table 3 (fragment counts, largest fragment)");
  static std::string file, out_dir;
  static int workers = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  cmd->add_option("FILE", file, "validation file (schemas/validation.schema.json), e.g. schemas/examples/validation_table3.json")
      ->required();
  cmd->add_option("--out", out_dir, "directory for validation.csv");
  cmd->add_option("--workers", workers, "threads (default: cores)")->check(CLI::Range(1, 1024));
  static bool held_out = false;
  cmd->add_flag("--held-out", held_out, "held-out validation: each case predicted by the candidate set chosen on the other cases "
                                        "(the file's held_out block); writes held_out.{json,md,dat,gp,png} to --out");
  cmd->callback([] { held_out ? runHeldOutValidate(file, out_dir, workers) : runValidate(file, out_dir, workers); });
}

}  // namespace rocksweep::cli
