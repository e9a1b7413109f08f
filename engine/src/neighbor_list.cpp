#include <rocksweep/engine/neighbor_list.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace rocksweep::engine {

namespace {

constexpr int kMaxLevels = 16;

struct Grid {
  Vec3 lo = Vec3::Zero();
  double inv_cell = 1.0;
  std::array<std::int64_t, 3> dims{1, 1, 1};
  std::size_t base = 0;   // first global cell index of this level
  std::size_t count = 0;  // particles in this level
  double r_max = 0.0;

  std::size_t cells() const { return static_cast<std::size_t>(dims[0] * dims[1] * dims[2]); }
  std::array<std::int64_t, 3> coords(const Vec3& p) const {
    std::array<std::int64_t, 3> c{};
    for (int a = 0; a < 3; ++a) {
      // p >= lo for every particle (lo is their bounding box), so truncation is floor.
      const double t = std::max(0.0, (p[a] - lo[a]) * inv_cell);
      c[a] = std::min<std::int64_t>(static_cast<std::int64_t>(t), dims[a] - 1);
    }
    return c;
  }
  std::size_t index(std::int64_t ix, std::int64_t iy, std::int64_t iz) const {
    return base + static_cast<std::size_t>((iz * dims[1] + iy) * dims[0] + ix);
  }
};

}  // namespace

void NeighborList::build(std::span<const Vec3> x, std::span<const double> r, double skin_m) {
  const std::size_t n = x.size();
  ++builds_;
  std::size_t found = 0;  // pairs in pair_i_/pair_j_[0, found)
  if (n > 0) {
    double r_min = std::numeric_limits<double>::infinity();
    double r_max = 0.0;
    Vec3 lo = x[0], hi = x[0];
    for (std::size_t i = 0; i < n; ++i) {
      r_min = std::min(r_min, r[i]);
      r_max = std::max(r_max, r[i]);
      lo = lo.cwiseMin(x[i]);
      hi = hi.cwiseMax(x[i]);
    }
    const int levels = std::clamp(static_cast<int>(std::floor(std::log2(r_max / r_min))) + 1, 1, kMaxLevels);
    std::array<Grid, kMaxLevels> grid{};
    if (levels == 1) {  // one size class (a monodisperse pile): no logarithm per particle
      grid[0].count = n;
      grid[0].r_max = r_max;
    }
    level_of_.resize(levels == 1 ? 0 : n);
    for (std::size_t i = 0; i < level_of_.size(); ++i) {
      int lev = static_cast<int>(std::floor(std::log2(r[i] / r_min)));
      lev = std::clamp(lev, 0, levels - 1);
      level_of_[i] = lev;
      grid[static_cast<std::size_t>(lev)].count++;
      grid[static_cast<std::size_t>(lev)].r_max = std::max(grid[static_cast<std::size_t>(lev)].r_max, r[i]);
    }
    const Vec3 extent = hi - lo;
    std::size_t total_cells = 0;
    for (int k = 0; k < levels; ++k) {
      Grid& g = grid[static_cast<std::size_t>(k)];
      if (g.count == 0) continue;
      // Cell >= 2 r_max(level) + skin: every partner of a particle no larger than r_max(level)
      // lies in the 27 cells around it. Grow cells if the box is sparse (memory, not correctness).
      double cell = 2.0 * g.r_max + skin_m;
      const double cap = static_cast<double>(std::max<std::size_t>(64, 4 * g.count + 4 * n / static_cast<std::size_t>(levels)));
      for (;;) {
        double cells = 1.0;
        for (int a = 0; a < 3; ++a) cells *= std::floor(extent[a] / cell) + 1.0;
        if (cells <= cap) break;
        cell *= std::cbrt(cells / cap) * 1.001;
      }
      g.lo = lo;
      g.inv_cell = 1.0 / cell;
      for (int a = 0; a < 3; ++a)
        g.dims[static_cast<std::size_t>(a)] = static_cast<std::int64_t>(std::floor(extent[a] / cell)) + 1;
      g.base = total_cells;
      total_cells += g.cells();
    }
    // Bin particles of each level into that level's grid (stable counting sort by global cell), and
    // copy position and radius in that order: the search then reads memory in sequence.
    cell_of_.resize(n);
    cell_start_.assign(total_cells + 1, 0);
    for (std::size_t i = 0; i < n; ++i) {
      const Grid& g = grid[levels == 1 ? 0 : static_cast<std::size_t>(level_of_[i])];
      const auto c = g.coords(x[i]);
      cell_of_[i] = static_cast<std::uint32_t>(g.index(c[0], c[1], c[2]));
      ++cell_start_[cell_of_[i] + 1];
    }
    for (std::size_t c = 0; c < total_cells; ++c) cell_start_[c + 1] += cell_start_[c];
    sorted_.resize(n);
    count_.assign(cell_start_.begin(), cell_start_.end() - 1);
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint32_t s = count_[cell_of_[i]]++;
      sorted_.set(s, x[i], r[i], static_cast<std::uint32_t>(i));
    }

    // Tests particle i (at xi, radius ri) against candidates [q0, q1) of c and appends the hits as
    // (i, j) without a branch on the outcome (the hit rate is too low to predict), two candidates at
    // a time where SSE2 is there. The test is the one of the brute-force definition, bit for bit:
    // (x_j - x_i).squaredNorm() as Eigen sums it, (dx^2 + dy^2) + dz^2, against (r_i + r_j + skin)^2.
    const auto scan = [&](std::uint32_t i, const Vec3& xi, double ri, const Columns& c, std::size_t q0, std::size_t q1) {
      const std::size_t m = q1 - q0;
      if (found + m > pair_i_.size()) {
        const std::size_t grown = found + m + found / 4 + 1024;  // capacity kept across builds
        pair_i_.resize(grown);
        pair_j_.resize(grown);
      }
      const double* const cx = c.x.data() + q0;
      const double* const cy = c.y.data() + q0;
      const double* const cz = c.z.data() + q0;
      const double* const cr = c.r.data() + q0;
      const std::uint32_t* const item = c.item.data() + q0;
      std::uint32_t* const out_i = pair_i_.data();
      std::uint32_t* const out_j = pair_j_.data();
      std::size_t q = 0;
#if defined(__SSE2__)
      const __m128d px = _mm_set1_pd(xi[0]), py = _mm_set1_pd(xi[1]), pz = _mm_set1_pd(xi[2]);
      const __m128d pr = _mm_set1_pd(ri), sk = _mm_set1_pd(skin_m);
      for (; q + 2 <= m; q += 2) {
        const __m128d d0 = _mm_sub_pd(_mm_loadu_pd(cx + q), px);
        const __m128d d1 = _mm_sub_pd(_mm_loadu_pd(cy + q), py);
        const __m128d d2 = _mm_sub_pd(_mm_loadu_pd(cz + q), pz);
        const __m128d cut = _mm_add_pd(_mm_add_pd(pr, _mm_loadu_pd(cr + q)), sk);
        const __m128d dist2 = _mm_add_pd(_mm_add_pd(_mm_mul_pd(d0, d0), _mm_mul_pd(d1, d1)), _mm_mul_pd(d2, d2));
        const int hits = _mm_movemask_pd(_mm_cmplt_pd(dist2, _mm_mul_pd(cut, cut)));
        out_i[found] = i;
        out_j[found] = item[q];
        found += static_cast<std::size_t>(hits & 1);
        out_i[found] = i;
        out_j[found] = item[q + 1];
        found += static_cast<std::size_t>(hits >> 1);
      }
#endif
      for (; q < m; ++q) {
        const double d0 = cx[q] - xi[0], d1 = cy[q] - xi[1], d2 = cz[q] - xi[2];
        const double cut = ri + cr[q] + skin_m;
        out_i[found] = i;
        out_j[found] = item[q];
        found += (d0 * d0 + d1 * d1) + d2 * d2 < cut * cut ? 1 : 0;
      }
    };
    // Own level: each pair once, by a half stencil: the own cell, then the 13 cells after it in
    // (z, y, x) order, 5 runs of consecutive cells copied into one array per cell, so that each
    // particle scans one run (the own cell's particles after it, then the 13 cells). Coarser levels:
    // all 27 cells (9 runs), so a pair of different levels is found once, from its finer particle.
    for (int a = 0; a < levels; ++a) {
      const Grid& g = grid[static_cast<std::size_t>(a)];
      if (g.count == 0) continue;
      const auto [dx, dy, dz] = g.dims;
      for (std::int64_t iz = 0; iz < dz; ++iz) {
        for (std::int64_t iy = 0; iy < dy; ++iy) {
          for (std::int64_t ix = 0; ix < dx; ++ix) {
            const std::size_t c = g.index(ix, iy, iz);
            const std::uint32_t s0 = cell_start_[c], s1 = cell_start_[c + 1];
            if (s0 == s1) continue;
            const std::int64_t x0 = std::max<std::int64_t>(ix - 1, 0), x1 = std::min(ix + 1, dx - 1);
            std::array<std::pair<std::uint32_t, std::uint32_t>, 5> runs{};
            std::size_t n_runs = 0, m = 0;
            const auto run = [&](std::size_t first_cell, std::size_t last_cell) {
              runs[n_runs++] = {cell_start_[first_cell], cell_start_[last_cell + 1]};
              m += cell_start_[last_cell + 1] - cell_start_[first_cell];
            };
            run(c, g.index(x1, iy, iz));
            if (iy + 1 < dy) run(g.index(x0, iy + 1, iz), g.index(x1, iy + 1, iz));
            if (iz + 1 < dz) {
              for (std::int64_t jy = std::max<std::int64_t>(iy - 1, 0); jy <= std::min(iy + 1, dy - 1); ++jy)
                run(g.index(x0, jy, iz + 1), g.index(x1, jy, iz + 1));
            }
            if (near_.x.size() < m) near_.resize(std::max(m, 2 * near_.x.size()));
            m = 0;
            for (std::size_t k = 0; k < n_runs; ++k)
              for (std::uint32_t q = runs[k].first; q < runs[k].second; ++q) near_.copy(m++, sorted_, q);
            for (std::uint32_t p = s0; p < s1; ++p) {
              const Vec3 xi(sorted_.x[p], sorted_.y[p], sorted_.z[p]);
              const double ri = sorted_.r[p];
              const std::uint32_t i = sorted_.item[p];
              scan(i, xi, ri, near_, p - s0 + 1, m);
              for (int b = a + 1; b < levels; ++b) {
                const Grid& h = grid[static_cast<std::size_t>(b)];
                if (h.count == 0) continue;
                const auto cb = h.coords(xi);
                const std::int64_t z0 = std::max<std::int64_t>(cb[2] - 1, 0), z1 = std::min(cb[2] + 1, h.dims[2] - 1);
                const std::int64_t y0 = std::max<std::int64_t>(cb[1] - 1, 0), y1 = std::min(cb[1] + 1, h.dims[1] - 1);
                const std::int64_t u0 = std::max<std::int64_t>(cb[0] - 1, 0), u1 = std::min(cb[0] + 1, h.dims[0] - 1);
                for (std::int64_t jz = z0; jz <= z1; ++jz)
                  for (std::int64_t jy = y0; jy <= y1; ++jy)
                    scan(i, xi, ri, sorted_, cell_start_[h.index(u0, jy, jz)], cell_start_[h.index(u1, jy, jz) + 1]);
              }
            }
          }
        }
      }
    }
  }
  // Rows straight into CSR, ascending without comparisons (a two-pass radix sort): the pairs by
  // partner into tmp, then from there by row; the rows' offsets are counted on the way.
  new_offsets_.assign(n + 1, 0);
  count_.assign(n + 1, 0);
  for (std::size_t e = 0; e < found; ++e) {
    const std::uint32_t i = std::min(pair_i_[e], pair_j_[e]), j = std::max(pair_i_[e], pair_j_[e]);
    pair_i_[e] = i;
    pair_j_[e] = j;
    ++new_offsets_[i + 1];
    ++count_[j + 1];
  }
  for (std::size_t i = 0; i < n; ++i) {
    new_offsets_[i + 1] += new_offsets_[i];
    count_[i + 1] += count_[i];
  }
  tmp_i_.resize(found);
  tmp_j_.resize(found);
  for (std::size_t e = 0; e < found; ++e) {
    const std::uint32_t k = count_[pair_j_[e]]++;
    tmp_i_[k] = pair_i_[e];
    tmp_j_[k] = pair_j_[e];
  }
  new_partners_.resize(found);
  count_.assign(new_offsets_.begin(), new_offsets_.end() - 1);
  for (std::size_t k = 0; k < found; ++k) new_partners_[count_[tmp_i_[k]]++] = tmp_j_[k];
  // History entries are only meaningful where active (no need to clear the rest).
  new_history_.resize(new_partners_.size());
  new_active_.assign(new_partners_.size(), 0);

  // Carry tangential history over: sorted merge of the old and new rows.
  const std::size_t old_rows = std::min(rows(), n);
  for (std::size_t i = 0; i < old_rows; ++i) {
    std::uint32_t a = offsets_[i];
    const std::uint32_t a_end = offsets_[i + 1];
    std::uint32_t b = new_offsets_[i];
    const std::uint32_t b_end = new_offsets_[i + 1];
    while (a < a_end && b < b_end) {
      if (partners_[a] < new_partners_[b]) {
        ++a;
      } else if (partners_[a] > new_partners_[b]) {
        ++b;
      } else {
        if (active_[a]) {
          new_active_[b] = active_[a];
          new_history_[b] = history_[a];
        }
        ++a;
        ++b;
      }
    }
  }
  offsets_.swap(new_offsets_);
  partners_.swap(new_partners_);
  history_.swap(new_history_);
  active_.swap(new_active_);
}

std::int64_t NeighborList::find(std::size_t i, std::size_t j) const {
  if (i > j) std::swap(i, j);
  if (i + 1 >= offsets_.size()) return -1;
  const auto first = partners_.begin() + offsets_[i], last = partners_.begin() + offsets_[i + 1];
  const auto it = std::lower_bound(first, last, static_cast<std::uint32_t>(j));
  return it != last && *it == j ? static_cast<std::int64_t>(it - partners_.begin()) : -1;
}

void NeighborList::remap(std::span<const std::int64_t> map, std::size_t new_size) {
  new_offsets_.assign(new_size + 1, 0);
  new_partners_.clear();
  new_history_.clear();
  new_active_.clear();
  const std::size_t old_rows = std::min(rows(), map.size());
  // Compaction is stable (map is increasing on survivors), so rows stay sorted.
  for (std::size_t i = 0; i < old_rows; ++i) {
    if (map[i] < 0) continue;
    const auto ni = static_cast<std::size_t>(map[i]);
    for (std::uint32_t e = offsets_[i]; e < offsets_[i + 1]; ++e) {
      const std::int64_t nj = map[partners_[e]];
      if (nj < 0) continue;
      new_partners_.push_back(static_cast<std::uint32_t>(nj));
      new_history_.push_back(history_[e]);
      new_active_.push_back(active_[e]);
      ++new_offsets_[ni + 1];
    }
  }
  for (std::size_t i = 0; i < new_size; ++i) new_offsets_[i + 1] += new_offsets_[i];
  offsets_.swap(new_offsets_);
  partners_.swap(new_partners_);
  history_.swap(new_history_);
  active_.swap(new_active_);
}

void NeighborList::permute(std::span<const std::uint32_t> inverse) {
  const std::size_t n = inverse.size();
  const std::size_t p = partners_.size();
  // Re-index every entry e, then place the entries by (row, partner) again, as build() does: by
  // partner into tmp_i_, then from there by row.
  if (pair_i_.size() < p) {
    pair_i_.resize(p);
    pair_j_.resize(p);
  }
  tmp_i_.resize(p);
  new_offsets_.assign(n + 1, 0);
  count_.assign(n + 1, 0);
  for (std::size_t i = 0; i + 1 < offsets_.size(); ++i) {
    for (std::uint32_t e = offsets_[i]; e < offsets_[i + 1]; ++e) {
      const std::uint32_t a = inverse[i], b = inverse[partners_[e]];
      pair_i_[e] = std::min(a, b);
      pair_j_[e] = std::max(a, b);
      ++new_offsets_[pair_i_[e] + 1];
      ++count_[pair_j_[e] + 1];
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    new_offsets_[i + 1] += new_offsets_[i];
    count_[i + 1] += count_[i];
  }
  for (std::uint32_t e = 0; e < p; ++e) tmp_i_[count_[pair_j_[e]]++] = e;
  count_.assign(new_offsets_.begin(), new_offsets_.end() - 1);
  new_partners_.resize(p);
  new_history_.resize(p);
  new_active_.resize(p);
  for (std::size_t k = 0; k < p; ++k) {
    const std::uint32_t e = tmp_i_[k];
    const std::uint32_t to = count_[pair_i_[e]]++;
    new_partners_[to] = pair_j_[e];
    new_history_[to] = history_[e];
    new_active_[to] = active_[e];
  }
  offsets_.swap(new_offsets_);
  partners_.swap(new_partners_);
  history_.swap(new_history_);
  active_.swap(new_active_);
}

}  // namespace rocksweep::engine
