#pragma once
// Breakage of a convex polyhedron into polyhedral fragments: the Laguerre (power) tessellation of
// the parent itself, clipped by its face planes (voro++ container_poly + one wall_plane per face),
// small cells near the contact point and large ones far from it, as the sphere fragmenter
// (paper eq. 2; docs/POLYHEDRA.md §5). The cells tile the parent exactly: their volumes sum to the
// parent's, their mass properties to the parent's, and siblings share faces without overlap.
#include <cstddef>
#include <random>
#include <span>
#include <vector>

#include <rocksweep/engine/shape/convex_polyhedron.hpp>
#include <rocksweep/engine/shape/power_weight_fit.hpp>

namespace rocksweep::engine::shape {

struct PolyhedralFragment {
  // The cell in its own body frame, placed in the parent's body frame: the fragment's centroid is
  // cell.position_m and its orientation parent_q * cell.orientation.
  PlacedPolyhedron cell;
  double target_volume_m3 = 0.0;  // the sampled volume this cell was fitted to
  // voro++'s own volume and centroid of the cell (parent body frame): a cross-check of `cell`.
  double voro_volume_m3 = 0.0;
  Vec3 voro_centroid_m = Vec3::Zero();
};

struct PolyhedralFragmentation {
  std::vector<PolyhedralFragment> fragments;  // non-empty cells, largest volume first
  double fit_error = 0.0;                     // sum |V_k - V_k*| / V_parent after fitting
  std::size_t dropped_cells = 0;              // targets whose cell came out empty
  int tessellations = 0;
};

// Tessellates `parent` (its body frame) into cells following `target_volumes_m3` (any order, all
// > 0; rescaled to sum to the parent's volume: here nothing goes to fines, the resolved-mass rules
// of phase B decide what is kept). `contact_point_m` (parent body frame, on or near the surface) is
// where the small cells go: the targets sorted small to large fill successive distance shells
// around it, each shell holding its cumulative share of the parent's volume (measured on a sample
// of points drawn uniformly inside the parent), one generator per shell. Deterministic for the
// same generator state.
PolyhedralFragmentation tessellatePolyhedron(const ConvexPolyhedron& parent, std::span<const double> target_volumes_m3,
                                             const Vec3& contact_point_m, const PowerFitOptions& options, std::mt19937_64& rng);

}  // namespace rocksweep::engine::shape
