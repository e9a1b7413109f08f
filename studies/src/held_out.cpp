#include <rocksweep/studies/held_out.hpp>

#include <rocksweep/common/embedded_schemas.hpp>
#include <rocksweep/common/scene_facts.hpp>
#include <rocksweep/studies/field_validation.hpp>

#include <rocksweep/studies/parallel_runs.hpp>
#include <rocksweep/studies/report_files.hpp>

#include <rocksweep/common/input_error.hpp>
#include <rocksweep/common/json_validation.hpp>
#include <rocksweep/engine/simulate.hpp>
#include <rocksweep/engine/version.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <mutex>
#include <numbers>
#include <sstream>

namespace rocksweep::studies {
namespace {

using common::InputError;
using nlohmann::json;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kMaxFailedShare = 0.25;  // of a candidate's runs on one case

json::json_pointer pointer(const std::string& dotted) {
  std::string p = "/" + dotted;
  std::replace(p.begin(), p.end(), '.', '/');
  return json::json_pointer(p);
}

// Seeds: selection runs use case * 100000 + s (as plain `validate`); prediction runs a disjoint
// block, so a prediction never reuses a run that took part in choosing.
std::uint64_t selectionSeed(std::size_t c, std::size_t s) { return static_cast<std::uint64_t>(c) * 100000u + s; }
std::uint64_t predictionSeed(std::size_t c, std::size_t s) { return 1000000000ull * (c + 1) + s; }

json caseScene(const json& base, const Candidate& cand, const json& c, std::uint64_t seed) {
  return heldOutCaseScene(base, cand.set, c, seed);
}

}  // namespace

json heldOutCaseScene(const json& base, const json& set, const json& c, std::uint64_t seed) {
  json scene = base;
  for (auto it = set.begin(); it != set.end(); ++it) scene[pointer(it.key())] = it.value();
  scene["block"] = scene.value("block", json::object());
  scene["block"].erase("diameter_m");
  scene["block"]["volume_m3"] = c.at("block_volume_m3");
  scene["drop_height_m"] = c.at("drop_height_m");
  scene["seed"] = seed;
  return scene;
}

namespace {

struct Runs {
  std::vector<double> counts, largest;
  std::size_t failed = 0;
};

// The count above the case's smallest measured volume and the largest fragment, per ok run.
Runs tally(const std::vector<json>& results, const json& c) {
  Runs r;
  const double v_min = c.at("min_measured_volume_m3");
  for (const auto& res : results) {
    if (res.value("status", "") != "ok" || !res.contains("fragments")) {
      ++r.failed;
      continue;
    }
    const FragmentCount n = countFragments(res, v_min);
    r.counts.push_back(n.above);
    r.largest.push_back(n.largest_m3);
  }
  return r;
}

double caseError(const Runs& r, const json& c, const std::string& objective) {
  // Scored on its ok runs; a set that fails more than kMaxFailedShare of them is not eligible
  // (failed runs are engine failures, never results: docs/FIELD_VALIDATION.md).
  const double n = static_cast<double>(r.counts.size() + r.failed);
  if (r.counts.empty() || static_cast<double>(r.failed) > kMaxFailedShare * n) return kInf;
  double mean = 0;
  for (double x : r.counts) mean += x;
  mean /= static_cast<double>(r.counts.size());
  if (!(mean > 0)) return kInf;
  double e = std::abs(std::log(mean / c.at("measured_count").get<double>()));
  if (objective == "count_and_largest" && c.contains("max_measured_volume_m3")) {
    const double med = distributionOf(r.largest, 0).median;
    e += med > 0 ? std::abs(std::log(med / c.at("max_measured_volume_m3").get<double>())) : kInf;
  }
  return e;
}

json finiteOrNull(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json distJson(const Distribution& d) {
  return {{"n", d.n},
          {"mean", finiteOrNull(d.mean)},
          {"median", finiteOrNull(d.median)},
          {"p10", finiteOrNull(d.p10)},
          {"p90", finiteOrNull(d.p90)},
          {"measured", finiteOrNull(d.measured)},
          {"measured_percentile", finiteOrNull(d.measured_percentile)}};
}

double quantile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return std::nan("");
  const double pos = q * static_cast<double>(sorted.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const auto hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (pos - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

}  // namespace

std::vector<Candidate> expandCandidates(const json& candidates) {
  std::vector<Candidate> out;
  if (candidates.is_array()) {
    for (const auto& c : candidates) out.push_back({c.at("name").get<std::string>(), c.at("set")});
    return out;
  }
  const auto& grid = candidates.at("grid");
  std::vector<std::size_t> index(grid.size(), 0);
  for (bool more = true; more;) {
    Candidate c;
    c.set = json::object();
    for (std::size_t a = 0; a < grid.size(); ++a) {
      const auto& v = grid[a].at("values")[index[a]];
      c.set[grid[a].at("path").get<std::string>()] = v;
      c.name += (a ? ", " : "") + grid[a].at("path").get<std::string>() + "=" + v.dump();
    }
    out.push_back(std::move(c));
    more = false;
    for (std::size_t a = grid.size(); a-- > 0;) {
      if (++index[a] < grid[a].at("values").size()) {
        more = true;
        break;
      }
      index[a] = 0;
    }
  }
  return out;
}

std::size_t chooseCandidate(const std::vector<std::vector<double>>& errors, const std::vector<std::size_t>& cases) {
  std::size_t best = 0;
  double best_score = kInf;
  for (std::size_t c = 0; c < errors.size(); ++c) {
    double s = 0;
    for (auto i : cases) s += errors[c][i];
    s /= static_cast<double>(cases.size());
    if (s < best_score) best = c, best_score = s;
  }
  if (!std::isfinite(best_score))
    throw std::runtime_error("no candidate set is eligible on the choosing cases (each failed more than " +
                             std::to_string(static_cast<int>(100 * kMaxFailedShare)) + " % of its runs on one of them)");
  return best;
}

Distribution distributionOf(std::vector<double> values, double measured) {
  Distribution d;
  d.n = values.size();
  d.measured = measured;
  if (values.empty()) {
    d.mean = d.median = d.p10 = d.p90 = d.measured_percentile = std::nan("");
    return d;
  }
  std::sort(values.begin(), values.end());
  for (double v : values) d.mean += v;
  d.mean /= static_cast<double>(values.size());
  d.median = quantile(values, 0.5);
  d.p10 = quantile(values, 0.1);
  d.p90 = quantile(values, 0.9);
  double below = 0, equal = 0;
  for (double v : values) {
    if (v < measured)
      ++below;
    else if (v == measured)
      ++equal;
  }
  d.measured_percentile = 100.0 * (below + 0.5 * equal) / static_cast<double>(values.size());
  return d;
}

json runHeldOut(const json& file, const HeldOutOptions& options) {
  const json& cases = file.at("cases");
  const json& ho = file.at("held_out");
  const json& base = file.at("base_scene");
  const auto schema_default = [](const std::string& pointer) { return common::schemaDefault("validation", pointer); };
  const std::string objective =
      ho.value("objective", schema_default("/properties/held_out/properties/objective").get<std::string>());
  const std::size_t sel_seeds =
      ho.value("selection_seeds", file.value("seeds", schema_default("/properties/seeds").get<std::size_t>()));
  const std::size_t pred_seeds =
      ho.value("prediction_seeds", schema_default("/properties/held_out/properties/prediction_seeds").get<std::size_t>());
  if (cases.size() < 2)
    throw InputError("$.cases", "a held-out validation needs at least 2 cases (one predicted, the others choosing)");
  const auto candidates = expandCandidates(ho.at("candidates"));
  // Every scene is checked before anything runs: a bad candidate key is refused with its path.
  for (std::size_t k = 0; k < candidates.size(); ++k)
    for (std::size_t i = 0; i < cases.size(); ++i) {
      const json scene = caseScene(base, candidates[k], cases[i], 0);
      try {
        common::validateAgainstSchema(scene, "scene");
      } catch (const InputError& e) {
        throw InputError("$.held_out.candidates",
                         "candidate '" + candidates[k].name + "' on case " + std::to_string(i) + ": " + e.what());
      }
      const double d_min = resolvedFragmentSize_m(scene);
      const double d_count = common::equivalentDiameter_m(cases[i].at("min_measured_volume_m3").get<double>());
      if (d_min > d_count)
        throw InputError("$.cases[" + std::to_string(i) + "].min_measured_volume_m3",
                         "candidate '" + candidates[k].name + "' resolves fragments only down to " + std::to_string(d_min) +
                             " m, above the counting threshold's " + std::to_string(d_count) + " m");
    }
  const auto run = options.run ? options.run : [](const json& s) { return engine::runScene(s); };

  // Selection runs: every candidate on every case.
  const std::size_t nc = candidates.size(), ncase = cases.size();
  std::vector<json> sel(nc * ncase * sel_seeds);
  std::size_t total = sel.size() + 2 * ncase * pred_seeds;  // until the shared predictions are known
  std::mutex progress_mutex;
  auto tell = [&](const std::string& id, std::size_t c, std::size_t i, bool finished, const json* result) {
    if (!options.progress) return;
    const std::lock_guard lock(progress_mutex);
    options.progress(
        {id, std::to_string(c) + "/" + std::to_string(i), finished, result && result->value("status", "") != "ok", total});
  };
  forEachIndex(sel.size(), std::max(1u, options.workers), [&](std::size_t k) {
    const std::size_t c = k / (ncase * sel_seeds), i = (k / sel_seeds) % ncase, s = k % sel_seeds;
    tell("s" + std::to_string(k), c, i, false, nullptr);
    sel[k] = run(caseScene(base, candidates[c], cases[i], selectionSeed(i, s)));
    tell("s" + std::to_string(k), c, i, true, &sel[k]);
  });
  std::vector<std::vector<double>> errors(nc, std::vector<double>(ncase));
  json selection = json::array();
  std::vector<std::size_t> all(ncase);
  for (std::size_t i = 0; i < ncase; ++i) all[i] = i;
  for (std::size_t c = 0; c < nc; ++c) {
    json errs = json::array(), failed = json::array();
    for (std::size_t i = 0; i < ncase; ++i) {
      std::vector<json> rs(sel.begin() + static_cast<long>((c * ncase + i) * sel_seeds),
                           sel.begin() + static_cast<long>((c * ncase + i + 1) * sel_seeds));
      const Runs tallied = tally(rs, cases[i]);
      errors[c][i] = caseError(tallied, cases[i], objective);
      errs.push_back(finiteOrNull(errors[c][i]));
      failed.push_back(tallied.failed);
    }
    double mean_all = 0;
    for (double e : errors[c]) mean_all += e;
    selection.push_back({{"candidate", candidates[c].name},
                         {"case_errors", errs},
                         {"case_failed_runs", failed},
                         {"objective_all", finiteOrNull(mean_all / static_cast<double>(ncase))}});
  }

  // Choices: each held-out case from the others only; the in-sample set from all.
  std::vector<std::size_t> chosen(ncase);
  std::vector<std::vector<std::size_t>> training(ncase);
  for (std::size_t h = 0; h < ncase; ++h) {
    for (std::size_t i = 0; i < ncase; ++i)
      if (i != h) training[h].push_back(i);
    chosen[h] = chooseCandidate(errors, training[h]);
  }
  const std::size_t in_sample = chooseCandidate(errors, all);

  // Predictions with fresh seeds, each (candidate, case) pair run once.
  std::map<std::pair<std::size_t, std::size_t>, std::vector<json>> pred;
  for (std::size_t h = 0; h < ncase; ++h) pred[{chosen[h], h}], pred[{in_sample, h}];
  std::vector<std::pair<std::size_t, std::size_t>> keys;
  for (auto& [key, v] : pred) v.resize(pred_seeds), keys.push_back(key);
  total = sel.size() + keys.size() * pred_seeds;  // pairs shared by both choices run once
  forEachIndex(keys.size() * pred_seeds, std::max(1u, options.workers), [&](std::size_t k) {
    const auto key = keys[k / pred_seeds];
    tell("p" + std::to_string(k), key.first, key.second, false, nullptr);
    json& r = pred[key][k % pred_seeds];
    r = run(caseScene(base, candidates[key.first], cases[key.second], predictionSeed(key.second, k % pred_seeds)));
    tell("p" + std::to_string(k), key.first, key.second, true, &r);
  });
  auto prediction = [&](std::size_t c, std::size_t h) {
    const Runs r = tally(pred.at({c, h}), cases[h]);
    return json{{"case", cases[h].at("name")},
                {"candidate", candidates[c].name},
                {"count", distJson(distributionOf(r.counts, cases[h].at("measured_count").get<double>()))},
                {"largest_m3", distJson(distributionOf(r.largest, cases[h].value("max_measured_volume_m3", std::nan(""))))},
                {"failed_runs", r.failed}};
  };
  json held = json::array();
  for (std::size_t h = 0; h < ncase; ++h) {
    json p = prediction(chosen[h], h);
    json names = json::array();
    double obj = 0;
    for (auto i : training[h]) names.push_back(cases[i].at("name")), obj += errors[chosen[h]][i];
    p["training_cases"] = names;
    p["training_objective"] = finiteOrNull(obj / static_cast<double>(training[h].size()));
    held.push_back(std::move(p));
  }
  json insample_preds = json::array();
  for (std::size_t h = 0; h < ncase; ++h) insample_preds.push_back(prediction(in_sample, h));
  double obj_all = 0;
  for (double e : errors[in_sample]) obj_all += e;
  json cand = json::array();
  for (const auto& c : candidates) cand.push_back({{"name", c.name}, {"set", c.set}});
  return {{"name", file.value("name", std::string("validation"))},
          {"model_version", engine::kModelVersion},
          {"objective", objective},
          {"selection_seeds", sel_seeds},
          {"prediction_seeds", pred_seeds},
          {"max_failed_share", kMaxFailedShare},
          {"candidates", cand},
          {"selection", selection},
          {"held_out", held},
          {"in_sample",
           {{"candidate", candidates[in_sample].name},
            {"objective", finiteOrNull(obj_all / static_cast<double>(ncase))},
            {"predictions", insample_preds}}}};
}

std::string heldOutMarkdown(const json& r) {
  std::ostringstream o;
  auto f = [](const json& v) { return v.is_null() ? std::string("-") : sig(v.get<double>(), 3); };
  o << "# Held-out field validation: " << r["name"].get<std::string>() << "\n\n"
    << "Engine model " << r["model_version"].get<std::string>() << ". Objective `" << r["objective"].get<std::string>()
    << "` over " << r["candidates"].size() << " candidate sets, " << r["selection_seeds"] << " seeds per case to choose; "
    << r["prediction_seeds"] << " fresh seeds per case to predict. Each case is predicted by the set chosen on the other cases "
    << "(held-out); the set chosen on all cases (in-sample) is shown below it, never instead. A set is scored on its ok "
    << "runs and is not eligible on a case where more than " << f(json(100.0 * r.value("max_failed_share", 0.0)))
    << " % of them failed (failed runs in brackets below).\n\n";
  auto table = [&](const json& preds, bool held) {
    o << "| case | set" << (held ? " (chosen on)" : "")
      << " | count: measured | mean | median | 10-90 % | measured at percentile | "
      << "largest m3: measured | median | 10-90 % | percentile |\n|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const auto& p : preds) {
      const auto& c = p["count"];
      const auto& l = p["largest_m3"];
      o << "| " << p["case"].get<std::string>();
      if (p.value("failed_runs", std::size_t{0}) > 0) o << " (" << p["failed_runs"].get<std::size_t>() << " failed)";
      o << " | " << p["candidate"].get<std::string>();
      if (held) {
        o << " (";
        for (std::size_t i = 0; i < p["training_cases"].size(); ++i)
          o << (i ? ", " : "") << p["training_cases"][i].get<std::string>();
        o << ")";
      }
      o << " | " << f(c["measured"]) << " | " << f(c["mean"]) << " | " << f(c["median"]) << " | " << f(c["p10"]) << "-"
        << f(c["p90"]) << " | " << f(c["measured_percentile"]) << " | " << f(l["measured"]) << " | " << f(l["median"]) << " | "
        << f(l["p10"]) << "-" << f(l["p90"]) << " | " << f(l["measured_percentile"]) << " |\n";
    }
  };
  o << "## Held-out (each case predicted by a set it did not help choose)\n\n";
  table(r["held_out"], true);
  o << "\n## In-sample (one set chosen on all cases: " << r["in_sample"]["candidate"].get<std::string>() << ")\n\n";
  table(r["in_sample"]["predictions"], false);
  o << "\n## Selection errors (|ln(simulated / measured)| per case)\n\n| candidate |";
  for (const auto& p : r["held_out"]) o << " " << p["case"].get<std::string>() << " |";
  o << " mean |\n|---|";
  for (std::size_t i = 0; i < r["held_out"].size(); ++i) o << "---|";
  o << "---|\n";
  for (const auto& s : r["selection"]) {
    o << "| " << s["candidate"].get<std::string>() << " |";
    for (std::size_t i = 0; i < s["case_errors"].size(); ++i) {
      o << " " << f(s["case_errors"][i]);
      if (s.contains("case_failed_runs") && s["case_failed_runs"][i].get<std::size_t>() > 0)
        o << " (" << s["case_failed_runs"][i].get<std::size_t>() << " failed)";
      o << " |";
    }
    o << " " << f(s["objective_all"]) << " |\n";
  }
  return o.str();
}

std::vector<std::filesystem::path> writeHeldOutFiles(const json& r, const std::filesystem::path& dir) {
  std::vector<std::filesystem::path> files{dir / "held_out.json", dir / "held_out.md", dir / "held_out.dat", dir / "held_out.gp"};
  writeTextFile(files[0], r.dump(2) + "\n");
  writeTextFile(files[1], heldOutMarkdown(r));
  // One row per case and kind: x, measured, p10, median, p90 for the count and the largest fragment.
  std::ostringstream dat;
  dat << "# case_index kind(0 held-out, 1 in-sample) count_measured count_p10 count_median count_p90 largest_measured "
         "largest_p10 "
         "largest_median largest_p90 case\n";
  auto row = [&](std::size_t i, int kind, const json& p) {
    auto v = [](const json& x) { return x.is_null() ? std::string("nan") : num(x.get<double>()); };
    const auto& c = p["count"];
    const auto& l = p["largest_m3"];
    dat << i << " " << kind << " " << v(c["measured"]) << " " << v(c["p10"]) << " " << v(c["median"]) << " " << v(c["p90"]) << " "
        << v(l["measured"]) << " " << v(l["p10"]) << " " << v(l["median"]) << " " << v(l["p90"]) << " "
        << p["case"].get<std::string>() << "\n";
  };
  for (std::size_t i = 0; i < r["held_out"].size(); ++i) row(i, 0, r["held_out"][i]);
  for (std::size_t i = 0; i < r["in_sample"]["predictions"].size(); ++i) row(i, 1, r["in_sample"]["predictions"][i]);
  writeTextFile(files[2], dat.str());
  const std::string data = std::filesystem::absolute(files[2]).string();
  std::ostringstream gp;
  gp << "# Predicted distributions (10-90 % bar, median point) against the measured value (star), per case.\n"
     << "set terminal pngcairo size 1200,500 noenhanced\nset output '" << std::filesystem::absolute(dir / "held_out.png").string()
     << "'\nset multiplot layout 1,2 title 'Held-out validation, " << r["name"].get<std::string>() << ", engine model "
     << r["model_version"].get<std::string>() << " (" << r["prediction_seeds"]
     << " fresh seeds per case)'\nset key top left\nset xrange [-0.5:" << r["held_out"].size() << "-0.5]\nset grid y\n"
     << "set xtics (";
  for (std::size_t i = 0; i < r["held_out"].size(); ++i)
    gp << (i ? ", " : "") << "'" << r["held_out"][i]["case"].get<std::string>() << "' " << i;
  gp << ")\nset title 'fragments above the smallest measured volume'\nset ylabel 'count'\n"
     << "plot '" << data << "' u ($1-0.1):($2==0?$5:1/0):4:6 w yerrorbars lw 2 t 'held-out (10-90 %, median)', \\\n"
     << "     '' u ($1+0.1):($2==1?$5:1/0):4:6 w yerrorbars lw 1 dt 2 t 'in-sample', \\\n"
     << "     '' u 1:($2==0?$3:1/0) w p pt 3 ps 2 lc rgb 'black' t 'measured'\n"
     << "set title 'largest fragment'\nset ylabel 'volume (m^3)'\nset logscale y\n"
     << "plot '" << data << "' u ($1-0.1):($2==0?$9:1/0):8:10 w yerrorbars lw 2 t 'held-out (10-90 %, median)', \\\n"
     << "     '' u ($1+0.1):($2==1?$9:1/0):8:10 w yerrorbars lw 1 dt 2 t 'in-sample', \\\n"
     << "     '' u 1:($2==0?$7:1/0) w p pt 3 ps 2 lc rgb 'black' t 'measured'\nunset multiplot\n";
  writeTextFile(files[3], gp.str());
  if (runGnuplot(files[3])) files.push_back(dir / "held_out.png");
  return files;
}

}  // namespace rocksweep::studies
