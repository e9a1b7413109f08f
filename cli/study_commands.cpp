// `rocksweep convergence SCENE.json --out DIR [--seeds N] [--tolerance X] [--jobs J]`: error
// against run time over a ladder of numerical settings (issue 7).
// `rocksweep stability --out DIR [--quick]`: the fixed stiff / extreme-case suite and its criteria.
#include "commands.hpp"

#include <filesystem>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>

#include <rocksweep/common/input_error.hpp>
#include <rocksweep/common/json_validation.hpp>
#include <rocksweep/studies/convergence.hpp>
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
};

struct StabilityArgs {
  std::string out;
  bool quick = false;
  std::string only;
};

void runConvergenceCommand(const ConvergenceArgs& a) {
  studies::ConvergenceOptions o;
  o.scene = common::readJsonFile(a.scene);
  // A sweep spec stands for its base scene, so the default sweep can be studied as it is.
  if (o.scene.is_object() && o.scene.contains("base_scene")) o.scene = o.scene.at("base_scene");
  common::validateAgainstSchema(o.scene, "scene");
  o.seeds = a.seeds;
  o.tolerance = a.tolerance;
  o.workers = a.jobs;
  o.ladder = studies::defaultLadder(a.reference_d_min);
  const auto report = studies::runConvergence(o);
  std::cout << studies::writeConvergenceReport(report, a.out);
  std::cout << "Wrote " << (std::filesystem::path(a.out) / "convergence.csv").string() << "\n";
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
  std::cout << studies::writeStabilityReport(outcomes, a.quick, a.out);
  std::size_t failed = 0;
  for (const auto& o : outcomes) failed += o.passed ? 0 : 1;
  std::cout << (outcomes.size() - failed) << "/" << outcomes.size() << " cases pass; report in "
            << (std::filesystem::path(a.out) / "stability.md").string() << "\n";
  return failed == 0 ? 0 : 1;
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
  c->callback([conv] { runConvergenceCommand(*conv); });

  auto stab = std::make_shared<StabilityArgs>();
  CLI::App* s = app.add_subcommand("stability", "Stiff and extreme-case stability suite with pass criteria");
  s->add_option("--out", stab->out, "Output directory (stability.md, stability.csv)")->required();
  s->add_flag("--quick", stab->quick, "Small versions of the cases (as run by ctest)");
  s->add_option("--case", stab->only, "Run only the case of this name");
  s->callback([stab] {
    // main maps std::exception to exit 1: a failing case is a finding, not bad input.
    if (runStabilityCommand(*stab) != 0) throw std::runtime_error("stability: some cases fail (see the report)");
  });
}

}  // namespace rocksweep::cli
