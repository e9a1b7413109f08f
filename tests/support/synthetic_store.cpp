#include "support/synthetic_store.hpp"

#include "support/scenes.hpp"

#include <rocksweep/sweep/job_id.hpp>

#include <rocksweep/common/sha256.hpp>
#include <rocksweep/sweep/store.hpp>
#include <rocksweep/sweep/store_contents.hpp>

#include <SQLiteCpp/SQLiteCpp.h>

#include <cstdlib>
#include <stdexcept>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <unistd.h>

namespace rocksweep::testing {
namespace {

constexpr double kDensity = kRockDensity_kg_m3;  // the rock of the scenes, kg/m^3

double uniform01(std::mt19937_64& rng) {  // from raw bits: identical on every platform
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

double sphereVolume(double d) { return std::numbers::pi * d * d * d / 6.0; }

}  // namespace

nlohmann::json syntheticResult(double d_i, double h, std::uint64_t seed, double d_min_fraction, int psd_points) {
  std::mt19937_64 rng(seed);
  const double fr = 2.0 * h / d_i;
  // Gaudin-Schumann F = (d/d_i)^m: m falls (finer) with Fr, and with size for the same Fr.
  const double m = std::clamp(3.0 / (1.0 + 0.04 * fr * std::pow(d_i, 0.3)) * (1.0 + 0.08 * (uniform01(rng) - 0.5)), 0.15, 3.0);
  const double d_min = d_min_fraction * d_i;
  const double block_mass = kDensity * sphereVolume(d_i);
  auto F = [&](double d) { return std::pow(std::min(d, d_i) / d_i, m); };

  // Mass pool over 24 log classes from d_i down to d_min; carry what does not fill a piece.
  nlohmann::json fragments = nlohmann::json::array();
  const int classes = 24;
  double pool = 0.0;
  double placed = 0.0;
  for (int c = 0; c < classes; ++c) {
    const double hi = d_i * std::pow(d_min_fraction, static_cast<double>(c) / classes);
    const double lo = d_i * std::pow(d_min_fraction, static_cast<double>(c + 1) / classes);
    pool += block_mass * (F(hi) - F(lo));
    const double size = std::sqrt(hi * lo);
    const double piece_mass = kDensity * sphereVolume(size);
    while (pool >= piece_mass) {
      fragments.push_back({{"volume_m3", piece_mass / kDensity}, {"mass_kg", piece_mass}, {"diameter_m", size}});
      pool -= piece_mass;
      placed += piece_mass;
    }
  }
  const double fines = block_mass - placed;  // below d_min plus unfilled remainders
  std::vector<std::pair<double, double>> by_size;
  for (const auto& f : fragments) by_size.emplace_back(f["diameter_m"].get<double>(), f["mass_kg"].get<double>());

  nlohmann::json psd = nlohmann::json::array();
  for (int k = 0; k < psd_points; ++k) {
    const double s = d_min * std::pow(d_i / d_min, static_cast<double>(k) / (psd_points - 1));
    double pass = fines;
    for (const auto& [d, mass] : by_size) {
      if (d <= s) pass += mass;
    }
    psd.push_back({{"size_m", s}, {"passing", k + 1 == psd_points ? 1.0 : pass / block_mass}});
  }
  double largest = 0.0;
  for (const auto& [d, mass] : by_size) largest = std::max(largest, mass);
  return {{"status", "ok"},
          {"fragments", fragments},
          {"fines_mass_kg", fines},
          {"psd", psd},
          {"n_fragments", fragments.size()},
          {"largest_fragment_fraction", largest / block_mass},
          {"breakage_events", fragments.size() > 1 ? 3 : 0},
          {"stop_reason", "no_further_breakage"},
          {"breakage", {{"d_min_m", d_min}}},
          {"result_format_version", 1},
          {"engine_model_version", "synthetic"}};
}

nlohmann::json unbrokenResult(double d_i, double d_min_fraction, int psd_points) {
  const double d_min = d_min_fraction * d_i;
  const double mass = kDensity * sphereVolume(d_i);
  nlohmann::json psd = nlohmann::json::array();
  for (int k = 0; k < psd_points; ++k) {
    const double s = d_min * std::pow(d_i / d_min, static_cast<double>(k) / (psd_points - 1));
    psd.push_back({{"size_m", s}, {"passing", k + 1 == psd_points ? 1.0 : 0.0}});
  }
  return {{"status", "ok"},
          {"fragments", nlohmann::json::array({{{"volume_m3", sphereVolume(d_i)}, {"mass_kg", mass}, {"diameter_m", d_i}}})},
          {"fines_mass_kg", 0.0},
          {"psd", psd},
          {"n_fragments", 1},
          {"largest_fragment_fraction", 1.0},
          {"breakage_events", 0},
          {"stop_reason", "at_rest"},
          {"breakage", {{"d_min_m", d_min}}},
          {"result_format_version", 1},
          {"engine_model_version", "synthetic"}};
}

nlohmann::json syntheticScene(double d_i, double h, std::uint64_t seed, double d_min_fraction) {
  return {{"materials", {{"rock", rockMaterial()}}},
          {"block", {{"diameter_m", d_i}}},
          {"drop_height_m", h},
          {"gravity_m_s2", 9.81},
          {"breakage",
           {{"d_ref_m", 0.005},
            {"e_min_ref_J_kg", 100},
            {"selection_S_kg_J", 0.002},
            {"t10_max_pct", 47.5},
            {"d_min_m", 0.00025},
            {"d_min_fraction", d_min_fraction}}},
          {"seed", seed}};
}

void createStore(const std::filesystem::path& db) {
  sweep::Store store(db, sweep::Store::Mode::ReadWrite);  // the real schema: the store's own migrations
}

int buildSyntheticStore(const std::filesystem::path& db_path, const std::vector<SyntheticPoint>& points, double d_min_fraction) {
  createStore(db_path);
  SQLite::Database db(db_path.string(), SQLite::OPEN_READWRITE);
  SQLite::Transaction tx(db);
  db.exec("INSERT INTO sweeps(sweep_id, name, spec_json, spec_hash, created_at) VALUES(1,'synthetic','{}','h1','2026-01-01')");
  SQLite::Statement job(db, "INSERT INTO jobs(job_id,scene_json,model_version,seed,state,attempts) VALUES(?,?,?,?,?,1)");
  SQLite::Statement link(db, "INSERT INTO sweep_jobs(sweep_id, job_id, params_json, ordinal) VALUES(1,?,?,?)");
  SQLite::Statement res(db, "INSERT INTO results(job_id, result_json, result_sha256) VALUES(?,?,?)");
  int n = 0;
  for (const auto& p : points) {
    for (int r = 0; r < p.replicates; ++r) {
      const std::uint64_t seed = 1000u * static_cast<std::uint64_t>(n + 1) + static_cast<std::uint64_t>(r);
      const std::string id = "job" + std::to_string(n) + "_" + std::to_string(r);
      job.bind(1, id);
      job.bind(2, syntheticScene(p.block_diameter_m, p.drop_height_m, seed, d_min_fraction).dump());
      job.bind(3, "synthetic");
      job.bind(4, static_cast<std::int64_t>(seed));
      job.bind(5, "done");
      job.exec();
      job.reset();
      link.bind(1, id);
      link.bind(
          2,
          nlohmann::json{{"block.diameter_m", p.block_diameter_m}, {"drop_height_m", p.drop_height_m}, {"replicate", r}}.dump());
      link.bind(3, static_cast<std::int64_t>(n * 100 + r));
      link.exec();
      link.reset();
      res.bind(1, id);
      const std::string text = (r < p.unbroken ? unbrokenResult(p.block_diameter_m, d_min_fraction)
                                               : syntheticResult(p.block_diameter_m, p.drop_height_m, seed, d_min_fraction))
                                   .dump();
      res.bind(2, text);
      res.bind(3, common::sha256Hex(text));
      res.exec();
      res.reset();
    }
    ++n;
  }
  // Jobs the readers must skip: one failed (with a failed result) and one still pending.
  const auto& p0 = points.front();
  db.exec("INSERT INTO jobs(job_id,scene_json,model_version,seed,state,failure_reason) VALUES('failed1','" +
          syntheticScene(p0.block_diameter_m, p0.drop_height_m, 7, d_min_fraction).dump() +
          "','synthetic',7,'failed','diverged')");
  db.exec("INSERT INTO results(job_id, result_json) VALUES('failed1','{\"status\":\"failed\"}')");
  // A job the engine finished with a failed result (state 'done', status "failed").
  db.exec("INSERT INTO jobs(job_id,scene_json,model_version,seed,state) VALUES('donefailed1','" +
          syntheticScene(p0.block_diameter_m, p0.drop_height_m, 9, d_min_fraction).dump() + "','synthetic',9,'done')");
  db.exec("INSERT INTO results(job_id, result_json) VALUES('donefailed1','{\"status\":\"failed\",\"failure\":\"diverged\"}')");
  db.exec("INSERT INTO jobs(job_id,scene_json,model_version,seed,state) VALUES('pending1','" +
          syntheticScene(p0.block_diameter_m, p0.drop_height_m, 8, d_min_fraction).dump() + "','synthetic',8,'pending')");
  tx.commit();
  // Rows inserted by hand have no metrics: opening the store for writing fills them, as the first
  // write to a migrated store does.
  sweep::Store(db_path, sweep::Store::Mode::ReadWrite);
  int done = 0;
  for (const auto& p : points) done += p.replicates;
  return done;
}

std::filesystem::path freshTempDir(const std::string& name) {
  std::string tmpl = (std::filesystem::temp_directory_path() / ("rocksweep-results-" + name + "-XXXXXX")).string();
  if (!mkdtemp(tmpl.data())) throw std::runtime_error("mkdtemp failed");
  return tmpl;
}

results::StoreContents contentsOf(const std::filesystem::path& db, std::optional<std::int64_t> sweep_id) {
  return sweep::readFinishedJobs(db, sweep_id);
}

}  // namespace rocksweep::testing
