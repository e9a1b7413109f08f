// Sleeping (integrate/sleeping.hpp).
#include <rocksweep/engine/integrate/sleeping.hpp>

#include <algorithm>

namespace rocksweep::engine {

void updateSleep(ParticleStore& store, const EngineColumns& cols, std::span<const std::uint8_t> touching, const SleepRule& rule,
                 const std::function<bool(std::size_t)>& may_break, double& damping_J) {
  const std::size_t n = store.size();
  const auto r = store.radius();
  auto v = store.velocity();
  auto w = store.angularVelocity();
  const auto m = store.mass();
  const auto ii = store.invInertia();
  const auto f = store.force();
  auto asleep = store.column(cols.asleep);
  auto calm_count = store.column(cols.calm);
  for (std::size_t i = 0; i < n; ++i) {
    if (asleep[i]) continue;
    // Calm: slow, touching something, held in balance (net force under half its weight: a slow
    // particle at the top of its flight, touching another in flight, is not at rest) and unable
    // to break.
    bool calm = v[i].norm() + w[i].norm() * r[i] < rule.sleep_speed_m_s && touching[i] && f[i].norm() < rule.heldForce_N(m[i]) &&
                !may_break(i);
    // A polyhedron must be in balance of torques too (not tipping over an edge at its slowest).
    const bool poly = store.isPolyhedron(i);
    if (poly && calm) calm = store.torque()[i].norm() < rule.heldForce_N(m[i]) * store.polyhedron(i).equivalentRadius_m();
    calm_count[i] = calm ? static_cast<std::uint8_t>(std::min(calm_count[i] + 1, 2)) : 0;
    if (calm_count[i] < 2) continue;
    // The little kinetic energy left is taken out as dissipation (the ledger stays closed).
    if (poly) {
      damping_J += 0.5 * m[i] * v[i].squaredNorm() + store.rotationalEnergy_J(i);
      store.angularMomentum()[i].setZero();
    } else {
      damping_J += 0.5 * m[i] * v[i].squaredNorm() + 0.5 * w[i].squaredNorm() / ii[i];
    }
    v[i].setZero();
    w[i].setZero();
    asleep[i] = 1;
  }
}

}  // namespace rocksweep::engine
