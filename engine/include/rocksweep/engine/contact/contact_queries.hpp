#pragma once
// Questions about the present contacts (who touches whom, the energy they store), answered from
// the store, the neighbour list and the polyhedral contacts without changing anything. The
// breakage host, the ledger and the sleep and stop rules ask them.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include <rocksweep/engine/contact/contact_setup.hpp>
#include <rocksweep/engine/contact/polyhedral_contacts.hpp>
#include <rocksweep/engine/engine_columns.hpp>
#include <rocksweep/engine/neighbor_list.hpp>
#include <rocksweep/engine/particle_store.hpp>

namespace rocksweep::engine {

// The contact state one query reads (polyhedra: null in a scene without them).
struct ContactView {
  const ParticleStore& store;
  const NeighborList& nl;
  const EngineColumns& cols;
  const ContactSetup& setup;
  const PolyhedralContacts* polyhedra = nullptr;
};

// Normal + tangential spring energy, J, of every contact (pair or ground) with at least one of
// the particles at `indices`, each counted once.
double elasticEnergy_J(const ContactView& c, std::span<const std::size_t> indices);
// Per particle, the normal elastic energy, J, of its contacts (a pair's to both bodies): the
// impact under way in each, for the time step of scenes with polyhedra (integrate/time_step.hpp).
std::vector<double> normalEnergyPerParticle_J(const ContactView& c);
// Indices of the particles touching i (overlap > 0; pass-through pairs do not count), ascending.
std::vector<std::size_t> contactPartners(const ContactView& c, std::size_t i);
// Ascending indices of the particles i passes through.
std::vector<std::size_t> passThroughPartners(const ContactView& c, std::size_t i);
bool touchesGround(const ContactView& c, std::size_t i);
// 1 for every particle that touches anything now, in one pass over the contacts.
std::vector<std::uint8_t> touchingMask(const ContactView& c);
// Contacts now: pairs with overlap (pass-through excepted) and ground contacts.
std::size_t contactCount(const ContactView& c);

}  // namespace rocksweep::engine
