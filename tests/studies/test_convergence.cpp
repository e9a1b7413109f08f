// Convergence study (issue 7) on a tiny ladder: error bookkeeping, Pareto front, report files.
#include <gtest/gtest.h>

#include "support/scenes.hpp"
#include "support/temp_dir.hpp"

#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include <rocksweep/common/input_error.hpp>
#include <rocksweep/studies/convergence.hpp>
#include <rocksweep/studies/parallel_runs.hpp>
#include <rocksweep/studies/run_metrics.hpp>

namespace rs = rocksweep::studies;
using nlohmann::json;

namespace {

json cheapScene() {
  json s = json::parse(R"({
    "block": { "diameter_m": 0.5 }, "drop_height_m": 5,
    "breakage": { "d_ref_m": 0.005, "e_min_ref_J_kg": 100, "selection_S_kg_J": 0.002, "t10_max_pct": 47.5,
                  "d_min_m": 0.00025, "d_min_fraction": 0.25 },
    "numerics": { "stiffness_scale": 1, "end_time_s": 0.01 }, "seed": 3 })");
  s["materials"]["limestone"] = rocksweep::testing::rock();
  return s;
}

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(ParallelRuns, EveryIndexExactlyOnce) {
  std::vector<std::atomic<int>> hits(97);
  rs::forEachIndex(hits.size(), 3, [&](std::size_t i) { ++hits[i]; });
  for (const auto& h : hits) EXPECT_EQ(h.load(), 1);
  EXPECT_THROW(rs::forEachIndex(5, 2,
                                [](std::size_t i) {
                                  if (i == 3) throw std::runtime_error("x");
                                }),
               std::runtime_error);
}

TEST(PsdL1, ShiftInLnDIsTheL1Distance) {
  // Two curves linear in ln d, one shifted by 0.1 in ln d, both inside the grid: L1 = 0.1.
  const std::vector<double> d = rs::psdGrid(1.0, 1e-3, 2001);
  std::vector<double> a, b;
  auto ramp = [](double x) { return std::clamp((x + 5.0) / 3.0, 0.0, 1.0); };  // 0 at ln d = -5, 1 at -2
  for (double s : d) {
    a.push_back(ramp(std::log(s)));
    b.push_back(ramp(std::log(s) - 0.1));
  }
  EXPECT_NEAR(rs::psdL1(d, a, b), 0.1, 1e-3);
  EXPECT_EQ(rs::psdL1(d, a, a), 0.0);
  EXPECT_THROW(rs::psdL1(d, a, std::vector<double>(3, 0.0)), std::invalid_argument);
}

TEST(Convergence, TinyLadderErrorsParetoAndFiles) {
  rs::ConvergenceOptions o;
  o.scene = cheapScene();
  o.seeds = 2;
  o.tolerance = 0.05;
  o.workers = 2;
  o.ladder = {{"ref", 0.1, 1.0, 0.25, 10, 0.2},
              {"same as ref", 0.1, 1.0, 0.25, 10, 0.2},
              {"coarse dt", 0.8, 1.0, 0.25, 10, 0.2},
              {"coarse d_min", 0.1, 1.0, 0.5, 10, 0.2}};
  const rs::ConvergenceReport rep = rs::runConvergence(o);
  ASSERT_EQ(rep.settings.size(), 4u);
  const auto& ref = rep.settings[0];
  EXPECT_EQ(ref.failed, 0) << ref.first_failure;
  EXPECT_EQ(ref.combined_error, 0.0);
  EXPECT_TRUE(ref.meets_tolerance);
  EXPECT_GT(ref.relative_breakage.mean, 0.0);
  EXPECT_GT(ref.steps.mean, 0.0);
  // The engine is deterministic: the same settings and seeds give exactly the reference.
  EXPECT_EQ(rep.settings[1].combined_error, 0.0);
  EXPECT_EQ(rep.settings[1].br_z, 0.0);
  // A coarser minimum fragment changes the fragment population.
  EXPECT_GT(rep.settings[3].combined_error + rep.settings[3].n_fragments_rel_error, 0.0);
  EXPECT_LT(rep.settings[2].steps.mean, ref.steps.mean);
  ASSERT_TRUE(rep.cheapest_meeting.has_value());
  EXPECT_TRUE(rep.settings[*rep.cheapest_meeting].meets_tolerance);
  for (const auto& s : rep.settings) {
    if (s.meets_tolerance) {
      EXPECT_GE(s.cpu_time_s.mean, rep.settings[*rep.cheapest_meeting].cpu_time_s.mean);
    }
  }
  // The most accurate and the cheapest settings are always on the Pareto front.
  bool any_pareto = false;
  for (const auto& s : rep.settings) any_pareto = any_pareto || s.pareto;
  EXPECT_TRUE(any_pareto);

  const rocksweep::testing::TempDir tmp;
  const auto dir = tmp / "convergence";
  const std::string table = rs::writeConvergenceReport(rep, dir);
  EXPECT_NE(table.find("coarse dt"), std::string::npos);
  const std::string csv = slurp(dir / "convergence.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 5);
  EXPECT_EQ(csv.rfind("setting,dt_fraction,", 0), 0u);
  EXPECT_TRUE(std::filesystem::exists(dir / "convergence.gp"));
  EXPECT_TRUE(std::filesystem::exists(dir / "convergence_data.dat"));
}

TEST(Convergence, RejectsNonRockfallScenes) {
  rs::ConvergenceOptions o;
  o.scene = cheapScene();
  o.scene.erase("block");
  EXPECT_THROW(rs::runConvergence(o), rocksweep::common::InputError);
  o.scene = cheapScene();
  o.seeds = 0;
  EXPECT_THROW(rs::runConvergence(o), rocksweep::common::InputError);
}

}  // namespace
