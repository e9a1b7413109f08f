#include <rocksweep/engine/neighbor_list.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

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

// Stable counting sort of (key, value) pairs by key in [0, n_keys).
void countingSort(std::span<const std::uint32_t> key, std::span<const std::uint32_t> val, std::vector<std::uint32_t>& out_key,
                  std::vector<std::uint32_t>& out_val, std::vector<std::uint32_t>& count, std::size_t n_keys) {
  count.assign(n_keys + 1, 0);
  for (std::uint32_t k : key) ++count[k + 1];
  for (std::size_t k = 0; k < n_keys; ++k) count[k + 1] += count[k];
  out_key.resize(key.size());
  out_val.resize(key.size());
  for (std::size_t e = 0; e < key.size(); ++e) {
    const std::uint32_t pos = count[key[e]]++;
    out_key[pos] = key[e];
    out_val[pos] = val[e];
  }
}

}  // namespace

void NeighborList::build(std::span<const Vec3> x, std::span<const double> r, double skin_m) {
  const std::size_t n = x.size();
  ++builds_;
  pair_i_.clear();
  pair_j_.clear();
  bool single_level = true;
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
    single_level = levels == 1;
    std::array<Grid, kMaxLevels> grid{};
    level_of_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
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
    // Bin particles of each level into that level's grid (counting sort by global cell).
    cell_of_.resize(n);
    cell_start_.assign(total_cells + 1, 0);
    for (std::size_t i = 0; i < n; ++i) {
      const Grid& g = grid[static_cast<std::size_t>(level_of_[i])];
      const auto c = g.coords(x[i]);
      cell_of_[i] = static_cast<std::uint32_t>(g.index(c[0], c[1], c[2]));
      ++cell_start_[cell_of_[i] + 1];
    }
    for (std::size_t c = 0; c < total_cells; ++c) cell_start_[c + 1] += cell_start_[c];
    cell_items_.resize(n);
    count_.assign(cell_start_.begin(), cell_start_.end() - 1);
    for (std::size_t i = 0; i < n; ++i) cell_items_[count_[cell_of_[i]]++] = static_cast<std::uint32_t>(i);

    // Search own level (partners j > i only) and every coarser level (all j; pair normalised).
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3 xi = x[i];
      const double ri = r[i];
      const int a = level_of_[i];
      for (int b = a; b < levels; ++b) {
        const Grid& g = grid[static_cast<std::size_t>(b)];
        if (g.count == 0) continue;
        const auto c = g.coords(xi);
        const std::int64_t z0 = std::max<std::int64_t>(c[2] - 1, 0), z1 = std::min(c[2] + 1, g.dims[2] - 1);
        const std::int64_t y0 = std::max<std::int64_t>(c[1] - 1, 0), y1 = std::min(c[1] + 1, g.dims[1] - 1);
        const std::int64_t x0 = std::max<std::int64_t>(c[0] - 1, 0), x1 = std::min(c[0] + 1, g.dims[0] - 1);
        for (std::int64_t iz = z0; iz <= z1; ++iz) {
          for (std::int64_t iy = y0; iy <= y1; ++iy) {
            const std::size_t row0 = g.index(x0, iy, iz), row1 = g.index(x1, iy, iz);
            for (std::uint32_t e = cell_start_[row0]; e < cell_start_[row1 + 1]; ++e) {
              const std::uint32_t j = cell_items_[e];
              if (b == a && j <= i) continue;
              const double cut = ri + r[j] + skin_m;
              if ((x[j] - xi).squaredNorm() < cut * cut) {
                const auto ii = static_cast<std::uint32_t>(i);
                pair_i_.push_back(std::min(ii, j));
                pair_j_.push_back(std::max(ii, j));
              }
            }
          }
        }
      }
    }
  }
  if (single_level) {
    // One level: pairs were emitted row by row (i ascending); only sort within each row.
    new_offsets_.assign(n + 1, 0);
    for (std::uint32_t i : pair_i_) ++new_offsets_[i + 1];
    for (std::size_t i = 0; i < n; ++i) new_offsets_[i + 1] += new_offsets_[i];
    new_partners_.assign(pair_j_.begin(), pair_j_.end());
    for (std::size_t i = 0; i < n; ++i) {
      std::sort(new_partners_.begin() + new_offsets_[i], new_partners_.begin() + new_offsets_[i + 1]);
    }
  } else {
    // Sort pairs by (i, j): by j first, then stably by i.
    countingSort(pair_j_, pair_i_, tmp_j_, tmp_i_, count_, n);
    countingSort(tmp_i_, tmp_j_, pair_i_, pair_j_, count_, n);
    new_offsets_.assign(n + 1, 0);
    for (std::uint32_t i : pair_i_) ++new_offsets_[i + 1];
    for (std::size_t i = 0; i < n; ++i) new_offsets_[i + 1] += new_offsets_[i];
    new_partners_.assign(pair_j_.begin(), pair_j_.end());
  }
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
  // Re-index every entry e, then counting-sort the entries by (row, partner) again.
  pair_i_.resize(p);
  pair_j_.resize(p);
  tmp_i_.resize(p);
  for (std::size_t i = 0; i + 1 < offsets_.size(); ++i) {
    for (std::uint32_t e = offsets_[i]; e < offsets_[i + 1]; ++e) {
      const std::uint32_t a = inverse[i], b = inverse[partners_[e]];
      pair_i_[e] = std::min(a, b);
      pair_j_[e] = std::max(a, b);
      tmp_i_[e] = e;
    }
  }
  std::vector<std::uint32_t> by_partner_key, by_partner_entry, row_of, sorted_row, sorted_entry;
  countingSort(pair_j_, tmp_i_, by_partner_key, by_partner_entry, count_, n);
  row_of.resize(p);
  for (std::size_t k = 0; k < p; ++k) row_of[k] = pair_i_[by_partner_entry[k]];
  countingSort(row_of, by_partner_entry, sorted_row, sorted_entry, count_, n);
  new_offsets_.assign(n + 1, 0);
  for (std::uint32_t i : sorted_row) ++new_offsets_[i + 1];
  for (std::size_t i = 0; i < n; ++i) new_offsets_[i + 1] += new_offsets_[i];
  new_partners_.resize(p);
  new_history_.resize(p);
  new_active_.resize(p);
  for (std::size_t k = 0; k < p; ++k) {
    const std::uint32_t e = sorted_entry[k];
    new_partners_[k] = pair_j_[e];
    new_history_[k] = history_[e];
    new_active_[k] = active_[e];
  }
  offsets_.swap(new_offsets_);
  partners_.swap(new_partners_);
  history_.swap(new_history_);
  active_.swap(new_active_);
}

}  // namespace rocksweep::engine
