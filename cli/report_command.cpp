// `rocksweep report --db X [--validation FILE] --out report.html`: option parsing and the store
// reads; the page itself is results::writeReport.
#include "cli_support.hpp"
#include "commands.hpp"

#include <rocksweep/common/input_error.hpp>
#include <rocksweep/common/json_validation.hpp>
#include <rocksweep/common/output_paths.hpp>
#include <rocksweep/engine/version.hpp>
#include <rocksweep/results/report.hpp>
#include <rocksweep/studies/field_validation.hpp>
#include <rocksweep/sweep/adaptive_replicates.hpp>
#include <rocksweep/sweep/store.hpp>
#include <rocksweep/sweep/store_contents.hpp>

#include <nlohmann/json.hpp>

#include <iostream>
#include <memory>

namespace rocksweep::cli {
namespace {

// A validation of another parameter set than the store's would sit beside its charts as if it
// were theirs: refused, naming the values that differ. A sweep whose spec holds no breakage block
// cannot be compared; the page then shows the validated set for the reader to compare.
void checkValidatedSet(const nlohmann::json& validation, const std::string& file,
                       const std::vector<results::ReportSweep>& sweeps) {
  for (const auto& s : sweeps) {
    const nlohmann::json validated = validation.is_object() ? validation.value("breakage", nlohmann::json(nullptr)) : nullptr;
    const auto diff = studies::parameterSetDifferences(validated, s.spec);
    if (!diff) continue;
    if (!validated.is_object())
      throw common::InputError("--validation", "'" + file +
                                                   "' does not say which parameter set it validated (no \"breakage\"; "
                                                   "an older rocksweep wrote it): run `rocksweep validate` again");
    if (diff->empty()) continue;
    std::string list;
    for (const auto& d : *diff) list += (list.empty() ? "" : ", ") + d;
    throw common::InputError("--validation", "'" + file + "' validated another parameter set than sweep " +
                                                 std::to_string(s.sweep_id) + " '" + s.name + "' (validation vs sweep: " + list +
                                                 "); validate the sweep's base_scene.breakage, or leave --validation out");
  }
}

}  // namespace

void registerReportCommand(CLI::App& app) {
  struct Opts {
    std::string db, out, validation;
    std::int64_t sweep_id = -1;
    bool json = false, pool = false;
  };
  auto o = std::make_shared<Opts>();
  auto* cmd = app.add_subcommand("report",
                                 "Write one self-contained HTML report of a store (parameter set, model version, spec "
                                 "hash, job counts and failures, charts, fits, validation, resolution and precision)");
  cmd->add_option("--db", o->db, "SQLite store written by `rocksweep run`")->required();
  cmd->add_option("--out", o->out, "output HTML file (its folder must exist)")->required();
  cmd->add_option("--validation", o->validation, "validation.json written by `rocksweep validate FILE --out DIR`")
      ->default_str("none");
  cmd->add_option("--sweep-id", o->sweep_id, "Only jobs of this sweep (`rocksweep status` lists them)")
      ->default_str("the store's one sweep");
  cmd->add_flag("--pool", o->pool, "Pool the jobs of every sweep of a store that holds several (default: refused)");
  cmd->add_flag("--json", o->json, "Print what was written as JSON");
  cmd->callback([o] {
    common::requireOutputFile(o->out, "--out");
    const std::optional<std::int64_t> sweep_id = o->sweep_id >= 0 ? std::optional<std::int64_t>(o->sweep_id) : std::nullopt;
    results::ReportInputs in;
    in.rocksweep_version = engine::kModelVersion;
    if (!o->validation.empty()) {
      in.validation = forOption("--validation", [&] { return common::readJsonFile(o->validation); });
      in.validation_source = o->validation;
    }
    forOption("--db", [&] {
      sweep::Store store(o->db, sweep::Store::Mode::ReadOnly);
      sweep::requireOneSweepOrPool(store, o->db, sweep_id, o->pool);
      in.contents = sweep::readFinishedJobs(store, o->db, sweep_id);
      for (const auto& s : store.sweeps()) {
        if (sweep_id && s.sweep_id != *sweep_id) continue;
        nlohmann::json spec;
        try {
          spec = nlohmann::json::parse(s.spec_json);
        } catch (const nlohmann::json::exception&) {
          spec = nullptr;  // shown as missing; `rocksweep check` reports a damaged store
        }
        in.sweeps.push_back({s.sweep_id, s.name, s.spec_hash, s.created_at, spec});
        if (in.precision.is_null()) in.precision = sweep::replicatePrecision(store, s.sweep_id, s.spec_json);
      }
      for (const auto& f : store.recentFailures(50)) in.failures.push_back({f.job_id, f.reason, f.attempts});
      return 0;
    });
    if (in.validation) checkValidatedSet(*in.validation, o->validation, in.sweeps);
    const auto s = results::writeReport(in, o->out);
    if (o->json) {
      std::cout << nlohmann::json{{"store", o->db},       {"out", o->out},        {"jobs", s.n_jobs},
                                  {"points", s.n_points}, {"charts", s.n_charts}, {"seconds", s.seconds}}
                       .dump(2)
                << "\n";
      return;
    }
    std::cout << "report: " << s.n_jobs << " jobs, " << s.n_points << " (d_i, H_i) points, " << s.n_charts << " charts -> "
              << o->out << "\n";
  });
}

}  // namespace rocksweep::cli
