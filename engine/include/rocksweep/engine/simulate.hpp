#pragma once
#include <nlohmann/json.hpp>

namespace rocksweep::engine {

// The engine's one entry point for callers outside engine/ (sweep, CLI, tests).
//
// `scene` is a scene document (schemas/scene.schema.json). It is validated first: bad input
// throws InputError (JSON path + allowed range) before any work is done. The returned result
// document follows schemas/result.schema.json; a simulation that diverges (NaN/Inf, energy
// blow-up, excessive overlap) is returned with "status": "failed" and a "failure" reason, never
// thrown. Deterministic: the same scene (including its "seed") gives a bit-identical result on
// any thread. Reentrant: concurrent calls on different threads share no mutable state.
nlohmann::json runScene(const nlohmann::json& scene);

// Every input check runScene makes before it steps (schema, material names, rockfall and bed
// set-up, shapes): throws the InputError runScene would throw; runs nothing. A sweep planner
// calls it so that a scene every job of which would fail is refused before any job runs.
void checkScene(const nlohmann::json& scene);

class Simulation;
// Gives `sim` the breakage hook of its config's `breakage` block (none when the block is absent).
// `scene` is the document the config came from; it must outlive the simulation.
void attachBreakageHook(Simulation& sim, const nlohmann::json& scene);

}  // namespace rocksweep::engine
