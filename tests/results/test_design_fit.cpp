// The design equation B_r = 1 - exp[-(x (d_i/1 m)^beta / x0)^k]: weighted least squares recovers
// known coefficients (the block-size exponent too) from synthetic data within their 95 % intervals,
// the intervals cover about 95 % of the time, the band brackets the curve, one block size fits
// without the size term, and too few points are refused.
#include <rocksweep/results/design_fit.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace rocksweep::results;

namespace {

// Normal deviate from raw bits (bit-identical everywhere, unlike std::normal_distribution).
double normal(std::mt19937_64& rng) {
  const double u1 = (static_cast<double>(rng() >> 11) + 0.5) * 0x1.0p-53, u2 = static_cast<double>(rng() >> 11) * 0x1.0p-53;
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

// 24 points at log-spaced Fr in [2.5, 100], block sizes 0.5 / 1 / 2 m in turn (or 1 m only), each
// the mean of `reps` replicates with spread sigma.
std::vector<DesignPoint> synthetic(double x0, double k, double sigma, int reps, std::uint64_t seed, double beta = 0.0,
                                   bool one_size = false) {
  std::mt19937_64 rng(seed);
  std::vector<DesignPoint> pts;
  for (int i = 0; i < 24; ++i) {
    const double x = 2.5 * std::pow(40.0, i / 23.0);
    const double d = one_size ? 1.0 : 0.5 * std::pow(2.0, i % 3);
    double sum = 0, sum2 = 0;
    for (int r = 0; r < reps; ++r) {
      const double y = 1 - std::exp(-std::pow(x * std::pow(d, beta) / x0, k)) + sigma * normal(rng);
      sum += y, sum2 += y * y;
    }
    const double mean = sum / reps, sd = std::sqrt((sum2 - reps * mean * mean) / (reps - 1));
    pts.push_back({x, mean, sd / std::sqrt(static_cast<double>(reps)), static_cast<std::size_t>(reps), d});
  }
  return pts;
}

}  // namespace

TEST(DesignFit, RecoversKnownCoefficientsWithinTheirIntervals) {
  const auto fit = fitDesignEquation(synthetic(8.0, 0.9, 0.05, 5, 20261216, 0.6), "froude");
  ASSERT_TRUE(fit.block_size_term);
  EXPECT_GT(8.0, fit.x0_95.low);
  EXPECT_LT(8.0, fit.x0_95.high);
  EXPECT_GT(0.9, fit.k_95.low);
  EXPECT_LT(0.9, fit.k_95.high);
  EXPECT_GT(0.6, fit.beta_95.low);
  EXPECT_LT(0.6, fit.beta_95.high);
  EXPECT_GT(fit.beta_95.low, 0.0) << "the size effect is detected";
  EXPECT_LT(fit.x0_95.high - fit.x0_95.low, 4.0) << "the interval is informative, not just wide";
  EXPECT_EQ(fit.dof, 21u);
  EXPECT_NEAR(fit.t95, 2.0796, 1e-3);  // Student's t, 21 dof
  EXPECT_NEAR(fit.x_min, 2.5, 1e-12);
  EXPECT_NEAR(fit.x_max, 100.0, 1e-9);
  EXPECT_EQ(fit.d_min_m, 0.5);
  EXPECT_EQ(fit.d_max_m, 2.0);
  for (const double d : {0.5, 2.0}) {
    const auto b = fit.band(20.0, d);
    EXPECT_LT(b.low, fit.value(20.0, d));
    EXPECT_GT(b.high, fit.value(20.0, d));
    EXPECT_GT(1 - std::exp(-std::pow(20.0 * std::pow(d, 0.6) / 8.0, 0.9)), b.low - 0.01);
  }
  EXPECT_GT(fit.value(20.0, 2.0), fit.value(20.0, 0.5));
  EXPECT_EQ(fit.residuals.size(), 24u);
  const auto j = fit.toJson();
  EXPECT_EQ(j["form"], "B_r = 1 - exp(-(x (d_i / 1 m)^beta / x0)^k)");
  EXPECT_EQ(j["validity_range"][1], 100.0);
  EXPECT_EQ(j["block_size_range_m"][0], 0.5);
  EXPECT_EQ(j["covariance"].size(), 3u);
  EXPECT_EQ(j["points"].size(), 24u);
  EXPECT_EQ(j["residual_by_block_size"].size(), 3u);
}

TEST(DesignFit, OneBlockSizeFitsWithoutTheSizeTerm) {
  const auto fit = fitDesignEquation(synthetic(8.0, 0.9, 0.05, 5, 11, 0.0, true), "froude");
  EXPECT_FALSE(fit.block_size_term);
  EXPECT_EQ(fit.beta, 0.0);
  EXPECT_EQ(fit.dof, 22u);
  EXPECT_NEAR(fit.t95, 2.074, 1e-3);  // Student's t, 22 dof
  EXPECT_GT(8.0, fit.x0_95.low);
  EXPECT_LT(8.0, fit.x0_95.high);
  EXPECT_FALSE(fit.toJson().contains("beta_95"));
}

TEST(DesignFit, NinetyFivePercentIntervalsCoverAboutNinetyFivePercentOfSyntheticSets) {
  int cover_x0 = 0, cover_k = 0, cover_beta = 0;
  constexpr int kSets = 300;
  for (int s = 0; s < kSets; ++s) {
    const auto fit = fitDesignEquation(synthetic(12.0, 1.3, 0.04, 4, 1000 + s, 0.4), "froude");
    cover_x0 += fit.x0_95.low < 12.0 && 12.0 < fit.x0_95.high;
    cover_k += fit.k_95.low < 1.3 && 1.3 < fit.k_95.high;
    cover_beta += fit.beta_95.low < 0.4 && 0.4 < fit.beta_95.high;
  }
  // 95 % of 300 = 285; binomial sd 3.8; SE-weighted fits with 4 replicates are a little optimistic.
  EXPECT_GE(cover_x0, 255) << cover_x0 << "/" << kSets;
  EXPECT_LE(cover_x0, 299);
  EXPECT_GE(cover_k, 255) << cover_k << "/" << kSets;
  EXPECT_LE(cover_k, 299);
  EXPECT_GE(cover_beta, 255) << cover_beta << "/" << kSets;
  EXPECT_LE(cover_beta, 299);
  RecordProperty("coverage_beta", cover_beta);
  RecordProperty("coverage_x0", cover_x0);
  RecordProperty("coverage_k", cover_k);
}

TEST(DesignFit, PointsWithoutSpreadGetTheMedianErrorAndTooFewPointsAreRefused) {
  auto pts = synthetic(8.0, 0.9, 0.05, 5, 7);
  pts[3].standard_error = 0;  // one replicate
  const auto fit = fitDesignEquation(pts, "froude");
  EXPECT_GT(fit.points[3].standard_error, 0.0);
  EXPECT_THROW(fitDesignEquation({pts[0], pts[1]}, "froude"), std::invalid_argument);
  pts[0].x = 0;
  EXPECT_THROW(fitDesignEquation(pts, "froude"), std::invalid_argument);
  ASSERT_TRUE(meanInterval(0.5, 0.1, 3).has_value());
  EXPECT_NEAR(meanInterval(0.5, 0.1, 3)->high, 0.5 + 4.3027 * 0.1 / std::sqrt(3.0), 1e-4);
  EXPECT_FALSE(meanInterval(0.5, 0.1, 1).has_value());
}
