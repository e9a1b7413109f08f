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
// What velocity Verlet's kinetic energy at a full step holds beyond the trapezoid work of the
// forces that made it, J: sum over the bodies it kicks of |F|^2 dt^2 / (8 m) (and |tau|^2 dt^2 /
// (8 I) for a sphere's spin). Over steps of one dt and one body set it changes by exactly what the
// kinetic energy gains over the trapezoid work (docs/MODEL.md §10), so the ledger books its jumps:
// a breakage event removing a body under load, a new dt, a body falling asleep. The rolling torque
// (or null) is booked kick by kick, exactly: only the rest of the torque, dotted with all of it, counts.
double halfStepKineticExcess_J(const ParticleStore& store, const std::uint8_t* asleep, const Vec3* rolling_torque, double dt_s);
// Polyhedra: L += half_dt tau, then (rotate_dt > 0) the free rotation over rotate_dt (NO_SQUISH),
// and omega from the new pose.
void kickPolyhedra(ParticleStore& store, std::span<const std::uint32_t> polyhedra, const std::uint8_t* asleep, double half_dt_s,
                   double rotate_dt_s);

}  // namespace rocksweep::engine
