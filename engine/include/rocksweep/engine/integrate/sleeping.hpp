#pragma once
// Sleeping (docs/MODEL.md §9): at the stop checks, particles that are calm twice in a row (slow,
// touching something, held in balance, unable to break) are frozen; the integrator and the
// kernels then skip them until a fast body wakes them.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>

#include <rocksweep/engine/engine_columns.hpp>
#include <rocksweep/engine/particle_store.hpp>

namespace rocksweep::engine {

struct SleepRule {
  double sleep_speed_m_s = 0.0;  // |v| + |omega| r below this is slow
  double held_fraction = 0.5;    // a net force under this fraction of the weight is held
  double gravity_m_s2 = 0.0;
  // The force under which a body of this mass counts as held, N.
  double heldForce_N(double mass_kg) const { return held_fraction * mass_kg * gravity_m_s2; }
};

// `touching`: 1 for particles touching anything (contact_queries.hpp). The kinetic energy left in
// a particle put to sleep is added to `damping_J` (the ledger stays closed).
void updateSleep(ParticleStore& store, const EngineColumns& cols, std::span<const std::uint8_t> touching, const SleepRule& rule,
                 const std::function<bool(std::size_t)>& may_break, double& damping_J);

}  // namespace rocksweep::engine
