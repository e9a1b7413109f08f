// Free flight (docs/MODEL.md §10): while no awake particle touches anything, every awake
// particle follows its exact parabola under gravity (on a slope with a downslope part; the fall
// onto the plane is set by the normal part) (a torque-free sphere keeps its spin; a
// polyhedron turns with NO_SQUISH sub-steps; bounding spheres bound its reach), so the
// flight between impacts is advanced in one jump to just before the first contact that could
// happen, instead of in thousands of contact-sized steps. KE + PE is conserved exactly.
// Snapshot times do not bound a jump: a frame that falls inside one is written at the exact flight
// pose of its time, so a scene steps the same with or without snapshots.
#include <rocksweep/engine/integrate/free_flight.hpp>
#include <rocksweep/engine/shape/rigid_rotation.hpp>
#include <rocksweep/engine/simulation.hpp>
#include <rocksweep/engine/snapshot_writer.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace rocksweep::engine {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kStepsBeforeContact = 5.0;  // normal steps left before the earliest contact
constexpr double kMinJumpSteps = 50.0;       // a shorter jump is not worth the search

// First t > 0 with h + vz t - g t^2 / 2 = 0 for h > 0 (time to fall onto the plane).
double timeToPlane(double h, double vz, double g) {
  if (g > 0.0) return (vz + std::sqrt(vz * vz + 2.0 * g * h)) / g;
  return vz < 0.0 ? h / -vz : kInf;
}

// First t > 0 with |d + u t| = s for |d| > s (linear relative motion), or infinity.
double timeToTouch(const Vec3& d, const Vec3& u, double s) {
  const double a = u.squaredNorm(), b = d.dot(u), c = d.squaredNorm() - s * s;
  if (a == 0.0 || b >= 0.0) return kInf;
  const double disc = b * b - a * c;
  if (disc < 0.0) return kInf;
  return c / (-b + std::sqrt(disc));  // (-b - sqrt(disc)) / a without cancellation
}

// Torque-free turn of one body over tau (NO_SQUISH sub-steps of at most 1e-3 rad); w becomes the
// angular velocity at the new pose. Used by the jump and by its snapshot frames alike.
void rotateFreely(Quat& q, Vec3& w, const Vec3& l, const Vec3& inertia, double tau_s) {
  const double wn = w.norm();
  if (!(wn > 0.0)) return;
  const double steps = std::ceil(tau_s * wn / 1e-3);
  const double h = tau_s / steps;
  for (double k = 0.0; k < steps; k += 1.0) shape::freeRotation(q, l, inertia, h);
  w = shape::angularVelocity(q, l, inertia.cwiseInverse());
}

// Time for a gap to close at speed w0 growing by g per second: gap = w0 t + g t^2 / 2.
double timeToClose(double gap, double w0, double g) {
  if (g > 0.0) return (-w0 + std::sqrt(w0 * w0 + 2.0 * g * gap)) / g;
  return w0 > 0.0 ? gap / w0 : kInf;
}

// Displacement by gravity and velocity change over a flight of s seconds. Flat ground keeps the
// untilted expressions, bit for bit; on a slope gravity has a downslope part (gravity.hpp).
struct FlightChange {
  Vec3 drop, dv;
};
FlightChange flightChange(const Gravity& gravity, double s) {
  if (gravity.tilted()) {
    const Vec3 g = gravity.vector_m_s2();
    return {(0.5 * s * s) * g, s * g};
  }
  const double g = gravity.g_m_s2;
  return {Vec3(0.0, 0.0, -0.5 * g * s * s), Vec3(0.0, 0.0, -g * s)};
}

}  // namespace

double lowestPoint_m(const ParticleStore& store, std::size_t i) {
  const Eigen::Matrix3d rot = store.orientation()[i].toRotationMatrix();
  const Eigen::RowVector3d row = rot.row(2);
  double lo = std::numeric_limits<double>::infinity();
  for (const Vec3& p : store.polyhedron(i).vertices()) lo = std::min(lo, row.dot(p));
  return store.position()[i].z() + lo;
}

void rotatePolyhedraFreely(ParticleStore& store, std::span<const std::uint32_t> polyhedra, const std::uint8_t* asleep,
                           double tau_s) {
  auto w = store.angularVelocity();
  auto q = store.orientation();
  const auto l = store.angularMomentum();
  const auto inertia = store.principalInertia();
  const std::uint8_t* zz = asleep;
  for (std::uint32_t i : polyhedra)
    if (!(zz && zz[i])) rotateFreely(q[i], w[i], l[i], inertia[i], tau_s);
}

FlightBound groundFlightBound(const ParticleStore& store, const ContactSetup& setup, const std::uint8_t* asleep, double limit_s) {
  const std::size_t n = store.size();
  const double g_normal = setup.gravity.normal_m_s2();  // toward the plane (flat: g)
  const std::uint8_t* zz = asleep;
  const auto x = store.position();
  const auto v = store.velocity();
  const auto r = store.radius();
  FlightBound out;
  double t = limit_s;
  for (std::size_t i = 0; i < n; ++i) {
    if (zz && zz[i]) {
      out.any_asleep = true;
      continue;
    }
    out.any_awake = true;
    if (!setup.has_ground) continue;
    const double h = x[i].z() - r[i] - setup.ground_z_m;
    if (h >= 0.0) {
      t = std::min(t, timeToPlane(h, v[i].z(), g_normal));
    } else {
      // The bounding sphere reaches below the surface (a polyhedron near the ground; a sphere there
      // touches it and never jumps): the lowest vertex bounds the fall, and turning lowers it at
      // most at |w| r. (The sphere's bound alone let a fragment jump 0.7-2.4 mm into the ground.)
      const double gap = store.isPolyhedron(i) ? lowestPoint_m(store, i) - setup.ground_z_m : 0.0;
      if (!(gap > 0.0)) {
        out.possible = false;
        return out;
      }
      t = std::min(t, timeToClose(gap, store.angularVelocity()[i].norm() * r[i] - v[i].z(), g_normal));
    }
  }
  out.time_s = t;
  return out;
}

bool shapePairWithinReach(const ParticleStore& store, const NeighborList& nl, const std::uint8_t* asleep) {
  const auto x = store.position();
  const auto r = store.radius();
  const auto off = nl.offsets();
  const auto part = nl.partners();
  const auto act = nl.active();
  for (std::size_t a = 0; a + 1 < off.size(); ++a) {
    for (std::uint32_t e = off[a]; e < off[a + 1]; ++e) {
      const std::size_t b = part[e];
      if (act[e] != NeighborList::kShapePair || (asleep && asleep[a] && asleep[b])) continue;
      const double rsum = r[a] + r[b];
      if ((x[b] - x[a]).squaredNorm() < rsum * rsum) return true;
    }
  }
  return false;
}

double pairFlightBound_s(const ParticleStore& store, const NeighborList& nl, const std::uint8_t* asleep, double skin_m,
                         double gravity_m_s2, bool any_asleep, double limit_s, const std::function<bool(double)>& worth) {
  const std::size_t n = store.size();
  const double g = gravity_m_s2;
  const std::uint8_t* zz = asleep;
  const auto x = store.position();
  const auto v = store.velocity();
  const auto r = store.radius();
  double t = limit_s;
  Vec3 v_mean = Vec3::Zero();
  std::size_t awake = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (!(zz && zz[i])) v_mean += v[i], ++awake;
  v_mean /= static_cast<double>(awake);
  double dev = 0.0, speed = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    if (zz && zz[i]) continue;
    dev = std::max(dev, (v[i] - v_mean).norm());
    speed = std::max(speed, v[i].norm());
  }
  // Awake pairs move apart linearly (same gravity); an awake body and a sleeper close at most at
  // |v| + g t.
  t = std::min(t, timeToClose(skin_m, 2.0 * dev, 0.0));
  if (any_asleep) t = std::min(t, timeToClose(skin_m, speed, g));
  const auto off = nl.offsets();
  const auto part = nl.partners();
  const auto act = nl.active();
  for (std::size_t a = 0; a + 1 < off.size() && worth(t); ++a) {
    for (std::uint32_t e = off[a]; e < off[a + 1]; ++e) {
      const std::size_t b = part[e];
      const bool sa = zz && zz[a], sb = zz && zz[b];
      if (sa && sb) continue;
      const Vec3 d = x[b] - x[a];
      const double rsum = r[a] + r[b];
      // Overlapping pass-through siblings exert no force however they move, and once apart
      // (linear relative motion) they never meet again.
      if (d.squaredNorm() < rsum * rsum) {
        if (act[e] == NeighborList::kPassThrough) continue;
        return 0.0;  // a touching pair (cannot happen with no awake contact; be safe)
      }
      if (sa || sb) {
        t = std::min(t, timeToClose(d.norm() - rsum, v[sa ? b : a].norm(), g));
      } else {
        t = std::min(t, timeToTouch(d, v[b] - v[a], rsum));
      }
    }
  }
  return t;
}

void advanceFlight(ParticleStore& store, const Gravity& gravity, const std::uint8_t* asleep, double tau_s) {
  const std::size_t n = store.size();
  const std::uint8_t* zz = asleep;
  auto x = store.position();
  auto v = store.velocity();
  const auto [drop, dv] = flightChange(gravity, tau_s);
  for (std::size_t i = 0; i < n; ++i) {
    if (zz && zz[i]) continue;
    x[i] += tau_s * v[i] + drop;
    v[i] += dv;
  }
}

bool Simulation::ballisticJump() {
  const double dt = dt_;
  const FlightBound ground = groundFlightBound(store_, contact_setup_, asleepFlags(), end_time_ - time_);
  if (!ground.possible) return false;
  // No finite bound (nothing can ever meet and no end time): nothing to gain from a jump.
  const auto worth = [&](double t) { return std::isfinite(t) && t - kStepsBeforeContact * dt > kMinJumpSteps * dt; };
  if (!ground.any_awake || !worth(ground.time_s)) return false;
  // A listed pair with a polyhedron whose bounding spheres overlap stays listed and holds the pair
  // bound at 0: no jump, and no rebuild to learn it (tiled siblings fly apart like that, and the
  // rebuilds of those attempts were nearly all of a cube job's neighbour builds).
  if (shapes_ && shapePairWithinReach(store_, nl_, asleepFlags())) return false;
  // Pairs: a fresh list holds every pair within its skin; the rest stay apart for the jump if no
  // pair's separation changes by the skin.
  rebuildNeighbors();  // (may re-sort the particles)
  const double t =
      pairFlightBound_s(store_, nl_, asleepFlags(), skin_, config_.gravity_m_s2, ground.any_asleep, ground.time_s, worth);
  if (!worth(t)) return false;
  const double tau = t - kStepsBeforeContact * dt;
  if (snapshots_) writeFlightSnapshots(tau);
  advanceFlight(store_, config_.gravity, asleepFlags(), tau);
  if (shapes_) {  // a torque-free polyhedron turns about its fixed L
    rotatePolyhedraFreely(store_, poly_->indices(), asleepFlags(), tau);
    poly_->markPosesStale();
  }
  time_ += tau;
  ++ballistic_jumps_;
  ballistic_time_s_ += tau;
  rebuildNeighbors();
  updateTimeStep(false);  // the landing speed may need a shorter step
  computeForces(false);
  return true;
}

void Simulation::writeFlightSnapshots(double tau_s) {
  const double end = time_ + tau_s;
  if (!(next_snapshot_time_ <= end)) return;
  const std::size_t n = store_.size();
  const std::uint8_t* zz = sleep_speed_ > 0.0 ? store_.column(cols_.asleep).data() : nullptr;
  const auto x = store_.position();
  const auto v = store_.velocity();
  // Copies: the frames are drawn from these, the store stays at the start of the jump.
  std::vector<Vec3> xs(x.begin(), x.end()), vs(v.begin(), v.end());
  std::vector<Quat> qs(store_.orientation().begin(), store_.orientation().end());
  std::vector<Vec3> ws;
  const std::span<const std::uint32_t> polyhedra = poly_ ? poly_->indices() : std::span<const std::uint32_t>{};
  for (const std::uint32_t i : polyhedra) ws.push_back(store_.angularVelocity()[i]);
  const auto l = store_.angularMomentum();
  const auto inertia = store_.principalInertia();
  double turned = 0.0;  // the flight time the copies' orientations are at
  while (next_snapshot_time_ <= end) {
    const double s = next_snapshot_time_ - time_;
    // The jump's own formula at time s (sleepers stay where they are).
    const auto [drop, dv] = flightChange(config_.gravity, s);
    for (std::size_t i = 0; i < n; ++i) {
      if (zz && zz[i]) continue;
      xs[i] = x[i] + (s * v[i] + drop);
      vs[i] = v[i] + dv;
    }
    for (std::size_t k = 0; k < polyhedra.size(); ++k) {
      const std::uint32_t i = polyhedra[k];
      if (!(zz && zz[i])) rotateFreely(qs[i], ws[k], l[i], inertia[i], s - turned);
    }
    turned = s;
    snapshots_->write(store_, SnapshotPose{xs, vs, qs}, next_snapshot_time_);
    advanceSnapshotTime();
  }
}

}  // namespace rocksweep::engine
