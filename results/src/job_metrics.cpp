#include <rocksweep/results/job_metrics.hpp>
#include <rocksweep/results/launch_metrics.hpp>

#include <rocksweep/common/embedded_schemas.hpp>
#include <rocksweep/common/input_error.hpp>
#include <rocksweep/common/mass_median.hpp>
#include <rocksweep/common/scene_facts.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <stdexcept>
#include <utility>

namespace rocksweep::results {
namespace {

using rocksweep::common::InputError;

bool hasArray(const nlohmann::json& j, const char* key) {
  const auto it = j.find(key);
  return it != j.end() && it->is_array();
}

PsdCurve storedPsd(const nlohmann::json& psd) {
  std::vector<double> sizes;
  std::vector<double> passing;
  for (const auto& p : psd) {
    sizes.push_back(p.at("size_m").get<double>());
    passing.push_back(p.at("passing").get<double>());
  }
  return PsdCurve::fromSamples(std::move(sizes), std::move(passing));
}

}  // namespace

JobMetrics computeJobMetrics(const JobRecord& job, const UltimateCurve& ultimate) {
  JobMetrics m;
  m.job_id = job.job_id;
  m.block_diameter_m = job.block_diameter_m;
  m.drop_height_m = job.drop_height_m;
  m.seed = job.seed;
  m.model_version = job.model_version;
  if (job.params.is_object()) {
    const auto rep = job.params.find("replicate");
    if (rep != job.params.end() && rep->is_number_integer()) m.replicate = rep->get<std::int64_t>();
  }
  m.froude = 2.0 * job.drop_height_m / job.block_diameter_m;  // v^2/(g d) with v^2 = 2 g H
  const nlohmann::json& r = job.result;
  try {
    const bool has_fragments = hasArray(r, "fragments") && !r.at("fragments").empty();
    const bool has_psd = hasArray(r, "psd") && !r.at("psd").empty();
    if (!has_fragments && !has_psd) {
      throw InputError("--db", "result of job " + job.job_id + " has neither fragments nor psd");
    }
    double total_mass = 0.0;
    std::vector<common::Piece> pieces;
    double fines_mass = 0.0;
    if (has_fragments) {
      std::vector<double> diameters;
      std::vector<double> masses;
      std::vector<double> volumes;
      for (const auto& f : r.at("fragments")) {
        const double volume = f.value("volume_m3", 0.0);
        volumes.push_back(volume);
        const double d = f.contains("diameter_m") ? f.at("diameter_m").get<double>() : common::equivalentDiameter_m(volume);
        // One material per block: volume fractions equal mass fractions when mass is absent.
        const double mass = f.contains("mass_kg") ? f.at("mass_kg").get<double>() : volume;
        diameters.push_back(d);
        masses.push_back(mass);
        total_mass += mass;
      }
      const double fines = r.value("fines_mass_kg", 0.0);
      total_mass += fines;
      // The engine reports the minimum fragment size it applied (breakage.d_min_m); without it
      // the fines have no known size and count as finer than anything.
      double fines_size_m = 0.0;
      if (const auto b = r.find("breakage"); b != r.end() && b->is_object() && b->contains("d_min_m")) {
        fines_size_m = b->at("d_min_m").get<double>();
      }
      m.d_min_m = fines_size_m;
      m.fines_fraction = total_mass > 0.0 ? fines / total_mass : 0.0;
      m.fits = fitFragments(volumes, diameters, masses, fines, fines_size_m);
      const auto resolved = r.find("resolved_mass_fraction");
      m.resolved_mass_fraction = resolved != r.end() && resolved->is_number() ? resolved->get<double>()
                                 : total_mass > 0.0                           ? 1.0 - fines / total_mass
                                                                              : 1.0;
      pieces.reserve(diameters.size());
      for (std::size_t i = 0; i < diameters.size(); ++i)
        pieces.push_back({std::min(diameters[i], job.block_diameter_m), masses[i]});
      fines_mass = fines;
      if (has_psd) {
        m.plot_psd = storedPsd(r.at("psd"));
        m.analysis_psd =
            PsdCurve::fromFragmentsWithFinesShape(diameters, masses, fines, fines_size_m, job.block_diameter_m, m.plot_psd);
      } else {
        m.analysis_psd = PsdCurve::fromFragments(diameters, masses, fines, fines_size_m, job.block_diameter_m);
        m.plot_psd = m.analysis_psd;
      }
    } else {
      m.plot_psd = storedPsd(r.at("psd"));
      m.analysis_psd = m.plot_psd;
    }

    m.breakage = relativeBreakage(m.analysis_psd, job.block_diameter_m, ultimate);
    if (has_fragments) {
      // Inside the fines (the median below d_min): the engine's own d50_m, read off the fines'
      // exact progeny curves, so a result carries one d50; a result without it uses the analysis
      // curve's fines part, whose passing at d_min is the fines fraction.
      const double fines_fraction = total_mass > 0.0 ? fines_mass / total_mass : 0.0;
      const auto engine_d50 = r.find("d50_m");
      m.d50_m = common::sizeAtPassing(pieces, fines_mass, 0.5, [&](double share) {
        if (engine_d50 != r.end() && engine_d50->is_number()) return engine_d50->get<double>();
        return std::min(m.d_min_m > 0.0 ? m.d_min_m : job.block_diameter_m, m.analysis_psd.sizeAtPassing(share * fines_fraction));
      });
    } else {
      m.d50_m = m.analysis_psd.sizeAtPassing(0.5);
    }
    m.d50_resolved = m.d50_m >= m.d_min_m;
    m.characteristic_length = m.d50_m > 0.0 ? job.drop_height_m / m.d50_m : 0.0;
    m.n_fragments = r.contains("n_fragments") ? r.at("n_fragments").get<std::int64_t>()
                                              : static_cast<std::int64_t>(has_fragments ? r.at("fragments").size() : 0);
    if (const auto survival = survivalRatio(r)) m.largest_fragment_fraction = *survival;
  } catch (const nlohmann::json::exception& e) {
    throw InputError("--db", "result of job " + job.job_id + ": " + e.what());
  } catch (const std::invalid_argument& e) {
    throw InputError("--db", "result of job " + job.job_id + ": " + e.what());
  }
  return m;
}

nlohmann::json summaryMetrics(const JobRecord& job) {
  const JobMetrics paper = computeJobMetrics(job, UltimateCurve{});
  UltimateCurve fractal;
  fractal.kind = UltimateCurve::Kind::kFractal;
  const JobMetrics einav = computeJobMetrics(job, fractal);
  const nlohmann::json& r = job.result;
  const double fines_fraction = paper.fines_fraction;
  const auto resolved = r.find("resolved_mass_fraction");
  nlohmann::json out = {
      {"froude", paper.froude},
      {"relative_breakage", paper.breakage.relative_breakage},
      {"relative_breakage_fractal", einav.breakage.relative_breakage},
      {"d50_m", paper.d50_m},
      {"H_over_d50", paper.characteristic_length},
      {"fines_fraction", fines_fraction},
      {"resolved_mass_fraction", resolved != r.end() && resolved->is_number() ? resolved->get<double>() : 1.0 - fines_fraction},
      {"n_fragments", paper.n_fragments},
      {"largest_fragment_fraction", paper.largest_fragment_fraction},
      {"survival_ratio", paper.largest_fragment_fraction},
      {"fragmented", isFragmented(paper, defaultFragmentedShare()) ? 1 : 0}};
  // A job that broke adds its launch numbers (issue 29); one that did not has none of the keys.
  out.update(launchMetrics(r));
  return out;
}

std::optional<double> survivalRatio(const nlohmann::json& r) {
  if (r.contains("largest_fragment_fraction")) return r.at("largest_fragment_fraction").get<double>();
  if (!hasArray(r, "fragments") || r.at("fragments").empty()) return std::nullopt;
  double largest_mass = 0.0, total_mass = 0.0;
  for (const auto& f : r.at("fragments")) {
    // One material per block: volume fractions equal mass fractions when mass is absent.
    const double mass = f.contains("mass_kg") ? f.at("mass_kg").get<double>() : f.value("volume_m3", 0.0);
    largest_mass = std::max(largest_mass, mass);
    total_mass += mass;
  }
  total_mass += r.value("fines_mass_kg", 0.0);
  if (!(total_mass > 0.0)) return std::nullopt;
  return largest_mass / total_mass;
}

double defaultFragmentedShare() {
  static const double share = common::schemaDefault("sweep", "/definitions/fragmented_share").get<double>();
  return share;
}

void checkFragmentedShare(double share, const std::string& where) {
  if (!(share > 0.0 && share < 1.0))
    throw InputError(where,
                     "fragmented share " + std::to_string(share) +
                         " outside (0, 1): a job is fragmented when its largest piece holds less than this share of the block");
}

Spread Spread::of(const std::vector<double>& values) {
  if (values.empty()) throw std::invalid_argument("Spread of an empty list");
  Spread s;
  const auto n = static_cast<double>(values.size());
  s.mean = std::accumulate(values.begin(), values.end(), 0.0) / n;
  const auto [lo, hi] = std::minmax_element(values.begin(), values.end());
  s.min = *lo;
  s.max = *hi;
  if (values.size() > 1) {
    double ss = 0.0;
    for (const double v : values) ss += (v - s.mean) * (v - s.mean);
    s.stddev = std::sqrt(ss / (n - 1.0));
  }
  return s;
}

namespace {

// The quantities of one point over its fragmented members (issue 24).
void summariseIncidence(const std::vector<JobMetrics>& jobs, double share, GroupSummary& g) {
  std::vector<double> sr, br, d50, hl, nf, br_not;
  for (const std::size_t i : g.members) {
    sr.push_back(jobs[i].largest_fragment_fraction);
    if (!isFragmented(jobs[i], share)) {
      br_not.push_back(jobs[i].breakage.relative_breakage);
      continue;
    }
    g.fragmented_members.push_back(i);
    br.push_back(jobs[i].breakage.relative_breakage);
    d50.push_back(jobs[i].d50_m);
    hl.push_back(jobs[i].characteristic_length);
    nf.push_back(static_cast<double>(jobs[i].n_fragments));
  }
  const std::size_t n = g.members.size(), k = g.fragmented_members.size();
  g.survival_ratio = Spread::of(sr);
  g.incidence = static_cast<double>(k) / static_cast<double>(n);
  g.incidence_95 = wilsonInterval(k, n, 0.95);
  g.br_not_fragmented_mean = br_not.empty() ? 0.0 : Spread::of(br_not).mean;
  g.br_fragmented_95 = meanTInterval(br, 0.95, 0.0, 1.0);
  if (k > 0) {
    g.br_fragmented = Spread::of(br);
    g.d50_fragmented_m = Spread::of(d50);
    g.h_over_d50_fragmented = Spread::of(hl);
    g.n_fragments_fragmented = Spread::of(nf);
  }
  g.expected_br = g.incidence * g.br_fragmented.mean;
  // Bonferroni: each part at 97.5 %; B_r given fragmentation unknown (one or no member) spans [0, 1].
  const Interval p = wilsonInterval(k, n, 0.975);
  const Interval b = meanTInterval(br, 0.975, 0.0, 1.0);
  g.expected_br_95 = {p.low * b.low, p.high * b.high};
}

}  // namespace

std::vector<GroupSummary> groupReplicates(const std::vector<JobMetrics>& jobs) {
  return groupReplicates(jobs, defaultFragmentedShare());
}

std::vector<GroupSummary> groupReplicates(const std::vector<JobMetrics>& jobs, double fragmented_share) {
  // Key on values rounded to 1e-9 relative in log space, so 0.1+0.2-style round-off merges.
  auto key_of = [](double v) { return std::llround(std::log(v) * 1e9); };
  std::map<std::pair<long long, long long>, std::vector<std::size_t>> buckets;
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    buckets[{key_of(jobs[i].block_diameter_m), key_of(jobs[i].drop_height_m)}].push_back(i);
  }
  std::vector<GroupSummary> out;
  out.reserve(buckets.size());
  for (auto& [key, members] : buckets) {
    std::sort(members.begin(), members.end(), [&](std::size_t a, std::size_t b) {
      return jobs[a].seed != jobs[b].seed ? jobs[a].seed < jobs[b].seed : jobs[a].job_id < jobs[b].job_id;
    });
    GroupSummary g;
    g.block_diameter_m = jobs[members.front()].block_diameter_m;
    g.drop_height_m = jobs[members.front()].drop_height_m;
    g.froude = jobs[members.front()].froude;
    g.members = members;
    std::vector<double> br, d50, hl, nf, lf, rm;
    for (const std::size_t i : members) {
      br.push_back(jobs[i].breakage.relative_breakage);
      d50.push_back(jobs[i].d50_m);
      hl.push_back(jobs[i].characteristic_length);
      nf.push_back(static_cast<double>(jobs[i].n_fragments));
      lf.push_back(jobs[i].largest_fragment_fraction);
      rm.push_back(jobs[i].resolved_mass_fraction);
      g.d50_resolved += jobs[i].d50_resolved ? 1 : 0;
    }
    g.relative_breakage = Spread::of(br);
    g.d50_m = Spread::of(d50);
    g.characteristic_length = Spread::of(hl);
    g.n_fragments = Spread::of(nf);
    g.largest_fragment_fraction = Spread::of(lf);
    g.resolved_mass_fraction = Spread::of(rm);
    std::vector<double> pl_b, pl_a, rr_s, rr_n;
    for (const std::size_t i : members) {
      const FragmentFits& f = jobs[i].fits;
      if (f.number_volume.ok) {
        pl_b.push_back(f.number_volume.exponent);
        pl_a.push_back(std::log(f.number_volume.coefficient));
      }
      if (f.mass.ok) {
        rr_s.push_back(std::log(f.mass.size_m / jobs[i].block_diameter_m));
        rr_n.push_back(f.mass.uniformity);
      }
    }
    g.n_power_law = pl_b.size();
    g.n_rosin_rammler = rr_s.size();
    if (!pl_b.empty()) {
      g.power_law_exponent = Spread::of(pl_b);
      g.power_law_ln_coefficient = Spread::of(pl_a);
    }
    if (!rr_s.empty()) {
      g.rosin_rammler_ln_relative_size = Spread::of(rr_s);
      g.rosin_rammler_uniformity = Spread::of(rr_n);
    }
    summariseIncidence(jobs, fragmented_share, g);
    out.push_back(std::move(g));
  }
  return out;  // std::map order on log keys = sorted by d_i, then H_i
}

}  // namespace rocksweep::results
