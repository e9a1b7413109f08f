#include <rocksweep/results/charts.hpp>
#include <rocksweep/results/interval.hpp>
#include <rocksweep/results/fragment_export.hpp>
#include <rocksweep/results/fragment_fits.hpp>
#include <rocksweep/results/launch_metrics.hpp>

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
  std::vector<FragmentRecord> records;  // launch and shape of each fragment (issue 29)
  nlohmann::json launch;                // results::launchMetrics of the job ({} if it did not break)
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
  j.records = fragmentRecords(r);
  j.launch = launchMetrics(r);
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

// Median (by count) of b/a or c/a over a point's polyhedral fragments; NaN without any.
double shapeMedian(const PointData& p, bool c_axis) {
  std::vector<double> v;
  for (const auto& r : p.reps)
    for (const auto& f : r.records)
      if (f.shape == "polyhedron" && f.a_m > 0.0) v.push_back((c_axis ? f.c_m : f.b_m) / f.a_m);
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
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
  // Launch per replicate (results::launchMetrics, the store's launch columns) over the replicates
  // that broke; shape medians of the polyhedral fragments (issue 29).
  nlohmann::json launch = nlohmann::json::object();
  for (const std::string& key : launchMetricKeys()) {
    std::vector<double> v;
    for (const auto& r : p.reps)
      if (r.launch.contains(key)) v.push_back(r.launch.at(key).get<double>());
    if (!v.empty()) launch[key] = spreadJson(v);
  }
  j["launch"] = std::move(launch);
  const double ba = shapeMedian(p, false), ca = shapeMedian(p, true);
  j["shape"] = {
      {"b_over_a_median", std::isfinite(ba) ? nlohmann::json(ba) : nlohmann::json(nullptr)},
      {"c_over_a_median", std::isfinite(ca) ? nlohmann::json(ca) : nlohmann::json(nullptr)},
      {"dimensions", "principal dimensions a >= b >= c of the equivalent box (inertia tensor), polyhedral fragments only"}};
  return j;
}

// The columns fragments.csv appends after below_size_m (format 2, issue 29): empty where the
// result has no such key (a job without a breakage event, an older engine).
const std::vector<std::string>& launchShapeColumns() {
  static const std::vector<std::string> c = {"generation",
                                             "shape",
                                             "a_m",
                                             "b_m",
                                             "c_m",
                                             "b_over_a",
                                             "c_over_a",
                                             "launch_vx_m_s",
                                             "launch_vy_m_s",
                                             "launch_vz_m_s",
                                             "launch_speed_m_s",
                                             "launch_speed_ratio",
                                             "launch_angle_from_normal_deg",
                                             "launch_azimuth_deg",
                                             "launch_free",
                                             "first_impact"};
  return c;
}

std::vector<std::string> launchShapeCells(const FragmentRecord* f) {
  const auto num = [](double v) { return std::isfinite(v) ? formatNumber(v) : std::string(); };
  if (!f) return std::vector<std::string>(launchShapeColumns().size());
  const bool poly = f->shape == "polyhedron", l = f->has_launch;
  return {f->generation >= 0 ? std::to_string(f->generation) : "",
          f->shape,
          poly ? num(f->a_m) : "",
          poly ? num(f->b_m) : "",
          poly ? num(f->c_m) : "",
          poly && f->a_m > 0.0 ? num(f->b_m / f->a_m) : "",
          poly && f->a_m > 0.0 ? num(f->c_m / f->a_m) : "",
          l ? num(f->vx_m_s) : "",
          l ? num(f->vy_m_s) : "",
          l ? num(f->vz_m_s) : "",
          l ? num(f->speed_m_s) : "",
          l ? num(f->speed_ratio) : "",
          l ? num(f->angle_deg) : "",
          l ? num(f->azimuth_deg) : "",
          l ? (f->free ? "1" : "0") : "",
          l ? (f->first_impact ? "1" : "0") : ""};
}

std::string fragmentsCsv(const PointData& p) {
  std::vector<std::string> head = {"replicate", "seed_hex", "job_id",     "kind",
                                   "volume_m3", "mass_kg",  "diameter_m", "below_size_m"};
  head.insert(head.end(), launchShapeColumns().begin(), launchShapeColumns().end());
  std::string s = csvLine(head);
  for (const auto& r : p.reps) {
    for (std::size_t k = 0; k < r.volumes_m3.size(); ++k) {
      std::vector<std::string> row = {r.replicate,
                                      r.seed_hex,
                                      r.job_id,
                                      "fragment",
                                      formatNumber(r.volumes_m3[k]),
                                      formatNumber(r.masses_kg[k]),
                                      formatNumber(r.diameters_m[k]),
                                      ""};
      const auto more = launchShapeCells(k < r.records.size() ? &r.records[k] : nullptr);
      row.insert(row.end(), more.begin(), more.end());
      s += csvLine(row);
    }
    // Fines: the mass the engine booked below d_min, one row, its volume at the rock's density.
    std::vector<std::string> fines = {r.replicate,
                                      r.seed_hex,
                                      r.job_id,
                                      "fines",
                                      formatNumber(r.density_kg_m3 > 0.0 ? r.fines_kg / r.density_kg_m3 : 0.0),
                                      formatNumber(r.fines_kg),
                                      "",
                                      formatNumber(r.d_min_m)};
    fines.resize(fines.size() + launchShapeColumns().size());
    s += csvLine(fines);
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

// Pooled distributions of one point's fragments (issue 29): launch speed ratio, angle from the
// normal and azimuth of the fragments with launch keys, b/a and c/a of the polyhedral ones, as
// count and mass fractions per bin.
std::string launchShapeCsv(const PointData& p) {
  struct Quantity {
    std::string name, unit;
    double lo, per_unit;  // bins of width 1 / per_unit from lo (edges lo + k / per_unit: 0.3, not 3 x 0.1)
    int bins;
    double (*value)(const FragmentRecord&);
    bool (*has)(const FragmentRecord&);
  };
  double top_ratio = 0.0;
  for (const auto& r : p.reps)
    for (const auto& f : r.records)
      if (f.has_launch && std::isfinite(f.speed_ratio)) top_ratio = std::max(top_ratio, f.speed_ratio);
  const auto launch = [](const FragmentRecord& f) { return f.has_launch; };
  const auto poly = [](const FragmentRecord& f) { return f.shape == "polyhedron" && f.a_m > 0.0; };
  const std::vector<Quantity> qs = {
      {"launch_speed_ratio", "1", 0.0, 10.0, std::max(1, static_cast<int>(std::ceil(top_ratio * 10.0 + 1e-9))),
       [](const FragmentRecord& f) { return f.speed_ratio; }, launch},
      {"launch_angle_from_normal_deg", "degree", 0.0, 0.1, 18, [](const FragmentRecord& f) { return f.angle_deg; }, launch},
      {"launch_azimuth_deg", "degree", -180.0, 1.0 / 30.0, 12, [](const FragmentRecord& f) { return f.azimuth_deg; }, launch},
      {"b_over_a", "1", 0.0, 10.0, 10, [](const FragmentRecord& f) { return f.b_m / f.a_m; }, poly},
      {"c_over_a", "1", 0.0, 10.0, 10, [](const FragmentRecord& f) { return f.c_m / f.a_m; }, poly}};
  std::string s = csvLine({"quantity", "unit", "bin_lower", "bin_upper", "count", "count_fraction", "mass_fraction"});
  for (const Quantity& q : qs) {
    std::vector<double> count(static_cast<std::size_t>(q.bins), 0.0), mass(count.size(), 0.0);
    double n = 0.0, m = 0.0;
    for (const auto& r : p.reps)
      for (const auto& f : r.records) {
        if (!q.has(f)) continue;
        const double v = q.value(f);
        if (!std::isfinite(v)) continue;
        const auto k = static_cast<std::size_t>(std::clamp(static_cast<int>(std::floor((v - q.lo) * q.per_unit)), 0, q.bins - 1));
        count[k] += 1.0, mass[k] += f.mass_kg, n += 1.0, m += f.mass_kg;
      }
    if (n == 0.0) continue;
    for (std::size_t k = 0; k < count.size(); ++k)
      s += csvLine({q.name, q.unit, formatNumber(q.lo + static_cast<double>(k) / q.per_unit),
                    formatNumber(q.lo + static_cast<double>(k + 1) / q.per_unit), formatNumber(count[k]),
                    formatNumber(count[k] / n), formatNumber(mass[k] / m)});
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
  points["launch_speed_ratio_mean"] = "1", points["launch_cone_half_angle_90_deg_mean"] = "degree";
  points["max_fragment_speed_m_s_max"] = "m/s", points["b_over_a_median"] = "1", points["c_over_a_median"] = "1";
  nlohmann::json fragments = {{"replicate", "1"},  {"seed_hex", ""},  {"job_id", ""},      {"kind", ""},
                              {"volume_m3", "m3"}, {"mass_kg", "kg"}, {"diameter_m", "m"}, {"below_size_m", "m"}};
  for (const std::string& c : launchShapeColumns())
    fragments[c] = c == "shape"          ? ""
                   : c.ends_with("_deg") ? "degree"
                   : c.ends_with("_m_s") ? "m/s"
                   : c.ends_with("_m")   ? "m"
                                         : "1";
  return {{"points.csv", points},
          {"fragments.csv", fragments},
          {"launch_shape.csv",
           {{"quantity", ""},
            {"unit", ""},
            {"bin_lower", "the row's unit"},
            {"bin_upper", "the row's unit"},
            {"count", "1"},
            {"count_fraction", "1"},
            {"mass_fraction", "1"}}},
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
  std::string index = csvLine({"folder",
                               "block_diameter_m",
                               "drop_height_m",
                               "froude",
                               "n_replicates",
                               "n_fragments_mean",
                               "fines_fraction_mean",
                               "power_law_coefficient",
                               "power_law_exponent",
                               "power_law_exponent_stddev",
                               "power_law_r_squared",
                               "rosin_rammler_size_m",
                               "rosin_rammler_size_stddev_m",
                               "rosin_rammler_uniformity",
                               "rosin_rammler_uniformity_stddev",
                               "rosin_rammler_r_squared",
                               "launch_speed_ratio_mean",
                               "launch_cone_half_angle_90_deg_mean",
                               "max_fragment_speed_m_s_max",
                               "b_over_a_median",
                               "c_over_a_median"});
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
                                                          {"launch_shape.csv", launchShapeCsv(p)},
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
    auto launchStat = [](const nlohmann::json& fit, const char* key, const char* stat) {
      return fit["launch"].contains(key) ? optNumber(fit["launch"][key][stat]) : std::string();
    };
    auto pooled = [](const nlohmann::json& fit, const char* key) {
      return fit["pooled"].is_object() ? optNumber(fit["pooled"][key]) : std::string();
    };
    index += csvLine({folder,
                      formatNumber(d),
                      formatNumber(p.group->drop_height_m),
                      formatNumber(p.group->froude),
                      std::to_string(p.reps.size()),
                      formatNumber(p.group->n_fragments.mean),
                      formatNumber(Spread::of(fines).mean),
                      pooled(pl, "coefficient"),
                      pooled(pl, "exponent"),
                      rep(pl, "exponent", "stddev"),
                      pooled(pl, "r_squared"),
                      pooled(rr, "size_m"),
                      rep(rr, "size_m", "stddev"),
                      pooled(rr, "uniformity"),
                      rep(rr, "uniformity", "stddev"),
                      pooled(rr, "r_squared"),
                      launchStat(fits, "launch_speed_ratio_mean", "mean"),
                      launchStat(fits, "launch_cone_half_angle_90_deg", "mean"),
                      launchStat(fits, "max_fragment_speed_m_s", "max"),
                      optNumber(fits["shape"]["b_over_a_median"]),
                      optNumber(fits["shape"]["c_over_a_median"])});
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
