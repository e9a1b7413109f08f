// Pass-through pairs (contact/pass_through.hpp).
#include <rocksweep/engine/contact/pass_through.hpp>

#include <unordered_map>

namespace rocksweep::engine {

std::vector<std::vector<std::uint64_t>> passedThroughIds(const ParticleStore& store, const NeighborList& nl,
                                                         std::span<const Replacement> replacements) {
  // One scan of the list for all replacements.
  std::vector<std::vector<std::uint64_t>> through(replacements.size());

  std::vector<std::int64_t> slot(store.size(), -1);  // particle -> its replacement, if a parent
  for (std::size_t k = 0; k < replacements.size(); ++k)
    if (replacements[k].siblings_pass_through) slot[replacements[k].parent] = static_cast<std::int64_t>(k);
  const auto off = nl.offsets();
  const auto part = nl.partners();
  const auto act = nl.active();
  const auto ids = store.id();
  for (std::size_t a = 0; a + 1 < off.size(); ++a) {
    for (std::uint32_t e = off[a]; e < off[a + 1]; ++e) {
      if (act[e] != NeighborList::kPassThrough) continue;
      const std::size_t b = part[e];
      if (slot[a] >= 0) through[static_cast<std::size_t>(slot[a])].push_back(ids[b]);
      if (slot[b] >= 0) through[static_cast<std::size_t>(slot[b])].push_back(ids[a]);
    }
  }
  return through;
}

void markPassThrough(const ParticleStore& store, NeighborList& nl, std::span<const Replacement> replacements,
                     const std::vector<std::vector<std::size_t>>& fragments,
                     const std::vector<std::vector<std::uint64_t>>& through_ids) {
  const auto x = store.position();
  const auto r = store.radius();
  const auto ids = store.id();
  const auto overlapping = [&](std::size_t a, std::size_t b) {
    const double rs = r[a] + r[b];
    return (x[a] - x[b]).squaredNorm() < rs * rs;
  };
  std::unordered_map<std::uint64_t, std::size_t> index_of;  // stable id -> index, built on demand
  const auto mark = [&](std::size_t a, std::size_t b) {
    const std::int64_t e = nl.find(a, b);
    if (e >= 0 && nl.active()[static_cast<std::size_t>(e)] != NeighborList::kShapePair && overlapping(a, b))
      nl.active()[static_cast<std::size_t>(e)] = NeighborList::kPassThrough;
  };
  for (std::size_t k = 0; k < replacements.size(); ++k) {
    if (!replacements[k].siblings_pass_through) continue;
    const auto& frag = fragments[k];
    for (std::size_t a = 0; a < frag.size(); ++a)
      for (std::size_t b = a + 1; b < frag.size(); ++b) mark(frag[a], frag[b]);
    if (through_ids[k].empty()) continue;
    if (index_of.empty())
      for (std::size_t j = 0; j < ids.size(); ++j) index_of.emplace(ids[j], j);
    for (std::uint64_t id : through_ids[k]) {
      const auto it = index_of.find(id);
      if (it == index_of.end()) continue;  // that body broke in this same step
      for (std::size_t a : frag) mark(a, it->second);
    }
  }
}

}  // namespace rocksweep::engine
