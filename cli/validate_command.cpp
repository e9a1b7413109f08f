// `rocksweep validate FILE [--held-out [--protocol P] [--cache DB | --no-cache]] [--half-d-min] [--out DIR] [--workers N]
// [--json]`:
// the field validation of paper Table 3. Option parsing and printing only; the studies are
// studies/field_validation (one parameter set on every case) and studies/held_out (each case
// predicted by the set chosen on the others, under a registered protocol).
#include "cli_support.hpp"
#include "commands.hpp"
#include "source_commit.hpp"

#include <rocksweep/common/json_validation.hpp>
#include <rocksweep/common/progress.hpp>
#include <rocksweep/common/unit_warnings.hpp>
#include <rocksweep/studies/field_validation.hpp>
#include <rocksweep/studies/held_out.hpp>
#include <rocksweep/studies/report_files.hpp>
#include <rocksweep/studies/validation_protocol.hpp>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <functional>
#include <iostream>
#include <memory>
#include <thread>

namespace rocksweep::cli {
namespace {

struct Opts {
  std::string file, out, protocol, cache;
  int workers = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  bool json = false, quiet = false, held_out = false, half_d_min = false, no_cache = false;
};

// Progress of a study's runs on a common::ProgressLine: the first line at the first start, then
// at most every line.every() and at the end; the ETA from a common::EtaModel over the run groups.
class RunProgress {
 public:
  RunProgress(bool quiet, unsigned workers)
      : line_(std::cerr, quiet),
        eta_(workers),
        t0_(std::chrono::steady_clock::now()),
        last_(t0_ - line_.every()),
        quiet_(quiet) {}
  void operator()(const studies::RunEvent& e) {
    const auto now = std::chrono::steady_clock::now();
    const double t = std::chrono::duration<double>(now - t0_).count();
    if (e.cached) {
      // Not run here: neither in the counts (jobs/s stays this invocation's) nor in the ETA's costs.
      ++cached_;
      return;
    }
    if (e.finished) {
      --c_.running;
      ++(e.failed ? c_.failed : c_.done);
      eta_.finished(e.run, t);
    } else {
      ++c_.running;
      eta_.started(e.run, e.group, t);
    }
    c_.total = e.total - cached_;
    const std::size_t seen = c_.done + c_.failed + c_.running;
    if (c_.done + c_.failed < c_.total && now - last_ < line_.every()) return;
    last_ = now;
    c_.elapsed_s = t;
    c_.eta_s = eta_.etaSeconds(t, c_.total - std::min(c_.total, seen));
    line_.show(c_);
  }
  ~RunProgress() {
    line_.finish();
    if (cached_ && !quiet_) std::cerr << cached_ << " runs came from the run cache (not run again)\n";
  }
  RunProgress(const RunProgress&) = delete;
  RunProgress& operator=(const RunProgress&) = delete;

 private:
  common::ProgressLine line_;
  common::EtaModel eta_;
  common::ProgressCounts c_;
  std::chrono::steady_clock::time_point t0_, last_;
  bool quiet_;
  std::size_t cached_ = 0;  // runs whose outcome came from the run cache
};

void runValidate(const Opts& o, const nlohmann::json& spec) {
  studies::ValidationReport report;
  {
    RunProgress progress(o.quiet, static_cast<unsigned>(o.workers));
    report = studies::runFieldValidation(spec, static_cast<unsigned>(o.workers), std::ref(progress), o.half_d_min);
  }
  const auto json = studies::validationJson(report);
  std::cout << (o.json ? json.dump(2) + "\n" : studies::formatValidationTable(report));
  if (!o.out.empty()) {
    studies::writeTextFile(std::filesystem::path(o.out) / "validation.csv", studies::validationCsv(report));
    studies::writeTextFile(std::filesystem::path(o.out) / "validation.json", json.dump(2) + "\n");
  }
}

// The registered protocol: --protocol, else the file's "protocol" (relative to the file).
studies::Protocol protocolOf(const Opts& o, const nlohmann::json& spec) {
  if (!o.protocol.empty()) return studies::readProtocol(o.protocol, spec.at("cases").size(), "--protocol");
  if (!spec.contains("protocol"))
    throw common::InputError("$.protocol", "--held-out needs a registered protocol: the file's \"protocol\" or --protocol FILE");
  const auto path = std::filesystem::path(o.file).parent_path() / spec.at("protocol").get<std::string>();
  return studies::readProtocol(path, spec.at("cases").size(), "$.protocol");
}

// --held-out's run cache when --cache is not given: beside the report in --out, none without it.
std::filesystem::path heldOutDefaultCache(const Opts& o) {
  return o.out.empty() ? std::filesystem::path() : std::filesystem::path(o.out) / "held_out_runs.db";
}

void runHeldOutValidate(const Opts& o, const nlohmann::json& spec, const studies::Protocol& protocol) {
  studies::HeldOutOptions ho;
  ho.workers = static_cast<unsigned>(o.workers);
  ho.source_commit = sourceCommit();
  if (!o.no_cache) ho.cache = !o.cache.empty() ? std::filesystem::path(o.cache) : heldOutDefaultCache(o);
  nlohmann::json report;
  {
    RunProgress progress(o.quiet, static_cast<unsigned>(o.workers));
    ho.progress = std::ref(progress);
    report = studies::runHeldOut(spec, protocol, ho);
  }
  std::cout << (o.json ? report.dump(2) + "\n" : studies::heldOutMarkdown(report));
  if (!o.out.empty())
    for (const auto& f : studies::writeHeldOutFiles(report, o.out))
      if (!o.json) std::cout << "wrote " << f.string() << "\n";
}

}  // namespace

void registerValidateCommand(CLI::App& app) {
  auto o = std::make_shared<Opts>();
  auto* cmd = app.add_subcommand("validate", "Field validation against the paper's Table 3 (fragment counts, largest fragment)");
  cmd->add_option("FILE", o->file,
                  "validation file (schemas/validation.schema.json), e.g. schemas/examples/validation_table3.json")
      ->required();
  cmd->add_option("--out", o->out, "folder for validation.{csv,json} or held_out.* (created if its parent exists)")
      ->default_str("none");
  cmd->add_option("--workers", o->workers, "threads")->check(CLI::Range(1, 1024))->default_str("all cores");
  cmd->add_flag("--held-out", o->held_out,
                "held-out validation under the registered protocol: each case predicted by the candidate set chosen on the "
                "other cases, given fragmentation; writes held_out.{json,md,dat,gp,png} to --out, and keeps its finished runs in "
                "--out/held_out_runs.db (see --cache) so that a re-run after a kill resumes");
  cmd->add_option("--protocol", o->protocol,
                  "registered protocol of --held-out (schemas/validation_protocol.schema.json), e.g. "
                  "schemas/examples/validation_protocol.json")
      ->default_str("the file's \"protocol\"");
  cmd->add_option("--cache", o->cache,
                  "--held-out's run cache (SQLite): each finished run is stored at once and a run found there "
                  "is not run again, so a killed validation resumes where it stopped; rows of another engine "
                  "model version are not used; the report counts cached runs and the commits that ran them")
      ->default_str("<--out>/held_out_runs.db with --out, else none");
  cmd->add_flag("--no-cache", o->no_cache, "--held-out without a run cache (every run runs)");
  cmd->add_flag("--half-d-min", o->half_d_min,
                "plain validate: also run every seed at half the base scene's breakage.d_min_fraction and print both side by "
                "side (counts converged in resolution) with their CPU cost");
  cmd->add_flag("--json", o->json, "print the report as JSON instead of the table");
  cmd->add_flag("--quiet", o->quiet, "no progress output");
  cmd->callback([o] {
    const auto spec = common::readJsonFile(o->file);
    common::validateAgainstSchema(spec, "validation");  // before --out is made: bad input creates nothing
    if (spec.contains("base_scene"))
      common::printUnitWarnings(common::unitWarnings(spec["base_scene"], "$.base_scene"), std::cerr);
    if (!o->protocol.empty() && !o->held_out) throw common::InputError("--protocol", "only --held-out reads a protocol");
    if (o->no_cache && !o->cache.empty())
      throw common::InputError("--no-cache", "--cache names a run cache: give one or the other");
    if (!o->held_out && (!o->cache.empty() || o->no_cache))
      throw common::InputError(o->no_cache ? "--no-cache" : "--cache", "only --held-out keeps a run cache");
    if (o->held_out && o->half_d_min)
      throw common::InputError("--half-d-min", "--held-out takes its resolution check from the protocol ($.resolution)");
    if (o->held_out) {
      const studies::Protocol protocol = protocolOf(*o, spec);  // refused before --out is made
      if (!o->out.empty()) common::makeOutputDir(o->out, "--out");
      runHeldOutValidate(*o, spec, protocol);
      return;
    }
    if (!o->out.empty()) common::makeOutputDir(o->out, "--out");
    runValidate(*o, spec);
  });
}

}  // namespace rocksweep::cli
