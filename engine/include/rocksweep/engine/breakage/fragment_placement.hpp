#pragma once
// Sphere proxies for Laguerre fragments (the contact shape the DEM core handles today).
//
// Choice (documented, issue 3): each fragment keeps its cell's mass exactly, sits at its cell's
// centroid and moves with the parent's rigid-body velocity, but its *contact* radius may be
// smaller than the equal-volume radius: it is shrunk until it overlaps neither its siblings nor
// any other body (ground plane, neighbour spheres). A proxy whose centroid lies inside or too
// close to an obstacle (the part of the parent that was pressed into it) is first pushed out
// along the obstacle normal to a clearance of `min_radius_fraction` x its equal-volume radius.
// No new overlap means no elastic energy is created at insertion. Polyhedral contact would use the
// cells themselves (FragmentCell keeps volume, centroid and inertia; the vertices are one call away
// in laguerre_fragmenter.cpp).
#include <optional>
#include <vector>

#include <Eigen/Core>

namespace rocksweep::engine::breakage {

struct SphereObstacle {
  Eigen::Vector3d center_m{0, 0, 0};
  double radius_m = 0.0;
};

struct ProxyPlacement {
  std::vector<Eigen::Vector3d> position_m;  // possibly pushed out of obstacles
  std::vector<double> radius_m;             // contact radii, 0 < r <= equal-volume radius
  double max_push_m = 0.0;                  // largest push-out distance applied
  // Proxies that found less room than `trapped_fraction` x r_eq even after the push-outs and the
  // move toward the parent's centre: pressed between the parent's remnant and an obstacle. The
  // caller crushes them to fines; they take no part in the sibling shrinking.
  std::vector<bool> trapped;
};

struct PlacementOptions {
  double min_radius_fraction = 0.5;  // clearance a pushed-out proxy gets, x its equal-volume radius
  // Sibling relaxation before shrinking: proxies at `relax_target` x their equal-volume radius
  // push each other apart (small ones move more) for `relax_iterations` sweeps, staying inside
  // `container` (the parent sphere). Cells tile the parent but spheres cannot, so without it the
  // proxies shrink to ~0.7 r_eq (2.9x effective density); with it they keep more of their size.
  int relax_iterations = 0;
  double relax_target = 0.9;
  double trapped_fraction = 0.0;  // 0: never trapped (the proxy shrinks to whatever room it has)
  // Siblings may overlap: no sibling shrinking (the caller makes the engine exempt overlapping
  // siblings from contact until they separate, BreakageHost::replace). Obstacles must then exclude
  // the bodies the parent itself was exempt with.
  bool siblings_pass_through = false;
  std::optional<SphereObstacle> container;
};

// `ground_z_m`: the plane z = ground (bodies occupy z < ground), if any.
ProxyPlacement placeProxies(const std::vector<Eigen::Vector3d>& centroids_m, const std::vector<double>& equivalent_radii_m,
                            const std::vector<SphereObstacle>& obstacles, std::optional<double> ground_z_m,
                            const PlacementOptions& options = {});

}  // namespace rocksweep::engine::breakage
