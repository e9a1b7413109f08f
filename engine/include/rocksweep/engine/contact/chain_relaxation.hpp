#pragma once
// The force chain a crushed particle ends unloads with it (docs/MODEL.md §6, "Crushing"): a
// function over explicit state, called by Simulation::replace once the fragments are placed.
#include <cstddef>
#include <cstdint>
#include <span>

#include <rocksweep/engine/breakage_hook.hpp>
#include <rocksweep/engine/contact/contact_setup.hpp>
#include <rocksweep/engine/engine_columns.hpp>
#include <rocksweep/engine/neighbor_list.hpp>
#include <rocksweep/engine/particle_store.hpp>

namespace rocksweep::engine {

// Each partner (a sphere the crushed particle pressed into its other contacts) moves back along
// -push, quasi-statically, to where the elastic forces of its contacts and its weight balance
// along push; its velocity is kept. Crushing is slow against a contact's time, so the spring
// energy the crushed particle's load had put into the partner's other contacts goes into the
// crushing instead of throwing the partner out. A partner that nothing holds back (no balance
// within its radius) or that touches a polyhedron is left as it is. Contacts with particles at
// index >= first_new (the fragments just placed) take part in the balance, but their energy is not
// in released_J: the caller books fresh overlaps itself.
ChainRelaxation relaxCrushedPartners(std::span<const CrushedPartner> partners, ParticleStore& store, const NeighborList& nl,
                                     const EngineColumns& cols, const ContactSetup& setup, std::size_t first_new);

}  // namespace rocksweep::engine
