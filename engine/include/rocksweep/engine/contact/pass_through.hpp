#pragma once
// Pass-through pairs (Replacement::siblings_pass_through, docs/MODEL.md §6): fragments of one
// parent, and fragments with the bodies their parent was passing through, that overlap at
// insertion exert no force on each other until the pair first separates.
#include <cstdint>
#include <span>
#include <vector>

#include <rocksweep/engine/breakage_hook.hpp>
#include <rocksweep/engine/neighbor_list.hpp>
#include <rocksweep/engine/particle_store.hpp>

namespace rocksweep::engine {

// For each replacement that asks for pass-through: the stable ids of the bodies its parent passes
// through now (indices change in the removal that follows).
std::vector<std::vector<std::uint64_t>> passedThroughIds(const ParticleStore& store, const NeighborList& nl,
                                                         std::span<const Replacement> replacements);
// After the replacement and a fresh neighbour build: the overlapping pairs of one replacement's
// fragments, and of its fragments with the bodies in through_ids, become NeighborList::kPassThrough.
void markPassThrough(const ParticleStore& store, NeighborList& nl, std::span<const Replacement> replacements,
                     const std::vector<std::vector<std::size_t>>& fragments,
                     const std::vector<std::vector<std::uint64_t>>& through_ids);

}  // namespace rocksweep::engine
