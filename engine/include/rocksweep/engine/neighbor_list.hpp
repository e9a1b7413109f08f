#pragma once
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include <rocksweep/engine/particle_store.hpp>

namespace rocksweep::engine {

// Per-contact state carried from step to step (valid where NeighborList::active() is 1).
// The last step's forces let the ledger book work with the trapezoid rule over each step (second
// order, consistent with velocity Verlet): W = -dt/2 (F(n) + F(n+1)) . v_rel(n+1/2).
struct PairState {
  Vec3 spring_m = Vec3::Zero();         // tangential spring displacement (Mindlin, with history)
  Vec3 damping_force_N = Vec3::Zero();  // normal + tangential damping force on the second particle
  Vec3 spring_force_N = Vec3::Zero();   // tangential spring force (after the Coulomb cap), same
  double spring_energy_J = 0.0;         // 1/2 k_t |spring|^2 at the end of the last step
};

// Verlet half neighbour list in CSR form with per-pair tangential contact history.
//
// Pairs (i, j), i < j (current indices), with |x_i - x_j| < r_i + r_j + skin. Row i holds its
// partners j in ascending order, so history is carried over a rebuild by a sorted merge.
// Search: a multi-level cell grid. Particles are binned by size class (level k holds radii within
// a factor 2), each level has its own grid with cells >= 2 r_max(level) + skin; a particle looks
// for partners in its own level (a half stencil: each pair once) and in every coarser level (27
// cells each), so pairs of any size ratio are found without the cost of a single grid sized for
// the largest particle. The found pairs go into their rows by a two-pass radix sort, so rows come
// out ascending without comparisons.
class NeighborList {
 public:
  // Rebuilds the list for the current positions; history of pairs present before and after is kept.
  void build(std::span<const Vec3> x, std::span<const double> r, double skin_m);

  // Re-indexes after ParticleStore::remove() (map: old -> new, -1 removed). Pairs with a removed
  // particle are dropped. The list is only valid again after the next build().
  void remap(std::span<const std::int64_t> map, std::size_t new_size);

  // Re-indexes after ParticleStore::permute() (inverse[old] = new). Valid again after build().
  void permute(std::span<const std::uint32_t> inverse);

  std::size_t rows() const { return offsets_.empty() ? 0 : offsets_.size() - 1; }
  std::size_t pairs() const { return partners_.size(); }
  std::span<const std::uint32_t> offsets() const { return offsets_; }
  std::span<const std::uint32_t> partners() const { return partners_; }
  std::span<PairState> history() { return history_; }
  std::span<const PairState> history() const { return history_; }
  // 1 where the pair has contact state (in contact at the last step). history()[e] is only
  // meaningful where active()[e] is 1: the force loop skips the state of the many non-touching
  // pairs with a one-byte read, and rebuilds never clear inactive entries.
  // kPassThrough: the pair overlaps since one of them was inserted and exerts no force until it
  // first separates (fragments of one parent, BreakageHost::replace). Rebuilds keep the state.
  std::span<std::uint8_t> active() { return active_; }
  std::span<const std::uint8_t> active() const { return active_; }
  std::uint64_t builds() const { return builds_; }
  static constexpr std::uint8_t kPassThrough = 2;
  // kShapePair: a pair with a polyhedron in it; its contact state lives with the Simulation's
  // polyhedral contacts (docs/POLYHEDRA.md §8) and the sphere code skips it.
  static constexpr std::uint8_t kShapePair = 3;
  // Scratch of the committing sphere pair pass (sphere_pair_pass.cpp): a block's listed entries
  // and their rows, and whether few entries were listed last time. Kept here so that it is
  // allocated once per simulation.
  struct ForceScratch {
    std::vector<std::uint32_t> entries, rows;
    bool sparse = false;
    void resize(std::size_t n) {
      entries.resize(n);
      rows.resize(n);
    }
  };
  ForceScratch& forceScratch() { return force_scratch_; }
  // Entry of pair (i, j) (either order), or -1 if the pair is not in the list.
  std::int64_t find(std::size_t i, std::size_t j) const;

 private:
  std::vector<std::uint32_t> offsets_;   // rows + 1
  std::vector<std::uint32_t> partners_;  // ascending within a row
  std::vector<PairState> history_;
  std::vector<std::uint8_t> active_;
  std::uint64_t builds_ = 0;
  ForceScratch force_scratch_;

  // Scratch reused across builds (no allocation once warmed up).
  std::vector<std::uint32_t> pair_i_, pair_j_, tmp_i_, tmp_j_, count_;  // pair_i_/j_: found pairs (size = capacity)
  std::vector<std::uint32_t> cell_start_, cell_of_;
  // Position, radius and index of particles, one array each: the search reads them in step.
  struct Columns {
    std::vector<double> x, y, z, r;
    std::vector<std::uint32_t> item;
    void resize(std::size_t n) {
      x.resize(n);
      y.resize(n);
      z.resize(n);
      r.resize(n);
      item.resize(n);
    }
    void set(std::size_t k, const Vec3& p, double radius, std::uint32_t index) {
      x[k] = p[0];
      y[k] = p[1];
      z[k] = p[2];
      r[k] = radius;
      item[k] = index;
    }
    void copy(std::size_t k, const Columns& from, std::size_t q) {
      x[k] = from.x[q];
      y[k] = from.y[q];
      z[k] = from.z[q];
      r[k] = from.r[q];
      item[k] = from.item[q];
    }
  };
  Columns sorted_;  // in cell order
  Columns near_;    // one cell's half stencil
  std::vector<int> level_of_;
  std::vector<std::uint32_t> new_offsets_, new_partners_;
  std::vector<PairState> new_history_;
  std::vector<std::uint8_t> new_active_;
};

}  // namespace rocksweep::engine
