// Per-job and per-point metrics of issue 24: the d50 of an unbroken and a broken block, incidence
// and the quantities given fragmentation, intervals inside [0, 1].
#include <rocksweep/results/interval.hpp>
#include <rocksweep/results/job_metrics.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace rocksweep::results {
namespace {

using nlohmann::json;

// A result as the engine writes it: fragments, fines, the sampled psd (log-spaced, fines below
// d_min spread linearly in ln d for the test) and d_min.
json resultOf(double block_m, const std::vector<std::pair<double, double>>& pieces_d_kg, double fines_kg, double d_min_m) {
  json frags = json::array();
  double total = fines_kg, largest = 0.0;
  for (const auto& [d, m] : pieces_d_kg) {
    frags.push_back({{"diameter_m", d}, {"mass_kg", m}, {"volume_m3", m / 2930.0}});
    total += m;
    largest = std::max(largest, m);
  }
  json psd = json::array();
  const double lo = d_min_m * 0.1;
  for (int k = 0; k < 120; ++k) {
    const double s = lo * std::pow(block_m / lo, k / 119.0);
    double pass = s >= d_min_m ? fines_kg : fines_kg * std::log(s / lo) / std::log(d_min_m / lo);
    for (const auto& [d, m] : pieces_d_kg) pass += d <= s ? m : 0.0;
    psd.push_back({{"size_m", s}, {"passing", pass / total}});
  }
  return {{"status", "ok"},
          {"fragments", frags},
          {"fines_mass_kg", fines_kg},
          {"psd", psd},
          {"largest_fragment_fraction", largest / total},
          {"n_fragments", pieces_d_kg.size()},
          {"breakage", {{"d_min_m", d_min_m}}}};
}

JobRecord record(double block_m, double height_m, json result, std::uint64_t seed = 1) {
  JobRecord r;
  r.job_id = "job" + std::to_string(seed);
  r.block_diameter_m = block_m;
  r.drop_height_m = height_m;
  r.seed = seed;
  r.result = std::move(result);
  return r;
}

TEST(JobMetrics, AnUnbrokenBlocksD50IsItsSizeAndItsBreakageIsZero) {
  // The 0.9.0 charts gave sqrt(d_min d_i) = 0.158 d_i here (interpolated across the step from d_min
  // to the block) and B_r 2e-13.
  const double mass = 2930.0 * M_PI / 6.0;
  const JobMetrics m = computeJobMetrics(record(1.0, 5.0, resultOf(1.0, {{1.0, mass}}, 0.0, 0.025)), UltimateCurve{});
  EXPECT_DOUBLE_EQ(m.d50_m, 1.0);
  EXPECT_DOUBLE_EQ(m.characteristic_length, 5.0);
  EXPECT_EQ(m.breakage.relative_breakage, 0.0);
  EXPECT_FALSE(isFragmented(m, defaultFragmentedShare()));
  const json s = summaryMetrics(record(1.0, 5.0, resultOf(1.0, {{1.0, mass}}, 0.0, 0.025)));
  EXPECT_DOUBLE_EQ(s["d50_m"].get<double>(), 1.0);
  EXPECT_EQ(s["fragmented"].get<int>(), 0);
  EXPECT_DOUBLE_EQ(s["survival_ratio"].get<double>(), 1.0);
}

TEST(JobMetrics, ABrokenBlocksD50IsThePieceThatHoldsTheMedianMass) {
  // The largest piece holds 70 %: it is the median (0.9.0 interpolated 0.602 m against 0.886 m).
  const JobMetrics m = computeJobMetrics(
      record(1.0, 10.0, resultOf(1.0, {{0.886, 700.0}, {0.5, 150.0}, {0.3, 100.0}}, 50.0, 0.025)), UltimateCurve{});
  EXPECT_DOUBLE_EQ(m.d50_m, 0.886);
  EXPECT_TRUE(isFragmented(m, 0.9));
  EXPECT_FALSE(isFragmented(m, 0.5));
}

TEST(JobMetrics, AMedianInsideTheFinesLiesOnTheirCurveBelowDmin) {
  // 80 % fines below d_min = 0.025 m, spread linearly in ln d from 0.0025 m: half the mass passes
  // at 5/8 of the fines, ln(d/lo) = 0.625 ln 10.
  const JobMetrics m = computeJobMetrics(record(1.0, 10.0, resultOf(1.0, {{0.5, 200.0}}, 800.0, 0.025)), UltimateCurve{});
  EXPECT_NEAR(m.d50_m, 0.0025 * std::pow(10.0, 0.625), 2e-4);
  EXPECT_LT(m.d50_m, 0.025);
}

TEST(JobMetrics, AMedianInsideTheFinesIsTheEnginesOwnSoTheResultCarriesOneD50) {
  json r = resultOf(1.0, {{0.5, 200.0}}, 800.0, 0.025);
  r["d50_m"] = 0.00731;  // the engine's, from the fines' exact progeny curves
  EXPECT_DOUBLE_EQ(computeJobMetrics(record(1.0, 10.0, r), UltimateCurve{}).d50_m, 0.00731);
  // Above d_min the piece decides, whatever the result says (an older store's value is recomputed).
  json b = resultOf(1.0, {{0.886, 700.0}, {0.5, 150.0}, {0.3, 100.0}}, 50.0, 0.025);
  b["d50_m"] = 0.602;
  EXPECT_DOUBLE_EQ(computeJobMetrics(record(1.0, 10.0, b), UltimateCurve{}).d50_m, 0.886);
}

TEST(JobMetrics, APointCarriesIncidenceWithItsWilsonIntervalAndTheQuantitiesGivenFragmentation) {
  const double mass = 2930.0 * M_PI / 6.0;
  std::vector<JobMetrics> jobs;
  for (std::uint64_t s = 0; s < 10; ++s) {
    const json r =
        s < 3 ? resultOf(1.0, {{0.8, 0.6 * mass}, {0.6, 0.4 * mass}}, 0.0, 0.025) : resultOf(1.0, {{1.0, mass}}, 0.0, 0.025);
    jobs.push_back(computeJobMetrics(record(1.0, 10.0, r, s), UltimateCurve{}));
  }
  const auto groups = groupReplicates(jobs, 0.9);
  ASSERT_EQ(groups.size(), 1u);
  const GroupSummary& g = groups[0];
  EXPECT_EQ(g.fragmented_members.size(), 3u);
  EXPECT_DOUBLE_EQ(g.incidence, 0.3);
  const Interval w = wilsonInterval(3, 10, 0.95);
  EXPECT_NEAR(w.low, 0.1078, 1e-4);  // Wilson 3/10 at 95 %: [0.108, 0.603]
  EXPECT_NEAR(w.high, 0.6032, 1e-4);
  EXPECT_DOUBLE_EQ(g.incidence_95.low, w.low);
  // Given fragmentation: the three broken ones only; their d50 is the 0.8 m piece.
  EXPECT_DOUBLE_EQ(g.d50_fragmented_m.mean, 0.8);
  EXPECT_DOUBLE_EQ(g.h_over_d50_fragmented.mean, 12.5);
  EXPECT_GT(g.br_fragmented.mean, 0.0);
  EXPECT_DOUBLE_EQ(g.expected_br, 0.3 * g.br_fragmented.mean);
  EXPECT_EQ(g.br_not_fragmented_mean, 0.0);
}

TEST(JobMetrics, NoIntervalLeavesZeroToOne) {
  for (std::size_t n = 0; n <= 40; ++n)
    for (std::size_t k = 0; k <= n; ++k)
      for (const double level : {0.9, 0.95, 0.975, 0.999}) {
        const Interval w = wilsonInterval(k, n, level);
        EXPECT_GE(w.low, 0.0);
        EXPECT_LE(w.high, 1.0);
        EXPECT_LE(w.low, static_cast<double>(k) / std::max<double>(1.0, static_cast<double>(n)) + 1e-15);
      }
  // B_r given fragmentation and the expected B_r on random points, including one or no fragmented
  // member and spreads wider than the mean.
  std::mt19937_64 rng(24);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double mass = 2930.0 * M_PI / 6.0;
  for (int trial = 0; trial < 30; ++trial) {
    std::vector<JobMetrics> jobs;
    const int n = 1 + trial % 7;
    for (int s = 0; s < n; ++s) {
      const double big = u(rng) < 0.5 ? 1.0 : 0.3 + 0.6 * u(rng);
      const json r = big == 1.0
                         ? resultOf(1.0, {{1.0, mass}}, 0.0, 0.025)
                         : resultOf(1.0, {{0.9, big * mass}, {0.04, (1 - big) * mass * 0.5}}, (1 - big) * mass * 0.5, 0.025);
      jobs.push_back(computeJobMetrics(record(1.0, 10.0, r, static_cast<std::uint64_t>(s)), UltimateCurve{}));
    }
    const GroupSummary g = groupReplicates(jobs, 0.9).at(0);
    for (const Interval& i : {g.incidence_95, g.br_fragmented_95, g.expected_br_95}) {
      EXPECT_GE(i.low, 0.0);
      EXPECT_LE(i.high, 1.0);
      EXPECT_LE(i.low, i.high);
    }
    EXPECT_LE(g.expected_br_95.low, g.expected_br + 1e-15);
    EXPECT_GE(g.expected_br_95.high, g.expected_br - 1e-15);
  }
}

}  // namespace
}  // namespace rocksweep::results
