#include <rocksweep/studies/sensitivity.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>

#include <rocksweep/common/input_error.hpp>
#include <rocksweep/common/json_validation.hpp>
#include <rocksweep/common/scene_facts.hpp>
#include <rocksweep/studies/field_validation.hpp>
#include <rocksweep/studies/parallel_runs.hpp>
#include <rocksweep/studies/report_files.hpp>
#include <rocksweep/studies/run_metrics.hpp>

namespace rocksweep::studies {
namespace {

using json = nlohmann::json;

Spread spreadOf(const std::vector<double>& x) {
  Spread s;
  if (x.empty()) return s;
  for (double v : x) s.mean += v;
  s.mean /= static_cast<double>(x.size());
  if (x.size() > 1) {
    double ss = 0.0;
    for (double v : x) ss += (v - s.mean) * (v - s.mean);
    s.stddev = std::sqrt(ss / static_cast<double>(x.size() - 1));
  }
  return s;
}

// A bed of the block's rock under it: grains of 0.2 block diameters, 0.4 diameters thick.
void addBed(json& scene, double block_diameter_m) {
  scene["ground"]["bed"] = {
      {"grain_diameter_m", 0.2 * block_diameter_m}, {"thickness_m", 0.4 * block_diameter_m}, {"extent_factor", 1.5}};
}

json patched(const json& scene, const json& patch, const std::string& where) {
  json s = scene;
  if (!patch.is_null()) s.merge_patch(patch);
  try {
    common::validateAgainstSchema(s, "scene");
  } catch (const common::InputError& e) {
    throw common::InputError(where, std::string("the patched scene is invalid: ") + e.what());
  }
  return s;
}

std::string pm(const Spread& s, int digits = 3) { return sig(s.mean, digits) + " ± " + sig(s.stddev, 2); }

}  // namespace

std::vector<ModelChoice> defaultModelChoices() {
  std::vector<ModelChoice> c;
  c.push_back({"baseline", "engine defaults (episode t10, factor 1, fracture m E_min, pass-through, compliance ground)",
               json::object(), json::object(), false});
  c.push_back({"velocity_factor_0.485",
               "fragments at 0.485 of the parent's motion (LIGGGHTS-PFM's eMF out of its scheme)",
               {{"breakage", {{"fragment_velocity_factor", 0.485}}}},
               {{"breakage", {{"fragment_velocity_factor", 0.485}}}},
               false});
  c.push_back({"t10_rule_strength",
               "break when P passes U, t10 = A U (engine 0.4)",
               {{"breakage", {{"t10_rule", "strength"}}}},
               {{"breakage", {{"t10_rule", "strength"}}}},
               false});
  c.push_back({"fracture_none",
               "no fracture work booked",
               {{"breakage", {{"fracture_energy", "none"}}}},
               {{"breakage", {{"fracture_energy", "none"}}}},
               false});
  c.push_back({"d_min_fraction_0.05",
               "minimum fragment 5 % of the block (field: half of its own)",
               {{"breakage", {{"d_min_fraction", 0.05}}}},
               {{"breakage", {{"d_min_fraction", 0.0125}}}},
               false});
  c.push_back({"siblings_shrink",
               "proxies shrink until no sibling overlaps (no pass-through)",
               {{"breakage", {{"sibling_contacts", "shrink"}}}},
               {{"breakage", {{"sibling_contacts", "shrink"}}}},
               false});
  c.push_back({"ground_rigid",
               "rigid plane: the block takes all of the loading work",
               {{"ground", {{"loading_work_split", "particle"}}}},
               {{"ground", {{"loading_work_split", "particle"}}}},
               false});
  c.push_back({"ground_bed", "a granular bed of the same rock (grains 0.2 d, 0.4 d thick) on the plane", json::object(),
               json::object(), true});
  c.push_back({"rolling_0.1",
               "rolling resistance 0.1 (default scenes: 0.2)",
               {{"materials", {{"limestone", {{"rolling_friction", 0.1}}}}}},
               {{"materials", {{"limestone", {{"rolling_friction", 0.1}}}}}},
               false});
  c.push_back({"rolling_0.3",
               "rolling resistance 0.3",
               {{"materials", {{"limestone", {{"rolling_friction", 0.3}}}}}},
               {{"materials", {{"limestone", {{"rolling_friction", 0.3}}}}}},
               false});
  return c;
}

SensitivityReport runSensitivity(const SensitivityOptions& o) {
  if (!o.sweep_scene.contains("block") || !o.sweep_scene.contains("breakage"))
    throw common::InputError("$.scene", "the sensitivity study needs a rockfall scene with a breakage block");
  if (o.points.empty()) throw common::InputError("$.points", "at least one (diameter, height) point");
  if (o.seeds < 1 || o.field_seeds < 1) throw common::InputError("--seeds", "at least 1");
  SensitivityReport report;
  report.seeds = o.seeds;
  report.field_seeds = o.field_seeds;
  // Every run of every choice, built (and checked) before any runs.
  struct Run {
    std::size_t choice, slot;  // slot: point index, or points.size() + field case index
    json scene;
  };
  std::vector<Run> runs;
  const json cases = o.field.is_null() ? json::array() : o.field.at("cases");
  for (std::size_t k = 0; k < o.choices.size(); ++k) {
    const ModelChoice& c = o.choices[k];
    const std::string where = "$.choices[" + std::to_string(k) + "] (" + c.label + ")";
    for (std::size_t p = 0; p < o.points.size(); ++p) {
      json base = o.sweep_scene;
      base["block"] = {{"diameter_m", o.points[p].first}};
      base["drop_height_m"] = o.points[p].second;
      if (c.granular_bed) addBed(base, o.points[p].first);
      const json scene = patched(base, c.patch, where);
      for (int s = 0; s < o.seeds; ++s) {
        json sc = scene;
        sc["seed"] = static_cast<std::uint64_t>(1000 * p + static_cast<std::size_t>(s));
        runs.push_back({k, p, std::move(sc)});
      }
    }
    if (c.field_patch.is_null()) continue;
    for (std::size_t f = 0; f < cases.size(); ++f) {
      json base = o.field.at("base_scene");
      if (c.granular_bed) addBed(base, common::equivalentDiameter_m(cases[f].at("block_volume_m3").get<double>()));
      const json scene = patched(base, c.field_patch, where);
      for (int s = 0; s < o.field_seeds; ++s)
        runs.push_back({k, o.points.size() + f, fieldCaseScene(scene, cases[f], f * 100000u + static_cast<std::uint64_t>(s))});
    }
  }
  std::vector<TimedRun> done(runs.size());
  forEachIndex(runs.size(), std::max(1u, o.workers), [&](std::size_t i) { done[i] = runTimed(runs[i].scene); });
  for (std::size_t k = 0; k < o.choices.size(); ++k) {
    ChoiceOutcome out;
    out.choice = o.choices[k];
    for (std::size_t p = 0; p < o.points.size(); ++p) {
      PointOutcome po;
      po.diameter_m = o.points[p].first, po.height_m = o.points[p].second;
      std::vector<double> br, d50, res, largest, cpu, resolved_d50;
      for (std::size_t i = 0; i < runs.size(); ++i) {
        if (runs[i].choice != k || runs[i].slot != p) continue;
        const RunMetrics m = metricsOf(runs[i].scene, done[i]);
        if (!m.ok) {
          if (po.failed++ == 0) po.first_failure = m.failure;
          continue;
        }
        const json& r = done[i].result;
        br.push_back(m.relative_breakage), d50.push_back(m.d50_m), cpu.push_back(m.cpu_time_s);
        res.push_back(r.at("resolved_mass_fraction").get<double>());
        largest.push_back(r.at("largest_fragment_fraction").get<double>());
        resolved_d50.push_back(r.at("d50_resolved").get<bool>() ? 1.0 : 0.0);
      }
      po.br = spreadOf(br), po.d50_m = spreadOf(d50), po.resolved = spreadOf(res), po.largest_fraction = spreadOf(largest);
      po.cpu_s = spreadOf(cpu);
      po.d50_resolved_share = spreadOf(resolved_d50).mean;
      out.points.push_back(po);
    }
    if (!out.choice.field_patch.is_null()) {
      for (std::size_t f = 0; f < cases.size(); ++f) {
        FieldOutcome fo;
        fo.name = cases[f].value("name", "case " + std::to_string(f + 1));
        fo.measured = cases[f].at("measured_count").get<double>();
        std::vector<double> count, largest;
        for (std::size_t i = 0; i < runs.size(); ++i) {
          if (runs[i].choice != k || runs[i].slot != o.points.size() + f) continue;
          if (done[i].result.value("status", "") != "ok") {
            ++fo.failed;
            continue;
          }
          const FragmentCount n = countFragments(done[i].result, cases[f].at("min_measured_volume_m3").get<double>());
          count.push_back(n.above), largest.push_back(n.largest_m3);
        }
        fo.count = spreadOf(count), fo.largest_m3 = spreadOf(largest);
        out.field.push_back(fo);
      }
    }
    report.choices.push_back(std::move(out));
  }
  return report;
}

std::string writeSensitivityReport(const SensitivityReport& r, const std::filesystem::path& dir) {
  std::filesystem::create_directories(dir);
  std::ostringstream md;
  const bool any_field = std::any_of(r.choices.begin(), r.choices.end(), [](const ChoiceOutcome& c) { return !c.field.empty(); });
  md << "Model choices, one changed at a time from the baseline (mean ± standard deviation over " << r.seeds
     << (r.seeds == 1 ? " seed" : " seeds") << " per point";
  if (any_field) md << " and " << r.field_seeds << " per field case";
  md << ").\n\n";
  md << "| choice | d m | H m | B_r | d50 m | d50 resolved | resolved mass | largest fraction | CPU s | failed |\n";
  md << "|---|---|---|---|---|---|---|---|---|---|\n";
  std::ostringstream csv;
  csv << csvRow({"choice",
                 "kind",
                 "d_m_or_case",
                 "H_m",
                 "br_mean",
                 "br_std",
                 "d50_m_mean",
                 "d50_m_std",
                 "d50_resolved_share",
                 "resolved_mass_fraction_mean",
                 "resolved_mass_fraction_std",
                 "largest_fraction_mean",
                 "largest_fraction_std",
                 "count_mean",
                 "count_std",
                 "measured_count",
                 "largest_m3_mean",
                 "largest_m3_std",
                 "cpu_s_mean",
                 "failed"});
  json j = {{"seeds", r.seeds}, {"field_seeds", r.field_seeds}, {"choices", json::array()}};
  for (const ChoiceOutcome& c : r.choices) {
    json jc = {{"label", c.choice.label}, {"what", c.choice.what}, {"points", json::array()}, {"field", json::array()}};
    for (const PointOutcome& p : c.points) {
      md << "| " << c.choice.label << " | " << sig(p.diameter_m) << " | " << sig(p.height_m) << " | " << pm(p.br) << " | "
         << pm(p.d50_m) << " | " << sig(100.0 * p.d50_resolved_share, 3) << " % | " << pm(p.resolved) << " | "
         << pm(p.largest_fraction) << " | " << sig(p.cpu_s.mean) << " | " << p.failed << " |\n";
      csv << csvRow({c.choice.label,
                     "point",
                     num(p.diameter_m),
                     num(p.height_m),
                     num(p.br.mean),
                     num(p.br.stddev),
                     num(p.d50_m.mean),
                     num(p.d50_m.stddev),
                     num(p.d50_resolved_share),
                     num(p.resolved.mean),
                     num(p.resolved.stddev),
                     num(p.largest_fraction.mean),
                     num(p.largest_fraction.stddev),
                     "",
                     "",
                     "",
                     "",
                     "",
                     num(p.cpu_s.mean),
                     std::to_string(p.failed)});
      jc["points"].push_back({{"diameter_m", p.diameter_m},
                              {"drop_height_m", p.height_m},
                              {"br", {p.br.mean, p.br.stddev}},
                              {"d50_m", {p.d50_m.mean, p.d50_m.stddev}},
                              {"d50_resolved_share", p.d50_resolved_share},
                              {"resolved_mass_fraction", {p.resolved.mean, p.resolved.stddev}},
                              {"largest_fragment_fraction", {p.largest_fraction.mean, p.largest_fraction.stddev}},
                              {"cpu_s", p.cpu_s.mean},
                              {"failed", p.failed},
                              {"first_failure", p.first_failure}});
    }
    for (const FieldOutcome& f : c.field) {
      csv << csvRow({c.choice.label,
                     "field",
                     f.name,
                     "",
                     "",
                     "",
                     "",
                     "",
                     "",
                     "",
                     "",
                     "",
                     "",
                     num(f.count.mean),
                     num(f.count.stddev),
                     num(f.measured),
                     num(f.largest_m3.mean),
                     num(f.largest_m3.stddev),
                     "",
                     std::to_string(f.failed)});
      jc["field"].push_back({{"case", f.name},
                             {"count", {f.count.mean, f.count.stddev}},
                             {"measured_count", f.measured},
                             {"largest_m3", {f.largest_m3.mean, f.largest_m3.stddev}},
                             {"failed", f.failed}});
    }
    j["choices"].push_back(jc);
  }
  if (any_field) {
    md << "\nField cases (paper Table 3): fragments above the smallest measured volume, and the largest fragment (m³).\n\n";
    md << "| choice |";
    for (const FieldOutcome& f : r.choices.front().field)
      md << " " << f.name << " count (meas. " << sig(f.measured) << ") | " << f.name << " largest |";
    md << "\n|---|";
    for (std::size_t k = 0; k < r.choices.front().field.size(); ++k) md << "---|---|";
    md << "\n";
    for (const ChoiceOutcome& c : r.choices) {
      if (c.field.empty()) continue;
      md << "| " << c.choice.label << " |";
      for (const FieldOutcome& f : c.field)
        md << " " << pm(f.count) << (f.failed ? " (" + std::to_string(f.failed) + " failed)" : "") << " | " << pm(f.largest_m3)
           << " |";
      md << "\n";
    }
  }
  md << "\nChoices:\n\n";
  for (const ChoiceOutcome& c : r.choices) md << "- `" << c.choice.label << "`: " << c.choice.what << "\n";
  writeTextFile(dir / "sensitivity.md", md.str());
  writeTextFile(dir / "sensitivity.csv", csv.str());
  writeTextFile(dir / "sensitivity.json", j.dump(2) + "\n");
  return md.str();
}

}  // namespace rocksweep::studies
