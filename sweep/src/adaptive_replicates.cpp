#include <rocksweep/sweep/adaptive_replicates.hpp>

#include <rocksweep/results/job_metrics.hpp>
#include <rocksweep/results/job_record.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace rocksweep::sweep {
namespace {

std::optional<nlohmann::json> parseObject(const std::string& text) {
  auto j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return std::nullopt;
  return j;
}

}  // namespace

std::optional<double> replicateQuantity(const std::string& quantity, const nlohmann::json& scene, const nlohmann::json& result) {
  if (!result.is_object() || result.value("status", std::string("ok")) != "ok") return std::nullopt;
  if (quantity.rfind("result.", 0) == 0) {
    const auto it = result.find(quantity.substr(7));
    if (it == result.end() || !it->is_number()) return std::nullopt;
    return it->get<double>();
  }
  try {
    const auto rec = results::makeJobRecord("", scene, nullptr, result);
    if (!rec) return std::nullopt;
    const auto m = results::computeJobMetrics(*rec, results::UltimateCurve{});
    if (quantity == "br") return m.breakage.relative_breakage;
    if (quantity == "d50_m") return m.d50_m;
    if (quantity == "h_over_d50") return m.characteristic_length;
    if (quantity == "n_fragments") return static_cast<double>(m.n_fragments);
    if (quantity == "largest_fragment_fraction") return m.largest_fragment_fraction;
  } catch (const std::exception&) {
    // A result the charts cannot read either gives no value (it counts like a failed replicate).
  }
  return std::nullopt;
}

double standardError(const std::vector<double>& values) {
  const auto n = values.size();
  if (n < 2) return std::numeric_limits<double>::infinity();
  double mean = 0;
  for (double v : values) mean += v;
  mean /= static_cast<double>(n);
  double ss = 0;
  for (double v : values) ss += (v - mean) * (v - mean);
  return std::sqrt(ss / static_cast<double>(n - 1)) / std::sqrt(static_cast<double>(n));
}

std::int64_t replicatesNeeded(const ReplicateTarget& t, std::int64_t finished, const std::vector<double>& values) {
  if (finished < t.min) return t.min;
  const double se = standardError(values);
  if (values.size() >= 2 && se <= t.standard_error) return finished;
  if (finished >= t.max) return finished;
  std::int64_t want = finished + 1;
  if (values.size() >= 2) {
    const double m = static_cast<double>(values.size());
    const double s = se * std::sqrt(m);
    const double estimate = std::ceil((s / t.standard_error) * (s / t.standard_error) * static_cast<double>(finished) / m);
    if (estimate > static_cast<double>(want))
      want = estimate >= static_cast<double>(2 * finished) ? 2 * finished : static_cast<std::int64_t>(estimate);
  }
  return std::min(want, t.max);
}

const PlannedJob& AdaptiveJobSource::replicate(std::size_t p, std::int64_t r) {
  auto [it, inserted] = jobs_.try_emplace({p, r});
  if (inserted) {
    it->second = plan_.make_replicate(p, r);
    where_[it->second.job_id] = {p, r};
  }
  return it->second;
}

AdaptiveJobSource::AdaptiveJobSource(const SweepPlan& plan, Store& store, std::int64_t sweep_id, bool retry_failed)
    : plan_(plan), sweep_id_(sweep_id), points_(plan.points.size()) {
  const ReplicateTarget& t = *plan.adaptive;
  std::vector<std::size_t> mine;  // the points of this plan (all, or one shard's)
  for (const auto& j : plan.jobs)
    if (mine.empty() || mine.back() != j.point) mine.push_back(j.point);
  // What the store already holds of every replicate a point could get (this sweep's or another's).
  std::vector<std::string> ids;
  for (auto p : mine)
    for (std::int64_t r = 0; r < t.max; ++r) ids.push_back(replicate(p, r).job_id);
  for (const auto& [id, row] : store.statesAndResults(ids)) {
    const auto& [state, result] = row;
    if (state == "done" || (state == "failed" && !retry_failed)) {
      Known k{state, std::nullopt};
      if (state == "done" && result)
        if (auto res = parseObject(*result)) k.value = replicateQuantity(t.quantity, jobs_.at(where_.at(id)).scene, *res);
      known_[id] = k;
    }
  }
  std::vector<JobEvent> links;
  for (auto p : mine) {
    Point& pt = points_[p];
    pt.target = t.min;
    for (std::int64_t r = 0; r < t.min; ++r) {
      const auto& job = replicate(p, r);
      if (known_.count(job.job_id)) continue;
      queue_.push_back({job.job_id, job.scene_json});
      pt.outstanding.insert(job.job_id);
    }
    if (!pt.outstanding.empty()) continue;
    for (auto& added : decide(p)) {
      JobEvent e;
      e.kind = JobEvent::Kind::Added;
      e.job_id = added.job_id;
      e.added = std::move(added);
      links.push_back(std::move(e));
    }
  }
  store.apply(links);  // replicates an interrupted run had decided on (or another sweep ran)
  queued_total_ = queue_.size();
}

std::vector<NewJob> AdaptiveJobSource::decide(std::size_t p) {
  const ReplicateTarget& t = *plan_.adaptive;
  std::vector<NewJob> out;
  Point& pt = points_[p];
  while (pt.outstanding.empty()) {
    std::vector<double> values;
    for (std::int64_t r = 0; r < pt.target; ++r)
      if (const auto& k = known_.at(replicate(p, r).job_id); k.value) values.push_back(*k.value);
    const std::int64_t need = replicatesNeeded(t, pt.target, values);
    if (need <= pt.target) break;
    for (std::int64_t r = pt.target; r < need; ++r) {
      const auto& job = replicate(p, r);
      out.push_back({sweep_id_, job.job_id, job.scene_json, job.params.dump(), job.derived.dump(), job.seed});
      if (known_.count(job.job_id)) continue;  // finished before, in another sweep of this store
      queue_.push_back({job.job_id, job.scene_json});
      pt.outstanding.insert(job.job_id);
      ++queued_total_;
    }
    pt.target = need;
  }
  return out;
}

std::optional<QueuedJob> AdaptiveJobSource::next() {
  if (head_ >= queue_.size()) return std::nullopt;
  return queue_[head_++];
}

bool AdaptiveJobSource::exhausted() const {
  if (head_ < queue_.size()) return false;
  for (const auto& pt : points_)
    if (!pt.outstanding.empty()) return false;
  return true;
}

std::vector<NewJob> AdaptiveJobSource::finished(const JobOutcome& outcome) {
  const auto w = where_.find(outcome.job_id);
  if (w == where_.end()) return {};
  const std::size_t p = w->second.first;
  Known k{outcome.failed ? "failed" : "done", std::nullopt};
  if (!outcome.failed)
    if (auto res = parseObject(outcome.result_json))
      k.value = replicateQuantity(plan_.adaptive->quantity, jobs_.at(w->second).scene, *res);
  known_[outcome.job_id] = k;
  points_[p].outstanding.erase(outcome.job_id);
  return points_[p].outstanding.empty() ? decide(p) : std::vector<NewJob>{};
}

nlohmann::json replicatePrecision(Store& store, std::int64_t sweep_id, const std::string& spec_json) {
  const auto spec = parseObject(spec_json);
  if (!spec || !spec->contains("replicates") || !(*spec)["replicates"].is_object()) return nullptr;
  const auto& r = (*spec)["replicates"];
  ReplicateTarget t{r.value("min", std::int64_t{2}), r.value("max", std::int64_t{2}),
                    r["target"].value("quantity", std::string()), r["target"].value("standard_error", 0.0)};
  struct Group {
    nlohmann::json params;
    std::int64_t jobs = 0, finished = 0;
    std::vector<double> values;
  };
  std::map<std::string, Group> groups;
  for (const auto& j : store.sweepJobs(sweep_id)) {
    auto params = parseObject(j.params_json).value_or(nlohmann::json::object());
    params.erase("replicate");
    Group& g = groups[params.dump()];
    g.params = params;
    ++g.jobs;
    if (j.state == "done" || j.state == "failed") ++g.finished;
    if (j.state == "done" && j.result_json)
      if (auto res = parseObject(*j.result_json); res)
        if (auto scene = parseObject(j.scene_json))
          if (auto v = replicateQuantity(t.quantity, *scene, *res)) g.values.push_back(*v);
  }
  nlohmann::json out = {{"quantity", t.quantity},
                        {"standard_error", t.standard_error},
                        {"min", t.min},
                        {"max", t.max},
                        {"points", groups.size()},
                        {"met", 0},
                        {"short", nlohmann::json::array()}};
  int met = 0;
  for (const auto& [key, g] : groups) {
    const double se = standardError(g.values);
    if (g.values.size() >= 2 && se <= t.standard_error) {
      ++met;
      continue;
    }
    out["short"].push_back({{"params", g.params},
                            {"replicates", g.jobs},
                            {"finished", g.finished},
                            {"values", g.values.size()},
                            {"standard_error", std::isfinite(se) ? nlohmann::json(se) : nlohmann::json(nullptr)},
                            {"at_max", g.finished >= t.max}});
  }
  out["met"] = met;
  return out;
}

}  // namespace rocksweep::sweep
