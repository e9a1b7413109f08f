// `rocksweep validate FILE [--held-out] [--out DIR] [--workers N] [--json]`: the field validation
// of paper Table 3. Option parsing and printing only; the studies are studies/field_validation
// (one parameter set on every case) and studies/held_out (each case predicted by the set chosen
// on the others).
#include "cli_support.hpp"
#include "commands.hpp"

#include <rocksweep/common/json_validation.hpp>
#include <rocksweep/common/progress.hpp>
#include <rocksweep/studies/field_validation.hpp>
#include <rocksweep/studies/held_out.hpp>
#include <rocksweep/studies/report_files.hpp>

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
  std::string file, out;
  int workers = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  bool json = false, quiet = false, held_out = false;
};

// Progress of `total` runs on a common::ProgressLine, redrawn at most every line.every().
class RunProgress {
 public:
  explicit RunProgress(bool quiet) : line_(std::cerr, quiet), t0_(std::chrono::steady_clock::now()), last_(t0_ - line_.every()) {}
  void operator()(std::size_t finished, std::size_t failed, std::size_t total) {
    const auto now = std::chrono::steady_clock::now();
    if (finished < total && now - last_ < line_.every()) return;
    last_ = now;
    line_.show({total, finished - failed, failed, 0, std::chrono::duration<double>(now - t0_).count()});
  }
  ~RunProgress() { line_.finish(); }
  RunProgress(const RunProgress&) = delete;
  RunProgress& operator=(const RunProgress&) = delete;

 private:
  common::ProgressLine line_;
  std::chrono::steady_clock::time_point t0_, last_;
};

void runValidate(const Opts& o, const nlohmann::json& spec) {
  studies::ValidationReport report;
  {
    RunProgress progress(o.quiet);
    report = studies::runFieldValidation(spec, static_cast<unsigned>(o.workers), std::ref(progress));
  }
  const auto json = studies::validationJson(report);
  std::cout << (o.json ? json.dump(2) + "\n" : studies::formatValidationTable(report));
  if (!o.out.empty()) {
    studies::writeTextFile(std::filesystem::path(o.out) / "validation.csv", studies::validationCsv(report));
    studies::writeTextFile(std::filesystem::path(o.out) / "validation.json", json.dump(2) + "\n");
  }
}

void runHeldOutValidate(const Opts& o, const nlohmann::json& spec) {
  common::validateAgainstSchema(spec, "validation");
  if (!spec.contains("held_out"))
    throw common::InputError("$.held_out", "--held-out needs a \"held_out\" block (candidate grid) in the file");
  studies::HeldOutOptions ho;
  ho.workers = static_cast<unsigned>(o.workers);
  nlohmann::json report;
  {
    RunProgress progress(o.quiet);
    ho.progress = [&progress](std::size_t done, std::size_t total) { progress(done, 0, total); };
    report = studies::runHeldOut(spec, ho);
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
                "held-out validation: each case predicted by the candidate set chosen on the other cases "
                "(the file's held_out block); writes held_out.{json,md,dat,gp,png} to --out");
  cmd->add_flag("--json", o->json, "print the report as JSON instead of the table");
  cmd->add_flag("--quiet", o->quiet, "no progress output");
  cmd->callback([o] {
    if (!o->out.empty()) common::makeOutputDir(o->out, "--out");
    const auto spec = common::readJsonFile(o->file);
    o->held_out ? runHeldOutValidate(*o, spec) : runValidate(*o, spec);
  });
}

}  // namespace rocksweep::cli
