#include <rocksweep/sweep/job_id.hpp>

#include <rocksweep/common/sha256.hpp>
#include <rocksweep/sweep/network_fs.hpp>
#include <rocksweep/sweep/store.hpp>
#include <rocksweep/sweep/store_lock.hpp>
#include <rocksweep/sweep/store_merge.hpp>
#include <rocksweep/sweep/sweep_spec.hpp>

#include <rocksweep/common/input_error.hpp>
#include <rocksweep/engine/version.hpp>

#include <algorithm>
#include <map>
#include <set>
#include <sstream>
#include <tuple>

#include <unistd.h>

namespace rocksweep::sweep {
namespace {

using common::InputError;

int rank(const std::string& state) { return state == "done" ? 3 : state == "failed" ? 2 : 1; }

struct Input {
  std::filesystem::path path;
  StoredSweep sweep;
  std::vector<StoredJob> jobs;
  std::vector<StoredRun> runs;
};

Input readInput(const std::filesystem::path& path, bool is_out) {
  if (!std::filesystem::is_regular_file(path)) throw InputError(path.string(), "no store at this path");
  if (!is_out)
    if (auto who = StoreLock::holder(path))
      throw StoreBusy("store " + path.string() + " is in use by a rocksweep run (" + *who +
                      "); merge it when that run has stopped");
  Input in;
  in.path = path;
  try {
    Store store(path, Store::Mode::ReadOnly);
    const auto sweeps = store.sweeps();
    if (sweeps.size() != 1)
      throw InputError(path.string(),
                       "holds " + std::to_string(sweeps.size()) +
                           " sweeps; merge takes stores of one sweep each (the shards of `rocksweep run --shard K/N`)");
    in.sweep = sweeps.front();
    in.jobs = store.sweepJobs(in.sweep.sweep_id);
    in.runs = store.sweepRuns(in.sweep.sweep_id);
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(path.string(), std::string("not a readable rocksweep store: ") + e.what());
  }
  return in;
}

void removeStoreFiles(const std::filesystem::path& db) {
  std::error_code ec;
  for (const char* suffix : {"", "-wal", "-shm", "-journal"}) std::filesystem::remove(db.string() + suffix, ec);
}

}  // namespace

nlohmann::json MergeReport::toJson() const {
  return {{"sweep", sweep_name}, {"out", out.string()}, {"inputs", inputs},   {"jobs", jobs},
          {"done", done},        {"failed", failed},    {"pending", pending}, {"identical_duplicates", identical_duplicates},
          {"notes", notes}};
}

MergeReport mergeStores(const std::filesystem::path& out, const std::vector<std::filesystem::path>& shard_paths,
                        bool allow_network_fs, std::string& warnings) {
  if (shard_paths.empty()) throw InputError("SHARD", "give at least one shard store to merge");
  warnings += checkStoreFilesystem(out, allow_network_fs, "OUT");
  const auto out_dir = out.has_parent_path() ? out.parent_path() : std::filesystem::path(".");
  if (!std::filesystem::is_directory(out_dir)) throw InputError("OUT", "directory " + out_dir.string() + " does not exist");
  StoreLock lock(out);  // no run may write OUT while it is replaced

  std::vector<Input> inputs;
  const bool out_exists = std::filesystem::exists(out);
  if (out_exists) inputs.push_back(readInput(out, true));
  for (const auto& p : shard_paths) inputs.push_back(readInput(p, false));

  const StoredSweep& first = inputs.front().sweep;
  for (const auto& in : inputs)
    if (in.sweep.spec_hash != first.spec_hash)
      throw InputError(in.path.string(), "is a store of sweep '" + in.sweep.name + "' with spec_hash " +
                                             in.sweep.spec_hash.substr(0, 12) + ", not the spec of " +
                                             inputs.front().path.string() + " ('" + first.name + "', " +
                                             first.spec_hash.substr(0, 12) + "): merge only shards of one spec and engine model");
  // The merged store lists the whole plan, so this rocksweep must plan the spec as its shards did.
  SweepPlan plan;
  try {
    plan = planSweep(nlohmann::json::parse(first.spec_json), out_dir);
  } catch (const std::exception& e) {
    throw InputError(inputs.front().path.string(), std::string("its sweep spec does not plan with this rocksweep: ") + e.what());
  }
  for (const auto& in : inputs)
    for (const auto& j : in.jobs)
      if (j.model_version != engine::kModelVersion)
        throw InputError(in.path.string(), "was made by engine model " + j.model_version + "; this rocksweep is engine model " +
                                               engine::kModelVersion +
                                               ": merge with the rocksweep that made it, or run the sweep again");
  if (plan.spec_hash != first.spec_hash)
    throw InputError(inputs.front().path.string(), "its spec hashes differently with this rocksweep (engine model " +
                                                       std::string(engine::kModelVersion) +
                                                       "); merge with the rocksweep that made it");

  MergeReport report;
  report.sweep_name = first.name;
  report.out = out;
  report.inputs = inputs.size();
  std::map<std::string, std::pair<StoredJob, std::filesystem::path>> chosen;
  std::vector<std::string> conflicts;
  for (const auto& in : inputs) {
    for (StoredJob j : in.jobs) {
      if (j.state == "running") j.state = "pending";  // left by a killed run: not finished anywhere
      if (j.state == "done" && (!j.result_json || !j.result_sha256 || common::sha256Hex(*j.result_json) != *j.result_sha256))
        throw InputError(in.path.string(), "job " + j.job_id +
                                               " is done but its result is missing or does not match its hash; "
                                               "`rocksweep check --db " +
                                               in.path.string() + "` reports it, and `rocksweep run` on it recomputes it");
      if (rank(j.state) < 2) {  // nothing finished: keep no stale bookkeeping
        j.result_json.reset();
        j.result_sha256.reset();
      }
      auto it = chosen.find(j.job_id);
      if (it == chosen.end()) {
        std::string id = j.job_id;  // not j.job_id itself: the pair below moves j first
        chosen.emplace(std::move(id), std::make_pair(std::move(j), in.path));
        continue;
      }
      StoredJob& have = it->second.first;
      const std::string where = it->second.second.string() + " and " + in.path.string();
      if (have.scene_json != j.scene_json) {
        conflicts.push_back("job " + j.job_id + " has different scenes in " + where);
      } else if (have.state == "done" && j.state == "done") {
        if (*have.result_json == *j.result_json)
          ++report.identical_duplicates;
        else
          conflicts.push_back("job " + j.job_id + " has different results in " + where);
      } else if (rank(j.state) > rank(have.state)) {
        if (have.state == "failed")
          report.notes.push_back("job " + j.job_id + " failed in " + it->second.second.string() + ", done in " +
                                 in.path.string() + ": taking the done result");
        it->second = std::make_pair(std::move(j), in.path);
      } else if (rank(j.state) < rank(have.state) && j.state == "failed") {
        report.notes.push_back("job " + j.job_id + " failed in " + in.path.string() + ", done in " + it->second.second.string() +
                               ": taking the done result");
      }
    }
  }
  if (!conflicts.empty()) {
    std::string msg = std::to_string(conflicts.size()) +
                      " job(s) differ between the stores (a job's result is a pure function of its "
                      "id, so one of them is damaged or was made by a different build); nothing was written. ";
    for (std::size_t k = 0; k < conflicts.size() && k < 5; ++k) msg += (k ? "; " : "") + conflicts[k];
    if (conflicts.size() > 5) msg += "; ...";
    throw InputError("SHARD", msg);
  }

  // Planned jobs in plan order (registerSweep lists them), then any others (adaptive replicates).
  std::set<std::string> planned;
  for (const auto& j : plan.jobs) planned.insert(j.job_id);
  std::vector<StoredJob> rows;
  for (const auto& j : plan.jobs)
    if (auto it = chosen.find(j.job_id); it != chosen.end()) rows.push_back(it->second.first);
  for (const auto& [id, c] : chosen)
    if (!planned.count(id)) rows.push_back(c.first);
  std::vector<StoredRun> runs;
  std::set<std::tuple<std::string, std::string, std::int64_t>> seen_runs;
  for (const auto& in : inputs)
    for (const auto& r : in.runs)
      if (seen_runs.emplace(r.host.value_or(""), r.started_at.value_or(""), r.pid.value_or(0)).second) runs.push_back(r);

  const auto tmp = out_dir / (out.filename().string() + ".merge-tmp-" + std::to_string(getpid()));
  removeStoreFiles(tmp);
  try {
    Store store(tmp, Store::Mode::ReadWrite);
    const auto sweep_id = store.registerSweep(plan);
    store.importJobs(sweep_id, rows);
    store.importRuns(sweep_id, runs);
    const auto counts = store.countsByState(sweep_id);
    report.done = static_cast<std::size_t>(counts.at("done"));
    report.failed = static_cast<std::size_t>(counts.at("failed"));
    report.pending = static_cast<std::size_t>(counts.at("pending") + counts.at("running"));
    report.jobs = report.done + report.failed + report.pending;
  } catch (...) {
    removeStoreFiles(tmp);
    throw;
  }
  // The old OUT (read above, WAL included) must not hand its write-ahead log to the new file.
  std::error_code ec;
  std::filesystem::remove(out.string() + "-wal", ec);
  std::filesystem::remove(out.string() + "-shm", ec);
  std::filesystem::rename(tmp, out);
  return report;
}

std::string formatMerge(const MergeReport& r) {
  std::ostringstream o;
  o << "merged " << r.inputs << " store(s) into " << r.out.string() << ": sweep " << r.sweep_name << ", " << r.jobs
    << " jobs: " << r.done << " done, " << r.failed << " failed, " << r.pending << " pending";
  if (r.identical_duplicates) o << " (" << r.identical_duplicates << " jobs were in several stores, identical)";
  o << "\n";
  for (const auto& n : r.notes) o << "  note: " << n << "\n";
  if (r.pending)
    o << r.pending << " jobs are not finished in any input: resubmit their shards and merge again, or `rocksweep run SPEC --db "
      << r.out.string() << "` runs them\n";
  return o.str();
}

}  // namespace rocksweep::sweep
