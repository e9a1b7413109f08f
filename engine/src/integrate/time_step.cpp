// The time step (integrate/time_step.hpp).
#include <rocksweep/engine/integrate/time_step.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include <rocksweep/engine/contact_law.hpp>

namespace rocksweep::engine {

namespace {
constexpr double kPolyhedralHertzShare = 0.5;  // of a polyhedron's Hertz collision-time bound
}  // namespace

TimeStepBounds timeStepBounds(const ParticleStore& store, const std::vector<Material>& materials, const ContactSetup& setup) {
  TimeStepBounds b;
  b.rayleigh_s = std::numeric_limits<double>::infinity();
  b.hertz_s = std::numeric_limits<double>::infinity();
  const std::size_t n = store.size();
  const auto r = store.radius();
  const auto m = store.mass();
  const auto mat = store.material();
  const auto v = store.velocity();
  const auto w = store.angularVelocity();
  double speed = 0.0;
  for (std::size_t i = 0; i < n; ++i) speed = std::max(speed, v[i].norm() + w[i].norm() * r[i]);
  const double v_rel = (n >= 2 ? 2.0 : 1.0) * speed;  // two particles meeting head-on
  const std::int32_t* shp = store.hasPolyhedra() ? store.shapeIndex().data() : nullptr;
  for (std::size_t i = 0; i < n; ++i) {
    const Material& mt = materials[static_cast<std::size_t>(mat[i])];
    if (shp && shp[i] >= 0) {
      // A polyhedron (docs/POLYHEDRA.md §4): Rayleigh on the equal-volume radius; Hertz with the
      // mass lowered by the lever-arm factor beta (the smallest effective mass of an eccentric
      // contact) or shared by the vertices of a face landing flat, whichever is smaller.
      const shape::ConvexPolyhedron& ph = store.polyhedron(i);
      const double req = ph.equivalentRadius_m();
      const double rho = m[i] / ph.volume_m3();
      b.rayleigh_s = std::min(
          b.rayleigh_s, std::numbers::pi * req * std::sqrt(rho / mt.shearModulus_Pa()) / (0.1631 * mt.poisson_ratio + 0.8766));
      if (v_rel > 0.0) {
        const double ms = m[i] / std::max(ph.rotationalMassFactor(), static_cast<double>(ph.maxFaceVertices()));
        const double es = setup.pairs->at(mat[i], mat[i]).e_star_Pa;
        // Half the sphere's bound: a face lands corner by corner, and at the full bound a flat
        // landing's books end ~1 % short (O(dt^2); docs/POLYHEDRA.md §11), which fails a run.
        b.hertz_s = std::min(b.hertz_s, kPolyhedralHertzShare * hertzCollisionTime_s(0.5 * ms, 0.5 * req, es, v_rel));
        if (setup.has_ground) {
          const double eg = setup.pairs->at(mat[i], setup.ground_material).e_star_Pa;
          b.hertz_s = std::min(b.hertz_s, kPolyhedralHertzShare * hertzCollisionTime_s(ms, req, eg, speed));
        }
      }
      continue;
    }
    // Density from the actual mass: a fragment's mass need not be its proxy sphere's.
    const double rho = m[i] / (4.0 / 3.0 * std::numbers::pi * r[i] * r[i] * r[i]);
    const double tr = std::numbers::pi * r[i] * std::sqrt(rho / mt.shearModulus_Pa()) / (0.1631 * mt.poisson_ratio + 0.8766);
    b.rayleigh_s = std::min(b.rayleigh_s, tr);
    if (v_rel > 0.0) {
      const double es = setup.pairs->at(mat[i], mat[i]).e_star_Pa;
      const double ms = 0.5 * m[i], rs = 0.5 * r[i];
      b.hertz_s = std::min(b.hertz_s, hertzCollisionTime_s(ms, rs, es, v_rel));
      if (setup.has_ground) {
        const double eg = setup.pairs->at(mat[i], setup.ground_material).e_star_Pa;
        b.hertz_s = std::min(b.hertz_s, hertzCollisionTime_s(m[i], r[i], eg, speed));
      }
    }
  }
  return b;
}

double nextTimeStep_s(const ParticleStore& store, const std::vector<Material>& materials, const ContactSetup& setup,
                      double dt_fraction, bool full, double dt_s, double& speed_ref_m_s) {
  const auto v = store.velocity();
  double speed = 0.0;
  for (const auto& vi : v) speed = std::max(speed, vi.norm());
  if (!full && speed <= 1.05 * speed_ref_m_s) return dt_s;
  const TimeStepBounds b = timeStepBounds(store, materials, setup);
  const double bound = std::min(b.rayleigh_s, b.hertz_s);
  if (!std::isfinite(bound)) return dt_s;  // no particles left (all crushed to fines): keep the step
  const double next = dt_fraction * bound;
  speed_ref_m_s = speed;
  // Speed growth only ever shrinks the step; particle changes recompute it from scratch.
  return (full || dt_s == 0.0) ? next : std::min(dt_s, next);
}

}  // namespace rocksweep::engine
