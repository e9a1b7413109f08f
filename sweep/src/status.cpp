#include <rocksweep/sweep/adaptive_replicates.hpp>
#include <rocksweep/sweep/status.hpp>
#include <rocksweep/sweep/store.hpp>
#include <rocksweep/sweep/store_lock.hpp>

#include <cmath>
#include <cstdio>
#include <sstream>

namespace rocksweep::sweep {
namespace {

nlohmann::json countsJson(const std::map<std::string, std::int64_t>& c) {
  nlohmann::json j = nlohmann::json::object();
  std::int64_t total = 0;
  for (const auto& [state, n] : c) {
    j[state] = n;
    total += n;
  }
  j["total"] = total;
  return j;
}

// A standard error as a reader wants it: 3 significant digits (0.1, not 0.09999999999999999).
std::string digits3(const nlohmann::json& v) {
  if (!v.is_number()) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v.get<double>());
  return buf;
}

std::string duration(double s) {
  if (!std::isfinite(s)) return "unknown";
  const auto t = static_cast<long long>(std::llround(s));
  char buf[64];
  std::snprintf(buf, sizeof buf, "%lld:%02lld:%02lld", t / 3600, (t / 60) % 60, t % 60);
  return buf;
}

}  // namespace

nlohmann::json storeStatus(const std::filesystem::path& store_path, int recent_failures) {
  Store store(store_path, Store::Mode::ReadOnly);
  nlohmann::json s;
  s["store"] = store_path.string();
  s["schema_version"] = store.schemaVersion();
  const auto counts = store.countsByState();
  s["counts"] = countsJson(counts);
  s["sweeps"] = nlohmann::json::array();
  for (const auto& row : store.sweeps()) {
    nlohmann::json sw = {{"sweep_id", row.sweep_id},
                         {"name", row.name},
                         {"created_at", row.created_at},
                         {"counts", countsJson(store.countsByState(row.sweep_id))}};
    if (auto precision = replicatePrecision(store, row.sweep_id, row.spec_json); !precision.is_null())
      sw["replicates"] = precision;
    s["sweeps"].push_back(std::move(sw));
  }
  nlohmann::json run = {{"in_progress", false}};
  if (auto who = StoreLock::holder(store_path)) {
    run["in_progress"] = true;
    run["holder"] = *who;
  }
  // Rate over the latest run: jobs finished since it started / its duration so far.
  if (const auto latest = store.latestRun()) {
    {
      run["run_id"] = latest->run_id;
      run["mode"] = latest->mode;
      run["workers"] = latest->workers;
      run["started_at"] = latest->started_at;
      run["finished_at"] = latest->finished_at;
      // A run row still saying 'running' without a lock holder was killed.
      std::string outcome = latest->outcome;
      if (outcome == "running" && !run["in_progress"].get<bool>()) outcome = "killed";
      run["outcome"] = outcome;
      const double elapsed = latest->elapsed_s;
      const auto n = latest->jobs_finished;
      run["done_in_run"] = n;
      const double rate = elapsed > 0 ? static_cast<double>(n) / elapsed : 0.0;
      run["rate_jobs_per_s"] = rate;
      const double left = static_cast<double>(counts.at("pending") + counts.at("running"));
      if (left == 0)
        run["eta_s"] = 0.0;
      else if (rate > 0 && run["in_progress"].get<bool>())
        run["eta_s"] = left / rate;
      else
        run["eta_s"] = nullptr;
    }
  }
  s["run"] = run;
  s["recent_failures"] = nlohmann::json::array();
  for (const auto& f : store.recentFailures(recent_failures))
    s["recent_failures"].push_back({{"job_id", f.job_id},
                                    {"worker", f.worker},
                                    {"finished_at", f.finished_at},
                                    {"attempts", f.attempts},
                                    {"reason", f.reason}});
  return s;
}

std::string formatStatus(const nlohmann::json& s) {
  std::ostringstream o;
  const auto& c = s["counts"];
  o << "store " << s["store"].get<std::string>() << " (schema " << s["schema_version"] << "): " << c["total"]
    << " jobs: " << c["done"] << " done, " << c["running"] << " running, " << c["pending"] << " pending, " << c["failed"]
    << " failed\n";
  for (const auto& sw : s["sweeps"]) {
    const auto& sc = sw["counts"];
    o << "  sweep " << sw["sweep_id"] << " " << sw["name"].get<std::string>() << ": " << sc["done"] << "/" << sc["total"]
      << " done, " << sc["failed"] << " failed\n";
    if (sw.contains("replicates")) {
      const auto& r = sw["replicates"];
      std::size_t at_max = 0;
      for (const auto& p : r["short"]) at_max += p["at_max"].get<bool>();
      o << "    replicates by precision (" << r["quantity"].get<std::string>()
        << ": standard error <= " << digits3(r["standard_error"])
        << (r.contains("incidence") && r["incidence"].is_object()
                ? " given fragmentation, incidence +-" + digits3(r["incidence"]["half_width"])
                : std::string())
        << ", " << r["min"] << "-" << r["max"] << " per point): " << r["points"] << " points, " << r["met"] << " met, " << at_max
        << " at the maximum without meeting it, " << r["short"].size() - at_max << " still short\n";
      if (r.contains("stopped"))
        for (const auto& p : r["stopped"])
          o << "      stopped: " << p["params"].dump() << ": " << p["finished"] << " replicates, "
            << p["reason"].get<std::string>() << "\n";
      std::size_t shown = 0;
      for (const auto& p : r["short"]) {
        if (++shown > 10) {
          o << "      ... " << r["short"].size() - 10 << " more (--json)\n";
          break;
        }
        o << "      short: " << p["params"].dump() << ": " << p["finished"] << "/" << p["replicates"]
          << " replicates finished, standard error " << digits3(p["standard_error"]) << "; " << p.value("reason", std::string())
          << "\n";
      }
    }
  }
  const auto& r = s["run"];
  if (r["in_progress"].get<bool>()) o << "run in progress: " << r["holder"].get<std::string>() << "\n";
  if (r.contains("run_id")) {
    o << (r["in_progress"].get<bool>() ? "current" : "last") << " run " << r["run_id"] << " (" << r["mode"].get<std::string>()
      << ", " << r["workers"] << " workers) started " << r["started_at"].get<std::string>();
    if (!r["in_progress"].get<bool>()) o << ", " << r["outcome"].get<std::string>();
    char rate[64];
    std::snprintf(rate, sizeof rate, "%.3g", r["rate_jobs_per_s"].get<double>());
    o << ": " << r["done_in_run"] << " jobs finished, " << rate << " jobs/s";
    if (r["in_progress"].get<bool>())
      o << ", ETA " << (r["eta_s"].is_null() ? std::string("unknown") : duration(r["eta_s"].get<double>()));
    o << "\n";
  } else {
    o << "no run yet\n";
  }
  if (!s["recent_failures"].empty()) {
    o << "recent failures:\n";
    for (const auto& f : s["recent_failures"])
      o << "  " << f["job_id"].get<std::string>().substr(0, 12) << " attempts " << f["attempts"] << " at "
        << f["finished_at"].get<std::string>() << ": " << f["reason"].get<std::string>() << "\n";
  }
  return o.str();
}

}  // namespace rocksweep::sweep
