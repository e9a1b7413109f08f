#pragma once
// Fragment geometry: a Laguerre (radical Voronoi, power-diagram) tessellation of the parent sphere
// with voro++ container_poly, small cells at the contact point and large ones far from it
// (paper eq. 2; docs/MODEL.md §5).
#include <cstddef>
#include <random>
#include <vector>

#include <Eigen/Core>

namespace rocksweep::engine::breakage {

// One cell, in the parent's frame (origin at the parent centre, world axes). Geometric values
// are those of the cell of the tessellated sphere; `volume_m3` is the cell's normalised share.
struct FragmentCell {
  double volume_m3 = 0.0;                                            // normalised: sum over cells = requested total volume
  Eigen::Vector3d centroid_m{0, 0, 0};                               // relative to the parent centre
  Eigen::Matrix3d inertia_per_density_m5 = Eigen::Matrix3d::Zero();  // about the centroid; x density = kg m^2
  double target_volume_m3 = 0.0;                                     // the sampled volume this cell was fitted to
};

struct LaguerreOptions {
  int iterations = 20;             // weight-fitting iterations (0: initial weights only)
  double relaxation = 0.8;         // eta of the diagonal Newton step w_k += eta (V_target - V_k) / (dV_k/dw_k)
  double target_error = 0.01;      // stop iterating once sum|V_k - V_target,k| / V falls below this
  double sphere_tolerance = 1e-3;  // cells are clipped by tangent planes until their farthest
                                   // vertex is within R (1 + tolerance) of the centre
};

struct LaguerreResult {
  std::vector<FragmentCell> cells;  // non-empty cells, largest volume first
  double raw_volume_m3 = 0.0;       // sum of raw cell volumes (the polyhedral sphere), before normalisation
  double fit_error = 0.0;           // sum |V_k - V_target,k| / sum V_target after fitting (raw, rescaled)
  std::size_t dropped_cells = 0;    // targets whose cell came out empty (volume redistributed)
  // Area of the cuts between cells (each face once), scaled like the volumes (x scale^(2/3)): half
  // of the cells' total surface beyond the sphere's (the facetted sphere's area is a little less
  // than 4 pi R^2, so this errs low by up to half that difference).
  double crack_area_m2 = 0.0;
};

// Tessellates the sphere of radius `radius_m` (centre at the origin) into cells whose volumes
// follow `target_volumes_m3` (any order, all > 0). `contact_direction` (unit) points from the
// centre to the contact point. Generators: targets sorted small to large fill successive "lens"
// shells around the contact point (the region within distance s of it holds the cumulative
// target fraction), one random point per shell, so small cells sit near the contact. Weights start
// at r_k^2 (equal-volume sphere radius) and are iterated towards the targets. The sphere is
// approximated by adaptive tangent-plane cuts, so volumes are finally scaled to sum to
// `total_volume_m3` (the fragments' share of the parent; the remaining volume went to fines).
// Deterministic for the same generator state. One target gives one cell (the whole sphere).
LaguerreResult tessellateSphere(double radius_m, const std::vector<double>& target_volumes_m3,
                                const Eigen::Vector3d& contact_direction, double total_volume_m3, const LaguerreOptions& options,
                                std::mt19937_64& rng);

}  // namespace rocksweep::engine::breakage
