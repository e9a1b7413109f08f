#pragma once
// `rocksweep export --fragments DIR`: block-size distributions for rockfall trajectory codes, one
// file set per (d_i, H_i) point pooled over its replicates (layout: results/README.md,
// "Fragments export").
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <rocksweep/results/job_record.hpp>

namespace rocksweep::results {

// Version of the fragments export layout (fragments.json `format_version`). 2 (issue 29): launch
// and shape columns appended to fragments.csv and points.csv, launch_shape.csv, fit.json launch/shape.
inline constexpr int kFragmentsFormatVersion = 2;

struct FragmentExportReport {
  std::size_t n_points = 0;
  std::size_t n_jobs = 0;
  std::vector<std::filesystem::path> files;  // relative to the out dir
};

// Writes into out_dir (created if needed): points.csv (one row per point with its fitted
// parameters), fragments.json (units, provenance, every point's fits with replicate spread) and a
// folder per point d<d_i>m_H<H_i>m/ holding fragments.csv, number_volume.csv, volume_classes.csv,
// launch_shape.csv and fit.json. Throws InputError ("--db") when the store holds no finished rockfall job.
FragmentExportReport writeFragmentExport(const StoreContents& contents, const std::filesystem::path& out_dir);

// The fits of every point as fragments.json lists them (also used by the report).
nlohmann::json fragmentFitsJson(const StoreContents& contents);

}  // namespace rocksweep::results
