// Block-size distribution fits (power law of the number–volume curve, Rosin–Rammler on mass) on
// lists built from their own closed forms, and the fragments export and predict's distribution on
// a synthetic store.
#include <rocksweep/results/charts.hpp>
#include <rocksweep/results/fragment_export.hpp>
#include <rocksweep/results/fragment_fits.hpp>
#include <rocksweep/results/predict_distribution.hpp>

#include "support/csv.hpp"
#include "support/synthetic_store.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <numbers>

namespace rocksweep::results {
namespace {

using testing::freshTempDir;
using testing::readCsv;

double sphereVolume(double d) { return std::numbers::pi * d * d * d / 6.0; }

TEST(FragmentFits, PowerLawRecoversAnExactNumberVolumeCurve) {
  // V_k = V_1 k^(-1/b): exactly k fragments of volume V_k or more, N = V_1^b V^-b.
  const double b = 0.8, v1 = 2.0;
  std::vector<double> v, d, m;
  for (int k = 1; k <= 40; ++k) {
    v.push_back(v1 * std::pow(k, -1.0 / b));
    d.push_back(std::cbrt(6.0 * v.back() / std::numbers::pi));
    m.push_back(2700.0 * v.back());
  }
  const FragmentFits f = fitFragments(v, d, m, 0.0, 0.0);
  ASSERT_TRUE(f.number_volume.ok);
  EXPECT_NEAR(f.number_volume.exponent, b, 1e-12);
  EXPECT_NEAR(f.number_volume.coefficient, std::pow(v1, b), 1e-10);
  EXPECT_NEAR(f.number_volume.r_squared, 1.0, 1e-12);
  EXPECT_EQ(f.number_volume.n_points, 40u);
  EXPECT_DOUBLE_EQ(f.number_volume.volume_max_m3, v1);
  // Too few distinct volumes: no fit.
  EXPECT_FALSE(fitFragments({1.0, 1.0, 0.5}, {1, 1, 0.8}, {1, 1, 1}, 0.0, 0.0).number_volume.ok);
}

TEST(FragmentFits, RosinRammlerRecoversAnExactMassCurve) {
  // Masses whose CDF is F(d) = 1 - exp(-(d/dc)^n) at every fragment size and at d_min (fines).
  const double dc = 0.3, n = 1.4, d_min = 0.02;
  auto F = [&](double d) { return 1.0 - std::exp(-std::pow(d / dc, n)); };
  std::vector<double> sizes;
  for (int k = 0; k < 15; ++k) sizes.push_back(0.03 * std::pow(1.2, k));
  const double total = 1000.0;
  std::vector<double> d, m, v;
  double prev = F(d_min);
  for (std::size_t k = 0; k < sizes.size(); ++k) {
    const double next = k + 1 == sizes.size() ? 1.0 : F(sizes[k]);
    d.push_back(sizes[k]);
    m.push_back(total * (next - prev));
    v.push_back(m.back() / 2700.0);
    prev = next;
  }
  const FragmentFits f = fitFragments(v, d, m, total * F(d_min), d_min);
  ASSERT_TRUE(f.mass.ok);
  EXPECT_NEAR(f.mass.size_m, dc, 1e-9);
  EXPECT_NEAR(f.mass.uniformity, n, 1e-9);
  EXPECT_NEAR(f.mass.r_squared, 1.0, 1e-12);
  EXPECT_EQ(f.mass.n_points, sizes.size());  // d_min and every size but the last (F = 1)
  // An unbroken block: F = 1 at its only size, nothing to fit.
  EXPECT_FALSE(fitFragments({0.5}, {0.98}, {1300.0}, 0.0, 0.1).mass.ok);
}

// The export on a synthetic store: one folder per point, mass and counts that add up to the
// stored results, the RBSD table's first row is the largest fragment.
TEST(FragmentExport, OneFileSetPerPointThatAddsUpToTheStore) {
  const auto dir = freshTempDir("fragments");
  testing::buildSyntheticStore(dir / "s.db", {{0.5, 5, 2}, {1, 20, 3}});
  const StoreContents contents = testing::contentsOf(dir / "s.db");
  const auto report = writeFragmentExport(contents, dir / "out");
  EXPECT_EQ(report.n_points, 2u);
  EXPECT_EQ(report.n_jobs, 5u);
  const auto points = readCsv(dir / "out" / "points.csv");
  ASSERT_EQ(points.rows.size(), 2u);
  const auto meta = nlohmann::json::parse(std::ifstream(dir / "out" / "fragments.json"));
  EXPECT_EQ(meta.at("format_version"), kFragmentsFormatVersion);
  EXPECT_EQ(meta.at("points").size(), 2u);
  for (const auto& c : points.column) EXPECT_TRUE(meta["csv_units"]["points.csv"].contains(c.first)) << c.first;
  for (const char* file : {"fragments.csv", "number_volume.csv", "volume_classes.csv"}) {
    const auto csv = readCsv(dir / "out" / points.str(0, "folder") / file);
    EXPECT_EQ(csv.column.size(), meta["csv_units"][file].size()) << file;
    for (const auto& c : csv.column) EXPECT_TRUE(meta["csv_units"][file].contains(c.first)) << file << " " << c.first;
  }
  for (std::size_t p = 0; p < points.rows.size(); ++p) {
    const auto folder = dir / "out" / points.str(p, "folder");
    for (const char* f : {"fragments.csv", "number_volume.csv", "volume_classes.csv", "fit.json"})
      EXPECT_TRUE(std::filesystem::exists(folder / f)) << folder / f;
    const double d_i = points.num(p, "block_diameter_m");
    const auto frags = readCsv(folder / "fragments.csv");
    std::map<std::string, double> mass_by_job;
    std::map<std::string, int> fines_rows, fragment_rows;
    double largest = 0.0;
    for (std::size_t r = 0; r < frags.rows.size(); ++r) {
      mass_by_job[frags.str(r, "job_id")] += frags.num(r, "mass_kg");
      if (frags.str(r, "kind") == "fines") {
        ++fines_rows[frags.str(r, "job_id")];
      } else {
        ++fragment_rows[frags.str(r, "job_id")];
        largest = std::max(largest, frags.num(r, "volume_m3"));
      }
    }
    const std::size_t reps = static_cast<std::size_t>(points.num(p, "n_replicates"));
    EXPECT_EQ(mass_by_job.size(), reps);
    for (const auto& [job, mass] : mass_by_job) {
      EXPECT_NEAR(mass, 2930.0 * sphereVolume(d_i), 1e-9 * mass) << job;  // fragments + fines = the block
      EXPECT_EQ(fines_rows[job], 1) << job;
    }
    // The counts per replicate of each stored result.
    for (const auto& rec : contents.jobs)
      if (fragment_rows.count(rec.job_id)) {
        EXPECT_EQ(fragment_rows[rec.job_id], static_cast<int>(rec.result["fragments"].size()));
      }
    const auto nv = readCsv(folder / "number_volume.csv");
    ASSERT_FALSE(nv.rows.empty());
    EXPECT_DOUBLE_EQ(nv.num(0, "volume_m3"), largest);
    EXPECT_GE(nv.num(0, "n_at_least_max"), 1.0);
    for (std::size_t r = 1; r < nv.rows.size(); ++r) EXPECT_GE(nv.num(r, "n_at_least_mean"), nv.num(r - 1, "n_at_least_mean"));
    // The last row counts every fragment: its mean is the mean fragment count.
    double fragments_total = 0.0;
    for (const auto& [job, n] : fragment_rows) fragments_total += n;
    EXPECT_NEAR(nv.num(nv.rows.size() - 1, "n_at_least_mean"), fragments_total / static_cast<double>(reps), 1e-12);
    // Volume classes: counts add up to the fragments, mass fractions with the fines to 1.
    const auto classes = readCsv(folder / "volume_classes.csv");
    double count = 0.0, fraction = 0.0;
    for (std::size_t r = 0; r < classes.rows.size(); ++r) {
      if (classes.str(r, "class") != "fines") count += classes.num(r, "count_mean");
      fraction += classes.num(r, "mass_fraction_mean");
    }
    EXPECT_NEAR(count, fragments_total / static_cast<double>(reps), 1e-9);
    EXPECT_NEAR(fraction, 1.0, 1e-9);
    const auto fit = nlohmann::json::parse(std::ifstream(folder / "fit.json"));
    EXPECT_GT(fit["power_law"]["pooled"]["exponent"].get<double>(), 0.0);
    EXPECT_GT(fit["rosin_rammler"]["pooled"]["size_m"].get<double>(), 0.0);
    EXPECT_LT(fit["rosin_rammler"]["pooled"]["size_m"].get<double>(), d_i * 1.5);
    EXPECT_EQ(fit["power_law"]["replicates"]["exponent"]["n"].get<std::size_t>(), reps);
    EXPECT_EQ(fit["rosin_rammler"]["units"]["size_m"], "m");
  }
  std::filesystem::remove_all(dir);
}

// predict's distribution at a swept point is that point's replicate mean, with its interval.
TEST(FragmentExport, PredictedDistributionAtASweptPointIsItsReplicateMean) {
  const auto dir = freshTempDir("predict-psd");
  testing::buildSyntheticStore(dir / "s.db", {{0.5, 5, 3}, {0.5, 20, 3}, {1, 5, 3}, {1, 20, 3}});
  const StoreAnalysis a = analyseStore(testing::contentsOf(dir / "s.db"), UltimateCurve{});
  const Prediction p = predict(a.groups, 1.0, 20.0);
  const DistributionPrediction d = predictDistribution(a, p);
  ASSERT_EQ(d.sizes_m.size(), 41u);
  EXPECT_DOUBLE_EQ(d.sizes_m.back(), 1.0);
  const GroupSummary* g = nullptr;
  for (const auto& x : a.groups)
    if (x.block_diameter_m == 1.0 && x.drop_height_m == 20.0) g = &x;
  ASSERT_NE(g, nullptr);
  for (std::size_t k = 0; k < d.sizes_m.size(); k += 10) {
    double sum = 0.0;
    for (const std::size_t i : g->members) sum += a.jobs[i].analysis_psd.passingAt(d.sizes_m[k]);
    EXPECT_NEAR(d.passing_fraction[k].value, sum / 3.0, 1e-12) << d.sizes_m[k];
    ASSERT_TRUE(d.passing_fraction[k].interval_95.has_value());
    EXPECT_LE(d.passing_fraction[k].interval_95->low, d.passing_fraction[k].value);
  }
  EXPECT_NEAR(d.passing_fraction.back().value, 1.0, 1e-12);
  ASSERT_TRUE(d.power_law_exponent && d.rosin_rammler_size_m);
  EXPECT_NEAR(d.power_law_exponent->value, g->power_law_exponent.mean, 1e-12);
  EXPECT_NEAR(d.rosin_rammler_size_m->value, std::exp(g->rosin_rammler_ln_relative_size.mean), 1e-12);
  // Between points: inside the range of the supports' values.
  const DistributionPrediction mid = predictDistribution(a, predict(a.groups, 0.7, 10.0));
  ASSERT_TRUE(mid.power_law_exponent.has_value());
  double lo = 1e9, hi = -1e9;
  for (const auto& x : a.groups) {
    lo = std::min(lo, x.power_law_exponent.mean);
    hi = std::max(hi, x.power_law_exponent.mean);
  }
  EXPECT_GE(mid.power_law_exponent->value, lo);
  EXPECT_LE(mid.power_law_exponent->value, hi);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace rocksweep::results
