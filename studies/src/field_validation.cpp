#include <rocksweep/studies/field_validation.hpp>

#include <rocksweep/common/embedded_schemas.hpp>
#include <rocksweep/common/input_error.hpp>
#include <rocksweep/common/json_validation.hpp>
#include <rocksweep/common/scene_facts.hpp>
#include <rocksweep/engine/simulate.hpp>
#include <rocksweep/results/job_metrics.hpp>
#include <rocksweep/studies/run_metrics.hpp>
#include <rocksweep/studies/parallel_runs.hpp>
#include <rocksweep/studies/report_files.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <set>
#include <stdexcept>
#include <sstream>

namespace rocksweep::studies {
namespace {

using common::InputError;
using nlohmann::json;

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

json caseScene(const json& base, const json& c, std::size_t case_index, int seed) {
  return fieldCaseScene(base, c, static_cast<std::uint64_t>(case_index) * 100000u + static_cast<std::uint64_t>(seed));
}

// A count of fragments above V is meaningless if mass above V was booked as fines.
void checkMinimumSize(const json& scene, const json& c, std::size_t i) {
  const double d_min = resolvedFragmentSize_m(scene);
  const double d_count = common::equivalentDiameter_m(c.at("min_measured_volume_m3").get<double>());
  if (d_min > d_count)
    throw InputError("$.cases[" + std::to_string(i) + "].min_measured_volume_m3",
                     "counting threshold (equivalent diameter " + num(d_count) +
                         " m) is below the simulated minimum fragment size " + num(d_min) +
                         " m; lower $.base_scene.breakage.d_min_fraction");
}

}  // namespace

FragmentCount countFragments(const json& result, double min_volume_m3) {
  FragmentCount n;
  for (const json& f : result.at("fragments")) {
    const double v = f.at("volume_m3");
    if (v > min_volume_m3) ++n.above;
    n.largest_m3 = std::max(n.largest_m3, v);
  }
  return n;
}

json fieldCaseScene(const json& base, const json& field_case, std::uint64_t seed) {
  json scene = base;
  scene["block"] = scene.value("block", json::object());
  scene["block"].erase("diameter_m");
  scene["block"]["volume_m3"] = field_case.at("block_volume_m3");
  scene["drop_height_m"] = field_case.at("drop_height_m");
  scene["seed"] = seed;
  return scene;
}

double resolvedFragmentSize_m(const json& scene) {
  json probe = scene;
  probe["numerics"] = probe.value("numerics", json::object());
  probe["numerics"]["max_steps"] = 1;
  probe["numerics"].erase("end_time_s");
  const json r = engine::runScene(probe);
  const auto b = r.find("breakage");
  if (b == r.end() || !b->is_object() || !b->contains("d_min_m"))
    throw InputError("$.base_scene.breakage", "the field validation needs a breakage block");
  return b->at("d_min_m").get<double>();
}

ValidationReport runFieldValidation(const json& spec, unsigned workers, const ValidationProgress& progress, bool half_d_min) {
  common::validateAgainstSchema(spec, "validation");
  const json& cases = spec.at("cases");
  const json& base = spec.at("base_scene");
  ValidationReport report;
  report.name = spec.value("name", "");
  report.breakage = base.value("breakage", json(nullptr));
  report.seeds = spec.value("seeds", common::schemaDefault("validation", "/properties/seeds").get<int>());
  report.goal_relative_error =
      spec.value("goal_relative_error", common::schemaDefault("validation", "/properties/goal_relative_error").get<double>());
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const json scene = caseScene(base, cases[i], i, 0);
    try {
      common::validateAgainstSchema(scene, "scene");
    } catch (const InputError& e) {
      throw InputError("$.base_scene", "case " + std::to_string(i) + ": " + e.what());
    }
    checkMinimumSize(scene, cases[i], i);
  }

  report.fragmented_share = results::defaultFragmentedShare();
  json half_base;
  if (half_d_min) {
    if (!base.contains("breakage") || !base.at("breakage").contains("d_min_fraction"))
      throw InputError("$.base_scene.breakage.d_min_fraction", "--half-d-min halves it: state it in the base scene");
    report.half_d_min_fraction = base.at("breakage").at("d_min_fraction").get<double>() / 2;
    half_base = base;
    half_base["breakage"]["d_min_fraction"] = report.half_d_min_fraction;
    try {
      common::validateAgainstSchema(caseScene(half_base, cases[0], 0, 0), "scene");
    } catch (const InputError& e) {
      throw InputError("--half-d-min", e.what());
    }
  }

  const std::size_t seeds = static_cast<std::size_t>(report.seeds);
  const std::size_t per_pass = cases.size() * seeds;
  std::vector<json> results(per_pass);
  std::vector<RunOutcome> outcomes(per_pass * (half_d_min ? 2 : 1));
  std::mutex progress_mutex;
  auto tell = [&](std::size_t k, bool finished, bool failed) {
    if (!progress) return;
    const std::lock_guard lock(progress_mutex);
    progress({std::to_string(k), std::to_string((k % per_pass) / seeds) + (k >= per_pass ? " half" : ""), finished, failed,
              outcomes.size()});
  };
  forEachIndex(outcomes.size(), workers, [&](std::size_t k) {
    const std::size_t ci = (k % per_pass) / seeds;
    tell(k, false, false);
    const TimedRun run = runTimed(caseScene(k < per_pass ? base : half_base, cases[ci], ci, static_cast<int>(k % seeds)));
    outcomes[k] = outcomeOf(run.result, cases[ci], report.fragmented_share, run.cpu_time_s);
    tell(k, true, !outcomes[k].ok);
    if (k < per_pass) results[k] = run.result;
  });

  report.cases.resize(cases.size());
  for (std::size_t k = 0; k < results.size(); ++k) {
    const std::size_t ci = k / seeds;
    const json& r = results[k];
    ValidationCaseResult& o = report.cases[ci];
    if (r.value("status", "") != "ok") {
      if (o.failed++ == 0) o.first_failure = r.value("failure", "unknown");
      continue;
    }
    const FragmentCount n = countFragments(r, cases[ci].at("min_measured_volume_m3").get<double>());
    o.counts.push_back(n.above);
    o.largest_m3.push_back(n.largest_m3);
    o.wall_s.push_back(r.at("numerics").value("wall_time_s", 0.0));
  }
  report.all_within_goal = true;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    ValidationCaseResult& o = report.cases[i];
    o.input = cases[i];
    const double measured = cases[i].at("measured_count");
    o.count_mean = mean(o.counts);
    o.count_std = stddev(o.counts);
    o.count_error = (o.count_mean - measured) / measured;
    const double paper = cases[i].value("paper_estimate_count", 0);
    o.paper_error = paper > 0 ? (paper - measured) / measured : std::nan("");
    o.largest_mean_m3 = mean(o.largest_m3);
    o.largest_std_m3 = stddev(o.largest_m3);
    o.within_goal = o.failed == 0 && std::abs(o.count_error) <= report.goal_relative_error;
    report.all_within_goal = report.all_within_goal && o.within_goal;
    auto pass = [&](std::size_t offset) {
      return summariseCase(std::vector<RunOutcome>(outcomes.begin() + static_cast<long>(offset + i * seeds),
                                                   outcomes.begin() + static_cast<long>(offset + (i + 1) * seeds)),
                           cases[i]);
    };
    o.given = pass(0);
    if (half_d_min) o.half_d_min = pass(per_pass);
  }
  return report;
}

std::string formatValidationTable(const ValidationReport& report) {
  std::ostringstream out;
  char line[512];
  std::snprintf(line, sizeof line, "Field validation (paper Table 3), %d seeds per case, goal |error| <= %.0f %%\n", report.seeds,
                report.goal_relative_error * 100);
  out << line;
  std::snprintf(line, sizeof line, "%-8s %7s %6s | %8s %6s %14s %7s %7s | %9s %15s | %s\n", "case", "V0 m3", "H m", "measured",
                "paper", "simulated", "error", "paper", "Vmax m3", "sim Vmax m3", "goal");
  out << line;
  for (const auto& o : report.cases) {
    const json& c = o.input;
    const std::string failures = o.failed ? " (" + std::to_string(o.failed) + " failed: " + o.first_failure + ")" : std::string();
    std::snprintf(
        line, sizeof line, "%-8s %7.2f %6.1f | %8.0f %6.0f %8.1f ± %4.1f %+6.1f%% %+6.1f%% | %9.3g %8.3g ± %5.2g | %s%s\n",
        c.at("name").get<std::string>().c_str(), c.at("block_volume_m3").get<double>(), c.at("drop_height_m").get<double>(),
        c.at("measured_count").get<double>(), c.value("paper_estimate_count", 0.0), o.count_mean, o.count_std,
        100 * o.count_error, 100 * o.paper_error, c.value("max_measured_volume_m3", std::nan("")), o.largest_mean_m3,
        o.largest_std_m3, o.within_goal ? "met" : "NOT met", failures.c_str());
    out << line;
  }
  out << "one parameter set for all cases: " << (report.all_within_goal ? "goal met on every case" : "goal NOT met on every case")
      << "\n";
  out << "\nGiven fragmentation (largest piece < " << sig(report.fragmented_share, 3)
      << " of the block; Table 3's inventories are of rockfalls that fragmented and say nothing about incidence):\n"
      << "mean / median / 10-90 % / measured value's percentile over the runs that fragmented\n";
  std::snprintf(line, sizeof line, "%-8s | %-26s | %-40s | %s\n", "case", "incidence [95 % Wilson]", "count", "largest m3");
  out << line;
  auto given = [&](const std::string& label, const CaseSummary& g) {
    const json j = caseSummaryJson(g);
    std::snprintf(line, sizeof line, "%-8s | %-26s | %-40s | %s\n", label.c_str(), incidenceCell(j).c_str(),
                  distributionCell(j["count"]).c_str(), distributionCell(j["largest_m3"]).c_str());
    out << line;
  };
  for (const auto& o : report.cases) given(o.input.at("name").get<std::string>(), o.given);
  if (report.half_d_min_fraction > 0) {
    out << "\nCounts converged in resolution: the same seeds at d_min_fraction " << sig(2 * report.half_d_min_fraction, 3)
        << " (first row) and " << sig(report.half_d_min_fraction, 3) << " (second row), given fragmentation; CPU s per run\n";
    for (const auto& o : report.cases) {
      const std::string name = o.input.at("name").get<std::string>();
      given(name, o.given);
      given(name + " half", *o.half_d_min);
      out << "         CPU s per run " << sig(o.given.cpu_s_per_run, 3) << " -> " << sig(o.half_d_min->cpu_s_per_run, 3) << "\n";
    }
  }
  return out.str();
}

std::string validationCsv(const ValidationReport& report) {
  std::string s =
      csvRow({"case", "block_volume_m3", "drop_height_m", "min_measured_volume_m3", "measured_count", "paper_estimate_count",
              "simulated_count_mean", "simulated_count_std", "count_error", "paper_error", "largest_measured_m3",
              "largest_simulated_mean_m3", "largest_simulated_std_m3", "seeds_ok", "seeds_failed", "mean_wall_s", "within_goal"});
  for (const auto& o : report.cases) {
    const json& c = o.input;
    s += csvRow({c.at("name").get<std::string>(), num(c.at("block_volume_m3").get<double>()),
                 num(c.at("drop_height_m").get<double>()), num(c.at("min_measured_volume_m3").get<double>()),
                 num(c.at("measured_count").get<double>()), num(c.value("paper_estimate_count", 0.0)), num(o.count_mean),
                 num(o.count_std), num(o.count_error), num(o.paper_error), num(c.value("max_measured_volume_m3", std::nan(""))),
                 num(o.largest_mean_m3), num(o.largest_std_m3), std::to_string(o.counts.size()), std::to_string(o.failed),
                 num(mean(o.wall_s)), o.within_goal ? "true" : "false"});
  }
  return s;
}

json validationJson(const ValidationReport& report) {
  json cases = json::array();
  auto finite = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  for (const auto& o : report.cases) {
    cases.push_back({{"case", o.input},
                     {"simulated_count_mean", finite(o.count_mean)},
                     {"simulated_count_std", finite(o.count_std)},
                     {"count_error", finite(o.count_error)},
                     {"paper_error", finite(o.paper_error)},
                     {"largest_simulated_mean_m3", finite(o.largest_mean_m3)},
                     {"largest_simulated_std_m3", finite(o.largest_std_m3)},
                     {"counts", o.counts},
                     {"largest_m3", o.largest_m3},
                     {"seeds_ok", o.counts.size()},
                     {"seeds_failed", o.failed},
                     {"first_failure", o.first_failure},
                     {"within_goal", o.within_goal},
                     {"given_fragmentation", caseSummaryJson(o.given)},
                     {"half_d_min", o.half_d_min ? caseSummaryJson(*o.half_d_min) : json(nullptr)}});
  }
  return {{"name", report.name},
          {"seeds", report.seeds},
          {"goal_relative_error", report.goal_relative_error},
          {"all_within_goal", report.all_within_goal},
          {"breakage", report.breakage},
          {"fragmented_share", report.fragmented_share},
          {"half_d_min_fraction", report.half_d_min_fraction > 0 ? json(report.half_d_min_fraction) : json(nullptr)},
          {"incidence_note", "Table 3 says nothing about incidence: its inventories are of rockfalls that fragmented"},
          {"cases", cases}};
}

std::optional<std::vector<std::string>> parameterSetDifferences(const json& validated, const json& spec) {
  const json* base = spec.is_object() && spec.contains("base_scene") ? &spec["base_scene"] : nullptr;
  if (!base || !base->is_object() || !base->contains("breakage") || !(*base)["breakage"].is_object()) return std::nullopt;
  const json& swept_block = (*base)["breakage"];
  std::set<std::string> swept;
  auto note = [&](const json& member) {
    const std::string path = member.is_object() ? member.value("path", "") : "";
    if (path.rfind("breakage.", 0) == 0) swept.insert(path.substr(9, path.find_first_of(".[", 9) - 9));
    if (path == "breakage") swept.insert("*");
  };
  for (const auto& p : spec.value("parameters", json::array())) {
    note(p);
    for (const auto& z : p.value("zip", json::array())) note(z);
  }
  if (swept.count("*")) return std::vector<std::string>{};
  std::set<std::string> keys;
  for (const json* b : {&validated, &swept_block})
    if (b->is_object())
      for (auto it = b->begin(); it != b->end(); ++it) keys.insert(it.key());
  auto valueOf = [](const json& block, const std::string& key) -> json {
    if (block.is_object() && block.contains(key)) return block[key];
    try {
      return common::schemaDefault("scene", "/definitions/breakage/properties/" + key);
    } catch (const std::logic_error&) {
      return nullptr;  // no default: absent
    }
  };
  std::vector<std::string> out;
  for (const auto& k : keys) {
    if (swept.count(k)) continue;
    const json a = valueOf(validated, k), b = valueOf(swept_block, k);
    const bool same = a.is_number() && b.is_number() ? a.get<double>() == b.get<double>() : a == b;
    if (!same) out.push_back(k + " " + (a.is_null() ? "absent" : a.dump()) + " vs " + (b.is_null() ? "absent" : b.dump()));
  }
  return out;
}

}  // namespace rocksweep::studies
