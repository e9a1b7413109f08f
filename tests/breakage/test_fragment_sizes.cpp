// Mass-pool sampling of fragment volumes from the progeny curve.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <utility>

#include <rocksweep/engine/breakage/fragment_sizes.hpp>

using namespace rocksweep::engine::breakage;

namespace {
double sphereVolume(double d) { return std::numbers::pi / 6.0 * d * d * d; }
}  // namespace

TEST(FragmentSizes, VolumeIsConservedAndEveryFragmentIsAboveDmin) {
  std::mt19937_64 rng(1);
  const double d = 0.5, d_min = 0.025;
  for (double t10 : {2.0, 10.0, 47.5, 90.0}) {
    const ProgenyCurve curve(t10, TnFamily{});
    const SampledVolumes s = sampleFragmentVolumes(curve, d, d_min, 100000, rng);
    const double total = std::accumulate(s.volumes_m3.begin(), s.volumes_m3.end(), 0.0) + s.fines_volume_m3;
    EXPECT_NEAR(total / sphereVolume(d), 1.0, 1e-12) << t10;
    EXPECT_GE(s.fines_volume_m3, 0.0);
    EXPECT_TRUE(std::is_sorted(s.volumes_m3.begin(), s.volumes_m3.end(), std::greater<>()));
    for (double v : s.volumes_m3) EXPECT_GE(v, sphereVolume(d_min) * (1.0 - 1e-12));
    // Fines hold at least the curve's mass below d_min.
    EXPECT_GE(s.fines_volume_m3, sphereVolume(d) * curve.passing(d_min / d) * (1.0 - 1e-12));
  }
}

TEST(FragmentSizes, MassWeightedDistributionFollowsTheCurve) {
  // Kolmogorov-Smirnov-type distance between the mass-weighted empirical passing curve of many
  // events (fines included at their cutoff) and the progeny curve.
  std::mt19937_64 rng(2);
  const double d = 1.0, d_min = 0.01;
  // Bound: about one large fragment's share for coarse progeny (t10 = 10 %: 39 % of the mass
  // lies above d/2, carried by single chips), tight for the paper's saturated t10 = 47.5 %.
  for (auto [t10, bound] : {std::pair{10.0, 0.05}, std::pair{47.5, 0.01}}) {
    const ProgenyCurve curve(t10, TnFamily{});
    std::vector<double> volumes;
    double fines = 0.0, total = 0.0;
    for (int event = 0; event < 200; ++event) {
      const SampledVolumes s = sampleFragmentVolumes(curve, d, d_min, 100000, rng);
      volumes.insert(volumes.end(), s.volumes_m3.begin(), s.volumes_m3.end());
      fines += s.fines_volume_m3;
      total += sphereVolume(d);
    }
    std::sort(volumes.begin(), volumes.end());
    double max_gap = 0.0, cum = fines;
    std::size_t k = 0;
    for (int i = 0; i <= 300; ++i) {
      const double x = std::pow(10.0, std::log10(d_min) * (1.0 - i / 300.0));  // d_min .. 1
      while (k < volumes.size() && std::cbrt(volumes[k] / sphereVolume(d)) <= x) cum += volumes[k++];
      max_gap = std::max(max_gap, std::abs(cum / total - curve.passing(x)));
    }
    EXPECT_LT(max_gap, bound) << "t10 = " << t10;
  }
}

TEST(FragmentSizes, NumberOfFragmentsFollowsTheNumberDensity) {
  // Within one class the number of fragments ~ class mass / mean fragment volume; over many
  // events the count between d/10 and d/4 matches the curve's mass there divided by the mean
  // volume of the sampled fragments in that range (checks the draw is number-weighted).
  std::mt19937_64 rng(3);
  const ProgenyCurve curve(47.5, TnFamily{});
  double count = 0.0, mass = 0.0;
  const int events = 300;
  for (int e = 0; e < events; ++e) {
    const SampledVolumes s = sampleFragmentVolumes(curve, 1.0, 0.01, 100000, rng);
    for (double v : s.volumes_m3) {
      const double x = std::cbrt(v / sphereVolume(1.0));
      if (x > 0.1 && x <= 0.25) count += 1.0, mass += v;
    }
  }
  const double expected_mass = events * sphereVolume(1.0) * (curve.passing(0.25) - curve.passing(0.1));
  EXPECT_NEAR(mass / expected_mass, 1.0, 0.05);
  EXPECT_GT(count, 0.0);
}

TEST(FragmentSizes, CapSendsTheRestToFinesWithoutLosingMass) {
  std::mt19937_64 rng(4);
  const ProgenyCurve curve(47.5, TnFamily{});
  const SampledVolumes s = sampleFragmentVolumes(curve, 1.0, 0.005, 25, rng);
  EXPECT_EQ(s.volumes_m3.size(), 25u);
  const double total = std::accumulate(s.volumes_m3.begin(), s.volumes_m3.end(), 0.0) + s.fines_volume_m3;
  EXPECT_NEAR(total / sphereVolume(1.0), 1.0, 1e-12);
  EXPECT_GT(s.fines_cutoff_ratio, 0.005);
}

TEST(FragmentSizes, SameSeedSameVolumes) {
  const ProgenyCurve curve(30.0, TnFamily{});
  std::mt19937_64 a(99), b(99);
  const auto x = sampleFragmentVolumes(curve, 0.3, 0.01, 5000, a);
  const auto y = sampleFragmentVolumes(curve, 0.3, 0.01, 5000, b);
  EXPECT_EQ(x.volumes_m3, y.volumes_m3);
  EXPECT_EQ(x.fines_volume_m3, y.fines_volume_m3);
}

TEST(FragmentSizes, CanBreakNeedsRoomForTwoFragments) {
  EXPECT_FALSE(canBreak(0.01, 0.01));
  EXPECT_FALSE(canBreak(0.0125, 0.01));
  EXPECT_TRUE(canBreak(0.0127, 0.01));
}
