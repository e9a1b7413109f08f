// The two-part design equation (issue 24, item 4): binomial maximum likelihood recovers the incidence
// law's known coefficients and its 95 % intervals cover the truth about 95 % of the time; k = 0 and
// k = n points give no NaN and all-0 / all-n data are refused with the reason; B_r given fragmentation
// recovers a plateau and flags data still rising at the end; the expected B_r's interval never leaves
// [0, 1] and is bit-identical from call to call; the printed formula reproduces the values.
#include <rocksweep/results/two_part_fit.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <regex>
#include <string>

using namespace rocksweep::results;

// Named: the unity build puts this file beside test_design_fit.cpp's anonymous helpers.
namespace two_part_test {

double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }
double gaussian(std::mt19937_64& rng) {
  const double u1 = (static_cast<double>(rng() >> 11) + 0.5) * 0x1.0p-53, u2 = uniform01(rng);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

constexpr double kSizes[] = {0.5, 1.0, 2.0};
constexpr double kHeights[] = {2.5, 5.0, 7.5, 10.0, 15.0, 20.0};

double trueP(double a, double b, double d, double e) { return 1 - std::exp(-a * std::pow(d, b) * e); }

// Bernoulli outcomes of n replicates at each (d, H) of the grid 0.5/1/2 m x 2.5..20 m.
std::vector<IncidencePoint> incidenceData(double a, double b, std::size_t n, std::uint64_t seed, bool one_size = false) {
  std::mt19937_64 rng(seed);
  std::vector<IncidencePoint> pts;
  for (const double d : kSizes) {
    if (one_size && d != 1.0) continue;
    for (const double h : kHeights) {
      const double e = specificImpactEnergy(h);
      std::size_t k = 0;
      for (std::size_t r = 0; r < n; ++r) k += uniform01(rng) < trueP(a, b, d, e);
      pts.push_back({d, e, n, k});
    }
  }
  return pts;
}

double trueB(double b_inf, double e0, double c, double d, double e) { return b_inf * (1 - std::exp(-e * std::pow(d, c) / e0)); }

// Mean B_r of 1..6 fragmented replicates (every third point one replicate: no standard error).
std::vector<FragmentedBreakagePoint> breakageData(double b_inf, double e0, double c, double sd, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<FragmentedBreakagePoint> pts;
  int i = 0;
  for (const double d : kSizes)
    for (const double h : kHeights) {
      const double e = specificImpactEnergy(h);
      const std::size_t m = (i++ % 3 == 0) ? 1 : 2 + rng() % 5;
      double s = 0, s2 = 0;
      for (std::size_t r = 0; r < m; ++r) {
        const double y = trueB(b_inf, e0, c, d, e) + sd * gaussian(rng);
        s += y, s2 += y * y;
      }
      const double mean = s / m;
      const double se = m >= 2 ? std::sqrt(std::max(0.0, (s2 - m * mean * mean) / (m - 1)) / m) : 0.0;
      pts.push_back({d, e, std::clamp(mean, 0.0, 1.0), se, m});
    }
  return pts;
}

bool covers(const Interval& i, double v) { return i.low < v && v < i.high; }

std::string refusal(const std::vector<IncidencePoint>& pts) {
  try {
    fitIncidence(pts);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

}  // namespace two_part_test

using namespace two_part_test;

TEST(TwoPartIncidence, RecoversKnownCoefficients) {
  const auto fit = fitIncidence(incidenceData(4e-3, 0.8, 40, 20260101));
  ASSERT_TRUE(fit.block_size_term);
  EXPECT_NEAR(fit.ln_a, std::log(4e-3), 0.15);
  EXPECT_NEAR(fit.b, 0.8, 0.2);
  EXPECT_TRUE(covers(fit.ln_a_95, std::log(4e-3)));
  EXPECT_TRUE(covers(fit.b_95, 0.8));
  EXPECT_TRUE(covers(fit.a_95, 4e-3));
  EXPECT_NEAR(std::log(fit.a_95.low), fit.ln_a_95.low, 1e-12);
  // The profile interval lies close to the Wald one here (many replicates).
  EXPECT_NEAR(fit.b_95.low, fit.b_wald95.low, 0.05);
  EXPECT_NEAR(fit.b_95.high, fit.b_wald95.high, 0.05);
  EXPECT_EQ(fit.n_points, 18u);
  EXPECT_EQ(fit.dof, 16u);
  EXPECT_EQ(fit.covariance.size(), 4u);
  EXPECT_NEAR(fit.e_min, 9.81 * 2.5, 1e-12);
  EXPECT_NEAR(fit.e_max, 9.81 * 20, 1e-12);
  EXPECT_EQ(fit.d_min_m, 0.5);
  EXPECT_EQ(fit.d_max_m, 2.0);
  EXPECT_EQ(fit.deviance_residuals.size(), 18u);
  EXPECT_EQ(fit.pearson_residuals.size(), 18u);
  double sum_dev2 = 0;
  for (const double r : fit.deviance_residuals) sum_dev2 += r * r;
  EXPECT_NEAR(sum_dev2, fit.deviance, 1e-9 * (1 + fit.deviance));
  EXPECT_LT(fit.deviance, 40.0) << "a correct model: deviance about its dof (16)";
  EXPECT_LT(fit.log_likelihood, 0.0);
  const auto band = fit.band(1.0, 100.0);
  EXPECT_LT(band.low, fit.probability(1.0, 100.0));
  EXPECT_GT(band.high, fit.probability(1.0, 100.0));
  EXPECT_TRUE(covers(band, trueP(4e-3, 0.8, 1.0, 100.0)));
  EXPECT_TRUE(fit.inRange(1.0, 100.0));
  EXPECT_FALSE(fit.inRange(1.0, 300.0));
  EXPECT_FALSE(fit.inRange(3.0, 100.0));
  const auto j = fit.toJson();
  EXPECT_EQ(j["form"], "P = 1 - exp(-a (d_i / 1 m)^b E), E = g H_i (J/kg)");
  EXPECT_EQ(j["points"].size(), 18u);
  EXPECT_EQ(j["covariance"].size(), 2u);
  EXPECT_TRUE(j.contains("b_95"));
  EXPECT_EQ(j["validity_range_j_per_kg"][1], fit.e_max);
}

TEST(TwoPartIncidence, NinetyFivePercentIntervalsCoverTheTruthInNinetyToNinetyNinePercentOfSets) {
  constexpr int kSets = 200;
  const double a = 4e-3, ln_a = std::log(a), b = 0.8;
  int cover_a = 0, cover_b = 0, wald_a = 0, wald_b = 0, narrow_a = 0, narrow_b = 0;
  for (int s = 0; s < kSets; ++s) {
    const auto fit = fitIncidence(incidenceData(a, b, 10, 5000 + s));
    cover_a += covers(fit.ln_a_95, ln_a), cover_b += covers(fit.b_95, b);
    wald_a += covers(fit.ln_a_wald95, ln_a), wald_b += covers(fit.b_wald95, b);
    // A deliberately wrong interval (0.6 x the half-width): the assertions below must reject it.
    auto shrink = [](const Interval& i) {
      const double m = 0.5 * (i.low + i.high), h = 0.3 * (i.high - i.low);
      return Interval{m - h, m + h};
    };
    narrow_a += covers(shrink(fit.ln_a_wald95), ln_a), narrow_b += covers(shrink(fit.b_wald95), b);
  }
  RecordProperty("coverage_ln_a_profile", cover_a);
  RecordProperty("coverage_b_profile", cover_b);
  RecordProperty("coverage_ln_a_wald", wald_a);
  RecordProperty("coverage_b_wald", wald_b);
  std::printf("coverage of %d sets: ln a profile %d wald %d (0.6x: %d); b profile %d wald %d (0.6x: %d)\n", kSets, cover_a,
              wald_a, narrow_a, cover_b, wald_b, narrow_b);
  // 95 % of 200 = 190, binomial sd 3.1: the range 90-99 % is 180..198.
  auto inRange = [](int c) { return c >= 180 && c <= 198; };
  EXPECT_TRUE(inRange(cover_a)) << cover_a << "/" << kSets;
  EXPECT_TRUE(inRange(cover_b)) << cover_b << "/" << kSets;
  EXPECT_TRUE(inRange(wald_a)) << wald_a << "/" << kSets;
  EXPECT_TRUE(inRange(wald_b)) << wald_b << "/" << kSets;
  EXPECT_FALSE(inRange(narrow_a)) << "the coverage check tells a too-narrow interval: " << narrow_a;
  EXPECT_FALSE(inRange(narrow_b)) << "the coverage check tells a too-narrow interval: " << narrow_b;
}

TEST(TwoPartIncidence, PointsWithNoneOrAllFragmentedGiveNoNaN) {
  // Low energies none fragmented, high energies all: P -> 0 and P -> 1 at the ends.
  std::vector<IncidencePoint> pts = {{0.5, 2.0, 10, 0},  {0.5, 20.0, 10, 0}, {0.5, 200.0, 10, 3},  {0.5, 2000.0, 10, 10},
                                     {2.0, 1.0, 10, 0},  {2.0, 50.0, 10, 4}, {2.0, 500.0, 10, 10}, {2.0, 5e4, 10, 10},
                                     {1.0, 0.01, 10, 0}, {1.0, 1e5, 10, 10}, {1.0, 100.0, 10, 5}};
  const auto fit = fitIncidence(pts);
  EXPECT_TRUE(std::isfinite(fit.log_likelihood));
  EXPECT_TRUE(std::isfinite(fit.deviance));
  EXPECT_TRUE(std::isfinite(fit.ln_a) && std::isfinite(fit.b));
  for (std::size_t i = 0; i < pts.size(); ++i) {
    EXPECT_TRUE(std::isfinite(fit.deviance_residuals[i])) << i;
    EXPECT_TRUE(std::isfinite(fit.pearson_residuals[i])) << i;
  }
  for (const double e : {1e-6, 0.01, 1.0, 100.0, 1e4, 1e8, 1e300})
    for (const double d : {1e-3, 0.5, 1.0, 2.0, 1e3}) {
      const double p = fit.probability(d, e);
      const auto band = fit.band(d, e);
      EXPECT_TRUE(p >= 0 && p <= 1) << d << " " << e;
      EXPECT_TRUE(band.low >= 0 && band.low <= p && p <= band.high && band.high <= 1) << d << " " << e;
    }
  EXPECT_NO_THROW(fit.toJson().dump());
}

TEST(TwoPartIncidence, RefusesDataWithoutInformationAndSaysWhy) {
  auto pts = incidenceData(4e-3, 0.8, 10, 7);
  auto none = pts, all = pts;
  for (auto& p : none) p.fragmented = 0;
  for (auto& p : all) p.fragmented = p.replicates;
  EXPECT_NE(refusal(none).find("no replicate fragmented"), std::string::npos) << refusal(none);
  EXPECT_NE(refusal(all).find("every replicate fragmented"), std::string::npos) << refusal(all);
  EXPECT_NE(refusal({pts[0]}).find("at least 2 points"), std::string::npos) << refusal({pts[0]});
  // Separated by block size: every small block intact, every large one fragmented.
  std::vector<IncidencePoint> separated = {{0.5, 50, 10, 0}, {0.5, 100, 10, 0}, {2.0, 50, 10, 10}, {2.0, 100, 10, 10}};
  EXPECT_NE(refusal(separated).find("edge of its search box"), std::string::npos) << refusal(separated);
  pts[0].fragmented = 11;
  EXPECT_FALSE(refusal(pts).empty());
}

TEST(TwoPartIncidence, OneBlockSizeFitsOneParameter) {
  const auto fit = fitIncidence(incidenceData(4e-3, 0.0, 30, 99, true));
  EXPECT_FALSE(fit.block_size_term);
  EXPECT_EQ(fit.n_params, 1u);
  EXPECT_EQ(fit.b, 0.0);
  EXPECT_EQ(fit.dof, 5u);
  EXPECT_TRUE(covers(fit.ln_a_95, std::log(4e-3)));
  EXPECT_FALSE(fit.toJson().contains("b_95"));
}

TEST(TwoPartBreakage, RecoversASyntheticPlateauWithinTheData) {
  const auto fit = fitFragmentedBreakage(breakageData(0.3, 40.0, 0.2, 0.03, 31));
  ASSERT_TRUE(fit.block_size_term);
  EXPECT_TRUE(covers(fit.b_inf_95, 0.3)) << fit.b_inf_95.low << " " << fit.b_inf_95.high;
  EXPECT_TRUE(covers(fit.e0_95, 40.0)) << fit.e0_95.low << " " << fit.e0_95.high;
  EXPECT_TRUE(covers(fit.c_95, 0.2)) << fit.c_95.low << " " << fit.c_95.high;
  EXPECT_NEAR(fit.b_inf, 0.3, 0.03);
  EXPECT_FALSE(fit.plateau_beyond_data) << fit.plateau_note;
  EXPECT_LE(fit.b_inf, fit.data_upper_bound);
  EXPECT_EQ(fit.dof, 15u);
  // A point with one fragmented replicate is weighted at the floor.
  EXPECT_EQ(fit.points[0].fragmented, 1u);
  EXPECT_EQ(fit.points[0].standard_error, fit.sigma_floor);
  for (const auto& p : fit.points) EXPECT_GE(p.standard_error, fit.sigma_floor);
  const auto band = fit.band(1.0, 100.0);
  EXPECT_TRUE(band.low < fit.value(1.0, 100.0) && fit.value(1.0, 100.0) < band.high);
  EXPECT_TRUE(band.low > 0 && band.high < 1);
  const auto j = fit.toJson();
  EXPECT_EQ(j["plateau_beyond_data"], false);
  EXPECT_EQ(j["points"].size(), 18u);
  EXPECT_TRUE(j.contains("c_95"));
}

TEST(TwoPartBreakage, PlateauRuleFlagsDataStillRisingAtTheEnd) {
  // B_inf = 0.6 with E0 = 400 J/kg: at the highest energy (196 J/kg) the curve has reached 0.23.
  const auto fit = fitFragmentedBreakage(breakageData(0.6, 400.0, 0.0, 0.005, 32));
  EXPECT_TRUE(fit.plateau_beyond_data) << fit.plateau_note;
  EXPECT_GT(fit.b_inf, fit.data_upper_bound);
  EXPECT_NE(fit.plateau_note.find("no plateau within the data"), std::string::npos);
  EXPECT_EQ(fit.toJson()["plateau_beyond_data"], true);
  // B_r in proportion to E (no curvature at all): no plateau to fit, refused with the reason.
  std::vector<FragmentedBreakagePoint> linear;
  for (const double d : kSizes)
    for (const double h : kHeights) linear.push_back({d, 9.81 * h, 0.0012 * 9.81 * h, 0.002, 4});
  try {
    fitFragmentedBreakage(linear);
    ADD_FAILURE() << "proportional data were fitted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("do not determine a plateau"), std::string::npos) << e.what();
  }
  EXPECT_THROW(fitFragmentedBreakage({linear[0], linear[1], linear[2]}), std::invalid_argument);  // too few points
}

TEST(TwoPartExpected, IntervalStaysInsideZeroOneAndIsBitIdentical) {
  const auto fi = fitIncidence(incidenceData(4e-3, 0.8, 10, 41));
  const auto fb = fitFragmentedBreakage(breakageData(0.3, 40.0, 0.2, 0.03, 42));
  const auto fit = combineTwoPart(fi, fb);
  const auto again = combineTwoPart(fi, fb);
  ASSERT_EQ(fit.draws.size(), TwoPartFit::kBootstrapDraws * 5);
  ASSERT_EQ(fit.draws.size(), again.draws.size());
  EXPECT_EQ(std::memcmp(fit.draws.data(), again.draws.data(), fit.draws.size() * sizeof(double)), 0);
  // A dense grid far beyond the data: 1 mm..1 km, 1e-4..1e8 J/kg (P and B|frag both -> 0 and -> their limits).
  for (int i = 0; i <= 30; ++i)
    for (int k = 0; k <= 30; ++k) {
      const double d = 1e-3 * std::pow(1e6, i / 30.0), e = 1e-4 * std::pow(1e12, k / 30.0);
      const auto iv = fit.interval(d, e), iv2 = again.interval(d, e);
      ASSERT_TRUE(iv.low >= 0 && iv.low <= iv.high && iv.high <= 1) << d << " " << e << ": " << iv.low << " " << iv.high;
      EXPECT_EQ(std::memcmp(&iv, &iv2, sizeof iv), 0);
      const double v = fit.value(d, e);
      ASSERT_TRUE(v >= 0 && v <= 1) << d << " " << e;
      const auto bb = fit.breakage.band(d, e);
      ASSERT_TRUE(bb.low >= 0 && bb.low <= bb.high && bb.high <= 1) << d << " " << e;
    }
  // Inside the validity range the interval brackets the estimate.
  for (int i = 0; i <= 10; ++i)
    for (int k = 0; k <= 10; ++k) {
      const double d = 0.5 * std::pow(4.0, i / 10.0), e = 9.81 * 2.5 * std::pow(8.0, k / 10.0);
      ASSERT_TRUE(fit.inRange(d, e)) << d << " " << e;
      const auto iv = fit.interval(d, e);
      EXPECT_TRUE(iv.low < fit.value(d, e) && fit.value(d, e) < iv.high) << d << " " << e;
    }
  const double v = fit.value(1.0, 100.0);
  const auto iv = fit.interval(1.0, 100.0);
  EXPECT_NEAR(v, fit.probability(1.0, 100.0) * fit.breakageGivenFragmentation(1.0, 100.0), 1e-15);
  EXPECT_TRUE(iv.high - iv.low > 0.01 && iv.high - iv.low < 0.3) << iv.low << " " << iv.high;
  EXPECT_EQ(fit.toJson().dump(), again.toJson().dump());
  EXPECT_EQ(fitTwoPart(incidenceData(4e-3, 0.8, 10, 41), breakageData(0.3, 40.0, 0.2, 0.03, 42)).toJson().dump(),
            fit.toJson().dump());
}

TEST(TwoPartExpected, AFailingPartIsNamed) {
  auto none = incidenceData(4e-3, 0.8, 10, 7);
  for (auto& p : none) p.fragmented = 0;
  try {
    fitTwoPart(none, breakageData(0.3, 40.0, 0.2, 0.03, 42));
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()).rfind("incidence: ", 0), 0u) << e.what();
  }
  try {
    fitTwoPart(incidenceData(4e-3, 0.8, 10, 7), {});
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()).rfind("B_r given fragmentation: ", 0), 0u) << e.what();
  }
}

TEST(TwoPartFormula, PrintedFormulaReproducesTheValues) {
  for (const bool one_size : {false, true}) {
    const auto fi = fitIncidence(incidenceData(4e-3, one_size ? 0.0 : 0.8, 20, 51, one_size));
    auto bpts = breakageData(0.3, 40.0, 0.2, 0.03, 52);
    if (one_size) std::erase_if(bpts, [](const FragmentedBreakagePoint& p) { return p.block_diameter_m != 1.0; });
    const auto fit = combineTwoPart(fi, fitFragmentedBreakage(bpts));
    const std::string text = fit.formulaText();
    const std::string num = "([-+0-9.eE]+)";
    const std::regex re("P = 1 - exp\\(-a \\(d_i/1 m\\)\\^b g H\\), a = " + num + " 1/\\(J/kg\\), b = " + num +
                        "; B_r\\|frag = B_inf \\[1 - exp\\(-\\(g H \\(d_i/1 m\\)\\^c / E0\\)\\)\\], B_inf = " + num +
                        ", E0 = " + num + " J/kg, c = " + num + "; E\\[B_r\\] = P x B_r\\|frag; g = " + num + " m/s\\^2.*");
    std::smatch m;
    ASSERT_TRUE(std::regex_match(text, m, re)) << text;
    const double a = std::stod(m[1]), b = std::stod(m[2]), b_inf = std::stod(m[3]), e0 = std::stod(m[4]), c = std::stod(m[5]),
                 g = std::stod(m[6]);
    EXPECT_EQ(g, 9.81);
    if (one_size) {
      EXPECT_EQ(b, 0.0);
      EXPECT_EQ(c, 0.0);
    }
    for (const double d : {0.5, 1.0, 1.5, 2.0})
      for (const double h : {2.5, 6.0, 12.0, 20.0}) {
        if (one_size && d != 1.0) continue;
        const double e = g * h;
        const double p = 1 - std::exp(-a * std::pow(d / 1.0, b) * e);
        const double br = b_inf * (1 - std::exp(-(e * std::pow(d / 1.0, c) / e0)));
        EXPECT_NEAR(p, fit.probability(d, e), 1e-5 * fit.probability(d, e)) << text;
        EXPECT_NEAR(br, fit.breakageGivenFragmentation(d, e), 1e-5 * fit.breakageGivenFragmentation(d, e)) << text;
        EXPECT_NEAR(p * br, fit.value(d, e), 2e-5 * fit.value(d, e)) << text;
      }
  }
}
