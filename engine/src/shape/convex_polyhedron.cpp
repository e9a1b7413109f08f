#include <rocksweep/engine/shape/convex_polyhedron.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <string>

#include <Eigen/Eigenvalues>

extern "C" {
#include <libqhull_r/qhull_ra.h>
}

#include <rocksweep/engine/shape/mass_properties.hpp>

namespace rocksweep::engine::shape {
namespace {

// Relative tolerance for merging vertices and for "on the face plane" (of the body's size).
constexpr double kMergeTol = 1e-12;
constexpr double kPlaneTol = 1e-9;

double extent(std::span<const Vec3> pts) {
  Vec3 lo = pts[0], hi = pts[0];
  for (const Vec3& p : pts) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  return (hi - lo).norm();
}

// Newell's method: twice the vector area of a (possibly slightly non-planar) polygon.
Vec3 newell(std::span<const Vec3> v, std::span<const int> loop) {
  Vec3 s = Vec3::Zero();
  for (std::size_t k = 0; k < loop.size(); ++k)
    s += v[static_cast<std::size_t>(loop[k])].cross(v[static_cast<std::size_t>(loop[(k + 1) % loop.size()])]);
  return s;
}

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};

// Hull planes (outward normal, offset: n.x <= d inside) of a centred point cloud, from qhull.
std::vector<Plane> hullPlanes(std::vector<double>& coords, int n) {
  std::unique_ptr<std::FILE, FileCloser> err(std::tmpfile());
  qhT qh_storage;
  qhT* qh = &qh_storage;
  qh_zero(qh, err.get());
  char options[] = "qhull";
  const int code = qh_new_qhull(qh, 3, n, coords.data(), False, options, nullptr, err.get());
  std::vector<Plane> planes;
  if (code == 0) {
    facetT* facet;
    FORALLfacets {
      Plane p;
      p.normal = Vec3(facet->normal[0], facet->normal[1], facet->normal[2]);
      p.offset_m = -facet->offset;  // qhull: n.x + offset = 0 on the facet, n outward
      planes.push_back(p);
    }
  }
  qh_freeqhull(qh, !qh_ALL);
  int curlong = 0, totlong = 0;
  qh_memfreeshort(qh, &curlong, &totlong);
  if (code != 0) {
    std::string msg;
    if (err) {
      std::rewind(err.get());
      char buf[256];
      while (msg.size() < 2000 && std::fgets(buf, sizeof buf, err.get())) msg += buf;
    }
    throw std::invalid_argument("convex hull: qhull failed (flat or degenerate point set): " + msg);
  }
  return planes;
}

// beta = 1 + V max over contact points r and unit normals n of (r x n)^T I^-1 (r x n), I per unit
// density: 1/m_eff = 1/m + (r x n)^T I^-1 (r x n) is convex in r, so the largest is at a vertex, and
// over n it is the largest eigenvalue of [r]x^T I^-1 [r]x. Engine 0.10.0 used r_b^2 / I_min, which
// pairs the longest arm with the smallest moment; but r x n is normal to r, so a sliver's arm along
// its length turns it about a long axis (a fragment of the 1 m cube run had 455 by the old rule).
double rotationalMassFactorOf(std::span<const Vec3> vertices, double volume_m3, const Vec3& inertia_m5) {
  if (!(inertia_m5.minCoeff() > 0.0)) return 1.0;
  const Eigen::Matrix3d inv = inertia_m5.cwiseInverse().asDiagonal();
  double worst = 0.0;
  for (const Vec3& r : vertices) {
    Eigen::Matrix3d k;
    k << 0.0, -r.z(), r.y(), r.z(), 0.0, -r.x(), -r.y(), r.x(), 0.0;  // k n = r x n
    const Eigen::Matrix3d a = k.transpose() * inv * k;
    worst = std::max(worst, Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(a, Eigen::EigenvaluesOnly).eigenvalues().maxCoeff());
  }
  return 1.0 + volume_m3 * worst;
}

}  // namespace

double ConvexPolyhedron::rotationalMassFactor() const { return rotational_mass_factor_; }

std::size_t ConvexPolyhedron::maxFaceVertices() const {
  std::size_t most = 0;
  for (std::size_t f = 0; f + 1 < face_offsets_.size(); ++f)
    most = std::max<std::size_t>(most, face_offsets_[f + 1] - face_offsets_[f]);
  return most;
}

PlacedPolyhedron ConvexPolyhedron::build(std::span<const Vec3> in_vertices, std::span<const int> in_faces) {
  if (in_vertices.size() < 4) throw std::invalid_argument("polyhedron: fewer than 4 vertices");
  const double scale = extent(in_vertices);
  if (!(scale > 0.0) || !std::isfinite(scale)) throw std::invalid_argument("polyhedron: zero or non-finite size");
  // Merge coincident vertices (voro++ cells can carry near-duplicates from nearly degenerate cuts).
  std::vector<int> map(in_vertices.size(), -1);
  std::vector<Vec3> verts;
  const double tol2 = (kMergeTol * scale) * (kMergeTol * scale);
  for (std::size_t i = 0; i < in_vertices.size(); ++i) {
    for (std::size_t j = 0; j < verts.size() && map[i] < 0; ++j)
      if ((verts[j] - in_vertices[i]).squaredNorm() <= tol2) map[i] = static_cast<int>(j);
    if (map[i] < 0) map[i] = static_cast<int>(verts.size()), verts.push_back(in_vertices[i]);
  }
  std::vector<int> faces;  // voro++ layout, merged indices, no repeated consecutive vertex
  std::vector<int> loop;
  for (std::size_t k = 0; k < in_faces.size();) {
    const int n = in_faces[k];
    if (n < 0 || k + static_cast<std::size_t>(n) >= in_faces.size())
      throw std::invalid_argument("polyhedron: malformed face list");
    loop.clear();
    for (int j = 0; j < n; ++j) {
      const int idx = in_faces[k + 1 + static_cast<std::size_t>(j)];
      if (idx < 0 || static_cast<std::size_t>(idx) >= in_vertices.size())
        throw std::invalid_argument("polyhedron: face index out of range");
      const int m = map[static_cast<std::size_t>(idx)];
      if (loop.empty() || loop.back() != m) loop.push_back(m);
    }
    while (loop.size() > 1 && loop.front() == loop.back()) loop.pop_back();
    if (loop.size() >= 3) {
      faces.push_back(static_cast<int>(loop.size()));
      faces.insert(faces.end(), loop.begin(), loop.end());
    }
    k += static_cast<std::size_t>(n) + 1;
  }
  const MassProperties mp = massProperties(verts, faces);
  if (!(mp.volume_m3 > 1e-15 * scale * scale * scale)) throw std::invalid_argument("polyhedron: no volume");

  // Principal frame. An inertia tensor that is already diagonal (to rounding) keeps the input axes,
  // so a box or a cube keeps its edges along x, y, z instead of an arbitrary eigenbasis.
  const Eigen::Matrix3d inertia = mp.inertiaPerDensity_m5();
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();
  Vec3 moments = inertia.diagonal();
  const double off = std::max({std::abs(inertia(0, 1)), std::abs(inertia(0, 2)), std::abs(inertia(1, 2))});
  if (off > 1e-13 * inertia.trace()) {
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(inertia);
    axes = eig.eigenvectors();
    moments = eig.eigenvalues();
    if (axes.determinant() < 0.0) axes.col(2) = -axes.col(2);
  }

  PlacedPolyhedron out;
  out.position_m = mp.centroid_m;
  out.orientation = Quat(axes).normalized();
  ConvexPolyhedron& s = out.shape;
  s.volume_m3_ = mp.volume_m3;
  s.principal_inertia_m5_ = moments;
  s.equivalent_radius_m_ = std::cbrt(3.0 * mp.volume_m3 / (4.0 * std::numbers::pi));
  // Keep only vertices some face uses.
  std::vector<int> renum(verts.size(), -1);
  for (std::size_t k = 0; k < faces.size(); k += static_cast<std::size_t>(faces[k]) + 1)
    for (int j = 0; j < faces[k]; ++j) {
      int& r = renum[static_cast<std::size_t>(faces[k + 1 + static_cast<std::size_t>(j)])];
      if (r < 0) {
        r = static_cast<int>(s.vertices_.size());
        s.vertices_.push_back(axes.transpose() *
                              (verts[static_cast<std::size_t>(faces[k + 1 + static_cast<std::size_t>(j)])] - mp.centroid_m));
      }
    }
  for (const Vec3& v : s.vertices_) s.bounding_radius_m_ = std::max(s.bounding_radius_m_, v.norm());
  s.rotational_mass_factor_ = rotationalMassFactorOf(s.vertices_, s.volume_m3_, s.principal_inertia_m5_);
  const double area_tol = 1e-14 * s.bounding_radius_m_ * s.bounding_radius_m_;
  for (std::size_t k = 0; k < faces.size(); k += static_cast<std::size_t>(faces[k]) + 1) {
    loop.assign(faces.begin() + static_cast<std::ptrdiff_t>(k + 1),
                faces.begin() + static_cast<std::ptrdiff_t>(k + 1 + static_cast<std::size_t>(faces[k])));
    for (int& i : loop) i = renum[static_cast<std::size_t>(i)];
    Vec3 a2 = newell(s.vertices_, loop);
    const double a2n = a2.norm();
    if (!(a2n > 2.0 * area_tol)) continue;  // a sliver face: no area, no well-defined plane
    Vec3 mean = Vec3::Zero();
    for (int i : loop) mean += s.vertices_[static_cast<std::size_t>(i)];
    mean /= static_cast<double>(loop.size());
    Plane p;
    p.normal = a2 / a2n;
    if (p.normal.dot(mean) < 0.0) {  // wound inward: the centroid (origin) is inside a convex body
      std::reverse(loop.begin(), loop.end());
      p.normal = -p.normal;
    }
    p.offset_m = p.normal.dot(mean);
    s.planes_.push_back(p);
    s.face_indices_.insert(s.face_indices_.end(), loop.begin(), loop.end());
    s.face_offsets_.push_back(static_cast<std::uint32_t>(s.face_indices_.size()));
    for (std::size_t e = 0; e < loop.size(); ++e) {
      const int a = loop[e], b = loop[(e + 1) % loop.size()];
      s.edges_.push_back({std::min(a, b), std::max(a, b)});
    }
  }
  std::sort(s.edges_.begin(), s.edges_.end());
  s.edges_.erase(std::unique(s.edges_.begin(), s.edges_.end()), s.edges_.end());
  if (s.planes_.size() < 4) throw std::invalid_argument("polyhedron: fewer than 4 faces");
  // The two faces of each edge (a closed convex surface: every edge has two).
  s.edge_faces_.assign(s.edges_.size(), {-1, -1});
  for (std::size_t f = 0; f < s.planes_.size(); ++f) {
    const auto loop = s.face(f);
    for (std::size_t e = 0; e < loop.size(); ++e) {
      const std::array<int, 2> key{std::min(loop[e], loop[(e + 1) % loop.size()]),
                                   std::max(loop[e], loop[(e + 1) % loop.size()])};
      const auto k = static_cast<std::size_t>(std::lower_bound(s.edges_.begin(), s.edges_.end(), key) - s.edges_.begin());
      auto& two = s.edge_faces_[k];
      (two[0] < 0 ? two[0] : two[1]) = static_cast<int>(f);
    }
  }
  return out;
}

ConvexPolyhedron ConvexPolyhedron::scaled(double factor) const {
  if (!(factor > 0.0) || !std::isfinite(factor)) throw std::invalid_argument("polyhedron: scale factor must be > 0");
  ConvexPolyhedron s = *this;
  for (Vec3& v : s.vertices_) v *= factor;
  for (Plane& p : s.planes_) p.offset_m *= factor;
  const double f3 = factor * factor * factor;
  s.volume_m3_ *= f3;
  s.principal_inertia_m5_ *= f3 * factor * factor;
  s.bounding_radius_m_ *= factor;
  s.equivalent_radius_m_ *= factor;
  return s;
}

PlacedPolyhedron ConvexPolyhedron::fromFaceLoops(std::span<const Vec3> vertices, std::span<const int> faces) {
  return build(vertices, faces);
}

PlacedPolyhedron ConvexPolyhedron::fromPoints(std::span<const Vec3> points) {
  if (points.size() < 4) throw std::invalid_argument("convex hull: fewer than 4 points");
  for (const Vec3& p : points)
    if (!p.allFinite()) throw std::invalid_argument("convex hull: non-finite coordinate");
  // Centre the cloud: qhull's roundoff bounds scale with the largest coordinate.
  Vec3 mean = Vec3::Zero();
  for (const Vec3& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  std::vector<double> coords;
  coords.reserve(3 * points.size());
  for (const Vec3& p : points) coords.insert(coords.end(), {p.x() - mean.x(), p.y() - mean.y(), p.z() - mean.z()});
  const std::vector<Plane> raw = hullPlanes(coords, static_cast<int>(points.size()));
  const double scale = extent(points);
  // One face per distinct plane (qhull may leave coplanar facets unmerged); its vertices are the
  // points on the plane, sorted by angle about the face's centre.
  std::vector<Plane> planes;
  for (const Plane& p : raw) {
    bool dup = false;
    for (const Plane& q : planes)
      dup = dup || (p.normal.dot(q.normal) > 1.0 - 1e-12 && std::abs(p.offset_m - q.offset_m) <= kPlaneTol * scale);
    if (!dup) planes.push_back(p);
  }
  std::vector<Vec3> verts;
  std::vector<int> faces, on;
  for (const Plane& p : planes) {
    on.clear();
    for (std::size_t i = 0; i < points.size(); ++i) {
      const Vec3 c = points[i] - mean;
      if (std::abs(p.signedDistance(c)) <= kPlaneTol * scale) on.push_back(static_cast<int>(i));
    }
    if (on.size() < 3) continue;
    Vec3 centre = Vec3::Zero();
    for (int i : on) centre += points[static_cast<std::size_t>(i)];
    centre /= static_cast<double>(on.size());
    const Vec3 u = p.normal.unitOrthogonal(), w = p.normal.cross(u);
    std::vector<std::pair<double, int>> ang;
    for (int i : on) {
      const Vec3 r = points[static_cast<std::size_t>(i)] - centre;
      ang.emplace_back(std::atan2(r.dot(w), r.dot(u)), i);
    }
    std::sort(ang.begin(), ang.end());
    faces.push_back(static_cast<int>(ang.size()));
    for (const auto& a : ang) faces.push_back(a.second);
  }
  return build(points, faces);
}

ConvexPolyhedron ConvexPolyhedron::box(const Vec3& size_m) {
  if (!(size_m.minCoeff() > 0.0) || !size_m.allFinite()) throw std::invalid_argument("box: sizes must be > 0");
  const Vec3 h = 0.5 * size_m;
  std::vector<Vec3> v;
  for (int i = 0; i < 8; ++i) v.emplace_back((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(), (i & 4) ? h.z() : -h.z());
  // Loops counter-clockwise seen from outside: -x, +x, -y, +y, -z, +z.
  const std::vector<int> faces{4, 0, 4, 6, 2, 4, 1, 3, 7, 5, 4, 0, 1, 5, 4, 4, 2, 6, 7, 3, 4, 0, 2, 3, 1, 4, 4, 5, 7, 6};
  return build(v, faces).shape;
}

ConvexPolyhedron ConvexPolyhedron::regularTetrahedron(double edge_m) {
  if (!(edge_m > 0.0)) throw std::invalid_argument("tetrahedron: edge must be > 0");
  const double a = edge_m / (2.0 * std::sqrt(2.0));
  const std::vector<Vec3> v{{a, a, a}, {a, -a, -a}, {-a, a, -a}, {-a, -a, a}};
  return fromPoints(v).shape;
}

ConvexPolyhedron ConvexPolyhedron::regularOctahedron(double edge_m) {
  if (!(edge_m > 0.0)) throw std::invalid_argument("octahedron: edge must be > 0");
  const double a = edge_m / std::sqrt(2.0);
  const std::vector<Vec3> v{{a, 0, 0}, {-a, 0, 0}, {0, a, 0}, {0, -a, 0}, {0, 0, a}, {0, 0, -a}};
  return fromPoints(v).shape;
}

}  // namespace rocksweep::engine::shape
