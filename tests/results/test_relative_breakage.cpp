// Einav relative breakage against its closed forms (Einav 2007, J. Mech. Phys. Solids 55; results/README.md).
#include <rocksweep/results/psd.hpp>
#include <rocksweep/results/relative_breakage.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

namespace rocksweep::results {
namespace {

UltimateCurve fractal(double alpha, double r) {
  UltimateCurve u;
  u.kind = UltimateCurve::Kind::kFractal;
  u.fractal_dimension = alpha;
  u.fractal_lower_fraction = r;
  return u;
}

// F = (d/d_M)^b sampled densely in ln d (log-linear between samples).
PsdCurve powerLaw(double d_M, double b, double lo_fraction, int n = 4000) {
  std::vector<double> sizes = logSpacedSizes(lo_fraction * d_M, d_M, static_cast<std::size_t>(n));
  std::vector<double> passing;
  for (const double d : sizes) passing.push_back(std::pow(d / d_M, b));
  return PsdCurve::fromSamples(sizes, passing);
}

PsdCurve unbroken(double d_i) {
  const double mass = 2930.0 * std::numbers::pi * d_i * d_i * d_i / 6.0;
  return PsdCurve::fromFragments({d_i * (1.0 + 1e-15)}, {mass}, 0.0, 0.0, d_i);
}

TEST(RelativeBreakage, FractalPotentialMatchesTabulatedClosedForms) {
  // Einav (2007): B_p = [1 - r^(3-alpha)]/(3-alpha) for the fractal F_u.
  struct Case {
    double alpha, r, b_p;
  };
  const Case cases[] = {{2.5, 0.05, 1.5528}, {2.5, 0.10, 1.3675}, {2.5, 0.15, 1.2254},
                        {2.6, 0.05, 1.7457}, {2.6, 0.10, 1.5047}, {2.6, 0.15, 1.3295}};
  for (const auto& c : cases) {
    const auto bi = relativeBreakage(unbroken(2.0), 2.0, fractal(c.alpha, c.r));
    const double closed = (1.0 - std::pow(c.r, 3.0 - c.alpha)) / (3.0 - c.alpha);
    EXPECT_NEAR(bi.breakage_potential, closed, 1e-6) << "alpha " << c.alpha << " r " << c.r;
    EXPECT_NEAR(bi.breakage_potential, c.b_p, 5e-5) << "alpha " << c.alpha << " r " << c.r;
  }
}

TEST(RelativeBreakage, PowerLawGradationMatchesClosedForm) {
  // B = (1 - r^b)/b for F = (d/d_M)^b; b = 1, r = 0.05, alpha = 2.5 gives B = 0.95, B_r = 0.612.
  const auto bi = relativeBreakage(powerLaw(1.0, 1.0, 0.05), 1.0, fractal(2.5, 0.05));
  EXPECT_NEAR(bi.breakage, 0.95, 1e-6);
  EXPECT_NEAR(bi.relative_breakage, 0.95 / 1.5528, 1e-4);
  EXPECT_NEAR(bi.relative_breakage, 0.612, 5e-4);
  for (const double b : {0.3, 0.5, 2.0}) {
    for (const double r : {0.05, 0.1, 0.15}) {
      const auto x = relativeBreakage(powerLaw(3.0, b, r), 3.0, fractal(2.6, r));
      EXPECT_NEAR(x.breakage, (1.0 - std::pow(r, b)) / b, 1e-6) << "b " << b << " r " << r;
    }
  }
}

TEST(RelativeBreakage, PaperBandPotentialClosedForm) {
  const UltimateCurve band;  // default: all mass in 0.05-0.15 d_i, uniform in ln d
  const auto bi = relativeBreakage(unbroken(1.0), 1.0, band);
  EXPECT_NEAR(bi.breakage_potential, std::log(1.0 / 0.15) + 0.5 * std::log(3.0), 1e-9);
  EXPECT_NEAR(bi.breakage_potential, 2.4464, 1e-4);
}

TEST(RelativeBreakage, UnbrokenBlockIsZero) {
  for (const double d : {0.5, 1.0, 4.0}) {
    EXPECT_NEAR(relativeBreakage(unbroken(d), d, UltimateCurve{}).relative_breakage, 0.0, 1e-9);
    EXPECT_NEAR(relativeBreakage(unbroken(d), d, fractal(2.5, 0.1)).relative_breakage, 0.0, 1e-9);
  }
}

TEST(RelativeBreakage, UnbrokenBlockWithSampledPsdIsZero) {
  // The engine's psd of an unbroken block: 0 up to the last sample, 1 at d_i.
  std::vector<double> sizes = logSpacedSizes(0.001, 1.0, 41), passing(41, 0.0);
  passing.back() = 1.0;
  const PsdCurve below = PsdCurve::fromSamples(sizes, passing);
  const PsdCurve c = PsdCurve::fromFragmentsWithFinesShape({1.0}, {1000.0}, 0.0, 0.1, 1.0, below);
  EXPECT_NEAR(relativeBreakage(c, 1.0, UltimateCurve{}).relative_breakage, 0.0, 1e-9);
  // The sampled psd alone smears the final jump over one sample interval: not exactly 0.
  EXPECT_GT(relativeBreakage(below, 1.0, UltimateCurve{}).relative_breakage, 0.01);
}

TEST(RelativeBreakage, UltimateCurveItselfIsOne) {
  const double d_i = 2.0;
  // Paper band: F_u is log-linear from (0.05 d_i, 0) to (0.15 d_i, 1).
  const PsdCurve band_psd = PsdCurve::fromSamples({0.05 * d_i, 0.15 * d_i, d_i}, {0.0, 1.0, 1.0});
  EXPECT_NEAR(relativeBreakage(band_psd, d_i, UltimateCurve{}).relative_breakage, 1.0, 1e-12);
  // Band of zero width: every fragment exactly at 0.1 d_i.
  UltimateCurve step;
  step.band_lower_fraction = step.band_upper_fraction = 0.1;
  const std::vector<double> sizes(1000, 0.1 * d_i), masses(1000, 1.0);
  const PsdCurve all_min = PsdCurve::fromFragments(sizes, masses, 0.0, 0.0, d_i);
  EXPECT_NEAR(relativeBreakage(all_min, d_i, step).relative_breakage, 1.0, 1e-9);
  // Fractal.
  const PsdCurve fu = powerLaw(d_i, 0.5, 0.05);
  EXPECT_NEAR(relativeBreakage(fu, d_i, fractal(2.5, 0.05)).relative_breakage, 1.0, 1e-6);
}

TEST(RelativeBreakage, FinerGradationBreaksMore) {
  double previous = -1.0;
  for (const double b : {3.0, 2.0, 1.0, 0.5, 0.25}) {
    const double br = relativeBreakage(powerLaw(1.0, b, 0.01), 1.0, UltimateCurve{}).relative_breakage;
    EXPECT_GT(br, previous) << "b " << b;
    previous = br;
  }
}

TEST(RelativeBreakage, StepCurveIntegratesExactly) {
  // Two fragments: half the mass at 0.5 d_i, half at 0.2 d_i. F = 0.5 on [0.2, 0.5), 1 on [0.5, 1].
  const double d_i = 1.0;
  const PsdCurve c = PsdCurve::fromFragments({0.5, 0.2}, {1.0, 1.0}, 0.0, 0.0, d_i);
  const auto bi = relativeBreakage(c, d_i, UltimateCurve{}, 7);  // coarse grid on purpose
  const double expected_b = 0.5 * std::log(0.5 / 0.2) + 1.0 * std::log(1.0 / 0.5);
  EXPECT_NEAR(bi.breakage, expected_b, 1e-9);
}

TEST(RelativeBreakage, RejectsBadUltimateCurves) {
  UltimateCurve u;
  u.band_lower_fraction = 0.2;
  u.band_upper_fraction = 0.1;
  EXPECT_THROW(u.validate(), std::invalid_argument);
  EXPECT_THROW(fractal(3.0, 0.1).validate(), std::invalid_argument);
  EXPECT_THROW(fractal(2.5, 1.0).validate(), std::invalid_argument);
}

}  // namespace
}  // namespace rocksweep::results
