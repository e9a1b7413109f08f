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
const double kLoneLandingFactor = std::pow(2.0, -0.2);

// One body's inputs to both bounds (docs/POLYHEDRA.md §4): Rayleigh on its radius and density,
// Hertz with its mass and radius against its own material and against the ground.
struct BodyBounds {
  double rayleigh_s = 0.0;
  double hertz_mass_kg = 0.0, hertz_radius_m = 0.0;  // against the ground; a pair takes half of each
  double e_star_pair_Pa = 0.0, e_star_ground_Pa = 0.0;
  double hertz_share = 1.0;  // of the Hertz collision time
};

BodyBounds bodyBounds(const ParticleStore& store, const std::vector<Material>& materials, const ContactSetup& setup,
                      const std::int32_t* shp, std::size_t i) {
  const auto r = store.radius();
  const auto m = store.mass();
  const int mat = store.material()[i];
  const Material& mt = materials[static_cast<std::size_t>(mat)];
  BodyBounds b;
  b.e_star_pair_Pa = setup.pairs->at(mat, mat).e_star_Pa;
  if (setup.has_ground) b.e_star_ground_Pa = setup.pairs->at(mat, setup.ground_material).e_star_Pa;
  if (shp && shp[i] >= 0) {
    // A polyhedron (docs/POLYHEDRA.md §4): Rayleigh on the equal-volume radius; Hertz with the
    // mass lowered by the lever-arm factor beta (the smallest effective mass of an eccentric
    // contact) or shared by the vertices of a face landing flat, whichever is smaller.
    const shape::ConvexPolyhedron& ph = store.polyhedron(i);
    const double req = ph.equivalentRadius_m();
    const double rho = m[i] / ph.volume_m3();
    b.rayleigh_s = std::numbers::pi * req * std::sqrt(rho / mt.shearModulus_Pa()) / (0.1631 * mt.poisson_ratio + 0.8766);
    b.hertz_mass_kg = m[i] / std::max(ph.rotationalMassFactor(), static_cast<double>(ph.maxFaceVertices()));
    b.hertz_radius_m = req;
    // Half the sphere's bound: a face lands corner by corner, and at the full bound a flat
    // landing's books end ~1 % short (O(dt^2); docs/POLYHEDRA.md §11), which fails a run.
    b.hertz_share = kPolyhedralHertzShare;
    return b;
  }
  // Density from the actual mass: a fragment's mass need not be its proxy sphere's.
  const double rho = m[i] / (4.0 / 3.0 * std::numbers::pi * r[i] * r[i] * r[i]);
  b.rayleigh_s = std::numbers::pi * r[i] * std::sqrt(rho / mt.shearModulus_Pa()) / (0.1631 * mt.poisson_ratio + 0.8766);
  b.hertz_mass_kg = m[i];
  b.hertz_radius_m = r[i];
  return b;
}

double pairHertz_s(const BodyBounds& b, double speed_m_s) {
  return b.hertz_share * hertzCollisionTime_s(0.5 * b.hertz_mass_kg, 0.5 * b.hertz_radius_m, b.e_star_pair_Pa, speed_m_s);
}
double groundHertz_s(const BodyBounds& b, double speed_m_s) {
  return b.hertz_share * hertzCollisionTime_s(b.hertz_mass_kg, b.hertz_radius_m, b.e_star_ground_Pa, speed_m_s);
}
// A polyhedron against the ground in the local rule: 2^(-1/5) of groundHertz_s. The legacy rule
// bounds a lone body by a pair with itself at half its mass and radius (2^(-1/5) of its ground
// bound on one rock), and kPolyhedralHertzShare was measured with it at the landings (the 1 m
// cube from 10 m lost 1.02 % at the ground bound alone, more than numerics.energy_tolerance).
double localGroundHertz_s(const BodyBounds& b, double speed_m_s) {
  const double t = groundHertz_s(b, speed_m_s);
  return b.hertz_share < 1.0 ? kLoneLandingFactor * t : t;
}

// The largest approach speed at which bound(speed) still allows `dt_s` (t_c ~ v^(-1/5)).
template <class Bound>
double speedAllowed_m_s(const Bound& bound, double dt_fraction, double dt_s) {
  const double t = dt_fraction * bound(1.0) / dt_s;
  return t * t * t * t * t;
}

}  // namespace

TimeStepBounds timeStepBounds(const ParticleStore& store, const std::vector<Material>& materials, const ContactSetup& setup) {
  TimeStepBounds b;
  b.rayleigh_s = std::numeric_limits<double>::infinity();
  b.hertz_s = std::numeric_limits<double>::infinity();
  const std::size_t n = store.size();
  const auto r = store.radius();
  const auto v = store.velocity();
  const auto w = store.angularVelocity();
  double speed = 0.0;
  for (std::size_t i = 0; i < n; ++i) speed = std::max(speed, v[i].norm() + w[i].norm() * r[i]);
  const double v_rel = (n >= 2 ? 2.0 : 1.0) * speed;  // two particles meeting head-on
  const std::int32_t* shp = store.hasPolyhedra() ? store.shapeIndex().data() : nullptr;
  for (std::size_t i = 0; i < n; ++i) {
    const BodyBounds bb = bodyBounds(store, materials, setup, shp, i);
    b.rayleigh_s = std::min(b.rayleigh_s, bb.rayleigh_s);
    if (v_rel > 0.0) {
      b.hertz_s = std::min(b.hertz_s, pairHertz_s(bb, v_rel));
      if (setup.has_ground) b.hertz_s = std::min(b.hertz_s, groundHertz_s(bb, speed));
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

TimeStepBounds LocalTimeStep::bounds(const ParticleStore& store, const std::vector<Material>& materials,
                                     const ContactSetup& setup, const NeighborList& nl,
                                     std::span<const double> contact_energy_J) const {
  const std::size_t n = store.size();
  const auto r = store.radius();
  const auto v = store.velocity();
  const auto w = store.angularVelocity();
  const std::int32_t* shp = store.hasPolyhedra() ? store.shapeIndex().data() : nullptr;
  std::vector<double> speed(n), partner_speed(n, -1.0);  // partner < 0: no partner in the list
  for (std::size_t i = 0; i < n; ++i) {
    // The speed of an impact with this body's kinetic energy plus what its contacts store (an
    // impact under way has turned part of its approach into spring energy: its collision time is
    // the one of the full approach speed), at the smallest mass its bound takes.
    const double s = v[i].norm() + w[i].norm() * r[i];
    const double m = 0.5 * bodyBounds(store, materials, setup, shp, i).hertz_mass_kg;
    speed[i] = std::sqrt(s * s + 2.0 * contact_energy_J[i] / m);
  }
  const auto off = nl.offsets();
  const auto part = nl.partners();
  for (std::size_t i = 0; i + 1 < off.size(); ++i)
    for (std::uint32_t e = off[i]; e < off[i + 1]; ++e) {
      const std::uint32_t j = part[e];
      partner_speed[i] = std::max(partner_speed[i], speed[j]);
      partner_speed[j] = std::max(partner_speed[j], speed[i]);
    }
  TimeStepBounds b;
  b.rayleigh_s = std::numeric_limits<double>::infinity();
  b.hertz_s = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < n; ++i) {
    const BodyBounds bb = bodyBounds(store, materials, setup, shp, i);
    b.rayleigh_s = std::min(b.rayleigh_s, bb.rayleigh_s);
    if (partner_speed[i] >= 0.0) b.hertz_s = std::min(b.hertz_s, pairHertz_s(bb, speed[i] + partner_speed[i]));
    if (setup.has_ground) b.hertz_s = std::min(b.hertz_s, localGroundHertz_s(bb, speed[i]));
  }
  return b;
}

bool LocalTimeStep::holds(const ParticleStore& store, const NeighborList& nl, double dt_s) {
  const std::size_t n = store.size();
  if (!(dt_s > 0.0) || nl.builds() != builds_ || pair_allowed_.size() != n) return false;
  // The same list: its pairs are the only ones that can touch before the next rebuild, so the
  // step holds while every pair and every body stays within the speeds it allows.
  const auto r = store.radius();
  const auto v = store.velocity();
  const auto w = store.angularVelocity();
  for (std::size_t i = 0; i < n; ++i) {
    speed_[i] = v[i].norm() + w[i].norm() * r[i];
    if (speed_[i] > ground_allowed_[i]) return false;
  }
  const auto off = nl.offsets();
  const auto part = nl.partners();
  for (std::size_t i = 0; i + 1 < off.size(); ++i)
    for (std::uint32_t e = off[i]; e < off[i + 1]; ++e) {
      const std::uint32_t j = part[e];
      if (speed_[i] + speed_[j] > std::min(pair_allowed_[i], pair_allowed_[j])) return false;
    }
  return true;
}

double LocalTimeStep::recompute_s(const ParticleStore& store, const std::vector<Material>& materials, const ContactSetup& setup,
                                  const NeighborList& nl, std::span<const double> contact_energy_J, double dt_fraction, bool full,
                                  double dt_s) {
  const std::size_t n = store.size();
  const TimeStepBounds b = bounds(store, materials, setup, nl, contact_energy_J);
  const double bound = std::min(b.rayleigh_s, b.hertz_s);
  if (!std::isfinite(bound)) return dt_s;  // no particles left (all crushed to fines): keep the step
  const double next = dt_fraction * bound;
  // Down at once; up unless by less than 2 % (no churn of the step for nothing).
  const double dt = (full || dt_s == 0.0 || next < dt_s || next > kGrowth * dt_s) ? next : dt_s;
  // The speeds this step allows, with the 5 % slack of the global rule (t_c ~ v^(-1/5): 1 %).
  builds_ = nl.builds();
  speed_.resize(n);
  pair_allowed_.resize(n);
  ground_allowed_.resize(n);
  const std::int32_t* shp = store.hasPolyhedra() ? store.shapeIndex().data() : nullptr;
  for (std::size_t i = 0; i < n; ++i) {
    const BodyBounds bb = bodyBounds(store, materials, setup, shp, i);
    pair_allowed_[i] = kSpeedSlack * speedAllowed_m_s([&](double u) { return pairHertz_s(bb, u); }, dt_fraction, dt);
    ground_allowed_[i] =
        setup.has_ground ? kSpeedSlack * speedAllowed_m_s([&](double u) { return localGroundHertz_s(bb, u); }, dt_fraction, dt)
                         : std::numeric_limits<double>::infinity();
  }
  return dt;
}

}  // namespace rocksweep::engine
