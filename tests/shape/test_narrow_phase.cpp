// Narrow phase against exact cases, and against voro++ as an oracle for overlap volumes.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include <voro++/voro++.hh>

#include <rocksweep/engine/shape/convex_polyhedron.hpp>
#include <rocksweep/engine/shape/narrow_phase.hpp>

using namespace rocksweep::engine::shape;

namespace {
const double kS2 = std::sqrt(2.0), kS3 = std::sqrt(3.0);

ContactGeometry pair(const ConvexPolyhedron& sa, const Vec3& xa, const Quat& qa, const ConvexPolyhedron& sb, const Vec3& xb,
                     const Quat& qb) {
  NarrowPhase np;
  SeparationCache cache;
  return np.polyhedronPolyhedron(WorldPolyhedron(sa, xa, qa), WorldPolyhedron(sb, xb, qb), cache);
}

// Overlap volume of two placed polyhedra by voro++: a cell cut by every face plane of both, with
// its origin at a point inside the overlap.
double voroOverlap(const WorldPolyhedron& a, const WorldPolyhedron& b, const Vec3& inside) {
  voro::voronoicell cell;
  const double big = 4.0 * (a.boundingRadius_m() + b.boundingRadius_m());
  cell.init(-big, big, -big, big, -big, big);
  for (const WorldPolyhedron* w : {&a, &b})
    for (std::size_t f = 0; f < w->normals().size(); ++f) {
      const Plane p = w->planeAt(f, inside);
      if (!cell.plane(p.normal.x(), p.normal.y(), p.normal.z(), 2.0 * p.offset_m)) return 0.0;
    }
  return cell.volume();
}

ConvexPolyhedron randomCell(std::mt19937_64& rng, double size) {
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<Vec3> pts;
  for (int i = 0; i < 40; ++i) pts.push_back(size * Vec3(g(rng), 0.6 * g(rng), 1.3 * g(rng)).normalized());
  return ConvexPolyhedron::fromPoints(pts).shape;
}

Quat randomRotation(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  return Quat(g(rng), g(rng), g(rng), g(rng)).normalized();
}
}  // namespace

TEST(NarrowPhase, FaceOnFace) {
  const ConvexPolyhedron cube = ConvexPolyhedron::box(Vec3(1, 1, 1));
  const Quat id = Quat::Identity();
  for (double d : {1e-9, 1e-3, 0.3}) {  // shallow to deep
    const ContactGeometry g = pair(cube, Vec3::Zero(), id, cube, Vec3(0.3, 0.2, 1.0 - d), id);
    ASSERT_TRUE(g.touching) << d;
    // d is exact to the rounding of the position 1 - d (1e-16 m).
    EXPECT_NEAR(g.volume_m3, 0.7 * 0.8 * d, 1e-12 * d + 1e-16) << d;
    EXPECT_NEAR(g.depth_m, d, 1e-12 * d + 2e-16) << d;
    EXPECT_LT((g.point_m - Vec3(0.15, 0.1, 0.5 - 0.5 * d)).norm(), 1e-12) << d;
    if (d < 0.01) {
      EXPECT_NEAR(g.area_m2, 0.7 * 0.8, 1e-5) << d;
    }
    // h = 2 V / |S|, S of A's faces inside B: the footprint (0.7 x 0.8, +z) and the strips of A's
    // faces x = +0.5 (0.8 d, +x) and y = +0.5 (0.7 d, +y); so the volume depth is 2 d to O(d^2).
    ASSERT_TRUE(g.has_volume_depth);
    const double s = Vec3(0.8 * d, 0.7 * d, 0.56).norm();
    EXPECT_NEAR(g.volume_depth_m, 2.0 * 0.56 * d / s, 1e-12 * d + 1e-16) << d;
    // The side strips make h depend on the lateral offset too: the normal turns by O(d).
    EXPECT_LT((g.normal - Vec3::UnitZ()).norm(), 0.5 * d) << d;
  }
}

TEST(NarrowPhase, EdgeOnCrossedEdge) {
  // A's top is an edge along x, B's bottom an edge along y: the overlap is |x| <= t, |y| <= d - t
  // for t in [0, d], volume 2 d^3 / 3, centroid at half depth.
  const ConvexPolyhedron cube = ConvexPolyhedron::box(Vec3(1, 1, 1));
  const Quat qa(Eigen::AngleAxisd(M_PI / 4, Vec3::UnitX())), qb(Eigen::AngleAxisd(M_PI / 4, Vec3::UnitY()));
  const double d = 1e-3;
  const ContactGeometry g = pair(cube, Vec3::Zero(), qa, cube, Vec3(0, 0, kS2 - d), qb);
  ASSERT_TRUE(g.touching);
  EXPECT_NEAR(g.volume_m3, 2.0 * d * d * d / 3.0, 1e-9 * d * d * d);
  EXPECT_NEAR(g.depth_m, d, 1e-9 * d);
  EXPECT_LT((g.normal - Vec3::UnitZ()).norm(), 1e-9);
  EXPECT_LT((g.point_m - Vec3(0, 0, kS2 / 2 - d / 2)).norm(), 1e-12);
  // A's part of I's surface projects onto the diamond |x| + |y| <= d: |S| = 2 d^2, h = 2 d / 3.
  EXPECT_NEAR(g.volume_depth_m, 2.0 * d / 3.0, 1e-9 * d);
  // With a gap instead, no face separates them (only the edge-edge axis): still no contact.
  SeparationCache cache;
  NarrowPhase np;
  const ContactGeometry s =
      np.polyhedronPolyhedron(WorldPolyhedron(cube, Vec3::Zero(), qa), WorldPolyhedron(cube, Vec3(0, 0, kS2 + d), qb), cache);
  EXPECT_FALSE(s.touching);
}

TEST(NarrowPhase, VertexOnFace) {
  // B's corner points down into A's top face: a trirectangular corner of legs sqrt(3) d,
  // volume sqrt(3)/2 d^3 over a triangle of area 3 sqrt(3)/2 d^2 (so h = 2 d / 3), normal exactly
  // A's face normal, the point I's centroid at a quarter of the depth.
  const ConvexPolyhedron cube = ConvexPolyhedron::box(Vec3(1, 1, 1));
  const Quat qb = Quat::FromTwoVectors(Vec3(1, 1, 1).normalized(), -Vec3::UnitZ());
  const double d = 2e-3;
  const Vec3 xb(0.1, -0.2, 0.5 + kS3 / 2 - d);
  const ContactGeometry g = pair(cube, Vec3::Zero(), Quat::Identity(), cube, xb, qb);
  ASSERT_TRUE(g.touching);
  EXPECT_NEAR(g.volume_m3, kS3 / 2 * d * d * d, 1e-9 * d * d * d);
  EXPECT_NEAR(g.depth_m, d, 1e-9 * d);
  EXPECT_LT((g.normal - Vec3::UnitZ()).norm(), 1e-12);
  EXPECT_LT((g.point_m - Vec3(0.1, -0.2, 0.5 - d / 4)).norm(), 1e-12);
  EXPECT_NEAR(g.volume_depth_m, 2.0 * d / 3.0, 1e-9 * d);
}

TEST(NarrowPhase, TinyBodyOnALargeOne) {
  // 100:1: a 1 cm cube on a 1 m cube, face on face and corner first, far from the origin.
  const ConvexPolyhedron big = ConvexPolyhedron::box(Vec3(1, 1, 1));
  const ConvexPolyhedron small = ConvexPolyhedron::box(Vec3(0.01, 0.01, 0.01));
  const Vec3 at(1000.0, -250.0, 30.0);
  const double d = 1e-6;
  ContactGeometry g = pair(big, at, Quat::Identity(), small, at + Vec3(0.2, 0.3, 0.505 - d), Quat::Identity());
  ASSERT_TRUE(g.touching);
  EXPECT_NEAR(g.volume_m3, 1e-4 * d, 1e-6 * 1e-4 * d);
  EXPECT_NEAR(g.depth_m, d, 1e-6 * d);
  EXPECT_LT((g.normal - Vec3::UnitZ()).norm(), 1e-9);
  EXPECT_LT((g.point_m - (at + Vec3(0.2, 0.3, 0.5 - 0.5 * d))).norm(), 1e-10);
  // The same small cube on the ground plane z = 30.5 gives the same contact.
  NarrowPhase np;
  const ContactGeometry h = np.polyhedronHalfSpace(WorldPolyhedron(small, at + Vec3(0.2, 0.3, 0.505 - d), Quat::Identity()),
                                                   Plane{Vec3::UnitZ(), at.z() + 0.5});
  ASSERT_TRUE(h.touching);
  EXPECT_NEAR(h.depth_m, g.depth_m, 1e-6 * d);
  EXPECT_NEAR(h.sum_depth_3_2, 4.0 * std::pow(d, 1.5), 1e-6 * h.sum_depth_3_2);  // four corners
  EXPECT_LT((h.point_m - g.point_m).norm(), 1e-10);
  // Corner first, the big body as B (the small one is clipped either way).
  const Quat qs = Quat::FromTwoVectors(Vec3(1, 1, 1).normalized(), -Vec3::UnitZ());
  g = pair(small, at + Vec3(-0.4, 0.1, 0.5 + 0.005 * kS3 - d), qs, big, at, Quat::Identity());
  ASSERT_TRUE(g.touching);
  EXPECT_NEAR(g.volume_m3, kS3 / 2 * d * d * d, 1e-6 * kS3 / 2 * d * d * d);
  EXPECT_LT((g.normal + Vec3::UnitZ()).norm(), 1e-9);  // from A (small, above) down to B
}

TEST(NarrowPhase, RotatingThePairRotatesTheContact) {
  const ConvexPolyhedron cube = ConvexPolyhedron::box(Vec3(0.4, 0.6, 0.5));
  const ConvexPolyhedron tet = ConvexPolyhedron::regularTetrahedron(0.5);
  const Quat qa(Eigen::AngleAxisd(0.2, Vec3(1, 0, 1).normalized()));
  const Quat qb(Eigen::AngleAxisd(1.1, Vec3(0, 1, 1).normalized()));
  const Vec3 xb(0.05, 0.1, 0.42);
  const ContactGeometry g = pair(cube, Vec3::Zero(), qa, tet, xb, qb);
  ASSERT_TRUE(g.touching);
  const Quat turn(Eigen::AngleAxisd(2.3, Vec3(-1, 2, 0.5).normalized()));
  const Vec3 shift(-40.0, 7.0, 12.0);
  const ContactGeometry h = pair(cube, shift, turn * qa, tet, shift + turn * xb, turn * qb);
  ASSERT_TRUE(h.touching);
  EXPECT_NEAR(h.volume_m3, g.volume_m3, 1e-9 * g.volume_m3);
  EXPECT_NEAR(h.depth_m, g.depth_m, 1e-9 * g.depth_m);
  EXPECT_LT((h.normal - turn * g.normal).norm(), 1e-9);
  EXPECT_LT((h.point_m - (shift + turn * g.point_m)).norm(), 1e-12);
  // Swapping A and B flips the normal and nothing else.
  const ContactGeometry s = pair(tet, xb, qb, cube, Vec3::Zero(), qa);
  ASSERT_TRUE(s.touching);
  EXPECT_NEAR(s.volume_m3, g.volume_m3, 1e-12 * g.volume_m3);
  EXPECT_LT((s.normal + g.normal).norm(), 1e-12);
  EXPECT_LT((s.point_m - g.point_m).norm(), 1e-14);
}

TEST(NarrowPhase, OverlapVolumesMatchVoronoiCells) {
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  NarrowPhase np;
  int touching = 0;
  for (int k = 0; k < 60; ++k) {
    const double size_b = k % 3 == 0 ? 0.02 : 0.4 + 0.6 * u(rng);  // a third at up to 50:1
    const ConvexPolyhedron a = randomCell(rng, 1.0), b = randomCell(rng, size_b);
    const WorldPolyhedron wa(a, Vec3::Zero(), randomRotation(rng));
    const Vec3 dir = Vec3(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5).normalized();
    const double reach = a.boundingRadius_m() + b.boundingRadius_m();
    const WorldPolyhedron wb(b, dir * reach * (0.55 + 0.4 * u(rng)), randomRotation(rng));
    SeparationCache cache;
    const ContactGeometry g = np.polyhedronPolyhedron(wa, wb, cache);
    if (!g.touching) continue;
    ++touching;
    const double v = voroOverlap(wa, wb, g.point_m);
    EXPECT_NEAR(g.volume_m3, v, 1e-10 * v) << k;
    EXPECT_GT(g.depth_m, 0.0);
    EXPECT_NEAR(g.normal.norm(), 1.0, 1e-12);
  }
  EXPECT_GT(touching, 20);
}

TEST(NarrowPhase, SeparatedPairsAndSharedFaces) {
  const ConvexPolyhedron cube = ConvexPolyhedron::box(Vec3(1, 1, 1));
  NarrowPhase np;
  SeparationCache cache;
  const WorldPolyhedron a(cube, Vec3::Zero(), Quat::Identity());
  // Within the bounding spheres but apart along x: a face of A separates them, and is cached.
  const WorldPolyhedron b(cube, Vec3(1.1, 0.3, 0.0), Quat(Eigen::AngleAxisd(0.1, Vec3::UnitZ())));
  EXPECT_FALSE(np.polyhedronPolyhedron(a, b, cache).touching);
  EXPECT_NE(cache.kind, SeparationCache::kNone);
  const SeparationCache first = cache;
  EXPECT_FALSE(np.polyhedronPolyhedron(a, b, cache).touching);
  EXPECT_EQ(cache.kind, first.kind);
  EXPECT_EQ(cache.face, first.face);
  // Brought into contact, the stale cache does not hide it.
  const WorldPolyhedron c(cube, Vec3(0.99, 0.3, 0.0), Quat::Identity());
  EXPECT_TRUE(np.polyhedronPolyhedron(a, c, cache).touching);
  // Two cells sharing a face exactly (siblings): no overlap at all.
  cache = {};
  const ContactGeometry s = np.polyhedronPolyhedron(a, WorldPolyhedron(cube, Vec3(1.0, 0.25, -0.5), Quat::Identity()), cache);
  EXPECT_FALSE(s.touching);
  EXPECT_EQ(s.volume_m3, 0.0);
}

TEST(NarrowPhase, GroundContacts) {
  const ConvexPolyhedron cube = ConvexPolyhedron::box(Vec3(1, 1, 1));
  NarrowPhase np;
  const Plane ground{Vec3::UnitZ(), 2.0};
  const double d = 1e-4;
  // Face down, the four corners at depth d: the force acts at the face centre.
  ContactGeometry g = np.polyhedronHalfSpace(WorldPolyhedron(cube, Vec3(3, 4, 2.5 - d), Quat::Identity()), ground);
  ASSERT_TRUE(g.touching);
  EXPECT_NEAR(g.depth_m, d, 1e-12);
  EXPECT_NEAR(g.sum_depth_1_2, 4.0 * std::sqrt(d), 1e-9 * std::sqrt(d));
  EXPECT_NEAR(g.sum_depth_5_2, 4.0 * std::pow(d, 2.5), 1e-9 * std::pow(d, 2.5));
  EXPECT_LT((g.normal + Vec3::UnitZ()).norm(), 1e-15);
  EXPECT_LT((g.point_m - Vec3(3, 4, 2.0 - 0.5 * d)).norm(), 1e-12);
  // Tilted about y: the deeper edge carries more, the point moves towards it (restoring torque).
  const Quat tilt(Eigen::AngleAxisd(1e-4, Vec3::UnitY()));
  g = np.polyhedronHalfSpace(WorldPolyhedron(cube, Vec3(3, 4, 2.5 - d), tilt), ground);
  ASSERT_TRUE(g.touching);
  EXPECT_GT(g.point_m.x(), 3.0 + 0.01);
  EXPECT_NEAR(g.depth_m, d + 0.5e-4, 1e-8);
  // Corner down: one Hertz point at the corner.
  const Quat q = Quat::FromTwoVectors(Vec3(1, 1, 1).normalized(), -Vec3::UnitZ());
  g = np.polyhedronHalfSpace(WorldPolyhedron(cube, Vec3(0, 0, 2.0 + kS3 / 2 - d), q), ground);
  ASSERT_TRUE(g.touching);
  EXPECT_NEAR(g.depth_m, d, 1e-12);
  EXPECT_NEAR(g.sum_depth_3_2, std::pow(d, 1.5), 1e-9 * std::pow(d, 1.5));
  EXPECT_LT((g.point_m - Vec3(0, 0, 2.0 - d / 2)).norm(), 1e-12);
  EXPECT_FALSE(np.polyhedronHalfSpace(WorldPolyhedron(cube, Vec3(0, 0, 2.0 + kS3 / 2 + d), q), ground).touching);
  // A tilted plane: the cube's face on it.
  const Vec3 n = Vec3(0.3, 0, 1).normalized();
  const Quat on = Quat::FromTwoVectors(Vec3::UnitZ(), n);
  g = np.polyhedronHalfSpace(WorldPolyhedron(cube, (0.5 - d) * n, on), Plane{n, 0.0});
  ASSERT_TRUE(g.touching);
  EXPECT_NEAR(g.depth_m, d, 1e-12);
  EXPECT_LT((g.normal + n).norm(), 1e-15);
  EXPECT_LT((g.point_m + 0.5 * d * n).norm(), 1e-12);
}

TEST(NarrowPhase, SphereOnFaceEdgeVertexAndInside) {
  const ConvexPolyhedron cube = ConvexPolyhedron::box(Vec3(1, 1, 1));
  NarrowPhase np;
  const WorldPolyhedron a(cube, Vec3(1, 1, 1), Quat(Eigen::AngleAxisd(M_PI / 2, Vec3::UnitZ())));
  const double r = 0.1, d = 1e-3;
  struct Case {
    Vec3 dir;      // outward direction of the feature from A's centre
    double reach;  // centre-to-feature distance
  };
  for (const Case& c :
       {Case{Vec3::UnitZ(), 0.5}, Case{Vec3(1, 0, 1).normalized(), 0.5 * kS2}, Case{Vec3(1, -1, 1).normalized(), 0.5 * kS3}}) {
    const Vec3 centre = a.centre_m() + (c.reach + r - d) * c.dir;
    const ContactGeometry g = np.polyhedronSphere(a, centre, r);
    ASSERT_TRUE(g.touching);
    EXPECT_NEAR(g.depth_m, d, 1e-12);
    EXPECT_LT((g.normal - c.dir).norm(), 1e-12);
    EXPECT_LT((g.point_m - (a.centre_m() + (c.reach - 0.5 * d) * c.dir)).norm(), 1e-12);
    EXPECT_FALSE(np.polyhedronSphere(a, a.centre_m() + (c.reach + r + d) * c.dir, r).touching);
  }
  // Centre inside, nearest to the +x face.
  const ContactGeometry g = np.polyhedronSphere(a, a.centre_m() + Vec3(0.45, 0.1, 0.0), r);
  ASSERT_TRUE(g.touching);
  EXPECT_NEAR(g.depth_m, r + 0.05, 1e-12);
  EXPECT_LT((g.normal - Vec3::UnitX()).norm(), 1e-12);
}

TEST(NarrowPhase, VolumeDepthGradientIsTheDerivativeOfTheVolumeDepth) {
  // The pair law's force and torque are -U'(h) times this gradient, so the law is conservative
  // exactly when the gradient is the derivative of h (docs/POLYHEDRA.md §3). Shallow and deeper
  // contacts of random hulls (up to 3:1), both bodies' roles: central differences of h for
  // translations of B and for turns of B about the gradient's origin.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  NarrowPhase np;
  int checked = 0, off = 0;
  double worst = 0.0;
  for (int k = 0; k < 300; ++k) {
    const ConvexPolyhedron a = randomCell(rng, 1.0), b = randomCell(rng, 0.3 + 0.7 * u(rng));
    const bool b_small_first = k % 2 == 0;  // which body is clipped: swap the roles half the time
    const ConvexPolyhedron& sa = b_small_first ? a : b;
    const ConvexPolyhedron& sb = b_small_first ? b : a;
    const WorldPolyhedron wa(sa, Vec3::Zero(), randomRotation(rng));
    const Quat qb = randomRotation(rng);
    const Vec3 dir = Vec3(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5).normalized();
    double lo = 0.0, hi = sa.boundingRadius_m() + sb.boundingRadius_m();
    for (int it = 0; it < 60; ++it) {
      const double mid = 0.5 * (lo + hi);
      SeparationCache c;
      (np.polyhedronPolyhedron(wa, WorldPolyhedron(sb, dir * mid, qb), c).touching ? lo : hi) = mid;
    }
    const double depth = (k % 3 == 0 ? 3e-2 : 1e-3) * (0.1 + u(rng));
    const Vec3 xb = dir * (hi - depth);
    SeparationCache cache;
    const ContactGeometry g = np.polyhedronPolyhedron(wa, WorldPolyhedron(sb, xb, qb), cache);
    if (!g.touching || !g.has_volume_depth) continue;
    const auto h = [&](const Vec3& x, const Quat& q) {
      SeparationCache c;
      const ContactGeometry gg = np.polyhedronPolyhedron(wa, WorldPolyhedron(sb, x, q), c);
      return gg.touching ? gg.volume_depth_m : 0.0;
    };
    const double eps = 1e-7;
    Vec3 fd_x, fd_t;
    for (int i = 0; i < 3; ++i) {
      const Vec3 e = Vec3::Unit(i);
      fd_x[i] = (h(xb + eps * e, qb) - h(xb - eps * e, qb)) / (2 * eps);
      const Quat rp(Eigen::AngleAxisd(eps, e)), rm(Eigen::AngleAxisd(-eps, e));
      const Vec3& o = g.gradient_origin_m;
      fd_t[i] = (h(o + rp * (xb - o), rp * qb) - h(o + rm * (xb - o), rm * qb)) / (2 * eps);
    }
    const double scale = g.volume_depth_grad_x.norm() + g.volume_depth_grad_theta.norm();
    const double err = ((fd_x - g.volume_depth_grad_x).norm() + (fd_t - g.volume_depth_grad_theta).norm()) / scale;
    ++checked;
    // A vertex crossing a face within eps of the pose makes h kinked there: rare, and counted.
    if (err > 1e-5)
      ++off;
    else
      worst = std::max(worst, err);
    // The normal is the steepest descent of h as B moves: away from A.
    EXPECT_NEAR(g.normal.dot(-g.volume_depth_grad_x.normalized()), 1.0, 1e-12) << k;
  }
  std::printf("%d contacts: %d off by > 1e-5, the rest within %.2e\n", checked, off, worst);
  RecordProperty("worst_relative_error", std::to_string(worst));
  EXPECT_GT(checked, 250);
  EXPECT_LE(off, checked / 50);
  EXPECT_LT(worst, 1e-5);
}

// A witness point (the pair's last contact point in the engine) only skips separation tests that
// it proves cannot succeed: with any witness, inside both bodies, one or neither, the contact and
// the separation cache are the ones computed without it, bit for bit. Random hull pairs (up to 3:1)
// and tilted boxes face on face (the box pile's pairs), from overlapping to separated.
TEST(NarrowPhase, AWitnessPointChangesNoContact) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const ConvexPolyhedron box = ConvexPolyhedron::box(Vec3(0.08, 0.08, 0.08));
  const auto same = [](const ContactGeometry& x, const ContactGeometry& y, const SeparationCache& cx, const SeparationCache& cy) {
    return x.touching == y.touching && x.normal == y.normal && x.depth_m == y.depth_m && x.point_m == y.point_m &&
           x.volume_m3 == y.volume_m3 && x.area_m2 == y.area_m2 && x.deep == y.deep && x.sum_depth_1_2 == y.sum_depth_1_2 &&
           x.sum_depth_3_2 == y.sum_depth_3_2 && x.sum_depth_5_2 == y.sum_depth_5_2 && x.has_volume_depth == y.has_volume_depth &&
           x.volume_depth_m == y.volume_depth_m && x.volume_depth_grad_x == y.volume_depth_grad_x &&
           x.volume_depth_grad_theta == y.volume_depth_grad_theta && x.gradient_origin_m == y.gradient_origin_m &&
           cx.kind == cy.kind && cx.face == cy.face && cx.axis == cy.axis;
  };
  const auto insideAll = [](const WorldPolyhedron& w, const Vec3& x) {
    for (std::size_t f = 0; f < w.normals().size(); ++f)
      if (w.planeAt(f, x).offset_m < 1e-6) return false;
    return true;
  };
  NarrowPhase np;
  int touching = 0, witnessed = 0, separated = 0;
  for (int k = 0; k < 600; ++k) {
    const bool boxes = k % 3 == 0;
    const ConvexPolyhedron a = boxes ? box : randomCell(rng, 1.0);
    const ConvexPolyhedron b = boxes ? box : randomCell(rng, 0.33 + 0.67 * u(rng));
    const auto tilt = [&] {
      return Quat(Eigen::AngleAxisd(0.02 * (u(rng) - 0.5), Vec3::UnitX()) *
                  Eigen::AngleAxisd(0.02 * (u(rng) - 0.5), Vec3::UnitY()));
    };
    const Vec3 xa(100.0 * u(rng), -50.0, 3.0);  // away from the origin: the pair frame matters
    const WorldPolyhedron wa(a, xa, boxes ? tilt() : randomRotation(rng));
    Vec3 xb;
    if (boxes) {
      xb = xa + Vec3(0.004 * (u(rng) - 0.5), 0.004 * (u(rng) - 0.5), 0.08 - 0.002 * u(rng) + 0.0005);
    } else {
      const Vec3 dir = Vec3(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5).normalized();
      xb = xa + dir * (a.boundingRadius_m() + b.boundingRadius_m()) * (0.3 + 0.7 * u(rng));
    }
    const WorldPolyhedron wb(b, xb, boxes ? tilt() : randomRotation(rng));
    // Any cache state the engine can hold: none, or what the last call left.
    SeparationCache start;
    if (k % 2 == 1) {
      const WorldPolyhedron moved(b, xb + 0.01 * b.boundingRadius_m() * Vec3::UnitY(), Quat::Identity());
      (void)np.polyhedronPolyhedron(wa, moved, start);
    }
    SeparationCache c0 = start;
    const ContactGeometry g0 = np.polyhedronPolyhedron(wa, wb, c0);
    touching += g0.touching;
    separated += !g0.touching;
    std::vector<Vec3> witnesses = {xa, xb, 0.5 * (xa + xb), xa + 0.3 * (xb - xa), xa + 0.7 * (xb - xa)};
    if (g0.touching) witnesses.push_back(g0.point_m);
    for (int r = 0; r < 4; ++r)
      witnesses.push_back(xa + (xb - xa) * u(rng) + 0.02 * Vec3(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5));
    for (const Vec3& w : witnesses) {
      witnessed += insideAll(wa, w) && insideAll(wb, w);
      SeparationCache c1 = start;
      const ContactGeometry g1 = np.polyhedronPolyhedron(wa, wb, c1, &w);
      EXPECT_TRUE(same(g0, g1, c0, c1)) << "pair " << k << " witness " << w.transpose();
    }
  }
  EXPECT_GT(touching, 150);
  EXPECT_GT(separated, 50);
  EXPECT_GT(witnessed, 300);  // witnesses deep inside both: the shortcut was taken
}

TEST(NarrowPhase, APairFoundApartCachesATestThatSeparatesItAlone) {
  // Whatever path found a pair apart, the cache it leaves must separate the pair by itself (a face
  // with the other body's vertices above its floor, or an axis with the projections apart), with a
  // gap no larger than that test's: the next steps then test it alone, or skip it while the gap
  // stands (PolyhedralContacts::stillApart), instead of clipping the pair again.
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  NarrowPhase np;
  int apart = 0, by_axis = 0;
  for (int k = 0; k < 200; ++k) {
    const ConvexPolyhedron a = randomCell(rng, 1.0), b = randomCell(rng, 0.2 + 0.8 * u(rng));
    const WorldPolyhedron wa(a, Vec3(3.0, -2.0, 1.0), randomRotation(rng));
    // B just apart from A (a gap of 1e-4 of the pair's size, found by bisection along a random
    // direction): its nearest features to A anywhere, edges crossing edges among them.
    const Vec3 dir = Vec3(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5).normalized();
    const Quat qb = randomRotation(rng);
    const double reach = a.boundingRadius_m() + b.boundingRadius_m();
    double lo = 0.0, hi = reach;       // touching at lo, apart at hi
    for (int it = 0; it < 24; ++it) {  // to 6e-8 of the reach
      SeparationCache none;
      const double mid = 0.5 * (lo + hi);
      (np.polyhedronPolyhedron(wa, WorldPolyhedron(b, wa.centre_m() + mid * dir, qb), none).touching ? lo : hi) = mid;
    }
    const WorldPolyhedron wb(b, wa.centre_m() + (hi + 1e-4 * reach) * dir, qb);
    SeparationCache cache;
    if (np.polyhedronPolyhedron(wa, wb, cache).touching) continue;
    ++apart;
    const Vec3 ab = wb.centre_m() - wa.centre_m();
    const double size = wa.boundingRadius_m() + wb.boundingRadius_m();
    if (cache.kind == SeparationCache::kAxis) {
      ++by_axis;
      double hi_a = -1e300, lo_a = 1e300, hi_b = -1e300, lo_b = 1e300;
      for (const Vec3& x : wa.arms()) hi_a = std::max(hi_a, cache.axis.dot(x)), lo_a = std::min(lo_a, cache.axis.dot(x));
      for (const Vec3& x : wb.arms())
        hi_b = std::max(hi_b, cache.axis.dot(x + ab)), lo_b = std::min(lo_b, cache.axis.dot(x + ab));
      const double gap = std::max(lo_b - hi_a, lo_a - hi_b);
      ASSERT_GT(gap, 0.0) << "pair " << k;
      EXPECT_LE(cache.gap_m, gap) << "pair " << k;
    } else {
      ASSERT_TRUE(cache.kind == SeparationCache::kFaceOfA || cache.kind == SeparationCache::kFaceOfB) << "pair " << k;
      const bool of_a = cache.kind == SeparationCache::kFaceOfA;
      const WorldPolyhedron& owner = of_a ? wa : wb;
      const WorldPolyhedron& other = of_a ? wb : wa;
      const Plane p = owner.planeAt(static_cast<std::size_t>(cache.face), owner.centre_m());
      double m = 1e300;
      for (const Vec3& x : other.arms()) m = std::min(m, p.signedDistance(x + (other.centre_m() - owner.centre_m())));
      ASSERT_GT(m, -1e-12 * size) << "pair " << k;  // above the face test's floor
      EXPECT_LE(cache.gap_m, m + 1e-12 * size * (1 + 1e-9)) << "pair " << k;
    }
  }
  std::printf("apart %d, by an axis %d\n", apart, by_axis);
  EXPECT_GT(apart, 150);
  EXPECT_GT(by_axis, 20);
}
