#include <rocksweep/engine/breakage/fragment_placement.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace rocksweep::engine::breakage {
namespace {

constexpr int kPushSweeps = 8;  // a push out of one obstacle can end in another or below ground

// Free room around a point: distance to the nearest obstacle surface or the ground plane.
double clearanceAt(const Eigen::Vector3d& p, const std::vector<SphereObstacle>& obstacles, std::optional<double> ground_z_m) {
  double c = std::numeric_limits<double>::infinity();
  if (ground_z_m) c = std::min(c, p.z() - *ground_z_m);
  for (const SphereObstacle& o : obstacles) c = std::min(c, (p - o.center_m).norm() - o.radius_m);
  return c;
}

// Moves x out of every obstacle (and above the ground) to the given clearance, along each
// obstacle's normal, for up to kPushSweeps sweeps.
void pushOut(Eigen::Vector3d& x, double clearance, const std::vector<SphereObstacle>& obstacles,
             std::optional<double> ground_z_m) {
  for (int sweep = 0; sweep < kPushSweeps && clearanceAt(x, obstacles, ground_z_m) < clearance * (1.0 - 1e-9); ++sweep) {
    if (ground_z_m && x.z() - *ground_z_m < clearance) x.z() = *ground_z_m + clearance;
    for (const SphereObstacle& o : obstacles) {
      const Eigen::Vector3d d = x - o.center_m;
      const double dist = d.norm();
      if (dist - o.radius_m >= clearance) continue;
      const Eigen::Vector3d dir = dist > 0.0 ? Eigen::Vector3d(d / dist) : Eigen::Vector3d::UnitZ();
      x = o.center_m + (o.radius_m + clearance) * dir;
    }
  }
}

}  // namespace

ProxyPlacement placeProxies(const std::vector<Eigen::Vector3d>& centroids_m, const std::vector<double>& equivalent_radii_m,
                            const std::vector<SphereObstacle>& obstacles, std::optional<double> ground_z_m,
                            const PlacementOptions& options) {
  ProxyPlacement out;
  out.position_m = centroids_m;
  const std::size_t n = centroids_m.size();
  out.radius_m.assign(n, 0.0);
  out.trapped.assign(n, false);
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
  const auto clearance = [&](const Eigen::Vector3d& p) { return clearanceAt(p, obstacles, ground_z_m); };
  // Where a proxy finds no room after the push-outs, it is moved toward this point (the parent's
  // centre: the parent occupied that space, so it is free of other bodies up to its own overlaps).
  Eigen::Vector3d anchor = Eigen::Vector3d::Zero();
  if (options.container) {
    anchor = options.container->center_m;
  } else {
    for (const auto& c : centroids_m) anchor += c / static_cast<double>(std::max<std::size_t>(n, 1));
  }
  constexpr int kAnchorSteps = 20;  // points tried on the segment proxy -> anchor
  for (std::size_t k = 0; k < n; ++k) {
    Eigen::Vector3d& x = out.position_m[k];
    const double r_eq = equivalent_radii_m[k];
    const double target = min_radius_fraction * r_eq;
    const double min_room = 0.05 * r_eq;  // smallest proxy accepted without moving to the anchor
    const Eigen::Vector3d start = x;
    pushOut(x, target, obstacles, ground_z_m);
    if (clearance(x) < min_room) {
      // Trapped between obstacles / the ground: a proxy left there would be inserted inside another
      // body (overlaps of several radii). Take the first point toward the anchor with room enough,
      // else the roomiest one.
      const Eigen::Vector3d from = x;
      double best = clearance(x);
      for (int s = 1; s <= kAnchorSteps; ++s) {
        const Eigen::Vector3d p = from + (static_cast<double>(s) / kAnchorSteps) * (anchor - from);
        const double c = clearance(p);
        if (c > best) best = c, x = p;
        if (c >= target) break;
      }
    }
    out.max_push_m = std::max(out.max_push_m, (x - start).norm());
    const double r = std::min(r_eq, clearance(x));
    out.trapped[k] = r < options.trapped_fraction * r_eq * (1.0 - 1e-6);
    // Only if no point had room (the parent itself was pressed deeper than its radius) does a small
    // proxy keep a residual overlap, which the engine's energy audit accounts for.
    out.radius_m[k] = r > 0.0 ? r : min_room;
  }
  // With siblings_pass_through the engine exempts overlapping siblings from contact until they
  // first separate, so every proxy keeps its room-limited radius (true size and density).
  if (options.siblings_pass_through) return out;
  // Siblings. Equal-volume spheres of cells that tile the parent must overlap (a sphere packing
  // fills at most ~64 %), so radii shrink; done pairwise-independently so that a fragment shrinks
  // only by its worst pair, not by the product of all of them:
  // (1) each pair's centre distance is split in proportion to the radii: r_a <= d r_a / (r_a + r_b);
  //     every pair then satisfies r_a + r_b <= d at once;
  // (2) the slack this leaves is handed back, up to r_a <= min(cap_a, d_ab - r_b) against the
  //     current neighbours (one sweep).
  // O(n^2) over the fragments of one event (n <= max_fragments_per_event).
  std::vector<double> limit = out.radius_m;
  for (std::size_t a = 0; a < n; ++a) {
    if (out.trapped[a]) continue;
    for (std::size_t b = a + 1; b < n; ++b) {
      if (out.trapped[b]) continue;
      const double ra = out.radius_m[a], rb = out.radius_m[b];
      const double dist = (out.position_m[a] - out.position_m[b]).norm();
      if (dist >= ra + rb) continue;
      limit[a] = std::min(limit[a], dist * ra / (ra + rb));
      limit[b] = std::min(limit[b], dist * rb / (ra + rb));
    }
  }
  const std::vector<double> cap = out.radius_m;  // obstacle / equal-volume bound
  out.radius_m = limit;
  for (std::size_t a = 0; a < n; ++a) {
    if (out.trapped[a]) continue;
    double r = cap[a];
    for (std::size_t b = 0; b < n; ++b) {
      if (b != a && !out.trapped[b]) r = std::min(r, (out.position_m[a] - out.position_m[b]).norm() - out.radius_m[b]);
    }
    out.radius_m[a] = std::max(out.radius_m[a], r * (1.0 - 1e-12));
  }
  return out;
}

}  // namespace rocksweep::engine::breakage
