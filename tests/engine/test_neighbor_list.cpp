// The multi-level Verlet list must find exactly the brute-force pairs, for any size ratio, in the
// canonical order (rows by i, partners ascending), and carry each pair's state by (i, j): then a
// faster build gives bit-identical simulations.
#include <rocksweep/engine/neighbor_list.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <numbers>
#include <random>

using namespace rocksweep::engine;

namespace {
// The oracle: every pair closer than r_i + r_j + skin, sorted (i < j, lexicographic), O(N^2).
std::vector<std::pair<std::uint32_t, std::uint32_t>> bruteForcePairs(std::span<const Vec3> x, std::span<const double> r,
                                                                     double skin_m) {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> out;
  for (std::size_t i = 0; i < x.size(); ++i) {
    for (std::size_t j = i + 1; j < x.size(); ++j) {
      const double cut = r[i] + r[j] + skin_m;
      if ((x[j] - x[i]).squaredNorm() < cut * cut) out.emplace_back(static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j));
    }
  }
  return out;
}

double u01(std::mt19937_64& g) { return static_cast<double>(g() >> 11) * 0x1.0p-53; }

struct Cloud {
  std::vector<Vec3> x;
  std::vector<double> r;
};

// Log-uniform radii over [r_min, ratio * r_min] in a box sized for a given packing fraction.
Cloud randomCloud(std::size_t n, double ratio, double phi, std::uint64_t seed) {
  std::mt19937_64 g(seed);
  Cloud c;
  double vol = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    c.r.push_back(0.01 * std::pow(ratio, u01(g)));
    vol += 4.0 / 3.0 * 3.14159265 * std::pow(c.r.back(), 3);
  }
  const double side = std::cbrt(vol / phi);
  for (std::size_t i = 0; i < n; ++i) c.x.emplace_back(side * u01(g), side * u01(g), 0.5 * side * u01(g));
  return c;
}

std::vector<std::pair<std::uint32_t, std::uint32_t>> pairsOf(const NeighborList& nl) {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> out;
  for (std::size_t i = 0; i < nl.rows(); ++i) {
    for (std::uint32_t e = nl.offsets()[i]; e < nl.offsets()[i + 1]; ++e) {
      out.emplace_back(static_cast<std::uint32_t>(i), nl.partners()[e]);
    }
  }
  return out;
}
}  // namespace

class NeighborSearch : public ::testing::TestWithParam<std::tuple<double, double>> {};

TEST_P(NeighborSearch, EqualsBruteForce) {
  const auto [ratio, phi] = GetParam();
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    Cloud c = randomCloud(1500, ratio, phi, seed);
    const double skin = 0.1 * 0.01 * ratio;
    NeighborList nl;
    nl.build(c.x, c.r, skin);
    const auto expected = bruteForcePairs(c.x, c.r, skin);
    EXPECT_EQ(pairsOf(nl), expected) << "ratio " << ratio << " seed " << seed;
    EXPECT_GT(expected.size(), 0u);
  }
}

INSTANTIATE_TEST_SUITE_P(SizeRatios, NeighborSearch,
                         ::testing::Combine(::testing::Values(1.0, 3.0, 20.0, 100.0), ::testing::Values(0.05, 0.4)));

TEST(NeighborList, HistorySurvivesRebuildAndRemoval) {
  Cloud c = randomCloud(400, 10.0, 0.3, 7);
  NeighborList nl;
  nl.build(c.x, c.r, 0.01);
  // Tag each pair's history with its partner ids.
  auto tag = [](std::uint32_t i, std::uint32_t j) { return Vec3(i, j, 1.0); };
  for (std::size_t i = 0; i < nl.rows(); ++i)
    for (std::uint32_t e = nl.offsets()[i]; e < nl.offsets()[i + 1]; ++e) {
      nl.history()[e].spring_m = tag(static_cast<std::uint32_t>(i), nl.partners()[e]);
      nl.active()[e] = 1;
    }
  // Move a little and rebuild: pairs present before and after keep their tags; new pairs are zero.
  std::mt19937_64 g(3);
  for (auto& p : c.x) p += 0.003 * Vec3(u01(g) - 0.5, u01(g) - 0.5, u01(g) - 0.5);
  nl.build(c.x, c.r, 0.01);
  std::size_t kept = 0;
  for (std::size_t i = 0; i < nl.rows(); ++i) {
    for (std::uint32_t e = nl.offsets()[i]; e < nl.offsets()[i + 1]; ++e) {
      const Vec3 h = nl.history()[e].spring_m;
      if (nl.active()[e]) {
        EXPECT_EQ(h, tag(static_cast<std::uint32_t>(i), nl.partners()[e]));
        ++kept;
      }
    }
  }
  EXPECT_GT(kept, nl.pairs() / 2);
  // Remove every third particle: surviving pairs keep the tags of their original ids.
  std::vector<std::int64_t> map(c.x.size());
  std::vector<std::uint32_t> old_of;
  std::vector<Vec3> x2;
  std::vector<double> r2;
  for (std::size_t i = 0, k = 0; i < c.x.size(); ++i) {
    if (i % 3 == 0) {
      map[i] = -1;
    } else {
      map[i] = static_cast<std::int64_t>(k++);
      old_of.push_back(static_cast<std::uint32_t>(i));
      x2.push_back(c.x[i]);
      r2.push_back(c.r[i]);
    }
  }
  nl.remap(map, x2.size());
  nl.build(x2, r2, 0.01);
  EXPECT_EQ(pairsOf(nl), bruteForcePairs(x2, r2, 0.01));
  std::size_t kept2 = 0;
  for (std::size_t i = 0; i < nl.rows(); ++i) {
    for (std::uint32_t e = nl.offsets()[i]; e < nl.offsets()[i + 1]; ++e) {
      const Vec3 h = nl.history()[e].spring_m;
      if (nl.active()[e]) {
        EXPECT_EQ(h, tag(old_of[i], old_of[nl.partners()[e]]));
        ++kept2;
      }
    }
  }
  EXPECT_GT(kept2, 0u);
}

TEST(NeighborList, PermuteKeepsPairsAndHistory) {
  Cloud c = randomCloud(600, 30.0, 0.3, 9);
  NeighborList nl;
  nl.build(c.x, c.r, 0.01);
  for (std::size_t i = 0; i < nl.rows(); ++i)
    for (std::uint32_t e = nl.offsets()[i]; e < nl.offsets()[i + 1]; ++e) {
      nl.history()[e].spring_m = Vec3(static_cast<double>(i), nl.partners()[e], 0.0);
      nl.active()[e] = e % 2;
    }
  // Reverse-interleave the particles.
  const std::size_t n = c.x.size();
  std::vector<std::uint32_t> order(n), inverse(n);
  for (std::size_t k = 0; k < n; ++k) order[k] = static_cast<std::uint32_t>((k * 7919) % n);
  for (std::size_t k = 0; k < n; ++k) inverse[order[k]] = static_cast<std::uint32_t>(k);
  Cloud p;
  for (std::size_t k = 0; k < n; ++k) {
    p.x.push_back(c.x[order[k]]);
    p.r.push_back(c.r[order[k]]);
  }
  const std::size_t active_before = std::count(nl.active().begin(), nl.active().end(), 1);
  nl.permute(inverse);
  nl.build(p.x, p.r, 0.01);
  EXPECT_EQ(pairsOf(nl), bruteForcePairs(p.x, p.r, 0.01));
  std::size_t active_after = 0;
  for (std::size_t i = 0; i < nl.rows(); ++i)
    for (std::uint32_t e = nl.offsets()[i]; e < nl.offsets()[i + 1]; ++e) {
      if (!nl.active()[e]) continue;
      ++active_after;
      const Vec3 h = nl.history()[e].spring_m;  // original (i, j) of this pair, either order
      const std::uint32_t a = order[i], b = order[nl.partners()[e]];
      EXPECT_EQ(std::min(a, b), h.x());
      EXPECT_EQ(std::max(a, b), h.y());
    }
  EXPECT_EQ(active_after, active_before);
}

namespace {
using PairKey = std::pair<std::uint32_t, std::uint32_t>;
struct CarriedState {
  std::uint8_t active = 0;
  PairState state;
};

bool sameBits(const PairState& a, const PairState& b) {
  const auto bits = [](const PairState& s) {
    std::array<double, 10> v{s.spring_m.x(),        s.spring_m.y(),        s.spring_m.z(),       s.damping_force_N.x(),
                             s.damping_force_N.y(), s.damping_force_N.z(), s.spring_force_N.x(), s.spring_force_N.y(),
                             s.spring_force_N.z(),  s.spring_energy_J};
    return v;
  };
  const auto va = bits(a), vb = bits(b);
  return std::memcmp(va.data(), vb.data(), sizeof(va)) == 0;
}

// Gives every entry a random state (active 0, 1, kPassThrough or kShapePair, random history) and
// returns what the list holds, by pair.
std::map<PairKey, CarriedState> scramble(NeighborList& nl, std::mt19937_64& g) {
  std::map<PairKey, CarriedState> held;
  const std::array<std::uint8_t, 5> flags{0, 0, 1, NeighborList::kPassThrough, NeighborList::kShapePair};
  for (std::size_t i = 0; i < nl.rows(); ++i) {
    for (std::uint32_t e = nl.offsets()[i]; e < nl.offsets()[i + 1]; ++e) {
      PairState& h = nl.history()[e];
      h.spring_m = Vec3(u01(g), u01(g), u01(g));
      h.damping_force_N = Vec3(u01(g), u01(g), u01(g));
      h.spring_force_N = Vec3(u01(g), u01(g), u01(g));
      h.spring_energy_J = u01(g);
      nl.active()[e] = flags[g() % flags.size()];
      held[{static_cast<std::uint32_t>(i), nl.partners()[e]}] = {nl.active()[e], h};
    }
  }
  return held;
}

// The reference semantics of a rebuild: exactly the brute-force pairs in canonical order; a pair
// that was in the list keeps its flag and, where the flag is set, its state bit for bit; every other
// pair starts inactive.
void expectCanonical(const NeighborList& nl, const Cloud& c, double skin_m, const std::map<PairKey, CarriedState>& before,
                     const std::string& what) {
  const auto expected = bruteForcePairs(c.x, c.r, skin_m);
  ASSERT_EQ(nl.rows(), c.x.size()) << what;
  ASSERT_EQ(pairsOf(nl), expected) << what;
  std::size_t carried = 0;
  for (std::size_t i = 0; i < nl.rows(); ++i) {
    for (std::uint32_t e = nl.offsets()[i]; e < nl.offsets()[i + 1]; ++e) {
      const auto it = before.find({static_cast<std::uint32_t>(i), nl.partners()[e]});
      const std::uint8_t want = it == before.end() ? 0 : it->second.active;
      ASSERT_EQ(nl.active()[e], want) << what << " pair " << i << "-" << nl.partners()[e];
      if (want != 0) {
        ASSERT_TRUE(sameBits(nl.history()[e], it->second.state)) << what << " pair " << i << "-" << nl.partners()[e];
        ++carried;
      }
    }
  }
  if (!before.empty()) {
    EXPECT_GT(carried, 0u) << what;
  }
}

// Builds, scrambles the state, moves every particle by up to `jitter_m` and rebuilds, three times,
// checking each build against the reference.
void checkRebuilds(Cloud c, double skin_m, double jitter_m, std::uint64_t seed, const std::string& what) {
  std::mt19937_64 g(seed);
  NeighborList nl;
  nl.build(c.x, c.r, skin_m);
  expectCanonical(nl, c, skin_m, {}, what + " first build");
  for (int k = 0; k < 3; ++k) {
    const auto held = scramble(nl, g);
    for (auto& p : c.x) p += jitter_m * Vec3(u01(g) - 0.5, u01(g) - 0.5, u01(g) - 0.5);
    nl.build(c.x, c.r, skin_m);
    expectCanonical(nl, c, skin_m, held, what + " rebuild " + std::to_string(k));
  }
}
}  // namespace

TEST(NeighborList, CanonicalListAndCarriedStateOnDenseMonodisperseCloud) {
  Cloud c = randomCloud(3000, 1.0, 0.5, 11);
  checkRebuilds(c, 0.005, 0.004, 1, "dense monodisperse, skin 0.005");
  checkRebuilds(c, 0.0, 0.004, 2, "dense monodisperse, skin 0");
}

TEST(NeighborList, CanonicalListAndCarriedStateOnPolydisperseClouds) {
  for (const double ratio : {1.9, 3.0, 20.0, 1e3}) {
    Cloud c = randomCloud(2000, ratio, 0.3, 12);
    checkRebuilds(c, 0.002, 0.003, 3, "ratio " + std::to_string(ratio));
    checkRebuilds(c, 0.0, 0.003, 4, "ratio " + std::to_string(ratio) + ", skin 0");
  }
}

TEST(NeighborList, CanonicalListWithMoreSizeClassesThanLevels) {
  // Radii over 2^20: more size classes than the grid has levels (16); the largest share one.
  Cloud c = randomCloud(1500, std::pow(2.0, 20.0), 0.2, 13);
  checkRebuilds(c, 1e-4, 1e-4, 5, "ratio 2^20");
  // One huge sphere among small ones: the big one's row reaches every small one near it.
  Cloud d = randomCloud(1500, 1.0, 0.3, 14);
  d.r[700] = 0.3;
  checkRebuilds(d, 0.001, 0.002, 6, "one sphere 30x the rest");
}

TEST(NeighborList, CanonicalListInSparseAndDegenerateBoxes) {
  // A sparse box: cells grow past the cutoff to bound memory.
  Cloud sparse = randomCloud(500, 5.0, 1e-5, 15);
  for (std::size_t i = 0; i + 1 < sparse.x.size(); i += 50) sparse.x[i + 1] = sparse.x[i] + Vec3(0.01, 0.0, 0.0);  // some pairs
  checkRebuilds(sparse, 0.002, 1e-4, 7, "sparse box");
  // A flat layer (zero extent in z), a line, coincident particles, a single particle and none.
  Cloud flat = randomCloud(800, 2.0, 0.3, 16);
  for (auto& p : flat.x) p.z() = 0.25;
  checkRebuilds(flat, 0.003, 0.0, 8, "flat layer");
  Cloud line = randomCloud(300, 1.0, 0.3, 17);
  for (auto& p : line.x) p = Vec3(p.x(), 1.0, 2.0);
  checkRebuilds(line, 0.003, 0.0, 9, "line");
  Cloud same = randomCloud(50, 1.0, 0.3, 18);
  for (auto& p : same.x) p = Vec3(0.1, 0.2, 0.3);
  checkRebuilds(same, 0.0, 0.0, 10, "coincident");
  checkRebuilds(Cloud{{Vec3(1, 2, 3)}, {0.1}}, 0.01, 0.0, 11, "one particle");
  NeighborList none;
  none.build({}, {}, 0.01);
  EXPECT_EQ(none.rows(), 0u);
  EXPECT_EQ(none.pairs(), 0u);
}

TEST(NeighborList, CanonicalListOnALatticeAtTheCellSize) {
  // Spacing = 2 r + skin: the cell size, so particles sit on cell faces, and each lattice
  // neighbour is at the cutoff up to rounding (in or out by the last bit).
  const double r = 0.05, skin = 0.025, a = 2.0 * r + skin;
  Cloud c;
  for (int ix = 0; ix < 12; ++ix)
    for (int iy = 0; iy < 10; ++iy)
      for (int iz = 0; iz < 8; ++iz) {
        c.x.emplace_back(a * ix, a * iy, a * iz);
        c.r.push_back(r);
      }
  checkRebuilds(c, skin, 0.0, 12, "lattice at the cutoff");
  checkRebuilds(c, skin, 0.3 * skin, 13, "lattice at the cutoff, moved");
}

TEST(NeighborList, DistanceTestIsTheBruteForceOneToTheLastBit) {
  // Pairs at the cutoff within a few ulps, in random directions: whether each is a pair depends
  // on the rounding of |x_j - x_i|^2 and of r_i + r_j + skin, so a build that summed in another
  // order would disagree with the brute force on some of them (checked below on the same cloud).
  std::mt19937_64 g(19);
  Cloud c;
  std::size_t order_sensitive = 0;
  for (int k = 0; k < 4000; ++k) {
    const Vec3 a(20.0 * u01(g), 20.0 * u01(g), 20.0 * u01(g));
    const double ra = 0.01 + 0.04 * u01(g), rb = 0.01 + 0.04 * u01(g), skin = 0.01;
    const double phi = 2.0 * std::numbers::pi * u01(g), cos_t = 2.0 * u01(g) - 1.0, sin_t = std::sqrt(1.0 - cos_t * cos_t);
    const Vec3 u(sin_t * std::cos(phi), sin_t * std::sin(phi), cos_t);
    const double ulps = static_cast<double>(static_cast<int>(g() % 9) - 4);
    const Vec3 b = a + (ra + rb + skin) * (1.0 + ulps * 0x1.0p-52) * u;
    c.x.push_back(a);
    c.r.push_back(ra);
    c.x.push_back(b);
    c.r.push_back(rb);
    const Vec3 d = b - a;
    const double cut = ra + rb + skin;
    order_sensitive += ((d.x() * d.x() + d.y() * d.y()) + d.z() * d.z() < cut * cut) !=
                       (d.x() * d.x() + (d.y() * d.y() + d.z() * d.z()) < cut * cut);
  }
  ASSERT_GT(order_sensitive, 0u) << "the cloud does not test the rounding";
  NeighborList nl;
  nl.build(c.x, c.r, 0.01);
  const auto expected = bruteForcePairs(c.x, c.r, 0.01);
  EXPECT_EQ(pairsOf(nl), expected);
  EXPECT_GT(expected.size(), 500u);
  EXPECT_LT(expected.size(), 3500u);  // some of the 4000 pairs fall just outside
}
