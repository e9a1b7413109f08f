#include <rocksweep/studies/convergence.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include <rocksweep/common/input_error.hpp>
#include <rocksweep/engine/scene_defaults.hpp>
#include <rocksweep/studies/parallel_runs.hpp>
#include <rocksweep/studies/report_files.hpp>
#include <rocksweep/studies/run_metrics.hpp>

namespace rocksweep::studies {

using common::InputError;

nlohmann::json NumericalSetting::applyTo(const nlohmann::json& scene) const {
  nlohmann::json s = scene;
  if (dt_fraction) s["numerics"]["dt_fraction"] = *dt_fraction;
  if (stiffness_scale) s["numerics"]["stiffness_scale"] = *stiffness_scale;
  if (skin_fraction) s["numerics"]["skin_fraction"] = *skin_fraction;
  if (d_min_fraction) s["breakage"]["d_min_fraction"] = *d_min_fraction;
  if (laguerre_iterations) s["breakage"]["laguerre_iterations"] = *laguerre_iterations;
  return s;
}

std::string NumericalSetting::describe() const {
  std::ostringstream os;
  auto put = [&](const char* name, auto v) {
    if (!v) return;
    if (os.tellp() > 0) os << ' ';
    os << name << '=' << *v;
  };
  put("dt_fraction", dt_fraction);
  put("stiffness_scale", stiffness_scale);
  put("d_min_fraction", d_min_fraction);
  put("laguerre_iterations", laguerre_iterations);
  put("skin_fraction", skin_fraction);
  return os.str();
}

std::vector<NumericalSetting> defaultLadder(double reference_d_min_fraction) {
  // d_min_fraction 0.075 by default rather than the paper's 0.05 keeps the ladder affordable
  // (the run cost grows ~20x from 0.1 to 0.05); the rung at 2/3 of it measures what it leaves out.
  const double dm = reference_d_min_fraction;
  const NumericalSetting ref{"reference", 0.1, 1.0, dm, 40, 0.2};
  std::vector<NumericalSetting> l{ref};
  auto from = [&](std::string label, const NumericalSetting& base, auto edit) {
    NumericalSetting s = base;
    s.label = std::move(label);
    edit(s);
    l.push_back(s);
  };
  for (double v : {0.05, 0.2, 0.4, 0.8}) from("dt " + num(v), ref, [v](auto& s) { s.dt_fraction = v; });
  for (double v : {0.3, 0.1, 0.01}) from("stiffness " + num(v), ref, [v](auto& s) { s.stiffness_scale = v; });
  for (double f : {2.0 / 3.0, 4.0 / 3.0, 2.0}) {
    const double v = std::round(dm * f * 1e4) / 1e4;  // 4 decimals: readable labels
    from("d_min " + num(v), ref, [v](auto& s) { s.d_min_fraction = v; });
  }
  for (int v : {0, 5, 20}) from("laguerre " + std::to_string(v), ref, [v](auto& s) { s.laguerre_iterations = v; });
  for (double v : {0.05, 0.1, 0.5}) from("skin " + num(v), ref, [v](auto& s) { s.skin_fraction = v; });
  // The defaults the rockfall examples use today (schema defaults + d_min_fraction 0.1).
  const NumericalSetting def{"current default", 0.2, 1.0, 0.1, 20, 0.1};
  l.push_back(def);
  from("default, dt 0.4", def, [](auto& s) { s.dt_fraction = 0.4; });
  from("default, laguerre 5", def, [](auto& s) { s.laguerre_iterations = 5; });
  from("default, d_min 0.15", def, [](auto& s) { s.d_min_fraction = 0.15; });
  return l;
}

namespace {

MeanStd meanStd(const std::vector<double>& v) {
  MeanStd r;
  if (v.empty()) return r;
  double sum = 0.0;
  for (double x : v) sum += x;
  r.mean = sum / static_cast<double>(v.size());
  if (v.size() > 1) {
    double ss = 0.0;
    for (double x : v) ss += (x - r.mean) * (x - r.mean);
    r.stddev = std::sqrt(ss / static_cast<double>(v.size() - 1));
  }
  return r;
}

double relError(double value, double reference) {
  const double scale = std::abs(reference);
  return scale > 0.0 ? std::abs(value - reference) / scale : (value == reference ? 0.0 : std::numeric_limits<double>::infinity());
}

std::vector<double> meanCurve(const std::vector<const RunMetrics*>& runs) {
  std::vector<double> mean;
  for (const RunMetrics* r : runs) {
    if (mean.empty()) mean.assign(r->passing.size(), 0.0);
    for (std::size_t i = 0; i < mean.size(); ++i) mean[i] += r->passing[i];
  }
  for (double& x : mean) x /= static_cast<double>(std::max<std::size_t>(runs.size(), 1));
  return mean;
}

void checkScene(const nlohmann::json& scene) {
  if (!scene.is_object() || !scene.contains("block") || !scene.contains("drop_height_m")) {
    throw InputError("$", "the convergence study needs a rockfall scene (block + drop_height_m)");
  }
  if (!scene.contains("breakage")) throw InputError("$.breakage", "the convergence study needs a breakage block");
}

}  // namespace

ConvergenceReport runConvergence(const ConvergenceOptions& o) {
  checkScene(o.scene);
  if (o.seeds < 1) throw InputError("--seeds", "must be at least 1");
  if (!(o.tolerance > 0.0)) throw InputError("--tolerance", "must be > 0");
  if (o.ladder.empty()) throw InputError("ladder", "needs at least the reference setting");
  const std::uint64_t seed0 = o.scene.value("seed", engine::sceneDefault<std::uint64_t>("/properties/seed"));
  const std::size_t n_set = o.ladder.size();
  const std::size_t n_seed = static_cast<std::size_t>(o.seeds);

  // Scenes are built (and validated by runScene) up front; runs go in any order.
  std::vector<nlohmann::json> scenes(n_set * n_seed);
  for (std::size_t s = 0; s < n_set; ++s) {
    for (std::size_t k = 0; k < n_seed; ++k) {
      nlohmann::json sc = o.ladder[s].applyTo(o.scene);
      sc["seed"] = seed0 + k;
      scenes[s * n_seed + k] = std::move(sc);
    }
  }
  std::vector<RunMetrics> metrics(scenes.size());
  forEachIndex(scenes.size(), o.workers, [&](std::size_t i) { metrics[i] = metricsOf(scenes[i], runTimed(scenes[i])); });

  ConvergenceReport rep;
  rep.scene = o.scene;
  rep.seeds = o.seeds;
  rep.tolerance = o.tolerance;
  std::vector<std::vector<const RunMetrics*>> ok_runs(n_set);
  for (std::size_t s = 0; s < n_set; ++s) {
    SettingSummary sum;
    sum.setting = o.ladder[s];
    std::vector<double> wall, cpu, steps, br, d50, nf;
    for (std::size_t k = 0; k < n_seed; ++k) {
      const RunMetrics& m = metrics[s * n_seed + k];
      ++sum.runs;
      wall.push_back(m.wall_time_s);
      cpu.push_back(m.cpu_time_s);
      steps.push_back(m.steps);
      if (!m.ok) {
        if (sum.failed++ == 0) sum.first_failure = m.failure;
        continue;
      }
      ok_runs[s].push_back(&m);
      br.push_back(m.relative_breakage);
      d50.push_back(m.d50_m);
      nf.push_back(m.n_fragments);
    }
    sum.wall_time_s = meanStd(wall);
    sum.cpu_time_s = meanStd(cpu);
    sum.steps = meanStd(steps);
    sum.relative_breakage = meanStd(br);
    sum.d50_m = meanStd(d50);
    sum.n_fragments = meanStd(nf);
    rep.settings.push_back(sum);
  }
  if (ok_runs[0].empty()) {
    throw InputError("$", "every reference run failed: " + rep.settings[0].first_failure);
  }

  const SettingSummary ref = rep.settings[0];
  const double d_i = ok_runs[0].front()->block_diameter_m;
  const std::vector<double> grid = psdGrid(d_i);
  const std::vector<double> ref_curve = meanCurve(ok_runs[0]);
  rep.reference_br_std = ref.relative_breakage.stddev;
  for (const RunMetrics* r : ok_runs[0]) rep.reference_psd_l1_spread += psdL1(grid, r->passing, ref_curve);
  rep.reference_psd_l1_spread /= static_cast<double>(ok_runs[0].size());

  for (std::size_t s = 0; s < n_set; ++s) {
    SettingSummary& x = rep.settings[s];
    if (ok_runs[s].empty()) {
      x.combined_error = std::numeric_limits<double>::infinity();
      x.br_abs_error = x.br_rel_error = x.d50_rel_error = x.n_fragments_rel_error = x.psd_l1 = x.combined_error;
      continue;
    }
    x.br_abs_error = std::abs(x.relative_breakage.mean - ref.relative_breakage.mean);
    x.br_rel_error = relError(x.relative_breakage.mean, ref.relative_breakage.mean);
    x.d50_rel_error = relError(x.d50_m.mean, ref.d50_m.mean);
    x.n_fragments_rel_error = relError(x.n_fragments.mean, ref.n_fragments.mean);
    x.psd_l1 = psdL1(grid, meanCurve(ok_runs[s]), ref_curve);
    const double n = static_cast<double>(ok_runs[s].size());
    const double n0 = static_cast<double>(ok_runs[0].size());
    const double se = std::sqrt(x.relative_breakage.stddev * x.relative_breakage.stddev / n +
                                ref.relative_breakage.stddev * ref.relative_breakage.stddev / n0);
    x.br_z = se > 0.0 ? x.br_abs_error / se : (x.br_abs_error > 0.0 ? std::numeric_limits<double>::infinity() : 0.0);
    x.combined_error = std::max({x.br_rel_error, x.d50_rel_error, x.psd_l1});
    x.meets_tolerance = x.failed == 0 && x.combined_error <= o.tolerance;
  }
  // Pareto front on (mean wall time, combined error) over settings without failed runs.
  for (std::size_t a = 0; a < n_set; ++a) {
    SettingSummary& x = rep.settings[a];
    if (x.failed > 0) continue;
    bool dominated = false;
    for (std::size_t b = 0; b < n_set && !dominated; ++b) {
      const SettingSummary& y = rep.settings[b];
      if (b == a || y.failed > 0) continue;
      const bool no_worse = y.cpu_time_s.mean <= x.cpu_time_s.mean && y.combined_error <= x.combined_error;
      const bool better = y.cpu_time_s.mean < x.cpu_time_s.mean || y.combined_error < x.combined_error;
      dominated = no_worse && better;
    }
    x.pareto = !dominated;
  }
  for (std::size_t s = 0; s < n_set; ++s) {
    if (!rep.settings[s].meets_tolerance) continue;
    if (!rep.cheapest_meeting || rep.settings[s].cpu_time_s.mean < rep.settings[*rep.cheapest_meeting].cpu_time_s.mean) {
      rep.cheapest_meeting = s;
    }
  }
  return rep;
}

}  // namespace rocksweep::studies
