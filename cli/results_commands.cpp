#include "cli_support.hpp"
#include "commands.hpp"

#include <rocksweep/common/input_error.hpp>
#include <rocksweep/results/charts.hpp>
#include <rocksweep/sweep/store.hpp>
#include <rocksweep/sweep/store_contents.hpp>
#include <rocksweep/results/design_fit.hpp>
#include <rocksweep/results/predict.hpp>
#include <rocksweep/results/predict_distribution.hpp>

#include <nlohmann/json.hpp>

#include <iomanip>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>

// `rocksweep charts` and `rocksweep predict`: read a sweep store, never run a simulation.
namespace rocksweep::cli {
namespace {

namespace res = rocksweep::results;

std::string shortNumber(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

// Options shared by both commands: which store, which sweep, how F_u is built.
struct AnalysisOptions {
  std::string db;
  std::int64_t sweep_id = -1;
  std::string ultimate = "paper";
  double band_lower = 0.05;
  double band_upper = 0.15;
  double alpha = 2.5;
  double fractal_lower = 0.05;
  double fragmented_share = res::defaultFragmentedShare();
  bool pool = false;

  void add(CLI::App* cmd) {
    cmd->add_option("--db", db, "SQLite store written by `rocksweep run`")->required();
    cmd->add_option("--sweep-id", sweep_id, "Only jobs of this sweep (`rocksweep status` lists them)")
        ->default_str("the store's one sweep");
    cmd->add_flag("--pool", pool, "Pool the jobs of every sweep of a store that holds several (default: refused)");
    cmd->add_option("--ultimate", ultimate,
                    "Ultimate gradation F_u of B_r: 'paper' (all mass in 5-15 % of d_i, the "
                    "paper's reading) or 'fractal' (F_u = (d/d_i)^(3-alpha))")
        ->check(CLI::IsMember({"paper", "fractal"}));
    cmd->add_option("--band-lower", band_lower, "paper F_u: lower band edge and d_m, fraction of d_i")
        ->check(CLI::Range(1e-6, 0.999));
    cmd->add_option("--band-upper", band_upper, "paper F_u: upper band edge, fraction of d_i")->check(CLI::Range(1e-6, 0.999));
    cmd->add_option("--alpha", alpha, "fractal F_u: fractal dimension alpha")->check(CLI::Range(0.01, 2.99));
    cmd->add_option("--fractal-lower", fractal_lower, "fractal F_u: d_m as a fraction of d_i")->check(CLI::Range(1e-6, 0.999));
    cmd->add_option("--fragmented-share", fragmented_share,
                    "A job counts as fragmented when its largest piece holds less than this share of the block, in (0, 1)")
        ->default_str(shortNumber(res::defaultFragmentedShare()));
  }
  // Refused before anything is read or written (exit 2, naming the option).
  void check() const { res::checkFragmentedShare(fragmented_share, "--fragmented-share"); }
  res::UltimateCurve curve() const {
    res::UltimateCurve u;
    u.kind = ultimate == "fractal" ? res::UltimateCurve::Kind::kFractal : res::UltimateCurve::Kind::kPaperBand;
    u.band_lower_fraction = band_lower;
    u.band_upper_fraction = band_upper;
    u.fractal_dimension = alpha;
    u.fractal_lower_fraction = fractal_lower;
    return u;
  }
  std::optional<std::int64_t> sweep() const { return sweep_id >= 0 ? std::optional<std::int64_t>(sweep_id) : std::nullopt; }
  // The store's finished rockfall jobs (errors name --db or --sweep-id).
  res::StoreContents contents() const {
    return forOption("--db", [&] {
      sweep::Store store(db, sweep::Store::Mode::ReadOnly);
      sweep::requireOneSweepOrPool(store, db, sweep(), pool);
      return sweep::readFinishedJobs(store, db, sweep());
    });
  }
};

void registerCharts(CLI::App& app) {
  auto* cmd = app.add_subcommand("charts", "Draw the paper's Figs. 5, 6a, 6b (PNG/SVG/PDF + CSV + .gp) from a store");
  auto opts = std::make_shared<AnalysisOptions>();
  auto out = std::make_shared<std::string>();
  auto formats = std::make_shared<std::vector<std::string>>(std::vector<std::string>{"png", "svg", "pdf"});
  auto no_render = std::make_shared<bool>(false);
  auto as_json = std::make_shared<bool>(false);
  auto compare = std::make_shared<std::string>();
  opts->add(cmd);
  cmd->add_option("--out", *out, "Output folder (created if its parent exists)")->required();
  cmd->add_option("--compare", *compare,
                  "A second store drawn on Figs. 6a/6b (dashed, open markers), e.g. another parameter set "
                  "or fragment shape; every finished job of it")
      ->default_str("none");
  cmd->add_option("--formats", *formats, "Chart formats, comma-separated")
      ->delimiter(',')
      ->check(CLI::IsMember({"png", "svg", "pdf"}));
  cmd->add_flag("--no-render", *no_render, "Write CSVs and gnuplot scripts only");
  cmd->add_flag("--json", *as_json, "Print what was written as JSON");
  cmd->callback([opts, out, formats, no_render, as_json, compare] {
    opts->check();
    res::ChartOptions o;
    o.ultimate = opts->curve();
    o.fragmented_share = opts->fragmented_share;
    o.formats = *formats;
    o.render = !*no_render;
    // Both stores are read and checked before the output folder is made: bad input writes nothing.
    const res::StoreContents contents = opts->contents();
    std::optional<res::StoreContents> compared;
    if (!compare->empty()) {
      compared = forOption("--compare", [&] { return sweep::readFinishedJobs(*compare); });
      res::analyseStore(*compared, o.ultimate, "--compare", o.fragmented_share);
    }
    common::makeOutputDir(*out, "--out");
    const res::ChartReport r = res::writeCharts(contents, *out, o, compared);
    if (*as_json) {
      nlohmann::json files = nlohmann::json::array();
      for (const auto& f : r.files) files.push_back((std::filesystem::path(*out) / f).string());
      nlohmann::json j{{"store", opts->db},
                       {"out", *out},
                       {"jobs", r.n_jobs},
                       {"points", r.n_groups},
                       {"points_with_br_above_1", r.points_above_ultimate},
                       {"scene_variants", r.scene_variants},
                       {"jobs_by_state", r.jobs_by_state},
                       {"ultimate_curve", o.ultimate.describe()},
                       {"seconds", r.seconds},
                       {"parameter_set", r.parameter_set},
                       {"files", files}};
      if (compared)
        j["compare"] = {{"store", *compare},
                        {"jobs", r.compare_jobs},
                        {"points", r.compare_points},
                        {"parameter_set", r.compare_parameter_set}};
      std::cout << j.dump(2) << "\n";
      return;
    }
    std::cout << "charts: " << r.n_jobs << " jobs, " << r.n_groups << " (d_i, H_i) points -> " << *out << " in " << std::fixed
              << std::setprecision(2) << r.seconds << " s\n"
              << "parameter set: " << r.parameter_set << "\n";
    if (compared)
      std::cout << "compared (Figs. 6a/6b, dashed): " << *compare << ": " << r.compare_jobs << " jobs, " << r.compare_points
                << " points; " << r.compare_parameter_set << "\n";
    std::cout << "F_u: " << o.ultimate.describe() << "\n";
    for (const char* state : {"pending", "running", "failed"}) {
      const auto it = r.jobs_by_state.find(state);
      if (it != r.jobs_by_state.end() && it->second > 0) {
        std::cout << "note: the store also holds " << it->second << " " << state
                  << " job(s); the charts show finished jobs only\n";
      }
    }
    if (r.points_above_ultimate > 0) {
      std::cout << "note: " << r.points_above_ultimate << " of " << r.n_groups
                << " points have B_r > 1: their PSD is finer than the ultimate curve F_u (mostly "
                   "mass below the minimum fragment size); B_r is reported unclipped\n";
    }
    if (r.scene_variants > 1) {
      std::cout << "warning: the jobs hold " << r.scene_variants
                << " different scene variants besides d_i/H_i/seed; they are pooled as replicates"
                   " (use --sweep-id to pick one sweep)\n";
    }
    for (const auto& f : r.files) std::cout << "  " << f.string() << "\n";
  });
}

void registerPredict(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "predict", "Interpolate B_r, d50, the whole PSD and the fitted block-size distributions at (D, H) from a stored sweep");
  auto opts = std::make_shared<AnalysisOptions>();
  auto d = std::make_shared<double>(0.0);
  auto h = std::make_shared<double>(0.0);
  auto as_json = std::make_shared<bool>(false);
  opts->add(cmd);
  cmd->add_option("--block-diameter-m", *d, "Initial block size D (m)")->required();
  cmd->add_option("--drop-height-m", *h, "Drop height H (m)")->required();
  cmd->add_flag("--json", *as_json, "Print JSON");
  cmd->callback([opts, d, h, as_json] {
    opts->check();
    const res::StoreAnalysis a = res::analyseStore(opts->contents(), opts->curve(), "--db", opts->fragmented_share);
    const res::Prediction p = res::predict(a.groups, *d, *h);
    const nlohmann::json distribution = res::distributionJson(res::predictDistribution(a, p));
    // The design equation at the same point, beside the interpolation (results/design_fit.hpp).
    const nlohmann::json design = res::designAt(res::fitDesignEquation(a.groups), p.block_diameter_m, p.drop_height_m);
    auto pair = [](const res::Interval& i) { return nlohmann::json{i.low, i.high}; };
    if (*as_json) {
      nlohmann::json support = nlohmann::json::array();
      for (const auto& s : p.support) {
        support.push_back({{"block_diameter_m", s.block_diameter_m},
                           {"drop_height_m", s.drop_height_m},
                           {"weight", s.weight},
                           {"n_replicates", s.n_replicates},
                           {"n_fragmented", s.n_fragmented},
                           {"incidence", s.incidence},
                           {"relative_breakage", s.relative_breakage_mean},
                           {"d50_m", s.d50_mean_m}});
      }
      nlohmann::json out = {
          {"block_diameter_m", p.block_diameter_m},
          {"drop_height_m", p.drop_height_m},
          {"froude", p.froude},
          {"fragmented_share", opts->fragmented_share},
          {"incidence", p.incidence},
          {"incidence_interval_95", pair(p.incidence_95)},
          {"relative_breakage_given_fragmentation", p.given_fragmentation ? nlohmann::json(p.br_given_fragmentation) : nullptr},
          {"relative_breakage_given_fragmentation_interval_95",
           p.given_fragmentation ? pair(p.br_given_fragmentation_95) : nlohmann::json(nullptr)},
          {"d50_given_fragmentation_m", p.given_fragmentation ? nlohmann::json(p.d50_given_fragmentation_m) : nullptr},
          {"relative_breakage", p.expected_br},
          {"relative_breakage_interval_95", pair(p.expected_br_95)},
          {"d50_m", p.d50_m},
          {"min_replicates", p.min_replicates},
          {"ultimate_curve", opts->curve().describe()},
          {"design_equation", design},
          {"support", support}};
      out.update(distribution);
      std::cout << out.dump(2) << "\n";
      return;
    }
    std::ostringstream s;
    s << std::setprecision(4);
    s << "D = " << p.block_diameter_m << " m, H = " << p.drop_height_m << " m, Fr = " << p.froude
      << ", g H = " << design["specific_energy_J_kg"].get<double>() << " J/kg\n"
      << "interpolated between " << p.support.size() << " swept point(s) (fewest replicates at one: " << p.min_replicates
      << "):\n"
      << "  incidence (share whose largest piece < " << opts->fragmented_share << " of the block) = " << p.incidence << ", 95 % ["
      << p.incidence_95.low << ", " << p.incidence_95.high << "]\n";
    if (p.given_fragmentation)
      s << "  given fragmentation: B_r = " << p.br_given_fragmentation << ", 95 % [" << p.br_given_fragmentation_95.low << ", "
        << p.br_given_fragmentation_95.high << "]; d50 = " << p.d50_given_fragmentation_m << " m\n";
    else
      s << "  given fragmentation: none (a supporting point has no fragmented replicate)\n";
    s << "  expected B_r = incidence x B_r given fragmentation = " << p.expected_br << ", 95 % [" << p.expected_br_95.low << ", "
      << p.expected_br_95.high << "]\n"
      << "  d50 over all replicates (an unbroken block counts d_i) = " << p.d50_m << " m\n";
    s << "design equation: " << design["formula_text"].get<std::string>() << "\n";
    for (const auto& [key, label] : std::vector<std::pair<std::string, std::string>>{
             {"incidence", "P"}, {"breakage_given_fragmentation", "B_r|frag"}, {"expected", "E[B_r]"}}) {
      const auto& v = design[key];
      s << "  " << label << " = ";
      if (v.contains("error"))
        s << v["error"].get<std::string>() << "\n";
      else
        s << std::setprecision(6) << v["value"].get<double>() << std::setprecision(4) << ", 95 % ["
          << v["band_95"][0].get<double>() << ", " << v["band_95"][1].get<double>() << "]\n";
    }
    auto param = [&](const char* what, const nlohmann::json& v, const char* unit) {
      s << "  " << what << " = " << v["value"].get<double>() << unit;
      if (v["interval_95"].is_array())
        s << ", 95 % [" << v["interval_95"][0].get<double>() << ", " << v["interval_95"][1].get<double>() << "]" << unit;
      s << "\n";
    };
    if (distribution["power_law"].is_object()) {
      s << "number-volume power law N(>=V) = a (V / 1 m3)^-b:\n";
      param("b", distribution["power_law"]["exponent"], "");
      param("a", distribution["power_law"]["coefficient"], "");
    }
    if (distribution["rosin_rammler"].is_object()) {
      s << "Rosin-Rammler F(d) = 1 - exp(-(d / size)^n) on mass:\n";
      param("size", distribution["rosin_rammler"]["size_m"], " m");
      param("n", distribution["rosin_rammler"]["uniformity"], "");
    }
    s << "PSD given fragmentation (mass fraction passing; --json lists 41 sizes with 95 % intervals):";
    if (distribution["psd"].empty()) s << " none (a supporting point has no fragmented replicate)";
    for (std::size_t k = 0; k < distribution["psd"].size(); k += 8)
      s << " " << distribution["psd"][k]["size_m"].get<double>()
        << " m: " << distribution["psd"][k]["passing_fraction"].get<double>() << ";";
    s << "\n";
    s << "swept points:\n";
    for (const auto& sp : p.support) {
      s << "  d_i = " << sp.block_diameter_m << " m, H_i = " << sp.drop_height_m << " m, weight " << sp.weight << ": "
        << sp.n_fragmented << " of " << sp.n_replicates << " fragmented, B_r (all replicates) = " << sp.relative_breakage_mean
        << ", d50 = " << sp.d50_mean_m << " m\n";
    }
    std::cout << s.str();
  });
}

}  // namespace

void registerResultsCommands(CLI::App& app) {
  registerCharts(app);
  registerPredict(app);
}

}  // namespace rocksweep::cli
