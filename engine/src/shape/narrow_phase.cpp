#include <rocksweep/engine/shape/narrow_phase.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace rocksweep::engine::shape {
namespace {

// Points within this fraction of the pair's size from a cutting plane count as on it: siblings
// that share a face then overlap by exactly nothing, and cuts never make slivers below rounding.
constexpr double kOnPlane = 1e-12;

// Smallest signed distance of the body's vertices (offset by `shift`) to the plane, stopping as
// soon as one vertex is deeper than `floor`: > floor means the plane separates the body from the
// plane's owner (floor = -kOnPlane x size: siblings that share a face, as the clipping counts them).
double minDistance(std::span<const Vec3> arms, const Vec3& shift, const Plane& p, double floor) {
  double lo = std::numeric_limits<double>::infinity();
  for (const Vec3& a : arms) {
    lo = std::min(lo, p.signedDistance(a + shift));
    if (lo <= floor) break;
  }
  return lo;
}

// Support interval of a body along n (vertices offset by `shift`).
std::pair<double, double> projection(std::span<const Vec3> arms, const Vec3& shift, const Vec3& n) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const Vec3& a : arms) {
    const double t = n.dot(a + shift);
    lo = std::min(lo, t), hi = std::max(hi, t);
  }
  return {lo, hi};
}

// How far apart the projections of A (at the origin) and B (at ab) on n are: > 0 where they are
// apart, else 0. B's vertices stop as soon as its interval meets A's: the same answer as comparing
// both whole intervals (the same products, compared the same way), for a fraction of B's vertices
// when the bodies overlap.
double separation(std::span<const Vec3> a, std::span<const Vec3> b, const Vec3& ab, const Vec3& n) {
  const auto pa = projection(a, Vec3::Zero(), n);
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const Vec3& x : b) {
    const double t = n.dot(x + ab);
    lo = std::min(lo, t), hi = std::max(hi, t);
    if (!(pa.second < lo) && !(hi < pa.first)) return 0.0;
  }
  return pa.second < lo ? lo - pa.second : hi < pa.first ? pa.first - hi : 0.0;
}

// The gap an axis test found, less what the rounding of its projections can hide (a few ulp of
// the pair's extent): what the bodies must travel and turn before the axis can stop separating
// them (PolyhedralContacts::stillApart).
double axisGap(double separation_m, double extent_m) { return std::max(0.0, separation_m - 1e-12 * extent_m); }

// Whether x (relative to the body's centre) lies inside every face plane of the body by more
// than `margin`.
bool insideBy(const WorldPolyhedron& w, const Vec3& x, double margin) {
  const auto normals = w.normals();
  const auto planes = w.shape().planes();
  for (std::size_t f = 0; f < normals.size(); ++f)
    if (!(normals[f].dot(x) - planes[f].offset_m < -margin)) return false;
  return true;
}

}  // namespace

void WorldPolyhedron::set(const ConvexPolyhedron& shape, const Vec3& centre_m, const Quat& orientation) {
  shape_ = &shape;
  centre_ = centre_m;
  const Eigen::Matrix3d r = orientation.toRotationMatrix();
  const auto v = shape.vertices();
  arms_.resize(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) arms_[i] = r * v[i];
  const auto p = shape.planes();
  normals_.resize(p.size());
  for (std::size_t f = 0; f < p.size(); ++f) normals_[f] = r * p[f].normal;
}

void NarrowPhase::load(const WorldPolyhedron& body) {
  pts_.clear();
  polys_.clear();
  const ConvexPolyhedron& s = body.shape();
  const auto arms = body.arms();
  label_.clear();
  for (std::size_t f = 0; f < s.faceCount(); ++f) {
    const auto loop = s.face(f);
    polys_.push_back(
        {static_cast<std::uint32_t>(pts_.size()), static_cast<std::uint32_t>(loop.size()), 0, static_cast<std::int32_t>(f)});
    for (int i : loop) pts_.push_back(arms[static_cast<std::size_t>(i)]), label_.push_back(-1);
  }
}

// Sutherland-Hodgman on every polygon of the soup, keeping {p.signedDistance <= 0}; the points on
// the plane (kept vertices on it and edge crossings) close the cut with one new polygon.
bool NarrowPhase::clip(const Plane& p, double eps, std::int32_t label) {
  const std::size_t n = pts_.size();
  dist_.resize(n);
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (std::size_t k = 0; k < n; ++k) {
    dist_[k] = p.signedDistance(pts_[k]);
    lo = std::min(lo, dist_[k]), hi = std::max(hi, dist_[k]);
  }
  if (lo >= -eps) return false;  // nothing strictly inside: at most a film of zero volume
  if (hi <= eps) return true;    // nothing outside: the plane does not cut
  next_pts_.clear();
  next_label_.clear();
  next_polys_.clear();
  cap_.clear();
  for (const Poly& poly : polys_) {
    const auto begin = static_cast<std::uint32_t>(next_pts_.size());
    for (std::uint32_t k = 0; k < poly.count; ++k) {
      const std::uint32_t a = poly.begin + k, b = poly.begin + (k + 1) % poly.count;
      const double da = dist_[a], db = dist_[b];
      // Each kept point carries the label of its outgoing edge: the old edge's, or this cut's
      // where the edge runs on the plane to the next point kept (a point leaving the inside).
      if (da <= eps) {
        next_pts_.push_back(pts_[a]);
        next_label_.push_back(da >= -eps && db > eps ? label : label_[a]);
        if (da >= -eps) cap_.push_back(pts_[a]);
      }
      if ((da < -eps && db > eps) || (da > eps && db < -eps)) {
        const Vec3 x = pts_[a] + (da / (da - db)) * (pts_[b] - pts_[a]);
        next_pts_.push_back(x);
        next_label_.push_back(da < -eps ? label : label_[a]);
        cap_.push_back(x);
      }
    }
    const auto count = static_cast<std::uint32_t>(next_pts_.size()) - begin;
    if (count >= 3) {
      next_polys_.push_back({begin, count, poly.owner, poly.face});
    } else {
      next_pts_.resize(begin);
      next_label_.resize(begin);
    }
  }
  // The cut polygon: its points sorted by angle about their mean, counter-clockwise about the
  // outward normal p.normal; duplicates (a crossing found from both faces of an edge) dropped.
  if (cap_.size() >= 3) {
    Vec3 c = Vec3::Zero();
    for (const Vec3& x : cap_) c += x;
    c /= static_cast<double>(cap_.size());
    const Vec3 u = p.normal.unitOrthogonal(), w = p.normal.cross(u);
    order_.clear();
    for (std::size_t k = 0; k < cap_.size(); ++k) {
      const Vec3 r = cap_[k] - c;
      order_.emplace_back(std::atan2(r.dot(w), r.dot(u)), static_cast<int>(k));
    }
    std::sort(order_.begin(), order_.end());
    const auto begin = static_cast<std::uint32_t>(next_pts_.size());
    const double merge2 = 100.0 * eps * eps;
    for (const auto& o : order_) {
      const Vec3& x = cap_[static_cast<std::size_t>(o.second)];
      if (next_pts_.size() > begin && (next_pts_.back() - x).squaredNorm() <= merge2) continue;
      next_pts_.push_back(x);
    }
    while (next_pts_.size() > begin + 1 && (next_pts_.back() - next_pts_[begin]).squaredNorm() <= merge2) next_pts_.pop_back();
    const auto count = static_cast<std::uint32_t>(next_pts_.size()) - begin;
    if (count >= 3)
      next_polys_.push_back({begin, count, 1, -1});
    else
      next_pts_.resize(begin);
    next_label_.resize(next_pts_.size(), -1);  // the cut's own edges: not needed (owner 1)
  }
  pts_.swap(next_pts_);
  label_.swap(next_label_);
  polys_.swap(next_polys_);
  return polys_.size() >= 4;
}

// Volume, first moment and vector areas of the closed soup by the divergence theorem (tetrahedral
// fan from its first point, as in mass_properties.cpp).
NarrowPhase::Integrals NarrowPhase::integrate() {
  Integrals out;
  poly_area_.clear();
  if (pts_.empty()) return out;
  const Vec3 o = pts_[0];
  for (const Poly& poly : polys_) {
    const Vec3 a = pts_[poly.begin] - o;
    Vec3 area = Vec3::Zero(), moment = Vec3::Zero();
    for (std::uint32_t j = 1; j + 1 < poly.count; ++j) {
      const Vec3 b = pts_[poly.begin + j] - o, c = pts_[poly.begin + j + 1] - o;
      const Vec3 bxc = (b - a).cross(c - a);
      area += bxc;
      moment += ((a + b + c) / 3.0).cross(bxc);
      const double vt = a.dot(b.cross(c)) / 6.0;
      out.volume += vt;
      out.first += vt * (a + b + c) / 4.0;
    }
    out.area[poly.owner] += 0.5 * area;
    out.moment[poly.owner] += 0.5 * (moment + o.cross(area));
    poly_area_.push_back(0.5 * area);
  }
  out.first += out.volume * o;
  return out;
}

ContactGeometry NarrowPhase::finish(const Integrals& in, const Vec3& fallback, const Vec3& origin) const {
  ContactGeometry g;
  if (!(in.volume > 0.0)) return g;
  g.touching = true;
  g.volume_m3 = in.volume;
  g.point_m = origin + in.first / in.volume;
  const Vec3 s = in.area[0] - in.area[1];  // both estimate the clipped body's side: 2 S
  const double sn = s.norm();
  g.area_m2 = 0.5 * sn;
  auto thickness = [&](const Vec3& n) {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const Vec3& x : pts_) {
      const double t = n.dot(x);
      lo = std::min(lo, t), hi = std::max(hi, t);
    }
    return hi - lo;
  };
  // A vector area below 1e-9 of the overlap's own surface scale: one body is inside the other.
  const double scale2 = std::cbrt(in.volume * in.volume);
  if (sn > 1e-9 * scale2) {
    g.normal = s / sn;
  } else {
    g.normal = fallback;
    g.deep = true;
  }
  // S alone tilts by O(depth/size) when the faces are offset (the overlap's side walls all add to
  // it), and the thickness along a tilted normal picks up the lateral extent: so the thinnest of S
  // and I's own face normals is taken.
  g.depth_m = thickness(g.normal);
  // Candidates: the faces of I with at least 5 % of its largest face's area (the side walls of a
  // face-on-face slab are thin and never the thinnest direction).
  double largest = 0.0;
  for (const Vec3& a : poly_area_) largest = std::max(largest, a.squaredNorm());
  for (const Vec3& a : poly_area_) {
    const double an = a.norm();
    if (!(an * an > 0.0025 * largest)) continue;
    const Vec3 n = a / an;
    const double t = thickness(n);
    if (t < g.depth_m) g.depth_m = t, g.normal = n.dot(g.normal) >= 0.0 ? n : Vec3(-n);
  }
  g.setSinglePoint(g.depth_m);
  return g;
}

ContactGeometry NarrowPhase::polyhedronHalfSpace(const WorldPolyhedron& a, const Plane& solid) {
  const Vec3& c = a.centre_m();
  const Plane local{solid.normal, solid.offset_m - solid.normal.dot(c)};  // frame at A's centre
  if (local.signedDistance(Vec3::Zero()) >= a.boundingRadius_m()) return {};
  ContactGeometry g;
  Vec3 moment = Vec3::Zero();
  for (const Vec3& x : a.arms()) {
    const double d = -local.signedDistance(x);
    if (d <= 0.0) continue;
    const double r = std::sqrt(d), d32 = d * r;
    g.sum_depth_1_2 += r, g.sum_depth_3_2 += d32, g.sum_depth_5_2 += d * d32;
    moment += d32 * (x + 0.5 * d * solid.normal);
    g.depth_m = std::max(g.depth_m, d);
  }
  if (!(g.sum_depth_3_2 > 0.0)) return {};
  g.touching = true;
  g.normal = -solid.normal;
  g.point_m = c + moment / g.sum_depth_3_2;
  return g;
}

namespace {
Vec3 edgeVector(const WorldPolyhedron& w, const std::array<int, 2>& ed) {
  return w.arms()[static_cast<std::size_t>(ed[1])] - w.arms()[static_cast<std::size_t>(ed[0])];
}

// Whether the cross product of A's edge da and B's edge db separates A from B (at ab); if it does,
// it is cached with its gap.
bool cacheSeparatingAxis(const WorldPolyhedron& a, const WorldPolyhedron& b, const Vec3& ab, const Vec3& da, const Vec3& db,
                         double extent_m, SeparationCache& cache) {
  const Vec3 n = da.cross(db);
  const double nn = n.norm();
  if (!(nn > 1e-12 * da.norm() * db.norm())) return false;
  const double gap = separation(a.arms(), b.arms(), ab, n / nn);
  if (!(gap > 0.0)) return false;
  cache.kind = SeparationCache::kAxis;
  cache.axis = n / nn;
  cache.gap_m = axisGap(gap, extent_m);
  return true;
}
}  // namespace

bool NarrowPhase::edgeAxis(const WorldPolyhedron& a, const WorldPolyhedron& b, const Vec3& ab, std::span<const int> ea,
                           std::span<const int> eb, double extent_m, SeparationCache& cache) {
  const auto edges_a = a.shape().edges(), edges_b = b.shape().edges();
  for (int i : ea) {
    const Vec3 da = edgeVector(a, edges_a[static_cast<std::size_t>(i)]);
    for (int j : eb)
      if (cacheSeparatingAxis(a, b, ab, da, edgeVector(b, edges_b[static_cast<std::size_t>(j)]), extent_m, cache)) return true;
  }
  return false;
}

bool NarrowPhase::minkowskiEdgeAxis(const WorldPolyhedron& a, const WorldPolyhedron& b, const Vec3& ab, double extent_m,
                                    SeparationCache& cache) {
  const auto ea = a.shape().edges(), eb = b.shape().edges();
  const auto fa = a.shape().edgeFaces(), fb = b.shape().edgeFaces();
  const auto na = a.normals(), nb = b.normals();
  for (std::size_t i = 0; i < ea.size(); ++i) {
    if (fa[i][1] < 0) continue;  // (an edge of one face: a body merged from near-duplicate points)
    // A's edge: the arc between its faces' normals u1, u2 on the Gauss map; B's (of -B): -v1, -v2.
    const Vec3& u1 = na[static_cast<std::size_t>(fa[i][0])];
    const Vec3& u2 = na[static_cast<std::size_t>(fa[i][1])];
    const Vec3 u21 = u2.cross(u1);
    const Vec3 da = edgeVector(a, ea[i]);
    for (std::size_t j = 0; j < eb.size(); ++j) {
      if (fb[j][1] < 0) continue;
      const Vec3 c = -nb[static_cast<std::size_t>(fb[j][0])], d = -nb[static_cast<std::size_t>(fb[j][1])];
      const Vec3 dc = d.cross(c);
      const double cba = c.dot(u21), dba = d.dot(u21), adc = u1.dot(dc), bdc = u2.dot(dc);
      if (!(cba * dba < 0.0 && adc * bdc < 0.0 && cba * bdc > 0.0)) continue;  // the arcs do not cross
      if (cacheSeparatingAxis(a, b, ab, da, edgeVector(b, eb[j]), extent_m, cache)) return true;
    }
  }
  return false;
}

ContactGeometry NarrowPhase::polyhedronPolyhedron(const WorldPolyhedron& a, const WorldPolyhedron& b, SeparationCache& cache,
                                                  const Vec3* witness_m) {
  cache.gap_m = 0.0;
  const Vec3 ab = b.centre_m() - a.centre_m();
  const double ra = a.boundingRadius_m(), rb = b.boundingRadius_m();
  if (ab.squaredNorm() >= (ra + rb) * (ra + rb)) return {};
  const double floor = -kOnPlane * (ra + rb);  // a shared face separates (the clipping agrees)
  // The last separating face, tried first with the other body's vertices.
  if (cache.kind == SeparationCache::kFaceOfA && static_cast<std::size_t>(cache.face) < a.normals().size()) {
    const double m = minDistance(b.arms(), ab, a.planeAt(static_cast<std::size_t>(cache.face), a.centre_m()), floor);
    if (m > floor) return cache.gap_m = m - floor, ContactGeometry{};
  } else if (cache.kind == SeparationCache::kFaceOfB && static_cast<std::size_t>(cache.face) < b.normals().size()) {
    const double m = minDistance(a.arms(), -ab, b.planeAt(static_cast<std::size_t>(cache.face), b.centre_m()), floor);
    if (m > floor) return cache.gap_m = m - floor, ContactGeometry{};
  } else if (cache.kind == SeparationCache::kAxis) {
    const double gap = separation(a.arms(), b.arms(), ab, cache.axis);
    if (gap > 0.0) return cache.gap_m = axisGap(gap, ab.norm() + ra + rb), ContactGeometry{};
  }
  cache.kind = SeparationCache::kNone;
  // A point inside both bodies by far more than the rounding of any test below (1e-9 of the pair's
  // size against ~1e-15) proves that no face of either body and no axis separates them: their
  // projections on any direction share the point's. The separation tests are then skipped; what
  // follows is unchanged, so the contact is bit for bit the one without the witness.
  const double witness_margin = 1e-9 * (ra + rb);
  const bool overlap_proved = witness_m && insideBy(a, *witness_m - a.centre_m(), witness_margin) &&
                              insideBy(b, *witness_m - b.centre_m(), witness_margin);
  // The smaller body is clipped by the larger one's planes (fewer points, and the large body's
  // planes are few compared with the small body's size: 100:1 pairs stay exact).
  const bool a_small = ra <= rb;
  const WorldPolyhedron& small = a_small ? a : b;
  const WorldPolyhedron& large = a_small ? b : a;
  const Vec3 origin = small.centre_m();
  const Vec3 to_large = large.centre_m() - origin;
  const double rs = small.boundingRadius_m(), rl = large.boundingRadius_m();
  const auto small_kind = a_small ? SeparationCache::kFaceOfA : SeparationCache::kFaceOfB;
  const auto large_kind = a_small ? SeparationCache::kFaceOfB : SeparationCache::kFaceOfA;
  // Faces of the small body against the large body's vertices (bounding sphere first).
  for (std::size_t f = 0; !overlap_proved && f < small.normals().size(); ++f) {
    const Plane p = small.planeAt(f, origin);
    const double dc = p.signedDistance(to_large);
    double m = dc - rl;  // a lower bound on the large body's distance from the plane
    if (m > 0.0 || (dc + rl > floor && (m = minDistance(large.arms(), to_large, p, floor)) > floor)) {
      cache = {small_kind, static_cast<std::int32_t>(f)};
      cache.gap_m = m - floor;
      return {};
    }
  }
  // Edge against edge: the cross products of the edges at each body's vertices closest to the
  // other (within 2 % of r_b of its support along the centre line, at most 8 edges each): a few axes that catch most
  // pairs no face separates before paying for a clip, and are cached like a face.
  if (!overlap_proved) {
    const Vec3 u = ab.normalized();
    auto nearEdges = [](const WorldPolyhedron& w, const Vec3& dir, double tol, std::vector<int>& out) {
      const auto arms = w.arms();
      double best = -std::numeric_limits<double>::infinity();
      for (const Vec3& x : arms) best = std::max(best, dir.dot(x));
      out.clear();
      const auto edges = w.shape().edges();
      for (std::size_t e = 0; e < edges.size() && out.size() < 8; ++e)
        if (dir.dot(arms[static_cast<std::size_t>(edges[e][0])]) >= best - tol ||
            dir.dot(arms[static_cast<std::size_t>(edges[e][1])]) >= best - tol)
          out.push_back(static_cast<int>(e));
    };
    nearEdges(a, u, 0.02 * ra, near_a_);
    nearEdges(b, -u, 0.02 * rb, near_b_);
    if (edgeAxis(a, b, ab, near_a_, near_b_, ab.norm() + ra + rb, cache)) return {};
  }
  // The large body's faces that cut the small body's bounding sphere, deepest cut first.
  cuts_.clear();
  for (std::size_t f = 0; f < large.normals().size(); ++f) {
    const double dc = large.planeAt(f, origin).signedDistance(Vec3::Zero());
    if (dc >= rs) {
      cache = {large_kind, static_cast<std::int32_t>(f)};
      cache.gap_m = dc - rs - floor;  // every vertex of the small body is at least dc - rs above
      return {};
    }
    if (dc > -rs) cuts_.emplace_back(-dc, static_cast<int>(f));
  }
  std::sort(cuts_.begin(), cuts_.end());
  load(small);
  const double eps = kOnPlane * (rs + rl);
  // Apart after all, though no face and no near edges' axis showed it (nearly always an edge axis
  // the near edges missed): that axis, found among all edge pairs, is tested first next time (or
  // skipped while its gap stands) instead of clipping again every step.
  const auto axisFound = [&] {
    if (overlap_proved) return false;  // (not expected: the witness is inside both)
    return minkowskiEdgeAxis(a, b, ab, ab.norm() + ra + rb, cache);
  };
  for (const auto& o : cuts_) {
    if (!clip(large.planeAt(static_cast<std::size_t>(o.second), origin), eps, o.second)) {
      if (!axisFound()) cache = {large_kind, o.second};
      return {};
    }
  }
  const Vec3 fallback = ab.squaredNorm() > 0.0 ? Vec3(ab.normalized()) : Vec3::UnitZ();
  const Integrals in = integrate();
  ContactGeometry g = finish(in, a_small ? fallback : Vec3(-fallback), origin);
  if (!a_small) g.normal = -g.normal;
  if (!g.touching) return axisFound(), g;
  if (!g.deep) volumeDepth(in, small, large, g);
  if (g.has_volume_depth) {
    // Gradient as the large body moves; B's is the opposite when B is the small one (h depends
    // on the relative pose only, turns taken about the same point).
    if (!a_small) {
      g.volume_depth_grad_x = -g.volume_depth_grad_x;
      g.volume_depth_grad_theta = -g.volume_depth_grad_theta;
    }
    const double gn = g.volume_depth_grad_x.norm();
    if (gn > 0.0) g.normal = -g.volume_depth_grad_x / gn;  // h falls fastest as B moves along it
  } else {
    // The sign: A -> B is the direction along which the bodies overlap least (A's far side minus
    // B's near side); the overlap's vector areas can point the other way for a thin sliver
    // (engine 0.7.0: a reversed normal pulled a 2 kg pair together from 14 J to 3.8 kJ).
    const auto pa = projection(a.arms(), Vec3::Zero(), g.normal);
    const auto pb = projection(b.arms(), ab, g.normal);
    if (pb.second - pa.first < pa.second - pb.first) g.normal = -g.normal;
  }
  return g;
}

void NarrowPhase::volumeDepth(const Integrals& in, const WorldPolyhedron& small, const WorldPolyhedron& large,
                              ContactGeometry& g) const {
  // Frame at the small body's centre (pts_ are there). The large body moves by dx and turns by
  // dtheta about that centre. dV = S_L . dx + M_L . dtheta over the large body's part of I's
  // surface (Feng, Han & Owen 2012). |S| with S = S_small = sum_f n_f A_f over the small body's
  // faces: each piece A_f = f cut by the large body's planes grows, across an edge on plane g of
  // in-plane outward normal m, by (n_g . v(x)) / (n_g . m) per unit length (v: the plane's
  // velocity at x, linear along the edge: its value at the middle).
  const Vec3& s_small = in.area[0];
  const double s_norm = s_small.norm();
  if (!(s_norm > 0.0)) return;
  const Vec3 s_hat = s_small / s_norm;
  Vec3 grad_x = Vec3::Zero(), grad_theta = Vec3::Zero();  // of |S|
  const auto small_normals = small.normals();
  const auto large_normals = large.normals();
  for (const Poly& poly : polys_) {
    if (poly.owner != 0) continue;
    const Vec3& nf = small_normals[static_cast<std::size_t>(poly.face)];
    const double sf = s_hat.dot(nf);
    for (std::uint32_t k = 0; k < poly.count; ++k) {
      const std::int32_t lab = label_[poly.begin + k];
      if (lab < 0) continue;
      const Vec3& p = pts_[poly.begin + k];
      const Vec3& q = pts_[poly.begin + (k + 1) % poly.count];
      const Vec3 e = q - p;
      const Vec3& ng = large_normals[static_cast<std::size_t>(lab)];
      const double c = ng.dot(e.cross(nf));   // |e| (n_g . m)
      if (!(c > 1e-12 * e.norm())) continue;  // the planes (nearly) parallel: no edge of P_f there
      const double w = sf * e.squaredNorm() / c;
      grad_x += w * ng;
      grad_theta += w * (0.5 * (p + q)).cross(ng);
    }
  }
  const double v = in.volume;
  g.has_volume_depth = true;
  g.volume_depth_m = 2.0 * v / s_norm;
  // h = 2 V / |S|: dh = 2 (dV / |S| - V d|S| / |S|^2).
  const double a = 2.0 / s_norm, b = 2.0 * v / (s_norm * s_norm);
  g.volume_depth_grad_x = a * in.area[1] - b * grad_x;
  g.volume_depth_grad_theta = a * in.moment[1] - b * grad_theta;
  g.gradient_origin_m = small.centre_m();
}

ContactGeometry NarrowPhase::polyhedronSphere(const WorldPolyhedron& a, const Vec3& centre_m, double radius_m) {
  const Vec3 c = centre_m - a.centre_m();  // sphere centre in A's local frame
  const double ra = a.boundingRadius_m();
  if (c.squaredNorm() >= (ra + radius_m) * (ra + radius_m)) return {};
  const ConvexPolyhedron& s = a.shape();
  const auto arms = a.arms();
  const auto normals = a.normals();
  std::size_t f_max = 0;
  double d_max = -std::numeric_limits<double>::infinity();
  for (std::size_t f = 0; f < normals.size(); ++f) {
    const double d = normals[f].dot(c) - s.planes()[f].offset_m;
    if (d > d_max) d_max = d, f_max = f;
  }
  if (d_max >= radius_m) return {};
  Vec3 surface = c;        // closest point of A's surface (local frame)
  Vec3 n = Vec3::UnitZ();  // from A to the sphere
  double dist;             // signed distance of the centre to A (< 0 inside)
  if (d_max <= 0.0) {
    n = normals[f_max];
    dist = d_max;
    surface = c - d_max * n;
  } else {
    // Outside: a face whose plane the centre is above and whose polygon holds the projection is
    // the closest feature of a convex body; otherwise the closest point lies on an edge.
    dist = std::numeric_limits<double>::infinity();
    bool on_face = false;
    for (std::size_t f = 0; f < normals.size() && !on_face; ++f) {
      const double d = normals[f].dot(c) - s.planes()[f].offset_m;
      if (d <= 0.0) continue;
      const Vec3 p = c - d * normals[f];
      const auto loop = s.face(f);
      bool inside = true;
      for (std::size_t k = 0; k < loop.size() && inside; ++k) {
        const Vec3& u = arms[static_cast<std::size_t>(loop[k])];
        const Vec3& v = arms[static_cast<std::size_t>(loop[(k + 1) % loop.size()])];
        inside = (v - u).cross(p - u).dot(normals[f]) >= 0.0;
      }
      if (inside) on_face = true, dist = d, surface = p;
    }
    if (!on_face) {
      for (const auto& e : s.edges()) {
        const Vec3& u = arms[static_cast<std::size_t>(e[0])];
        const Vec3 uv = arms[static_cast<std::size_t>(e[1])] - u;
        const double t = std::clamp((c - u).dot(uv) / uv.squaredNorm(), 0.0, 1.0);
        const Vec3 p = u + t * uv;
        const double d = (c - p).norm();
        if (d < dist) dist = d, surface = p;
      }
    }
    if (dist >= radius_m) return {};
    n = (c - surface) / dist;
  }
  ContactGeometry g;
  g.touching = true;
  g.normal = n;
  g.depth_m = radius_m - dist;
  g.point_m = a.centre_m() + 0.5 * (surface + (c - radius_m * n));
  g.setSinglePoint(g.depth_m);
  return g;
}

}  // namespace rocksweep::engine::shape
