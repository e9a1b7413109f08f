#pragma once
// The explicit state the contact kernels read, built as Simulation's constructor builds it, for
// tests that drive the kernels directly (tests/engine/test_kernels.cpp, test_sphere_pair_lanes.cpp).
#include <rocksweep/engine/contact/contact_setup.hpp>
#include <rocksweep/engine/contact/sphere_kernels.hpp>
#include <rocksweep/engine/engine_columns.hpp>
#include <rocksweep/engine/material.hpp>
#include <rocksweep/engine/neighbor_list.hpp>
#include <rocksweep/engine/particle_store.hpp>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace rocksweep::testing {

struct KernelRig {
  std::vector<engine::Material> materials;
  engine::PairTable pairs;
  engine::ParticleStore store;
  engine::NeighborList nl;
  engine::EngineColumns cols;
  engine::ContactSetup setup;
  engine::StepContext step;
  engine::ContactTally tally;

  KernelRig() = default;
  KernelRig(const KernelRig&) = delete;
  KernelRig& operator=(const KernelRig&) = delete;

  // The pair table of `materials` (coefficients(a, b) makes each pair's) and the setup that
  // reads it, with material 1 as the ground's.
  template <class Coefficients>
  void pairTable(Coefficients coefficients) {
    const std::size_t n = materials.size();
    pairs.n = static_cast<int>(n);
    pairs.table.resize(n * n);
    for (std::size_t a = 0; a < n; ++a)
      for (std::size_t b = 0; b < n; ++b) pairs.at(static_cast<int>(a), static_cast<int>(b)) = coefficients(a, b);
    setup.pairs = &pairs;
    setup.ground_material = 1;
  }
  // The columns every sphere kernel reads (after the particles are in).
  void sphereColumns() {
    cols.x_at_build = store.addTypedColumn<engine::Vec3>(engine::Vec3::Zero());
    cols.ground_history = store.addTypedColumn<engine::PairState>();
    cols.ground_active = store.addTypedColumn<std::uint8_t>(0);
  }
};

}  // namespace rocksweep::testing
