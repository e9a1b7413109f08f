#include "cli_support.hpp"
#include "commands.hpp"

#include <rocksweep/common/json_validation.hpp>
#include <rocksweep/common/unit_warnings.hpp>
#include <rocksweep/engine/simulate.hpp>
#include <rocksweep/results/job_metrics.hpp>
#include <rocksweep/results/job_record.hpp>
#include <rocksweep/sweep/run_sweep.hpp>

#include <cstdlib>
#include <fstream>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>

namespace rocksweep::cli {

namespace {
struct SimulateOptions {
  std::string scene;
  std::string out;
};
}  // namespace

// rocksweep simulate SCENE.json [--out RESULT.json]: one scene, result JSON to stdout or a file.
// A rockfall result gains `metrics` (B_r, d50, H/d50, Fr, fines: results::summaryMetrics), the
// numbers a sweep stores per job. A diverged run (status "failed") still writes its result and
// exits 3, as `run` does when jobs fail; bad input exits 2.
void registerSimulateCommand(CLI::App& app) {
  auto opts = std::make_shared<SimulateOptions>();
  auto* cmd = app.add_subcommand("simulate", "Run one DEM scene (schemas/scene.schema.json) and print its result (JSON)");
  cmd->add_option("scene", opts->scene, "Scene JSON file")->required();
  cmd->add_option("--out", opts->out, "Write the result JSON here instead of stdout")->default_str("stdout");
  cmd->callback([opts]() {
    if (!opts->out.empty()) common::requireOutputFile(opts->out, "--out");
    const auto scene = common::readJsonFile(opts->scene);
    if (scene.is_object() && scene.contains("base_scene") && scene.contains("parameters"))
      throw common::InputError("$", "'" + opts->scene +
                                        "' is a sweep spec (base_scene + parameters), not a scene: run it with `rocksweep run " +
                                        opts->scene + "` (`rocksweep plan` lists its jobs)");
    common::printUnitWarnings(common::unitWarnings(scene), std::cerr);
    auto result = engine::runScene(scene);
    if (result.value("status", "") == "ok") {
      if (const auto job = results::makeJobRecord("simulate", scene, nullptr, result); job && result.contains("fragments"))
        result["metrics"] = results::summaryMetrics(*job);
    }
    const std::string text = result.dump(2) + "\n";
    if (opts->out.empty()) {
      std::cout << text;
    } else {
      std::ofstream f(opts->out);
      if (!f || !(f << text)) throw std::runtime_error("cannot write " + opts->out);
    }
    if (result.value("status", "") != "ok") {
      std::cout.flush();
      std::cerr << "rocksweep: the run failed: " << result.value("failure", std::string("no reason given")) << " (exit "
                << sweep::kExitJobsFailed << ")\n";
      std::exit(sweep::kExitJobsFailed);
    }
  });
}

}  // namespace rocksweep::cli
