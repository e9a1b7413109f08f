#include <rocksweep/sweep/transport.hpp>

#include <chrono>
#include <exception>

namespace rocksweep::sweep {

JobOutcome executeJob(const JobFunction& fn, const JobAssignment& job, const std::string& worker) {
  JobOutcome out;
  out.job_id = job.job_id;
  out.worker = worker;
  const auto t0 = std::chrono::steady_clock::now();
  try {
    nlohmann::json scene = nlohmann::json::parse(job.scene_json);
    // A sweep's snapshot path holds {job_id} (planSweep refuses one without): one file per job.
    if (scene.contains("output") && scene["output"].contains("snapshots")) {
      auto& path = scene["output"]["snapshots"]["path"];
      std::string p = path.get<std::string>();
      for (auto at = p.find("{job_id}"); at != std::string::npos; at = p.find("{job_id}")) p.replace(at, 8, job.job_id);
      path = p;
    }
    nlohmann::json result = fn(scene);
    if (!result.is_object())
      throw std::runtime_error("job function returned " + std::string(result.type_name()) + ", not an object");
    if (result.contains("numerics") && result["numerics"].is_object()) result["numerics"].erase("wall_time_s");
    if (result.value("status", std::string("ok")) == "failed") {
      out.failed = true;
      const auto& why =
          result.contains("failure") ? result["failure"] : nlohmann::json("result status \"failed\" without a reason");
      out.failure_reason = why.is_string() ? why.get<std::string>() : why.dump();
    }
    out.result_json = result.dump();
  } catch (const std::exception& e) {
    out.failed = true;
    out.failure_reason = std::string("exception: ") + e.what();
    out.result_json.clear();
  } catch (...) {
    out.failed = true;
    out.failure_reason = "exception of unknown type";
    out.result_json.clear();
  }
  out.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace rocksweep::sweep
