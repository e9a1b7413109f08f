#pragma once
// Spatial sorting for cache locality: an order of the particles along the cells of a coarse grid
// (z, y, x), so that neighbours sit close in memory. The caller permutes the store and the
// neighbour list with it.
#include <cstdint>
#include <span>
#include <vector>

#include <rocksweep/engine/particle_store.hpp>

namespace rocksweep::engine {

class SpatialSort {
 public:
  // Computes the order for these positions and radii (n >= 1); cells are at least 2 r_max + skin.
  void sort(std::span<const Vec3> x, std::span<const double> r, double skin_m);
  std::span<const std::uint32_t> order() const { return order_; }      // new index k holds old order[k]
  std::span<const std::uint32_t> inverse() const { return inverse_; }  // inverse[old] = new

 private:
  std::vector<std::uint32_t> order_, inverse_, key_, count_;  // scratch reused across sorts
};

}  // namespace rocksweep::engine
