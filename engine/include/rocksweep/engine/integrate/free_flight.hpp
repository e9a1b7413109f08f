#pragma once
// Free flight (docs/MODEL.md §10): while no awake particle touches anything, every awake particle
// follows its exact parabola, so the flight up to just before the first possible contact is one
// jump. These functions bound that flight and make it; the step loop decides when to try.
#include <cstdint>
#include <functional>
#include <span>

#include <rocksweep/engine/contact/contact_setup.hpp>
#include <rocksweep/engine/neighbor_list.hpp>
#include <rocksweep/engine/particle_store.hpp>

namespace rocksweep::engine {

struct FlightBound {
  bool possible = true;  // false: a body reaches below the ground already (no jump)
  bool any_awake = false, any_asleep = false;
  double time_s = 0.0;  // no awake body reaches the ground sooner
};

// Whether a listed pair with a polyhedron (not two sleepers) has overlapping bounding spheres:
// such a pair stays listed after a rebuild and holds pairFlightBound_s at 0.
bool shapePairWithinReach(const ParticleStore& store, const NeighborList& nl, const std::uint8_t* asleep);

// Time until the first awake body could reach the ground, at most limit_s.
FlightBound groundFlightBound(const ParticleStore& store, const ContactSetup& setup, const std::uint8_t* asleep, double limit_s);
// Time until two bodies of a fresh neighbour list could touch, or the list go stale, at most
// limit_s (0: a pair touches already). `worth(t)` stops the search once t is too short to pay.
double pairFlightBound_s(const ParticleStore& store, const NeighborList& nl, const std::uint8_t* asleep, double skin_m,
                         double gravity_m_s2, bool any_asleep, double limit_s, const std::function<bool(double)>& worth);
// Every awake body along its parabola for tau_s (positions and velocities; a sphere keeps its spin).
void advanceFlight(ParticleStore& store, const Gravity& gravity, const std::uint8_t* asleep, double tau_s);
// Torque-free polyhedra turn about their fixed L for tau_s (NO_SQUISH sub-steps).
void rotatePolyhedraFreely(ParticleStore& store, std::span<const std::uint32_t> polyhedra, const std::uint8_t* asleep,
                           double tau_s);
// A polyhedron's lowest vertex (world z), m.
double lowestPoint_m(const ParticleStore& store, std::size_t i);

}  // namespace rocksweep::engine
