// t_n family and the progeny mass-passing curve.
#include <gtest/gtest.h>

#include <cmath>

#include <rocksweep/engine/breakage/progeny_curve.hpp>

using namespace rocksweep::engine::breakage;

TEST(TnFamily, IncompleteBetaWithUnitParametersIsIdentity) {
  // I_x(1, 1) = x, so with alpha = beta = 1 the t_n value equals t10 itself.
  for (double t10 : {0.0, 5.0, 20.0, 47.5, 100.0}) EXPECT_NEAR(tnPercent(t10, 1.0, 1.0), t10, 1e-12);
  // Default beta_n = 9/(n-1) at n = 10 gives beta = 1: t_10 = t10.
  EXPECT_NEAR(tnPercent(33.0, 1.0, 9.0 / 9.0), 33.0, 1e-12);
}

TEST(TnFamily, DefaultFamilyMatchesClosedFormAndDecreasesWithN) {
  const TnFamily f;
  for (double t10 : {5.0, 20.0, 47.5}) {
    double previous = 101.0;
    for (std::size_t i = 0; i < kTnSizes.size(); ++i) {
      const double n = kTnSizes[i];
      const double tn = tnPercent(t10, f.alpha[i], f.beta[i]);
      EXPECT_NEAR(tn, 100.0 * (1.0 - std::pow(1.0 - t10 / 100.0, 9.0 / (n - 1.0))), 1e-9);
      EXPECT_LT(tn, previous);
      previous = tn;
      if (n == 4.0) {
        EXPECT_GT(tn, t10);
      }
      if (n == 25.0) {
        EXPECT_LT(tn, t10);
      }
    }
  }
}

TEST(ProgenyCurve, PassesThroughKnotsAndIsMonotone) {
  const TnFamily f;
  const ProgenyCurve c(47.5, f);
  EXPECT_DOUBLE_EQ(c.passing(1.0), 1.0);
  EXPECT_NEAR(c.passing(0.1), 0.475, 1e-12);
  EXPECT_NEAR(c.passing(0.5), tnPercent(47.5, 1.0, 9.0) / 100.0, 1e-12);
  EXPECT_NEAR(c.passing(1.0 / 75.0), tnPercent(47.5, 1.0, 9.0 / 74.0) / 100.0, 1e-12);
  double previous = 0.0;
  for (int i = 0; i <= 400; ++i) {
    const double x = std::pow(10.0, -4.0 + 4.0 * i / 400.0);
    const double p = c.passing(x);
    EXPECT_GE(p, previous - 1e-15);
    EXPECT_GE(p, 0.0);
    EXPECT_LE(p, 1.0);
    previous = p;
  }
  EXPECT_LT(c.passing(1e-6), 1e-3);  // the tail closes
  EXPECT_GE(c.tailExponent(), 0.5);
}

TEST(ProgenyCurve, InverseRoundTrips) {
  const ProgenyCurve c(20.0, TnFamily{});
  for (double f : {1e-4, 0.01, 0.05, 0.2, 0.5, 0.9, 0.999}) EXPECT_NEAR(c.passing(c.ratioAtPassing(f)), f, 1e-10);
}

TEST(ProgenyCurve, NonMonotoneUserFamilyIsMadeMonotone) {
  TnFamily f;
  f.beta = {0.1, 0.1, 5.0, 0.1, 5.0};  // t_n not decreasing in n
  const ProgenyCurve c(30.0, f);
  double previous = 0.0;
  for (int i = 0; i <= 200; ++i) {
    const double p = c.passing(std::pow(10.0, -3.0 + 3.0 * i / 200.0));
    EXPECT_GE(p, previous - 1e-15);
    previous = p;
  }
}
