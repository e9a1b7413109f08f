// `rocksweep convergence SCENE.json --out DIR [--seeds N] [--tolerance X] [--jobs J]`: error
// against run time over a ladder of numerical settings (issue 7).
// `rocksweep stability --out DIR [--quick]`: the fixed stiff / extreme-case suite and its criteria.
// `rocksweep sensitivity SPEC.json --out DIR`: what each remaining model choice does (issue 12).
#include "cli_support.hpp"
#include "commands.hpp"

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <rocksweep/common/input_error.hpp>
#include <rocksweep/common/json_validation.hpp>
#include <rocksweep/studies/convergence.hpp>
#include <rocksweep/studies/sensitivity.hpp>
#include <rocksweep/studies/stability.hpp>

namespace rocksweep::cli {
namespace {

struct ConvergenceArgs {
  std::string scene;
  std::string out;
  int seeds = 4;
  double tolerance = 0.05;
  unsigned jobs = 1;
  double reference_d_min = 0.075;
  bool json = false;
};

struct StabilityArgs {
  std::string out;
  bool quick = false;
  std::string only;
  bool json = false;
};

nlohmann::json meanStd(const studies::MeanStd& m) { return {{"mean", m.mean}, {"stddev", m.stddev}}; }

nlohmann::json convergenceJson(const studies::ConvergenceReport& r, const std::string& out) {
  nlohmann::json settings = nlohmann::json::array();
  for (std::size_t i = 0; i < r.settings.size(); ++i) {
    const auto& s = r.settings[i];
    settings.push_back({{"index", i},
                        {"runs", s.runs},
                        {"failed", s.failed},
                        {"cpu_time_s", meanStd(s.cpu_time_s)},
                        {"wall_time_s", meanStd(s.wall_time_s)},
                        {"relative_breakage", meanStd(s.relative_breakage)},
                        {"d50_m", meanStd(s.d50_m)},
                        {"n_fragments", meanStd(s.n_fragments)},
                        {"br_rel_error", s.br_rel_error},
                        {"d50_rel_error", s.d50_rel_error},
                        {"psd_l1", s.psd_l1},
                        {"combined_error", s.combined_error},
                        {"meets_tolerance", s.meets_tolerance},
                        {"pareto", s.pareto}});
  }
  nlohmann::json j = {{"out", out},
                      {"seeds", r.seeds},
                      {"tolerance", r.tolerance},
                      {"settings", settings},
                      {"reference_br_std", r.reference_br_std},
                      {"reference_psd_l1_spread", r.reference_psd_l1_spread}};
  j["cheapest_meeting"] = r.cheapest_meeting ? nlohmann::json(*r.cheapest_meeting) : nlohmann::json(nullptr);
  return j;
}

void runConvergenceCommand(const ConvergenceArgs& a) {
  studies::ConvergenceOptions o;
  o.scene = common::readJsonFile(a.scene);
  // A sweep spec stands for its base scene, so the default sweep can be studied as it is.
  if (o.scene.is_object() && o.scene.contains("base_scene")) o.scene = o.scene.at("base_scene");
  common::validateAgainstSchema(o.scene, "scene");
  common::makeOutputDir(a.out, "--out");  // after the input is read: a refused command creates nothing
  o.seeds = a.seeds;
  o.tolerance = a.tolerance;
  o.workers = a.jobs;
  o.ladder = studies::defaultLadder(a.reference_d_min);
  const auto report = studies::runConvergence(o);
  const std::string table = studies::writeConvergenceReport(report, a.out);
  if (a.json) {
    std::cout << convergenceJson(report, a.out).dump(2) << "\n";
    return;
  }
  std::cout << table << "Wrote " << (std::filesystem::path(a.out) / "convergence.csv").string() << "\n";
}

int runStabilityCommand(const StabilityArgs& a) {
  std::vector<studies::StabilityOutcome> outcomes;
  for (const studies::StabilityCase& c : studies::stabilitySuite(a.quick)) {
    if (!a.only.empty() && c.name != a.only) continue;
    std::cerr << "stability: " << c.name << " ..." << std::flush;
    outcomes.push_back(studies::runStabilityCase(c));
    std::cerr << (outcomes.back().passed ? " pass" : " FAIL " + outcomes.back().failed_criteria) << "\n";
  }
  if (outcomes.empty()) throw common::InputError("--case", "no case named '" + a.only + "'");
  const std::string table = studies::writeStabilityReport(outcomes, a.quick, a.out);
  std::size_t failed = 0;
  for (const auto& o : outcomes) failed += o.passed ? 0 : 1;
  if (a.json) {
    nlohmann::json cases = nlohmann::json::array();
    for (const auto& o : outcomes) {
      nlohmann::json criteria = nlohmann::json::array();
      for (const auto& c : o.criteria) criteria.push_back({{"name", c.name}, {"passed", c.passed}, {"detail", c.detail}});
      cases.push_back({{"name", o.name},
                       {"status", o.status},
                       {"passed", o.passed},
                       {"cpu_time_s", o.cpu_time_s},
                       {"max_overlap_fraction", o.max_overlap_fraction},
                       {"energy_error", o.energy_error},
                       {"mass_error", o.mass_error},
                       {"n_fragments", o.n_fragments},
                       {"criteria", criteria}});
    }
    std::cout << nlohmann::json{{"out", a.out},
                                {"quick", a.quick},
                                {"passed", outcomes.size() - failed},
                                {"cases", outcomes.size()},
                                {"outcomes", cases}}
                     .dump(2)
              << "\n";
    return failed == 0 ? 0 : 1;
  }
  std::cout << table;
  std::cout << (outcomes.size() - failed) << "/" << outcomes.size() << " cases pass; report in "
            << (std::filesystem::path(a.out) / "stability.md").string() << "\n";
  return failed == 0 ? 0 : 1;
}

struct SensitivityArgs {
  std::string spec;
  std::string out;
  unsigned jobs = 1;
  int seeds = 0, field_seeds = 0;  // 0: the spec's
  bool json = false;
};

// A JSON object given inline or as a path relative to the spec's directory.
nlohmann::json objectOrFile(const nlohmann::json& value, const std::filesystem::path& spec_dir) {
  if (value.is_object()) return value;
  return common::readJsonFile((spec_dir / value.get<std::string>()).string());
}

void runSensitivityCommand(const SensitivityArgs& a) {
  const nlohmann::json spec = common::readJsonFile(a.spec);
  common::validateAgainstSchema(spec, "sensitivity");
  const std::filesystem::path dir = std::filesystem::path(a.spec).parent_path();
  studies::SensitivityOptions o;
  o.sweep_scene = objectOrFile(spec.at("scene"), dir);
  if (o.sweep_scene.contains("base_scene")) o.sweep_scene = o.sweep_scene.at("base_scene");
  common::validateAgainstSchema(o.sweep_scene, "scene");
  for (const auto& p : spec.at("points")) o.points.emplace_back(p[0].get<double>(), p[1].get<double>());
  if (spec.contains("field")) {
    o.field = objectOrFile(spec.at("field"), dir);
    common::validateAgainstSchema(o.field, "validation");
  }
  o.seeds = a.seeds > 0 ? a.seeds : spec.value("seeds", o.seeds);
  o.field_seeds = a.field_seeds > 0 ? a.field_seeds : spec.value("field_seeds", o.field_seeds);
  o.workers = a.jobs;
  if (spec.contains("choices")) {
    std::vector<studies::ModelChoice> chosen;
    const auto all = studies::defaultModelChoices();
    chosen.push_back(all.front());
    for (std::size_t k = 0; k < spec.at("choices").size(); ++k) {
      const std::string label = spec.at("choices")[k].get<std::string>();
      const auto it = std::find_if(all.begin(), all.end(), [&](const studies::ModelChoice& c) { return c.label == label; });
      if (it == all.end())
        throw common::InputError("$.choices[" + std::to_string(k) + "]", "no built-in choice named '" + label + "'");
      if (it != all.begin()) chosen.push_back(*it);
    }
    o.choices = chosen;
  }
  common::makeOutputDir(a.out, "--out");  // after the input is read: a refused command creates nothing
  const studies::SensitivityReport report = studies::runSensitivity(o);
  const std::string table = studies::writeSensitivityReport(report, a.out);
  if (a.json) {
    std::cout << common::readJsonFile((std::filesystem::path(a.out) / "sensitivity.json").string()).dump(2) << "\n";
    return;
  }
  std::cout << table << "Wrote " << (std::filesystem::path(a.out) / "sensitivity.md").string() << "\n";
}

}  // namespace

void registerStudyCommands(CLI::App& app) {
  auto conv = std::make_shared<ConvergenceArgs>();
  CLI::App* c = app.add_subcommand("convergence", "Error against run time over a ladder of numerical settings");
  c->add_option("scene", conv->scene, "Rockfall scene JSON (block + drop_height_m + breakage), or a sweep spec: its base_scene")
      ->required();
  c->add_option("--out", conv->out, "Output directory (CSV, Markdown, gnuplot chart)")->required();
  c->add_option("--seeds", conv->seeds, "Seeds per setting")->check(CLI::Range(1, 1000));
  c->add_option("--tolerance", conv->tolerance, "Largest acceptable error (relative B_r, d50; PSD L1 in ln d)")
      ->check(CLI::PositiveNumber);
  c->add_option("--reference-d-min", conv->reference_d_min,
                "breakage.d_min_fraction of the reference and of the one-knob rungs (default 0.075)")
      ->check(CLI::Range(0.001, 0.9));
  c->add_option("--jobs", conv->jobs, "Runs at once (threads)")->check(CLI::Range(1u, 256u));
  c->add_flag("--json", conv->json, "print the report as JSON instead of the table");
  c->callback([conv] { runConvergenceCommand(*conv); });

  auto sens = std::make_shared<SensitivityArgs>();
  CLI::App* m =
      app.add_subcommand("sensitivity", "What each remaining model choice does to B_r, d50, resolved mass and the field counts");
  m->add_option("spec", sens->spec, "Sensitivity spec (schemas/sensitivity.schema.json)")->required();
  m->add_option("--out", sens->out, "Output directory (sensitivity.md, .csv, .json)")->required();
  m->add_option("--seeds", sens->seeds, "Seeds per point (default: the spec's)")->check(CLI::Range(1, 1000));
  m->add_option("--field-seeds", sens->field_seeds, "Seeds per field case (default: the spec's)")->check(CLI::Range(1, 1000));
  m->add_option("--jobs", sens->jobs, "Runs at once (threads)")->check(CLI::Range(1u, 256u))->capture_default_str();
  m->add_flag("--json", sens->json, "print the report as JSON instead of the table");
  m->callback([sens] { runSensitivityCommand(*sens); });

  auto stab = std::make_shared<StabilityArgs>();
  CLI::App* s = app.add_subcommand("stability", "Stiff and extreme-case stability suite with pass criteria");
  s->add_option("--out", stab->out, "Output directory (stability.md, stability.csv)")->required();
  s->add_flag("--quick", stab->quick, "Small versions of the cases (as run by ctest)");
  // The names of both suites, so that a name is checked (and completed) before anything runs.
  std::vector<std::string> case_names;
  for (const bool quick : {false, true})
    for (const auto& c : studies::stabilitySuite(quick))
      if (std::find(case_names.begin(), case_names.end(), c.name) == case_names.end()) case_names.push_back(c.name);
  s->add_option("--case", stab->only, "Run only the case of this name")
      ->check(CLI::IsMember(case_names))
      ->default_str("every case");
  s->add_flag("--json", stab->json, "print the outcomes as JSON instead of the table");
  s->callback([stab] {
    common::makeOutputDir(stab->out, "--out");
    // main maps std::exception to exit 1: a failing case is a finding, not bad input.
    if (runStabilityCommand(*stab) != 0) throw std::runtime_error("stability: some cases fail (see the report)");
  });
}

}  // namespace rocksweep::cli
