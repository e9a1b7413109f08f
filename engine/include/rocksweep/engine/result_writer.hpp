#pragma once
#include <nlohmann/json.hpp>

#include <rocksweep/engine/simulation.hpp>

namespace rocksweep::engine {

// The result document of a finished run (schemas/result.schema.json): status, stop reason,
// energy ledger, numerics, features, rockfall facts, optional particle list, plus the breakage
// hook's own keys.
nlohmann::json makeResult(const Simulation& sim);

}  // namespace rocksweep::engine
