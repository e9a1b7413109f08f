// Micro-benchmark of the polyhedral contact kernels (engine/src/shape) against a sphere pair in the
// same run: ns per call on voro++ Laguerre-like cells (10-40 faces). Optional: libccd's MPR and
// GJK+EPA on the same touching pairs (built when libccd-dev is installed; not a project dependency).
// Run: build/bench/rocksweep_polyhedra_bench [pairs=200]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <random>
#include <vector>

#include <voro++/voro++.hh>

#include <rocksweep/engine/material.hpp>
#include <rocksweep/engine/shape/convex_polyhedron.hpp>
#include <rocksweep/engine/shape/narrow_phase.hpp>
#include <rocksweep/engine/shape/polyhedral_contact_law.hpp>

#ifdef ROCKSWEEP_BENCH_LIBCCD
#include <ccd/ccd.h>
#endif

using namespace rocksweep::engine;
using namespace rocksweep::engine::shape;

namespace {

// Cells of a random Voronoi tessellation with 10-40 faces, as polyhedra of unit-ish size.
std::vector<ConvexPolyhedron> laguerreCells(std::size_t count, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  voro::container con(0, 1, 0, 1, 0, 1, 4, 4, 4, false, false, false, 8);
  for (int i = 0; i < 400; ++i) con.put(i, u(rng), u(rng), u(rng));
  std::vector<ConvexPolyhedron> out;
  voro::c_loop_all loop(con);
  voro::voronoicell cell;
  std::vector<double> xyz;
  std::vector<int> fv;
  if (loop.start()) do {
      if (!con.compute_cell(cell, loop)) continue;
      const int f = cell.number_of_faces();
      if (f < 10 || f > 40) continue;
      double x, y, z;
      loop.pos(x, y, z);
      cell.vertices(x, y, z, xyz);
      cell.face_vertices(fv);
      std::vector<Vec3> v;
      for (std::size_t k = 0; k < xyz.size(); k += 3) v.emplace_back(xyz[k], xyz[k + 1], xyz[k + 2]);
      out.push_back(ConvexPolyhedron::fromFaceLoops(v, fv).shape);
    } while (loop.inc() && out.size() < count);
  return out;
}

ConvexPolyhedron scaled(const ConvexPolyhedron& s, double k) {
  std::vector<Vec3> v;
  for (const Vec3& x : s.vertices()) v.push_back(k * x);
  std::vector<int> f;
  for (std::size_t i = 0; i < s.faceCount(); ++i) {
    f.push_back(static_cast<int>(s.face(i).size()));
    for (int j : s.face(i)) f.push_back(j);
  }
  return ConvexPolyhedron::fromFaceLoops(v, f).shape;
}

Quat randomRotation(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  return Quat(g(rng), g(rng), g(rng), g(rng)).normalized();
}

struct Pair {
  WorldPolyhedron a, b;
};

// B placed along a random direction where the overlap is `fraction` of the smaller volume
// (bisection on the distance); `gap` > 0 instead moves it that fraction of r_b beyond touching.
Pair place(const ConvexPolyhedron& sa, const ConvexPolyhedron& sb, double fraction, double gap, std::mt19937_64& rng) {
  NarrowPhase np;
  const Quat qa = randomRotation(rng), qb = randomRotation(rng);
  std::normal_distribution<double> g(0.0, 1.0);
  const Vec3 dir = Vec3(g(rng), g(rng), g(rng)).normalized();
  const double vmin = std::min(sa.volume_m3(), sb.volume_m3());
  double lo = 0.0, hi = sa.boundingRadius_m() + sb.boundingRadius_m();
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    SeparationCache c;
    const ContactGeometry cg =
        np.polyhedronPolyhedron(WorldPolyhedron(sa, Vec3::Zero(), qa), WorldPolyhedron(sb, mid * dir, qb), c);
    (cg.volume_m3 > fraction * vmin ? lo : hi) = mid;
  }
  const double d = gap > 0.0 ? hi + gap * std::min(sa.boundingRadius_m(), sb.boundingRadius_m()) : hi;
  return {WorldPolyhedron(sa, Vec3::Zero(), qa), WorldPolyhedron(sb, d * dir, qb)};
}

// Median over 5 runs of the time per call, ns; `body` runs all items once and returns a checksum.
double nsPerCall(std::size_t items, const std::function<double()>& body) {
  std::vector<double> t;
  double sink = 0.0;
  int reps = 1;
  for (;;) {  // enough repetitions for >= 20 ms per run
    const auto t0 = std::chrono::steady_clock::now();
    for (int r = 0; r < reps; ++r) sink += body();
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (s > 0.02) break;
    reps *= 2;
  }
  for (int k = 0; k < 5; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    for (int r = 0; r < reps; ++r) sink += body();
    t.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() * 1e9 /
                (static_cast<double>(reps) * static_cast<double>(items)));
  }
  if (sink == 12345.678) std::puts("");  // keep the work
  std::sort(t.begin(), t.end());
  return t[2];
}

#ifdef ROCKSWEEP_BENCH_LIBCCD
void support(const void* obj, const ccd_vec3_t* dir, ccd_vec3_t* out) {
  const auto* w = static_cast<const WorldPolyhedron*>(obj);
  const Vec3 d(dir->v[0], dir->v[1], dir->v[2]);
  double best = -1e300;
  Vec3 arg = Vec3::Zero();
  for (const Vec3& a : w->arms())
    if (a.dot(d) > best) best = a.dot(d), arg = a;
  const Vec3 p = w->centre_m() + arg;
  out->v[0] = p.x(), out->v[1] = p.y(), out->v[2] = p.z();
}
void centre(const void* obj, ccd_vec3_t* out) {
  const Vec3& c = static_cast<const WorldPolyhedron*>(obj)->centre_m();
  out->v[0] = c.x(), out->v[1] = c.y(), out->v[2] = c.z();
}
#endif

}  // namespace

int main(int argc, char** argv) {
  const std::size_t n = argc > 1 ? static_cast<std::size_t>(std::atoi(argv[1])) : 200;
  std::mt19937_64 rng(2024);
  const std::vector<ConvexPolyhedron> cells = laguerreCells(60, rng);
  double faces = 0.0, verts = 0.0;
  for (const auto& c : cells) faces += static_cast<double>(c.faceCount()), verts += static_cast<double>(c.vertices().size());
  std::vector<ConvexPolyhedron> tiny;  // 1:100 copies for the size-ratio case
  for (std::size_t k = 0; k < 10; ++k) tiny.push_back(scaled(cells[k], 0.01));
  std::vector<Pair> touching, skin, ratio100;
  for (std::size_t k = 0; k < n; ++k) {
    const auto& a = cells[k % cells.size()];
    const auto& b = cells[(k * 7 + 3) % cells.size()];
    touching.push_back(place(a, b, 0.001 + 0.009 * static_cast<double>(k % 10) / 9.0, 0.0, rng));
    skin.push_back(place(a, b, 0.0, 0.05, rng));  // 5 % of r_b beyond first touch
    ratio100.push_back(place(a, tiny[k % tiny.size()], 0.005, 0.0, rng));
  }
  std::vector<Vec3> sx(2 * n);
  std::vector<double> sr(2 * n);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (std::size_t k = 0; k < n; ++k) {  // sphere pairs overlapping by 0.1-1 % of the radius
    sr[2 * k] = 0.1 + 0.1 * u(rng), sr[2 * k + 1] = 0.1 + 0.1 * u(rng);
    const Vec3 dir = Vec3(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5).normalized();
    sx[2 * k] = Vec3::Zero();
    sx[2 * k + 1] = (sr[2 * k] + sr[2 * k + 1]) * (1.0 - 0.001 - 0.009 * u(rng)) * dir;
  }
  Material rock;
  rock.youngs_modulus_Pa = 52e9, rock.poisson_ratio = 0.25, rock.density_kg_m3 = 2930;
  const PolyhedralHertzLaw law(makePairCoefficients(rock, rock, 0.5, 0.5, 0.0));
  BodyState ba, bb;
  ba.inv_mass_1_kg = bb.inv_mass_1_kg = 1.0 / 50.0;
  ba.inv_inertia_world = bb.inv_inertia_world = Eigen::Matrix3d::Identity();
  bb.velocity_m_s = Vec3(0.0, 0.0, -1.0);
  NarrowPhase np;
  std::vector<SeparationCache> cache(n);

  const double sphere = nsPerCall(n, [&] {
    double s = 0.0;
    for (std::size_t k = 0; k < n; ++k) {
      const Vec3 d = sx[2 * k + 1] - sx[2 * k];
      const double rs = sr[2 * k] + sr[2 * k + 1], d2 = d.squaredNorm();
      if (d2 >= rs * rs) continue;
      const double dist = std::sqrt(d2);
      ContactGeometry g;
      g.touching = true, g.normal = d / dist, g.depth_m = rs - dist;
      g.point_m = sx[2 * k] + (sr[2 * k] - 0.5 * g.depth_m) * g.normal;
      g.setSinglePoint(g.depth_m);
      ba.centre_m = sx[2 * k], bb.centre_m = sx[2 * k + 1];
      s += law.respond(g, sr[2 * k] * sr[2 * k + 1] / rs, ba, bb, Vec3::Zero(), 1e-6, true).force_on_b_N.z();
    }
    return s;
  });
  // The engine's sphere pair arithmetic (contact/sphere_kernels.cpp: Hertz, Mindlin with history, Coulomb,
  // damping), written out as the reference the engine's step loop pays per touching pair.
  const PairCoefficients pcs = law.coefficients();
  std::vector<Vec3> hist(n, Vec3::Zero());
  const double sphere_engine = nsPerCall(n, [&] {
    double s = 0.0;
    for (std::size_t k = 0; k < n; ++k) {
      const Vec3 d = sx[2 * k + 1] - sx[2 * k];
      const double ri = sr[2 * k], rj = sr[2 * k + 1], rs = ri + rj, d2 = d.squaredNorm();
      if (d2 >= rs * rs) continue;
      const double dist = std::sqrt(d2);
      const Vec3 nrm = d * (1.0 / dist);
      const double delta = rs - dist, r_eff = ri * rj / rs, m_eff = 25.0;
      const double sqrt_rd = std::sqrt(r_eff * delta);
      const double sn = 2.0 * pcs.e_star_Pa * sqrt_rd, f_el = (2.0 / 3.0) * sn * delta;
      const Vec3 vrel = bb.velocity_m_s;
      const double vn = vrel.dot(nrm), cn = pcs.damping_factor * std::sqrt(sn * m_eff), fn = f_el - cn * vn;
      const Vec3 vt = vrel - vn * nrm;
      const double st = 8.0 * pcs.g_star_Pa * sqrt_rd, ct = cn * pcs.tangential_damping_ratio;
      Vec3 ht = hist[k] - hist[k].dot(nrm) * nrm + vt * 1e-6;
      const double ft_max = pcs.friction * std::max(fn, 0.0);
      Vec3 fs = -st * ht, ftd = -ct * vt;
      if (fs.squaredNorm() > ft_max * ft_max) ht *= ft_max / fs.norm(), fs = -st * ht, ftd.setZero();
      hist[k] = ht;
      s += (fn * nrm + fs + ftd).z();
    }
    return s;
  });
  const double sphere_sep = nsPerCall(n, [&] {
    double s = 0.0;
    for (std::size_t k = 0; k < n; ++k) {
      const Vec3 d = sx[2 * k + 1] - sx[2 * k] + Vec3(1.0, 0, 0);
      const double rs = sr[2 * k] + sr[2 * k + 1];
      s += d.squaredNorm() >= rs * rs ? 1.0 : 0.0;
    }
    return s;
  });
  auto pairKernel = [&](std::vector<Pair>& pairs, bool with_law, bool keep_cache) {
    return nsPerCall(n, [&, with_law, keep_cache] {
      double s = 0.0;
      for (std::size_t k = 0; k < n; ++k) {
        if (!keep_cache) cache[k] = {};
        const ContactGeometry g = np.polyhedronPolyhedron(pairs[k].a, pairs[k].b, cache[k]);
        s += g.depth_m;
        if (with_law && g.touching) {
          ba.centre_m = pairs[k].a.centre_m(), bb.centre_m = pairs[k].b.centre_m();
          s += law.respond(g, 0.3, ba, bb, Vec3::Zero(), 1e-6, true).force_on_b_N.z();
        }
      }
      return s;
    });
  };
  const double poly_touch = pairKernel(touching, false, false);
  const double poly_touch_law = pairKernel(touching, true, false);
  const double poly_skin_cold = pairKernel(skin, false, false);
  const double poly_skin_warm = pairKernel(skin, false, true);
  int by_face = 0, by_axis = 0;
  for (const auto& c : cache)
    by_face += c.kind == SeparationCache::kFaceOfA || c.kind == SeparationCache::kFaceOfB,
        by_axis += c.kind == SeparationCache::kAxis;
  const double poly_ratio = pairKernel(ratio100, false, false);
  const Plane ground{Vec3::UnitZ(), 0.0};
  std::vector<WorldPolyhedron> on_ground;
  for (std::size_t k = 0; k < n; ++k) {
    const auto& c = cells[k % cells.size()];
    const Quat q = randomRotation(rng);
    const WorldPolyhedron w(c, Vec3::Zero(), q);
    double lo = 0.0;
    for (const Vec3& a : w.arms()) lo = std::min(lo, a.z());
    on_ground.emplace_back(c, Vec3(0, 0, -lo - 0.003 * c.boundingRadius_m()), q);  // 0.3 % of r_b deep
  }
  const double poly_ground = nsPerCall(n, [&] {
    double s = 0.0;
    for (const auto& w : on_ground) s += np.polyhedronHalfSpace(w, ground).depth_m;
    return s;
  });
  const double poly_sphere = nsPerCall(n, [&] {
    double s = 0.0;
    for (std::size_t k = 0; k < n; ++k) {
      const WorldPolyhedron& w = touching[k].a;
      const Vec3 c = w.centre_m() + (w.boundingRadius_m() * 0.9 + 0.05) * Vec3(1, 0.3, -0.2).normalized();
      s += np.polyhedronSphere(w, c, 0.1).depth_m;
    }
    return s;
  });
  std::vector<Pair> moved = touching;
  const double pose = nsPerCall(n, [&] {
    double s = 0.0;
    for (std::size_t k = 0; k < n; ++k) {
      moved[k].a.set(moved[k].a.shape(), moved[k].a.centre_m(),
                     Quat(Eigen::AngleAxisd(0.1 * static_cast<double>(k), Vec3::UnitZ())));
      s += moved[k].a.arms()[0].x();
    }
    return s;
  });
  std::printf("polyhedra micro-benchmark: %zu pairs of %zu voro++ cells (mean %.1f faces, %.1f vertices)\n", n, cells.size(),
              faces / static_cast<double>(cells.size()), verts / static_cast<double>(cells.size()));
  std::printf("%-52s %10s %10s\n", "kernel", "ns/call", "x engine sphere pair");
  auto row = [&](const char* name, double ns) { std::printf("%-52s %10.0f %10.1f\n", name, ns, ns / sphere_engine); };
  row("sphere-sphere touching: the engine's pair arithmetic", sphere_engine);
  row("sphere-sphere touching: geometry + PolyhedralHertzLaw", sphere);
  row("sphere-sphere separated: distance test", sphere_sep);
  row("polyhedron pair touching (0.1-1 % volume): geometry", poly_touch);
  row("polyhedron pair touching: geometry + law", poly_touch_law);
  std::printf("(skin pairs separated by a face: %d, by an edge-edge axis: %d, by neither: %d)\n", by_face, by_axis,
              static_cast<int>(n) - by_face - by_axis);
  row("polyhedron pair in the skin, cold cache", poly_skin_cold);
  row("polyhedron pair in the skin, cached separating face", poly_skin_warm);
  row("polyhedron pair 100:1 touching: geometry", poly_ratio);
  row("polyhedron on the ground (vertex Hertz points)", poly_ground);
  row("polyhedron-sphere touching", poly_sphere);
  row("WorldPolyhedron::set (per body and step)", pose);
#ifdef ROCKSWEEP_BENCH_LIBCCD
  ccd_t ccd;
  CCD_INIT(&ccd);
  ccd.support1 = ccd.support2 = support;
  ccd.center1 = ccd.center2 = centre;
  ccd.max_iterations = 100;
  // CCD_INIT's tolerances are absolute (1e-4 m) while these cells are ~0.1 m and overlap by
  // ~1e-4 m: they are set to 1e-9 m here.
  ccd.mpr_tolerance = ccd.epa_tolerance = 1e-9;
  const double mpr = nsPerCall(n, [&] {
    double s = 0.0;
    for (auto& p : touching) {
      ccd_real_t depth;
      ccd_vec3_t dir, pos;
      if (ccdMPRPenetration(&p.a, &p.b, &ccd, &depth, &dir, &pos) == 0) s += depth;
    }
    return s;
  });
  const double gjk = nsPerCall(n, [&] {
    double s = 0.0;
    for (auto& p : touching) {
      ccd_real_t depth;
      ccd_vec3_t dir, pos;
      if (ccdGJKPenetration(&p.a, &p.b, &ccd, &depth, &dir, &pos) == 0) s += depth;
    }
    return s;
  });
  // Depth and normal agreement with the clipping kernel on the same pairs.
  std::vector<double> ratio_mpr, ratio_epa, angle_epa;
  int fail_mpr = 0, fail_epa = 0, own = 0;
  for (auto& p : touching) {
    SeparationCache c;
    const ContactGeometry g = np.polyhedronPolyhedron(p.a, p.b, c);
    own += g.touching ? 1 : 0;
    ccd_real_t depth;
    ccd_vec3_t dir, pos;
    if (ccdMPRPenetration(&p.a, &p.b, &ccd, &depth, &dir, &pos) == 0)
      ratio_mpr.push_back(depth / g.depth_m);
    else
      ++fail_mpr;
    if (ccdGJKPenetration(&p.a, &p.b, &ccd, &depth, &dir, &pos) == 0) {
      ratio_epa.push_back(depth / g.depth_m);
      const Vec3 d(dir.v[0], dir.v[1], dir.v[2]);
      angle_epa.push_back(std::acos(std::clamp(std::abs(d.normalized().dot(g.normal)), 0.0, 1.0)) * 180.0 / M_PI);
    } else {
      ++fail_epa;
    }
  }
  auto median = [](std::vector<double> v) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  row("libccd MPR penetration (same touching pairs)", mpr);
  row("libccd GJK+EPA penetration (same touching pairs)", gjk);
  std::printf(
      "libccd depth / clipping depth, median: MPR %.3f, EPA %.3f; EPA normal vs clipping normal, "
      "median %.1f deg, max %.1f deg; contact found: clipping %d, no contact found: MPR %d, EPA %d of %zu\n",
      median(ratio_mpr), median(ratio_epa), median(angle_epa),
      angle_epa.empty() ? 0.0 : *std::max_element(angle_epa.begin(), angle_epa.end()), own, fail_mpr, fail_epa, n);
#else
  std::printf("(libccd not found at configure time: MPR/GJK rows skipped)\n");
#endif
  return 0;
}
