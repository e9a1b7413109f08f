// The crushed chain on the main job's scenes that showed its cause (issue 25, docs/MODEL.md §12):
// seconds of rockfall each, so integration-labelled (not under the sanitizers' unit label).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <string>
#include <tuple>

#include <nlohmann/json.hpp>

#include <rocksweep/engine/simulate.hpp>

using nlohmann::json;
using rocksweep::engine::runScene;

namespace {

// The main job's base scene (schemas/examples/default.json: the field set) for one block.
json fieldScene(double d_m, double h_m, std::uint64_t seed, const std::string& crushed_chain) {
  json s;
  s["materials"]["limestone"] = {{"youngs_modulus_Pa", 52e9}, {"poisson_ratio", 0.25}, {"density_kg_m3", 2930},
                                 {"restitution", 0.5},        {"friction", 0.5},       {"rolling_friction", 0.2}};
  s["block"] = {{"diameter_m", d_m}};
  s["drop_height_m"] = h_m;
  s["breakage"] = {{"d_min_fraction", 0.025},       {"d_min_m", 0.00025},        {"d_ref_m", 0.005},
                   {"e_min_ref_J_kg", 100},         {"selection_S_kg_J", 4e-05}, {"t10_max_pct", 4},
                   {"crushed_chain", crushed_chain}};
  s["seed"] = seed;
  return s;
}

}  // namespace

TEST(CrushedChain, TheMainJobRunThatThrewAPieceAtTwelveTimesTheImpactSpeedKeepsItUnderFive) {
  // The scene of the trace in docs/MODEL.md §12 (1 m block from 5 m): a 1.3 cm piece left in a deep
  // ground contact by a crushed neighbour rattled at 12.3x the impact speed on engine 0.11.0.
  const json held = runScene(fieldScene(1.0, 5.0, 7907659311444804ull, "hold"));
  const json relaxed = runScene(fieldScene(1.0, 5.0, 7907659311444804ull, "relax"));
  ASSERT_EQ(held.at("status"), "ok");
  ASSERT_EQ(relaxed.at("status"), "ok");
  EXPECT_GT(held.at("launch").at("max_fragment_speed_ratio").get<double>(), 10.0);    // 12.3
  EXPECT_LT(relaxed.at("launch").at("max_fragment_speed_ratio").get<double>(), 5.0);  // 3.5
  EXPECT_GE(relaxed.at("breakage").at("chain_relaxed_partners").get<int>(), 1);
  EXPECT_LT(relaxed.at("energy").at("breakage_itemisation_error").get<double>(), 1e-12);
}

TEST(CrushedChain, APartnerMovesOnlyByTheCompressionItHoldsAndTheBooksStayClosed) {
  // A 2 m block from 15 m: relaxing a partner up to its radius moved it 6.5 cm into bodies the
  // balance did not see, and the run gained 43 % of its energy; bounded by its deepest overlap,
  // it moves 2.8 mm and the run ends ok.
  const json r = runScene(fieldScene(2.0, 15.0, 3560966983083959ull, "relax"));
  ASSERT_EQ(r.at("status"), "ok") << r.value("failure", "");
  EXPECT_GE(r.at("breakage").at("chain_relaxed_partners").get<int>(), 1);
  EXPECT_LT(r.at("breakage").at("max_chain_shift_m").get<double>(), 0.01);
  EXPECT_LT(std::abs(r.at("energy").at("balance_error").get<double>()), 0.01);
  EXPECT_LT(r.at("energy").at("breakage_itemisation_error").get<double>(), 1e-12);
}

TEST(CrushedChain, TheBooksOfBreakingRunsCloseOnceTheIntegrationErrorIsBooked) {
  // energy.unbooked_error: what no item explains, once the time integration's own error is booked
  // (engine/include/rocksweep/engine/contact_law.hpp, integrate/verlet.hpp). Measured before each
  // of its parts (the same scenes, 1 m / 5 m and 2 m / 15 m): without the half-step kinetic excess
  // of the bodies an event removes under load, and with a relaxed partner's tangential spring
  // energy booked twice (once as crushing, once as friction at the next step), 4.4e-4 and
  // 1.75e-4; without the rolling torque kept out of the excess, -7.1e-5 and -5.0e-6; now 9e-6 and
  // 2e-8, against an integration error of 2.9e-3 and 3.9e-3 of the initial energy.
  for (const auto& [d, h, seed] : {std::tuple{1.0, 5.0, 7907659311444804ull}, std::tuple{2.0, 15.0, 3560966983083959ull}}) {
    const json r = runScene(fieldScene(d, h, seed, "relax"));
    ASSERT_EQ(r.at("status"), "ok") << r.value("failure", "");
    ASSERT_GE(r.at("breakage").at("chain_relaxed_partners").get<int>(), 1);
    const json& e = r.at("energy");
    EXPECT_LT(std::abs(e.at("unbooked_error").get<double>()), 5e-5) << d << " m from " << h << " m";
    EXPECT_GT(e.at("integration_J").get<double>() / e.at("initial_J").get<double>(), 1e-3);
  }
}
