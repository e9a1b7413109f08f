// The contacts of polyhedra (contact/polyhedral_contacts.hpp).
#include <rocksweep/engine/contact/polyhedral_contacts.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

#include <rocksweep/engine/contact_law.hpp>
#include <rocksweep/engine/shape/polyhedral_contact_law.hpp>
#include <rocksweep/engine/shape/rigid_rotation.hpp>

namespace rocksweep::engine {
namespace {

using shape::BodyState;
using shape::ContactGeometry;
using shape::ContactResponse;
using shape::PolyhedralHertzLaw;

const PairState kNoShapeState{};

bool keyLess(const ShapeContact& x, const ShapeContact& y) { return x.id_a != y.id_a ? x.id_a < y.id_a : x.id_b < y.id_b; }

}  // namespace

PolyhedralContacts::PolyhedralContacts() : narrow_(std::make_unique<shape::NarrowPhase>()) {}

void PolyhedralContacts::refresh(const ParticleStore& store) {
  const auto shp = store.shapeIndex();
  poly_index_.clear();
  for (std::size_t i = 0; i < shp.size(); ++i)
    if (shp[i] >= 0) poly_index_.push_back(static_cast<std::uint32_t>(i));
  poses_stale_ = true;  // the store carried (or defaulted) the poses: all are set again
}

void PolyhedralContacts::rebuildPairs(const ParticleStore& store, NeighborList& nl) {
  std::vector<ShapeContact>& old = old_pairs_;
  old.swap(pairs_);
  pairs_.clear();
  std::sort(old.begin(), old.end(), keyLess);
  const auto shp = store.shapeIndex();
  const auto ids = store.id();
  const auto off = nl.offsets();
  const auto part = nl.partners();
  auto act = nl.active();
  for (std::size_t i = 0; i + 1 < off.size(); ++i) {
    for (std::uint32_t e = off[i]; e < off[i + 1]; ++e) {
      const std::uint32_t j = part[e];
      if (shp[i] < 0 && shp[j] < 0) continue;
      act[e] = NeighborList::kShapePair;
      // A: the polyhedron of a mixed pair, else the smaller stable id.
      const bool i_first = shp[j] < 0 || (shp[i] >= 0 && ids[i] < ids[j]);
      ShapeContact c;
      c.a = i_first ? static_cast<std::uint32_t>(i) : j;
      c.b = i_first ? j : static_cast<std::uint32_t>(i);
      c.id_a = ids[c.a];
      c.id_b = ids[c.b];
      const auto it = std::lower_bound(old.begin(), old.end(), c, keyLess);
      if (it != old.end() && it->id_a == c.id_a && it->id_b == c.id_b) {
        const std::uint32_t a = c.a, b = c.b;
        c = *it;
        c.a = a, c.b = b;
      }
      c.apart_gap_m = 0.0;  // the odometers start again
      pairs_.push_back(c);
    }
  }
  turn_rad_.assign(store.size(), 0.0);
}

void PolyhedralContacts::advanceOdometers(const ParticleStore& store, double dt_s, const std::uint8_t* asleep) {
  const auto l = store.angularMomentum();
  const auto inertia = store.principalInertia();
  for (std::uint32_t i : poly_index_) {
    if (asleep && asleep[i]) continue;
    // NO_SQUISH's five axis flows turn by h |L_k| / I_k each, with sum h = 3 dt: at most 3 dt |L| / I_min.
    turn_rad_[i] += 3.0 * dt_s * l[i].norm() / inertia[i].minCoeff();
  }
}

// (Every pair asks this every step: inlined, and squared for no square root.)
[[gnu::always_inline]] inline bool PolyhedralContacts::stillApart(const ShapeContact& c, const Vec3* x) const {
  if (!(c.apart_gap_m > 0.0)) return false;
  // Distance of B's vertices from a face plane of A (or the bodies' projections on an axis):
  // it changes by at most the relative displacement of the centres, plus A's turn times the
  // lever of B's vertices about A's centre and B's turn times B's radius, both within the lever
  // when the gap was measured (a turn by t moves a point at distance rho by at most t rho). The
  // margin covers the rounding of the face test (an axis gap comes less its own).
  const double turn = turn_rad_[c.a] + turn_rad_[c.b] - c.apart_turn_rad;
  const double room = (1.0 - 1e-6) * c.apart_gap_m - turn * c.apart_lever_m;  // for the displacement
  return room > 0.0 && ((x[c.b] - x[c.a]) - c.apart_offset_m).squaredNorm() < room * room;
}

void PolyhedralContacts::rememberGap(ShapeContact& c, const Vec3* x, std::span<const shape::WorldPolyhedron> world) const {
  c.apart_offset_m = x[c.b] - x[c.a];
  const double lever = c.apart_offset_m.norm() + world[c.a].boundingRadius_m() + world[c.b].boundingRadius_m();
  c.apart_gap_m = c.cache.gap_m > 1e-9 * lever ? c.cache.gap_m : 0.0;
  c.apart_turn_rad = turn_rad_[c.a] + turn_rad_[c.b];
  c.apart_lever_m = lever;
}

void PolyhedralContacts::updatePoses(ParticleStore& store, const EngineColumns& cols, const std::uint8_t* asleep, bool remember) {
  const auto x = store.position();
  const auto q = store.orientation();
  const auto l = store.angularMomentum();
  const auto inertia = store.principalInertia();
  const std::uint8_t* zz = asleep;
  auto world = store.column(cols.world);
  auto inv_inertia_world = store.column(cols.inv_inertia_world);
  // (Every polyhedron's, sleepers too: a contact may wake one before its spin is read.)
  if (remember && !poses_stale_) old_spin_.resize(store.size());
  for (std::uint32_t i : poly_index_) {
    if (remember && !poses_stale_) old_spin_[i] = inv_inertia_world[i] * l[i];
    if (!poses_stale_ && zz && zz[i]) continue;  // a sleeper's pose has not changed
    world[i].set(store.polyhedron(i), x[i], q[i]);
    inv_inertia_world[i] = shape::inverseInertiaWorld(q[i], inertia[i].cwiseInverse());
  }
  poses_stale_ = false;
}

void PolyhedralContacts::rememberLastPose(const ParticleStore& store, const EngineColumns& cols, const ContactSetup& setup,
                                          const StepContext& step) {
  // (The trapezoids of a contact's last forces also need its bodies' spin at the last pose, R I^-1
  // R^T of that pose with their present angular momentum, the first half of the rotational
  // trapezoid: updatePoses keeps it, old_spin_.)
  // The vertex heights at the last pose (the poses are that pose's until updatePoses), for the
  // ground contacts' time-integration error.
  if (setup.has_ground) {
    const auto world0 = store.column(cols.world);
    const auto x0 = store.position();
    const auto v0 = store.velocity();
    const auto r0 = store.radius();
    old_vertex_at_.assign(store.size(), -1);
    old_vertex_z_m_.clear();
    if (!poses_stale_)
      for (std::uint32_t i : poly_index_) {
        // Only a body whose bounding sphere reached below the ground at either pose has a vertex there.
        const double z_low = std::min(x0[i].z(), world0[i].centre_m().z()) - r0[i];
        if ((step.asleep && step.asleep[i]) || z_low >= setup.ground_z_m) continue;
        // The last pose is the last step's only if the body drifted by dt v since (not after a
        // ballistic jump).
        if ((x0[i] - world0[i].centre_m()).norm() > 1.01 * step.dt_s * v0[i].norm() + 1e-12 * r0[i]) continue;
        old_vertex_at_[i] = static_cast<std::int64_t>(old_vertex_z_m_.size());
        for (const Vec3& a : world0[i].arms()) old_vertex_z_m_.push_back(world0[i].centre_m().z() + a.z());
      }
  }
}

// Each Hertz point of i's ground contact over the step: the trapezoid of its end forces against
// its energy change (as for spheres: contact_law.hpp normalSpringError_J), added to `integ_J`.
void PolyhedralContacts::groundSpringError_J(std::size_t i, const ParticleStore& store, const ContactSetup& setup,
                                             const shape::WorldPolyhedron& world, double& integ_J) const {
  const HertzMindlin law{setup.pairs->at(store.material()[i], setup.ground_material)};
  const double sqrt_r = std::sqrt(store.polyhedron(i).equivalentRadius_m());
  const double zg = setup.ground_z_m, z = store.position()[i].z();
  const double* z_old = old_vertex_z_m_.data() + old_vertex_at_[i];
  const auto arms = world.arms();
  for (std::size_t k = 0; k < arms.size(); ++k) {
    const double d_new = zg - (z + arms[k].z()), d_old = zg - z_old[k];
    if (!(d_new > 0.0) && !(d_old > 0.0)) continue;
    const auto fu = [&](double d, double& f, double& u) {
      f = u = 0.0;
      if (d > 0.0) {
        const double s = std::sqrt(d);
        f = law.pointsForce_N(sqrt_r, d * s), u = law.pointsEnergy_J(sqrt_r, d * d * s);
      }
    };
    double f0, u0, f1, u1;
    fu(d_old, f0, u0), fu(d_new, f1, u1);
    integ_J += 0.5 * (f0 + f1) * (d_new - d_old) - (u1 - u0);
  }
}

template <bool kBreakage, bool kCommit>
void PolyhedralContacts::forces(ParticleStore& store, const EngineColumns& cols, const ContactSetup& setup,
                                const StepContext& step, ContactTally& t) {
  const bool poses_stale_at_start = poses_stale_;
  if constexpr (kCommit) rememberLastPose(store, cols, setup, step);
  updatePoses(store, cols, step.asleep, kCommit);
  const Vec3* x = store.position().data();
  const Vec3* v = store.velocity().data();
  const Vec3* w = store.angularVelocity().data();
  const double* r = store.radius().data();
  const double* im = store.invMass().data();
  const double* ii = store.invInertia().data();
  const int* mat = store.material().data();
  const std::int32_t* shp = store.shapeIndex().data();
  const std::uint8_t* brk = store.breakable().data();
  Vec3* f = store.force().data();
  Vec3* tq = store.torque().data();
  const double dt = step.dt_s;
  std::uint8_t* zz = step.asleep;
  const double wake_speed = step.wake_speed_m_s;
  const bool ground_share = setup.ground_compliance_split;
  double* load = kBreakage ? store.column(cols.loading_work).data() : nullptr;
  double* maxw = kBreakage ? store.column(cols.max_contact_work).data() : nullptr;
  Vec3* maxp = kBreakage ? store.column(cols.max_contact_point).data() : nullptr;
  const auto world = store.column(cols.world);
  const auto inv_inertia_world = store.column(cols.inv_inertia_world);
  const auto shape_ground = store.column(cols.shape_ground);
  if (turn_rad_.size() != store.size()) {  // no build since the particle set changed: no gap stands
    turn_rad_.assign(store.size(), 0.0);
    for (ShapeContact& c : pairs_) c.apart_gap_m = 0.0;
  }
  if constexpr (kCommit) advanceOdometers(store, step.dt_s, step.asleep);
  RunningTally sums = RunningTally::from(t);
  // (References, not a structured binding: lambdas capture them on every compiler.)
  double &damp_J = sums.damp_J, &fric_J = sums.fric_J, &max_ov = sums.max_ov;
  std::int64_t &ov_i = sums.ov_i, &ov_j = sums.ov_j;
  std::size_t& awake_contacts = sums.awake_contacts;
  std::uint64_t &ground_impacts = sums.ground_impacts, &wake_ups = sums.wake_ups;

  const auto body = [&](std::size_t i) {
    BodyState s;
    s.centre_m = x[i];
    s.velocity_m_s = v[i];
    s.angular_velocity_rad_s = w[i];
    s.inv_mass_1_kg = im[i];
    s.inv_inertia_world = shp[i] >= 0 ? inv_inertia_world[i] : Eigen::Matrix3d(ii[i] * Eigen::Matrix3d::Identity());
    return s;
  };
  const auto sizeOf = [&](std::size_t i) { return shp[i] >= 0 ? store.polyhedron(i).equivalentRadius_m() : r[i]; };
  // Velocity of B's material point at p relative to A's (B = the ground when b < 0).
  // With the spins and centres of one pose (`drift` 1: the last evaluation's, before this step's
  // drift dt v, for its forces' half of the trapezoids).
  const auto pointVelocity = [&](std::size_t a, std::int64_t b, const Vec3& p, const Vec3& spin_a, const Vec3& spin_b,
                                 double drift) {
    Vec3 u = -(v[a] + spin_a.cross(p - (x[a] - drift * dt * v[a])));
    if (b >= 0) u += v[b] + spin_b.cross(p - (x[b] - drift * dt * v[b]));
    return u;
  };
  const auto relativeVelocity = [&](std::size_t a, std::int64_t b, const Vec3& p) {
    return pointVelocity(a, b, p, w[a], b >= 0 ? w[b] : Vec3(Vec3::Zero()), 0.0);
  };
  // Each body's spin at the last pose with its present angular momentum (kept by updatePoses).
  const auto oldSpins = [&](std::size_t a, std::int64_t b) -> std::array<Vec3, 2> {
    const auto spin = [&](std::size_t j) { return shp[j] >= 0 ? old_spin_[j] : w[j]; };
    if (b < 0) return {spin(a), Vec3::Zero()};
    return {spin(a), spin(static_cast<std::size_t>(b))};
  };
  const auto relativeVelocityOld = [&](const ShapeContact& c, std::size_t a, std::int64_t b) {
    const std::array<Vec3, 2> spin = oldSpins(a, b);
    return pointVelocity(a, b, c.point_m, spin[0], spin[1], 1.0);
  };
  // A contact that has just opened: the second half of the last forces' trapezoids; the spring
  // energy left is lost with it (as for spheres).
  const auto close = [&](ShapeContact& c, std::size_t a, std::int64_t b) {
    if (c.touching) {  // (apart, they are zero already: a pair apart reads one cache line)
      c.elastic_force_N.setZero(), c.elastic_torque_a_N_m.setZero(), c.elastic_torque_b_N_m.setZero();
      c.touching = 0;
      c.elastic_J = 0.0;
    }
    if constexpr (kCommit) {
      if (c.active) {
        const Vec3 u = poses_stale_at_start ? relativeVelocity(a, b, c.point_m) : relativeVelocityOld(c, a, b);
        damp_J -= 0.5 * dt * c.state.damping_force_N.dot(u);
        fric_J += -0.5 * dt * c.state.spring_force_N.dot(u) + c.state.spring_energy_J;
        c.active = 0;
      }
    }
  };
  // A touching contact: the law's response, the ledger and the loading work. Returns the response.
  const auto touch = [&](ShapeContact& c, const ContactGeometry& g, std::size_t a, std::int64_t b, const BodyState& sa,
                         const BodyState& sb, const PairCoefficients& pc, double share_a) {
    const PolyhedralHertzLaw law(pc);
    const ContactResponse res = law.respond(g, c.r_star_m, sa, sb, c.active ? c.state.spring_m : Vec3::Zero(), dt, kCommit);
    const PairState& old = c.active ? c.state : kNoShapeState;
    const double u_old = c.active ? c.elastic_J : 0.0;
    if constexpr (kCommit) {
      const double vn = res.normal_velocity_m_s;
      if (zz && (zz[a] | (b >= 0 ? zz[b] : std::uint8_t{0})) && std::abs(vn) > wake_speed) {
        zz[a] = 0;
        if (b >= 0) zz[b] = 0;
        ++wake_ups;
      }
      const Vec3& u = res.relative_velocity_m_s;
      const Vec3 u_then = c.active && !poses_stale_at_start ? relativeVelocityOld(c, a, b) : u;  // at the last forces' end
      damp_J -= 0.5 * dt * (res.damping_force_N.dot(u) + old.damping_force_N.dot(u_then));
      fric_J +=
          -0.5 * dt * (res.spring_force_N.dot(u) + old.spring_force_N.dot(u_then)) - (res.spring_energy_J - old.spring_energy_J);
      if constexpr (kBreakage) {
        if (vn < 0.0 && (brk[a] | (b >= 0 ? brk[b] : std::uint8_t{0}))) {
          // F_n d(delta) while the overlap grows: the elastic part exactly (the energy stored
          // since the last evaluation), the damping part by the trapezoid rule.
          const double work = std::max(0.0, res.elastic_energy_J - u_old) +
                              0.5 * (res.damping_force_N.dot(g.normal) + old.damping_force_N.dot(g.normal)) * (-vn) * dt;
          const double wa = work * share_a, wb = work - wa;
          load[a] += wa;
          if (wa > maxw[a]) maxw[a] = wa, maxp[a] = g.point_m;
          if (b >= 0) {
            const auto bb = static_cast<std::size_t>(b);
            load[bb] += wb;
            if (wb > maxw[bb]) maxw[bb] = wb, maxp[bb] = g.point_m;
          }
        }
      }
      c.state.spring_m = res.spring_m;
      c.state.spring_energy_J = res.spring_energy_J;
      ++awake_contacts;
    } else {
      if (!c.active) c.state = PairState{};
    }
    c.state.damping_force_N = res.damping_force_N;
    c.state.spring_force_N = res.spring_force_N;
    c.elastic_J = res.elastic_energy_J;
    c.normal = g.normal;
    c.depth_m = g.depth_m;
    c.hertz_depth_m = res.hertz_depth_m;
    c.hertz_r_star_m = res.hertz_r_star_m;
    c.elastic_force_N = res.elastic_force_on_b_N;
    c.elastic_torque_a_N_m = res.elastic_torque_on_a_N_m;
    c.elastic_torque_b_N_m = res.elastic_torque_on_b_N_m;
    c.point_m = g.point_m;
    c.active = 1;
    c.touching = 1;
    return res;
  };

  if (setup.has_ground) {
    const double zg = setup.ground_z_m;
    const shape::Plane ground{Vec3::UnitZ(), zg};
    const BodyState rest;  // the ground: at rest, infinite mass
    for (std::uint32_t i : poly_index_) {
      if (zz && zz[i]) continue;  // a sleeper's ground contact keeps its state
      ShapeContact& c = shape_ground[i];
      ContactGeometry g;
      if (x[i].z() - r[i] < zg) g = narrow_->polyhedronHalfSpace(world[i], ground);
      if constexpr (kCommit) {
        if (old_vertex_at_.size() == store.size() && old_vertex_at_[i] >= 0)
          groundSpringError_J(i, store, setup, world[i], sums.integ_J);
      }
      if (!g.touching) {
        close(c, i, -1);
        continue;
      }
      const PairCoefficients& pc = setup.pairs->at(mat[i], setup.ground_material);
      const double r_eq = store.polyhedron(i).equivalentRadius_m();
      c.r_star_m = r_eq;
      if constexpr (kCommit) ground_impacts += c.active ? 0 : 1;
      const ContactResponse res = touch(c, g, i, -1, body(i), rest, pc, ground_share ? pc.load_share_first : 1.0);
      f[i] -= res.force_on_b_N;
      tq[i] += res.torque_on_a_N_m;
      if constexpr (kCommit) {
        if (g.depth_m > max_ov * r_eq) max_ov = g.depth_m / r_eq, ov_i = static_cast<std::int64_t>(i), ov_j = -1;
      }
    }
  }

  ContactGeometry g;  // one for every pair: most pairs are apart, and a fresh one costs its zeros
  for (ShapeContact& c : pairs_) {
    const std::size_t a = c.a, b = c.b;
    if (zz && zz[a] && zz[b]) continue;  // two sleepers: nothing moves, nothing changes
    const double rs = r[a] + r[b];
    g.touching = false;  // (what follows reads g only where a test set it and it touches)
    if ((x[b] - x[a]).squaredNorm() < rs * rs) {
      if (shp[b] < 0) {
        g = narrow_->polyhedronSphere(world[a], x[b], r[b]);
      } else if (stillApart(c, x)) {
        ++skipped_tests_;
      } else {
        // The last contact point, while touching, is a likely point inside both (it skips the
        // separation tests of a pair that stays in contact; the result does not depend on it).
        g = narrow_->polyhedronPolyhedron(world[a], world[b], c.cache, c.touching ? &c.point_m : nullptr);
        if (g.touching)
          c.apart_gap_m = 0.0;
        else
          rememberGap(c, x, world);
      }
    }
    // The pair's spring over the step (as the sphere kernels book theirs, contact_law.hpp
    // normalSpringError_J): Verlet's trapezoid work of the elastic force and torques, at the last
    // and this evaluation, over the drift dt v and the turns dt omega (each end's omega at its
    // pose), against the elastic energy's change. The last evaluation's end (none if it was apart):
    const auto oldEnd = [&](double& u_old) {
      u_old = c.elastic_J;
      const std::array<Vec3, 2> spin_old = oldSpins(a, static_cast<std::int64_t>(b));
      return c.elastic_force_N.dot(v[b] - v[a]) + c.elastic_torque_a_N_m.dot(spin_old[0]) +
             c.elastic_torque_b_N_m.dot(spin_old[1]);
    };
    const bool book_old = kCommit && c.touching && !poses_stale_at_start;
    if (!g.touching) {
      if (book_old) {
        double u_old;
        const double work = oldEnd(u_old);
        sums.integ_J += -0.5 * dt * work + u_old;
      }
      close(c, a, static_cast<std::int64_t>(b));
      continue;
    }
    double work_old = 0.0, u_old = 0.0;
    if (book_old) work_old = oldEnd(u_old);
    const bool book_new = kCommit && !(c.touching && poses_stale_at_start);
    const PairCoefficients& pc = setup.pairs->at(mat[a], mat[b]);
    const double ra = sizeOf(a), rb = sizeOf(b);
    c.r_star_m = PolyhedralHertzLaw::equivalentRadius(ra, rb);
    const ContactResponse res = touch(c, g, a, static_cast<std::int64_t>(b), body(a), body(b), pc, pc.load_share_first);
    if constexpr (kCommit) {
      if (book_new) {
        const double work = work_old + res.elastic_force_on_b_N.dot(v[b] - v[a]) + res.elastic_torque_on_a_N_m.dot(w[a]) +
                            res.elastic_torque_on_b_N_m.dot(w[b]);
        sums.integ_J += -0.5 * dt * work - (res.elastic_energy_J - u_old);
      }
    }
    f[b] += res.force_on_b_N;
    f[a] -= res.force_on_b_N;
    tq[a] += res.torque_on_a_N_m;
    tq[b] += res.torque_on_b_N_m;
    if constexpr (kCommit) {
      const double rmin = std::min(ra, rb);
      if (g.depth_m > max_ov * rmin)
        max_ov = g.depth_m / rmin, ov_i = static_cast<std::int64_t>(a), ov_j = static_cast<std::int64_t>(b);
    }
  }

  sums.writeTo(t);
}

template void PolyhedralContacts::forces<false, false>(ParticleStore&, const EngineColumns&, const ContactSetup&,
                                                       const StepContext&, ContactTally&);
template void PolyhedralContacts::forces<false, true>(ParticleStore&, const EngineColumns&, const ContactSetup&,
                                                      const StepContext&, ContactTally&);
template void PolyhedralContacts::forces<true, true>(ParticleStore&, const EngineColumns&, const ContactSetup&,
                                                     const StepContext&, ContactTally&);

double PolyhedralContacts::elasticEnergy_J(const ParticleStore& store, const EngineColumns& cols,
                                           std::span<const std::uint8_t> selected) const {
  double u = 0.0;
  for (const ShapeContact& c : pairs_)
    if (c.touching && (selected[c.a] || selected[c.b])) u += c.elastic_J + c.state.spring_energy_J;
  const auto shape_ground = store.column(cols.shape_ground);
  for (std::uint32_t i : poly_index_) {
    const ShapeContact& c = shape_ground[i];
    if (c.touching && selected[i]) u += c.elastic_J + c.state.spring_energy_J;
  }
  return u;
}

std::vector<std::pair<Vec3, double>> PolyhedralContacts::contactLimits(std::size_t i, const ParticleStore& store,
                                                                       const EngineColumns& cols, bool has_ground) const {
  std::vector<std::pair<Vec3, double>> limits;
  if (!store.isPolyhedron(i)) return limits;
  const ShapeContact& on_ground = store.column(cols.shape_ground)[i];
  if (has_ground && on_ground.touching) limits.emplace_back(Vec3::UnitZ(), on_ground.depth_m);
  for (const ShapeContact& c : pairs_)
    if (c.touching && (c.a == i || c.b == i)) limits.emplace_back(c.a == i ? Vec3(-c.normal) : c.normal, c.depth_m);
  return limits;
}

Vec3 PolyhedralContacts::pushOut_m(std::size_t i, const ParticleStore& store, const EngineColumns& cols, bool has_ground) const {
  if (!store.isPolyhedron(i)) return Vec3::Zero();
  // Constraints u . d >= depth (d: away from what it touches). u is the least-squares solution
  // over the violated ones (an active set, re-chosen until it holds): the shortest push that clears
  // every contact when that is possible, and never longer than the deepest contact. A body pressed
  // from opposite sides keeps part of both overlaps (booked as new contact energy). Cyclic
  // projections, before engine 0.9.0, ran off along the wedge between two nearly opposite
  // contacts: a fragment set pushed 5.4 cm into a third body (4.5 MJ of new contact energy).
  const std::vector<std::pair<Vec3, double>> limits = contactLimits(i, store, cols, has_ground);
  double deepest = 0.0;
  for (const auto& l : limits) deepest = std::max(deepest, l.second);
  if (!(deepest > 0.0)) return Vec3::Zero();
  std::vector<std::uint8_t> active(limits.size(), 0);
  Vec3 u = Vec3::Zero();
  for (int round = 0; round < 20; ++round) {
    bool changed = false;
    for (std::size_t k = 0; k < limits.size(); ++k) {
      const bool violated = limits[k].second - u.dot(limits[k].first) > 1e-9 * deepest;
      if (violated && !active[k]) active[k] = 1, changed = true;
    }
    if (!changed) break;
    Eigen::Matrix3d m = 1e-12 * Eigen::Matrix3d::Identity();
    Vec3 b = Vec3::Zero();
    for (std::size_t k = 0; k < limits.size(); ++k)
      if (active[k]) m += limits[k].first * limits[k].first.transpose(), b += limits[k].second * limits[k].first;
    u = m.ldlt().solve(b);
  }
  const double len = u.norm();
  return len > deepest ? Vec3(u * (deepest / len)) : u;
}

}  // namespace rocksweep::engine
