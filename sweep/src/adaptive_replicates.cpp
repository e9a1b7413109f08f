#include <rocksweep/sweep/adaptive_replicates.hpp>

#include <rocksweep/results/job_metrics.hpp>
#include <rocksweep/results/interval.hpp>
#include <rocksweep/results/job_record.hpp>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>

namespace rocksweep::sweep {
namespace {

std::optional<nlohmann::json> parseObject(const std::string& text) {
  auto j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return std::nullopt;
  return j;
}

}  // namespace

ReplicateOutcome replicateOutcome(const ReplicateTarget& target, const nlohmann::json& scene, const nlohmann::json& result) {
  ReplicateOutcome out;
  if (!result.is_object() || result.value("status", std::string("ok")) != "ok") return out;
  const std::string& quantity = target.quantity;
  const bool from_result = quantity.rfind("result.", 0) == 0;
  if (from_result) {
    const auto it = result.find(quantity.substr(7));
    if (it != result.end() && it->is_number()) out.value = it->get<double>();
    if (!target.incidence) return out;
  }
  try {
    const auto rec = results::makeJobRecord("", scene, nullptr, result);
    if (!rec) return out;
    const auto m = results::computeJobMetrics(*rec, results::UltimateCurve{});
    if (target.incidence) out.fragmented = results::isFragmented(m, target.incidence->fragmented_share);
    if (quantity == "br") out.value = m.breakage.relative_breakage;
    if (quantity == "d50_m") out.value = m.d50_m;
    if (quantity == "h_over_d50") out.value = m.characteristic_length;
    if (quantity == "n_fragments") out.value = static_cast<double>(m.n_fragments);
    if (quantity == "largest_fragment_fraction") out.value = m.largest_fragment_fraction;
  } catch (const std::exception&) {
    // A result the charts cannot read either gives no value (it counts like a failed replicate).
    return ReplicateOutcome{};
  }
  return out;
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

namespace {

constexpr double kZ95 = 1.959963984540054;  // two-sided 95 % normal quantile

bool allEqual(const std::vector<double>& v) {
  return std::all_of(v.begin(), v.end(), [&](double x) { return x == v.front(); });
}

std::string fixed(double v, int digits) {
  std::ostringstream s;
  s << std::setprecision(digits) << v;
  return s.str();
}

// Whether the values' standard error meets the target, and if not, how many values it estimates.
struct SeCheck {
  bool met = false;
  double se = std::numeric_limits<double>::infinity();
  double values_needed = 0.0;  // 0: no estimate (fewer than two values, or all equal)
};
SeCheck checkSe(const std::vector<double>& values, double target) {
  SeCheck c;
  c.se = standardError(values);
  if (values.size() < 2 || allEqual(values)) return c;
  c.met = c.se <= target;
  const double s = c.se * std::sqrt(static_cast<double>(values.size()));
  c.values_needed = (s / target) * (s / target);
  return c;
}

std::int64_t grow(std::int64_t finished, double estimate, std::int64_t max) {
  std::int64_t want = finished + 1;
  if (estimate > static_cast<double>(want))
    want = estimate >= static_cast<double>(2 * finished) ? 2 * finished : static_cast<std::int64_t>(std::ceil(estimate));
  return std::min(want, max);
}

}  // namespace

ReplicateDecision decideReplicates(const ReplicateTarget& t, std::int64_t finished,
                                   const std::vector<ReplicateOutcome>& outcomes) {
  if (finished < t.min) return {t.min, "below min"};
  const std::string se_target = "standard error of " + t.quantity + " <= " + fixed(t.standard_error, 3);
  if (!t.incidence) {
    std::vector<double> values;
    for (const auto& o : outcomes)
      if (o.value) values.push_back(*o.value);
    const SeCheck c = checkSe(values, t.standard_error);
    if (c.met) return {finished, se_target + " met (" + fixed(c.se, 3) + ")"};
    const std::string now = std::isfinite(c.se) ? " (now " + fixed(c.se, 3) + ")" : std::string();
    if (finished >= t.max) return {finished, "at max " + std::to_string(t.max) + ", " + se_target + " not met" + now};
    const double m = static_cast<double>(std::max<std::size_t>(values.size(), 1));
    const double estimate = c.values_needed * static_cast<double>(finished) / m;
    return {grow(finished, estimate, t.max), values.size() >= 2 && allEqual(values) ? "identical values" : se_target};
  }
  const auto& inc = *t.incidence;
  std::size_t n = 0, k = 0;
  std::vector<double> given;  // the quantity over the fragmented replicates
  for (const auto& o : outcomes) {
    if (!o.fragmented) continue;
    ++n;
    if (!*o.fragmented) continue;
    ++k;
    if (o.value) given.push_back(*o.value);
  }
  const results::Interval w = results::wilsonInterval(k, n, 0.95);
  const double half = 0.5 * (w.high - w.low);
  const bool incidence_met = n > 0 && half <= inc.half_width;
  const bool se_required = static_cast<std::int64_t>(k) >= inc.min_fragmented;
  const SeCheck c = checkSe(given, t.standard_error);
  const bool se_met = !se_required || c.met;
  const std::string inc_text = "incidence " + std::to_string(k) + "/" + std::to_string(n) + " +-" + fixed(half, 2) +
                               (incidence_met ? " <= " : " > ") + fixed(inc.half_width, 2);
  const std::string se_text = !se_required
                                  ? "fewer than " + std::to_string(inc.min_fragmented) + " fragmented, no standard error required"
                                  : se_target + " given fragmentation " + (c.met ? "met (" + fixed(c.se, 3) + ")" : "not met");
  if (incidence_met && se_met) return {finished, inc_text + "; " + se_text};
  if (finished >= t.max) return {finished, "at max " + std::to_string(t.max) + ": " + inc_text + "; " + se_text};
  double estimate = 0.0;
  if (!incidence_met) {
    const double nn = static_cast<double>(n), z2 = kZ95 * kZ95;
    const double p = (static_cast<double>(k) + 0.5 * z2) / (nn + z2);  // Agresti-Coull centre
    estimate = z2 * p * (1.0 - p) / (inc.half_width * inc.half_width) * static_cast<double>(finished) / std::max(nn, 1.0);
  }
  if (!se_met && k > 0) {
    const double share = static_cast<double>(k) / static_cast<double>(std::max<std::size_t>(n, 1));
    estimate =
        std::max(estimate, c.values_needed / share * static_cast<double>(finished) / std::max(1.0, static_cast<double>(n)));
  }
  return {grow(finished, estimate, t.max), inc_text + "; " + se_text};
}

std::int64_t replicatesNeeded(const ReplicateTarget& t, std::int64_t finished, const std::vector<double>& values) {
  std::vector<ReplicateOutcome> outcomes;
  for (double v : values) outcomes.push_back({v, std::nullopt});
  return decideReplicates(t, finished, outcomes).needed;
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
      Known k{state, {}};
      if (state == "done" && result)
        if (auto res = parseObject(*result)) k.outcome = replicateOutcome(t, jobs_.at(where_.at(id)).scene, *res);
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
    std::vector<ReplicateOutcome> outcomes;
    for (std::int64_t r = 0; r < pt.target; ++r) outcomes.push_back(known_.at(replicate(p, r).job_id).outcome);
    const std::int64_t need = decideReplicates(t, pt.target, outcomes).needed;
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
  Known k{outcome.failed ? "failed" : "done", {}};
  if (!outcome.failed)
    if (auto res = parseObject(outcome.result_json))
      k.outcome = replicateOutcome(*plan_.adaptive, jobs_.at(w->second).scene, *res);
  known_[outcome.job_id] = k;
  points_[p].outstanding.erase(outcome.job_id);
  return points_[p].outstanding.empty() ? decide(p) : std::vector<NewJob>{};
}

nlohmann::json replicatePrecision(Store& store, std::int64_t sweep_id, const std::string& spec_json) {
  const auto spec = parseObject(spec_json);
  if (!spec || !spec->contains("replicates") || !(*spec)["replicates"].is_object()) return nullptr;
  const auto& r = (*spec)["replicates"];
  ReplicateTarget t{r.value("min", std::int64_t{2}), r.value("max", std::int64_t{2}),
                    r["target"].value("quantity", std::string()), r["target"].value("standard_error", 0.0), std::nullopt};
  nlohmann::json incidence = nullptr;
  if (r.contains("incidence") && r["incidence"].is_object()) {
    const ReplicateTarget::Incidence i = parseIncidence(r["incidence"]);
    t.incidence = i;
    incidence = {{"half_width", i.half_width}, {"fragmented_share", i.fragmented_share}, {"min_fragmented", i.min_fragmented}};
  }
  struct Group {
    nlohmann::json params;
    std::int64_t jobs = 0, finished = 0;
    std::vector<ReplicateOutcome> outcomes;
  };
  std::map<std::string, Group> groups;
  for (const auto& j : store.sweepJobs(sweep_id)) {
    auto params = parseObject(j.params_json).value_or(nlohmann::json::object());
    params.erase("replicate");
    Group& g = groups[params.dump()];
    g.params = params;
    ++g.jobs;
    if (j.state != "done" && j.state != "failed") continue;
    ++g.finished;
    ReplicateOutcome o;
    if (j.state == "done" && j.result_json)
      if (auto res = parseObject(*j.result_json); res)
        if (auto scene = parseObject(j.scene_json)) o = replicateOutcome(t, *scene, *res);
    g.outcomes.push_back(o);
  }
  nlohmann::json out = {{"quantity", t.quantity},
                        {"standard_error", t.standard_error},
                        {"min", t.min},
                        {"max", t.max},
                        {"incidence", incidence},
                        {"points", groups.size()},
                        {"met", 0},
                        {"short", nlohmann::json::array()},
                        {"stopped", nlohmann::json::array()}};
  int met = 0;
  for (const auto& [key, g] : groups) {
    std::vector<double> values;
    std::size_t n = 0, k = 0;
    for (const auto& o : g.outcomes) {
      if (o.value && (!t.incidence || o.fragmented.value_or(false))) values.push_back(*o.value);
      if (o.fragmented) n += 1, k += *o.fragmented ? 1 : 0;
    }
    const double se = standardError(values);
    const ReplicateDecision d = decideReplicates(t, g.finished, g.outcomes);
    // Complete: every replicate it has is finished and the rule asks for no more.
    const bool complete = g.finished == g.jobs && d.needed <= g.finished;
    const bool at_max = g.finished >= t.max;
    const bool met_target = complete && d.reason.rfind("at max", 0) != 0;
    nlohmann::json entry = {{"params", g.params},
                            {"replicates", g.jobs},
                            {"finished", g.finished},
                            {"values", values.size()},
                            {"standard_error", std::isfinite(se) ? nlohmann::json(se) : nlohmann::json(nullptr)},
                            {"at_max", at_max},
                            {"reason", d.reason}};
    if (t.incidence) {
      const results::Interval w = results::wilsonInterval(k, n, 0.95);
      entry["fragmented"] = k;
      entry["incidence_95"] = {w.low, w.high};
    }
    if (met_target) ++met;
    out[complete ? "stopped" : "short"].push_back(std::move(entry));
  }
  // "short" keeps its meaning (not meeting the target): points stopped at max without meeting it.
  for (const auto& e : out["stopped"])
    if (e["reason"].get<std::string>().rfind("at max", 0) == 0) out["short"].push_back(e);
  out["met"] = met;
  return out;
}

}  // namespace rocksweep::sweep
