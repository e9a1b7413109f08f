#include <rocksweep/engine/breakage/breakage_factory.hpp>
#include <rocksweep/engine/result_writer.hpp>
#include <rocksweep/engine/scene_config.hpp>
#include <rocksweep/engine/simulate.hpp>
#include <rocksweep/engine/simulation.hpp>

namespace rocksweep::engine {

void attachBreakageHook(Simulation& sim, const nlohmann::json& scene) {
  if (sim.config().breakage.is_null()) return;
  BreakageContext ctx;
  ctx.materials = &sim.config().materials;
  ctx.scene = &scene;
  ctx.rng = &sim.rng();
  ctx.gravity_m_s2 = sim.config().gravity_m_s2;
  ctx.gravity = sim.config().gravity;
  ctx.has_ground = sim.config().has_ground;
  ctx.ground_z_m = sim.config().ground_z_m;
  ctx.ground_material = sim.config().ground_material;
  ctx.initial_block_diameter_m = sim.config().initial_block_diameter_m;
  ctx.rockfall = sim.config().rockfall;
  ctx.pairs = &sim.config().pairs;
  sim.setBreakageHook(makeBreakageHook(sim.config().breakage, ctx));
}

void checkScene(const nlohmann::json& scene) { (void)parseScene(scene); }

nlohmann::json runScene(const nlohmann::json& scene) {
  Simulation sim(parseScene(scene));
  attachBreakageHook(sim, scene);
  sim.run();
  return makeResult(sim);
}

}  // namespace rocksweep::engine
