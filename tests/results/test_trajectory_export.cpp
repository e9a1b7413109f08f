// The trajectory export's fits (issue 29 item 3) on jobs built from their own closed forms: exact
// number-volume power laws whose exponent and fragment count follow known laws of the impact
// energy (with seeded noise) are recovered within their 95 % intervals, and the RockGIS mapping
// reads the fitted laws under RockGIS's names.
#include <rocksweep/results/fragment_fits.hpp>
#include <rocksweep/results/trajectory_export.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <numbers>
#include <random>

namespace rocksweep::results {
namespace {

constexpr double kRho = 2700.0, kG = 9.81;

// One job: K fragments with V_k = V_1 k^(-1/D) (N(>= V_k) = k: an exact power law of exponent D),
// the rest of the block as fines; the result carries what the export reads.
JobRecord job(int id, double d_m, double h_m, int k_fragments, double exponent) {
  const double v0 = std::numbers::pi * d_m * d_m * d_m / 6.0;
  const double v1 = 0.4 * v0;  // the largest piece: 40 % of the block (fragmented)
  nlohmann::json frags = nlohmann::json::array();
  double used = 0.0;
  for (int k = 1; k <= k_fragments; ++k) {
    const double v = v1 * std::pow(static_cast<double>(k), -1.0 / exponent);
    if (used + v > v0) break;
    used += v;
    frags.push_back({{"volume_m3", v}, {"mass_kg", kRho * v}, {"diameter_m", std::cbrt(6.0 * v / std::numbers::pi)}});
  }
  const double speed = std::sqrt(2.0 * kG * h_m);
  JobRecord r;
  r.job_id = "job" + std::to_string(id);
  r.block_diameter_m = d_m;
  r.drop_height_m = h_m;
  r.seed = static_cast<std::uint64_t>(id);
  r.result = {{"status", "ok"},
              {"fragments", frags},
              {"n_fragments", frags.size()},
              {"fines_mass_kg", kRho * (v0 - used)},
              {"breakage", {{"d_min_m", 0.001}}},
              {"rockfall",
               {{"block_diameter_m", d_m},
                {"drop_height_m", h_m},
                {"block_volume_m3", v0},
                {"block_mass_kg", kRho * v0},
                {"impact_speed_m_s", speed},
                {"impact_angle_deg", 0.0}}}};
  return r;
}

double normalEnergy(double d_m, double h_m) { return kRho * std::numbers::pi * d_m * d_m * d_m / 6.0 * kG * h_m; }

}  // namespace

TEST(TrajectoryExport, TheFittedLawsRecoverSyntheticExponentsWithinTheirIntervals) {
  // n = k1 E^k2 and D = c0 + c1 ln E, each with 10 % / 0.02 lognormal-normal noise (seeded).
  const double k1 = 0.05, k2 = 0.45, c0 = 0.2, c1 = 0.03;
  std::mt19937_64 rng(29);
  std::normal_distribution<double> noise(0.0, 1.0);
  StoreContents c;
  c.store = "synthetic";
  int id = 0;
  for (const double d : {0.5, 1.0, 1.5})
    for (const double h : {5.0, 10.0, 20.0, 40.0})
      for (int rep = 0; rep < 4; ++rep) {
        const double e = normalEnergy(d, h);
        const int n = static_cast<int>(std::lround(k1 * std::pow(e, k2) * std::exp(0.1 * noise(rng))));
        const double exponent = c0 + c1 * std::log(e) + 0.02 * noise(rng);
        c.jobs.push_back(job(++id, d, h, n, exponent));
      }
  const TrajectoryExport t = buildTrajectoryExport(c, "all");
  ASSERT_EQ(t.n_fragmented, c.jobs.size());
  const nlohmann::json& laws = t.document.at("laws");
  const auto inside = [](const nlohmann::json& p, double truth) {
    const double lo = p.at("interval_95")[0].get<double>(), hi = p.at("interval_95")[1].get<double>();
    EXPECT_LE(lo, truth) << p.dump();
    EXPECT_GE(hi, truth) << p.dump();
    EXPECT_LT(hi - lo, 0.5 * std::abs(truth) + 0.1) << "an interval this wide says nothing: " << p.dump();
  };
  // The number-volume exponent's dependence on the impact energy (each job's fit is exact).
  const nlohmann::json& ae = laws.at("number_volume_exponent").at("against_impact_energy");
  inside(ae.at("c1"), c1);
  inside(ae.at("c0"), c0);
  EXPECT_NEAR(ae.at("range").at("min").get<double>(), normalEnergy(0.5, 5.0), 1e-6 * normalEnergy(0.5, 5.0));
  inside(laws.at("fragment_count").at("k2"), k2);
  // Without noise the exponent of every job is recovered exactly by the number-volume fit.
  const JobRecord exact = job(1, 1.0, 10.0, 200, 0.7);
  std::vector<double> v;
  for (const auto& f : exact.result.at("fragments")) v.push_back(f.at("volume_m3").get<double>());
  EXPECT_NEAR(fitFragments(v, {}, {}, 0.0, 0.0).number_volume.exponent, 0.7, 1e-12);
  // RockGIS's names read the laws: q = q1 AreaRatio + q2 is the survival-ratio law's slope and intercept.
  const nlohmann::json& rg = t.document.at("rockgis");
  EXPECT_EQ(rg.at("q1"), laws.at("survival_ratio").at("q1"));
  EXPECT_EQ(rg.at("na2"), laws.at("new_area").at("na2"));
  EXPECT_NEAR(rg.at("VminFrag").at("value").get<double>(), std::numbers::pi * 1e-9 / 6.0, 1e-24);
  EXPECT_TRUE(rg.at("Cone").is_null());  // no job has a launch block
  // The files of `all`.
  std::vector<std::string> names;
  for (const auto& [name, text] : t.files) names.push_back(name);
  EXPECT_EQ(names, (std::vector<std::string>{"trajectory.json", "trajectory_parameters.csv", "rockgis_parameters.txt",
                                             "rocfall_seeder.csv", "rockyfor3d_blocks.csv"}));
}

TEST(TrajectoryExport, TheLineIntervalsCoverTheTrueSlopeAtTheirLevel) {
  // 400 synthetic sets of 12 points: the 95 % slope interval holds the true slope in 90-99 % of them.
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 0.3);
  int covered = 0;
  for (int s = 0; s < 400; ++s) {
    std::vector<double> x, y;
    for (int i = 0; i < 12; ++i) x.push_back(i * 0.5), y.push_back(1.0 - 0.8 * i * 0.5 + noise(rng));
    const LineFitIntervals f = fitLineWithIntervals(x, y);
    covered += f.slope_low <= -0.8 && -0.8 <= f.slope_high ? 1 : 0;
  }
  EXPECT_GE(covered, 360);
  EXPECT_LE(covered, 396);
}

TEST(TrajectoryExport, AnUnknownFormatIsRefusedBeforeAnyWork) {
  StoreContents c;
  try {
    buildTrajectoryExport(c, "hystone");
    FAIL() << "accepted an unknown format";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("--trajectory"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("rockgis, rocfall, rockyfor3d, all"), std::string::npos) << e.what();
  }
}

}  // namespace rocksweep::results
