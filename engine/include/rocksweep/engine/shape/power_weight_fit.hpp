#pragma once
// Fitting the weights of a Laguerre (power) diagram so that its cell volumes follow target
// volumes, independent of the domain being tessellated (a sphere, a convex polyhedron): the domain
// supplies one tessellation pass, this drives the iteration (docs/POLYHEDRA.md §5). The scheme of
// the sphere fragmenter (breakage/laguerre_fragmenter.cpp): damped diagonal Newton,
// w_k += eta (V_k* - V_k) / (dV_k/dw_k), with backtracking (a step that raises the error is undone
// and eta halved, since all neighbours move at once).
#include <functional>
#include <span>
#include <vector>

namespace rocksweep::engine::shape {

struct PowerFitOptions {
  int iterations = 20;         // weight-fitting passes (0: the initial weights only)
  double relaxation = 0.8;     // eta
  double target_error = 0.01;  // stop once sum |V_k - V_k*| / V_domain falls below this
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

// targets: V_k* (summing to the domain volume); weights: the start (e.g. r_k^2 of the equal-volume
// spheres). Returns the best weights found.
PowerFitResult fitPowerWeights(std::span<const double> targets, std::vector<double> weights, double domain_volume_m3,
                               const PowerPass& pass, const PowerFitOptions& options);

// dV/dw estimate of one cell from its surface and volume: sum_j A_kj / (2 d_kj) ~ S / (4 r_eq),
// r_eq the equal-volume radius (generator spacing ~ 2 r_eq).
double powerCellStiffness(double volume_m3, double surface_m2);

}  // namespace rocksweep::engine::shape
