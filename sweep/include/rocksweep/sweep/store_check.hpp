#pragma once
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

namespace rocksweep::sweep {

// `rocksweep check`: verifies a store read-only. Checks: SQLite integrity_check, schema version,
// every done job has a result whose SHA-256 matches, every result parses as a JSON object, every
// job id equals jobId(scene_json, model_version) and its seed column equals the scene's seed,
// every sweep_jobs row names a stored job whose scene holds its swept values, and no job is left `running` without a live run.
// Returns {"ok": bool, "store": path, "checks": [{"name", "ok", "problems", "examples": [...]}]}.
nlohmann::json checkStore(const std::filesystem::path& store_path);
std::string formatCheck(const nlohmann::json& report);

}  // namespace rocksweep::sweep
