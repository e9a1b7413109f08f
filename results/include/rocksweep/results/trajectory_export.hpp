#pragma once
// `rocksweep export --trajectory FORMAT --db DB --out DIR` (issue 29 item 3): the fragmentation laws
// rockfall trajectory codes take, fitted to one store with 95 % intervals and the range they were
// fitted on, and mapped onto RockGIS's parameter names; plus a RocFall-style seeder table and a
// Rockyfor3D-style block-dimension table. Every field and where it differs from the code's own
// definition: results/README.md ("Trajectory export") and docs/TRAJECTORY.md.
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <rocksweep/results/job_record.hpp>

namespace rocksweep::results {

// Version of the trajectory export layout (trajectory.json `format_version`).
inline constexpr int kTrajectoryFormatVersion = 1;

// The formats `--trajectory` takes: rockgis, rocfall, rockyfor3d, all.
const std::vector<std::string>& trajectoryFormats();

struct TrajectoryExport {
  nlohmann::json document;                                 // trajectory.json
  std::vector<std::pair<std::string, std::string>> files;  // (name, text), trajectory.json included
  std::size_t n_jobs = 0, n_fragmented = 0, n_points = 0;
};

// Fits everything in memory (no file is touched): throws InputError naming "--trajectory" for a
// format not in trajectoryFormats(), or "--db" for a store without a finished rockfall job.
TrajectoryExport buildTrajectoryExport(const StoreContents& contents, const std::string& format);

// Writes the files of `e` into out_dir (created by the caller); returns their names.
std::vector<std::filesystem::path> writeTrajectoryExport(const TrajectoryExport& e, const std::filesystem::path& out_dir);

}  // namespace rocksweep::results
