#include <rocksweep/engine/json_validation.hpp>
#include <rocksweep/engine/simulate.hpp>

#include <stdexcept>

namespace rocksweep::engine {
// Placeholder until the engine core lands (issue 2); replaced, not extended.
nlohmann::json runScene(const nlohmann::json& scene) {
  validateAgainstSchema(scene, "scene");
  throw std::logic_error("engine core not built yet");
}
}  // namespace rocksweep::engine
