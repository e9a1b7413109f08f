#include <rocksweep/engine/result_writer.hpp>

#include <cmath>
#include <filesystem>

#include <rocksweep/engine/version.hpp>

namespace rocksweep::engine {

namespace {
using nlohmann::json;

json finiteOrNull(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }
json vec(const Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }
}  // namespace

json makeResult(const Simulation& sim) {
  const SceneConfig& c = sim.config();
  json out;
  out["result_format_version"] = kResultFormatVersion;
  out["engine_model_version"] = kModelVersion;
  out["status"] = sim.failed() ? "failed" : "ok";
  if (sim.failed()) out["failure"] = sim.failure();
  out["stop_reason"] = toString(sim.stopReason());
  out["n_particles"] = sim.particles().size();

  const EnergyLedger e = sim.energy();
  out["energy"] = {{"initial_J", e.initial_J},
                   {"kinetic_J", e.kinetic_J()},
                   {"kinetic_translational_J", e.kinetic_translational_J},
                   {"kinetic_rotational_J", e.kinetic_rotational_J},
                   {"potential_J", e.potential_J},
                   {"elastic_J", e.elastic_J},
                   {"damping_J", e.damping_J},
                   {"friction_J", e.friction_J},
                   {"breakage_J", e.breakage_J},
                   {"integration_J", e.integration_J},
                   {"balance_error", finiteOrNull(e.balanceError())},
                   {"unbooked_error", finiteOrNull(e.unbookedError())}};

  const TimeStepBounds b = sim.timeStepBounds();
  out["numerics"] = {{"dt_s", sim.dt_s()},
                     {"dt_fixed", c.numerics.dt_s.has_value()},
                     {"dt_fraction", c.numerics.dt_fraction},
                     {"dt_rayleigh_s", finiteOrNull(b.rayleigh_s)},
                     {"dt_hertz_s", finiteOrNull(b.hertz_s)},
                     {"steps", sim.steps()},
                     {"simulated_time_s", sim.time_s()},
                     {"end_time_s", finiteOrNull(c.numerics.end_time_s.value_or(INFINITY))},
                     {"end_time_source", c.rockfall_time_cap ? "rockfall_cap" : (c.numerics.end_time_s ? "scene" : "none")},
                     {"ballistic_jumps", sim.ballisticJumps()},
                     {"ground_impacts", sim.groundImpacts()},
                     {"stop_rule", c.numerics.stop_when_no_further_breakage ? "no_further_breakage" : "at_rest"},
                     {"no_further_breakage_time_s", sim.noFurtherBreakageTime_s()},
                     {"ballistic_time_s", sim.ballisticTime_s()},
                     {"breakage_active_steps", sim.breakageActiveSteps()},
                     {"wall_time_s", sim.wallTime_s()},
                     {"neighbor_builds", sim.neighborBuilds()},
                     {"contacts", sim.contactCount()},
                     {"max_overlap_fraction", sim.maxOverlapFraction()},
                     {"stiffness_scale", c.numerics.stiffness_scale},
                     {"sleep_speed_m_s", sim.sleepSpeed_m_s()},
                     {"sleeping_particles", sim.sleepingCount()},
                     {"sleeping_particle_steps", sim.sleepingParticleSteps()},
                     {"wake_ups", sim.wakeUps()}};

  out["features"] = {{"contact_model", "hertz_mindlin_no_slip"},
                     {"damping", "restitution_calibrated"},
                     {"tangential_history", true},
                     {"rolling_resistance", c.rolling_resistance},
                     {"ground", c.has_ground},
                     {"breakage", sim.hasBreakageHook()},
                     {"sleeping", sim.sleepSpeed_m_s() > 0.0},
                     {"ballistic_flight", c.numerics.ballistic_flight},
                     {"ground_loading_work_split", c.ground_work_split == GroundWorkSplit::kParticle ? "particle" : "compliance"},
                     {"ballistic_start", c.rockfall},
                     {"granular_bed", c.rockfall_info.bed_grains > 0},
                     {"snapshots", c.snapshots.has_value()},
                     {"reduced_stiffness", c.numerics.stiffness_scale < 1.0}};

  if (c.rockfall) {
    const RockfallInfo& r = c.rockfall_info;
    out["rockfall"] = {{"block_diameter_m", r.block_diameter_m},
                       {"block_volume_m3", r.block_volume_m3},
                       {"block_mass_kg", r.block_mass_kg},
                       {"drop_height_m", r.drop_height_m},
                       {"impact_speed_m_s", r.impact_speed_m_s},
                       {"impact_angle_deg", r.impact_angle_deg},
                       {"bed_grains", r.bed_grains},
                       {"bed_top_z_m", r.bed_top_z_m}};
    if (r.block_shape != "sphere") out["rockfall"]["block_shape"] = r.block_shape;
  }
  // A tilted ground: the frame of every position and velocity, and what the slope changes in the
  // stop rules (absent on flat ground, whose results are unchanged; docs/MODEL.md §8, Slope).
  if (c.has_ground && c.gravity.tilted()) {
    out["slope"] = {{"slope_deg", c.slope_deg},
                    {"slope_azimuth_deg", c.slope_azimuth_deg},
                    {"frame", "slope"},
                    {"gravity_m_s2", vec(c.gravity.vector_m_s2())},
                    {"no_further_breakage", "unbounded"}};
  }
  // Keys of polyhedra appear only in scenes that have them (a sphere scene's result is unchanged).
  if (sim.particles().hasPolyhedra()) out["features"]["polyhedra"] = true;

  if (c.output_particles) {
    const ParticleStore& p = sim.particles();
    json list = json::array();
    for (std::size_t i = 0; i < p.size(); ++i) {
      list.push_back({{"id", p.id()[i]},
                      {"position_m", vec(p.position()[i])},
                      {"velocity_m_s", vec(p.velocity()[i])},
                      {"angular_velocity_rad_s", vec(p.angularVelocity()[i])},
                      {"radius_m", p.radius()[i]},
                      {"mass_kg", p.mass()[i]},
                      {"material", c.materials[static_cast<std::size_t>(p.material()[i])].name},
                      {"generation", p.generation()[i]}});
      if (p.isPolyhedron(i)) {
        const auto& q = p.orientation()[i];
        list.back()["shape"] = "polyhedron";
        list.back()["orientation"] = json::array({q.w(), q.x(), q.y(), q.z()});
        list.back()["volume_m3"] = p.polyhedron(i).volume_m3();
        list.back()["faces"] = p.polyhedron(i).faceCount();
      }
    }
    out["particles"] = std::move(list);
  }
  if (c.snapshots) {
    std::filesystem::path h5(c.snapshots->path);
    out["snapshots"] = {{"hdf5", h5.string()}, {"xdmf", h5.replace_extension(".xdmf").string()}};
  }
  if (const BreakageHook* hook = sim.breakageHook()) hook->writeResult(out, sim.host());
  return out;
}

}  // namespace rocksweep::engine
