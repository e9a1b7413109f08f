#include <rocksweep/common/canonical_json.hpp>
#include <rocksweep/sweep/job_id.hpp>

#include <rocksweep/common/sha256.hpp>
#include <rocksweep/sweep/json_path.hpp>
#include <rocksweep/sweep/store.hpp>
#include <rocksweep/sweep/store_check.hpp>
#include <rocksweep/sweep/store_lock.hpp>

#include <rocksweep/results/job_metrics.hpp>

#include <rocksweep/common/input_error.hpp>
#include <rocksweep/common/json_validation.hpp>

#include <sstream>

namespace rocksweep::sweep {
namespace {

struct Check {
  std::string name;
  std::int64_t problems = 0;
  nlohmann::json examples = nlohmann::json::array();
  void fail(const std::string& what) {
    if (problems++ < 5) examples.push_back(what);
  }
  nlohmann::json toJson() const {
    return {{"name", name}, {"ok", problems == 0}, {"problems", problems}, {"examples", examples}};
  }
};

// Stored JSON under the CLI's input limits (64 MiB, 64 levels): a damaged store holding a
// 10^5-deep document is a reported problem, not a stack overflow in the recursive hash / dump.
nlohmann::json parseStored(const std::string& text) {
  try {
    return common::parseJsonText(text, "stored JSON");
  } catch (const common::InputError& e) {
    throw nlohmann::json::other_error::create(599, e.what(), nullptr);
  }
}

}  // namespace

nlohmann::json checkStore(const std::filesystem::path& store_path) {
  nlohmann::json report = {{"store", store_path.string()}, {"checks", nlohmann::json::array()}};
  Store store(store_path, Store::Mode::ReadOnly);

  Check integrity{"sqlite integrity_check"};
  for (const auto& problem : store.integrityProblems()) integrity.fail(problem);
  Check results{"done jobs have a complete result"};
  Check ids{"job ids match their scenes"};
  Check links{"sweep_jobs rows name stored jobs"};
  Check running{"no job left running without a live run"};
  store.forEachJob([&](const StoredJob& j) {
    const std::string& id = j.job_id;
    try {
      const auto scene = parseStored(j.scene_json);
      if (jobId(scene, j.model_version) != id)
        ids.fail(id + ": id is not the hash of its scene");
      else if (!scene.contains("seed") || scene["seed"] != j.seed)
        ids.fail(id + ": seed column differs from the scene's seed");
    } catch (const nlohmann::json::exception&) {
      ids.fail(id + ": scene_json is not valid JSON");
    }
    if (j.state == "done") {
      if (!j.result_json) {
        results.fail(id + ": done without a result");
        return;
      }
      if (j.result_sha256 && common::sha256Hex(*j.result_json) != *j.result_sha256) results.fail(id + ": result_sha256 mismatch");
      try {
        if (!parseStored(*j.result_json).is_object()) results.fail(id + ": result is not a JSON object");
      } catch (const nlohmann::json::exception&) {
        results.fail(id + ": result_json is not valid JSON");
      }
    }
    if (j.state == "running" && !StoreLock::holder(store_path)) running.fail(id + ": running (next `run` re-queues it)");
  });
  Check params{"swept values match the stored scenes"};
  store.forEachSweepLink([&](const SweepLink& l) {
    {
      const std::string where = "sweep " + std::to_string(l.sweep_id) + ", job " + l.job_id;
      if (!l.scene_json) {
        links.fail(where + ": no such job");
        return;
      }
      try {
        const auto p = parseStored(l.params_json);
        const auto scene = parseStored(*l.scene_json);
        for (auto it = p.begin(); it != p.end(); ++it) {
          if (it.key() == "replicate") continue;
          std::string error;
          auto path = JsonPath::parse(it.key(), error);
          const nlohmann::json* v = path ? path->find(scene) : nullptr;
          if (!v || common::canonicalDump(*v) != common::canonicalDump(it.value()))
            params.fail(where + ": " + it.key() + " differs from the scene");
        }
      } catch (const nlohmann::json::exception&) {
        params.fail(where + ": params_json or scene_json is not valid JSON");
      }
    }
  });
  bool ok = true;
  for (const Check* c : {&integrity, &results, &ids, &links, &params}) {
    report["checks"].push_back(c->toJson());
    ok = ok && c->problems == 0;
  }
  auto r = running.toJson();
  r["warning_only"] = true;  // a killed run leaves these; resuming fixes them, nothing is lost
  report["checks"].push_back(r);
  // Metrics are derived data: an older rocksweep's rows (e.g. its interpolated d50) are stale, and
  // `check --refresh-metrics` (or any command that writes the store) recomputes them from the
  // stored results. The charts always compute from the results, never from these rows.
  Check metrics{"metrics rows are of this metrics version (" + std::to_string(results::kMetricsVersion) + ")"};
  if (const std::size_t stale = store.staleMetricsCount(); stale > 0) {
    metrics.problems = static_cast<std::int64_t>(stale);
    metrics.examples.push_back(std::to_string(stale) +
                               " done job(s) with missing or older metrics: rocksweep check --db STORE --refresh-metrics");
  }
  auto m = metrics.toJson();
  m["warning_only"] = true;
  report["checks"].push_back(m);
  report["ok"] = ok;
  return report;
}

std::string formatCheck(const nlohmann::json& report) {
  std::ostringstream o;
  o << "store " << report["store"].get<std::string>() << ": " << (report["ok"].get<bool>() ? "OK" : "PROBLEMS FOUND") << "\n";
  for (const auto& c : report["checks"]) {
    o << "  [" << (c["ok"].get<bool>() ? "ok" : (c.value("warning_only", false) ? "warn" : "FAIL")) << "] "
      << c["name"].get<std::string>();
    if (!c["ok"].get<bool>()) o << ": " << c["problems"] << " problem(s)";
    o << "\n";
    for (const auto& e : c["examples"]) o << "      " << e.get<std::string>() << "\n";
  }
  return o.str();
}

}  // namespace rocksweep::sweep
