// The progress line's ETA model (common::EtaModel) and the unit-slip warnings
// (common::unitWarnings), on hand-made timings and scenes.
#include <rocksweep/common/progress.hpp>
#include <rocksweep/common/unit_warnings.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>

namespace rocksweep::common {
namespace {

TEST(EtaModel, UnknownUntilEveryWorkerHasFinishedAJob) {
  EtaModel eta(2);
  EXPECT_LT(eta.etaSeconds(0.0, 10), 0.0);
  eta.started("a", "cheap", 0.0);
  eta.started("b", "dear", 0.0);
  eta.finished("a", 1.0);
  EXPECT_LT(eta.etaSeconds(1.0, 10), 0.0) << "one cheap job is no model of the rest";
  eta.started("c", "cheap", 1.0);
  eta.finished("c", 2.0);
  EXPECT_GE(eta.etaSeconds(2.0, 10), 0.0);
}

TEST(EtaModel, GroupsCostTheirOwnMeanAndTheUnmeasuredTheMeanOfGroups) {
  EtaModel eta(1);
  // Three cheap replicates (1 s) and one dear job (9 s): per job the mean is 3 s, per group 5 s.
  double t = 0.0;
  for (const char* id : {"c1", "c2", "c3"}) {
    eta.started(id, "cheap", t);
    eta.finished(id, t += 1.0);
  }
  eta.started("d1", "dear", t);
  eta.finished("d1", t += 9.0);
  EXPECT_DOUBLE_EQ(eta.etaSeconds(t, 4), 4 * 5.0);
  eta.queued("dear");
  eta.queued("cheap");
  EXPECT_DOUBLE_EQ(eta.etaSeconds(t), 9.0 + 1.0) << "queued jobs of measured groups cost their group's mean";
  // A running job needs its group's cost less what it has run; on one worker the work adds up.
  eta.started("d2", "dear", t);
  EXPECT_DOUBLE_EQ(eta.etaSeconds(t + 4.0), 5.0 + 1.0);
  eta.started("x", "new", t);
  EXPECT_DOUBLE_EQ(eta.etaSeconds(t + 4.0), 5.0 + 1.0 + 1.0);  // "new" is unmeasured: 5 s, 4 s run
  EXPECT_DOUBLE_EQ(eta.etaSeconds(t + 20.0), 1.0);             // overdue: the queued cheap job is left
}

TEST(EtaModel, TheLongestRunningJobBoundsTheEtaOnManyWorkers) {
  EtaModel eta(4);
  for (const char* id : {"a", "b", "c", "d"}) eta.started(id, "cheap", 0.0);
  for (const char* id : {"a", "b", "c", "d"}) eta.finished(id, 1.0);
  eta.started("e", "dear", 1.0);
  eta.started("f", "dear", 1.0);
  eta.finished("e", 41.0);  // the dear group costs 40 s
  EXPECT_DOUBLE_EQ(eta.etaSeconds(41.0), 0.0) << "f has run as long as its group costs";
  eta.started("g", "dear", 41.0);
  EXPECT_DOUBLE_EQ(eta.etaSeconds(41.0), 40.0) << "40 s of one job is not 10 s on 4 workers";
}

// Jobs of a block size d cost d^2 s; the plan runs the small blocks first. A fit of log(cost) on
// log(d) predicts the large ones, once the measured sizes span more than half the plan's range.
TEST(EtaModel, UnmeasuredPointsCostWhatTheFitOverTheirFeaturesPredicts) {
  EtaModel eta(1);
  for (const double d : {1.0, 2.0, 4.0, 8.0}) eta.queued("d" + std::to_string(d), {std::log(d)});
  double t = 0.0;
  for (const double d : {1.0, 2.0}) {
    eta.started("j" + std::to_string(d), "d" + std::to_string(d), t);
    eta.finished("j" + std::to_string(d), t += d * d);
  }
  EXPECT_LT(eta.etaSeconds(t), 0.0) << "sizes 1-2 m span a third of the plan's 1-8 m (on a log scale)";
  eta.started("j4", "d" + std::to_string(4.0), t);
  eta.finished("j4", t += 16.0);
  EXPECT_NEAR(eta.etaSeconds(t), 64.0, 3.0) << "the mean of the measured points would say 7 s";
}

TEST(UnitWarnings, ValuesThatLookLikeAnotherUnitAreNamedWithTheirPath) {
  const nlohmann::json scene = {{"materials",
                                 {{"a", {{"density_kg_m3", 2.7}, {"youngs_modulus_Pa", 50e3}}},
                                  {"b", {{"density_kg_m3", 2700}, {"youngs_modulus_Pa", 5e10}}}}},
                                {"breakage", {{"t10_max_pct", 0.04}}}};
  const auto w = unitWarnings(scene, "$.base_scene");
  ASSERT_EQ(w.size(), 3u);
  EXPECT_EQ(w[0].path, "$.base_scene.materials.a.density_kg_m3");
  EXPECT_EQ(w[1].path, "$.base_scene.materials.a.youngs_modulus_Pa");
  EXPECT_EQ(w[2].path, "$.base_scene.breakage.t10_max_pct");
  std::ostringstream out;
  printUnitWarnings(w, out);
  EXPECT_NE(out.str().find("rocksweep: warning: $.base_scene.breakage.t10_max_pct: 0.04 looks like a fraction"),
            std::string::npos)
      << out.str();
  const nlohmann::json fine = {{"materials", {{"rock", {{"density_kg_m3", 2930}, {"youngs_modulus_Pa", 52e9}}}}},
                               {"breakage", {{"t10_max_pct", 4}}}};
  EXPECT_TRUE(unitWarnings(fine).empty());
}

}  // namespace
}  // namespace rocksweep::common
