#include <rocksweep/results/charts.hpp>
#include <rocksweep/results/design_fit.hpp>

#include <rocksweep/common/input_error.hpp>

#include "chart_data.hpp"
#include "csv_format.hpp"
#include "gnuplot_runner.hpp"
#include "gnuplot_scripts.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>
#include <stdexcept>

namespace rocksweep::results {
namespace {

using detail::csvLine;
using detail::formatNumber;
using rocksweep::common::InputError;

void writeText(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  out.close();
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

// 53-bit seeds as "0x..." text: a spreadsheet reads a 16-digit decimal as a double and rounds it.
std::string seedHex(std::uint64_t seed) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "0x%014llx", static_cast<unsigned long long>(seed));
  return buf;
}

// Both readings of B_r (Einav, eq. 4) per job: the paper's band F_u and Einav's fractal F_u; the
// `relative_breakage` column is the one the charts use (--ultimate).
struct Readings {
  std::map<std::string, double> paper_band, fractal;  // by job id
};

std::string jobsCsv(const std::vector<JobMetrics>& jobs, const Readings& r, double fragmented_share) {
  std::string s = csvLine({"job_id",
                           "replicate",
                           "seed_hex",
                           "model_version",
                           "block_diameter_m",
                           "drop_height_m",
                           "froude",
                           "relative_breakage",
                           "breakage_B",
                           "breakage_potential_Bp",
                           "d50_m",
                           "H_over_d50",
                           "n_fragments",
                           "largest_fragment_fraction",
                           "fines_fraction",
                           "resolved_mass_fraction",
                           "d_min_m",
                           "d50_resolved",
                           "relative_breakage_paper_band",
                           "relative_breakage_fractal",
                           "survival_ratio",
                           "fragmented"});
  for (const auto& j : jobs) {
    s += csvLine({j.job_id,
                  j.replicate ? std::to_string(*j.replicate) : "",
                  seedHex(j.seed),
                  j.model_version,
                  formatNumber(j.block_diameter_m),
                  formatNumber(j.drop_height_m),
                  formatNumber(j.froude),
                  formatNumber(j.breakage.relative_breakage),
                  formatNumber(j.breakage.breakage),
                  formatNumber(j.breakage.breakage_potential),
                  formatNumber(j.d50_m),
                  formatNumber(j.characteristic_length),
                  std::to_string(j.n_fragments),
                  formatNumber(j.largest_fragment_fraction),
                  formatNumber(j.fines_fraction),
                  formatNumber(j.resolved_mass_fraction),
                  formatNumber(j.d_min_m),
                  j.d50_resolved ? "1" : "0",
                  formatNumber(r.paper_band.at(j.job_id)),
                  formatNumber(r.fractal.at(j.job_id)),
                  formatNumber(j.largest_fragment_fraction),
                  isFragmented(j, fragmented_share) ? "1" : "0"});
  }
  return s;
}

double meanOver(const GroupSummary& g, const std::vector<JobMetrics>& jobs, const std::map<std::string, double>& by_id) {
  double sum = 0.0;
  for (const std::size_t m : g.members) sum += by_id.at(jobs[m].job_id);
  return g.members.empty() ? 0.0 : sum / static_cast<double>(g.members.size());
}

// Column order is fixed: the .gp scripts address columns by number.
std::string fig5Csv(const std::vector<detail::PsdSeries>& series) {
  std::string s = csvLine({"panel", "series", "block_diameter_m", "drop_height_m", "froude", "size_m", "passing_fraction_mean",
                           "passing_fraction_min", "passing_fraction_max", "n_replicates", "n_fragmented"});
  for (const auto& ps : series) {
    for (std::size_t k = 0; k < ps.sizes_m.size(); ++k) {
      s += csvLine({std::to_string(ps.panel), std::to_string(ps.series), formatNumber(ps.group->block_diameter_m),
                    formatNumber(ps.group->drop_height_m), formatNumber(ps.group->froude), formatNumber(ps.sizes_m[k]),
                    formatNumber(ps.passing_mean[k]), formatNumber(ps.passing_min[k]), formatNumber(ps.passing_max[k]),
                    std::to_string(ps.group->members.size()), std::to_string(ps.n_curves)});
    }
  }
  return s;
}

std::string fig6Csv(const std::vector<GroupSummary>& groups, const std::vector<double>& sizes,
                    const std::vector<JobMetrics>& jobs, const Readings& r, double gravity_m_s2) {
  std::string s = csvLine({"series",
                           "block_diameter_m",
                           "drop_height_m",
                           "froude",
                           "n_replicates",
                           "br_mean",
                           "br_min",
                           "br_max",
                           "br_stddev",
                           "d50_mean_m",
                           "d50_min_m",
                           "d50_max_m",
                           "H_over_d50_mean",
                           "H_over_d50_min",
                           "H_over_d50_max",
                           "n_fragments_mean",
                           "largest_fragment_fraction_mean",
                           "resolved_mass_fraction_mean",
                           "resolved_mass_fraction_min",
                           "resolved_mass_fraction_max",
                           "d50_resolved_replicates",
                           "br_paper_band_mean",
                           "br_fractal_mean",
                           "specific_energy_J_kg",
                           "n_fragmented",
                           "incidence",
                           "incidence_low",
                           "incidence_high",
                           "survival_ratio_mean",
                           "br_frag_mean",
                           "br_frag_low",
                           "br_frag_high",
                           "br_frag_min",
                           "br_frag_max",
                           "d50_frag_mean_m",
                           "H_over_d50_frag_mean",
                           "H_over_d50_frag_min",
                           "H_over_d50_frag_max",
                           "expected_br",
                           "expected_br_low",
                           "expected_br_high",
                           "br_not_fragmented_mean"});
  for (const auto& g : groups) {
    // Quantities given fragmentation are empty where no replicate fragmented (gnuplot skips them).
    const bool any = !g.fragmented_members.empty();
    auto given = [&](double v) { return any ? formatNumber(v) : std::string(); };
    // One fragmented replicate gives a mean but no interval: no bar rather than one over [0, 1].
    auto interval = [&](double v) { return g.fragmented_members.size() > 1 ? formatNumber(v) : std::string(); };
    s += csvLine({std::to_string(detail::indexOf(sizes, g.block_diameter_m)),
                  formatNumber(g.block_diameter_m),
                  formatNumber(g.drop_height_m),
                  formatNumber(g.froude),
                  std::to_string(g.members.size()),
                  formatNumber(g.relative_breakage.mean),
                  formatNumber(g.relative_breakage.min),
                  formatNumber(g.relative_breakage.max),
                  formatNumber(g.relative_breakage.stddev),
                  formatNumber(g.d50_m.mean),
                  formatNumber(g.d50_m.min),
                  formatNumber(g.d50_m.max),
                  formatNumber(g.characteristic_length.mean),
                  formatNumber(g.characteristic_length.min),
                  formatNumber(g.characteristic_length.max),
                  formatNumber(g.n_fragments.mean),
                  formatNumber(g.largest_fragment_fraction.mean),
                  formatNumber(g.resolved_mass_fraction.mean),
                  formatNumber(g.resolved_mass_fraction.min),
                  formatNumber(g.resolved_mass_fraction.max),
                  std::to_string(g.d50_resolved),
                  formatNumber(meanOver(g, jobs, r.paper_band)),
                  formatNumber(meanOver(g, jobs, r.fractal)),
                  formatNumber(specificImpactEnergy(g.drop_height_m, gravity_m_s2)),
                  std::to_string(g.fragmented_members.size()),
                  formatNumber(g.incidence),
                  formatNumber(g.incidence_95.low),
                  formatNumber(g.incidence_95.high),
                  formatNumber(g.survival_ratio.mean),
                  given(g.br_fragmented.mean),
                  interval(g.br_fragmented_95.low),
                  interval(g.br_fragmented_95.high),
                  given(g.br_fragmented.min),
                  given(g.br_fragmented.max),
                  given(g.d50_fragmented_m.mean),
                  given(g.h_over_d50_fragmented.mean),
                  given(g.h_over_d50_fragmented.min),
                  given(g.h_over_d50_fragmented.max),
                  formatNumber(g.expected_br),
                  formatNumber(g.expected_br_95.low),
                  formatNumber(g.expected_br_95.high),
                  formatNumber(g.br_not_fragmented_mean)});
  }
  return s;
}

// The unit of every CSV column ("1": dimensionless; "" for labels and ids), for charts.json: the
// names carry SI units where there is one, and this says so for the rest.
nlohmann::json csvUnits() {
  const nlohmann::json none = "";
  const nlohmann::json one = "1";
  nlohmann::json jobs = {{"job_id", none},
                         {"replicate", one},
                         {"seed_hex", none},
                         {"model_version", none},
                         {"block_diameter_m", "m"},
                         {"drop_height_m", "m"},
                         {"froude", one},
                         {"relative_breakage", one},
                         {"breakage_B", one},
                         {"breakage_potential_Bp", one},
                         {"d50_m", "m"},
                         {"H_over_d50", one},
                         {"n_fragments", one},
                         {"largest_fragment_fraction", one},
                         {"fines_fraction", one},
                         {"resolved_mass_fraction", one},
                         {"d_min_m", "m"},
                         {"d50_resolved", one},
                         {"relative_breakage_paper_band", one},
                         {"relative_breakage_fractal", one}};
  nlohmann::json fig5 = {{"panel", none},
                         {"series", none},
                         {"block_diameter_m", "m"},
                         {"drop_height_m", "m"},
                         {"froude", one},
                         {"size_m", "m"},
                         {"passing_fraction_mean", one},
                         {"passing_fraction_min", one},
                         {"passing_fraction_max", one},
                         {"n_replicates", one},
                         {"n_fragmented", one}};
  nlohmann::json fig6 = {{"series", none}, {"block_diameter_m", "m"}, {"drop_height_m", "m"},
                         {"froude", one},  {"n_replicates", one},     {"d50_resolved_replicates", one}};
  for (const char* k : {"br_mean", "br_min", "br_max", "br_stddev", "H_over_d50_mean", "H_over_d50_min", "H_over_d50_max",
                        "n_fragments_mean", "largest_fragment_fraction_mean", "resolved_mass_fraction_mean",
                        "resolved_mass_fraction_min", "resolved_mass_fraction_max", "br_paper_band_mean", "br_fractal_mean"})
    fig6[k] = one;
  for (const char* k : {"d50_mean_m", "d50_min_m", "d50_max_m", "d50_frag_mean_m"}) fig6[k] = "m";
  for (const char* k :
       {"n_fragmented", "incidence", "incidence_low", "incidence_high", "survival_ratio_mean", "br_frag_mean", "br_frag_low",
        "br_frag_high", "br_frag_min", "br_frag_max", "H_over_d50_frag_mean", "H_over_d50_frag_min", "H_over_d50_frag_max",
        "expected_br", "expected_br_low", "expected_br_high", "br_not_fragmented_mean"})
    fig6[k] = one;
  fig6["specific_energy_J_kg"] = "J/kg";
  jobs["survival_ratio"] = one;
  jobs["fragmented"] = one;
  nlohmann::json fit = {{"series", none}, {"block_diameter_m", "m"}, {"specific_energy_J_kg", "J/kg"}, {"froude", one}};
  for (const char* k : {"incidence", "incidence_low", "incidence_high", "br_frag", "br_frag_low", "br_frag_high", "expected_br",
                        "expected_br_low", "expected_br_high"})
    fit[k] = one;
  return {{"jobs.csv", jobs}, {"fig5_psd.csv", fig5}, {"fig6_relative_breakage.csv", fig6}, {"design_curves.csv", fit}};
}

// The design equation's curves (Figs. 6a and 7): per block size, over the g H span of that size's
// points inside the fits' range, the incidence, B_r given fragmentation and the expected B_r with
// their 95 % bands; the parts that did not fit are empty (charts.json says why).
std::string designCurvesCsv(const std::vector<double>& sizes, const std::vector<GroupSummary>& groups, const DesignEquation& eq) {
  std::string s =
      csvLine({"series", "block_diameter_m", "specific_energy_J_kg", "froude", "incidence", "incidence_low", "incidence_high",
               "br_frag", "br_frag_low", "br_frag_high", "expected_br", "expected_br_low", "expected_br_high"});
  if (!eq.incidence && !eq.breakage) return s;
  const double g = eq.gravity_m_s2;
  for (const double d : sizes) {
    double lo = INFINITY, hi = 0.0;
    for (const auto& q : groups)
      if (q.block_diameter_m == d) {
        const double e = specificImpactEnergy(q.drop_height_m, g);
        lo = std::min(lo, e), hi = std::max(hi, e);
      }
    if (!(hi > 0.0)) continue;
    constexpr int kSteps = 40;
    for (int i = 0; i <= kSteps; ++i) {
      const double e = lo * std::pow(hi / lo, static_cast<double>(i) / kSteps);
      std::vector<std::string> row{std::to_string(detail::indexOf(sizes, d)), formatNumber(d), formatNumber(e),
                                   formatNumber(2.0 * e / (g * d))};
      auto add = [&](bool ok, double v, Interval b) {
        row.push_back(ok ? formatNumber(v) : "");
        row.push_back(ok ? formatNumber(b.low) : "");
        row.push_back(ok ? formatNumber(b.high) : "");
      };
      const bool inc = eq.incidence && eq.incidence->inRange(d, e);
      const bool brk = eq.breakage && eq.breakage->inRange(d, e);
      add(inc, inc ? eq.incidence->probability(d, e) : 0.0, inc ? eq.incidence->band(d, e) : Interval{});
      add(brk, brk ? eq.breakage->value(d, e) : 0.0, brk ? eq.breakage->band(d, e) : Interval{});
      const bool both = eq.both && inc && brk;
      add(both, both ? eq.both->value(d, e) : 0.0, both ? eq.both->interval(d, e) : Interval{});
      s += csvLine(row);
    }
  }
  return s;
}

// What charts.json says of each store it read (the charted one and a compared one alike).
nlohmann::json storeSummaryJson(const StoreContents& contents, const StoreAnalysis& s, std::size_t points_above_1) {
  return {{"store", std::filesystem::absolute(contents.store).string()},
          {"n_jobs", s.jobs.size()},
          {"n_points", s.groups.size()},
          {"skipped_failed", s.skipped_failed},
          {"skipped_not_rockfall", s.skipped_not_rockfall},
          {"scene_variants", s.scene_variants},
          {"jobs_by_state", s.jobs_by_state},
          {"points_with_br_above_1", points_above_1}};
}

// charts.json "compare": the second store's set, version and every point it adds to Figs. 6a/6b.
nlohmann::json compareJson(const StoreContents& contents, const StoreAnalysis& b) {
  nlohmann::json points = nlohmann::json::array();
  for (const auto& g : b.groups) {
    points.push_back({{"block_diameter_m", g.block_diameter_m},
                      {"drop_height_m", g.drop_height_m},
                      {"froude", g.froude},
                      {"n_replicates", g.members.size()},
                      {"br_mean", g.relative_breakage.mean},
                      {"br_min", g.relative_breakage.min},
                      {"br_max", g.relative_breakage.max},
                      {"br_stddev", g.relative_breakage.stddev},
                      {"d50_mean_m", g.d50_m.mean},
                      {"H_over_d50_mean", g.characteristic_length.mean},
                      {"resolved_mass_fraction_mean", g.resolved_mass_fraction.mean}});
  }
  std::size_t above = 0;
  for (const auto& g : b.groups) above += g.relative_breakage.mean > 1.0 ? 1 : 0;
  nlohmann::json j = storeSummaryJson(contents, b, above);
  j["parameter_set"] = b.parameter_set.toJson();
  j["model_versions"] = b.parameter_set.model_versions;
  j["csv"] = "compare_relative_breakage.csv";
  j["points"] = std::move(points);
  j["design_fit"] = fitDesignEquation(b.groups, kStandardGravity).toJson();
  return j;
}

}  // namespace

StoreAnalysis analyseStore(const StoreContents& contents, const UltimateCurve& ultimate, const std::string& option,
                           double fragmented_share) {
  checkFragmentedShare(fragmented_share, "--fragmented-share");
  try {
    ultimate.validate();
  } catch (const std::invalid_argument& e) {
    throw InputError("--ultimate", e.what());
  }
  StoreAnalysis a;
  a.skipped_failed = contents.skipped_failed;
  a.skipped_not_rockfall = contents.skipped_not_rockfall;
  a.jobs_by_state = contents.jobs_by_state;
  if (contents.jobs.empty()) {
    std::string states;
    for (const auto& [state, n] : contents.jobs_by_state) {
      states += (states.empty() ? "" : ", ") + state + " " + std::to_string(n);
    }
    throw InputError(option, "'" + contents.store +
                                 "' holds no finished rockfall job (jobs: " + (states.empty() ? std::string("none") : states) +
                                 "; done but not ok: " + std::to_string(contents.skipped_failed) +
                                 ", not rockfall: " + std::to_string(contents.skipped_not_rockfall) + ")");
  }
  std::set<std::string> variants;
  a.jobs.reserve(contents.jobs.size());
  for (const auto& rec : contents.jobs) {
    variants.insert(rec.scene_variant);
    a.jobs.push_back(computeJobMetrics(rec, ultimate));
  }
  a.scene_variants = variants.size();
  std::sort(a.jobs.begin(), a.jobs.end(), [](const JobMetrics& x, const JobMetrics& y) {
    if (x.block_diameter_m != y.block_diameter_m) return x.block_diameter_m < y.block_diameter_m;
    if (x.drop_height_m != y.drop_height_m) return x.drop_height_m < y.drop_height_m;
    return x.seed != y.seed ? x.seed < y.seed : x.job_id < y.job_id;
  });
  a.groups = groupReplicates(a.jobs, fragmented_share);
  a.parameter_set = describeParameterSet(contents);
  return a;
}

ChartReport writeCharts(const StoreContents& contents, const std::filesystem::path& out_dir, const ChartOptions& options,
                        const std::optional<StoreContents>& compare) {
  const auto t0 = std::chrono::steady_clock::now();
  for (const auto& f : options.formats) {
    if (f != "png" && f != "svg" && f != "pdf") {
      throw InputError("--formats", "unknown format '" + f + "' (allowed: png, svg, pdf)");
    }
  }
  // Find gnuplot before any work, so a missing one fails fast and clearly.
  const std::filesystem::path gnuplot = options.render ? detail::findGnuplot() : std::filesystem::path{};
  const StoreAnalysis a = analyseStore(contents, options.ultimate, "--db", options.fragmented_share);
  const std::optional<StoreAnalysis> b =
      compare ? std::optional<StoreAnalysis>(analyseStore(*compare, options.ultimate, "--compare", options.fragmented_share))
              : std::nullopt;
  // The other reading of B_r: the same stores analysed with the other F_u.
  auto readingsOf = [&](const StoreContents& c, const StoreAnalysis& charted, const char* option) {
    const bool charted_is_band = options.ultimate.kind == UltimateCurve::Kind::kPaperBand;
    UltimateCurve other = options.ultimate;
    other.kind = charted_is_band ? UltimateCurve::Kind::kFractal : UltimateCurve::Kind::kPaperBand;
    Readings r;
    for (const auto& j : charted.jobs) (charted_is_band ? r.paper_band : r.fractal)[j.job_id] = j.breakage.relative_breakage;
    for (const auto& j : analyseStore(c, other, option, options.fragmented_share).jobs)
      (charted_is_band ? r.fractal : r.paper_band)[j.job_id] = j.breakage.relative_breakage;
    return r;
  };
  const Readings ra = readingsOf(contents, a, "--db");
  const std::optional<Readings> rb = b ? std::optional<Readings>(readingsOf(*compare, *b, "--compare")) : std::nullopt;

  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec) throw InputError("--out", "cannot create '" + out_dir.string() + "': " + ec.message());

  std::vector<double> sizes;
  for (const auto& g : a.groups) sizes.push_back(g.block_diameter_m);
  const std::vector<double> panel_sizes = detail::distinctSorted(sizes);
  // Colours of Fig. 6: the store's sizes, then the sizes only the compared store has.
  std::vector<double> colour_sizes = panel_sizes;
  if (b) {
    std::vector<double> extra;
    for (const auto& g : b->groups)
      if (detail::indexOf(panel_sizes, g.block_diameter_m) == 0) extra.push_back(g.block_diameter_m);
    for (const double d : detail::distinctSorted(extra)) colour_sizes.push_back(d);
  }
  const std::vector<detail::PsdSeries> series = detail::buildPsdSeries(a.jobs, a.groups);
  const std::size_t max_reps = std::max_element(a.groups.begin(), a.groups.end(), [](const auto& x, const auto& y) {
                                 return x.members.size() < y.members.size();
                               })->members.size();
  const UltimateCurve& u = options.ultimate;
  const std::string fu =
      u.kind == UltimateCurve::Kind::kPaperBand
          ? "F_u: all mass in " + formatNumber(u.band_lower_fraction) + "-" + formatNumber(u.band_upper_fraction) + " d_i"
          : "F_u = (d/d_i)^{" + formatNumber(3.0 - u.fractal_dimension) + "}, d_m = " + formatNumber(u.fractal_lower_fraction) +
                " d_i";
  std::size_t min_reps = max_reps;
  for (const auto& q : a.groups) min_reps = std::min(min_reps, q.members.size());
  const std::string counts =
      std::to_string(a.jobs.size()) + " simulations, " +
      (min_reps == max_reps ? std::to_string(max_reps) : std::to_string(min_reps) + "-" + std::to_string(max_reps)) +
      " replicates per point; fragmented: largest piece < " + formatNumber(options.fragmented_share) + " of the block; " + fu;
  // Every chart names the parameter set and the engine model version it shows: name and version
  // on one line, the values that define the set on the next (one line overflows a 1200 px chart).
  auto setLines = [](const std::string& prefix, const ParameterSet& ps, const std::string& suffix) {
    const std::string v = ps.valuesText();
    std::vector<std::string> lines{prefix + detail::gnuplotLiteral(ps.label() + "; " + ps.versionText() + suffix)};
    // The values on lines of at most ~100 characters, broken after a comma, so that a chart
    // narrowed by its key keeps every word.
    std::string text = v.empty() ? v : "(" + v + ")", line;
    std::size_t start = 0;
    while (start < text.size()) {
      std::size_t end = text.find(", ", start);
      std::string piece = end == std::string::npos ? text.substr(start) : text.substr(start, end + 2 - start);
      if (!line.empty() && line.size() + piece.size() > 100) {
        lines.push_back(detail::gnuplotLiteral(line));
        line.clear();
      }
      line += piece;
      start = end == std::string::npos ? text.size() : end + 2;
    }
    if (!line.empty()) lines.push_back(detail::gnuplotLiteral(line));
    return lines;
  };
  std::vector<std::string> subtitle{counts};
  for (auto& l : setLines("Parameter set: ", a.parameter_set, "")) subtitle.push_back(std::move(l));
  std::vector<std::string> subtitle6 = subtitle;
  std::optional<detail::Fig6Compare> fig6_compare;
  if (b) {
    subtitle6 = {counts};
    for (auto& l : setLines("solid, filled: ", a.parameter_set, "")) subtitle6.push_back(std::move(l));
    for (auto& l : setLines("dashed, open: ", b->parameter_set,
                            " (" + std::filesystem::path(compare->store).filename().string() + ", " +
                                std::to_string(b->jobs.size()) + " simulations)"))
      subtitle6.push_back(std::move(l));
    detail::Fig6Compare c;
    for (const auto& g : b->groups) c.series.push_back(detail::indexOf(colour_sizes, g.block_diameter_m));
    std::sort(c.series.begin(), c.series.end());
    c.series.erase(std::unique(c.series.begin(), c.series.end()), c.series.end());
    c.primary_key = detail::gnuplotLiteral(a.parameter_set.label() + ", " + a.parameter_set.versionText());
    c.compare_key = detail::gnuplotLiteral(b->parameter_set.label() + ", " + b->parameter_set.versionText());
    fig6_compare = c;
  }

  ChartReport report;
  report.n_jobs = a.jobs.size();
  report.n_groups = a.groups.size();
  report.scene_variants = a.scene_variants;
  report.jobs_by_state = a.jobs_by_state;
  for (const auto& g : a.groups) report.points_above_ultimate += g.relative_breakage.mean > 1.0 ? 1 : 0;
  report.parameter_set = a.parameter_set.text();
  if (b) {
    report.compare_parameter_set = b->parameter_set.text();
    report.compare_jobs = b->jobs.size();
    report.compare_points = b->groups.size();
  }
  auto emit = [&](const std::string& name, const std::string& text) {
    writeText(out_dir / name, text);
    report.files.emplace_back(name);
  };
  emit("jobs.csv", jobsCsv(a.jobs, ra, options.fragmented_share));
  emit("fig5_psd.csv", fig5Csv(series));
  const double g = kStandardGravity;
  emit("fig6_relative_breakage.csv", fig6Csv(a.groups, panel_sizes, a.jobs, ra, g));
  const DesignEquation eq = fitDesignEquation(a.groups, g);
  emit("design_curves.csv", designCurvesCsv(panel_sizes, a.groups, eq));
  if (b) emit("compare_relative_breakage.csv", fig6Csv(b->groups, colour_sizes, b->jobs, *rb, g));
  emit("fig5_psd.gp", detail::fig5Script(series, panel_sizes, subtitle, options.ultimate));
  double br_max = 0.0;
  for (const auto& q : a.groups) br_max = std::max(br_max, q.relative_breakage.max);
  if (b)
    for (const auto& q : b->groups) br_max = std::max(br_max, q.relative_breakage.max);
  const detail::Fig6Compare* c = fig6_compare ? &*fig6_compare : nullptr;
  // "no fit: reason" in words on the chart when a part did not fit.
  const std::string no_fit_6a = eq.breakage ? std::string() : "no fit of B_r given fragmentation: " + eq.breakage_error;
  const std::string no_fit_6b = "no design curve: the design equation is in d_i and g H_i; H_i/d50 is an outcome";
  emit("fig6a_br_froude.gp", detail::fig6Script(true, colour_sizes, panel_sizes.size(), subtitle6, br_max, c,
                                                eq.breakage.has_value(), eq.both.has_value(), no_fit_6a));
  emit("fig6b_br_length.gp",
       detail::fig6Script(false, colour_sizes, panel_sizes.size(), subtitle6, br_max, c, false, false, no_fit_6b));
  emit("fig7_incidence.gp",
       detail::fig7Script(colour_sizes, panel_sizes.size(), subtitle, eq.incidence.has_value(),
                          eq.incidence ? std::string() : "no fit: " + eq.incidence_error, options.fragmented_share));

  nlohmann::json meta = storeSummaryJson(contents, a, report.points_above_ultimate);
  meta.update({
      {"ultimate_curve", options.ultimate.describe()},
      {"psd_size", "equivalent-sphere diameter d = (6V/pi)^(1/3), m"},
      {"analysis_psd", "exact mass CDF of the stored fragments; fines lumped at the scene's minimum fragment size"},
      {"spread", "replicate min-max (bars and bands); br_stddev is the sample standard deviation"},
  });
  std::set<std::string> versions;
  for (const auto& j : a.jobs) versions.insert(j.model_version);
  meta["format_version"] = kChartsFormatVersion;
  meta["model_versions"] = versions;
  meta["parameter_set"] = a.parameter_set.toJson();
  meta["csv_units"] = csvUnits();
  if (contents.sweep_id) meta["sweep_id"] = *contents.sweep_id;
  meta["design_fit"] = eq.toJson();  // results/design_fit.hpp
  meta["design_fit"]["fragmented_share"] = options.fragmented_share;
  meta["fragmented"] = {
      {"criterion", "largest piece < fragmented_share x block mass (survival ratio below the share)"},
      {"fragmented_share", options.fragmented_share},
      {"incidence_interval", "Wilson score, 95 %"},
      {"given_fragmentation_interval", "Student t, 95 %, clipped to [0, 1]"},
      {"expected_br_interval", "incidence (Wilson 97.5 %) x B_r given fragmentation (t 97.5 %): >= 95 % joint"}};
  if (b) {
    meta["csv_units"]["compare_relative_breakage.csv"] = meta["csv_units"]["fig6_relative_breakage.csv"];
    meta["compare"] = compareJson(*compare, *b);
  }
  emit("charts.json", meta.dump(2) + "\n");

  if (options.render) {
    std::filesystem::remove(out_dir / "gnuplot.log", ec);
    for (const char* stem : {"fig5_psd", "fig6a_br_froude", "fig6b_br_length", "fig7_incidence"}) {
      detail::runGnuplot(gnuplot, out_dir, std::string(stem) + ".gp", options.formats);
      for (const auto& f : options.formats) report.files.emplace_back(std::string(stem) + "." + f);
    }
  }
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return report;
}

}  // namespace rocksweep::results
