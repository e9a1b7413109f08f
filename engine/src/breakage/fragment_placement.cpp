#include <rocksweep/engine/breakage/fragment_placement.hpp>

#include <algorithm>
#include <cmath>

namespace rocksweep::engine::breakage {

ProxyPlacement placeProxies(const std::vector<Eigen::Vector3d>& centroids_m,
                            const std::vector<double>& equivalent_radii_m,
                            const std::vector<SphereObstacle>& obstacles, std::optional<double> ground_z_m,
                            const PlacementOptions& options) {
  ProxyPlacement out;
  out.position_m = centroids_m;
  const std::size_t n = centroids_m.size();
  out.radius_m.assign(n, 0.0);
  const double min_radius_fraction = options.min_radius_fraction;
  // Sibling relaxation (see PlacementOptions): pairwise push-apart weighted by volume.
  for (int it = 0; it < options.relax_iterations; ++it) {
    bool moved = false;
    for (std::size_t a = 0; a < n; ++a) {
      for (std::size_t b = a + 1; b < n; ++b) {
        const double ra = options.relax_target * equivalent_radii_m[a], rb = options.relax_target * equivalent_radii_m[b];
        Eigen::Vector3d d = out.position_m[b] - out.position_m[a];
        const double dist = d.norm();
        const double overlap = ra + rb - dist;
        if (overlap <= 0.0 || dist <= 0.0) continue;
        const double va = ra * ra * ra, vb = rb * rb * rb;
        d /= dist;
        out.position_m[a] -= (0.5 * overlap * vb / (va + vb)) * d;
        out.position_m[b] += (0.5 * overlap * va / (va + vb)) * d;
        moved = true;
      }
    }
    if (options.container) {
      const SphereObstacle& c = *options.container;
      for (std::size_t a = 0; a < n; ++a) {
        const Eigen::Vector3d d = out.position_m[a] - c.center_m;
        const double lim = std::max(0.0, c.radius_m - options.relax_target * equivalent_radii_m[a]);
        if (d.norm() > lim) out.position_m[a] = c.center_m + d * (lim / d.norm());
      }
    }
    if (!moved) break;
  }
  for (std::size_t k = 0; k < n; ++k) {
    Eigen::Vector3d& x = out.position_m[k];
    const double r_eq = equivalent_radii_m[k];
    const double clearance = min_radius_fraction * r_eq;
    const Eigen::Vector3d start = x;
    if (ground_z_m && x.z() - *ground_z_m < clearance) x.z() = *ground_z_m + clearance;
    for (const SphereObstacle& o : obstacles) {
      Eigen::Vector3d d = x - o.center_m;
      const double dist = d.norm();
      if (dist - o.radius_m >= clearance) continue;
      const Eigen::Vector3d dir = dist > 0.0 ? Eigen::Vector3d(d / dist) : Eigen::Vector3d::UnitZ();
      x = o.center_m + (o.radius_m + clearance) * dir;
    }
    out.max_push_m = std::max(out.max_push_m, (x - start).norm());
    double r = r_eq;
    if (ground_z_m) r = std::min(r, x.z() - *ground_z_m);
    for (const SphereObstacle& o : obstacles) r = std::min(r, (x - o.center_m).norm() - o.radius_m);
    // A push out of one obstacle into another leaves no clearance: keep a small proxy and let
    // the engine's energy audit account for any residual overlap.
    out.radius_m[k] = std::max(r, 0.05 * r_eq);
  }
  // Siblings. Equal-volume spheres of cells that tile the parent must overlap (a sphere packing
  // fills at most ~64 %), so radii shrink; done pairwise-independently so that a fragment shrinks
  // only by its worst pair, not by the product of all of them:
  // (1) each pair's centre distance is split in proportion to the radii: r_a <= d r_a / (r_a + r_b);
  //     every pair then satisfies r_a + r_b <= d at once;
  // (2) the slack this leaves is handed back, smallest-first order not needed since radii only grow
  //     up to r_a <= min(r_eq, d_ab - r_b) against the current neighbours (one sweep).
  // O(n^2) over the fragments of one event (n <= max_fragments_per_event).
  std::vector<double> limit = out.radius_m;
  for (std::size_t a = 0; a < n; ++a) {
    for (std::size_t b = a + 1; b < n; ++b) {
      const double ra = out.radius_m[a], rb = out.radius_m[b];
      const double dist = (out.position_m[a] - out.position_m[b]).norm();
      if (dist >= ra + rb) continue;
      limit[a] = std::min(limit[a], dist * ra / (ra + rb));
      limit[b] = std::min(limit[b], dist * rb / (ra + rb));
    }
  }
  std::vector<double> cap = out.radius_m;  // obstacle / equal-volume bound
  out.radius_m = limit;
  for (std::size_t a = 0; a < n; ++a) {
    double r = cap[a];
    for (std::size_t b = 0; b < n; ++b) {
      if (b == a) continue;
      r = std::min(r, (out.position_m[a] - out.position_m[b]).norm() - out.radius_m[b]);
    }
    out.radius_m[a] = std::max(out.radius_m[a], r * (1.0 - 1e-12));
  }
  return out;
}

}  // namespace rocksweep::engine::breakage
