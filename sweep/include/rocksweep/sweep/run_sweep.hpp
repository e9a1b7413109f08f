#pragma once
#include <filesystem>
#include <iosfwd>
#include <optional>
#include <string>

#include <rocksweep/sweep/shard.hpp>
#include <rocksweep/sweep/transport.hpp>

namespace rocksweep::sweep {

struct RunSweepOptions {
  std::filesystem::path spec_path;
  std::optional<std::filesystem::path> db_path;  // default: out/<spec name>.db
  int workers = 0;                               // local threads; 0 = hardware cores
  bool retry_failed = false;
  bool quiet = false;             // no progress output
  bool json = false;              // the final summary as JSON on `out`, no other text there
  std::optional<Shard> shard;     // run only this shard's points (default store: its own file)
  bool allow_network_fs = false;  // write a store on NFS/Lustre/... anyway (network_fs.hpp)
  JobFunction job;                // empty = engine::runScene
};

// `rocksweep run`: plan (full validation first: a bad spec throws InputError before any file is
// touched), lock the store, register the sweep, re-queue jobs left running, run what is missing
// locally or, under mpirun with >= 2 ranks, master-worker over MPI. SIGINT/SIGTERM stop cleanly;
// SIGUSR1 (a batch system's "time is nearly up" warning, e.g. Slurm's --signal) stops taking jobs
// like a first SIGINT, on the master only (worker ranks ignore it), and never quits at once.
// Returns the process exit code: 0 every job done, kExitJobsFailed the run finished but jobs failed
// (the last line on `err` says how many), 130 interrupted. A db_path given must be in an existing
// folder (the caller checks); the default one's folder is created.
inline constexpr int kExitJobsFailed = 3;
int runSweep(const RunSweepOptions& options, std::ostream& out, std::ostream& err);

// Default store of a sweep: out/<name>.db (common::kOutputFolder).
std::filesystem::path defaultStorePath(const std::string& sweep_name);

class Store;
struct SweepPlan;
// "note: store DB holds 1 other sweep: 1 'smoke'; this run adds sweep 'x' beside it. ...\n" when
// the store holds sweeps of other specs than `plan` (other specs, or this one on another engine
// model; `planning`: "`run` would add"); "" when it holds none. plan and run print it, so that a
// second sweep never joins a store unsaid.
std::string otherSweepsNote(Store& store, const std::filesystem::path& db, const SweepPlan& plan, bool planning);

}  // namespace rocksweep::sweep
