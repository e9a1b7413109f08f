#include <rocksweep/engine/shape/polyhedral_fragmenter.hpp>

#include <algorithm>
#include <cmath>

#include <voro++/voro++.hh>

#include <rocksweep/engine/breakage/random.hpp>

namespace rocksweep::engine::shape {
namespace {

using breakage::uniform01;

// Points drawn uniformly inside the (scaled) parent by rejection from its bounding box.
std::vector<Vec3> interiorSamples(const ConvexPolyhedron& p, double s, std::size_t count, std::mt19937_64& rng) {
  Vec3 lo = p.vertices()[0] * s, hi = lo;
  for (const Vec3& v : p.vertices()) lo = lo.cwiseMin(v * s), hi = hi.cwiseMax(v * s);
  std::vector<Vec3> out;
  out.reserve(count);
  while (out.size() < count) {
    const Vec3 x(lo.x() + uniform01(rng) * (hi.x() - lo.x()), lo.y() + uniform01(rng) * (hi.y() - lo.y()),
                 lo.z() + uniform01(rng) * (hi.z() - lo.z()));
    bool inside = true;
    for (const Plane& f : p.planes()) inside = inside && f.normal.dot(x) < f.offset_m * s - 1e-9;
    if (inside) out.push_back(x);
  }
  return out;
}

}  // namespace

PolyhedralFragmentation tessellatePolyhedron(const ConvexPolyhedron& parent, std::span<const double> target_volumes_m3,
                                             const Vec3& contact_point_m, const PowerFitOptions& options, std::mt19937_64& rng) {
  PolyhedralFragmentation out;
  const std::size_t n = target_volumes_m3.size();
  if (n == 0) return out;
  if (n == 1) {
    PolyhedralFragment f;
    f.cell = PlacedPolyhedron{parent, Vec3::Zero(), Quat::Identity()};
    f.target_volume_m3 = target_volumes_m3[0];
    f.voro_volume_m3 = parent.volume_m3();
    out.fragments.push_back(f);
    return out;
  }
  // Work in units of the parent's bounding radius: voro++ 0.4.6 has an absolute tolerance (1e-11).
  const double s = 1.0 / parent.boundingRadius_m();
  const double v_parent = parent.volume_m3() * s * s * s;
  const SortedTargets sorted = sortAndScaleTargets(target_volumes_m3, v_parent);
  const std::vector<std::size_t>& order = sorted.order;
  const std::vector<double>& target = sorted.volume_m3;

  // Generators: shell i holds the samples ranked (by distance to the contact point) within the
  // cumulative volume fraction [q_lo, q_hi) of targets 0..i; one sample of it, unused, per target.
  const Vec3 contact = contact_point_m * s;
  std::vector<Vec3> samples = interiorSamples(parent, s, std::max<std::size_t>(4000, 40 * n), rng);
  std::vector<std::pair<double, std::size_t>> ranked(samples.size());
  for (std::size_t k = 0; k < samples.size(); ++k) ranked[k] = {(samples[k] - contact).squaredNorm(), k};
  std::sort(ranked.begin(), ranked.end());
  const std::size_t m = ranked.size();
  std::vector<std::uint8_t> used(m, 0);
  std::vector<Vec3> pos(n);
  double q_lo = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double q_hi = std::min(1.0, q_lo + target[i] / v_parent);
    const auto lo = std::min(m - 1, static_cast<std::size_t>(q_lo * static_cast<double>(m)));
    const auto hi = std::max(lo + 1, std::min(m, static_cast<std::size_t>(q_hi * static_cast<double>(m))));
    auto k = lo + static_cast<std::size_t>(uniform01(rng) * static_cast<double>(hi - lo));
    while (used[k]) k = (k + 1) % m;
    used[k] = 1;
    pos[i] = samples[ranked[k].second];
    q_lo = q_hi;
  }

  Vec3 lo = parent.vertices()[0] * s, hi = lo;
  for (const Vec3& v : parent.vertices()) lo = lo.cwiseMin(v * s), hi = hi.cwiseMax(v * s);
  lo.array() -= 1e-6, hi.array() += 1e-6;
  std::vector<voro::wall_plane> walls;
  walls.reserve(parent.faceCount());
  for (std::size_t f = 0; f < parent.faceCount(); ++f) {
    const Plane& p = parent.planes()[f];
    walls.emplace_back(p.normal.x(), p.normal.y(), p.normal.z(), p.offset_m * s, -7 - static_cast<int>(f));
  }
  const int blocks = std::max(1, static_cast<int>(std::cbrt(static_cast<double>(n) / 5.0)));
  // One tessellation; `visit(id, cell, x, y, z)` sees every non-empty cell.
  auto tessellate = [&](const std::vector<double>& weight, auto&& visit) {
    voro::container_poly con(lo.x(), hi.x(), lo.y(), hi.y(), lo.z(), hi.z(), blocks, blocks, blocks, false, false, false, 8);
    for (auto& w : walls) con.add_wall(w);
    const double w_min = *std::min_element(weight.begin(), weight.end());
    for (std::size_t i = 0; i < n; ++i)
      con.put(static_cast<int>(i), pos[i].x(), pos[i].y(), pos[i].z(), std::sqrt(weight[i] - w_min));
    voro::c_loop_all loop(con);
    voro::voronoicell cell;
    if (loop.start()) do {
        if (!con.compute_cell(cell, loop)) continue;
        double x, y, z;
        loop.pos(x, y, z);
        visit(static_cast<std::size_t>(loop.pid()), cell, x, y, z);
      } while (loop.inc());
  };
  const PowerPass pass = [&](const std::vector<double>& w, std::vector<double>& volume, std::vector<double>& stiffness) {
    tessellate(w, [&](std::size_t id, voro::voronoicell& cell, double, double, double) {
      volume[id] = cell.volume();
      stiffness[id] = powerCellStiffness(volume[id], cell.surface_area());
    });
  };
  const PowerFitResult fit = fitPowerWeights(target, equalVolumeWeights(target), v_parent, pass, options);
  out.fit_error = fit.error;
  out.tessellations = fit.passes + 1;

  std::vector<std::uint8_t> found(n, 0);
  std::vector<double> xyz;
  std::vector<int> fv;
  std::vector<Vec3> verts;
  tessellate(fit.weights, [&](std::size_t id, voro::voronoicell& cell, double x, double y, double z) {
    cell.vertices(x, y, z, xyz);
    cell.face_vertices(fv);
    verts.clear();
    for (std::size_t k = 0; k + 2 < xyz.size(); k += 3) verts.emplace_back(xyz[k] / s, xyz[k + 1] / s, xyz[k + 2] / s);
    PolyhedralFragment f;
    f.cell = ConvexPolyhedron::fromFaceLoops(verts, fv);
    f.target_volume_m3 = target_volumes_m3[order[id]];
    f.voro_volume_m3 = cell.volume() / (s * s * s);
    double cx, cy, cz;
    cell.centroid(cx, cy, cz);
    f.voro_centroid_m = Vec3(x + cx, y + cy, z + cz) / s;
    out.fragments.push_back(std::move(f));
    found[id] = 1;
  });
  out.dropped_cells = n - static_cast<std::size_t>(std::count(found.begin(), found.end(), 1));
  std::stable_sort(out.fragments.begin(), out.fragments.end(), [](const PolyhedralFragment& a, const PolyhedralFragment& b) {
    return a.cell.shape.volume_m3() > b.cell.shape.volume_m3();
  });
  return out;
}

}  // namespace rocksweep::engine::shape
