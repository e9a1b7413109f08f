#include <rocksweep/engine/shape/power_weight_fit.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>

namespace rocksweep::engine::shape {

double powerCellStiffness(double volume_m3, double surface_m2) {
  const double r_eq = std::cbrt(3.0 * volume_m3 / (4.0 * std::numbers::pi));
  return r_eq > 0.0 ? surface_m2 / (4.0 * r_eq) : 0.0;
}

SortedTargets sortAndScaleTargets(std::span<const double> target_volumes_m3, double domain_volume_m3) {
  const std::size_t n = target_volumes_m3.size();
  const double target_sum = std::accumulate(target_volumes_m3.begin(), target_volumes_m3.end(), 0.0);
  SortedTargets out;
  out.order.resize(n);
  std::iota(out.order.begin(), out.order.end(), 0);
  std::stable_sort(out.order.begin(), out.order.end(),
                   [&](std::size_t a, std::size_t b) { return target_volumes_m3[a] < target_volumes_m3[b]; });
  out.volume_m3.resize(n);
  for (std::size_t i = 0; i < n; ++i) out.volume_m3[i] = target_volumes_m3[out.order[i]] * domain_volume_m3 / target_sum;
  return out;
}

std::vector<double> equalVolumeWeights(std::span<const double> volumes_m3) {
  std::vector<double> weight(volumes_m3.size());
  for (std::size_t i = 0; i < weight.size(); ++i) weight[i] = std::pow(3.0 * volumes_m3[i] / (4.0 * std::numbers::pi), 2.0 / 3.0);
  return weight;
}

double powerFitError(std::span<const double> volumes, std::span<const double> targets, double domain_volume_m3) {
  double err = 0.0;
  for (std::size_t i = 0; i < targets.size(); ++i) err += std::abs(volumes[i] - targets[i]);
  return err / domain_volume_m3;
}

PowerFitResult fitPowerWeights(std::span<const double> targets, std::vector<double> weights, double domain_volume_m3,
                               const PowerPass& pass, const PowerFitOptions& options) {
  const std::size_t n = targets.size();
  std::vector<double> volume(n), stiffness(n);
  PowerFitResult out;
  auto run = [&](const std::vector<double>& w) {
    std::fill(volume.begin(), volume.end(), 0.0);
    std::fill(stiffness.begin(), stiffness.end(), 0.0);
    pass(w, volume, stiffness);
    ++out.passes;
    return powerFitError(volume, targets, domain_volume_m3);
  };
  std::vector<double> best_w = weights;
  double best_err = run(weights);
  std::vector<double> best_v = volume, best_s = stiffness;
  double relax = options.relaxation;
  for (int it = 0; it < options.iterations && (it < options.min_iterations || best_err >= options.target_error); ++it) {
    for (std::size_t i = 0; i < n; ++i) {
      // An empty cell has no faces: it grows by a size-scaled step instead.
      const double step = best_s[i] > 0.0 ? (targets[i] - best_v[i]) / best_s[i] : std::pow(targets[i], 2.0 / 3.0);
      weights[i] = best_w[i] + relax * step;
    }
    const double err = run(weights);
    if (err < best_err) {
      best_err = err, best_w = weights, best_v = volume, best_s = stiffness;
      relax = std::min(options.relaxation, 1.5 * relax);
    } else {
      relax *= 0.5;
    }
  }
  out.weights = std::move(best_w);
  out.error = best_err;
  return out;
}

}  // namespace rocksweep::engine::shape
