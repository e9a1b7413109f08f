#pragma once
// Velocity Verlet for spheres and NO_SQUISH for polyhedra (docs/MODEL.md §2, docs/POLYHEDRA.md
// §2), as functions over the store: the step loop calls kickAndDrift, evaluates the forces, then
// kick. Sleepers (asleep[i] = 1) are not integrated.
#include <cstdint>
#include <span>

#include <rocksweep/engine/particle_store.hpp>

namespace rocksweep::engine {

// What the first half of a step found.
struct DriftSummary {
  double max_displacement2_m2 = 0.0;                                    // largest |x - x_at_build|^2
  Vec3 displacement_lo = Vec3::Zero(), displacement_hi = Vec3::Zero();  // the displacement box
  std::uint64_t sleeping_particle_steps = 0;
};

// v += dt/2 F/m, omega += dt/2 tau/I (spheres' omega; polyhedra: kickPolyhedra), x += dt v, and the
// displacements since the last neighbour build. `rolling_torque` (or null) is the rolling
// resistance's part of the torque: its work in this kick is subtracted from `friction_J`.
DriftSummary kickAndDrift(ParticleStore& store, std::span<const Vec3> x_at_build, const std::uint8_t* asleep,
                          const Vec3* rolling_torque, double dt_s, double& friction_J);
// The second half kick: v += dt/2 F/m, omega += dt/2 tau/I.
void kick(ParticleStore& store, const std::uint8_t* asleep, const Vec3* rolling_torque, double dt_s, double& friction_J);
// Polyhedra: L += half_dt tau, then (rotate_dt > 0) the free rotation over rotate_dt (NO_SQUISH),
// and omega from the new pose.
void kickPolyhedra(ParticleStore& store, std::span<const std::uint32_t> polyhedra, const std::uint8_t* asleep, double half_dt_s,
                   double rotate_dt_s);

}  // namespace rocksweep::engine
