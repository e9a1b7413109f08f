#pragma once
// Shared by the writer (store.cpp) and the refresh (store_metrics.cpp): one metrics row.
#include <string>

#include <SQLiteCpp/Statement.h>
#include <nlohmann/json.hpp>

namespace rocksweep::sweep {

// The metrics of one done job (results::summaryMetrics plus block_diameter_m and drop_height_m);
// an empty object for a scene that is not a rockfall or a result the metrics cannot read.
nlohmann::json metricsRow(const std::string& job_id, const std::string& scene_json, const std::string& result_json);
// INSERT OR REPLACE of a metrics row: job_id, metrics_version, then the value columns.
std::string metricsInsertSql();
// Binds a row (absent or non-numeric values as NULL); the caller executes and resets.
void bindMetricsRow(SQLite::Statement& put, const std::string& job_id, const nlohmann::json& metrics);

}  // namespace rocksweep::sweep
