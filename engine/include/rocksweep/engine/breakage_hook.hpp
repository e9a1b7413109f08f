#pragma once
// The interface between the DEM engine and a breakage model (issue 2/3).
//
// The engine creates a hook only when the scene has a `breakage` block (through
// makeBreakageHook(), declared in breakage/breakage_factory.hpp and implemented by the breakage
// module); a scene without one never builds the loading-work arrays and never calls a hook, so it
// pays nothing. One hook belongs to one simulation (one thread); it may keep any state.
//
// Call order per run:
//   initialize(host)                       once, after the initial particles exist
//   each step, after the velocity update:  afterStep(host, step)   (may call host.replace(...))
//   each step, after that:                 afterMotion(host, time)  (also when afterStep is skipped)
//   every stop check (rockfall scenes):    mayStillBreak(i, host) for each particle i
//   at the end:                            writeResult(result, host)
//
// Per-particle breakage state: register extra columns on the particle store in initialize()
// (host.particles().addColumn("strength"), ...). Extra columns are carried through every removal
// and set to their default for new particles; after host.replace() returns, the hook writes the
// fragments' values at the returned indices. Stable ids (particles().id()) are never reused.
// Particle indices change only inside host.replace() (stable compaction, fragments appended):
// the engine's periodic spatial re-sorting is switched off while a hook is installed.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <random>
#include <span>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include <rocksweep/common/scene_facts.hpp>
#include <rocksweep/engine/gravity.hpp>
#include <rocksweep/engine/material.hpp>
#include <rocksweep/engine/particle_store.hpp>

namespace rocksweep::engine {

// What the factory gets besides the scene's `breakage` block.
struct BreakageContext {
  const std::vector<Material>* materials = nullptr;  // the scene's materials (E already scaled)
  const nlohmann::json* scene = nullptr;             // the whole (validated) scene document
  std::mt19937_64* rng = nullptr;                    // the job's generator (seeded from scene seed)
  double gravity_m_s2 = common::defaultGravity_m_s2();
  Gravity gravity{common::defaultGravity_m_s2()};  // with its direction: a slope turns it (gravity.hpp)
  bool has_ground = true;
  double ground_z_m = 0.0;
  int ground_material = 0;
  // Diameter of the initial block (rockfall scene) or of the largest initial breakable particle
  // (free scene): the reference of breakage.d_min_fraction.
  double initial_block_diameter_m = 0.0;
  bool rockfall = false;
  const PairTable* pairs = nullptr;  // the scene's contact coefficients (ground column: ground_material)
};

// What a rockfall stop check knows besides the particles (Simulation::checkStopRules).
struct StopCheck {
  double end_time_s = 0.0;      // the run's time cap: nothing after it counts
  double rest_speed_m_s = 0.0;  // below this a body is not moving toward the ground
};

// Per-step data the engine gives the hook. Spans have one entry per particle (current indices)
// and are valid during the afterStep() call only.
struct BreakageStepData {
  double time_s = 0.0;  // simulated time at the end of this step
  double dt_s = 0.0;
  std::uint64_t step = 0;
  // Loading work of the normal force (elastic + damping) during this step, J: F_n * d(delta),
  // summed over the particle's contacts, counted only while the overlap grows (d(delta) > 0).
  // A pair's work is split by compliance share c_i / (c_i + c_j), c = (1 - nu^2)/E of each
  // particle's material (equal spheres split equally).
  std::span<const double> loading_work_J;
  // A body of a `rigid_tool` material (a drop-weight ball) takes no share: its partner takes all,
  // as in the drop-weight test's definition of the specific energy, where all input energy is the
  // particle's. Against the ground the split follows `ground.loading_work_split`.
  // The largest single-contact share of loading work this step, J, and that contact's point
  // (world position, m). Meaningful where loading_work_J > 0.
  std::span<const double> max_contact_work_J;
  std::span<const Vec3> max_contact_point_m;
  // The engine stops keeping loading-work books from now on (nothing could break): every open
  // loading episode is over.
  bool episodes_end = false;
};

// What BreakageHost::unloadContacts() did to one particle's contacts (docs/MODEL.md §6).
// A sphere a crushed particle pressed into its other contacts (contact/chain_relaxation.hpp), by
// stable id, and the unit direction of that push (from the crushed particle to it).
struct CrushedPartner {
  std::uint64_t id = 0;
  Vec3 push = Vec3::Zero();
};
// What the crushed particles' partners gave back as their chains unloaded.
struct ChainRelaxation {
  double released_J = 0.0;  // elastic energy of their contacts less the potential they gained
  std::size_t partners = 0;
  double max_shift_m = 0.0;
};

struct ContactUnloading {
  double elastic_normal_J = 0.0;                 // normal spring energy of those contacts before
  double elastic_tangential_J = 0.0;             // tangential spring energy (dropped with the contacts)
  double kinetic_gain_J = 0.0;                   // kinetic energy the impulses gave the particle and partners
  double damping_J = 0.0;                        // virtual damping during the unloading (booked as damping)
  double withheld_J = 0.0;                       // energy kept back from the return (requested, if available)
  std::size_t contacts = 0;                      // contacts unloaded (ground included)
  std::size_t backed_partners = 0;               // partners held by their other contacts (no impulse)
  bool pinned = false;                           // squeezed: crushed, no impulse to anyone (docs/MODEL.md §6)
  bool driven = false;                           // crushed because the replay drove more energy into it than its contacts held
  double crushing_J = 0.0;                       // normal spring energy spent crushing a squeezed particle
  std::vector<CrushedPartner> crushed_partners;  // pinned: the backed sphere partners it pressed
};

// One breakage event: the particle at `parent` is removed and `fragments` are appended.
struct Replacement {
  std::size_t parent = 0;
  std::vector<ParticleInit> fragments;
  // Fragments that overlap each other at insertion, or overlap a body the parent was passing
  // through, exert no contact force on each other until that pair first separates (sphere proxies
  // of cells that tile the parent must overlap; shrinking them instead makes them denser than
  // rock). Such pairs store no elastic energy and are not counted as contacts.
  bool siblings_pass_through = false;
  // The parent was crushed: these partners relax as its chain unloads, once the fragments are
  // placed (contact/chain_relaxation.hpp).
  std::vector<CrushedPartner> crushed_partners;
};

// The engine side the hook talks to (implemented by SimulationHost, engine/src/breakage/simulation_host.hpp).
class BreakageHost {
 public:
  virtual ~BreakageHost() = default;

  virtual ParticleStore& particles() = 0;
  virtual const ParticleStore& particles() const = 0;
  virtual const std::vector<Material>& materials() const = 0;

  // Applies all replacements at once (parents are current indices, distinct). The parents'
  // contact histories are dropped, fragments start without history, the neighbour list is rebuilt,
  // the time step is recomputed (fragments may be smaller) and the forces are re-evaluated for the
  // new configuration. Returns, for each replacement in order, the new indices of its fragments.
  // Indices of all other particles may change (stable compaction): re-read spans afterwards.
  // Crushed parents' partners (Replacement::crushed_partners) relax once the fragments are placed
  // and before the forces are evaluated; lastChainRelaxation() says what they released.
  virtual std::vector<std::vector<std::size_t>> replace(std::span<const Replacement> replacements) = 0;
  virtual ChainRelaxation lastChainRelaxation() const { return {}; }

  // Kinetic energy (translational + rotational), J, of the particles at `indices`.
  virtual double kineticEnergy_J(std::span<const std::size_t> indices) const = 0;
  // Elastic energy, J, stored in every contact (pair or ground) that involves at least one of the
  // particles at `indices` (each contact counted once; normal Hertz + tangential spring).
  virtual double elasticEnergy_J(std::span<const std::size_t> indices) const = 0;
  // Indices of the particles currently in contact with particle i (overlap > 0).
  virtual std::vector<std::size_t> contactPartners(std::size_t i) const = 0;
  // Ascending indices of the particles i currently passes through (Replacement::siblings_pass_through).
  virtual std::vector<std::size_t> passThroughPartners(std::size_t i) const = 0;
  // True if particle i currently touches the ground.
  virtual bool touchesGround(std::size_t i) const = 0;
  // 1 for every particle that touches anything now (the ground, or a body with overlap > 0;
  // pass-through pairs do not count), in one pass over the contacts.
  virtual std::vector<std::uint8_t> touchingMask() const = 0;

  // Books energy consumed by breakage into the ledger (J, >= 0 for consumption).
  virtual void addBreakageEnergy(double joules) = 0;

  // Virtual unloading (after LIGGGHTS-PFM's "virtual contact force calculation", docs/MODEL.md §6):
  // from the present overlaps, particle i and its contact partners (ground and pairs, pass-through
  // pairs excepted) are integrated with the engine's own law; the
  // bodies move together under i's contact forces alone (damping included) until every one of
  // i's contacts has opened; their velocity changes are applied (momentum kept, but for the
  // ground's impulse). `withhold_J` (e.g. the fracture work) is then taken, as far as it goes,
  // from the motion left relative to the ground (if i touched it) or to the bodies' centre of mass.
  // Positions are unchanged; sleeping partners are woken. The virtual damping is booked in the
  // ledger's damping term.
  virtual ContactUnloading unloadContacts(std::size_t i, double withhold_J) = 0;
  // Specific impact energy a particle could still receive, J/kg, is at most its own
  // kinetic + potential energy per unit mass times this share (the ground's loading-work split).
  virtual double groundWorkShare(std::size_t i) const = 0;

  virtual double gravity_m_s2() const = 0;
  virtual double groundZ_m() const = 0;  // +infinity-safe: only meaningful if a ground exists
  virtual double time_s() const = 0;
  // Kinetic + potential + elastic energy of the whole system now, J (the ledger's stored terms).
  virtual double storedEnergy_J() const = 0;
  // A translation that takes polyhedron i out of the ground and the bodies it touches (zero if it
  // touches nothing or is a sphere): its polyhedral fragments move by it and stay tiled.
  virtual Vec3 pushOut_m(std::size_t) const { return Vec3::Zero(); }
  // What polyhedron i touches: (unit direction away from the obstacle, depth) per contact.
  virtual std::vector<std::pair<Vec3, double>> contactLimits(std::size_t) const { return {}; }
};

class BreakageHook {
 public:
  virtual ~BreakageHook() = default;
  // Once, before the first step (initial particles exist; register extra columns here).
  virtual void initialize(BreakageHost& host) = 0;
  // Every step, after the full velocity update. May call host.replace().
  virtual void afterStep(BreakageHost& host, const BreakageStepData& step) = 0;
  // Every step, after afterStep (also while breakage is inactive and afterStep is not called): for
  // what follows the particles' motion (fragment launch). Must not change the dynamics.
  virtual void afterMotion(BreakageHost& /*host*/, double /*time_s*/) {}
  // Rockfall stop rule: false when particle i can no longer break (e.g. its kinetic plus
  // potential specific energy relative to the ground is below its threshold E_min(d), or it is
  // not breakable). The engine stops a rockfall run once this is false for every particle and no
  // particle moves toward the ground.
  virtual bool mayStillBreak(std::size_t i, const BreakageHost& host) const = 0;
  // The rockfall stop rule over all particles: true when no particle can break again before the
  // cap. This default is the per-particle rule above plus "no particle moves toward the ground";
  // the Ab-T10 hook bounds the loading work future contacts can deliver instead
  // (breakage/breakage_bound.hpp, docs/MODEL.md §8).
  virtual bool noFurtherBreakage(const BreakageHost& host, const StopCheck& check) const {
    const ParticleStore& s = host.particles();
    for (std::size_t i = 0; i < s.size(); ++i)
      if (s.velocity()[i].z() < -check.rest_speed_m_s) return false;
    for (std::size_t i = 0; i < s.size(); ++i)
      if (mayStillBreak(i, host)) return false;
    return true;
  }
  // Whether any particle could still break if it received all of `available_J` (the system's
  // kinetic + potential energy above the ground + elastic energy) in one loading episode, or has
  // a break pending. False lets the engine skip all breakage bookkeeping until it is true again.
  virtual bool anyCanBreak(double available_J, const BreakageHost& host) const = 0;
  // Adds the model's keys to the result document (e.g. "fragments", "psd", "breakage_events").
  virtual void writeResult(nlohmann::json& result, const BreakageHost& host) const = 0;
};

}  // namespace rocksweep::engine
