// Laguerre tessellation of a convex polyhedral parent into polyhedral fragments.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include <rocksweep/engine/shape/narrow_phase.hpp>
#include <rocksweep/engine/shape/polyhedral_fragmenter.hpp>
#include <rocksweep/engine/shape/power_weight_fit.hpp>

using namespace rocksweep::engine::shape;

namespace {
// Power-law-ish target volumes: many small, few large (like a progeny curve).
std::vector<double> targets(std::size_t n, double total, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<double> t(n);
  double sum = 0.0;
  for (double& x : t) sum += (x = std::pow(u(rng) + 0.02, 3.0));
  for (double& x : t) x *= total / sum;
  return t;
}

ConvexPolyhedron irregularHull() {
  std::mt19937_64 rng(17);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<Vec3> pts;
  for (int i = 0; i < 30; ++i) pts.push_back(Vec3(0.8 * g(rng), 0.5 * g(rng), 0.3 * g(rng)));
  return ConvexPolyhedron::fromPoints(pts).shape;
}

// The checks every tessellation must pass: volumes, mass properties and no sibling overlap.
void expectTiling(const ConvexPolyhedron& parent, const PolyhedralFragmentation& res) {
  ASSERT_GT(res.fragments.size(), 5u);
  const double v = parent.volume_m3();
  double vol = 0.0;
  Vec3 first = Vec3::Zero();
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();
  for (const PolyhedralFragment& f : res.fragments) {
    const double vk = f.cell.shape.volume_m3();
    const Vec3& c = f.cell.position_m;
    // The fragment polyhedron is the voro++ cell: same volume and centroid.
    EXPECT_NEAR(vk, f.voro_volume_m3, 1e-12 * vk);
    EXPECT_LT((c - f.voro_centroid_m).norm(), 1e-12 * parent.boundingRadius_m());
    vol += vk;
    first += vk * c;
    // Parallel axes: the fragment's principal inertia, turned to the parent frame, moved to the
    // parent's centroid.
    const Eigen::Matrix3d r = f.cell.orientation.toRotationMatrix();
    inertia += r * f.cell.shape.principalInertiaPerDensity_m5().asDiagonal() * r.transpose() +
               vk * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
  }
  EXPECT_NEAR(vol / v, 1.0, 1e-12);
  EXPECT_LT(first.norm() / (v * parent.boundingRadius_m()), 1e-12);
  const Eigen::Matrix3d ip = parent.principalInertiaPerDensity_m5().asDiagonal();
  EXPECT_LT((inertia - ip).norm() / ip.norm(), 1e-12);
  // Siblings touch but do not overlap: overlap volume below 1e-6 of the smaller one.
  NarrowPhase np;
  double worst = 0.0;
  std::vector<WorldPolyhedron> w;
  for (const PolyhedralFragment& f : res.fragments) w.emplace_back(f.cell.shape, f.cell.position_m, f.cell.orientation);
  for (std::size_t i = 0; i < w.size(); ++i)
    for (std::size_t j = i + 1; j < w.size(); ++j) {
      SeparationCache cache;
      const ContactGeometry g = np.polyhedronPolyhedron(w[i], w[j], cache);
      if (!g.touching) continue;
      worst = std::max(worst, g.volume_m3 / std::min(w[i].shape().volume_m3(), w[j].shape().volume_m3()));
    }
  EXPECT_LT(worst, 1e-6);
  // Every fragment lies inside the parent.
  for (const PolyhedralFragment& f : res.fragments)
    for (const Vec3& x : f.cell.shape.vertices())
      for (const Plane& p : parent.planes()) EXPECT_LE(p.signedDistance(f.cell.toInput(x)), 1e-10);
}
}  // namespace

TEST(PolyhedralFragmenter, BoxParentIsTiledExactly) {
  const ConvexPolyhedron box = ConvexPolyhedron::box(Vec3(1.0, 0.6, 0.4));
  std::mt19937_64 rng(5);
  const auto t = targets(40, box.volume_m3(), 6);
  const PolyhedralFragmentation res = tessellatePolyhedron(box, t, Vec3(0, 0, -0.2), PowerFitOptions{}, rng);
  EXPECT_EQ(res.fragments.size() + res.dropped_cells, t.size());
  expectTiling(box, res);
  EXPECT_LT(res.fit_error, 0.3);
}

TEST(PolyhedralFragmenter, IrregularHullParentIsTiledExactly) {
  const ConvexPolyhedron hull = irregularHull();
  std::mt19937_64 rng(8);
  const auto t = targets(30, hull.volume_m3(), 9);
  const Vec3 contact = hull.vertices()[0];
  const PolyhedralFragmentation res = tessellatePolyhedron(hull, t, contact, PowerFitOptions{}, rng);
  expectTiling(hull, res);
}

TEST(PolyhedralFragmenter, SmallCellsLieNearTheContactAndFittingHelps) {
  const ConvexPolyhedron box = ConvexPolyhedron::box(Vec3(1, 1, 1));
  const auto t = targets(60, 1.0, 12);
  const Vec3 contact(0, 0, -0.5);
  std::mt19937_64 a(13), b(13);
  PowerFitOptions none;
  none.iterations = 0;
  const PolyhedralFragmentation raw = tessellatePolyhedron(box, t, contact, none, a);
  const PolyhedralFragmentation fit = tessellatePolyhedron(box, t, contact, PowerFitOptions{}, b);
  EXPECT_LE(fit.fit_error, raw.fit_error);
  double near_v = 0.0, far_v = 0.0;
  int near_n = 0, far_n = 0;
  for (const PolyhedralFragment& f : fit.fragments) {
    const bool near = (f.cell.position_m - contact).norm() < 0.5;
    (near ? near_v : far_v) += f.cell.shape.volume_m3();
    ++(near ? near_n : far_n);
  }
  ASSERT_GT(near_n, 0);
  ASSERT_GT(far_n, 0);
  EXPECT_LT(near_v / near_n, 0.5 * far_v / far_n);
  // Same seed, same fragments.
  std::mt19937_64 c(13);
  const PolyhedralFragmentation again = tessellatePolyhedron(box, t, contact, PowerFitOptions{}, c);
  ASSERT_EQ(again.fragments.size(), fit.fragments.size());
  for (std::size_t k = 0; k < fit.fragments.size(); ++k)
    EXPECT_EQ(again.fragments[k].cell.position_m, fit.fragments[k].cell.position_m);
}

TEST(PolyhedralFragmenter, OneTargetIsTheWholeParent) {
  const ConvexPolyhedron box = ConvexPolyhedron::box(Vec3(1, 2, 3));
  std::mt19937_64 rng(1);
  const std::vector<double> one{0.5};
  const PolyhedralFragmentation res = tessellatePolyhedron(box, one, Vec3::Zero(), PowerFitOptions{}, rng);
  ASSERT_EQ(res.fragments.size(), 1u);
  EXPECT_EQ(res.fragments[0].cell.shape.volume_m3(), box.volume_m3());
}

TEST(PolyhedralFragmenter, SiblingsPressedTogetherArePushedApartAlongTheirNormal) {
  // Face-sharing cells of a box, each pair turned by a few mrad and pressed 0.01-1 mm together:
  // the slivers a fragment cloud makes. Moving B a little along the contact normal must shrink
  // the overlap; a reversed normal (the overlap's vector areas can point the other way for a
  // sliver) pulled such a pair together while the force grew (engine 0.7.0, docs/POLYHEDRA.md §3).
  const ConvexPolyhedron box = ConvexPolyhedron::box(Vec3(1.0, 1.0, 1.0));
  std::mt19937_64 rng(3);
  const auto t = targets(60, box.volume_m3(), 4);
  const PolyhedralFragmentation res = tessellatePolyhedron(box, t, Vec3(0, 0, -0.5), PowerFitOptions{}, rng);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  NarrowPhase np;
  int pairs = 0, bad = 0;
  for (std::size_t i = 0; i < res.fragments.size(); ++i)
    for (std::size_t j = i + 1; j < res.fragments.size(); ++j) {
      const auto& fa = res.fragments[i].cell;
      const auto& fb = res.fragments[j].cell;
      const WorldPolyhedron wa(fa.shape, fa.position_m, fa.orientation);
      SeparationCache c0;
      if (!np.polyhedronPolyhedron(wa, WorldPolyhedron(fb.shape, fb.position_m, fb.orientation), c0).touching &&
          (fb.position_m - fa.position_m).norm() > fa.shape.boundingRadius_m() + fb.shape.boundingRadius_m())
        continue;
      for (int trial = 0; trial < 4; ++trial) {
        const Vec3 axis = Vec3(u(rng), u(rng), u(rng)).normalized();
        const Quat qb = Quat(Eigen::AngleAxisd(3e-3 * u(rng), axis)) * fb.orientation;
        const Vec3 ab = (fb.position_m - fa.position_m).normalized();
        const Vec3 xb = fb.position_m - std::pow(10.0, -5.0 + 2.0 * (0.5 + 0.5 * u(rng))) * ab;
        SeparationCache c;
        const ContactGeometry g = np.polyhedronPolyhedron(wa, WorldPolyhedron(fb.shape, xb, qb), c);
        if (!g.touching || !(g.volume_m3 > 0.0)) continue;
        ++pairs;
        SeparationCache c2;
        const ContactGeometry moved =
            np.polyhedronPolyhedron(wa, WorldPolyhedron(fb.shape, xb + 0.05 * g.depth_m * g.normal, qb), c2);
        if (!(moved.volume_m3 < g.volume_m3)) ++bad;
      }
    }
  EXPECT_GT(pairs, 100);
  EXPECT_EQ(bad, 0) << "of " << pairs << " pressed sibling pairs";
}

// The weight fit both fragmenters share, on a synthetic domain without voro++: cell k's volume is
// V/n + a (w_k - mean w) (volumes sum to V), dV_k/dw_k estimated as a.
namespace {
constexpr double kA = 0.5, kV = 2.0;
const PowerPass kLinearPass = [](const std::vector<double>& w, std::vector<double>& volume, std::vector<double>& stiffness) {
  double mean = 0.0;
  for (double x : w) mean += x / static_cast<double>(w.size());
  for (std::size_t k = 0; k < w.size(); ++k) {
    volume[k] = kV / static_cast<double>(w.size()) + kA * (w[k] - mean);
    stiffness[k] = kA;
  }
};
}  // namespace

TEST(LaguerreWeightFit, ReachesTheTargetsAndReportsItsError) {
  const std::vector<double> t{0.2, 0.3, 0.5, 1.0};
  PowerFitOptions options;
  options.target_error = 1e-6;
  options.iterations = 200;
  const PowerFitResult fit = fitPowerWeights(t, std::vector<double>(4, 0.0), kV, kLinearPass, options);
  EXPECT_LT(fit.error, 1e-6);
  std::vector<double> volume(4), stiffness(4);
  kLinearPass(fit.weights, volume, stiffness);
  EXPECT_EQ(fit.error, powerFitError(volume, t, kV));
  for (std::size_t k = 0; k < 4; ++k) EXPECT_NEAR(volume[k], t[k], 1e-6);
  EXPECT_GT(fit.passes, 2);
}

TEST(LaguerreWeightFit, MinimumIterationsStepEvenBelowTheTargetError) {
  const std::vector<double> t{0.5, 1.5};
  // Start with an error of 0.1 % (cells 0.501 and 1.499): below the target error of 1 %.
  const std::vector<double> w0{-2.0 + 0.004, 0.0};
  PowerFitOptions options;
  const PowerFitResult none = fitPowerWeights(t, w0, kV, kLinearPass, options);
  EXPECT_EQ(none.passes, 1);  // the start only
  EXPECT_EQ(none.weights, w0);
  options.min_iterations = 1;  // the sphere fragmenter's
  const PowerFitResult one = fitPowerWeights(t, w0, kV, kLinearPass, options);
  EXPECT_EQ(one.passes, 2);
  EXPECT_LT(one.error, none.error);
}

TEST(LaguerreWeightFit, TargetsAreSortedStablyAndScaledToTheDomain) {
  const std::vector<double> t{3.0, 1.0, 2.0, 1.0};
  const SortedTargets s = sortAndScaleTargets(t, 14.0);
  EXPECT_EQ(s.order, (std::vector<std::size_t>{1, 3, 2, 0}));
  EXPECT_EQ(s.volume_m3, (std::vector<double>{2.0, 2.0, 4.0, 6.0}));
  const std::vector<double> w = equalVolumeWeights(std::vector<double>{4.0 / 3.0 * std::numbers::pi * 8.0});
  EXPECT_NEAR(w[0], 4.0, 1e-14);  // r = 2
}
