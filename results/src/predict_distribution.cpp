#include <rocksweep/results/predict_distribution.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace rocksweep::results {
namespace {

constexpr int kSizes = 41;

const GroupSummary& groupAt(const StoreAnalysis& a, double d, double h) {
  for (const auto& g : a.groups)
    if (std::abs(g.block_diameter_m - d) <= 1e-9 * d && std::abs(g.drop_height_m - h) <= 1e-9 * h) return g;
  throw std::logic_error("support point not among the groups");
}

// Accumulates sum_i w_i mean_i and sum_i w_i sd_i, and the fewest contributing replicates.
struct Blend {
  double value = 0.0, stddev = 0.0;
  std::size_t min_n = static_cast<std::size_t>(-1);
  void add(double w, const Spread& s, std::size_t n) {
    value += w * s.mean;
    stddev += w * s.stddev;
    min_n = std::min(min_n, n);
  }
  PredictedValue done(double scale = 1.0, bool exp_of = false) const {
    PredictedValue p;
    p.min_replicates = min_n;
    const auto iv = meanInterval(value, stddev, min_n);
    if (exp_of) {
      p.value = scale * std::exp(value);
      p.stddev = p.value * stddev;  // first order in the log
      if (iv) p.interval_95 = Interval{scale * std::exp(iv->low), scale * std::exp(iv->high)};
    } else {
      p.value = value;
      p.stddev = stddev;
      p.interval_95 = iv;
    }
    return p;
  }
};

nlohmann::json valueJson(const PredictedValue& v) {
  nlohmann::json j = {{"value", v.value}, {"stddev", v.stddev}, {"min_replicates", v.min_replicates}};
  j["interval_95"] = v.interval_95 ? nlohmann::json{v.interval_95->low, v.interval_95->high} : nlohmann::json(nullptr);
  return j;
}

}  // namespace

DistributionPrediction predictDistribution(const StoreAnalysis& a, const Prediction& p) {
  DistributionPrediction out;
  std::vector<double> rel(kSizes);
  for (int k = 0; k < kSizes; ++k) rel[k] = std::pow(10.0, -3.0 + 3.0 * k / (kSizes - 1));
  std::vector<Blend> psd(kSizes);
  Blend b, ln_a, ln_rs, n;
  bool power_law = true, rosin = true;
  bool given = true;  // every support has a fragmented replicate
  for (const auto& s : p.support) {
    const GroupSummary& g = groupAt(a, s.block_diameter_m, s.drop_height_m);
    given = given && !g.fragmented_members.empty();
    for (int k = 0; given && k < kSizes; ++k) {
      std::vector<double> values;
      for (const std::size_t i : g.fragmented_members)
        values.push_back(a.jobs[i].analysis_psd.passingAt(rel[k] * g.block_diameter_m));
      psd[k].add(s.weight, Spread::of(values), g.fragmented_members.size());
    }
    power_law = power_law && g.n_power_law > 0;
    rosin = rosin && g.n_rosin_rammler > 0;
    if (power_law) {
      b.add(s.weight, g.power_law_exponent, g.n_power_law);
      ln_a.add(s.weight, g.power_law_ln_coefficient, g.n_power_law);
    }
    if (rosin) {
      ln_rs.add(s.weight, g.rosin_rammler_ln_relative_size, g.n_rosin_rammler);
      n.add(s.weight, g.rosin_rammler_uniformity, g.n_rosin_rammler);
    }
  }
  for (int k = 0; given && k < kSizes; ++k) {
    out.sizes_m.push_back(rel[k] * p.block_diameter_m);
    PredictedValue v = psd[k].done();
    v.value = std::clamp(v.value, 0.0, 1.0);
    if (v.interval_95) v.interval_95 = Interval{std::max(0.0, v.interval_95->low), std::min(1.0, v.interval_95->high)};
    out.passing_fraction.push_back(v);
  }
  if (power_law && !p.support.empty()) {
    out.power_law_exponent = b.done();
    out.power_law_coefficient = ln_a.done(1.0, true);
  }
  if (rosin && !p.support.empty()) {
    out.rosin_rammler_size_m = ln_rs.done(p.block_diameter_m, true);
    out.rosin_rammler_uniformity = n.done();
  }
  return out;
}

nlohmann::json distributionJson(const DistributionPrediction& d) {
  nlohmann::json psd = nlohmann::json::array();
  for (std::size_t k = 0; k < d.sizes_m.size(); ++k) {
    const auto& v = d.passing_fraction[k];
    psd.push_back({{"size_m", d.sizes_m[k]},
                   {"passing_fraction", v.value},
                   {"passing_fraction_stddev", v.stddev},
                   {"passing_fraction_interval_95",
                    v.interval_95 ? nlohmann::json{v.interval_95->low, v.interval_95->high} : nlohmann::json(nullptr)}});
  }
  nlohmann::json j = {{"psd", psd}};
  j["power_law"] = d.power_law_exponent
                       ? nlohmann::json{{"form", "N(>=V) = coefficient * (V / 1 m3)^(-exponent), N per simulated block"},
                                        {"exponent", valueJson(*d.power_law_exponent)},
                                        {"coefficient", valueJson(*d.power_law_coefficient)}}
                       : nlohmann::json(nullptr);
  j["rosin_rammler"] = d.rosin_rammler_size_m
                           ? nlohmann::json{{"form", "F(d) = 1 - exp(-(d / size_m)^uniformity), F mass fraction passing"},
                                            {"size_m", valueJson(*d.rosin_rammler_size_m)},
                                            {"uniformity", valueJson(*d.rosin_rammler_uniformity)}}
                           : nlohmann::json(nullptr);
  return j;
}

}  // namespace rocksweep::results
