// The committing sphere pair pass (several contacts at once in lanes, sphere_pair_lanes.hpp)
// against the one-pair-at-a-time loop it stands for (spherePairForcesOneByOne), bit for bit: the
// forces, torques, contact states and flags, sleepers' flags, the tally, the loading-work books
// and the rolling torques. Dense random clouds hold every kind of entry: touching pairs with and
// without history, sliding, at and under the friction cap, pairs whose contact just ended,
// pass-through pairs, pairs flagged polyhedral, sleepers, and rows with no touching pair.
#include <rocksweep/engine/contact/contact_setup.hpp>
#include <rocksweep/engine/contact/sphere_kernels.hpp>
#include <rocksweep/engine/engine_columns.hpp>
#include <rocksweep/engine/material.hpp>

#include <gtest/gtest.h>

#include "support/kernel_rig.hpp"

#include <bit>
#include <cstdint>
#include <numbers>
#include <random>
#include <span>
#include <string>
#include <vector>

using namespace rocksweep::engine;

namespace {

struct Options {
  bool sleeping = false;
  std::size_t particles = 500;
  double box_m = 0.62;  // 500 spheres of mean radius 0.04 m: about 0.5 solid fraction
};

// Everything the kernels read, built from a seed: two Clouds of one seed are identical.
template <bool kRolling, bool kBreakage>
struct Cloud : rocksweep::testing::KernelRig {
  Cloud(unsigned seed, const Options& o) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int k = 0; k < 2; ++k) {
      Material m;
      m.name = k == 0 ? "granite" : "limestone";
      m.youngs_modulus_Pa = m.unscaled_youngs_modulus_Pa = k == 0 ? 5e7 : 2e7;
      m.poisson_ratio = k == 0 ? 0.25 : 0.3;
      m.density_kg_m3 = k == 0 ? 2700.0 : 2400.0;
      materials.push_back(m);
    }
    pairTable([&](std::size_t a, std::size_t b) {
      const double ab = static_cast<double>(a + b), a_b = static_cast<double>(a * b), aa = static_cast<double>(a);
      return makePairCoefficients(materials[a], materials[b], 0.3 + 0.2 * ab, 0.4 + 0.1 * a_b, kRolling ? 0.05 + 0.05 * aa : 0.0);
    });
    for (std::size_t i = 0; i < o.particles; ++i) {
      ParticleInit p;
      p.radius_m = 0.02 + 0.04 * u(rng);
      p.position_m = Vec3(u(rng), u(rng), u(rng)) * o.box_m;
      p.velocity_m_s = Vec3(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5) * 2.0;
      p.angular_velocity_rad_s = Vec3(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5) * 20.0;
      p.material = u(rng) < 0.5 ? 0 : 1;
      p.mass_kg = materials[static_cast<std::size_t>(p.material)].density_kg_m3 * 4.0 / 3.0 * std::numbers::pi * p.radius_m *
                  p.radius_m * p.radius_m;
      p.breakable = u(rng) < 0.7;
      store.append(p);
    }
    sphereColumns();
    if constexpr (kRolling) cols.rolling_torque = store.addTypedColumn<Vec3>(Vec3::Zero());
    if constexpr (kBreakage) {
      cols.loading_work = store.addTypedColumn<double>(0.0);
      cols.max_contact_work = store.addTypedColumn<double>(0.0);
      cols.max_contact_point = store.addTypedColumn<Vec3>(Vec3::Zero());
    }
    if (o.sleeping) {
      cols.asleep = store.addTypedColumn<std::uint8_t>(0);
      auto zz = store.column(cols.asleep);
      for (auto& z : zz) z = u(rng) < 0.3 ? 1 : 0;
      step.asleep = zz.data();
      step.wake_speed_m_s = 0.6;
    }
    nl.build(store.position(), store.radius(), 0.01);
    // Every kind of entry, with states the kernels have to turn, slide or cap.
    const auto vec = [&](double scale) -> Vec3 { return Vec3(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5) * scale; };
    auto flags = nl.active();
    auto hist = nl.history();
    for (std::size_t e = 0; e < nl.pairs(); ++e) {
      const double kind = u(rng);
      flags[e] = kind < 0.55 ? 1 : kind < 0.62 ? NeighborList::kPassThrough : kind < 0.65 ? NeighborList::kShapePair : 0;
      PairState& h = hist[e];
      const double spring = u(rng);
      h.spring_m = spring < 0.1 ? Vec3::Zero() : vec(spring < 0.5 ? 1e-6 : spring < 0.8 ? 1e-4 : 1e-2);
      h.damping_force_N = vec(10.0);
      h.spring_force_N = vec(10.0);
      h.spring_energy_J = u(rng) * 1e-3;
    }
    step.dt_s = 2e-5;
  }

  template <bool kLanes>
  void evaluate() {
    startForces<kRolling, kBreakage, true>(store, cols, setup);
    if constexpr (kLanes)
      spherePairForces<kRolling, kBreakage, true>(store, nl, cols, setup, step, tally);
    else
      spherePairForcesOneByOne<kRolling, kBreakage, true>(store, nl, cols, setup, step, tally);
  }
};

bool sameBits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }
bool sameBits(const Vec3& a, const Vec3& b) { return sameBits(a.x(), b.x()) && sameBits(a.y(), b.y()) && sameBits(a.z(), b.z()); }
bool sameBits(const PairState& a, const PairState& b) {
  return sameBits(a.spring_m, b.spring_m) && sameBits(a.damping_force_N, b.damping_force_N) &&
         sameBits(a.spring_force_N, b.spring_force_N) && sameBits(a.spring_energy_J, b.spring_energy_J);
}
template <typename T>
std::size_t differing(std::span<const T> a, std::span<const T> b) {
  std::size_t n = 0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    if constexpr (std::is_same_v<T, std::uint8_t>)
      n += a[k] != b[k];
    else
      n += !sameBits(a[k], b[k]);
  }
  return n;
}

template <bool kRolling, bool kBreakage>
void expectSameAsOneByOne(unsigned seed, const Options& o) {
  Cloud<kRolling, kBreakage> ref(seed, o), lanes(seed, o);
  const std::string what = "seed " + std::to_string(seed);
  // The cloud has what the test is for: touching pairs, contacts that end, pass-through pairs.
  std::size_t touching = 0, ending = 0, pass_through = 0;
  for (std::size_t i = 0; i < ref.store.size(); ++i) {
    for (std::uint32_t e = ref.nl.offsets()[i]; e < ref.nl.offsets()[i + 1]; ++e) {
      const std::uint32_t j = ref.nl.partners()[e];
      const double rsum = ref.store.radius()[i] + ref.store.radius()[j];
      const bool t = (ref.store.position()[j] - ref.store.position()[i]).squaredNorm() < rsum * rsum;
      touching += t;
      ending += !t && ref.nl.active()[e] == 1;
      pass_through += ref.nl.active()[e] == NeighborList::kPassThrough;
    }
  }
  ASSERT_GT(touching, 200u) << what;
  ASSERT_GT(ending, 50u) << what;
  ASSERT_GT(pass_through, 20u) << what;
  ref.template evaluate<false>();
  lanes.template evaluate<true>();
  ASSERT_GT(ref.tally.awake_contacts, 100u) << what;
  EXPECT_EQ(differing<Vec3>(ref.store.force(), lanes.store.force()), 0u) << what << ": forces";
  EXPECT_EQ(differing<Vec3>(ref.store.torque(), lanes.store.torque()), 0u) << what << ": torques";
  EXPECT_EQ(differing<PairState>(ref.nl.history(), lanes.nl.history()), 0u) << what << ": contact states";
  EXPECT_EQ(differing<std::uint8_t>(ref.nl.active(), lanes.nl.active()), 0u) << what << ": contact flags";
  EXPECT_TRUE(sameBits(ref.tally.damping_J, lanes.tally.damping_J)) << what;
  EXPECT_TRUE(sameBits(ref.tally.friction_J, lanes.tally.friction_J)) << what;
  EXPECT_TRUE(sameBits(ref.tally.integration_J, lanes.tally.integration_J)) << what;
  EXPECT_TRUE(sameBits(ref.tally.max_overlap_fraction, lanes.tally.max_overlap_fraction)) << what;
  EXPECT_EQ(ref.tally.overlap_i, lanes.tally.overlap_i) << what;
  EXPECT_EQ(ref.tally.overlap_j, lanes.tally.overlap_j) << what;
  EXPECT_EQ(ref.tally.awake_contacts, lanes.tally.awake_contacts) << what;
  EXPECT_EQ(ref.tally.wake_ups, lanes.tally.wake_ups) << what;
  if (o.sleeping) {
    EXPECT_GT(ref.tally.wake_ups, 0u) << what;
    EXPECT_EQ(differing<std::uint8_t>(ref.store.column(ref.cols.asleep), lanes.store.column(lanes.cols.asleep)), 0u) << what;
  }
  if constexpr (kRolling) {
    EXPECT_EQ(differing<Vec3>(ref.store.column(ref.cols.rolling_torque), lanes.store.column(lanes.cols.rolling_torque)), 0u)
        << what;
  }
  if constexpr (kBreakage) {
    EXPECT_EQ(differing<double>(ref.store.column(ref.cols.loading_work), lanes.store.column(lanes.cols.loading_work)), 0u)
        << what;
    EXPECT_EQ(differing<double>(ref.store.column(ref.cols.max_contact_work), lanes.store.column(lanes.cols.max_contact_work)), 0u)
        << what;
    EXPECT_EQ(differing<Vec3>(ref.store.column(ref.cols.max_contact_point), lanes.store.column(lanes.cols.max_contact_point)), 0u)
        << what;
  }
}

TEST(SpherePairLanes, TheCommittingPassIsTheOneByOneLoopBitForBit) {
  for (unsigned seed = 1; seed <= 6; ++seed) expectSameAsOneByOne<false, false>(seed, {});
}

TEST(SpherePairLanes, WithSleepersWakeUpsComeInTheOneByOneOrder) {
  Options o;
  o.sleeping = true;
  for (unsigned seed = 11; seed <= 16; ++seed) expectSameAsOneByOne<false, false>(seed, o);
}

TEST(SpherePairLanes, WithRollingResistanceAndLoadingWorkBooks) {
  Options o;
  o.sleeping = true;
  for (unsigned seed = 21; seed <= 24; ++seed) {
    expectSameAsOneByOne<true, false>(seed, o);
    expectSameAsOneByOne<false, true>(seed, {});
    expectSameAsOneByOne<true, true>(seed, o);
  }
}

// Blocks end at 256 listed entries or 256 rows: a sparse cloud has many rows without a touching
// pair between them, a dense one fills blocks within few rows; odd counts leave short groups.
TEST(SpherePairLanes, SparseAndDenseCloudsAndOddCounts) {
  for (const auto& [n, box] : {std::pair{3000ul, 2.0}, std::pair{1200ul, 0.7}, std::pair{37ul, 0.2}, std::pair{5ul, 0.05}}) {
    Options o;
    o.particles = n;
    o.box_m = box;
    Cloud<false, false> ref(7, o), lanes(7, o);
    ref.evaluate<false>();
    lanes.evaluate<true>();
    EXPECT_GT(ref.tally.awake_contacts, 0u) << n;
    EXPECT_EQ(differing<Vec3>(ref.store.force(), lanes.store.force()), 0u) << n;
    EXPECT_EQ(differing<Vec3>(ref.store.torque(), lanes.store.torque()), 0u) << n;
    EXPECT_EQ(differing<PairState>(ref.nl.history(), lanes.nl.history()), 0u) << n;
    EXPECT_TRUE(sameBits(ref.tally.friction_J, lanes.tally.friction_J)) << n;
    EXPECT_TRUE(sameBits(ref.tally.integration_J, lanes.tally.integration_J)) << n;
  }
}

}  // namespace
