#include <rocksweep/sweep/adaptive_replicates.hpp>
#include <rocksweep/sweep/json_path.hpp>
#include <rocksweep/sweep/local_transport.hpp>
#include <rocksweep/sweep/mpi_transport.hpp>
#include <rocksweep/sweep/network_fs.hpp>
#include <rocksweep/sweep/run_sweep.hpp>
#include <rocksweep/sweep/scheduler.hpp>
#include <rocksweep/sweep/store.hpp>
#include <rocksweep/sweep/store_contents.hpp>
#include <rocksweep/sweep/store_lock.hpp>
#include <rocksweep/sweep/sweep_spec.hpp>

#include <rocksweep/common/output_paths.hpp>
#include <rocksweep/common/progress.hpp>
#include <rocksweep/common/unit_warnings.hpp>
#include <rocksweep/engine/simulate.hpp>

#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <thread>
#include <unordered_set>

#include <unistd.h>

namespace rocksweep::sweep {
namespace {

std::atomic<int> g_stop_signals{0};
extern "C" void onStopSignal(int) { g_stop_signals.fetch_add(1); }
// The warning only ever asks for the graceful stop: 0 -> 1, never on to "quit now".
extern "C" void onWarningSignal(int) {
  int none = 0;
  g_stop_signals.compare_exchange_strong(none, 1);
}

// SIGUSR1 for the whole of runSweep, before MPI starts: a worker rank that gets the warning
// (srun and mpirun pass it to every rank) must not die of its default action; only the master
// reads the flag it sets.
class WarningSignal {
 public:
  WarningSignal() {
    struct sigaction sa {};
    sa.sa_handler = onWarningSignal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGUSR1, &sa, &old_);
  }
  ~WarningSignal() { sigaction(SIGUSR1, &old_, nullptr); }
  WarningSignal(const WarningSignal&) = delete;
  WarningSignal& operator=(const WarningSignal&) = delete;

 private:
  struct sigaction old_ {};
};

// Installs the SIGINT/SIGTERM handlers for the scope of a run and restores the old ones.
class StopSignals {
 public:
  StopSignals() {
    struct sigaction sa {};
    sa.sa_handler = onStopSignal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &old_int_);
    sigaction(SIGTERM, &sa, &old_term_);
  }
  ~StopSignals() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
  }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

 private:
  struct sigaction old_int_ {
  }, old_term_{};
};

std::string clock(double s) { return common::ProgressLine::clock(s); }

// The ETA's features of a job: the plan's swept numbers read from its scene, on a log scale where
// positive (costs follow sizes and heights by factors, not sums).
std::function<std::vector<double>(const nlohmann::json&)> costFeatures(const SweepPlan& plan) {
  std::vector<JsonPath> paths;
  if (!plan.points.empty())
    for (auto it = plan.points.front().params.begin(); it != plan.points.front().params.end(); ++it) {
      std::string error;
      if (auto path = JsonPath::parse(it.key(), error); path && it.value().is_number()) paths.push_back(*path);
    }
  if (paths.empty()) return {};
  return [paths](const nlohmann::json& scene) {
    std::vector<double> f;
    for (const auto& path : paths) {
      const nlohmann::json* v = path.find(scene);
      const double x = v && v->is_number() ? v->get<double>() : 0.0;
      f.push_back(x > 0.0 ? std::log(x) : x);
    }
    return f;
  };
}

// Progress on stderr (common::ProgressLine), plus what the stop signals do.
class ProgressPrinter {
 public:
  ProgressPrinter(std::ostream& err, bool quiet, std::size_t already_done, bool adaptive)
      : err_(err),
        quiet_(quiet),
        adaptive_(adaptive),
        line_(err, quiet, " (" + std::to_string(already_done) + " done before this run)") {}
  std::chrono::milliseconds every() const { return line_.every(); }
  void operator()(const Progress& p) {
    if (quiet_) return;
    const int sig = g_stop_signals.load();
    if (sig != seen_signals_) {
      seen_signals_ = sig;
      if (line_.terminal()) err_ << "\n";
      err_ << (sig == 1 ? "stopping: no new jobs; waiting for running jobs (Ctrl-C again to quit now; they re-run next time)\n"
                        : "quitting now; running jobs will re-run next time\n");
    }
    line_.show({p.total, p.done, p.failed, p.running, p.elapsed_s, p.eta_s, adaptive_});
  }
  void finish() { line_.finish(); }

 private:
  std::ostream& err_;
  bool quiet_;
  bool adaptive_;  // replicates by precision: jobs may be added, the ETA covers the queued ones
  common::ProgressLine line_;
  int seen_signals_ = 0;
};

}  // namespace

std::filesystem::path defaultStorePath(const std::string& sweep_name) { return common::kOutputFolder / (sweep_name + ".db"); }

std::string otherSweepsNote(Store& store, const std::filesystem::path& db, const SweepPlan& plan, bool planning) {
  std::vector<StoredSweep> others;
  bool registered = false;  // this spec is a sweep of the store already (a resume)
  for (auto& s : store.sweeps()) {
    if (s.spec_hash == plan.spec_hash)
      registered = true;
    else
      others.push_back(std::move(s));
  }
  if (others.empty()) return {};
  std::string same_name;
  for (const auto& s : others)
    if (s.name == plan.name)
      same_name = " (sweep " + std::to_string(s.sweep_id) + " is an earlier version of this spec or engine model)";
  const std::string what = registered ? ""
                           : planning ? "; `run` would add sweep '" + plan.name + "' beside it"
                                      : "; this run adds sweep '" + plan.name + "' beside it";
  return "note: store " + db.string() + " holds " + std::to_string(others.size()) + " other sweep" +
         (others.size() > 1 ? "s: " : ": ") + sweepList(others) + same_name + what +
         ". charts, predict and report then need --sweep-id N (or --pool to pool them)\n";
}

int runSweep(const RunSweepOptions& options, std::ostream& out, std::ostream& err) {
  const JobFunction job = options.job ? options.job : JobFunction(engine::runScene);
  g_stop_signals = 0;
  WarningSignal warning;
  mpi::Role role;
  if (mpi::joinMpiIfLaunched(role, job)) return 0;  // a worker rank, released by the master
  auto& transport = role.transport;
  const std::string& mode = role.mode;
  bool workers_released = false;  // runScheduler stops every worker itself
  try {
    const SweepPlan full_plan = planSweepFile(options.spec_path);
    common::printUnitWarnings(full_plan.warnings, err);
    const SweepPlan plan = options.shard ? shardOf(full_plan, *options.shard) : full_plan;
    const auto db =
        options.db_path.value_or(options.shard ? defaultShardStorePath(plan.name, *options.shard) : defaultStorePath(plan.name));
    err << checkStoreFilesystem(db, options.allow_network_fs, "--db") << std::flush;
    // The default folder (out/) is ours to create; a folder the user named must exist (the CLI
    // checks it before calling, common/output_paths.hpp).
    if (!options.db_path && db.has_parent_path()) std::filesystem::create_directories(db.parent_path());
    StoreLock lock(db);
    Store store(db, Store::Mode::ReadWrite);
    err << otherSweepsNote(store, db, plan, false) << std::flush;
    const auto sweep_id = store.registerSweep(plan);
    const int requeued = store.requeueRunning();
    if (const auto damaged = store.requeueDamagedResults(sweep_id); !damaged.empty())
      err << "rocksweep: warning: " << damaged.size() << " done job(s) had a missing or damaged result (first " << damaged.front()
          << "); re-queued to be recomputed. `rocksweep check --db " << db.string() << "` reports store damage\n"
          << std::flush;
    auto jobs = store.jobsToRun(sweep_id, options.retry_failed);
    if (options.shard) {
      // A store that also holds the whole sweep (or other shards) runs only this shard's jobs.
      std::unordered_set<std::string> mine;
      for (const auto& j : plan.jobs) mine.insert(j.job_id);
      std::erase_if(jobs, [&](const QueuedJob& q) { return !mine.count(q.job_id); });
    }
    // Replicates by precision: the source replays each point's decisions from the store and
    // queues what is missing (it registers replicates decided before a kill); else the pending list.
    std::unique_ptr<JobSource> source;
    if (plan.adaptive)
      source = std::make_unique<AdaptiveJobSource>(plan, store, sweep_id, options.retry_failed);
    else
      source = std::make_unique<JobList>(jobs);
    const auto counts = store.countsByState(sweep_id);
    int workers = options.workers > 0 ? options.workers : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    if (!transport) transport = makeLocalTransport(workers, job);
    workers = transport->workerCount();
    const bool text = !options.quiet && !options.json;
    if (text) {
      out << "sweep " << plan.name;
      if (options.shard)
        out << " shard " << options.shard->text() << ": " << plan.jobs.size() << " of " << full_plan.jobs.size();
      else
        out << ": " << plan.jobs.size();
      out << " jobs in " << db.string() << " (" << counts.at("done") << " done, " << counts.at("failed") << " failed"
          << (requeued ? ", " + std::to_string(requeued) + " re-queued from an interrupted run" : "") << "); running "
          << source->queued() << (plan.adaptive ? " (more as points need them)" : "") << " on " << workers
          << (mode == "mpi" ? " MPI worker ranks" : " worker threads") << "\n"
          << std::flush;
    }
    const auto run_id = store.beginRun(sweep_id, mode, workers);
    StopSignals signals;
    ProgressPrinter printer(err, options.quiet, static_cast<std::size_t>(counts.at("done")), plan.adaptive.has_value());
    SchedulerOptions so;
    so.stop_signals = &g_stop_signals;
    so.on_progress = [&printer](const Progress& p) { printer(p); };
    so.progress_every = printer.every();
    so.cost_features = costFeatures(plan);
    workers_released = true;
    const RunSummary summary = runScheduler(store, *source, *transport, so);
    printer.finish();
    const auto& p = summary.progress;
    store.endRun(run_id, summary.interrupted ? "interrupted" : "finished", static_cast<int>(p.done), static_cast<int>(p.failed));
    if (summary.abandoned) {
      err << "rocksweep: quit with " << p.running << " jobs running; they re-run next time\n" << std::flush;
      std::_Exit(130);  // worker threads cannot be cancelled mid-job; the store is consistent
    }
    const auto after = store.countsByState(sweep_id);
    const auto total =
        after.at("done") + after.at("failed") + after.at("pending") + after.at("running");  // adaptive replicates add jobs
    const int rc = summary.interrupted ? 130 : after.at("failed") > 0 ? kExitJobsFailed : 0;
    if (options.json) {
      nlohmann::json j = {{"sweep", plan.name},
                          {"store", db.string()},
                          {"jobs", total},
                          {"done", after.at("done")},
                          {"failed", after.at("failed")},
                          {"pending", after.at("pending") + after.at("running")},
                          {"this_run", {{"done", p.done}, {"failed", p.failed}, {"elapsed_s", p.elapsed_s}}},
                          {"interrupted", summary.interrupted},
                          {"exit_code", rc}};
      if (options.shard) j["shard"] = options.shard->text();
      out << j.dump(2) << "\n";
    } else if (!options.quiet) {
      out << "sweep " << plan.name << ": " << after.at("done") << "/" << total << " done, " << after.at("failed") << " failed, "
          << after.at("pending") << " pending (this run: " << p.done << " done, " << p.failed << " failed in "
          << clock(p.elapsed_s) << ")\n";
    }
    // The last line says why the exit code is not 0 (even with --quiet: it is the outcome).
    if (after.at("failed") > 0 && !summary.interrupted)
      err << "rocksweep: " << after.at("failed") << " of " << total << " jobs failed (exit " << kExitJobsFailed
          << "); `rocksweep status --db " << db.string() << "` shows why, `rocksweep run --retry-failed` re-runs them\n";
    return rc;
  } catch (...) {
    if (transport && mode == "mpi" && !workers_released) stopAllWorkers(*transport);  // worker ranks must not wait forever
    throw;
  }
}

}  // namespace rocksweep::sweep
