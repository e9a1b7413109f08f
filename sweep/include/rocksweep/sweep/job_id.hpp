#pragma once
#include <cstdint>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

namespace rocksweep::sweep {

// Job id: SHA-256 of the canonical resolved scene (including "seed") and the engine model version
// (rocksweep::engine::kModelVersion), 64 hex digits. Same scene in two specs = same id; a new
// model version = new ids, so a store never mixes two physics versions under one id.
std::string jobId(const nlohmann::json& resolved_scene, std::string_view model_version);

// Seed of replicate `replicate` of a scene: the first 53 bits of SHA-256(canonical scene without
// "seed" + "#replicate=" + index), so it fits the scene schema's seed range [0, 2^53 - 1] and
// does not depend on where the scene sits in a sweep.
std::uint64_t replicateSeed(const nlohmann::json& scene_without_seed, std::int64_t replicate);

}  // namespace rocksweep::sweep
