// Laguerre (power-diagram) fragmenter and the full fragmentation of one particle.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <numeric>

#include <rocksweep/engine/breakage/fragmentation.hpp>
#include <rocksweep/engine/breakage/laguerre_fragmenter.hpp>

using namespace rocksweep::engine::breakage;

namespace {
std::vector<double> sampledTargets(double d, double t10, double d_min, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  return sampleFragmentVolumes(ProgenyCurve(t10, TnFamily{}), d, d_min, 2000, rng).volumes_m3;
}
}  // namespace

TEST(Laguerre, CellVolumesSumToTheParent) {
  const double r = 0.25, v = 4.0 / 3.0 * std::numbers::pi * r * r * r;
  const auto targets = sampledTargets(2 * r, 47.5, 0.05, 5);
  ASSERT_GT(targets.size(), 20u);
  std::mt19937_64 rng(6);
  const LaguerreResult res = tessellateSphere(r, targets, {0, 0, -1}, v, LaguerreOptions{}, rng);
  double sum = 0.0;
  for (const auto& c : res.cells) sum += c.volume_m3;
  EXPECT_NEAR(sum / v, 1.0, 1e-12);
  // The clipped polyhedral sphere itself is within 1 % of the sphere before normalisation.
  EXPECT_NEAR(res.raw_volume_m3 / v, 1.0, 0.01);
  EXPECT_EQ(res.cells.size() + res.dropped_cells, targets.size());
  for (const auto& c : res.cells) EXPECT_LE(c.centroid_m.norm(), r);
}

TEST(Laguerre, WeightIterationFollowsTargets) {
  const double r = 0.5, v = 4.0 / 3.0 * std::numbers::pi * r * r * r;
  const auto targets = sampledTargets(2 * r, 30.0, 0.08, 8);
  std::mt19937_64 a(9), b(9);
  LaguerreOptions none;
  none.iterations = 0;
  const double err0 = tessellateSphere(r, targets, {1, 0, 0}, v, none, a).fit_error;
  const double err = tessellateSphere(r, targets, {1, 0, 0}, v, LaguerreOptions{}, b).fit_error;
  EXPECT_LE(err, err0);
  EXPECT_LT(err, 0.25);
}

TEST(Laguerre, SmallCellsLieNearTheContactPoint) {
  const double r = 0.5, v = 4.0 / 3.0 * std::numbers::pi * r * r * r;
  const auto targets = sampledTargets(2 * r, 47.5, 0.05, 10);
  std::mt19937_64 rng(11);
  const Eigen::Vector3d dir(0, 0, -1);
  const LaguerreResult res = tessellateSphere(r, targets, dir, v, LaguerreOptions{}, rng);
  double near_sum = 0.0, far_sum = 0.0;
  int near_n = 0, far_n = 0;
  for (const auto& c : res.cells) {
    const double dist = (c.centroid_m - r * dir).norm();
    (dist < r ? (near_sum += c.volume_m3, near_n++) : (far_sum += c.volume_m3, far_n++));
  }
  ASSERT_GT(near_n, 0);
  ASSERT_GT(far_n, 0);
  EXPECT_LT(near_sum / near_n, 0.5 * far_sum / far_n);
}

TEST(Laguerre, CellInertiaAddsUpToTheSphere) {
  const double r = 0.2, v = 4.0 / 3.0 * std::numbers::pi * r * r * r;
  const auto targets = sampledTargets(2 * r, 20.0, 0.04, 12);
  std::mt19937_64 rng(13);
  const LaguerreResult res = tessellateSphere(r, targets, {0, 1, 0}, v, LaguerreOptions{}, rng);
  Eigen::Matrix3d total = Eigen::Matrix3d::Zero();
  for (const auto& c : res.cells) {
    const Eigen::Vector3d x = c.centroid_m;
    total += c.inertia_per_density_m5 + c.volume_m3 * (x.squaredNorm() * Eigen::Matrix3d::Identity() - x * x.transpose());
  }
  const double sphere = 0.4 * v * r * r;
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(total(i, i) / sphere, 1.0, 0.02);
  EXPECT_NEAR(total(0, 1) / sphere, 0.0, 0.01);
}

TEST(Fragmentation, MassIsConservedTo1e12AndSeedsReproduce) {
  BreakageParams p;
  for (double prob : {0.05, 0.5, 0.99}) {
    std::mt19937_64 a(21), b(21);
    const double d = 0.5, mass = 2930.0 * std::numbers::pi / 6.0 * d * d * d;
    const BreakageOutcome x = fragmentParticle(p, 0.03, d, mass, {0, 0, -1}, prob, a);
    const BreakageOutcome y = fragmentParticle(p, 0.03, d, mass, {0, 0, -1}, prob, b);
    long double sum = x.fines.mass_kg;
    for (const auto& f : x.fragments) sum += f.mass_kg;
    EXPECT_LE(std::abs(static_cast<double>(sum) - mass) / mass, 1e-12) << prob;
    ASSERT_EQ(x.fragments.size(), y.fragments.size());
    for (std::size_t i = 0; i < x.fragments.size(); ++i) {
      EXPECT_EQ(x.fragments[i].mass_kg, y.fragments[i].mass_kg);
      EXPECT_EQ(x.fragments[i].offset_m, y.fragments[i].offset_m);
    }
    EXPECT_EQ(x.fines.mass_kg, y.fines.mass_kg);
    EXPECT_NEAR(x.t10_pct, 47.5 * prob, 1e-12);
  }
}

TEST(Fragmentation, DifferentSeedsGiveDifferentFragments) {
  BreakageParams p;
  std::mt19937_64 a(1), b(2);
  const auto x = fragmentParticle(p, 0.03, 0.5, 100.0, {0, 0, -1}, 0.9, a);
  const auto y = fragmentParticle(p, 0.03, 0.5, 100.0, {0, 0, -1}, 0.9, b);
  ASSERT_FALSE(x.fragments.empty());
  EXPECT_NE(x.fragments.front().offset_m, y.fragments.front().offset_m);
}

TEST(Laguerre, CrackAreaOfAHalvedSphereIsItsGreatCircle) {
  // Two equal cells: one cut through the centre, pi R^2 (the facetted sphere errs low, within 3 %);
  // eight equal cells: more cut, but never more than the 8 octants' three great circles.
  const double r = 0.5;
  const double v = 4.0 / 3.0 * std::numbers::pi * r * r * r;
  std::mt19937_64 rng(5);
  const LaguerreResult two = tessellateSphere(r, {0.5 * v, 0.5 * v}, {0, 0, -1}, v, LaguerreOptions{}, rng);
  EXPECT_NEAR(two.crack_area_m2, std::numbers::pi * r * r, 0.03 * std::numbers::pi * r * r);
  const LaguerreResult eight = tessellateSphere(r, std::vector<double>(8, v / 8.0), {0, 0, -1}, v, LaguerreOptions{}, rng);
  EXPECT_GT(eight.crack_area_m2, 1.5 * two.crack_area_m2);
  EXPECT_LT(eight.crack_area_m2, 3.5 * std::numbers::pi * r * r);
}
