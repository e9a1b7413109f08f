#include <rocksweep/studies/given_fragmentation.hpp>

#include <rocksweep/results/job_metrics.hpp>
#include <rocksweep/studies/field_validation.hpp>
#include <rocksweep/studies/report_files.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace rocksweep::studies {
namespace {

using nlohmann::json;

constexpr std::size_t kCurvePoints = 6;

double typeSevenQuantile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return std::nan("");
  const double pos = q * static_cast<double>(sorted.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const auto hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (pos - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

json finiteOrNullValue(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

}  // namespace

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
  d.median = typeSevenQuantile(values, 0.5);
  d.p10 = typeSevenQuantile(values, 0.1);
  d.p90 = typeSevenQuantile(values, 0.9);
  if (!std::isfinite(measured)) {
    d.measured_percentile = std::nan("");
    return d;
  }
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

json distributionJson(const Distribution& d) {
  return {{"n", d.n},
          {"mean", finiteOrNullValue(d.mean)},
          {"median", finiteOrNullValue(d.median)},
          {"p10", finiteOrNullValue(d.p10)},
          {"p90", finiteOrNullValue(d.p90)},
          {"measured", finiteOrNullValue(d.measured)},
          {"measured_percentile", finiteOrNullValue(d.measured_percentile)}};
}

std::vector<double> curveVolumes(const json& c) {
  const double lo = c.at("min_measured_volume_m3").get<double>();
  const double hi = c.value("max_measured_volume_m3", c.at("block_volume_m3").get<double>());
  std::vector<double> v(kCurvePoints);
  for (std::size_t k = 0; k < kCurvePoints; ++k)
    v[k] = k + 1 == kCurvePoints ? hi : lo * std::pow(hi / lo, static_cast<double>(k) / static_cast<double>(kCurvePoints - 1));
  return v;
}

double measuredCurveAt(const json& c, std::size_t k) {
  if (k == 0) return c.at("measured_count").get<double>();
  if (k + 1 == kCurvePoints && c.contains("max_measured_volume_m3")) return 1.0;
  return std::nan("");
}

RunOutcome outcomeOf(const json& result, const json& c, double fragmented_share, double cpu_s) {
  RunOutcome o;
  o.cpu_s = cpu_s;
  if (result.value("status", "") != "ok" || !result.contains("fragments")) {
    o.failure = result.value("failure", "failed");
    return o;
  }
  o.ok = true;
  o.survival_ratio = results::survivalRatio(result).value_or(1.0);
  o.fragmented = results::isFragmented(o.survival_ratio, fragmented_share);
  const FragmentCount n = countFragments(result, c.at("min_measured_volume_m3").get<double>());
  o.count = n.above;
  o.largest_m3 = n.largest_m3;
  const std::vector<double> volumes = curveVolumes(c);
  o.curve.assign(volumes.size(), 0.0);
  for (const json& f : result.at("fragments")) {
    const double v = f.at("volume_m3").get<double>();
    for (std::size_t k = 0; k < volumes.size(); ++k)
      if (v >= volumes[k]) ++o.curve[k];
  }
  return o;
}

CaseSummary summariseCase(const std::vector<RunOutcome>& runs, const json& c) {
  CaseSummary s;
  s.runs = runs.size();
  s.curve_volumes_m3 = curveVolumes(c);
  std::vector<double> count, largest, count_all, largest_all;
  std::vector<std::vector<double>> curve(s.curve_volumes_m3.size());
  double cpu = 0;
  for (const RunOutcome& r : runs) {
    cpu += r.cpu_s;
    if (!r.ok) {
      if (s.failed++ == 0) s.first_failure = r.failure;
      continue;
    }
    count_all.push_back(r.count);
    largest_all.push_back(r.largest_m3);
    if (!r.fragmented) continue;
    ++s.fragmented;
    count.push_back(r.count);
    largest.push_back(r.largest_m3);
    for (std::size_t k = 0; k < curve.size(); ++k) curve[k].push_back(r.curve[k]);
  }
  const std::size_t ok = s.runs - s.failed;
  s.incidence = ok ? static_cast<double>(s.fragmented) / static_cast<double>(ok) : std::nan("");
  s.incidence_95 = results::wilsonInterval(s.fragmented, ok, 0.95);
  const double measured_count = c.at("measured_count").get<double>();
  const double measured_largest = c.value("max_measured_volume_m3", std::nan(""));
  s.count = distributionOf(count, measured_count);
  s.largest_m3 = distributionOf(largest, measured_largest);
  for (std::size_t k = 0; k < curve.size(); ++k) s.curve.push_back(distributionOf(curve[k], measuredCurveAt(c, k)));
  s.count_all_runs = distributionOf(count_all, measured_count);
  s.largest_all_runs_m3 = distributionOf(largest_all, measured_largest);
  s.cpu_s_per_run = s.runs ? cpu / static_cast<double>(s.runs) : 0.0;
  return s;
}

json caseSummaryJson(const CaseSummary& s) {
  json curve = json::array();
  for (std::size_t k = 0; k < s.curve.size(); ++k) {
    json p = distributionJson(s.curve[k]);
    p["volume_m3"] = s.curve_volumes_m3[k];
    curve.push_back(std::move(p));
  }
  return {{"runs", s.runs},
          {"failed_runs", s.failed},
          {"fragmented_runs", s.fragmented},
          {"incidence",
           {{"share", finiteOrNullValue(s.incidence)},
            {"low", s.incidence_95.low},
            {"high", s.incidence_95.high},
            {"level", 0.95},
            {"measured", nullptr}}},
          {"count", distributionJson(s.count)},
          {"largest_m3", distributionJson(s.largest_m3)},
          {"curve", curve},
          {"count_all_runs", distributionJson(s.count_all_runs)},
          {"largest_all_runs_m3", distributionJson(s.largest_all_runs_m3)},
          {"cpu_s_per_run", s.cpu_s_per_run},
          {"first_failure", s.first_failure}};
}

double givenFragmentationError(const CaseSummary& s, const json& c, double max_failed_share, std::size_t min_fragmented_runs) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  if (s.runs == 0 || static_cast<double>(s.failed) > max_failed_share * static_cast<double>(s.runs)) return kInf;
  if (s.fragmented < std::max<std::size_t>(1, min_fragmented_runs)) return kInf;
  if (!(s.count.mean > 0) || !(s.largest_m3.median > 0) || !c.contains("max_measured_volume_m3")) return kInf;
  return std::abs(std::log(s.count.mean / c.at("measured_count").get<double>())) +
         std::abs(std::log(s.largest_m3.median / c.at("max_measured_volume_m3").get<double>()));
}

std::string incidenceCell(const json& summary) {
  const json& i = summary.at("incidence");
  const std::size_t ok = summary.at("runs").get<std::size_t>() - summary.at("failed_runs").get<std::size_t>();
  std::string s = std::to_string(summary.at("fragmented_runs").get<std::size_t>()) + " of " + std::to_string(ok);
  if (!i.at("share").is_null())
    s += ", " + sig(i.at("share").get<double>(), 2) + " [" + sig(i.at("low").get<double>(), 2) + ", " +
         sig(i.at("high").get<double>(), 2) + "]";
  return s;
}

std::string distributionCell(const json& d) {
  auto f = [](const json& v) { return v.is_null() ? std::string("-") : sig(v.get<double>(), 3); };
  if (d.at("n").get<std::size_t>() == 0) return "no runs";
  std::string s = f(d.at("mean")) + " / " + f(d.at("median")) + " / " + f(d.at("p10")) + "-" + f(d.at("p90"));
  if (!d.at("measured_percentile").is_null()) s += " / pct " + f(d.at("measured_percentile"));
  return s;
}

}  // namespace rocksweep::studies
