#pragma once
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

namespace rocksweep::sweep {

// A snapshot of a store, read through a read-only connection (safe while a run writes: WAL
// readers never block the writer). Keys: store, schema_version, counts {pending,running,done,
// failed,total}, sweeps [{sweep_id,name,created_at,counts}], run {in_progress, holder, run_id,
// mode, workers, started_at, finished_at, outcome, done_in_run, rate_jobs_per_s, eta_s},
// recent_failures [{job_id,worker,finished_at,attempts,reason}].
nlohmann::json storeStatus(const std::filesystem::path& store_path, int recent_failures = 5);

// The human-readable form of storeStatus().
std::string formatStatus(const nlohmann::json& status);

}  // namespace rocksweep::sweep
