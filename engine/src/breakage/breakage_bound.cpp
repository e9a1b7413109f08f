// The rockfall stop rule's bound on future loading work (docs/MODEL.md §8, "What the stop rule
// bounds"). Loading work is F_n d(delta) while an overlap grows, split by compliance (§3), so what a
// contact can deliver is bounded by the energy that can drive its overlap:
// - against the flat ground, a sphere that meets no other body has a vertical motion of its own:
//   the ground's tangential force and the rolling torque are horizontal or act on the spin, so
//   W = m v_z^2 / 2 + m g (z - z_touch) + U(delta) never grows (the damping only takes energy), and
//   one compression delivers at most U(delta_deep), delta_deep the deepest overlap W can reach
//   (U(delta) - m g delta = W); each rebound keeps at most e^2 of it, so all its future
//   compressions together deliver at most U(delta_deep) / (1 - e^2). Its horizontal and spin
//   energy cannot load the ground: a body rolling or sliding with no normal approach speed breaks
//   nothing there.
// - pairs: only bodies that can still meet exchange work. A sphere in lasting ground contact
//   (W below its static value's half) dissipates at least min(mu, mu_r) F_n |v| (sliding friction
//   on the slip, rolling resistance on the spin, |v| <= |v_slip| + R |omega|), so it travels at
//   most its horizontal and spin energy / (min(mu, mu_r) m g); any other body at most its speed
//   bound sqrt(2 (K + P) / m) times the time left to the cap. Two bodies whose gap exceeds the sum
//   of their reaches never meet (the first meeting would need it). A body that may meet others
//   takes its largest share of its own kinetic + potential energy and of that of every moving body
//   that can meet it: a boulder rolling onto a chip, or settling on it, can spend all of its energy
//   in the chip's contacts (pinned against the ground, the chip takes a share of both). A sleeper
//   is frozen until a moving body wakes it, so its potential energy counts only if one can reach it.
#include <rocksweep/engine/breakage/breakage_bound.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <rocksweep/engine/contact_law.hpp>

namespace rocksweep::engine::breakage {
namespace {

// Loading work is summed step by step (measured within 0.3 % of the input, docs/MODEL.md §3); the
// bound from the continuous motion is widened by this factor for the discrete books.
constexpr double kDiscreteMargin = 1.25;
// A sphere counts as lying on the ground (it cannot leave it while it meets nothing) once its
// vertical energy W is below half of its static value W_min < 0: W never grows, and leaving the
// ground needs W >= 0.
constexpr double kLyingFraction = 0.5;

// A sphere's vertical motion against the ground (its own: it meets no other body).
struct Vertical {
  double w_J = 0.0;         // m v_z^2 / 2 + m g (z - z_touch) + U(delta)
  double w_min_J = 0.0;     // its static value U(delta_s) - m g delta_s
  double u_deep_J = 0.0;    // U(delta_deep): the most one compression can deliver
  double delta_lo_m = 0.0;  // the overlap range W allows while lying (0 if it may fly)
  double delta_hi_m = 0.0;
  bool lying = false;
};

class GroundMotion {
 public:
  GroundMotion(const PairCoefficients& pc, double r_m, double m_kg, double g) : law_{pc}, r_(r_m), mg_(m_kg * g) {}

  double energy(double delta) const { return delta > 0.0 ? law_.normalEnergy_J(r_, delta) : 0.0; }
  // U(delta) - m g delta, the potential of the overlap under the body's weight.
  double potential(double delta) const { return energy(delta) - mg_ * delta; }
  double staticOverlap() const { return std::pow(3.0 * mg_ / (4.0 * law_.pc.e_star_Pa * std::sqrt(r_)), 2.0 / 3.0); }

  // The overlap in [lo, hi] where potential() crosses w, potential() monotone there.
  double root(double w, double lo, double hi) const {
    const bool rising = potential(hi) > potential(lo);
    for (int k = 0; k < 200 && hi - lo > 1e-15 * hi; ++k) {
      const double mid = 0.5 * (lo + hi);
      ((potential(mid) > w) == rising ? hi : lo) = mid;
    }
    return 0.5 * (lo + hi);
  }

  Vertical vertical(double height_m, double vz_m_s, double m_kg) const {
    Vertical out;
    const double delta = std::max(0.0, -height_m);
    out.w_J = 0.5 * m_kg * vz_m_s * vz_m_s + mg_ * height_m + energy(delta);
    const double ds = staticOverlap();
    out.w_min_J = potential(ds);
    double hi = 2.0 * ds;
    while (potential(hi) <= out.w_J) {
      if (hi > r_) {  // deeper than the radius (a failed run): no bound
        out.u_deep_J = out.delta_hi_m = std::numeric_limits<double>::infinity();
        return out;
      }
      hi *= 2.0;
    }
    const double deep = out.w_J <= out.w_min_J ? ds : root(out.w_J, ds, hi);
    out.u_deep_J = energy(deep);
    out.delta_hi_m = deep;
    out.lying = delta > 0.0 && out.w_J < kLyingFraction * out.w_min_J;
    if (out.lying) out.delta_lo_m = root(out.w_J, 0.0, ds);
    return out;
  }

  const HertzMindlin law_;
  double r_, mg_;
};

struct Particle {
  double kinetic_J = 0.0;    // translation + spin
  double potential_J = 0.0;  // m g (height of its lowest point above the ground, >= 0)
  double reach_m = 0.0;      // how far its centre can move before the cap if it meets nothing
  bool isolable = false;     // a sphere: its ground bound holds once nothing can reach it
  double share = 0.0;        // its largest loading-work share of any contact
};

}  // namespace

const char* toString(StopBlocker b) {
  switch (b) {
    case StopBlocker::kNone:
      return "none";
    case StopBlocker::kPending:
      return "pending";
    case StopBlocker::kOwnEnergy:
      return "own_energy";
    case StopBlocker::kPairEnergy:
      return "pair_energy";
    case StopBlocker::kGroundBound:
      return "ground_bound";
  }
  return "none";
}

StopBlocker boundFutureBreakage(const BreakageHost& host, std::span<const BreakState> state, const BoundScene& scene,
                                const StopCheck& check, std::size_t& hint) {
  const ParticleStore& s = host.particles();
  const std::size_t n = s.size();
  for (std::size_t i = 0; i < n; ++i)
    if (state[i].pending) return StopBlocker::kPending;
  const auto x = s.position();
  const auto v = s.velocity();
  const auto w = s.angularVelocity();
  const auto r = s.radius();
  const auto m = s.mass();
  const auto ii = s.invInertia();
  const auto mat = s.material();
  const double g = scene.gravity_m_s2;
  const double time_left_s = std::max(0.0, check.end_time_s - host.time_s());
  const PairTable& pairs = *scene.pairs;
  std::vector<Particle> p(n);
  for (std::size_t i = 0; i < n; ++i) {
    Particle& q = p[i];
    const std::size_t one[] = {i};
    q.kinetic_J =
        s.isPolyhedron(i) ? host.kineticEnergy_J(one) : 0.5 * m[i] * v[i].squaredNorm() + 0.5 * w[i].squaredNorm() / ii[i];
    q.potential_J = m[i] * g * std::max(0.0, x[i].z() - r[i] - scene.ground_z_m);
    q.share = host.groundWorkShare(i);
    for (int b = 0; b < pairs.n; ++b) q.share = std::max(q.share, pairs.at(mat[i], b).load_share_first);
    q.reach_m = std::sqrt(2.0 * (q.kinetic_J + q.potential_J) / m[i]) * time_left_s;
    q.isolable = !s.isPolyhedron(i);  // a polyhedron's height changes with its turn: no vertical motion of its own
  }
  // The vertical motion and the dissipation reach cost root searches: only for the bodies asked about.
  std::vector<std::uint8_t> refined(n, 0);
  const auto vertical = [&](std::size_t i) {
    const PairCoefficients& pg = pairs.at(mat[i], scene.ground_material);
    return GroundMotion(pg, r[i], m[i], g).vertical(x[i].z() - r[i] - scene.ground_z_m, v[i].z(), m[i]);
  };
  const auto reach = [&](std::size_t i) {
    if (refined[i] || !p[i].isolable || p[i].reach_m == 0.0) return p[i].reach_m;
    refined[i] = 1;
    const PairCoefficients& pg = pairs.at(mat[i], scene.ground_material);
    const double c = std::min(pg.friction, pg.rolling_friction);
    const Vertical vert = vertical(i);
    if (!vert.lying || !(c > 0.0)) return p[i].reach_m;
    // Lying: the distance its dissipation allows. The tangential spring can give back what it
    // holds, (mu F_n)^2 / (2 k_t) at most; F_n departs from m g only by m dv_z/dt, which the
    // vertical speed bound V_z and the friction's change of |v| bound (the last terms).
    const GroundMotion ground(pg, r[i], m[i], g);
    const double f_hi = ground.law_.normal(r[i], m[i], vert.delta_hi_m, 0.0).f_el;
    const double kt = ground.law_.tangentialStiffness(ground.law_.sqrtRDelta(r[i], vert.delta_lo_m));
    const double spring_J = kt > 0.0 ? std::pow(pg.friction * f_hi, 2) / (2.0 * kt) : std::numeric_limits<double>::infinity();
    const double horizontal_J = p[i].kinetic_J - 0.5 * m[i] * v[i].z() * v[i].z() + spring_J;
    const double speed = std::sqrt(2.0 * horizontal_J / m[i]);
    const double speed_z = std::sqrt(std::max(0.0, 2.0 * (vert.w_J - vert.w_min_J) / m[i]));
    const double dissipation_m = horizontal_J / (c * m[i] * g) +
                                 (2.0 * speed * speed_z + 2.0 * pg.friction * speed_z * (g * time_left_s + 2.0 * speed_z)) / g +
                                 vert.delta_hi_m;
    p[i].reach_m = std::min(p[i].reach_m, dissipation_m);
    return p[i].reach_m;
  };
  // Whether a body other than i can meet i before the cap (centre gap against both reaches).
  const auto mayMeet = [&](std::size_t i, std::size_t j) {
    const double d2 = (x[i] - x[j]).squaredNorm();
    const auto within = [&] {
      const double sum = p[i].reach_m + p[j].reach_m + r[i] + r[j];
      return d2 <= sum * sum;
    };
    if (!within()) return false;
    reach(i), reach(j);
    return within();
  };
  const auto meetsAny = [&](std::size_t i) {
    for (std::size_t j = 0; j < n; ++j)
      if (j != i && mayMeet(i, j)) return true;
    return false;
  };
  // A body nothing can reach: its ground bound holds (a body bounds only itself then).
  // Each loop starts at the particle that blocked the last check: a run that cannot stop yet
  // usually finds it again first (one scan of the sources instead of one per particle).
  const std::size_t start = hint < n ? hint : 0;
  const auto blocked = [&](std::size_t i, StopBlocker b) {
    hint = i;
    return b;
  };
  std::vector<std::uint8_t> alone(n, 0);
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t i = (start + k) % n;
    if (!std::isfinite(state[i].e_min_J_kg)) continue;
    const double own = state[i].e_open_J_kg + p[i].share * (p[i].kinetic_J + p[i].potential_J) / m[i];
    if (!(own > state[i].e_min_J_kg)) continue;
    if (!p[i].isolable || meetsAny(i)) return blocked(i, StopBlocker::kOwnEnergy);
    const PairCoefficients& pg = pairs.at(mat[i], scene.ground_material);
    const double e2 = pg.restitution * pg.restitution;
    const double ground_J_kg = e2 < 1.0 ? kDiscreteMargin * host.groundWorkShare(i) * vertical(i).u_deep_J / ((1.0 - e2) * m[i])
                                        : std::numeric_limits<double>::infinity();
    if (state[i].e_open_J_kg + ground_J_kg > state[i].e_min_J_kg) return blocked(i, StopBlocker::kGroundBound);
    alone[i] = 1;
  }
  // A sleeper (frozen: v = omega = 0, docs/MODEL.md §9) moves, and releases its potential energy,
  // only once a moving body wakes it: only then is its energy a source for the bodies it can meet.
  const auto frozen = [&](std::size_t j) { return v[j].squaredNorm() == 0.0 && w[j].squaredNorm() == 0.0; };
  std::vector<std::size_t> sources;
  for (std::size_t j = 0; j < n; ++j)
    if (!alone[j] && !frozen(j) && p[j].kinetic_J + p[j].potential_J > 0.0) sources.push_back(j);
  // A woken sleeper may wake the next one (breadth first over the sources found so far).
  std::vector<std::uint8_t> locked(n, 0);
  for (std::size_t j = 0; j < n; ++j) locked[j] = !alone[j] && frozen(j) && p[j].potential_J > 0.0;
  for (std::size_t a = 0; a < sources.size(); ++a)
    for (std::size_t j = 0; j < n; ++j)
      if (locked[j] && mayMeet(j, sources[a])) locked[j] = 0, sources.push_back(j);
  // Every other body: its share of its own energy and of the energy of every source that can meet it.
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t i = (start + k) % n;
    if (alone[i] || !std::isfinite(state[i].e_min_J_kg)) continue;
    double bound_J = p[i].share * (p[i].kinetic_J + p[i].potential_J);
    const double limit_J = (state[i].e_min_J_kg - state[i].e_open_J_kg) * m[i];
    for (std::size_t j : sources) {
      if (bound_J > limit_J) break;
      if (j != i && mayMeet(i, j)) bound_J += pairs.at(mat[i], mat[j]).load_share_first * (p[j].kinetic_J + p[j].potential_J);
    }
    if (bound_J > limit_J) return blocked(i, StopBlocker::kPairEnergy);
  }
  return StopBlocker::kNone;
}

}  // namespace rocksweep::engine::breakage
