// Spatial sorting (integrate/spatial_sort.hpp).
#include <rocksweep/engine/integrate/spatial_sort.hpp>

#include <algorithm>
#include <array>
#include <cmath>

namespace rocksweep::engine {

void SpatialSort::sort(std::span<const Vec3> x, std::span<const double> r, double skin_m) {
  const std::size_t n = x.size();
  Vec3 lo = x[0], hi = x[0];
  double r_max = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    lo = lo.cwiseMin(x[i]);
    hi = hi.cwiseMax(x[i]);
    r_max = std::max(r_max, r[i]);
  }
  double cell = 2.0 * r_max + skin_m;
  std::array<std::size_t, 3> dims{};
  for (;;) {
    double cells = 1.0;
    for (int a = 0; a < 3; ++a) cells *= std::floor((hi[a] - lo[a]) / cell) + 1.0;
    if (cells <= 4.0 * static_cast<double>(n)) break;
    cell *= 1.25;
  }
  for (int a = 0; a < 3; ++a)
    dims[static_cast<std::size_t>(a)] = static_cast<std::size_t>(std::floor((hi[a] - lo[a]) / cell)) + 1;
  const std::size_t n_cells = dims[0] * dims[1] * dims[2];
  key_.resize(n);
  count_.assign(n_cells + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    std::array<std::size_t, 3> c{};
    for (int a = 0; a < 3; ++a) {
      c[static_cast<std::size_t>(a)] =
          std::min(dims[static_cast<std::size_t>(a)] - 1, static_cast<std::size_t>((x[i][a] - lo[a]) / cell));
    }
    key_[i] = static_cast<std::uint32_t>((c[2] * dims[1] + c[1]) * dims[0] + c[0]);
    ++count_[key_[i] + 1];
  }
  for (std::size_t c = 0; c < n_cells; ++c) count_[c + 1] += count_[c];
  order_.resize(n);
  inverse_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t k = count_[key_[i]]++;
    order_[k] = static_cast<std::uint32_t>(i);
    inverse_[i] = k;
  }
}

}  // namespace rocksweep::engine
