// libFuzzer harness: scene JSON text -> parseJsonText -> schema validation -> parseScene (the
// engine's semantic parsing and rockfall set-up). No simulation step runs: parseScene only
// resolves the scene, so every input costs milliseconds.
// Finding: anything but InputError escaping (a bad scene must be exit 2, never an internal
// error), a crash, a sanitizer report, a timeout or an out-of-memory.
#include "fuzz_common.hpp"

#include <rocksweep/common/json_validation.hpp>
#include <rocksweep/engine/scene_config.hpp>

#include <cstddef>
#include <cmath>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace rocksweep;
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const auto doc = common::parseJsonText(text, "fuzz input");
    const auto config = engine::parseScene(doc);
    // Invariants of a scene that parsed: every particle has a positive finite radius and mass.
    for (const auto& p : config.particles)
      if (!(p.radius_m > 0.0) || !(p.mass_kg > 0.0) || !std::isfinite(p.mass_kg))
        fuzz::finding("parsed scene",
                      "particle with radius " + std::to_string(p.radius_m) + " mass " + std::to_string(p.mass_kg));
  } catch (const common::InputError&) {
    // Expected: bad input, reported with its JSON path.
  } catch (const std::exception& e) {
    fuzz::finding("non-InputError exception from the scene parser", e.what());
  }
  return 0;
}
