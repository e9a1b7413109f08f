#pragma once
// The sphere contact kernels (docs/MODEL.md §1): functions over explicit state, called in this
// order by the step loop: startForces, spherePairForces, sphereGroundForces (a scene without a
// ground skips the last). kCommit: the step's real evaluation (histories advance, work is booked
// in the tally, loading work and wake-ups happen); without it, forces of a new configuration for
// the next half kick only. kRolling: rolling resistance (its torque also in cols.rolling_torque);
// kBreakage: loading-work books (cols.loading_work, max_contact_work, max_contact_point).
// Pairs with a polyhedron (NeighborList::kShapePair) and pass-through pairs are skipped here.
#include <rocksweep/engine/contact/contact_setup.hpp>
#include <rocksweep/engine/engine_columns.hpp>
#include <rocksweep/engine/neighbor_list.hpp>
#include <rocksweep/engine/particle_store.hpp>

namespace rocksweep::engine {

// Gravity on every body and no torque; clears the rolling torques and (committing with
// breakage) the loading-work books.
template <bool kRolling, bool kBreakage, bool kCommit>
void startForces(ParticleStore& store, const EngineColumns& cols, const ContactSetup& setup);

template <bool kRolling, bool kBreakage, bool kCommit>
void spherePairForces(ParticleStore& store, NeighborList& nl, const EngineColumns& cols, const ContactSetup& setup,
                      const StepContext& step, ContactTally& tally);

// The committing evaluation takes the pairs that touch a block at a time and computes their
// response several at once (sphere_pair_lanes.hpp); this is the same evaluation one pair at a
// time, in the law's scalar form. The non-committing evaluation uses it, and
// tests/engine/test_sphere_pair_lanes.cpp holds spherePairForces to it bit for bit.
template <bool kRolling, bool kBreakage, bool kCommit>
void spherePairForcesOneByOne(ParticleStore& store, NeighborList& nl, const EngineColumns& cols, const ContactSetup& setup,
                              const StepContext& step, ContactTally& tally);

// Spheres on the plane z = setup.ground_z_m (polyhedra: PolyhedralContacts).
template <bool kRolling, bool kBreakage, bool kCommit>
void sphereGroundForces(ParticleStore& store, const EngineColumns& cols, const ContactSetup& setup, const StepContext& step,
                        ContactTally& tally);

}  // namespace rocksweep::engine
