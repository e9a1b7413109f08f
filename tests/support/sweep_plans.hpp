#pragma once
// Helpers shared by the sweep tests: a small plan and a stand-in for the engine.
#include <rocksweep/sweep/sweep_spec.hpp>

#include "support/scenes.hpp"
#include "support/temp_dir.hpp"

#include <atomic>
#include <filesystem>
#include <random>
#include <string>

#include <unistd.h>

namespace rocksweep::testing {

// `points` drop heights x `replicates` of a rockfall scene (never run by the engine here).
inline sweep::SweepPlan smallPlan(int points, int replicates, const std::string& name = "unit") {
  nlohmann::json values = nlohmann::json::array();
  for (int i = 0; i < points; ++i) values.push_back(1.0 + i);
  nlohmann::json spec = {{"name", name},
                         {"base_scene",
                          {{"materials", {{"rock", rockMaterial()}}},
                           {"block", {{"diameter_m", 1}}},
                           {"breakage", table2Breakage({{"d_min_fraction", 0.2}})}}},
                         {"parameters", nlohmann::json::array({{{"path", "drop_height_m"}, {"values", values}}})},
                         {"replicates", replicates}};
  return sweep::planSweep(spec, ".");
}

// A deterministic stand-in for the engine: the result depends only on the scene.
inline nlohmann::json fakeResult(const nlohmann::json& scene) {
  const double h = scene.value("drop_height_m", 0.0);
  std::mt19937_64 rng(scene.at("seed").get<std::uint64_t>());
  return {{"status", "ok"},
          {"n_fragments", static_cast<int>(h) + 1},
          {"noise", static_cast<double>(rng() >> 11) / 9007199254740992.0},
          {"numerics", {{"steps", 10}, {"wall_time_s", 0.123}}}};
}

}  // namespace rocksweep::testing
