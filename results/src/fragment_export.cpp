#include <rocksweep/results/charts.hpp>
#include <rocksweep/results/interval.hpp>
#include <rocksweep/results/fragment_export.hpp>
#include <rocksweep/results/fragment_fits.hpp>

#include <rocksweep/common/input_error.hpp>
#include <rocksweep/common/scene_facts.hpp>

#include "csv_format.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <cstdio>
#include <fstream>
#include <map>
#include <numbers>
#include <set>
#include <stdexcept>

namespace rocksweep::results {
namespace {

using detail::csvLine;
using detail::formatNumber;

// One replicate's fragments as the engine stored them (largest first).
struct JobFragments {
  std::string job_id, seed_hex, replicate;
  std::vector<double> volumes_m3, masses_kg, diameters_m;
  double fines_kg = 0.0;
  double d_min_m = 0.0;
  double block_mass_kg = 0.0;
  double density_kg_m3 = 0.0;  // of the block's rock: mass / volume of its fragments
  FragmentFits fits;
};

std::string hexSeed(std::uint64_t seed) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "0x%014llx", static_cast<unsigned long long>(seed));
  return buf;
}

JobFragments fragmentsOf(const JobRecord& rec, const JobMetrics& m) {
  JobFragments j;
  j.job_id = rec.job_id;
  j.seed_hex = hexSeed(rec.seed);
  j.replicate = m.replicate ? std::to_string(*m.replicate) : "";
  const nlohmann::json& r = rec.result;
  double volume_sum = 0.0;
  if (r.contains("fragments") && r.at("fragments").is_array()) {
    for (const auto& f : r.at("fragments")) {
      const double v = f.value("volume_m3", 0.0);
      j.volumes_m3.push_back(v);
      j.masses_kg.push_back(f.value("mass_kg", 0.0));
      j.diameters_m.push_back(f.contains("diameter_m") ? f.at("diameter_m").get<double>() : common::equivalentDiameter_m(v));
      volume_sum += v;
    }
  }
  j.fines_kg = r.value("fines_mass_kg", 0.0);
  j.d_min_m = m.d_min_m;
  double mass_sum = 0.0;
  for (const double x : j.masses_kg) mass_sum += x;
  j.block_mass_kg = mass_sum + j.fines_kg;
  j.density_kg_m3 = volume_sum > 0.0 ? mass_sum / volume_sum : 0.0;
  j.fits = m.fits;
  return j;
}

std::string pointFolder(double d, double h) { return "d" + formatNumber(d) + "m_H" + formatNumber(h) + "m"; }

void writeText(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  out.close();
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

// Mean, sample sd, min, max and the 95 % interval of the mean of the values that exist.
nlohmann::json spreadJson(const std::vector<double>& values) {
  if (values.empty()) return nullptr;
  const Spread s = Spread::of(values);
  nlohmann::json j = {{"mean", s.mean}, {"stddev", s.stddev}, {"min", s.min}, {"max", s.max}, {"n", values.size()}};
  if (const auto iv = meanInterval(s.mean, s.stddev, values.size())) j["interval_95"] = {iv->low, iv->high};
  return j;
}

struct PointData {
  const GroupSummary* group = nullptr;
  std::vector<JobFragments> reps;
  FragmentFits pooled;  // fitted to all replicates' fragments together (coefficient per replicate)
};

std::vector<PointData> collect(const StoreContents& contents, StoreAnalysis& a) {
  a = analyseStore(contents, UltimateCurve{});
  std::map<std::string, const JobRecord*> by_id;
  for (const auto& rec : contents.jobs) by_id[rec.job_id] = &rec;
  std::vector<PointData> points;
  for (const auto& g : a.groups) {
    PointData p;
    p.group = &g;
    std::vector<double> v, m, d;
    double fines = 0.0, d_min = 0.0;
    for (const std::size_t i : g.members) {
      p.reps.push_back(fragmentsOf(*by_id.at(a.jobs[i].job_id), a.jobs[i]));
      const auto& r = p.reps.back();
      v.insert(v.end(), r.volumes_m3.begin(), r.volumes_m3.end());
      m.insert(m.end(), r.masses_kg.begin(), r.masses_kg.end());
      d.insert(d.end(), r.diameters_m.begin(), r.diameters_m.end());
      fines += r.fines_kg;
      d_min = std::max(d_min, r.d_min_m);
    }
    p.pooled = fitFragments(v, d, m, fines, d_min);
    // N of the pooled list counts every replicate's fragments: per replicate, divide by n.
    p.pooled.number_volume.coefficient /= static_cast<double>(p.reps.size());
    points.push_back(std::move(p));
  }
  return points;
}

nlohmann::json fitsJson(const PointData& p) {
  std::vector<double> b, a, plr2, rs, ru, rr2;
  for (const auto& r : p.reps) {
    if (r.fits.number_volume.ok) {
      b.push_back(r.fits.number_volume.exponent);
      a.push_back(r.fits.number_volume.coefficient);
      plr2.push_back(r.fits.number_volume.r_squared);
    }
    if (r.fits.mass.ok) {
      rs.push_back(r.fits.mass.size_m);
      ru.push_back(r.fits.mass.uniformity);
      rr2.push_back(r.fits.mass.r_squared);
    }
  }
  const auto& pl = p.pooled.number_volume;
  const auto& rr = p.pooled.mass;
  nlohmann::json j = {
      {"block_diameter_m", p.group->block_diameter_m},
      {"drop_height_m", p.group->drop_height_m},
      {"froude", p.group->froude},
      {"n_replicates", p.reps.size()},
      {"folder", pointFolder(p.group->block_diameter_m, p.group->drop_height_m)},
      {"power_law",
       {{"form", "N(>=V) = coefficient * (V / 1 m3)^(-exponent), N per replicate"},
        {"units", {{"coefficient", "1"}, {"exponent", "1"}, {"volume_min_m3", "m3"}, {"volume_max_m3", "m3"}}},
        {"pooled", pl.ok ? nlohmann::json{{"coefficient", pl.coefficient},
                                          {"exponent", pl.exponent},
                                          {"r_squared", pl.r_squared},
                                          {"n_points", pl.n_points},
                                          {"volume_min_m3", pl.volume_min_m3},
                                          {"volume_max_m3", pl.volume_max_m3}}
                         : nlohmann::json(nullptr)},
        {"replicates", {{"exponent", spreadJson(b)}, {"coefficient", spreadJson(a)}, {"r_squared", spreadJson(plr2)}}}}},
      {"rosin_rammler",
       {{"form", "F(d) = 1 - exp(-(d / size_m)^uniformity), F the mass fraction passing (fines included)"},
        {"units", {{"size_m", "m"}, {"uniformity", "1"}}},
        {"pooled", rr.ok ? nlohmann::json{{"size_m", rr.size_m},
                                          {"uniformity", rr.uniformity},
                                          {"r_squared", rr.r_squared},
                                          {"n_points", rr.n_points}}
                         : nlohmann::json(nullptr)},
        {"replicates", {{"size_m", spreadJson(rs)}, {"uniformity", spreadJson(ru)}, {"r_squared", spreadJson(rr2)}}}}}};
  return j;
}

std::string fragmentsCsv(const PointData& p) {
  std::string s = csvLine({"replicate", "seed_hex", "job_id", "kind", "volume_m3", "mass_kg", "diameter_m", "below_size_m"});
  for (const auto& r : p.reps) {
    for (std::size_t k = 0; k < r.volumes_m3.size(); ++k)
      s += csvLine({r.replicate, r.seed_hex, r.job_id, "fragment", formatNumber(r.volumes_m3[k]), formatNumber(r.masses_kg[k]),
                    formatNumber(r.diameters_m[k]), ""});
    // Fines: the mass the engine booked below d_min, one row, its volume at the rock's density.
    s += csvLine({r.replicate, r.seed_hex, r.job_id, "fines",
                  formatNumber(r.density_kg_m3 > 0.0 ? r.fines_kg / r.density_kg_m3 : 0.0), formatNumber(r.fines_kg), "",
                  formatNumber(r.d_min_m)});
  }
  return s;
}

// The RBSD as a cumulative number–volume table: at each fragment volume V of the pooled list
// (largest first), the number of fragments of volume >= V per replicate (mean, min, max) and the
// pooled power law's value.
std::string numberVolumeCsv(const PointData& p, double block_volume_m3) {
  std::vector<double> pooled;
  for (const auto& r : p.reps) pooled.insert(pooled.end(), r.volumes_m3.begin(), r.volumes_m3.end());
  std::sort(pooled.begin(), pooled.end(), std::greater<>());
  pooled.erase(std::unique(pooled.begin(), pooled.end()), pooled.end());
  std::string s = csvLine(
      {"volume_m3", "volume_fraction_of_block", "n_at_least_mean", "n_at_least_min", "n_at_least_max", "n_at_least_power_law"});
  const auto& pl = p.pooled.number_volume;
  for (const double v : pooled) {
    std::vector<double> counts;
    for (const auto& r : p.reps)
      counts.push_back(
          static_cast<double>(std::count_if(r.volumes_m3.begin(), r.volumes_m3.end(), [&](double x) { return x >= v; })));
    const Spread c = Spread::of(counts);
    s += csvLine({formatNumber(v), formatNumber(block_volume_m3 > 0.0 ? v / block_volume_m3 : 0.0), formatNumber(c.mean),
                  formatNumber(c.min), formatNumber(c.max),
                  pl.ok ? formatNumber(pl.coefficient * std::pow(v, -pl.exponent)) : ""});
  }
  return s;
}

// Decade volume classes [10^k, 10^(k+1)) m^3 spanning the fragments, and the fines as class 0.
std::string volumeClassesCsv(const PointData& p) {
  double v_lo = 0.0, v_hi = 0.0;
  for (const auto& r : p.reps)
    for (const double v : r.volumes_m3) {
      if (!(v > 0.0)) continue;
      v_lo = v_lo == 0.0 ? v : std::min(v_lo, v);
      v_hi = std::max(v_hi, v);
    }
  std::string s = csvLine({"class", "volume_lower_m3", "volume_upper_m3", "count_mean", "count_min", "count_max",
                           "mass_fraction_mean", "mass_fraction_min", "mass_fraction_max"});
  auto row = [&](const std::string& name, const std::string& lo, const std::string& hi, const auto& in_class, bool fines) {
    std::vector<double> counts, fractions;
    for (const auto& r : p.reps) {
      double n = 0.0, mass = fines ? r.fines_kg : 0.0;
      if (!fines)
        for (std::size_t k = 0; k < r.volumes_m3.size(); ++k)
          if (in_class(r.volumes_m3[k])) {
            n += 1.0;
            mass += r.masses_kg[k];
          }
      counts.push_back(n);
      fractions.push_back(r.block_mass_kg > 0.0 ? mass / r.block_mass_kg : 0.0);
    }
    const Spread c = Spread::of(counts), f = Spread::of(fractions);
    s += csvLine({name, lo, hi, fines ? "" : formatNumber(c.mean), fines ? "" : formatNumber(c.min),
                  fines ? "" : formatNumber(c.max), formatNumber(f.mean), formatNumber(f.min), formatNumber(f.max)});
  };
  double d_min = 0.0;
  for (const auto& r : p.reps) d_min = std::max(d_min, r.d_min_m);
  row(
      "fines", "0", formatNumber(std::numbers::pi * d_min * d_min * d_min / 6.0), [](double) { return false; }, true);
  if (v_hi > 0.0) {
    for (int k = static_cast<int>(std::floor(std::log10(v_lo))); k <= static_cast<int>(std::floor(std::log10(v_hi))); ++k) {
      const double lo = std::pow(10.0, k), hi = std::pow(10.0, k + 1);
      row(
          "1e" + std::to_string(k) + "-1e" + std::to_string(k + 1), formatNumber(lo), formatNumber(hi),
          [&](double v) { return v >= lo && v < hi; }, false);
    }
  }
  return s;
}

nlohmann::json units() {
  nlohmann::json points = {{"folder", ""},
                           {"block_diameter_m", "m"},
                           {"drop_height_m", "m"},
                           {"rosin_rammler_size_m", "m"},
                           {"rosin_rammler_size_stddev_m", "m"}};
  for (const char* k : {"froude", "n_replicates", "n_fragments_mean", "fines_fraction_mean", "power_law_coefficient",
                        "power_law_exponent", "power_law_exponent_stddev", "power_law_r_squared", "rosin_rammler_uniformity",
                        "rosin_rammler_uniformity_stddev", "rosin_rammler_r_squared"})
    points[k] = "1";
  return {{"points.csv", points},
          {"fragments.csv",
           {{"replicate", "1"},
            {"seed_hex", ""},
            {"job_id", ""},
            {"kind", ""},
            {"volume_m3", "m3"},
            {"mass_kg", "kg"},
            {"diameter_m", "m"},
            {"below_size_m", "m"}}},
          {"number_volume.csv",
           {{"volume_m3", "m3"},
            {"volume_fraction_of_block", "1"},
            {"n_at_least_mean", "1"},
            {"n_at_least_min", "1"},
            {"n_at_least_max", "1"},
            {"n_at_least_power_law", "1"}}},
          {"volume_classes.csv",
           {{"class", ""},
            {"volume_lower_m3", "m3"},
            {"volume_upper_m3", "m3"},
            {"count_mean", "1"},
            {"count_min", "1"},
            {"count_max", "1"},
            {"mass_fraction_mean", "1"},
            {"mass_fraction_min", "1"},
            {"mass_fraction_max", "1"}}}};
}

std::string optNumber(const nlohmann::json& j) { return j.is_number() ? formatNumber(j.get<double>()) : ""; }

}  // namespace

nlohmann::json fragmentFitsJson(const StoreContents& contents) {
  StoreAnalysis a;
  const auto points = collect(contents, a);
  nlohmann::json out = nlohmann::json::array();
  for (const auto& p : points) out.push_back(fitsJson(p));
  return out;
}

FragmentExportReport writeFragmentExport(const StoreContents& contents, const std::filesystem::path& out_dir) {
  StoreAnalysis a;
  const auto points = collect(contents, a);
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec) throw common::InputError("--fragments", "cannot create '" + out_dir.string() + "': " + ec.message());
  FragmentExportReport report;
  report.n_points = points.size();
  report.n_jobs = a.jobs.size();
  nlohmann::json all = nlohmann::json::array();
  std::string index = csvLine({"folder", "block_diameter_m", "drop_height_m", "froude", "n_replicates", "n_fragments_mean",
                               "fines_fraction_mean", "power_law_coefficient", "power_law_exponent", "power_law_exponent_stddev",
                               "power_law_r_squared", "rosin_rammler_size_m", "rosin_rammler_size_stddev_m",
                               "rosin_rammler_uniformity", "rosin_rammler_uniformity_stddev", "rosin_rammler_r_squared"});
  for (const auto& p : points) {
    const std::string folder = pointFolder(p.group->block_diameter_m, p.group->drop_height_m);
    std::filesystem::create_directories(out_dir / folder, ec);
    if (ec) throw std::runtime_error("cannot create " + (out_dir / folder).string() + ": " + ec.message());
    const double d = p.group->block_diameter_m;
    const double block_volume_m3 = std::numbers::pi * d * d * d / 6.0;
    const nlohmann::json fits = fitsJson(p);
    all.push_back(fits);
    for (const auto& [name, text] :
         std::vector<std::pair<std::string, std::string>>{{"fragments.csv", fragmentsCsv(p)},
                                                          {"number_volume.csv", numberVolumeCsv(p, block_volume_m3)},
                                                          {"volume_classes.csv", volumeClassesCsv(p)},
                                                          {"fit.json", fits.dump(2) + "\n"}}) {
      writeText(out_dir / folder / name, text);
      report.files.push_back(std::filesystem::path(folder) / name);
    }
    std::vector<double> fines;
    for (const auto& r : p.reps) fines.push_back(r.block_mass_kg > 0.0 ? r.fines_kg / r.block_mass_kg : 0.0);
    const auto& pl = fits["power_law"];
    const auto& rr = fits["rosin_rammler"];
    auto rep = [](const nlohmann::json& fit, const char* key, const char* stat) {
      const auto& s = fit["replicates"][key];
      return s.is_object() ? optNumber(s[stat]) : std::string();
    };
    auto pooled = [](const nlohmann::json& fit, const char* key) {
      return fit["pooled"].is_object() ? optNumber(fit["pooled"][key]) : std::string();
    };
    index += csvLine({folder, formatNumber(d), formatNumber(p.group->drop_height_m), formatNumber(p.group->froude),
                      std::to_string(p.reps.size()), formatNumber(p.group->n_fragments.mean),
                      formatNumber(Spread::of(fines).mean), pooled(pl, "coefficient"), pooled(pl, "exponent"),
                      rep(pl, "exponent", "stddev"), pooled(pl, "r_squared"), pooled(rr, "size_m"), rep(rr, "size_m", "stddev"),
                      pooled(rr, "uniformity"), rep(rr, "uniformity", "stddev"), pooled(rr, "r_squared")});
  }
  writeText(out_dir / "points.csv", index);
  report.files.emplace_back("points.csv");
  std::set<std::string> versions;
  for (const auto& j : a.jobs) versions.insert(j.model_version);
  const nlohmann::json meta = {
      {"format_version", kFragmentsFormatVersion},
      {"store", std::filesystem::absolute(contents.store).string()},
      {"model_versions", versions},
      {"n_jobs", a.jobs.size()},
      {"n_points", points.size()},
      {"size", "equivalent-sphere diameter d = (6V/pi)^(1/3)"},
      {"fines", "mass below d_min (the engine's minimum fragment size): one row per replicate in fragments.csv, class 'fines'"},
      {"csv_units", units()},
      {"points", all}};
  writeText(out_dir / "fragments.json", meta.dump(2) + "\n");
  report.files.emplace_back("fragments.json");
  return report;
}

}  // namespace rocksweep::results
