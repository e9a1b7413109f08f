#pragma once
// The rockfall stop rule's bound (docs/MODEL.md §8, "What the stop rule bounds"): an upper bound on
// the specific loading work every future contact can deliver to each particle before the time cap,
// from the approach energies of the pairs that can still meet and the normal energy against the
// ground. A run may stop once no particle's bound reaches its threshold E_min(d).
#include <cstddef>
#include <span>

#include <rocksweep/engine/breakage_hook.hpp>

namespace rocksweep::engine::breakage {

// What the bound needs of one particle besides its motion (the hook's breakage state).
struct BreakState {
  double e_min_J_kg = 0.0;   // threshold E_min(d); +infinity where it cannot break (not breakable, resolution limit)
  double e_open_J_kg = 0.0;  // specific loading work of its open loading episode so far
  bool pending = false;      // doomed: it breaks at the end of its episode whatever comes
};

// The scene's facts the bound uses.
struct BoundScene {
  const PairTable* pairs = nullptr;
  int ground_material = 0;
  double gravity_m_s2 = 0.0;
  double ground_z_m = 0.0;
};

// Why a stop check did not hold: the first particle found that may still break, and what keeps it.
enum class StopBlocker {
  kNone,         // the rule held
  kPending,      // a doomed particle has not broken yet
  kOwnEnergy,    // a particle that may meet another has kinetic + potential energy above its E_min
  kPairEnergy,   // its share of its own energy and of the bodies that can meet it reaches E_min
  kGroundBound,  // a particle no other body can reach: its normal energy against the ground reaches E_min
};
const char* toString(StopBlocker b);

// The rule on flat ground for sphere scenes (the hook keeps the per-particle rule on slopes and for
// polyhedra). `state` has one entry per particle (current indices). `hint`: the particle to test
// first (the caller keeps it between checks); set to the one that blocked. It changes no verdict.
StopBlocker boundFutureBreakage(const BreakageHost& host, std::span<const BreakState> state, const BoundScene& scene,
                                const StopCheck& check, std::size_t& hint);

}  // namespace rocksweep::engine::breakage
