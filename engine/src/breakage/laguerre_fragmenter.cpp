#include <rocksweep/engine/breakage/laguerre_fragmenter.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>

#include <Eigen/Geometry>
#include <voro++/voro++.hh>

#include <rocksweep/engine/breakage/random.hpp>
#include <rocksweep/engine/shape/power_weight_fit.hpp>

namespace rocksweep::engine::breakage {
namespace {

// Clips a computed cell to the sphere |p| <= R by tangent planes at its farthest vertex until
// every vertex lies within R (1 + tol). Applied after compute_cell (a voro++ wall would clip the
// initial box cell, where a whole sphere's worth of planes is needed); voro++'s own wall_sphere
// makes a single tangent cut per cell, which leaves outer cells far too large. Returns false if
// the cell vanished.
template <class Cell>
bool clipToSphere(Cell& c, double x, double y, double z, double r, double tol, int max_cuts) {
  std::vector<double> v;
  const double limit2 = r * r * (1.0 + tol) * (1.0 + tol);
  for (int i = 0; i < max_cuts; ++i) {
    c.vertices(x, y, z, v);
    double best = 0.0;
    std::size_t arg = 0;
    for (std::size_t k = 0; k + 2 < v.size(); k += 3) {
      const double d2 = v[k] * v[k] + v[k + 1] * v[k + 1] + v[k + 2] * v[k + 2];
      if (d2 > best) best = d2, arg = k;
    }
    if (best <= limit2) return true;
    const double inv = 1.0 / std::sqrt(best);
    const double nx = v[arg] * inv, ny = v[arg + 1] * inv, nz = v[arg + 2] * inv;
    // Plane {p : p.n = R}, written relative to the particle as voro++ expects.
    if (!c.nplane(nx, ny, nz, 2.0 * (r - (x * nx + y * ny + z * nz)), -7)) return false;
  }
  return true;
}

// Tangent planes of the sphere along the 26 cube directions: a cheap first bound on the cells so
// that surface cells do not reach into the container's corners.
std::vector<voro::wall_plane> coarseSphereWalls(double r) {
  std::vector<voro::wall_plane> walls;
  for (int i = -1; i <= 1; ++i)
    for (int j = -1; j <= 1; ++j)
      for (int k = -1; k <= 1; ++k) {
        if (i == 0 && j == 0 && k == 0) continue;
        const double n = std::sqrt(static_cast<double>(i * i + j * j + k * k));
        walls.emplace_back(i / n, j / n, k / n, r, -7);
      }
  return walls;
}

// Fraction of a sphere of radius R within distance s = t R of a point on its surface:
// t^3 (8 - 3t) / 16 for t in [0, 2]; inverted by bisection (monotone).
double lensDistanceForFraction(double q) {
  double lo = 0.0, hi = 2.0;
  for (int i = 0; i < 60; ++i) {
    const double t = 0.5 * (lo + hi);
    (t * t * t * (8.0 - 3.0 * t) / 16.0 < q ? lo : hi) = t;
  }
  return 0.5 * (lo + hi);
}

Eigen::Vector3d randomUnitVector(std::mt19937_64& rng) {
  const double z = 2.0 * uniform01(rng) - 1.0;
  const double phi = 2.0 * std::numbers::pi * uniform01(rng);
  const double s = std::sqrt(std::max(0.0, 1.0 - z * z));
  return {s * std::cos(phi), s * std::sin(phi), z};
}

struct CellGeometry {
  double volume = 0.0;
  Eigen::Vector3d centroid{0, 0, 0};
  Eigen::Matrix3d second_moment = Eigen::Matrix3d::Zero();  // about the origin of the frame
  double surface = 0.0;                                     // m^2, the clipped cell's faces
};

// Volume, centroid and second moment of a convex voro++ cell from a tetrahedral fan around the
// vertex mean (inside a convex cell, so every tetrahedron is positively oriented up to sign).
template <class Cell>
CellGeometry cellGeometry(Cell& c, double px, double py, double pz) {
  std::vector<double> v;
  std::vector<int> fv;
  c.vertices(px, py, pz, v);
  c.face_vertices(fv);
  const std::size_t nv = v.size() / 3;
  auto vert = [&](int i) { return Eigen::Vector3d(v[3 * i], v[3 * i + 1], v[3 * i + 2]); };
  Eigen::Vector3d apex = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < nv; ++i) apex += vert(static_cast<int>(i));
  apex /= static_cast<double>(nv);
  CellGeometry g;
  Eigen::Vector3d first = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < fv.size();) {
    const int n = fv[k];
    const Eigen::Vector3d a = vert(fv[k + 1]);
    // Fan triangulation of the face (a, f_j, f_{j+1}) joined to the apex.
    for (int j = 1; j + 1 < n; ++j) {
      const Eigen::Vector3d b = vert(fv[k + 1 + j]), d = vert(fv[k + 2 + j]);
      const double vol = std::abs((a - apex).dot((b - apex).cross(d - apex))) / 6.0;
      const Eigen::Vector3d s = apex + a + b + d;
      g.volume += vol;
      first += vol * s / 4.0;
      Eigen::Matrix3d m = s * s.transpose();
      m += apex * apex.transpose() + a * a.transpose() + b * b.transpose() + d * d.transpose();
      g.second_moment += vol / 20.0 * m;
    }
    k += static_cast<std::size_t>(n) + 1;
  }
  g.centroid = g.volume > 0.0 ? Eigen::Vector3d(first / g.volume) : apex;
  return g;
}

}  // namespace

LaguerreResult tessellateSphere(double radius_m, const std::vector<double>& target_volumes_m3,
                                const Eigen::Vector3d& contact_direction, double total_volume_m3, const LaguerreOptions& options,
                                std::mt19937_64& rng) {
  LaguerreResult out;
  const std::size_t n = target_volumes_m3.size();
  const double v_sphere = 4.0 / 3.0 * std::numbers::pi * radius_m * radius_m * radius_m;
  if (n == 0) return out;
  if (n == 1) {
    FragmentCell cell;
    cell.volume_m3 = total_volume_m3;
    cell.target_volume_m3 = target_volumes_m3[0];
    cell.inertia_per_density_m5 = Eigen::Matrix3d::Identity() * (0.4 * v_sphere * radius_m * radius_m);
    out.cells.push_back(cell);
    out.raw_volume_m3 = v_sphere;
    return out;
  }
  // Targets rescaled to fill the sphere: the fines' share is spread over every cell.
  const shape::SortedTargets sorted = shape::sortAndScaleTargets(target_volumes_m3, v_sphere);
  const std::vector<std::size_t>& order = sorted.order;
  const std::vector<double>& target = sorted.volume_m3;

  // Generators in successive lens shells around the contact point, smallest targets first.
  const Eigen::Vector3d dir = contact_direction.normalized();
  const Eigen::Vector3d contact = radius_m * dir;
  std::vector<Eigen::Vector3d> pos(n);
  double q_lo = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double q_hi = std::min(1.0, q_lo + target[i] / v_sphere);
    const double s = radius_m * lensDistanceForFraction(q_lo + uniform01(rng) * (q_hi - q_lo));
    Eigen::Vector3d p = contact - s * dir;  // fallback: on the axis, always inside for 0 < s < 2R
    for (int attempt = 0; attempt < 64; ++attempt) {
      const Eigen::Vector3d trial = contact + s * randomUnitVector(rng);
      if (trial.norm() < radius_m * (1.0 - 1e-9)) {
        p = trial;
        break;
      }
    }
    pos[i] = p;
    q_lo = q_hi;
  }

  const double box = radius_m * (1.0 + 4.0 * options.sphere_tolerance);
  const int blocks = std::max(1, static_cast<int>(std::cbrt(static_cast<double>(n) / 5.0)));
  std::vector<voro::wall_plane> walls = coarseSphereWalls(radius_m);
  // One tessellation with the weights w: volumes (and, in a fitting pass, the stiffness estimate)
  // into `volume` and `stiffness`, zeroed by the caller; with `geometry`, the accurate final pass.
  auto tessellate = [&](const std::vector<double>& weight, std::vector<CellGeometry>* geometry, std::vector<double>& volume,
                        std::vector<double>& stiffness) {
    voro::container_poly con(-box, box, -box, box, -box, box, blocks, blocks, blocks, false, false, false, 8);
    for (auto& w : walls) con.add_wall(w);
    // The fitting iterations only need volumes to steer weights; the final pass is accurate.
    const double tol = geometry ? options.sphere_tolerance : 30.0 * options.sphere_tolerance;
    const double w_min = *std::min_element(weight.begin(), weight.end());
    for (std::size_t i = 0; i < n; ++i)
      con.put(static_cast<int>(i), pos[i].x(), pos[i].y(), pos[i].z(), std::sqrt(weight[i] - w_min));
    voro::c_loop_all loop(con);
    if (geometry) {
      geometry->assign(n, CellGeometry{});
      voro::voronoicell cell;
      if (loop.start()) do {
          if (!con.compute_cell(cell, loop)) continue;
          const auto id = static_cast<std::size_t>(loop.pid());
          double x, y, z;
          loop.pos(x, y, z);
          if (!clipToSphere(cell, x, y, z, radius_m, tol, 2000)) continue;
          (*geometry)[id] = cellGeometry(cell, x, y, z);
          (*geometry)[id].surface = cell.surface_area();
          volume[id] = (*geometry)[id].volume;
        } while (loop.inc());
    } else {
      // Fitting pass: volumes and an estimate of dV_i/dw_i = sum_j A_ij / (2 d_ij) (the diagonal
      // of the power diagram's volume Jacobian) as S_i / (4 r_i), S_i the cell's surface and r_i
      // its equal-volume radius (generator spacing ~ 2 r_i). Exact neighbour tracking gives a
      // similar fit at 2.5x the cost; the backtracking below absorbs the estimate's error.
      voro::voronoicell cell;
      if (loop.start()) do {
          if (!con.compute_cell(cell, loop)) continue;
          const auto id = static_cast<std::size_t>(loop.pid());
          double x, y, z;
          loop.pos(x, y, z);
          if (!clipToSphere(cell, x, y, z, radius_m, tol, 200)) continue;
          volume[id] = cell.volume();
          stiffness[id] = shape::powerCellStiffness(volume[id], cell.surface_area());
        } while (loop.inc());
    }
  };

  // The weight fit (shape/power_weight_fit.hpp), at least one step as this fragmenter has always taken.
  const shape::PowerPass pass = [&](const std::vector<double>& w, std::vector<double>& volume, std::vector<double>& stiffness) {
    tessellate(w, nullptr, volume, stiffness);
  };
  const shape::PowerFitOptions fit_options{options.iterations, options.relaxation, options.target_error, 1};
  const shape::PowerFitResult fit =
      shape::fitPowerWeights(target, shape::equalVolumeWeights(target), v_sphere, pass, fit_options);
  std::vector<double> volume(n, 0.0), stiffness(n, 0.0);
  std::vector<CellGeometry> geometry;
  tessellate(fit.weights, &geometry, volume, stiffness);
  out.fit_error = shape::powerFitError(volume, target, v_sphere);

  const double raw = std::accumulate(volume.begin(), volume.end(), 0.0);
  out.raw_volume_m3 = raw;
  const double scale = total_volume_m3 / raw;
  double surface = 0.0;
  for (const CellGeometry& g : geometry) surface += g.surface;
  out.crack_area_m2 = std::max(0.0, 0.5 * (surface - 4.0 * std::numbers::pi * radius_m * radius_m)) * std::cbrt(scale * scale);
  for (std::size_t i = 0; i < n; ++i) {
    const CellGeometry& g = geometry[i];
    if (!(g.volume > 0.0)) {
      ++out.dropped_cells;
      continue;
    }
    FragmentCell cell;
    cell.volume_m3 = g.volume * scale;
    cell.centroid_m = g.centroid;
    const Eigen::Matrix3d c = g.second_moment - g.volume * g.centroid * g.centroid.transpose();
    cell.inertia_per_density_m5 = scale * (Eigen::Matrix3d::Identity() * c.trace() - c);
    cell.target_volume_m3 = target_volumes_m3[order[i]];
    out.cells.push_back(cell);
  }
  std::stable_sort(out.cells.begin(), out.cells.end(),
                   [](const FragmentCell& a, const FragmentCell& b) { return a.volume_m3 > b.volume_m3; });
  // Exact total: the rounding of the scaled sum goes to the largest cell.
  double sum = 0.0;
  for (const auto& c : out.cells) sum += c.volume_m3;
  if (!out.cells.empty()) out.cells.front().volume_m3 += total_volume_m3 - sum;
  return out;
}

}  // namespace rocksweep::engine::breakage
