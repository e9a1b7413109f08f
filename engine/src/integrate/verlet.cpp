// Velocity Verlet and NO_SQUISH over the store (integrate/verlet.hpp).
#include <rocksweep/engine/integrate/verlet.hpp>

#include <algorithm>
#include <array>
#include <limits>
#include <span>

#include <rocksweep/engine/shape/rigid_rotation.hpp>

namespace rocksweep::engine {
namespace {

// v += dt/2 F/m, omega += dt/2 tau/I for particle i. The rolling torque's share of this kick's
// rotational energy change is booked exactly: what it dissipated (booking it from the torque and
// one angular velocity over-counts when the resistance stops a rotation within a step).
inline void halfKick(std::size_t i, Vec3* v, Vec3* w, const Vec3* f, const Vec3* tq, const double* im, const double* ii,
                     const Vec3* rt, double half, double& fric_J) {
  v[i] += (half * im[i]) * f[i];
  const Vec3 w_old = w[i];
  w[i] += (half * ii[i]) * tq[i];
  if (rt) fric_J -= half * rt[i].dot(0.5 * (w_old + w[i]));
}

}  // namespace

DriftSummary kickAndDrift(ParticleStore& store, std::span<const Vec3> x_at_build, const std::uint8_t* asleep,
                          const Vec3* rolling_torque, double dt_s, double& friction_J) {
  const std::size_t n = store.size();
  const double dt = dt_s;
  const double half = 0.5 * dt;
  Vec3* x = store.position().data();
  Vec3* v = store.velocity().data();
  Vec3* w = store.angularVelocity().data();
  const Vec3* f = store.force().data();
  const Vec3* tq = store.torque().data();
  const double* im = store.invMass().data();
  const double* ii = store.invInertia().data();
  const Vec3* x0 = x_at_build.data();
  const std::uint8_t* zz = asleep;
  const Vec3* rt = rolling_torque;
  double fric_J = friction_J;
  double max_disp2 = 0.0;
  std::uint64_t sleeping = 0;
  Vec3 d_lo = Vec3::Constant(std::numeric_limits<double>::infinity()), d_hi = -d_lo;
  for (std::size_t i = 0; i < n; ++i) {
    if (zz && zz[i]) {
      ++sleeping;
    } else {
      halfKick(i, v, w, f, tq, im, ii, rt, half, fric_J);
      x[i] += dt * v[i];
    }
    // Sleepers too: the displacement box must see that they stay behind. (A polyhedron's turn needs
    // no term: the list holds bounding spheres, which a rotation about the centroid leaves alone.)
    const Vec3 d = x[i] - x0[i];
    max_disp2 = std::max(max_disp2, d.squaredNorm());
    d_lo = d_lo.cwiseMin(d);
    d_hi = d_hi.cwiseMax(d);
  }
  friction_J = fric_J;
  return {max_disp2, d_lo, d_hi, sleeping};
}

void kick(ParticleStore& store, const std::uint8_t* asleep, const Vec3* rolling_torque, double dt_s, double& friction_J) {
  const std::size_t n = store.size();
  const double half = 0.5 * dt_s;
  Vec3* v = store.velocity().data();
  Vec3* w = store.angularVelocity().data();
  const Vec3* f = store.force().data();
  const Vec3* tq = store.torque().data();
  const double* im = store.invMass().data();
  const double* ii = store.invInertia().data();
  const std::uint8_t* zz = asleep;
  const Vec3* rt = rolling_torque;
  double fric_J = friction_J;
  for (std::size_t i = 0; i < n; ++i) {
    if (zz && zz[i]) continue;
    halfKick(i, v, w, f, tq, im, ii, rt, half, fric_J);
  }
  friction_J = fric_J;
}

double halfStepKineticExcess_J(const ParticleStore& store, const std::uint8_t* asleep, const Vec3* rolling_torque, double dt_s) {
  const auto f = store.force();
  const auto tq = store.torque();
  const auto im = store.invMass();
  const auto ii = store.invInertia();
  const std::int32_t* shp = store.hasPolyhedra() ? store.shapeIndex().data() : nullptr;
  double sum = 0.0;
  for (std::size_t i = 0; i < store.size(); ++i) {
    if (asleep && asleep[i]) continue;
    sum += f[i].squaredNorm() * im[i];
    if (shp && shp[i] >= 0) {
      // A polyhedron's spin: the same half kick in L, whose energy is sum L_k^2 / (2 I_k) in the body frame.
      const Vec3 tb = store.orientation()[i].conjugate() * tq[i];
      sum += tb.cwiseAbs2().dot(store.principalInertia()[i].cwiseInverse());
      continue;
    }
    sum += (rolling_torque ? (tq[i] - rolling_torque[i]).dot(tq[i]) : tq[i].squaredNorm()) * ii[i];
  }
  return 0.125 * dt_s * dt_s * sum;
}

void kickPolyhedra(ParticleStore& store, std::span<const std::uint32_t> polyhedra, const std::uint8_t* asleep, double half_dt_s,
                   double rotate_dt_s) {
  auto w = store.angularVelocity();
  auto q = store.orientation();
  auto l = store.angularMomentum();
  const auto inertia = store.principalInertia();
  const auto tq = store.torque();
  const std::uint8_t* zz = asleep;
  // Awake bodies four at a time through the free rotation (shape::freeRotations).
  constexpr std::size_t kGroup = 4;
  std::array<std::uint32_t, kGroup> group{};
  std::size_t held = 0;
  const auto rotate = [&] {
    std::array<Quat*, kGroup> qs{};
    std::array<const Vec3*, kGroup> ls{}, is{};
    for (std::size_t k = 0; k < held; ++k) qs[k] = &q[group[k]], ls[k] = &l[group[k]], is[k] = &inertia[group[k]];
    shape::freeRotations(std::span(qs.data(), held), std::span(ls.data(), held), std::span(is.data(), held), rotate_dt_s);
    for (std::size_t k = 0; k < held; ++k) {
      const std::uint32_t j = group[k];
      w[j] = shape::angularVelocity(q[j], l[j], inertia[j].cwiseInverse());
    }
    held = 0;
  };
  for (std::uint32_t i : polyhedra) {
    if (zz && zz[i]) continue;
    l[i] += half_dt_s * tq[i];
    if (!(rotate_dt_s > 0.0)) {
      w[i] = shape::angularVelocity(q[i], l[i], inertia[i].cwiseInverse());
      continue;
    }
    group[held++] = i;
    if (held == kGroup) rotate();
  }
  if (held > 0) rotate();
}

}  // namespace rocksweep::engine
