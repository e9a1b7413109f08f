// Ab-T10 rule: threshold scaling, probability, t10, the cumulative-energy reset rule, and the
// breakage frequency of seeded strengths against P(E).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <rocksweep/engine/breakage/ab_t10.hpp>
#include <rocksweep/engine/breakage/random.hpp>

using namespace rocksweep::engine::breakage;

namespace {
const AbT10Params kTable2{0.005, 100.0, 0.002, 47.5};
}

TEST(AbT10, ThresholdScalesInverselyWithSize) {
  EXPECT_DOUBLE_EQ(minSpecificEnergy(kTable2, 0.005), 100.0);
  EXPECT_DOUBLE_EQ(minSpecificEnergy(kTable2, 0.05), 10.0);
  EXPECT_DOUBLE_EQ(minSpecificEnergy(kTable2, 0.5), 1.0);
}

TEST(AbT10, ProbabilityMatchesTheClosedForm) {
  // P = 1 - exp[-S (d/d_ref)(E - E_min)] with the paper's Table 2 set (docs/MODEL.md, breakage rule), E = g H.
  const double g = 9.81;
  EXPECT_EQ(breakageProbability(kTable2, 0.005, g * 5.0), 0.0);  // below threshold
  EXPECT_NEAR(breakageProbability(kTable2, 0.02, g * 5.0), 0.175, 1e-3);
  EXPECT_NEAR(breakageProbability(kTable2, 0.05, g * 5.0), 0.542, 1e-3);
  EXPECT_NEAR(breakageProbability(kTable2, 0.5, g * 0.5), 0.542, 1e-3);
  EXPECT_NEAR(breakageProbability(kTable2, 1.0, g * 0.5), 0.828, 1e-3);
  EXPECT_NEAR(breakageProbability(kTable2, 0.005, g * 200.0), 0.976, 1e-3);
  EXPECT_NEAR(t10Percent(kTable2, breakageProbability(kTable2, 0.005, g * 200.0)), 46.4, 0.05);
  EXPECT_EQ(breakageProbability(kTable2, 0.05, 10.0), 0.0);  // exactly at threshold
}

TEST(AbT10, CumulativeEnergySumsExcessPerLoadingEpisode) {
  CumulativeEnergy s;
  const double e_min = 10.0;
  // Loading to 30 J/kg in three steps, unloading, loading again to 25.
  for (double e : {5.0, 20.0, 30.0}) s.update(e, e_min);
  EXPECT_DOUBLE_EQ(s.e_cum_J_kg, 20.0);
  s.update(30.0, e_min);  // held: nothing new
  EXPECT_DOUBLE_EQ(s.e_cum_J_kg, 20.0);
  s.update(0.0, e_min);  // unloaded: e_max reset
  EXPECT_DOUBLE_EQ(s.e_max_J_kg, 0.0);
  for (double e : {12.0, 25.0}) s.update(e, e_min);
  EXPECT_DOUBLE_EQ(s.e_cum_J_kg, 35.0);
  // Sub-threshold loading never counts.
  CumulativeEnergy t;
  for (double e : {3.0, 9.0, 0.0, 9.9}) t.update(e, e_min);
  EXPECT_EQ(t.e_cum_J_kg, 0.0);
}

TEST(AbT10, BreakageFrequencyMatchesProbabilityWithin3Sigma) {
  // Strength U(0,1) per particle from a seeded generator; breaks when P(E) > U.
  std::mt19937_64 rng(12345);
  const int trials = 4000;
  for (double e : {15.0, 30.0, 60.0, 150.0, 400.0}) {
    const double d = 0.02;  // E_min = 25 J/kg
    const double p = breakageProbability(kTable2, d, e);
    int broken = 0;
    for (int i = 0; i < trials; ++i) broken += breakageProbability(kTable2, d, e) > uniform01(rng) ? 1 : 0;
    const double sigma = std::sqrt(trials * p * (1.0 - p));
    EXPECT_LE(std::abs(broken - trials * p), 3.0 * sigma + 1e-9) << "E = " << e << " P = " << p;
    if (e < 25.0) {
      EXPECT_EQ(broken, 0);
    }
  }
}

TEST(Random, Uniform01IsInUnitIntervalAndReproducible) {
  std::mt19937_64 a(7), b(7);
  double sum = 0.0;
  for (int i = 0; i < 10000; ++i) {
    const double u = uniform01(a);
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    ASSERT_EQ(u, uniform01(b));
    sum += u;
  }
  EXPECT_NEAR(sum / 10000.0, 0.5, 0.01);
}
