#include <rocksweep/studies/held_out.hpp>

#include <rocksweep/common/input_error.hpp>
#include <rocksweep/common/json_validation.hpp>
#include <rocksweep/common/scene_facts.hpp>
#include <rocksweep/engine/simulate.hpp>
#include <rocksweep/engine/version.hpp>
#include <rocksweep/studies/field_validation.hpp>
#include <rocksweep/studies/parallel_runs.hpp>
#include <rocksweep/studies/report_files.hpp>
#include <rocksweep/studies/run_cache.hpp>
#include <rocksweep/studies/run_metrics.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <mutex>
#include <optional>
#include <set>

namespace rocksweep::studies {
namespace {

using common::InputError;
using nlohmann::json;

constexpr double kInfinity = std::numeric_limits<double>::infinity();
constexpr std::size_t kNoCandidate = std::numeric_limits<std::size_t>::max();

json::json_pointer pointer(const std::string& dotted) {
  std::string p = "/" + dotted;
  std::replace(p.begin(), p.end(), '.', '/');
  return json::json_pointer(p);
}

json finiteOrNull(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

// One run to do: a set on a case with a seed, and where its outcome goes.
struct Job {
  json set;
  std::size_t case_index = 0;
  std::uint64_t seed = 0;
  std::string group;
  RunOutcome* out = nullptr;
};

// A choice and what it was made on: a held-out split (the case it predicts) or the in-sample one.
struct Split {
  std::optional<std::size_t> held_out;
  std::vector<std::size_t> training;
  Choice choice;
};

bool extendable(const GridAxis& axis) {
  if (axis.values.size() < 2) return false;
  return std::all_of(axis.values.begin(), axis.values.end(), [](const json& v) { return v.is_number(); });
}

// The value one step past an edge (low: before the first, else after the last).
double stepPast(const GridAxis& axis, bool low) {
  const double a = axis.values[low ? 0 : axis.values.size() - 1].get<double>();
  const double b = axis.values[low ? 1 : axis.values.size() - 2].get<double>();
  return axis.log_spacing ? a * (a / b) : a + (a - b);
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

std::vector<Candidate> expandGrid(const std::vector<GridAxis>& grid) {
  std::vector<Candidate> out;
  std::vector<std::size_t> index(grid.size(), 0);
  for (bool more = !grid.empty(); more;) {
    Candidate c;
    c.set = json::object();
    for (std::size_t a = 0; a < grid.size(); ++a) c.set[grid[a].path] = grid[a].values[index[a]];
    // Named in the grid's axis order (a json object iterates its keys sorted).
    for (std::size_t a = 0; a < grid.size(); ++a)
      c.name += (a ? ", " : "") + grid[a].path + "=" + grid[a].values[index[a]].dump();
    out.push_back(std::move(c));
    more = false;
    for (std::size_t a = grid.size(); a-- > 0;) {
      if (++index[a] < grid[a].values.size()) {
        more = true;
        break;
      }
      index[a] = 0;
    }
  }
  return out;
}

Choice chooseOnTraining(const std::vector<std::vector<double>>& training) {
  if (training.empty()) throw std::invalid_argument("chooseOnTraining: no choosing case");
  const std::size_t n = training.front().size();
  Choice ch;
  ch.winner = kNoCandidate;
  double best = kInfinity, second = kInfinity;
  for (std::size_t c = 0; c < n; ++c) {
    double s = 0;
    for (const auto& errors : training) s += errors.at(c);
    s /= static_cast<double>(training.size());
    if (!std::isfinite(s)) continue;
    if (s < best) {
      second = best, ch.runner_up = ch.winner;
      best = s, ch.winner = c;
    } else if (s < second) {
      second = s, ch.runner_up = c;
    }
  }
  if (ch.winner == kNoCandidate)
    throw std::runtime_error(
        "no candidate set is eligible on the choosing cases (on one of them each failed too often or fragmented too rarely)");
  ch.objective = best;
  ch.runner_up_objective = second;
  ch.margin = second - best;
  return ch;
}

json runHeldOut(const json& file, const Protocol& protocol, const HeldOutOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  const json& cases = file.at("cases");
  const json& base = file.at("base_scene");
  const std::size_t ncase = cases.size();
  if (ncase < 2) throw InputError("$.cases", "a held-out validation needs at least 2 cases (one predicted, the others choosing)");
  const std::string where = protocol.file.empty() ? std::string("protocol") : "protocol " + protocol.file;

  // Every scene is checked before anything runs: a bad candidate key is refused with its path.
  auto checkSet = [&](const json& set, const std::string& what, const std::string& path) {
    for (std::size_t i = 0; i < ncase; ++i) {
      const json scene = heldOutCaseScene(base, set, cases[i], 0);
      try {
        common::validateAgainstSchema(scene, "scene");
      } catch (const InputError& e) {
        throw InputError(path, where + ": " + what + " on case " + cases[i].at("name").get<std::string>() + ": " + e.what());
      }
      const double d_min = resolvedFragmentSize_m(scene);
      const double d_count = common::equivalentDiameter_m(cases[i].at("min_measured_volume_m3").get<double>());
      if (d_min > d_count)
        throw InputError("$.cases[" + std::to_string(i) + "].min_measured_volume_m3",
                         what + " resolves fragments only down to " + num(d_min) + " m, above the counting threshold's " +
                             num(d_count) + " m");
    }
  };
  std::vector<GridAxis> grid = protocol.grid;
  std::vector<Candidate> candidates = expandGrid(grid);
  for (const Candidate& c : candidates) checkSet(c.set, "candidate '" + c.name + "'", "$.grid");
  if (protocol.lab_set) checkSet(protocol.lab_set->set, "lab set '" + protocol.lab_set->name + "'", "$.lab_set.set");
  double d_min_fraction = 0.0;
  if (protocol.resolution_seeds > 0) {
    const json* b = base.contains("breakage") ? &base.at("breakage") : nullptr;
    if (!b || !b->contains("d_min_fraction"))
      throw InputError("$.base_scene.breakage.d_min_fraction",
                       where + " asks for the resolution check at half of it ($.resolution): state it in the base scene");
    d_min_fraction = b->at("d_min_fraction").get<double>();
    json half = candidates.front().set;
    half["breakage.d_min_fraction"] = d_min_fraction / 2;
    checkSet(half, "the resolution check at half d_min_fraction", "$.resolution");
  }

  const auto engine_run = options.run ? options.run : [](const json& s) { return engine::runScene(s); };
  const double share = protocol.fragmented_share;
  std::optional<RunCache> cache;
  if (!options.cache.empty()) cache.emplace(options.cache, options.cache_option);
  const std::string commit = options.source_commit.empty() ? std::string("unknown") : options.source_commit;
  std::mutex progress_mutex;
  std::size_t total = 0;
  double cpu_total = 0.0;
  std::size_t runs_total = 0, cached_runs = 0;
  std::map<std::string, std::size_t> run_commits;  // source commit -> runs it did
  auto runJobs = [&](std::vector<Job>& jobs) {
    total += jobs.size();
    auto tell = [&](std::size_t k, bool finished, bool failed, bool cached) {
      if (!options.progress) return;
      const std::lock_guard lock(progress_mutex);
      options.progress({std::to_string(runs_total + k), jobs[k].group, finished, failed, total, cached});
    };
    // With a cache, a job of the same key as an earlier one of the batch (e.g. a lab set equal to
    // a candidate) is not run beside it but takes its outcome afterwards, as from the cache.
    std::vector<std::string> keys(cache ? jobs.size() : 0);
    std::vector<std::size_t> first(jobs.size());
    std::map<std::string, std::size_t> seen;
    for (std::size_t k = 0; k < jobs.size(); ++k) {
      first[k] = k;
      if (!cache) continue;
      keys[k] = runCacheKey(heldOutCaseScene(base, jobs[k].set, cases[jobs[k].case_index], jobs[k].seed),
                            cases[jobs[k].case_index], share);
      first[k] = seen.emplace(keys[k], k).first->second;
    }
    // Every lookup before the first run, so the progress knows at once how many are left to run.
    std::vector<std::string> ran_by(jobs.size());
    std::vector<char> from_cache(jobs.size(), 0);
    for (std::size_t k = 0; cache && k < jobs.size(); ++k)
      if (first[k] == k)
        if (auto hit = cache->find(keys[k])) {
          *jobs[k].out = std::move(hit->outcome);
          ran_by[k] = std::move(hit->source_commit);
          from_cache[k] = 1;
          tell(k, true, !jobs[k].out->ok, true);
        }
    forEachIndex(jobs.size(), std::max(1u, options.workers), [&](std::size_t k) {
      if (first[k] != k || from_cache[k]) return;
      Job& j = jobs[k];
      tell(k, false, false, false);
      const double c0 = threadCpuSeconds();
      const json result = engine_run(heldOutCaseScene(base, j.set, cases[j.case_index], j.seed));
      *j.out = outcomeOf(result, cases[j.case_index], share, threadCpuSeconds() - c0);
      if (cache) cache->put(keys[k], *j.out, commit);
      ran_by[k] = commit;
      tell(k, true, !j.out->ok, false);
    });
    for (std::size_t k = 0; k < jobs.size(); ++k) {
      if (first[k] != k) {
        *jobs[k].out = *jobs[first[k]].out;
        ran_by[k] = ran_by[first[k]];
        from_cache[k] = 1;
        tell(k, true, !jobs[k].out->ok, true);
      }
      cached_runs += from_cache[k] ? 1 : 0;
      ++run_commits[ran_by[k]];
    }
    runs_total += jobs.size();
    for (const Job& j : jobs) cpu_total += j.out->cpu_s;
  };

  // Selection runs: sel[candidate][case][seed]. Candidates only ever get appended (extensions).
  std::vector<std::vector<std::vector<RunOutcome>>> sel;
  std::vector<std::vector<double>> errors;  // [candidate][case]
  json selection = json::array();
  auto runSelection = [&](std::size_t from) {
    std::vector<Job> jobs;
    for (std::size_t c = from; c < candidates.size(); ++c) {
      sel.emplace_back(ncase, std::vector<RunOutcome>(protocol.selection.per_case));
      for (std::size_t i = 0; i < ncase; ++i)
        for (std::size_t s = 0; s < protocol.selection.per_case; ++s)
          jobs.push_back({candidates[c].set, i, protocol.seed(protocol.selection, i, s),
                          "select " + std::to_string(c) + "/" + std::to_string(i), nullptr});
    }
    std::size_t k = 0;
    for (std::size_t c = from; c < candidates.size(); ++c)
      for (std::size_t i = 0; i < ncase; ++i)
        for (std::size_t s = 0; s < protocol.selection.per_case; ++s) jobs[k++].out = &sel[c][i][s];
    runJobs(jobs);
    for (std::size_t c = from; c < candidates.size(); ++c) {
      errors.emplace_back(ncase);
      json errs = json::array(), failed = json::array(), fragmented = json::array();
      for (std::size_t i = 0; i < ncase; ++i) {
        const CaseSummary s = summariseCase(sel[c][i], cases[i]);
        errors[c][i] = givenFragmentationError(s, cases[i], protocol.max_failed_share, protocol.min_fragmented_runs);
        errs.push_back(finiteOrNull(errors[c][i]));
        failed.push_back(s.failed);
        fragmented.push_back(s.fragmented);
      }
      double all = 0;
      for (double e : errors[c]) all += e;
      selection.push_back({{"candidate", candidates[c].name},
                           {"set", candidates[c].set},
                           {"case_errors", errs},
                           {"case_failed_runs", failed},
                           {"case_fragmented_runs", fragmented},
                           {"runs_per_case", protocol.selection.per_case},
                           {"objective_all", finiteOrNull(all / static_cast<double>(ncase))}});
    }
  };
  // Each split chooses on the columns of its training cases only: the held-out case's errors are
  // not in what chooseOnTraining receives.
  auto chooseAll = [&] {
    std::vector<Split> splits;
    for (std::size_t h = 0; h <= ncase; ++h) {
      Split s;
      if (h < ncase) s.held_out = h;
      std::vector<std::vector<double>> training;
      for (std::size_t i = 0; i < ncase; ++i) {
        if (i == h) continue;
        s.training.push_back(i);
        std::vector<double> column(candidates.size());
        for (std::size_t c = 0; c < candidates.size(); ++c) column[c] = errors[c][i];
        training.push_back(std::move(column));
      }
      s.choice = chooseOnTraining(training);
      splits.push_back(std::move(s));
    }
    return splits;  // the last is the in-sample choice (all cases)
  };
  auto splitLabel = [&](const Split& s) {
    return s.held_out ? "split " + cases[*s.held_out].at("name").get<std::string>() : std::string("all cases");
  };

  runSelection(0);
  // The grid must bracket every winner: extend a side a winner sits on, then choose again.
  json extensions = json::array();
  std::map<std::pair<std::size_t, bool>, std::string> closed;  // (axis, low side) -> why it cannot extend
  std::vector<Split> splits = chooseAll();
  for (std::size_t round = 0; round < protocol.max_extension_rounds; ++round) {
    std::map<std::pair<std::size_t, bool>, std::vector<std::string>> needs;
    for (const Split& s : splits)
      for (std::size_t a = 0; a < grid.size(); ++a) {
        if (!extendable(grid[a])) continue;
        const json& v = candidates[s.choice.winner].set.at(grid[a].path);
        if (v == grid[a].values.front()) needs[{a, true}].push_back(splitLabel(s));
        if (v == grid[a].values.back()) needs[{a, false}].push_back(splitLabel(s));
      }
    bool added = false;
    for (const auto& [side, by] : needs) {
      if (closed.count(side)) continue;
      GridAxis& axis = grid[side.first];
      const json value = stepPast(axis, side.second);
      json probe = candidates[splits.back().choice.winner].set;
      probe[axis.path] = value;
      json ext = {{"round", round + 1},
                  {"path", axis.path},
                  {"side", side.second ? "low" : "high"},
                  {"value", value},
                  {"triggered_by", by}};
      try {
        checkSet(probe, "extension " + axis.path + "=" + value.dump(), "$.grid");
      } catch (const InputError& e) {
        closed[side] = std::string("cannot extend: ") + e.what();
        ext["added"] = false;
        ext["reason"] = closed[side];
        extensions.push_back(std::move(ext));
        continue;
      }
      if (side.second)
        axis.values.insert(axis.values.begin(), value);
      else
        axis.values.push_back(value);
      ext["added"] = true;
      extensions.push_back(std::move(ext));
      added = true;
    }
    if (!added) break;
    const std::size_t from = candidates.size();
    for (Candidate& c : expandGrid(grid))
      if (std::none_of(candidates.begin(), candidates.end(), [&](const Candidate& o) { return o.set == c.set; }))
        candidates.push_back(std::move(c));
    runSelection(from);
    splits = chooseAll();
  }

  // Predictions with fresh seeds, each (set, case) pair run once: the split winners, the
  // in-sample winner, the lab set, and the in-sample winner at half d_min_fraction.
  const std::size_t in_sample = splits.back().choice.winner;
  const std::size_t kLab = candidates.size(), kHalf = candidates.size() + 1;
  std::map<std::pair<std::size_t, std::size_t>, std::vector<RunOutcome>> pred;
  std::vector<Job> jobs;
  auto setOf = [&](std::size_t c) {
    if (c == kLab) return protocol.lab_set->set;
    if (c == kHalf) {
      json s = candidates[in_sample].set;
      s["breakage.d_min_fraction"] = d_min_fraction / 2;
      return s;
    }
    return candidates[c].set;
  };
  auto want = [&](std::size_t c, std::size_t h, std::size_t seeds) {
    auto& v = pred[{c, h}];
    if (!v.empty()) return;
    v.resize(seeds);
  };
  for (std::size_t h = 0; h < ncase; ++h) {
    want(splits[h].choice.winner, h, protocol.prediction.per_case);
    want(in_sample, h, protocol.prediction.per_case);
    if (protocol.lab_set) want(kLab, h, protocol.lab_set_seeds);
    if (protocol.resolution_seeds > 0) want(kHalf, h, protocol.resolution_seeds);
  }
  for (auto& [key, v] : pred)
    for (std::size_t s = 0; s < v.size(); ++s)
      jobs.push_back({setOf(key.first), key.second, protocol.seed(protocol.prediction, key.second, s),
                      "predict " + std::to_string(key.first) + "/" + std::to_string(key.second), &v[s]});
  const double cpu_selection = cpu_total;
  runJobs(jobs);

  auto prediction = [&](std::size_t c, std::size_t h, std::size_t first_n) {
    std::vector<RunOutcome> runs = pred.at({c, h});
    runs.resize(std::min(first_n, runs.size()));
    json p = caseSummaryJson(summariseCase(runs, cases[h]));
    p["case"] = cases[h].at("name");
    p["candidate"] = c == kLab ? protocol.lab_set->name : c == kHalf ? candidates[in_sample].name : candidates[c].name;
    return p;
  };
  auto splitJson = [&](const Split& s) {
    json training = json::array();
    for (auto i : s.training) training.push_back(cases[i].at("name"));
    json on_edge = json::array();
    for (std::size_t a = 0; a < grid.size(); ++a) {
      if (!extendable(grid[a])) continue;
      const json& v = candidates[s.choice.winner].set.at(grid[a].path);
      for (bool low : {true, false}) {
        if (v != (low ? grid[a].values.front() : grid[a].values.back())) continue;
        const auto why = closed.find({a, low});
        on_edge.push_back({{"path", grid[a].path},
                           {"side", low ? "low" : "high"},
                           {"value", v},
                           {"reason", why != closed.end() ? why->second
                                                          : "extension rounds exhausted (max_rounds " +
                                                                std::to_string(protocol.max_extension_rounds) + ")"}});
      }
    }
    const bool runner = s.choice.runner_up != kNoCandidate;
    return json{{"held_out_case", s.held_out ? cases[*s.held_out].at("name") : json(nullptr)},
                {"training_cases", training},
                {"winner", candidates[s.choice.winner].name},
                {"objective", finiteOrNull(s.choice.objective)},
                {"runner_up", runner ? json(candidates[s.choice.runner_up].name) : json(nullptr)},
                {"runner_up_objective", runner ? finiteOrNull(s.choice.runner_up_objective) : json(nullptr)},
                {"margin", runner ? finiteOrNull(s.choice.margin) : json(nullptr)},
                {"on_edge", on_edge}};
  };
  json held = json::array(), insample_preds = json::array(), lab = json::array(), split_json = json::array();
  bool all_inside = true;
  for (const Split& s : splits) {
    split_json.push_back(splitJson(s));
    all_inside = all_inside && split_json.back()["on_edge"].empty();
  }
  for (std::size_t h = 0; h < ncase; ++h) {
    json p = prediction(splits[h].choice.winner, h, protocol.prediction.per_case);
    p["training_cases"] = split_json[h]["training_cases"];
    p["training_objective"] = split_json[h]["objective"];
    p["margin"] = split_json[h]["margin"];
    held.push_back(std::move(p));
    insample_preds.push_back(prediction(in_sample, h, protocol.prediction.per_case));
    if (protocol.lab_set) lab.push_back(prediction(kLab, h, protocol.lab_set_seeds));
  }
  json resolution = nullptr;
  if (protocol.resolution_seeds > 0) {
    json rc = json::array();
    for (std::size_t h = 0; h < ncase; ++h)
      rc.push_back({{"case", cases[h].at("name")},
                    {"at_d_min", prediction(in_sample, h, protocol.resolution_seeds)},
                    {"at_half_d_min", prediction(kHalf, h, protocol.resolution_seeds)}});
    resolution = {{"candidate", candidates[in_sample].name},
                  {"d_min_fraction", d_min_fraction},
                  {"half_d_min_fraction", d_min_fraction / 2},
                  {"seeds_per_case", protocol.resolution_seeds},
                  {"cases", rc}};
  }
  json cand = json::array();
  for (const auto& c : candidates) cand.push_back({{"name", c.name}, {"set", c.set}});
  json final_grid = json::array();
  for (const auto& a : grid) final_grid.push_back({{"path", a.path}, {"values", a.values}});
  json notes = json::array();
  if (protocol.prediction.per_case < protocol.min_prediction_seeds)
    notes.push_back("SMOKE RUN: " + std::to_string(protocol.prediction.per_case) + " prediction seeds per case, below the " +
                    std::to_string(protocol.min_prediction_seeds) + " a registered validation needs: not a result");
  if (!all_inside) notes.push_back("a winner sits on the grid's edge after the protocol's extensions (see splits[].on_edge)");
  json cost = json::array();
  double cpu_half = 0;
  for (std::size_t h = 0; h < ncase; ++h) {
    double cpu = 0;
    std::size_t n = 0;
    for (const auto& [key, v] : pred) {
      if (key.second != h) continue;
      for (const auto& r : v) {
        if (key.first == kHalf) {
          cpu_half += r.cpu_s;
        } else {
          cpu += r.cpu_s;
          ++n;
        }
      }
    }
    for (const auto& per_candidate : sel)
      for (const auto& r : per_candidate[h]) cpu += r.cpu_s, ++n;
    cost.push_back(
        {{"case", cases[h].at("name")}, {"runs", n}, {"cpu_s", cpu}, {"cpu_s_per_run", n ? cpu / static_cast<double>(n) : 0.0}});
  }
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return {
      {"format", 2},
      {"name", file.value("name", std::string("validation"))},
      {"model_version", engine::kModelVersion},
      {"source_commit", options.source_commit.empty() ? std::string("unknown") : options.source_commit},
      {"protocol",
       {{"file", protocol.file},
        {"sha256", protocol.sha256},
        {"name", protocol.name},
        {"registered", protocol.registered},
        {"document", protocol.document}}},
      {"objective", protocol.objective},
      {"fragmented_share", share},
      {"max_failed_share", protocol.max_failed_share},
      {"min_fragmented_runs", protocol.min_fragmented_runs},
      {"selection_seeds", protocol.selection.per_case},
      {"prediction_seeds", protocol.prediction.per_case},
      {"registration_rules_met", notes.empty()},
      {"notes", notes},
      {"incidence_note",
       "Table 3 says nothing about incidence (the share of rockfalls that fragmented): its inventories are of "
       "rockfalls that did. The incidence is reported with its 95 % Wilson interval and enters no objective."},
      {"grid", {{"registered", protocol.document.at("grid")}, {"final", final_grid}, {"extensions", extensions}}},
      {"candidates", cand},
      {"selection", selection},
      {"splits", split_json},
      {"held_out", held},
      {"in_sample",
       {{"candidate", candidates[in_sample].name},
        {"objective", finiteOrNull(splits.back().choice.objective)},
        {"predictions", insample_preds}}},
      {"lab_set", protocol.lab_set ? json{{"name", protocol.lab_set->name}, {"set", protocol.lab_set->set}, {"predictions", lab}}
                                   : json(nullptr)},
      {"resolution", resolution},
      {"cost",
       {{"wall_s", wall_s},
        {"cpu_s", cpu_total},
        {"selection_cpu_s", cpu_selection},
        {"runs", runs_total},
        {"half_d_min_cpu_s", cpu_half},
        {"cached_runs", cached_runs},
        {"run_commits", run_commits},
        {"cases", cost}}}};
}

}  // namespace rocksweep::studies
