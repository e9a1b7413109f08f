#include <rocksweep/sweep/store_contents.hpp>

#include <rocksweep/common/input_error.hpp>
#include <rocksweep/common/json_validation.hpp>

#include <set>

namespace rocksweep::sweep {
namespace {

using common::InputError;

// The same size/depth limits as every other JSON input (a damaged store's 10^5-deep scene would
// overflow the stack later).
nlohmann::json parseStored(const std::string& text, const std::string& what, const std::string& store_name) {
  try {
    return common::parseJsonText(text, what);
  } catch (const InputError& e) {
    throw InputError("", "'" + store_name + "': " + e.message());
  }
}

}  // namespace

results::StoreContents readFinishedJobs(Store& store, const std::string& store_name, std::optional<std::int64_t> sweep_id) {
  results::StoreContents out;
  out.store = store_name;
  out.sweep_id = sweep_id;
  if (sweep_id && !store.sweep(*sweep_id)) {
    std::string list;
    for (const auto& s : store.sweeps()) list += (list.empty() ? "" : ", ") + std::to_string(s.sweep_id) + " (" + s.name + ")";
    throw InputError("--sweep-id", "store '" + store_name + "' has no sweep " + std::to_string(*sweep_id) +
                                       " (its sweeps: " + (list.empty() ? std::string("none") : list) + ")");
  }
  for (const auto& [state, n] : store.countsByState()) out.jobs_by_state[state] = static_cast<std::size_t>(n);
  for (const FinishedJob& row : store.finishedJobs(sweep_id)) {
    const nlohmann::json scene = parseStored(row.scene_json, "scene_json of job " + row.job_id, store_name);
    nlohmann::json params = parseStored(row.params_json, "params_json of job " + row.job_id, store_name);
    nlohmann::json result = parseStored(row.result_json, "result_json of job " + row.job_id, store_name);
    if (!result.is_object() || result.value("status", std::string("ok")) != "ok") {
      ++out.skipped_failed;
      continue;
    }
    try {
      auto rec = results::makeJobRecord(row.job_id, scene, std::move(params), std::move(result));
      if (!rec) {
        ++out.skipped_not_rockfall;
        continue;
      }
      rec->model_version = row.model_version;
      rec->sweep_id = row.sweep_id;
      out.jobs.push_back(std::move(*rec));
    } catch (const nlohmann::json::exception& e) {
      throw InputError("", "'" + store_name + "': scene or result of job " + row.job_id + ": " + e.what());
    }
  }
  // The sweeps the jobs were read with, and the parameter set each spec names (sweep.schema.json).
  std::set<std::int64_t> used;
  for (const auto& j : out.jobs) used.insert(j.sweep_id);
  for (const auto& s : store.sweeps()) {
    if (!used.count(s.sweep_id)) continue;
    const nlohmann::json spec = parseStored(s.spec_json, "spec_json of sweep " + std::to_string(s.sweep_id), store_name);
    const auto set = spec.is_object() ? spec.find("parameter_set") : spec.end();
    out.sweeps[s.sweep_id] = {s.name, spec.is_object() && set != spec.end() && set->is_string() ? set->get<std::string>() : ""};
  }
  return out;
}

std::string sweepList(const std::vector<StoredSweep>& sweeps) {
  std::string list;
  for (const auto& s : sweeps) list += (list.empty() ? "" : ", ") + std::to_string(s.sweep_id) + " '" + s.name + "'";
  return list;
}

void requireOneSweepOrPool(Store& store, const std::string& store_name, std::optional<std::int64_t> sweep_id, bool pool) {
  if (sweep_id || pool) return;
  const auto sweeps = store.sweeps();
  if (sweeps.size() < 2) return;
  throw InputError("--db", "store '" + store_name + "' holds " + std::to_string(sweeps.size()) + " sweeps (" + sweepList(sweeps) +
                               "); show one with --sweep-id N, or pool the jobs of all of them with --pool");
}

results::StoreContents readFinishedJobs(const std::filesystem::path& db, std::optional<std::int64_t> sweep_id) {
  Store store(db, Store::Mode::ReadOnly);
  return readFinishedJobs(store, db.string(), sweep_id);
}

}  // namespace rocksweep::sweep
