#pragma once
// Rigged held-out validations (studies/held_out.hpp) for the tests: three Table-3-like cases, a
// rockfall base scene, a protocol document, and engine stand-ins whose outcome is a known function
// of the candidate set, the case and the seed, so the choice logic and the run cache are checked
// without simulations.
#include <cmath>
#include <cstdint>
#include <functional>
#include <string>

#include <nlohmann/json.hpp>

#include <rocksweep/studies/held_out.hpp>

#include "support/scenes.hpp"

namespace rocksweep::testing {

using nlohmann::json;

inline constexpr std::uint64_t kSelectionFirst = 5000000000ull, kPredictionFirst = 6000000000ull, kStride = 1000000ull;

inline json threeCases() {
  json cases = json::array();
  const char* names[] = {"I", "II", "III"};
  const double volumes[] = {0.5, 4.2, 10.7};
  const int measured[] = {10, 20, 30};
  for (int i = 0; i < 3; ++i)
    cases.push_back({{"name", names[i]},
                     {"block_volume_m3", volumes[i]},
                     {"drop_height_m", 10},
                     {"min_measured_volume_m3", 0.001},
                     {"max_measured_volume_m3", 0.1 * volumes[i]},
                     {"measured_count", measured[i]}});
  return cases;
}

inline json rockfallBase() {
  json s = json::parse(R"({"block": {"volume_m3": 1.0}, "drop_height_m": 10,
    "breakage": {"d_ref_m": 0.005, "e_min_ref_J_kg": 100, "selection_S_kg_J": 4e-05, "t10_max_pct": 2.75, "d_min_m": 0.00025,
                 "d_min_fraction": 0.025}})");
  s["materials"]["limestone"] = rock();
  return s;
}

inline json file3() { return {{"name", "rigged"}, {"base_scene", rockfallBase()}, {"cases", threeCases()}}; }

inline int caseOf(const json& scene) {
  const double v = scene.at("block").at("volume_m3").get<double>();
  return v < 1 ? 0 : v < 5 ? 1 : 2;
}

// A result with `count` fragments above the cases' 0.001 m3 threshold, the largest of `largest`
// m3, of a block of `block` m3; unfragmented (one piece) when `largest` is the block.
inline json outcome(long count, double largest, double block) {
  json frags = json::array({{{"volume_m3", largest}}});
  for (long k = 1; k < count; ++k) frags.push_back({{"volume_m3", 0.01}});
  return {{"status", "ok"}, {"fragments", frags}, {"largest_fragment_fraction", largest / block}};
}

// Candidate A (S = 1e-5) hits case I's count exactly but is 2x high on II and III; B (S = 2e-5) is
// 10x high on I and 1.4x high on II and III; both hit the largest fragment. On the other cases B
// wins for I, A for II and III; on all cases A wins. So a held-out choice for I that peeked at I
// would pick A. One seed in 5 leaves the block whole (not fragmented, count 1).
inline json rigged(const json& scene) {
  const double s = scene.at("breakage").at("selection_S_kg_J").get<double>();
  const int c = caseOf(scene);
  const double block = scene.at("block").at("volume_m3").get<double>();
  const auto seed = scene.at("seed").get<std::uint64_t>();
  if (seed % 5 == 0) return outcome(1, block, block);
  const double measured[] = {10, 20, 30};
  const double factor = s < 1.5e-5 ? (c == 0 ? 1.0 : 2.0) : (c == 0 ? 10.0 : 1.4);
  return outcome(std::lround(measured[c] * factor), 0.1 * block, block);
}

inline json protocolDoc(const json& s_values, int selection, int prediction, int rounds) {
  return {{"name", "rigged protocol"},
          {"registered", "in the test"},
          {"objective", "count_and_largest_given_fragmentation"},
          {"min_fragmented_runs", 2},
          {"grid", json::array({{{"path", "breakage.selection_S_kg_J"}, {"values", s_values}}})},
          {"extend", {{"max_rounds", rounds}}},
          {"seeds",
           {{"selection", {{"first", kSelectionFirst}, {"per_case", selection}}},
            {"prediction", {{"first", kPredictionFirst}, {"per_case", prediction}}},
            {"case_stride", kStride}}}};
}

inline studies::HeldOutOptions rigOptions(std::function<json(const json&)> run) {
  studies::HeldOutOptions o;
  o.workers = 2;
  o.run = std::move(run);
  return o;
}

// The report without its measured CPU times (they differ between two runs of the same study).
inline json withoutTimes(json j) {
  if (j.is_object()) {
    j.erase("cpu_s_per_run");
    for (auto& [k, v] : j.items()) v = withoutTimes(v);
  } else if (j.is_array()) {
    for (auto& v : j) v = withoutTimes(v);
  }
  return j;
}

}  // namespace rocksweep::testing
