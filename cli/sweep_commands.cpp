// rocksweep plan | run | status | export | check: option parsing only; the work is in rocksweep_sweep.
#include "cli_support.hpp"
#include "commands.hpp"

#include <rocksweep/common/unit_warnings.hpp>
#include <rocksweep/results/fragment_export.hpp>
#include <rocksweep/results/trajectory_export.hpp>
#include <rocksweep/sweep/hdf5_export.hpp>
#include <rocksweep/sweep/store_contents.hpp>
#include <rocksweep/sweep/run_sweep.hpp>
#include <rocksweep/sweep/status.hpp>
#include <rocksweep/sweep/store.hpp>
#include <rocksweep/sweep/store_check.hpp>
#include <rocksweep/sweep/sweep_spec.hpp>

#include <cstdio>
#include <cstdlib>
#include <iomanip>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>

namespace rocksweep::cli {
namespace {

std::string cell(const nlohmann::json& v) {
  if (v.is_number_float()) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", v.get<double>());
    return buf;
  }
  return v.is_string() ? v.get<std::string>() : v.dump();
}

void printPlan(const sweep::SweepPlan& plan, const std::string& db_arg, bool as_json, std::size_t limit) {
  const auto db = db_arg.empty() ? sweep::defaultStorePath(plan.name) : std::filesystem::path(db_arg);
  std::map<std::string, std::string> states;
  std::vector<std::string> ids;
  for (const auto& j : plan.jobs) ids.push_back(j.job_id);
  const bool have_store = std::filesystem::exists(db);
  if (have_store) {
    forOption("--db", [&] {
      sweep::Store store(db, sweep::Store::Mode::ReadOnly);  // plan never writes
      states = store.statesOf(ids);
      std::cerr << sweep::otherSweepsNote(store, db, plan, true) << std::flush;
    });
  }
  std::map<std::string, std::size_t> by_state;
  for (const auto& id : ids) ++by_state[states.count(id) ? states[id] : "new"];
  if (as_json) {
    nlohmann::json j = {{"name", plan.name},           {"store", db.string()}, {"jobs", plan.jobs.size()},
                        {"grid_jobs", plan.grid_jobs}, {"states", by_state},   {"table", nlohmann::json::array()}};
    for (const auto& job : plan.jobs)
      j["table"].push_back({{"job_id", job.job_id},
                            {"params", job.params},
                            {"derived", job.derived},
                            {"seed", job.seed},
                            {"state", states.count(job.job_id) ? states[job.job_id] : "new"}});
    std::cout << j.dump(2) << "\n";
    return;
  }
  std::cout << "sweep " << plan.name << ": " << plan.jobs.size() << " jobs";
  if (plan.grid_jobs != plan.jobs.size())
    std::cout << " (" << plan.grid_jobs - plan.jobs.size() << " of " << plan.grid_jobs << " grid jobs excluded by constraints)";
  std::cout << "\nstore " << db.string() << ": ";
  if (!have_store)
    std::cout << "does not exist yet (0 done)\n";
  else
    std::cout << by_state["done"] << " done, " << by_state["failed"] << " failed, " << by_state["pending"] + by_state["running"]
              << " pending, " << by_state["new"] << " new\n";
  // Columns: job id prefix, every swept key, every derived quantity, state.
  std::vector<std::string> cols;
  if (!plan.jobs.empty()) {
    for (auto it = plan.jobs.front().params.begin(); it != plan.jobs.front().params.end(); ++it) cols.push_back(it.key());
  }
  std::vector<std::string> dcols;
  if (!plan.jobs.empty())
    for (auto it = plan.jobs.front().derived.begin(); it != plan.jobs.front().derived.end(); ++it) dcols.push_back(it.key());
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> header{"#", "job_id"};
  header.insert(header.end(), cols.begin(), cols.end());
  header.insert(header.end(), dcols.begin(), dcols.end());
  header.push_back("state");
  for (std::size_t i = 0; i < plan.jobs.size() && i < limit; ++i) {
    const auto& job = plan.jobs[i];
    std::vector<std::string> r{std::to_string(i + 1), job.job_id.substr(0, 12)};
    for (const auto& c : cols) r.push_back(job.params.contains(c) ? cell(job.params[c]) : "");
    for (const auto& c : dcols) r.push_back(cell(job.derived[c]));
    r.push_back(states.count(job.job_id) ? states[job.job_id] : "new");
    rows.push_back(std::move(r));
  }
  std::vector<std::size_t> width(header.size());
  for (std::size_t c = 0; c < header.size(); ++c) {
    width[c] = header[c].size();
    for (const auto& r : rows) width[c] = std::max(width[c], r[c].size());
  }
  auto line = [&](const std::vector<std::string>& r) {
    for (std::size_t c = 0; c < r.size(); ++c)
      std::cout << (c ? "  " : "") << std::left << std::setw(static_cast<int>(width[c])) << r[c];
    std::cout << "\n";
  };
  line(header);
  for (const auto& r : rows) line(r);
  if (plan.jobs.size() > limit) std::cout << "... " << plan.jobs.size() - limit << " more (--limit)\n";
}

}  // namespace

void registerSweepCommands(CLI::App& app) {
  {
    struct Opts {
      std::string spec, db;
      bool json = false;
      std::size_t limit = 50;
    };
    auto o = std::make_shared<Opts>();
    auto* cmd =
        app.add_subcommand("plan", "Validate a sweep spec and list its jobs (and how many are done) without running anything");
    cmd->add_option("spec", o->spec, "sweep spec (JSON)")->required();
    cmd->add_option("--db", o->db, "store to compare with")->default_str("out/<name>.db");
    cmd->add_flag("--json", o->json, "machine-readable output");
    cmd->add_option("--limit", o->limit, "table rows to print");
    cmd->callback([o] {
      const auto plan = sweep::planSweepFile(o->spec);
      common::printUnitWarnings(plan.warnings, std::cerr);
      printPlan(plan, o->db, o->json, o->limit);
    });
  }
  {
    struct Opts {
      std::string spec, db, shard;
      int workers = 0;
      bool retry_failed = false, quiet = false, allow_network_fs = false, json = false;
    };
    auto o = std::make_shared<Opts>();
    auto* cmd = app.add_subcommand(
        "run", "Run (or resume) a sweep into its store; under mpirun: rank 0 schedules, the other ranks run jobs");
    cmd->add_option("spec", o->spec, "sweep spec (JSON)")->required();
    cmd->add_option("--db", o->db, "store (its folder must exist; out/ is created for the default)")
        ->default_str("out/<name>.db");
    cmd->add_option("--workers", o->workers, "worker threads (ignored under mpirun)")
        ->check(CLI::Range(1, 4096))
        ->default_str("all cores");
    cmd->add_flag("--retry-failed", o->retry_failed, "also re-run jobs that failed before");
    cmd->add_flag("--quiet", o->quiet, "no progress output");
    cmd->add_flag("--json", o->json, "print the final summary as JSON (progress still goes to stderr)");
    cmd->add_option("--shard", o->shard,
                    "run only shard K of N (K/N, e.g. $SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT) into its own "
                    "store (default out/<name>.shard-K-of-N.db); `rocksweep merge` combines them")
        ->default_str("the whole sweep");
    cmd->add_flag("--allow-network-fs", o->allow_network_fs,
                  "write the store on NFS/Lustre/GPFS/CIFS anyway (not safe for SQLite)");
    cmd->callback([o] {
      sweep::RunSweepOptions ro;
      if (!o->shard.empty()) ro.shard = sweep::Shard::parse(o->shard);
      ro.allow_network_fs = o->allow_network_fs;
      ro.spec_path = o->spec;
      if (!o->db.empty()) {
        common::requireOutputFile(o->db, "--db");
        ro.db_path = o->db;
      }
      ro.workers = o->workers;
      ro.retry_failed = o->retry_failed;
      ro.quiet = o->quiet;
      ro.json = o->json;
      const int rc = forOption("--db", [&] { return sweep::runSweep(ro, std::cout, std::cerr); });
      std::cout.flush();
      if (rc != 0) std::exit(rc);
    });
  }
  {
    struct Opts {
      std::string db;
      bool json = false;
    };
    auto o = std::make_shared<Opts>();
    auto* cmd =
        app.add_subcommand("status", "Counts by state, throughput, ETA and recent failures of a store (works during a run)");
    cmd->add_option("--db", o->db, "store")->required();
    cmd->add_flag("--json", o->json, "machine-readable output");
    cmd->callback([o] {
      const auto s = forOption("--db", [&] { return sweep::storeStatus(o->db); });
      std::cout << (o->json ? s.dump(2) + "\n" : sweep::formatStatus(s));
    });
  }
  {
    struct Opts {
      std::string db, out, fragments, trajectory, trajectory_out;
      bool json = false;
    };
    auto o = std::make_shared<Opts>();
    auto* cmd = app.add_subcommand("export",
                                   "Export every done job's parameters, metrics, PSD and fragments to HDF5 (layout: "
                                   "sweep/STORE.md) and/or block-size distributions per (d_i, H_i) point for trajectory "
                                   "codes (--fragments; results/README.md) and/or the fitted fragmentation laws in "
                                   "trajectory codes' parameters (--trajectory; docs/TRAJECTORY.md)");
    cmd->add_option("--db", o->db, "store")->required();
    cmd->add_option("--hdf5", o->out, "output HDF5 file (its folder must exist)")->default_str("none");
    cmd->add_option("--fragments", o->fragments,
                    "folder for one file set per (d_i, H_i) point: fragment volumes and masses (fines as a row), the "
                    "number-volume (RBSD) table, volume classes, fitted power law and Rosin-Rammler (created if its "
                    "parent exists)")
        ->default_str("none");
    cmd->add_option("--trajectory", o->trajectory,
                    "fit the trajectory codes' laws and write them to --out: rockgis (trajectory.json, "
                    "trajectory_parameters.csv, rockgis_parameters.txt), rocfall (+ rocfall_seeder.csv), rockyfor3d (+ "
                    "rockyfor3d_blocks.csv) or all")
        ->default_str("none");
    cmd->add_option("--out", o->trajectory_out, "folder for --trajectory (created if its parent exists)")->default_str("none");
    cmd->add_flag("--json", o->json, "machine-readable output");
    cmd->callback([o] {
      if (o->out.empty() && o->fragments.empty() && o->trajectory.empty())
        throw common::InputError("--hdf5", "give --hdf5 FILE, --fragments DIR, --trajectory FORMAT --out DIR, or several");
      if (!o->trajectory.empty() && o->trajectory_out.empty())
        throw common::InputError("--out", "--trajectory " + o->trajectory + " needs --out DIR");
      if (o->trajectory.empty() && !o->trajectory_out.empty())
        throw common::InputError("--out", "--out is the folder of --trajectory");
      // Everything --trajectory writes is fitted before any file is made: a refused export creates nothing.
      std::optional<results::TrajectoryExport> trajectory;
      if (!o->trajectory.empty()) {
        if (const auto& f = results::trajectoryFormats(); std::find(f.begin(), f.end(), o->trajectory) == f.end())
          throw common::InputError("--trajectory",
                                   "unknown format '" + o->trajectory + "': one of rockgis, rocfall, rockyfor3d, all");
        if (!std::filesystem::is_directory(o->trajectory_out)) common::requireOutputFile(o->trajectory_out, "--out");
        const auto c = forOption("--db", [&] { return sweep::readFinishedJobs(o->db); });
        trajectory = results::buildTrajectoryExport(c, o->trajectory);
      }
      if (!o->out.empty()) common::requireOutputFile(o->out, "--hdf5");
      // The store is read before --fragments is made: a refused export creates nothing.
      std::optional<results::StoreContents> contents;
      if (!o->fragments.empty()) contents = forOption("--db", [&] { return sweep::readFinishedJobs(o->db); });
      if (!o->fragments.empty()) common::makeOutputDir(o->fragments, "--fragments");
      nlohmann::json j = {{"store", o->db}};
      if (!o->out.empty()) {
        const auto n = forOption("--db", [&] { return sweep::exportHdf5(o->db, o->out); });
        j["hdf5"] = o->out;
        j["jobs"] = n;
        if (!o->json) std::cout << "exported " << n << " jobs to " << o->out << "\n";
      }
      if (!o->fragments.empty()) {
        const auto r = results::writeFragmentExport(*contents, o->fragments);
        nlohmann::json files = nlohmann::json::array();
        for (const auto& f : r.files) files.push_back((std::filesystem::path(o->fragments) / f).string());
        j["fragments"] = {{"dir", o->fragments}, {"points", r.n_points}, {"jobs", r.n_jobs}, {"files", files}};
        if (!j.contains("jobs")) j["jobs"] = r.n_jobs;
        if (!o->json)
          std::cout << "block-size distributions of " << r.n_points << " (d_i, H_i) points (" << r.n_jobs << " jobs) in "
                    << o->fragments << ": points.csv, fragments.json and one folder per point\n";
      }
      if (trajectory) {
        common::makeOutputDir(o->trajectory_out, "--out");
        const auto files = results::writeTrajectoryExport(*trajectory, o->trajectory_out);
        nlohmann::json names = nlohmann::json::array();
        for (const auto& f : files) names.push_back((std::filesystem::path(o->trajectory_out) / f).string());
        j["trajectory"] = {{"format", o->trajectory},        {"dir", o->trajectory_out},
                           {"jobs", trajectory->n_jobs},     {"fragmented", trajectory->n_fragmented},
                           {"points", trajectory->n_points}, {"files", names}};
        if (!o->json)
          std::cout << "trajectory-code laws (" << o->trajectory << ") of " << trajectory->n_jobs << " jobs ("
                    << trajectory->n_fragmented << " fragmented, " << trajectory->n_points << " points) in " << o->trajectory_out
                    << ": trajectory.json, trajectory_parameters.csv\n";
      }
      if (o->json) std::cout << j.dump(2) << "\n";
    });
  }
  {
    struct Opts {
      std::string db;
      bool json = false;
      bool refresh_metrics = false;
    };
    auto o = std::make_shared<Opts>();
    auto* cmd = app.add_subcommand(
        "check", "Verify a store: SQLite integrity, every done job has a complete result, ids match their scenes");
    cmd->add_option("--db", o->db, "store")->required();
    cmd->add_flag("--json", o->json, "machine-readable output");
    cmd->add_flag(
        "--refresh-metrics", o->refresh_metrics,
        "first recompute the metrics rows that an older rocksweep wrote (from the stored results; nothing else changes)");
    cmd->callback([o] {
      if (o->refresh_metrics && std::filesystem::exists(o->db))  // a missing store is check's own error
        forOption("--db", [&] {
          sweep::Store store(o->db, sweep::Store::Mode::ReadWrite);  // opening read-write recomputes stale rows
          return 0;
        });
      const auto report = forOption("--db", [&] { return sweep::checkStore(o->db); });
      std::cout << (o->json ? report.dump(2) + "\n" : sweep::formatCheck(report));
      if (!report["ok"].get<bool>()) std::exit(1);
    });
  }
}

}  // namespace rocksweep::cli
