// The stop rule's bound on future loading work (engine/src/breakage/breakage_bound.cpp,
// docs/MODEL.md §8): over >= 30 rockfall runs that, run on (stop_rule at_rest), reach the time cap,
// stopping where the bound says no piece can break again changes no fragment, no PSD point and no
// event count, and it does stop most of them before the cap.
#include <gtest/gtest.h>

#include <string>

#include <nlohmann/json.hpp>

#include <rocksweep/engine/simulate.hpp>

#include "support/scenes.hpp"

using nlohmann::json;
using rocksweep::engine::runScene;
using rocksweep::testing::rockMaterial;
using rocksweep::testing::table2Breakage;

namespace {

// A 0.3 m block with the Table 2 set breaks into a few dozen pieces that roll and slide over the
// flat ground for seconds (rolling resistance 0.2); the soft rock (stiffness 1 %) and the coarse
// d_min keep a run to the 3 s cap near a tenth of a second.
json smallBreakingScene(double height_m, std::uint64_t seed, const char* stop_rule) {
  json s;
  s["materials"]["limestone"] = rockMaterial({{"friction", 0.5}, {"restitution", 0.5}, {"rolling_friction", 0.2}});
  s["block"] = {{"diameter_m", 0.3}};
  s["drop_height_m"] = height_m;
  s["breakage"] = table2Breakage({{"d_min_fraction", 0.2}});
  s["numerics"] = {{"stop_rule", stop_rule}, {"end_time_s", 3.0}, {"stiffness_scale", 0.01}};
  s["seed"] = seed;
  return s;
}

}  // namespace

TEST(StopBound, StoppingWhereNoPieceCanBreakChangesNoFragmentOverThirtyCapRuns) {
  int capped = 0, stopped_early = 0, broke = 0, failed = 0;
  for (double height_m : {8.0, 10.0, 12.0}) {
    for (std::uint64_t seed = 1; seed <= 12; ++seed) {
      const json on = runScene(smallBreakingScene(height_m, seed, "at_rest"));
      // At 1 % of the rock's stiffness a rare run fails the energy ledger (soft contacts, larger
      // steps): it is neither a cap run nor a fragment list to compare.
      if (on.at("status") != "ok") {
        ++failed;
        continue;
      }
      if (on.at("stop_reason") != "end_time") continue;  // came to rest first: not a cap run
      ++capped;
      broke += on.at("breakage_events").get<int>() > 0 ? 1 : 0;
      const json stopped = runScene(smallBreakingScene(height_m, seed, "no_further_breakage"));
      ASSERT_EQ(stopped.at("status"), "ok") << stopped.value("failure", "");
      const std::string where = "H " + std::to_string(height_m) + " m, seed " + std::to_string(seed);
      // The run on recorded when the rule first held; the stopped run ends exactly there.
      const double t_rule = on.at("numerics").at("no_further_breakage_time_s").get<double>();
      if (stopped.at("stop_reason") == "no_further_breakage") {
        ++stopped_early;
        EXPECT_EQ(stopped.at("numerics").at("simulated_time_s").get<double>(), t_rule) << where;
        EXPECT_LE(on.at("breakage").at("last_event_time_s").get<double>(), t_rule) << where;
      }
      EXPECT_EQ(stopped.at("fragments"), on.at("fragments")) << where;
      EXPECT_EQ(stopped.at("psd"), on.at("psd")) << where;
      EXPECT_EQ(stopped.at("breakage_events"), on.at("breakage_events")) << where;
      EXPECT_EQ(stopped.at("fines_mass_kg"), on.at("fines_mass_kg")) << where;
    }
  }
  EXPECT_LE(failed, 3);
  EXPECT_GE(capped, 30);                 // >= 30 runs that would otherwise go to the cap
  EXPECT_GE(broke, capped * 2 / 3);      // and they broke: the fragments compared are not the block
  EXPECT_GE(stopped_early, capped / 2);  // the rule is not vacuous: it ends most of them early
}
