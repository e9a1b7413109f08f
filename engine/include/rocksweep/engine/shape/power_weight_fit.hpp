#pragma once
// Fitting the weights of a Laguerre (power) diagram so that its cell volumes follow target
// volumes, independent of the domain being tessellated: the sphere fragmenter
// (breakage/laguerre_fragmenter.cpp) and the polyhedral one (shape/polyhedral_fragmenter.cpp) each
// supply one tessellation pass, this drives the iteration (docs/POLYHEDRA.md §5): damped diagonal Newton,
// w_k += eta (V_k* - V_k) / (dV_k/dw_k), with backtracking (a step that raises the error is undone
// and eta halved, since all neighbours move at once).
#include <cstddef>
#include <functional>
#include <span>
#include <vector>

namespace rocksweep::engine::shape {

struct PowerFitOptions {
  int iterations = 20;         // weight-fitting passes (0: the initial weights only)
  double relaxation = 0.8;     // eta
  double target_error = 0.01;  // stop once sum |V_k - V_k*| / V_domain falls below this
  int min_iterations = 0;      // passes taken even below target_error (the sphere fragmenter: 1)
};

// One tessellation with the given weights: fills volume[k] (0 for an empty cell) and stiffness[k],
// an estimate of dV_k/dw_k (0 if unknown), both sized like the weights.
using PowerPass =
    std::function<void(const std::vector<double>& weights, std::vector<double>& volume, std::vector<double>& stiffness)>;

struct PowerFitResult {
  std::vector<double> weights;
  double error = 0.0;  // sum |V_k - V_k*| / V_domain at those weights
  int passes = 0;      // tessellations run
};

// The targets sorted small to large (stable: order[i] is the input index of the i-th) and
// rescaled to sum to the domain's volume.
struct SortedTargets {
  std::vector<std::size_t> order;
  std::vector<double> volume_m3;
};
SortedTargets sortAndScaleTargets(std::span<const double> target_volumes_m3, double domain_volume_m3);

// Start weights: r_k^2 of the equal-volume spheres.
std::vector<double> equalVolumeWeights(std::span<const double> volumes_m3);

// The fit's error sum |V_k - V_k*| / V_domain.
double powerFitError(std::span<const double> volumes, std::span<const double> targets, double domain_volume_m3);

// targets: V_k* (summing to the domain volume); weights: the start (e.g. equalVolumeWeights).
// Returns the best weights found.
PowerFitResult fitPowerWeights(std::span<const double> targets, std::vector<double> weights, double domain_volume_m3,
                               const PowerPass& pass, const PowerFitOptions& options);

// dV/dw estimate of one cell from its surface and volume: sum_j A_kj / (2 d_kj) ~ S / (4 r_eq),
// r_eq the equal-volume radius (generator spacing ~ 2 r_eq).
double powerCellStiffness(double volume_m3, double surface_m2);

}  // namespace rocksweep::engine::shape
