// Convex polyhedron construction and exact mass properties.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>
#include <stdexcept>

#include <voro++/voro++.hh>

#include <rocksweep/engine/shape/convex_polyhedron.hpp>
#include <rocksweep/engine/shape/mass_properties.hpp>

using namespace rocksweep::engine::shape;

namespace {
double rel(double a, double b) { return std::abs(a - b) / std::abs(b); }

// Every vertex of s lies on or inside every face plane, and V - E + F = 2.
void expectConvexAndClosed(const ConvexPolyhedron& s) {
  const double tol = 1e-12 * s.boundingRadius_m();
  for (const Plane& p : s.planes())
    for (const Vec3& v : s.vertices()) EXPECT_LE(p.signedDistance(v), tol);
  EXPECT_EQ(static_cast<long>(s.vertices().size()) - static_cast<long>(s.edges().size()) + static_cast<long>(s.faceCount()), 2);
  for (std::size_t f = 0; f < s.faceCount(); ++f)
    for (int i : s.face(f)) EXPECT_NEAR(s.planes()[f].signedDistance(s.vertices()[static_cast<std::size_t>(i)]), 0.0, tol);
}
}  // namespace

TEST(ConvexPolyhedron, BoxMassPropertiesMatchClosedForm) {
  const Vec3 size(0.1, 0.2, 0.3);
  const ConvexPolyhedron b = ConvexPolyhedron::box(size);
  const double v = size.prod();
  EXPECT_LT(rel(b.volume_m3(), v), 1e-12);
  const Vec3 i = b.principalInertiaPerDensity_m5();
  EXPECT_LT(rel(i.x(), v * (0.04 + 0.09) / 12.0), 1e-12);
  EXPECT_LT(rel(i.y(), v * (0.01 + 0.09) / 12.0), 1e-12);
  EXPECT_LT(rel(i.z(), v * (0.01 + 0.04) / 12.0), 1e-12);
  EXPECT_LT(rel(b.boundingRadius_m(), 0.5 * size.norm()), 1e-12);
  EXPECT_LT(rel(b.equivalentRadius_m(), std::cbrt(3.0 * v / (4.0 * M_PI))), 1e-12);
  EXPECT_EQ(b.faceCount(), 6u);
  EXPECT_EQ(b.vertices().size(), 8u);
  EXPECT_EQ(b.edges().size(), 12u);
  expectConvexAndClosed(b);
  // The body axes are the box's: every vertex at (+-a/2, +-b/2, +-c/2).
  for (const Vec3& p : b.vertices()) EXPECT_LT((p.cwiseAbs() - 0.5 * size).norm(), 1e-15);
  // beta: at most the loose 1 + V r_b^2 / I_min (engine 0.10.0), which a 1:2:3 box does not reach.
  EXPECT_LT(b.rotationalMassFactor(), 1.0 + v * 0.25 * size.squaredNorm() / i.z());
}

// beta is the largest m / m_eff = 1 + V (r x n)^T I^-1 (r x n) (I per unit density) over points r
// of the body and unit normals n: no sampled point and normal exceeds it, and the best of them
// reach it, for a box, a sliver and an irregular hull.
TEST(ConvexPolyhedron, RotationalMassFactorIsTheLargestLeverArmEffect) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Vec3> hull;
  for (int k = 0; k < 30; ++k) hull.push_back(Vec3(g(rng), 0.5 * g(rng), 0.2 * g(rng)));
  const ConvexPolyhedron shapes[] = {ConvexPolyhedron::box(Vec3(0.1, 0.2, 0.3)), ConvexPolyhedron::box(Vec3(1.0, 0.05, 0.02)),
                                     ConvexPolyhedron::fromPoints(hull).shape};
  for (const ConvexPolyhedron& s : shapes) {
    const Vec3 inv = s.principalInertiaPerDensity_m5().cwiseInverse();
    const auto effect = [&](const Vec3& r, const Vec3& n) { return 1.0 + s.volume_m3() * r.cross(n).cwiseAbs2().dot(inv); };
    double best = 0.0;
    for (int k = 0; k < 200000; ++k) {
      // A point of the body (a vertex, or a mix of two), a random normal.
      const auto vs = s.vertices();
      const Vec3& a = vs[static_cast<std::size_t>(k) % vs.size()];
      const Vec3& c = vs[static_cast<std::size_t>(k / 7) % vs.size()];
      const Vec3 r = k % 2 ? a : Vec3(a + u(rng) * (c - a));
      const double e = effect(r, Vec3(g(rng), g(rng), g(rng)).normalized());
      EXPECT_LE(e, s.rotationalMassFactor() * (1.0 + 1e-12));
      best = std::max(best, e);
    }
    EXPECT_GT(best, 0.999 * s.rotationalMassFactor());
    const double loose = 1.0 + s.volume_m3() * s.boundingRadius_m() * s.boundingRadius_m() * inv.maxCoeff();
    EXPECT_LE(s.rotationalMassFactor(), loose * (1.0 + 1e-12));
  }
}

TEST(ConvexPolyhedron, TetrahedronMassPropertiesMatchClosedForm) {
  const double a = 0.37;
  const ConvexPolyhedron t = ConvexPolyhedron::regularTetrahedron(a);
  const double v = a * a * a / (6.0 * std::sqrt(2.0));
  EXPECT_LT(rel(t.volume_m3(), v), 1e-12);
  // Regular tetrahedron: isotropic, I = m a^2 / 20 about the centroid.
  for (int k = 0; k < 3; ++k) EXPECT_LT(rel(t.principalInertiaPerDensity_m5()[k], v * a * a / 20.0), 1e-12);
  EXPECT_LT(rel(t.boundingRadius_m(), a * std::sqrt(6.0) / 4.0), 1e-12);
  EXPECT_EQ(t.faceCount(), 4u);
  expectConvexAndClosed(t);
}

TEST(ConvexPolyhedron, IrregularTetrahedronAgainstClosedForm) {
  // Right-corner tetrahedron (0, a e_x, b e_y, c e_z): V = abc/6, centroid (a, b, c)/4, and
  // second moment about the origin integral x^2 dV = V a^2/10, integral x y dV = V a b/20.
  const double a = 0.3, b = 0.5, c = 0.7;
  const std::vector<Vec3> pts{{0, 0, 0}, {a, 0, 0}, {0, b, 0}, {0, 0, c}};
  const PlacedPolyhedron p = ConvexPolyhedron::fromPoints(pts);
  const double v = a * b * c / 6.0;
  EXPECT_LT(rel(p.shape.volume_m3(), v), 1e-12);
  EXPECT_LT((p.position_m - Vec3(a, b, c) / 4.0).norm(), 1e-14);
  const Vec3 ctr(a, b, c);
  Eigen::Matrix3d m0;
  m0 << a * a / 10, a * b / 20, a * c / 20, a * b / 20, b * b / 10, b * c / 20, a * c / 20, b * c / 20, c * c / 10;
  m0 *= v;
  const Eigen::Matrix3d mc = m0 - v * (ctr / 4.0) * (ctr / 4.0).transpose();
  const Eigen::Matrix3d inertia = Eigen::Matrix3d::Identity() * mc.trace() - mc;
  // The shape's diagonal principal inertia rotated back to the input frame is that tensor.
  const Eigen::Matrix3d r = p.orientation.toRotationMatrix();
  const Eigen::Matrix3d back = r * p.shape.principalInertiaPerDensity_m5().asDiagonal() * r.transpose();
  EXPECT_LT((back - inertia).norm() / inertia.norm(), 1e-12);
  // The placed body reproduces the input vertices.
  for (const Vec3& q : p.shape.vertices()) {
    double best = 1e9;
    for (const Vec3& x : pts) best = std::min(best, (p.toInput(q) - x).norm());
    EXPECT_LT(best, 1e-14);
  }
  expectConvexAndClosed(p.shape);
}

TEST(ConvexPolyhedron, HullOfAPointCloud) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  // Interior points plus the cube's corners: the hull is the cube.
  std::vector<Vec3> pts;
  for (int i = 0; i < 200; ++i) pts.emplace_back(u(rng), u(rng), u(rng));
  for (int i = 0; i < 8; ++i) pts.emplace_back(i & 1 ? 1.0 : -1.0, i & 2 ? 1.0 : -1.0, i & 4 ? 1.0 : -1.0);
  const PlacedPolyhedron cube = ConvexPolyhedron::fromPoints(pts);
  EXPECT_EQ(cube.shape.faceCount(), 6u);
  EXPECT_EQ(cube.shape.vertices().size(), 8u);
  EXPECT_LT(rel(cube.shape.volume_m3(), 8.0), 1e-12);
  EXPECT_LT(cube.position_m.norm(), 1e-14);
  // Points on a sphere: every input point lies inside the hull, every hull vertex is an input point.
  pts.clear();
  for (int i = 0; i < 300; ++i) pts.push_back(Vec3(u(rng), u(rng), u(rng)).normalized() * 0.2 + Vec3(5, -3, 1));
  const PlacedPolyhedron ball = ConvexPolyhedron::fromPoints(pts);
  expectConvexAndClosed(ball.shape);
  EXPECT_GT(ball.shape.faceCount(), 100u);
  for (const Vec3& x : pts) {
    const Vec3 b = ball.orientation.conjugate() * (x - ball.position_m);
    for (const Plane& pl : ball.shape.planes()) EXPECT_LE(pl.signedDistance(b), 1e-12);
  }
  // 300 random points on the sphere: the hull holds most of the sphere's volume.
  EXPECT_GT(ball.shape.volume_m3(), 0.9 * 4.0 / 3.0 * M_PI * 0.008);
  EXPECT_LT(ball.shape.volume_m3(), 4.0 / 3.0 * M_PI * 0.008);
  EXPECT_LT(ball.position_m.x() - 5.0, 0.01);
}

TEST(ConvexPolyhedron, FlatOrTooFewPointsAreRejected) {
  const std::vector<Vec3> flat{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {0.5, 0.5, 0}};
  EXPECT_THROW(ConvexPolyhedron::fromPoints(flat), std::invalid_argument);
  const std::vector<Vec3> three{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  EXPECT_THROW(ConvexPolyhedron::fromPoints(three), std::invalid_argument);
  EXPECT_THROW(ConvexPolyhedron::box(Vec3(1, 0, 1)), std::invalid_argument);
}

TEST(ConvexPolyhedron, VoronoiCellRoundTrip) {
  // A voro++ cell cut by random planes; the polyhedron built from its face loops has voro++'s
  // volume and centroid, and placed back it has the cell's vertices and faces.
  voro::voronoicell cell;
  cell.init(-1, 1, -1, 1, -1, 1);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 25; ++i) {
    const Vec3 n = Vec3(u(rng), u(rng), u(rng)).normalized();
    cell.plane(n.x(), n.y(), n.z(), 2.0 * (0.6 + 0.3 * std::abs(u(rng))));
  }
  const Vec3 at(0.3, -0.2, 1.5);
  std::vector<double> xyz;
  std::vector<int> fv;
  cell.vertices(at.x(), at.y(), at.z(), xyz);
  cell.face_vertices(fv);
  std::vector<Vec3> verts;
  for (std::size_t k = 0; k < xyz.size(); k += 3) verts.emplace_back(xyz[k], xyz[k + 1], xyz[k + 2]);
  const PlacedPolyhedron p = ConvexPolyhedron::fromFaceLoops(verts, fv);
  EXPECT_LT(rel(p.shape.volume_m3(), cell.volume()), 1e-12);
  double cx, cy, cz;
  cell.centroid(cx, cy, cz);
  EXPECT_LT((p.position_m - at - Vec3(cx, cy, cz)).norm(), 1e-13);
  EXPECT_EQ(p.shape.faceCount(), static_cast<std::size_t>(cell.number_of_faces()));
  EXPECT_EQ(p.shape.vertices().size(), verts.size());
  for (const Vec3& q : p.shape.vertices()) {
    double best = 1e9;
    for (const Vec3& x : verts) best = std::min(best, (p.toInput(q) - x).norm());
    EXPECT_LT(best, 1e-14);
  }
  expectConvexAndClosed(p.shape);
  // The principal moments do not depend on the frame the cell was given in.
  const Quat turn(Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()));
  std::vector<Vec3> turned;
  for (const Vec3& x : verts) turned.push_back(turn * x + Vec3(-4, 2, 9));
  const PlacedPolyhedron q = ConvexPolyhedron::fromFaceLoops(turned, fv);
  Vec3 a = p.shape.principalInertiaPerDensity_m5(), b = q.shape.principalInertiaPerDensity_m5();
  std::sort(a.data(), a.data() + 3), std::sort(b.data(), b.data() + 3);
  EXPECT_LT((a - b).norm() / a.norm(), 1e-12);
  EXPECT_LT((q.position_m - (turn * p.position_m + Vec3(-4, 2, 9))).norm(), 1e-13);
}

TEST(ConvexPolyhedron, EveryEdgeHasItsTwoFaces) {
  // The narrow phase's Gauss-map test reads each edge's two faces: both must hold the edge.
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int k = 0; k < 20; ++k) {
    std::vector<Vec3> pts;
    for (int i = 0; i < 30; ++i) pts.emplace_back(g(rng), g(rng), g(rng));
    const ConvexPolyhedron s = k == 0 ? ConvexPolyhedron::box(Vec3(1, 2, 3)) : ConvexPolyhedron::fromPoints(pts).shape;
    ASSERT_EQ(s.edgeFaces().size(), s.edges().size());
    for (std::size_t e = 0; e < s.edges().size(); ++e) {
      const auto [f0, f1] = s.edgeFaces()[e];
      ASSERT_GE(f0, 0);
      ASSERT_GE(f1, 0);
      ASSERT_NE(f0, f1);
      for (int f : {f0, f1}) {
        const auto loop = s.face(static_cast<std::size_t>(f));
        int hits = 0;
        for (int v : loop) hits += v == s.edges()[e][0] || v == s.edges()[e][1];
        EXPECT_EQ(hits, 2) << "edge " << e << " face " << f;
      }
    }
  }
}
