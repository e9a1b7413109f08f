#pragma once
// Narrow phase for convex polyhedra: against a half-space (the ground), another polyhedron, or a
// sphere (docs/POLYHEDRA.md §3). Hand-written on Eigen: the overlap of two convex bodies is the
// smaller body clipped by the larger body's face planes, an exact convex polyhedron I whose
// volume, centroid and vector area give a contact normal, depth and point that are continuous in
// the poses and need no tolerance tuned to the body size (libccd's MPR/GJK/EPA were measured
// against it: bench/polyhedra_bench.cpp and docs/POLYHEDRA.md).
#include <cmath>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include <rocksweep/engine/shape/convex_polyhedron.hpp>

namespace rocksweep::engine::shape {

// A shape at a pose: vertex positions and face normals turned into world axes, kept relative to
// the centroid so that pairs are computed in a frame local to the pair (no loss of digits far from
// the world origin). Phase B rebuilds one per polyhedron that has a neighbour pair, once per step.
class WorldPolyhedron {
 public:
  WorldPolyhedron() = default;
  WorldPolyhedron(const ConvexPolyhedron& shape, const Vec3& centre_m, const Quat& orientation) {
    set(shape, centre_m, orientation);
  }
  void set(const ConvexPolyhedron& shape, const Vec3& centre_m, const Quat& orientation);

  const ConvexPolyhedron& shape() const { return *shape_; }
  const Vec3& centre_m() const { return centre_; }
  double boundingRadius_m() const { return shape_->boundingRadius_m(); }
  std::span<const Vec3> arms() const { return arms_; }        // vertex - centre, world axes
  std::span<const Vec3> normals() const { return normals_; }  // outward face normals, world axes
  // Face f as the half-space n . (x - origin) <= offset in a frame whose origin is `origin`.
  Plane planeAt(std::size_t f, const Vec3& origin) const {
    return {normals_[f], shape_->planes()[f].offset_m + normals_[f].dot(centre_ - origin)};
  }

 private:
  const ConvexPolyhedron* shape_ = nullptr;
  Vec3 centre_ = Vec3::Zero();
  std::vector<Vec3> arms_, normals_;
};

// One contact between body A and body B (or the ground, or a sphere, as B).
struct ContactGeometry {
  bool touching = false;
  Vec3 normal = Vec3::UnitZ();  // unit, from A towards B
  double depth_m = 0.0;         // largest penetration along the normal
  Vec3 point_m = Vec3::Zero();  // world point where the force acts
  double volume_m3 = 0.0;       // overlap volume (polyhedron pairs; 0 for the ground and spheres)
  double area_m2 = 0.0;         // |vector area| of A's part of the overlap's surface (pairs)
  bool deep = false;            // one body inside the other: the normal falls back to centre-centre
  // Sums over the contact's Hertz points of depth^(1/2), depth^(3/2), depth^(5/2): one point (the
  // depth) for a pair or a sphere, one per penetrating vertex for the ground (docs/POLYHEDRA.md §4).
  double sum_depth_1_2 = 0.0, sum_depth_3_2 = 0.0, sum_depth_5_2 = 0.0;
  void setSinglePoint(double depth) {
    const double r = std::sqrt(depth);
    sum_depth_1_2 = r, sum_depth_3_2 = depth * r, sum_depth_5_2 = depth * depth * r;
  }
  // Pairs of polyhedra: the volume depth h = 2 V / |S| (S: the vector area of I's faces on the
  // clipped body's boundary; a spherical cap gives its depth) and its exact gradient with respect
  // to B's pose, dh = grad_x . dx_B + grad_theta . dtheta_B with the turn about `gradient_origin_m`.
  // The pair law books Hertz on h, U(h), and applies -U'(h) grad h: exactly conservative
  // (docs/POLYHEDRA.md §3-4).
  bool has_volume_depth = false;
  double volume_depth_m = 0.0;
  Vec3 volume_depth_grad_x = Vec3::Zero(), volume_depth_grad_theta = Vec3::Zero();
  Vec3 gradient_origin_m = Vec3::Zero();
};

// What separated a pair the last time it was tested (phase B keeps one in each PairState): the
// same feature is tried first, so a separated pair in the skin costs one pass over one body's
// vertices instead of a full test.
struct SeparationCache {
  enum Kind : std::int8_t { kNone = 0, kFaceOfA = 1, kFaceOfB = 2, kAxis = 3 };
  std::int8_t kind = kNone;
  std::int32_t face = 0;
  Vec3 axis = Vec3::Zero();  // kAxis: a world direction along which A's and B's projections are apart
  // The test that separated the pair last: how far the other body's nearest vertex stood above a
  // face test's floor, or the axis's gap less its rounding (a lower bound), m; 0 when unknown.
  double gap_m = 0.0;
};

// Holds the scratch of the clipping (reused: no allocation once warmed up). Not thread-safe: one
// per thread.
class NarrowPhase {
 public:
  // A against the solid half-space {x : n . x <= d} (the ground: n = +z, d = z_g). Every vertex
  // below the surface is a Hertz point: the normal is -n (from A into the ground), the depth the
  // deepest vertex's, the point the Hertz-force-weighted mean of the vertices (midway to the
  // surface), so the summed force derives from a potential and a resting face feels no torque.
  ContactGeometry polyhedronHalfSpace(const WorldPolyhedron& a, const Plane& solid);
  // Overlap I of two polyhedra, clipped exactly: its volume depth h = 2 V / |S| with the gradient
  // (above); the normal is the direction in which h falls fastest as B moves (from A to B), the
  // point I's centroid. Depth: I's thickness along the thinnest of {S/|S|, I's face normals} (the
  // overlap guard and the push-out; face on face the gap, corner on face the tip's depth).
  // `witness_m` (optional, world frame): a point that may lie inside both bodies, e.g. the pair's
  // last contact point; when it does (by 1e-9 of the pair's size) the separation tests are skipped.
  // The result is the same with or without it, bit for bit.
  ContactGeometry polyhedronPolyhedron(const WorldPolyhedron& a, const WorldPolyhedron& b, SeparationCache& cache,
                                       const Vec3* witness_m = nullptr);
  // A and the sphere (centre, radius) as B: the closest point of A to the centre; the point is
  // midway between A's surface point and the sphere's deepest point.
  ContactGeometry polyhedronSphere(const WorldPolyhedron& a, const Vec3& centre_m, double radius_m);

 private:
  struct Poly {
    std::uint32_t begin, count;
    std::uint8_t owner;  // 0: a face of the clipped body, 1: a cut by the other body
    std::int32_t face;   // owner 0: the clipped body's face
  };
  struct Integrals {
    double volume = 0.0;
    Vec3 first = Vec3::Zero();                      // first moment (local frame)
    Vec3 area[2] = {Vec3::Zero(), Vec3::Zero()};    // vector area per owner
    Vec3 moment[2] = {Vec3::Zero(), Vec3::Zero()};  // sum of x cross n dA per owner (local frame)
  };
  void load(const WorldPolyhedron& body);
  // Keeps {p.signedDistance <= 0}; the edges it makes carry `label` (the cutting face). False:
  // nothing strictly inside is left.
  bool clip(const Plane& p, double eps, std::int32_t label);
  Integrals integrate();
  ContactGeometry finish(const Integrals& in, const Vec3& n_clipped_to_other, const Vec3& origin) const;
  // The first of the cross products of A's edges `ea` with B's edges `eb` (in that order) that
  // separates A from B (at ab), cached with its gap (`extent_m`: the pair's size, for the gap's
  // rounding); false if none does.
  static bool edgeAxis(const WorldPolyhedron& a, const WorldPolyhedron& b, const Vec3& ab, std::span<const int> ea,
                       std::span<const int> eb, double extent_m, SeparationCache& cache);
  // The same over every pair of edges whose arcs cross on the Gauss map (a face of the Minkowski
  // difference: the only edge axes that can be the best separating one; Gregorius, GDC 2013).
  static bool minkowskiEdgeAxis(const WorldPolyhedron& a, const WorldPolyhedron& b, const Vec3& ab, double extent_m,
                                SeparationCache& cache);
  // h = 2 V / |S| of the clipped body `small` and its gradient as the other body `large` moves.
  void volumeDepth(const Integrals& in, const WorldPolyhedron& small, const WorldPolyhedron& large, ContactGeometry& g) const;

  std::vector<Vec3> pts_, next_pts_, cap_, poly_area_;
  std::vector<std::int32_t> label_, next_label_;  // per point: the cut its outgoing edge lies on (-1: none)
  std::vector<Poly> polys_, next_polys_;
  std::vector<double> dist_;
  std::vector<std::pair<double, int>> order_, cuts_;
  std::vector<int> near_a_, near_b_;
};

}  // namespace rocksweep::engine::shape
