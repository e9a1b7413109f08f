#include <rocksweep/engine/input_error.hpp>
#include <rocksweep/engine/result_writer.hpp>
#include <rocksweep/engine/scene_config.hpp>
#include <rocksweep/engine/simulate.hpp>
#include <rocksweep/engine/simulation.hpp>

// The breakage module provides makeBreakageHook(); until its header exists this build rejects
// scenes with a `breakage` block (input error) instead of ignoring it.
#if __has_include(<rocksweep/engine/breakage/breakage_factory.hpp>)
#include <rocksweep/engine/breakage/breakage_factory.hpp>
#define ROCKSWEEP_HAS_BREAKAGE 1
#else
#define ROCKSWEEP_HAS_BREAKAGE 0
#endif

namespace rocksweep::engine {

nlohmann::json runScene(const nlohmann::json& scene) {
  SceneConfig config = parseScene(scene);
  const bool wants_breakage = !config.breakage.is_null();
#if !ROCKSWEEP_HAS_BREAKAGE
  if (wants_breakage) throw InputError("$.breakage", "breakage not available in this build");
#endif
  Simulation sim(std::move(config));
#if ROCKSWEEP_HAS_BREAKAGE
  if (wants_breakage) {
    BreakageContext ctx;
    ctx.materials = &sim.materials();
    ctx.scene = &scene;
    ctx.rng = &sim.rng();
    ctx.gravity_m_s2 = sim.config().gravity_m_s2;
    ctx.has_ground = sim.config().has_ground;
    ctx.ground_z_m = sim.config().ground_z_m;
    ctx.ground_material = sim.config().ground_material;
    ctx.initial_block_diameter_m = sim.config().initial_block_diameter_m;
    ctx.rockfall = sim.config().rockfall;
    sim.setBreakageHook(makeBreakageHook(sim.config().breakage, ctx));
  }
#endif
  sim.run();
  return makeResult(sim);
}

}  // namespace rocksweep::engine
