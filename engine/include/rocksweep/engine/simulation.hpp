#pragma once
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <random>
#include <span>
#include <string>
#include <vector>

#include <rocksweep/engine/breakage_hook.hpp>
#include <rocksweep/engine/contact/contact_queries.hpp>
#include <rocksweep/engine/contact/contact_setup.hpp>
#include <rocksweep/engine/contact/polyhedral_contacts.hpp>
#include <rocksweep/engine/engine_columns.hpp>
#include <rocksweep/engine/integrate/sleeping.hpp>
#include <rocksweep/engine/integrate/spatial_sort.hpp>
#include <rocksweep/engine/integrate/time_step.hpp>
#include <rocksweep/engine/energy_ledger.hpp>
#include <rocksweep/engine/neighbor_list.hpp>
#include <rocksweep/engine/particle_store.hpp>
#include <rocksweep/engine/scene_config.hpp>
#include <rocksweep/engine/shape/narrow_phase.hpp>
#include <rocksweep/engine/shape_contact.hpp>

namespace rocksweep::engine {

class SnapshotWriter;

// Why a run stopped.
enum class StopReason { kNone, kEndTime, kMaxSteps, kAtRest, kNoFurtherBreakage, kFailed };
const char* toString(StopReason r);

// One DEM simulation of spheres on a ground plane: Hertz-Mindlin (no slip) normal + tangential
// with history and Coulomb cap, restitution-calibrated damping, optional rolling resistance,
// gravity, velocity Verlet. Single-threaded; deterministic for a given SceneConfig.
// Convex polyhedra (docs/POLYHEDRA.md §8) are rigid bodies with a full inertia tensor (NO_SQUISH
// rotation), in contact with the ground, each other and spheres through the polyhedral narrow
// phase and PolyhedralHertzLaw; a scene without polyhedra never runs any of that code.
//
// Performance notes: the half neighbour list is rebuilt only when relative displacements may
// exceed the skin (classic skin/2 rule AND the Galilean displacement-box rule); every 20th
// rebuild first re-sorts the particles in space (scenes of >= 1024 particles without a breakage
// hook), so particle indices change then; stable ids do not.
// Energy checks, NaN/overlap checks, time-step updates and stop rules run every 50 steps.
//
// Simulation keeps the step loop, the stop rules, the ledger and replace(); the state lives in
// the store (engine_columns.hpp), the work in the kernels (contact/, integrate/), and a breakage
// hook talks to it through SimulationHost (CONTRIBUTING.md, "Inside the engine").

class SimulationHost;

class Simulation final {
 public:
  explicit Simulation(SceneConfig config);
  ~Simulation();
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  // Installs a breakage hook (before run()/the first step); calls hook->initialize(*this).
  void setBreakageHook(std::unique_ptr<BreakageHook> hook);

  // Runs until a stop rule fires; returns why. Never throws for divergence (status failed).
  StopReason run();
  // Advances one step (for tests). Divergence is recorded, see failed().
  void step();

  bool failed() const { return !failure_.empty(); }
  const std::string& failure() const { return failure_; }
  StopReason stopReason() const { return stop_reason_; }
  // First time the no-further-breakage bound held (-1: never), also when the run went on past it.
  double noFurtherBreakageTime_s() const { return no_further_breakage_time_s_; }

  // Current ledger (stored terms evaluated now).
  EnergyLedger energy() const;
  TimeStepBounds timeStepBounds() const;
  double dt_s() const { return dt_; }
  std::uint64_t steps() const { return steps_; }
  double wallTime_s() const { return wall_time_s_; }
  std::uint64_t neighborBuilds() const { return nl_.builds(); }
  double maxOverlapFraction() const { return max_overlap_fraction_seen_; }
  std::size_t contactCount() const;
  std::size_t sleepingCount() const;
  std::uint64_t sleepingParticleSteps() const { return sleeping_particle_steps_; }
  std::uint64_t wakeUps() const { return wake_ups_; }
  double sleepSpeed_m_s() const { return sleep_speed_; }
  std::uint64_t ballisticJumps() const { return ballistic_jumps_; }
  std::uint64_t groundImpacts() const { return ground_impacts_; }
  double ballisticTime_s() const { return ballistic_time_s_; }
  // Steps in which breakage bookkeeping ran (some particle could still reach its threshold).
  std::uint64_t breakageActiveSteps() const { return breakage_active_steps_; }
  const SceneConfig& config() const { return config_; }
  const NeighborList& neighborList() const { return nl_; }
  bool hasBreakageHook() const { return hook_ != nullptr; }
  const BreakageHook* breakageHook() const { return hook_.get(); }
  std::mt19937_64& rng() { return rng_; }

  ParticleStore& particles() { return store_; }
  const ParticleStore& particles() const { return store_; }
  double time_s() const { return time_; }
  // The engine as the breakage model sees it (breakage/simulation_host.cpp): what a hook gets.
  BreakageHost& host();
  const BreakageHost& host() const;
  // The present contacts, for queries (contact/contact_queries.hpp).
  ContactView contacts() const;

 private:
  static constexpr double kWakeFactor = 4.0;  // a sleeper wakes for a body this many times its sleep speed
  void rebuildNeighbors();
  void spatialSort();
  void updateTimeStep(bool full);
  void computeForces(bool commit);
  template <bool kRolling, bool kBreakage, bool kCommit>
  void sphereForces(ContactTally& tally);
  StepContext stepContext();
  void commitTally(const ContactTally& tally, bool spheres);  // into the ledger and the run's counters
  bool periodicChecks();                                      // true = stop
  bool checkStopRules();
  SleepRule heldRule() const;  // when a slow body counts as held (at rest, sleeping)
  void updateSleep();          // at stop checks: puts calm, unbreakable, touching particles to sleep
  // Free flight (integrate/free_flight.cpp): true if it advanced the particles along their parabolas.
  bool ballisticJump();
  // Frames at the snapshot times within the next tau_s of free flight, at the exact flight pose,
  // leaving the state alone: writing snapshots never changes a run (docs/MODEL.md §10).
  void writeFlightSnapshots(double tau_s);
  void advanceSnapshotTime();  // to the next time of the grid start + k every_s
  // At checks: whether any particle may still break; if none, the force kernel keeps no
  // loading-work books and the hook is not called (nothing it could do would matter).
  void updateBreakageActivity();
  void closeLoadingEpisodes();  // tells the hook that every loading episode is over
  void clearLoadingBooks();
  double elasticEnergyAll() const;
  std::uint8_t* asleepFlags();  // null when sleeping is off
  const Vec3* rollingTorque();  // null without rolling resistance
  double kineticOf(std::size_t i) const;
  void fail(std::string reason);
  friend class SimulationHost;
  // The particle-set change a breakage event asks for (BreakageHost::replace).
  std::vector<std::vector<std::size_t>> replace(std::span<const Replacement> replacements);
  double kineticEnergy_J(std::span<const std::size_t> indices) const;

  SceneConfig config_;
  ContactSetup contact_setup_;  // the law table and ground the kernels read (from config_)
  ParticleStore store_;
  NeighborList nl_;
  EngineColumns cols_;                         // every per-particle value beyond the built-in columns (engine_columns.hpp)
  double sleep_speed_ = 0.0;                   // NumericsConfig::sleep_speed_m_s; 0: sleeping off
  std::uint64_t sleeping_particle_steps_ = 0;  // particle-steps not integrated (the saving)
  std::uint64_t wake_ups_ = 0;
  std::size_t awake_contacts_ = 0;    // contacts involving an awake particle at the last step
  std::uint64_t ground_impacts_ = 0;  // ground contacts begun (a bounce or a landing each)
  std::uint64_t ballistic_jumps_ = 0, next_jump_step_ = 0;
  double ballistic_time_s_ = 0.0;
  bool breakage_active_ = false;
  std::uint64_t breakage_active_steps_ = 0;
  SpatialSort sorter_;
  // Polyhedra: all empty in a sphere-only scene (only polyhedra break into polyhedra, so a scene
  // without any at the start never has one).
  bool shapes_ = false;
  std::optional<PolyhedralContacts> poly_;  // polyhedra only
  std::unique_ptr<BreakageHook> hook_;
  std::unique_ptr<SimulationHost> host_;
  std::unique_ptr<SnapshotWriter> snapshots_;
  std::mt19937_64 rng_;

  ChainRelaxation last_chain_;  // what the last replace()'s crushed chains released
  double skin_ = 0.0;
  double dt_ = 0.0;
  bool fixed_dt_ = false;
  double dt_speed_ref_ = 0.0;  // speed used for the current Hertz bound
  LocalTimeStep local_dt_;     // the step of a scene with polyhedra (integrate/time_step.hpp)
  double time_ = 0.0;
  std::uint64_t steps_ = 0;
  double end_time_ = 0.0;
  std::uint64_t max_steps_ = 0;
  double next_snapshot_time_ = 0.0;
  double snapshot_start_s_ = 0.0;
  std::uint64_t snapshot_grid_ = 0;  // k of next_snapshot_time_

  double initial_energy_ = 0.0;
  double damping_J_ = 0.0, friction_J_ = 0.0, breakage_J_ = 0.0;
  double integration_J_ = 0.0;  // EnergyLedger::integration_J: the normal springs' share
  // Velocity Verlet's half-step kinetic excess (integrate/verlet.hpp): at the start, and the jumps
  // the ledger books (events, a new dt, bodies falling asleep). in_replace_: replace() books its own.
  double excess_initial_J_ = 0.0, excess_jumps_J_ = 0.0;
  bool in_replace_ = false;
  double kineticExcess_J() const;
  double max_overlap_fraction_seen_ = 0.0;
  bool overlap_exceeded_ = false;
  std::array<std::int64_t, 2> overlap_pair_{-1, -1};  // indices of the first pair past the limit
  std::string failure_;
  StopReason stop_reason_ = StopReason::kNone;
  double no_further_breakage_time_s_ = -1.0;  // first stop check at which nothing could break
  double wall_time_s_ = 0.0;
};

}  // namespace rocksweep::engine
