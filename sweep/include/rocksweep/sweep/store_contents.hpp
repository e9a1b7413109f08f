#pragma once
// A store's finished rockfall jobs as the results module takes them (charts, predict, report,
// fragments export): the one place that turns stored rows into results::JobRecord.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <rocksweep/results/job_record.hpp>
#include <rocksweep/sweep/store.hpp>

namespace rocksweep::sweep {

// Every done job with a result; `sweep_id` restricts to one sweep. Stored JSON is parsed under the
// input limits. Throws common::InputError: path "--sweep-id" for a sweep the store does not hold,
// an empty path (the message names the store) for malformed stored JSON.
results::StoreContents readFinishedJobs(Store& store, const std::string& store_name,
                                        std::optional<std::int64_t> sweep_id = std::nullopt);
// Opens the store read-only first (its errors as Store's).
results::StoreContents readFinishedJobs(const std::filesystem::path& db, std::optional<std::int64_t> sweep_id = std::nullopt);

// A store of several sweeps (other specs, or one spec on another engine model) is pooled only
// when asked: throws common::InputError "--db" naming its sweeps unless `sweep_id` picks one or
// `pool` is set. Charts, predict and report call it before reading jobs.
void requireOneSweepOrPool(Store& store, const std::string& store_name, std::optional<std::int64_t> sweep_id, bool pool);

// "1 'smoke', 2 'default'": the sweeps of a store, for messages.
std::string sweepList(const std::vector<StoredSweep>& sweeps);

}  // namespace rocksweep::sweep
