// PSD curves: exact fragment CDFs, sampled curves, passing sizes (steps at the piece, sampled in log size).
#include <rocksweep/results/psd.hpp>

#include <gtest/gtest.h>

#include <cmath>

namespace rocksweep::results {
namespace {

TEST(Psd, FragmentStepCurveIsTheMassCdf) {
  // 3 kg at 0.8 m, 1 kg at 0.4 m, 1 kg twice at 0.1 m, 1 kg fines lumped at 0.05 m.
  const PsdCurve c = PsdCurve::fromFragments({0.4, 0.8, 0.1, 0.1}, {1, 3, 1, 1}, 1.0, 0.05, 1.0);
  EXPECT_TRUE(c.isStep());
  EXPECT_DOUBLE_EQ(c.passingAt(0.01), 0.0);
  EXPECT_DOUBLE_EQ(c.passingAt(0.05), 1.0 / 7.0);
  EXPECT_DOUBLE_EQ(c.passingAt(0.1), 3.0 / 7.0);
  EXPECT_DOUBLE_EQ(c.passingAt(0.3), 3.0 / 7.0);
  EXPECT_DOUBLE_EQ(c.passingAt(0.4), 4.0 / 7.0);
  EXPECT_DOUBLE_EQ(c.passingAt(0.8), 1.0);
  EXPECT_DOUBLE_EQ(c.passingAt(5.0), 1.0);
  // d50: the piece that carries the cumulative mass across one half (3/7 -> 4/7 at 0.4 m), not a
  // size interpolated between pieces (issue 24).
  EXPECT_DOUBLE_EQ(c.sizeAtPassing(0.5), 0.4);
}

TEST(Psd, FinesWithoutSizePassEverySize) {
  const PsdCurve c = PsdCurve::fromFragments({1.0}, {3.0}, 1.0, 0.0, 1.0);
  EXPECT_DOUBLE_EQ(c.passingAt(1e-6), 0.25);
  EXPECT_DOUBLE_EQ(c.passingAt(1.0), 1.0);
}

TEST(Psd, UnbrokenBlockD50IsTheBlock) {
  const PsdCurve c = PsdCurve::fromFragments({2.0}, {1000.0}, 0.0, 0.1, 2.0);
  EXPECT_DOUBLE_EQ(c.sizeAtPassing(0.5), 2.0);
  EXPECT_DOUBLE_EQ(c.passingAt(1.999), 0.0);
}

TEST(Psd, ExactAboveDminSampledFinesBelow) {
  // 1 kg at 0.5 m, 0.5 kg at 0.05 m (below d_min = 0.1 m), 1.5 kg fines; the engine psd below.
  const PsdCurve below = PsdCurve::fromSamples({0.01, 0.05, 0.1, 1.0}, {0.1, 0.3, 0.6, 1.0});
  const PsdCurve c = PsdCurve::fromFragmentsWithFinesShape({0.5, 0.05}, {1.0, 0.5}, 1.5, 0.1, 1.0, below);
  const double at_d_min = 2.0 / 3.0;
  EXPECT_DOUBLE_EQ(c.passingAt(0.001), 0.1);
  EXPECT_DOUBLE_EQ(c.passingAt(0.01), 0.1);
  EXPECT_DOUBLE_EQ(c.passingAt(0.05), 0.3);
  EXPECT_NEAR(c.passingAt(std::sqrt(0.05 * 0.1)), 0.5 * (0.3 + at_d_min), 1e-12);  // joined in ln d
  EXPECT_DOUBLE_EQ(c.passingAt(0.1), at_d_min);
  EXPECT_DOUBLE_EQ(c.passingAt(0.4999), at_d_min);  // exact step above d_min
  EXPECT_DOUBLE_EQ(c.passingAt(0.5), 1.0);
  EXPECT_FALSE(c.isStep());
  EXPECT_FALSE(c.jumpsAt(2));  // the join into d_min
  EXPECT_TRUE(c.jumpsAt(3));   // the fragment at 0.5 m
}

TEST(Psd, SampledFinesShapeNeverExceedsTheExactValueAtDmin) {
  const PsdCurve below = PsdCurve::fromSamples({0.01, 0.09, 1.0}, {0.5, 0.9, 1.0});
  const PsdCurve c = PsdCurve::fromFragmentsWithFinesShape({0.8}, {3.0}, 1.0, 0.1, 1.0, below);
  EXPECT_DOUBLE_EQ(c.passingAt(0.09), 0.25);  // capped at F(d_min) = 1/4
  EXPECT_DOUBLE_EQ(c.passingAt(0.001), 0.25);
}

TEST(Psd, SampledCurveInterpolatesInLogSize) {
  const PsdCurve c = PsdCurve::fromSamples({1.0, 0.1}, {0.8, 0.2});  // unsorted on purpose
  EXPECT_FALSE(c.isStep());
  EXPECT_NEAR(c.sizeAtPassing(0.5), std::sqrt(0.1), 1e-12);
  EXPECT_NEAR(c.passingAt(std::sqrt(0.1)), 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(c.passingAt(0.1), 0.2);  // a stored point returns its stored value exactly
  EXPECT_DOUBLE_EQ(c.passingAt(0.01), 0.2);
}

TEST(Psd, SampledCurveIsMadeMonotoneAndClipped) {
  const PsdCurve c = PsdCurve::fromSamples({0.1, 0.2, 0.3, 0.4}, {0.3, 0.2, 1.2, 1.0});
  EXPECT_DOUBLE_EQ(c.passing()[1], 0.3);
  EXPECT_DOUBLE_EQ(c.passing()[2], 1.0);
  EXPECT_DOUBLE_EQ(c.passing()[3], 1.0);
}

TEST(Psd, RejectsBadInput) {
  EXPECT_THROW(PsdCurve::fromSamples({}, {}), std::invalid_argument);
  EXPECT_THROW(PsdCurve::fromSamples({-1.0}, {0.5}), std::invalid_argument);
  EXPECT_THROW(PsdCurve::fromFragments({1.0}, {-1.0}, 0.0, 0.0, 1.0), std::invalid_argument);
  EXPECT_THROW(PsdCurve::fromFragments({}, {}, 0.0, 0.0, 1.0), std::invalid_argument);
}

TEST(Psd, LogSpacedSizesHitBothEnds) {
  const auto s = logSpacedSizes(0.01, 4.0, 9);
  ASSERT_EQ(s.size(), 9u);
  EXPECT_DOUBLE_EQ(s.front(), 0.01);
  EXPECT_DOUBLE_EQ(s.back(), 4.0);
  EXPECT_NEAR(s[1] / s[0], s[8] / s[7], 1e-12);
}

}  // namespace
}  // namespace rocksweep::results
