// The rockfall stop rule `no_further_breakage` (docs/MODEL.md §8): a run ends once no particle
// could break any more, and ending there changes nothing a run to rest would have produced.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <rocksweep/engine/simulate.hpp>

#include "support/scenes.hpp"

using nlohmann::json;
using rocksweep::engine::runScene;
using rocksweep::testing::rockMaterial;
using rocksweep::testing::table2Breakage;

namespace {

// The default sweep's field set and material (schemas/examples/default.json), at a coarser
// resolution so that a run to rest takes seconds.
json fieldScene(double diameter_m, double height_m, std::uint64_t seed) {
  json s;
  s["materials"]["limestone"] = rockMaterial({{"friction", 0.5}, {"restitution", 0.5}, {"rolling_friction", 0.2}});
  s["block"] = {{"diameter_m", diameter_m}};
  s["drop_height_m"] = height_m;
  s["breakage"] = table2Breakage({{"selection_S_kg_J", 4e-5}, {"t10_max_pct", 4.0}, {"d_min_fraction", 0.1}});
  s["seed"] = seed;
  return s;
}

}  // namespace

TEST(StopRule, NoPieceBreaksAfterTheRuleHeldAndStoppingThereChangesNoFragment) {
  // Run on to rest or the cap (stop_rule at_rest), the time the rule first held is recorded; no
  // event may come after it, and the run stopped by the rule has the same fragments.
  int held = 0, broke = 0;
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    json s = fieldScene(1.0, 20.0, seed);
    s["numerics"]["stop_rule"] = "at_rest";
    const json on = runScene(s);
    ASSERT_EQ(on.at("status"), "ok") << on.value("failure", "");
    const double t_rule = on.at("numerics").at("no_further_breakage_time_s").get<double>();
    const double t_last = on.at("breakage").at("last_event_time_s").get<double>();
    if (t_rule < 0.0) continue;  // never held before rest or the cap: nothing to compare
    EXPECT_LE(t_last, t_rule) << "seed " << seed;
    ++held;
    broke += on.at("breakage_events").get<int>() > 0 ? 1 : 0;
    s["numerics"].erase("stop_rule");
    const json stopped = runScene(s);
    ASSERT_EQ(stopped.at("status"), "ok");
    EXPECT_EQ(stopped.at("stop_reason"), "no_further_breakage");
    EXPECT_EQ(stopped.at("numerics").at("simulated_time_s").get<double>(), t_rule);
    EXPECT_LT(t_rule, on.at("numerics").at("simulated_time_s").get<double>());
    EXPECT_EQ(stopped.at("fragments"), on.at("fragments")) << "seed " << seed;
    EXPECT_EQ(stopped.at("breakage_events"), on.at("breakage_events"));
  }
  EXPECT_GE(held, 2);   // the rule is not vacuous here
  EXPECT_GE(broke, 1);  // and the runs it shortened did break
}
