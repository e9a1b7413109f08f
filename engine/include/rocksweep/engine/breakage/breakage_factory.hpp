#pragma once
#include <memory>

#include <nlohmann/json.hpp>

#include <rocksweep/engine/breakage_hook.hpp>

namespace rocksweep::engine {

// Builds the Ab-T10 particle-replacement hook (engine/src/breakage/ab_t10_hook.cpp) for a scene's
// validated `breakage` block. The hook draws every random number from ctx.rng (the job's
// generator), so a scene with the same seed gives the same fragments.
std::unique_ptr<BreakageHook> makeBreakageHook(const nlohmann::json& breakage_block, const BreakageContext& ctx);

}  // namespace rocksweep::engine
