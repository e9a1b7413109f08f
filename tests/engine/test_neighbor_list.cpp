// The multi-level Verlet list must find exactly the brute-force pairs, for any size ratio.
#include <rocksweep/engine/neighbor_list.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <algorithm>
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
