#include <rocksweep/results/trajectory_export.hpp>

#include <rocksweep/results/charts.hpp>
#include <rocksweep/results/design_fit.hpp>
#include <rocksweep/results/fragment_fits.hpp>
#include <rocksweep/results/interval.hpp>
#include <rocksweep/results/launch_metrics.hpp>

#include <rocksweep/common/input_error.hpp>
#include <rocksweep/common/scene_facts.hpp>

#include "csv_format.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <numbers>
#include <optional>
#include <set>
#include <stdexcept>

namespace rocksweep::results {
namespace {

using detail::csvLine;
using detail::formatNumber;

// One job as the laws see it.
struct JobLaw {
  double d_m = 0.0, h_m = 0.0, specific_J_kg = 0.0, normal_J = 0.0, block_volume_m3 = 0.0;
  bool fragmented = false;
  double survival = 1.0;  // largest piece / block
  double n_fragments = 0.0;
  std::optional<double> exponent;  // number-volume power law
  double new_area_m2 = 0.0, area_ratio = 0.0;
  std::optional<double> cone_half_deg, speed_ratio;
  double d_min_m = 0.0;
  std::vector<FragmentRecord> fragments;
};

// RockGIS's surface of a piece of volume V: the equivalent cube's, 6 V^(2/3).
double cubeArea(double volume_m3) { return 6.0 * std::cbrt(volume_m3 * volume_m3); }

JobLaw lawOf(const JobRecord& rec, const JobMetrics& m, double share) {
  JobLaw j;
  const nlohmann::json& r = rec.result;
  j.d_m = m.block_diameter_m;
  j.h_m = m.drop_height_m;
  j.specific_J_kg = specificImpactEnergy(m.drop_height_m);
  const nlohmann::json rf = r.value("rockfall", nlohmann::json::object());
  j.block_volume_m3 = rf.value("block_volume_m3", std::numbers::pi * j.d_m * j.d_m * j.d_m / 6.0);
  j.fragments = fragmentRecords(r);
  double mass = r.value("fines_mass_kg", 0.0);
  for (const auto& f : j.fragments) mass += f.mass_kg;
  const double block_mass = rf.value("block_mass_kg", mass);
  const double speed = rf.value("impact_speed_m_s", std::sqrt(2.0 * kStandardGravity * j.h_m));
  // A result without the angle is older than the key: its impacts were vertical.
  const double angle_deg = rf.contains("impact_angle_deg") ? rf.at("impact_angle_deg").get<double>() : 0.0;
  const double normal = speed * std::cos(angle_deg * std::numbers::pi / 180.0);
  j.normal_J = 0.5 * block_mass * normal * normal;
  j.fragmented = isFragmented(m, share);
  j.survival = m.largest_fragment_fraction;
  j.n_fragments = static_cast<double>(m.n_fragments);
  if (m.fits.number_volume.ok) j.exponent = m.fits.number_volume.exponent;
  double area = 0.0;
  for (const auto& f : j.fragments) area += cubeArea(f.volume_m3);
  j.new_area_m2 = std::max(0.0, area - cubeArea(j.block_volume_m3));
  j.area_ratio = j.new_area_m2 / (j.new_area_m2 + cubeArea(j.block_volume_m3));
  const nlohmann::json lm = launchMetrics(r);
  if (lm.contains("launch_cone_half_angle_90_deg")) j.cone_half_deg = lm.at("launch_cone_half_angle_90_deg").get<double>();
  if (lm.contains("launch_speed_ratio_mean")) j.speed_ratio = lm.at("launch_speed_ratio_mean").get<double>();
  j.d_min_m = m.d_min_m;
  return j;
}

nlohmann::json rangeJson(double lo, double hi, const std::string& unit) { return {{"min", lo}, {"max", hi}, {"unit", unit}}; }

// A parameter with its interval: {value, interval_95, unit}.
nlohmann::json param(double v, double lo, double hi, const std::string& unit) {
  return {{"value", v}, {"interval_95", {lo, hi}}, {"unit", unit}};
}

// y = intercept + slope x by least squares, with intervals; `how` names the law for a refusal.
nlohmann::json linearLaw(const std::vector<double>& x, const std::vector<double>& y, const std::string& form,
                         const std::string& intercept_name, const std::string& slope_name, const std::string& x_unit) {
  try {
    const LineFitIntervals f = fitLineWithIntervals(x, y);
    return {{"form", form},
            {intercept_name, param(f.line.intercept, f.intercept_low, f.intercept_high, "1")},
            {slope_name, param(f.line.slope, f.slope_low, f.slope_high, "1")},
            {"r_squared", f.line.r_squared},
            {"n_jobs", f.n},
            {"range", rangeJson(f.x_min, f.x_max, x_unit)}};
  } catch (const std::invalid_argument& e) {
    return {{"form", form}, {"error", std::string("not fitted: ") + e.what()}, {"n_jobs", x.size()}};
  }
}

// y = coefficient (x / 1 unit)^exponent, fitted as ln y = ln c + e ln x; the coefficient's interval
// is exp of ln c's.
nlohmann::json powerLaw(const std::vector<double>& x, const std::vector<double>& y, const std::string& form,
                        const std::string& coefficient_name, const std::string& exponent_name, const std::string& x_unit,
                        const std::string& coefficient_unit) {
  std::vector<double> lx, ly;
  for (std::size_t i = 0; i < x.size(); ++i)
    if (x[i] > 0.0 && y[i] > 0.0) lx.push_back(std::log(x[i])), ly.push_back(std::log(y[i]));
  try {
    const LineFitIntervals f = fitLineWithIntervals(lx, ly);
    return {{"form", form},
            {coefficient_name,
             param(std::exp(f.line.intercept), std::exp(f.intercept_low), std::exp(f.intercept_high), coefficient_unit)},
            {exponent_name, param(f.line.slope, f.slope_low, f.slope_high, "1")},
            {"r_squared_log", f.line.r_squared},
            {"n_jobs", f.n},
            {"range", rangeJson(std::exp(f.x_min), std::exp(f.x_max), x_unit)}};
  } catch (const std::invalid_argument& e) {
    return {{"form", form}, {"error", std::string("not fitted: ") + e.what()}, {"n_jobs", lx.size()}};
  }
}

nlohmann::json meanLaw(const std::vector<double>& v, const std::string& unit, double lo, double hi) {
  if (v.empty()) return {{"error", "no job has it"}, {"n_jobs", 0}};
  const Spread s = Spread::of(v);
  const Interval iv = meanTInterval(v, 0.95, lo, hi);
  return {{"value", s.mean},    {"interval_95", {iv.low, iv.high}},      {"stddev", s.stddev}, {"unit", unit},
          {"n_jobs", v.size()}, {"range", rangeJson(s.min, s.max, unit)}};
}

// The 1-2-5 mass classes [lower, upper) kg that span the masses.
std::vector<double> massClassBounds(double lo, double hi) {
  std::vector<double> b;
  const int k0 = static_cast<int>(std::floor(std::log10(lo))) - 1, k1 = static_cast<int>(std::floor(std::log10(hi))) + 1;
  for (int k = k0; k <= k1; ++k)
    for (const double step : {1.0, 2.0, 5.0}) {
      const double v = step * std::pow(10.0, k);
      if (b.empty() || v > b.back()) b.push_back(v);
    }
  // Keep the classes that hold something, plus their bounds.
  std::vector<double> out;
  for (std::size_t i = 0; i + 1 < b.size(); ++i)
    if (b[i + 1] > lo && b[i] <= hi) {
      if (out.empty()) out.push_back(b[i]);
      out.push_back(b[i + 1]);
    }
  return out;
}

struct PointTables {
  std::string seeder, blocks;
};

// RocFall seeder rows and Rockyfor3D block rows of one point, from its fragmented replicates.
void pointTables(const GroupSummary& g, const std::vector<JobLaw>& laws, PointTables& out) {
  std::vector<const FragmentRecord*> pool;
  std::size_t reps = 0;
  for (const auto& j : laws) {
    if (!j.fragmented) continue;
    ++reps;
    for (const auto& f : j.fragments) pool.push_back(&f);
  }
  if (pool.empty()) return;
  double lo = pool.front()->mass_kg, hi = lo, total_mass = 0.0;
  for (const auto* f : pool) lo = std::min(lo, f->mass_kg), hi = std::max(hi, f->mass_kg), total_mass += f->mass_kg;
  const std::vector<double> b = massClassBounds(lo, hi);
  const std::string point = "d" + formatNumber(g.block_diameter_m) + "m_H" + formatNumber(g.drop_height_m) + "m";
  for (std::size_t c = 0; c + 1 < b.size(); ++c) {
    double n = 0.0, mass = 0.0, vol = 0.0, d1 = 0.0, d2 = 0.0, d3 = 0.0;
    std::set<std::string> shapes;
    for (const auto* f : pool) {
      if (!(f->mass_kg >= b[c] && f->mass_kg < b[c + 1]) && !(c + 2 == b.size() && f->mass_kg == b[c + 1])) continue;
      n += 1.0, mass += f->mass_kg, vol += f->mass_kg * f->volume_m3;
      const bool poly = f->shape == "polyhedron";
      shapes.insert(poly ? "polyhedron" : "sphere");
      d1 += f->mass_kg * (poly ? f->a_m : f->diameter_m);
      d2 += f->mass_kg * (poly ? f->b_m : f->diameter_m);
      d3 += f->mass_kg * (poly ? f->c_m : f->diameter_m);
    }
    if (n == 0.0) continue;
    const std::string shape = shapes.size() == 1 ? *shapes.begin() : "mixed";
    const auto prob = formatNumber(n / static_cast<double>(pool.size()));
    out.seeder += csvLine({point, formatNumber(g.block_diameter_m), formatNumber(g.drop_height_m), formatNumber(g.incidence),
                           std::to_string(reps), formatNumber(b[c]), formatNumber(b[c + 1]), formatNumber(mass / n), prob,
                           formatNumber(mass / total_mass), formatNumber(n / static_cast<double>(reps))});
    out.blocks += csvLine({point, formatNumber(g.block_diameter_m), formatNumber(g.drop_height_m), formatNumber(b[c]),
                           formatNumber(b[c + 1]), formatNumber(vol / mass), formatNumber(d1 / mass), formatNumber(d2 / mass),
                           formatNumber(d3 / mass), shape, prob});
  }
}

// One row of trajectory_parameters.csv from a law's parameter (or an empty value when not fitted).
std::string parameterRow(const std::string& code, const std::string& name, const nlohmann::json& p, const nlohmann::json& law,
                         const std::string& meaning) {
  const auto num = [](const nlohmann::json& j) { return j.is_number() ? formatNumber(j.get<double>()) : std::string(); };
  const bool ok = p.is_object() && p.contains("value");
  const nlohmann::json range = law.value("range", nlohmann::json::object());
  return csvLine({code, name, ok ? num(p.at("value")) : "", ok && p.contains("interval_95") ? num(p.at("interval_95")[0]) : "",
                  ok && p.contains("interval_95") ? num(p.at("interval_95")[1]) : "", ok ? p.value("unit", "") : "",
                  range.contains("min") ? num(range.at("min")) : "", range.contains("max") ? num(range.at("max")) : "",
                  range.value("unit", ""), law.contains("n_jobs") ? std::to_string(law.at("n_jobs").get<std::size_t>()) : "",
                  meaning});
}

}  // namespace

const std::vector<std::string>& trajectoryFormats() {
  static const std::vector<std::string> f = {"rockgis", "rocfall", "rockyfor3d", "all"};
  return f;
}

TrajectoryExport buildTrajectoryExport(const StoreContents& contents, const std::string& format) {
  const auto& formats = trajectoryFormats();
  if (std::find(formats.begin(), formats.end(), format) == formats.end())
    throw common::InputError("--trajectory", "unknown format '" + format + "': one of rockgis, rocfall, rockyfor3d, all");
  const StoreAnalysis a = analyseStore(contents, UltimateCurve{});
  const double share = defaultFragmentedShare();
  std::map<std::string, const JobRecord*> by_id;
  for (const auto& rec : contents.jobs) by_id[rec.job_id] = &rec;
  std::vector<JobLaw> laws;
  for (const auto& m : a.jobs) laws.push_back(lawOf(*by_id.at(m.job_id), m, share));

  TrajectoryExport out;
  out.n_jobs = laws.size();
  out.n_points = a.groups.size();
  std::vector<double> en, nf, area, exps, exps_en, ar_q, q, ar_b, bvals, cones, ratios;
  double d_min = 0.0, ar_frag_min = 1.0, ar_unfrag_max = 0.0;
  for (const auto& j : laws) {
    d_min = std::max(d_min, j.d_min_m);
    if (!j.fragmented) {
      ar_unfrag_max = std::max(ar_unfrag_max, j.area_ratio);
      continue;
    }
    ++out.n_fragmented;
    ar_frag_min = std::min(ar_frag_min, j.area_ratio);
    en.push_back(j.normal_J), nf.push_back(j.n_fragments), area.push_back(j.new_area_m2);
    ar_q.push_back(j.area_ratio), q.push_back(j.survival);
    if (j.exponent) {
      exps.push_back(*j.exponent), exps_en.push_back(j.normal_J);
      // RockGIS (r = 0): D_f = 3 + ln(1 - q) / ln b, so b = exp(ln(1 - q) / (D_f - 3)).
      if (j.survival > 0.0 && j.survival < 1.0 && std::abs(*j.exponent - 3.0) > 1e-9)
        ar_b.push_back(j.area_ratio), bvals.push_back(std::exp(std::log(1.0 - j.survival) / (*j.exponent - 3.0)));
    }
    if (j.cone_half_deg) cones.push_back(2.0 * *j.cone_half_deg);
    if (j.speed_ratio) ratios.push_back(*j.speed_ratio);
  }
  std::vector<double> ln_en;
  for (const double e : exps_en) ln_en.push_back(std::log(e));

  nlohmann::json laws_json;
  const DesignEquation eq = fitDesignEquation(a.groups);
  if (eq.incidence) {
    const IncidenceFit& f = *eq.incidence;
    laws_json["survival_probability"] = {
        {"form", "P_survive = exp(-a (d_i / 1 m)^b g H_i) = 1 - P(fragmented); fragmented: largest piece < " +
                     formatNumber(share) + " of the block"},
        {"a", param(f.a, f.a_95.low, f.a_95.high, "kg/J")},
        {"b",
         f.b_95.high > f.b_95.low ? param(f.b, f.b_95.low, f.b_95.high, "1") : nlohmann::json{{"value", f.b}, {"unit", "1"}}},
        {"interval_method", "profile likelihood (binomial maximum likelihood on every point's k of n)"},
        {"n_points", a.groups.size()},
        {"range", {{"specific_energy_J_kg", {f.e_min, f.e_max}}, {"block_diameter_m", {f.d_min_m, f.d_max_m}}}}};
  } else {
    laws_json["survival_probability"] = {{"error", eq.incidence_error}};
  }
  laws_json["number_volume_exponent"] = {
      {"form", "N(>=V) = coefficient (V / 1 m3)^(-exponent) per fragmented job (results/README.md, Fragments export)"},
      {"mean", meanLaw(exps, "1", -1e300, 1e300)},
      {"against_impact_energy", linearLaw(ln_en, exps, "exponent = c0 + c1 ln(E_n / 1 J)", "c0", "c1", "ln J")}};
  if (laws_json["number_volume_exponent"]["against_impact_energy"].contains("range")) {
    auto& r = laws_json["number_volume_exponent"]["against_impact_energy"]["range"];
    r = rangeJson(std::exp(r["min"].get<double>()), std::exp(r["max"].get<double>()), "J");
  }
  laws_json["fragment_count"] = powerLaw(en, nf, "n_fragments = k1 (E_n / 1 J)^k2", "k1", "k2", "J", "1");
  laws_json["new_area"] = powerLaw(en, area, "A_new = na1 (E_n / 1 J)^na2", "na1", "na2", "J", "m2");
  laws_json["survival_ratio"] = linearLaw(ar_q, q, "q = q1 AreaRatio + q2 (q: largest piece / block mass)", "q2", "q1", "1");
  laws_json["fractal_b"] =
      linearLaw(ar_b, bvals, "b = b1 AreaRatio + b2, b = exp(ln(1 - q) / (D_f - 3)) per job", "b2", "b1", "1");
  laws_json["launch_cone"] = {{"full_opening_deg", meanLaw(cones, "degree", 0.0, 360.0)},
                              {"speed_ratio", meanLaw(ratios, "1", 0.0, 1e300)}};
  nlohmann::json rockgis;
  const auto& sr = laws_json["survival_ratio"];
  const auto& fb = laws_json["fractal_b"];
  const auto& na = laws_json["new_area"];
  rockgis["na1"] = na.value("na1", nlohmann::json(nullptr));
  rockgis["na2"] = na.value("na2", nlohmann::json(nullptr));
  for (const char* k : {"b1", "b2"}) rockgis[k] = fb.value(k, nlohmann::json(nullptr));
  for (const char* k : {"q1", "q2"}) rockgis[k] = sr.value(k, nlohmann::json(nullptr));
  if (sr.contains("q1") && sr["q1"]["value"].get<double>() < 0.0) {
    const double slope = sr["q1"]["value"].get<double>(), intercept = sr["q2"]["value"].get<double>();
    rockgis["MinAreaRatio"] = {{"value", std::clamp((share - intercept) / slope, 0.0, 1.0)}, {"unit", "1"}};
  } else {
    rockgis["MinAreaRatio"] = nullptr;
  }
  rockgis["MinAreaRatio_observed"] = {{"largest_area_ratio_not_fragmented", ar_unfrag_max},
                                      {"smallest_area_ratio_fragmented", out.n_fragmented ? ar_frag_min : 0.0}};
  rockgis["VminFrag"] = {{"value", std::numbers::pi * d_min * d_min * d_min / 6.0}, {"unit", "m3"}};
  rockgis["Cone"] = laws_json["launch_cone"]["full_opening_deg"].contains("value")
                        ? param(laws_json["launch_cone"]["full_opening_deg"]["value"].get<double>(),
                                laws_json["launch_cone"]["full_opening_deg"]["interval_95"][0].get<double>(),
                                laws_json["launch_cone"]["full_opening_deg"]["interval_95"][1].get<double>(), "degree")
                        : nlohmann::json(nullptr);
  std::set<std::string> versions;
  for (const auto& j : a.jobs) versions.insert(j.model_version);
  out.document = {
      {"format_version", kTrajectoryFormatVersion},
      {"format", format},
      {"store", std::filesystem::absolute(contents.store).string()},
      {"model_versions", versions},
      {"n_jobs", out.n_jobs},
      {"n_fragmented", out.n_fragmented},
      {"n_points", out.n_points},
      {"fragmented_share", share},
      {"definitions",
       {{"E_n", "normal impact energy 1/2 M (v cos theta)^2 of the block (rockfall.impact_speed_m_s, impact_angle_deg), J"},
        {"A_new",
         "new surface: sum over the fragments of 6 V_k^(2/3) minus 6 V_0^(2/3) (equivalent cubes, as RockGIS; fines excluded), "
         "m2"},
        {"AreaRatio", "A_new / (A_new + 6 V_0^(2/3)) (RockGIS's)"},
        {"q", "survival ratio: largest piece / block mass"},
        {"D_f", "number-volume power-law exponent of the job's fragments"},
        {"cone",
         "twice the half-angle about the mass-weighted mean launch direction holding 90 % of the first impact's fragment mass"}}},
      {"laws", laws_json},
      {"rockgis", rockgis}};

  std::string params = csvLine(
      {"code", "name", "value", "low_95", "high_95", "unit", "range_min", "range_max", "range_unit", "n_jobs", "meaning"});
  params += parameterRow("RockGIS", "na1", rockgis["na1"], na, "A_new = na1 E_n^na2 (E_n in J, A_new in m2)");
  params += parameterRow("RockGIS", "na2", rockgis["na2"], na, "exponent of the new-area law");
  params += parameterRow("RockGIS", "b1", rockgis["b1"], fb, "b = b1 AreaRatio + b2 (slope)");
  params += parameterRow("RockGIS", "b2", rockgis["b2"], fb, "b = b1 AreaRatio + b2 (intercept)");
  params += parameterRow("RockGIS", "q1", rockgis["q1"], sr, "q = q1 AreaRatio + q2 (slope; q = largest piece / block mass)");
  params += parameterRow("RockGIS", "q2", rockgis["q2"], sr, "q = q1 AreaRatio + q2 (intercept)");
  params += parameterRow("RockGIS", "MinAreaRatio", rockgis["MinAreaRatio"], nlohmann::json::object(),
                         "AreaRatio where the q law reaches the fragmented share");
  params += parameterRow("RockGIS", "VminFrag", rockgis["VminFrag"], nlohmann::json::object(), "volume of the d_min sphere");
  params += parameterRow("RockGIS", "Cone", rockgis["Cone"], laws_json["launch_cone"]["full_opening_deg"],
                         "full opening of the 90 % mass cone of the first impact's fragments");
  if (laws_json["survival_probability"].contains("a")) {
    params += parameterRow("rocksweep", "survival_a", laws_json["survival_probability"]["a"], nlohmann::json::object(),
                           "P_survive = exp(-a (d_i/1 m)^b g H_i)");
    params += parameterRow("rocksweep", "survival_b", laws_json["survival_probability"]["b"], nlohmann::json::object(),
                           "size exponent of the survival law");
  }
  params += parameterRow("rocksweep", "power_law_exponent", laws_json["number_volume_exponent"]["mean"],
                         laws_json["number_volume_exponent"]["mean"], "mean number-volume exponent D_f of the fragmented jobs");
  const auto& ae = laws_json["number_volume_exponent"]["against_impact_energy"];
  params += parameterRow("rocksweep", "power_law_exponent_c0", ae.value("c0", nlohmann::json(nullptr)), ae,
                         "D_f = c0 + c1 ln(E_n / 1 J)");
  params += parameterRow("rocksweep", "power_law_exponent_c1", ae.value("c1", nlohmann::json(nullptr)), ae, "slope in ln E_n");
  const auto& fc = laws_json["fragment_count"];
  params += parameterRow("rocksweep", "fragment_count_k1", fc.value("k1", nlohmann::json(nullptr)), fc, "n = k1 E_n^k2");
  params += parameterRow("rocksweep", "fragment_count_k2", fc.value("k2", nlohmann::json(nullptr)), fc, "exponent");
  params += parameterRow("rocksweep", "launch_speed_ratio", laws_json["launch_cone"]["speed_ratio"],
                         laws_json["launch_cone"]["speed_ratio"], "first impact's mass-weighted launch speed / impact speed");

  out.files.emplace_back("trajectory.json", out.document.dump(2) + "\n");
  out.files.emplace_back("trajectory_parameters.csv", params);
  if (format == "rockgis" || format == "all") {
    std::string txt = "# RockGIS fragmentation parameters fitted by rocksweep (trajectory.json has the intervals and ranges)\n";
    for (const char* k : {"na1", "na2", "b1", "b2", "q1", "q2", "MinAreaRatio", "VminFrag", "Cone"}) {
      const auto& p = rockgis[k];
      txt +=
          std::string(k) + " = " + (p.is_object() && p.contains("value") ? formatNumber(p["value"].get<double>()) : "n/a") + "\n";
    }
    out.files.emplace_back("rockgis_parameters.txt", txt);
  }
  PointTables tables;
  for (const auto& g : a.groups) {
    std::vector<JobLaw> members;
    for (const std::size_t i : g.members) members.push_back(laws[i]);
    pointTables(g, members, tables);
  }
  if (format == "rocfall" || format == "all")
    out.files.emplace_back("rocfall_seeder.csv",
                           csvLine({"point", "block_diameter_m", "drop_height_m", "incidence", "n_fragmented", "mass_lower_kg",
                                    "mass_upper_kg", "mass_mean_kg", "probability", "mass_share", "fragments_per_block"}) +
                               tables.seeder);
  if (format == "rockyfor3d" || format == "all")
    out.files.emplace_back("rockyfor3d_blocks.csv",
                           csvLine({"point", "block_diameter_m", "drop_height_m", "mass_lower_kg", "mass_upper_kg",
                                    "volume_mean_m3", "d1_m", "d2_m", "d3_m", "shape", "probability"}) +
                               tables.blocks);
  return out;
}

std::vector<std::filesystem::path> writeTrajectoryExport(const TrajectoryExport& e, const std::filesystem::path& out_dir) {
  std::vector<std::filesystem::path> written;
  for (const auto& [name, text] : e.files) {
    std::ofstream f(out_dir / name, std::ios::binary | std::ios::trunc);
    f << text;
    f.close();
    if (!f) throw std::runtime_error("cannot write " + (out_dir / name).string());
    written.emplace_back(name);
  }
  return written;
}

}  // namespace rocksweep::results
