#pragma once
// Virtual unloading of a breaking particle's contacts (after LIGGGHTS-PFM's "virtual contact
// force calculation", docs/MODEL.md §6; BreakageHost::unloadContacts says what it does): a
// function over explicit state. It changes the velocities of particle i and its partners (and
// wakes the partners); the caller books ContactUnloading::damping_J in the ledger.
#include <cstddef>

#include <rocksweep/engine/breakage_hook.hpp>
#include <rocksweep/engine/contact/contact_setup.hpp>
#include <rocksweep/engine/contact/polyhedral_contacts.hpp>
#include <rocksweep/engine/engine_columns.hpp>
#include <rocksweep/engine/neighbor_list.hpp>
#include <rocksweep/engine/particle_store.hpp>

namespace rocksweep::engine {

// `polyhedra`: the scene's polyhedral contacts, or null in a scene without polyhedra. The store's
// forces must be the last committed evaluation's: isBacked reads them.
ContactUnloading unloadContacts(std::size_t i, double withhold_J, ParticleStore& store, const NeighborList& nl,
                                const EngineColumns& cols, const ContactSetup& setup, const PolyhedralContacts* polyhedra);

// Whether partner j, pushed along n_ij with fn_ij by a breaking particle, is held by its other
// contacts (its net force without that push and its weight points back at the particle with at
// least half the push): it then takes no impulse.
bool isBacked(const ParticleStore& store, const Gravity& gravity, std::size_t j, const Vec3& n_ij, double fn_ij);

}  // namespace rocksweep::engine
