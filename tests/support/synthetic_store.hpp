#pragma once
// Test helper: builds a store (the real schema, sweep::Store) filled with synthetic but
// physically shaped rockfall results (Gaudin-Schumann fragment gradations that get finer with
// the drop height; exact mass bookkeeping; PSD ending at 1 at d_i). No engine involved.
#include <cstdint>
#include <optional>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <rocksweep/results/job_record.hpp>

namespace rocksweep::testing {

struct SyntheticPoint {
  double block_diameter_m;
  double drop_height_m;
  int replicates;
  int unbroken = 0;  // of those, the first `unbroken` stay one piece (fragments: the block itself)
};

// An unbroken block's result as the engine writes it: one fragment of the whole block, no fines.
nlohmann::json unbrokenResult(double block_diameter_m, double d_min_fraction, int psd_points = 40);

// One synthetic result: fragments from a mass pool over log size classes (largest first), the
// remainder below d_min booked as fines, psd sampled at `psd_points` log sizes d_min..d_i.
nlohmann::json syntheticResult(double block_diameter_m, double drop_height_m, std::uint64_t seed, double d_min_fraction,
                               int psd_points = 40);

// A scene_json in the contract's shape.
nlohmann::json syntheticScene(double block_diameter_m, double drop_height_m, std::uint64_t seed, double d_min_fraction);

// An empty store made by the real sweep::Store (its migrations: the schema cannot drift).
void createStore(const std::filesystem::path& db);

// Creates `db` with one sweep holding every point x replicate (state 'done'); adds one failed
// job, one done job whose result failed, and one pending job, which readers must skip. Returns the number of done jobs.
int buildSyntheticStore(const std::filesystem::path& db, const std::vector<SyntheticPoint>& points, double d_min_fraction = 0.05);

// A fresh, empty temporary folder unique to the calling test (mkdtemp).
std::filesystem::path freshTempDir(const std::string& name);

// What the charts read from a store (sweep::readFinishedJobs).
results::StoreContents contentsOf(const std::filesystem::path& db, std::optional<std::int64_t> sweep_id = std::nullopt);

}  // namespace rocksweep::testing
