// Contact force kernel: Hertz-Mindlin (no slip) with tangential history, Coulomb cap, damping
// calibrated from restitution, optional rolling resistance, optional breakage loading work.
// Compile-time switches keep the common path free of options a scene does not use.
#include <rocksweep/engine/simulation.hpp>

#include <algorithm>
#include <cmath>

#include <rocksweep/engine/contact_law.hpp>

namespace rocksweep::engine {

namespace {
const PairState kNoState{};
}  // namespace

template <bool kRolling, bool kBreakage, bool kCommit>
void Simulation::computeForcesT() {
  const std::size_t n = store_.size();
  const Vec3* x = store_.position().data();
  const Vec3* v = store_.velocity().data();
  const Vec3* w = store_.angularVelocity().data();
  const double* r = store_.radius().data();
  const double* m = store_.mass().data();
  const double* im = store_.invMass().data();
  const double* ii = store_.invInertia().data();
  const int* mat = store_.material().data();
  Vec3* f = store_.force().data();
  Vec3* tq = store_.torque().data();
  const std::uint32_t* off = nl_.offsets().data();
  const std::uint32_t* part = nl_.partners().data();
  PairState* hist = nl_.history().data();
  std::uint8_t* active = nl_.active().data();
  const PairCoefficients* pairs = config_.pairs.table.data();
  const int nm = config_.pairs.n;
  const double dt = dt_;
  const double g = config_.gravity_m_s2;
  const double overlap_limit = config_.numerics.max_overlap_fraction;

  double damp_J = 0.0, fric_J = 0.0, max_ov = 0.0;
  std::int64_t ov_i = -1, ov_j = -1;  // the worst pair (j = -1: the ground), for the failure message
  std::uint8_t* zz = sleep_speed_ > 0.0 ? store_.column(cols_.asleep).data() : nullptr;  // sleeping flags, if on
  // A sleeper wakes only for a touching body kWakeFactor times faster than the sleep speed
  // (hysteresis: neighbours still settling at about the sleep speed would otherwise keep waking it).
  const double wake_speed = kWakeFactor * sleep_speed_;
  const std::uint8_t* brk = store_.breakable().data();
  const bool ground_share = config_.ground_work_split == GroundWorkSplit::kCompliance;
  std::size_t awake_contacts = 0;    // contacts that involve an awake particle (free flight needs 0)
  std::uint64_t ground_impacts = 0;  // ground contacts that began this step
  double* load = kBreakage ? store_.column(cols_.loading_work).data() : nullptr;
  double* maxw = kBreakage ? store_.column(cols_.max_contact_work).data() : nullptr;
  Vec3* maxp = kBreakage ? store_.column(cols_.max_contact_point).data() : nullptr;

  if (config_.gravity.tilted()) {
    // A slope turns gravity, not the plane (gravity.hpp).
    const Vec3 g_vec = config_.gravity.vector_m_s2();
    for (std::size_t i = 0; i < n; ++i) {
      f[i] = m[i] * g_vec;
      tq[i].setZero();
    }
  } else {
    for (std::size_t i = 0; i < n; ++i) {
      f[i] = Vec3(0.0, 0.0, -m[i] * g);
      tq[i].setZero();
    }
  }
  // Rolling torque per particle (part of tq): step() books its work in the kicks that apply it.
  Vec3* rt = kRolling ? store_.column(cols_.rolling_torque).data() : nullptr;
  if constexpr (kRolling) std::fill(rt, rt + n, Vec3::Zero());
  if constexpr (kBreakage && kCommit) {
    std::fill(load, load + n, 0.0);
    std::fill(maxw, maxw + n, 0.0);
  }

  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 xi = x[i];
    const double ri = r[i];
    const PairCoefficients* prow = pairs + mat[i] * nm;
    Vec3 fi = Vec3::Zero(), ti = Vec3::Zero();
    for (std::uint32_t e = off[i]; e < off[i + 1]; ++e) {
      const std::uint32_t j = part[e];
      if (zz && zz[i] && zz[j]) continue;  // two sleepers: nothing moves, nothing changes
      const Vec3 d = x[j] - xi;
      const double rsum = ri + r[j];
      const double dist2 = d.squaredNorm();
      if (active[e] >= NeighborList::kPassThrough) [[unlikely]] {
        // Pass-through siblings; or a pair with a polyhedron (shape_forces.cpp).
        if (active[e] == NeighborList::kPassThrough && dist2 >= rsum * rsum) active[e] = 0;  // separated: ordinary now
        continue;
      }
      if (dist2 >= rsum * rsum) {
        if constexpr (kCommit) {
          if (active[e]) {
            // Contact just ended: book the second half of the last forces' trapezoids; the
            // spring energy left in the contact is lost with it. History ends with the contact.
            const Vec3 nrm = d.normalized();
            const Vec3 vrel = v[j] - v[i] - (r[j] * w[j] + ri * w[i]).cross(nrm);
            damp_J -= 0.5 * dt * hist[e].damping_force_N.dot(vrel);
            fric_J += -0.5 * dt * hist[e].spring_force_N.dot(vrel) + hist[e].spring_energy_J;
            active[e] = 0;
          }
        }
        continue;
      }
      const PairCoefficients& pc = prow[mat[j]];
      const HertzMindlin law{pc};
      const double dist = std::sqrt(dist2);
      const Vec3 nrm = d * (1.0 / dist);  // from i to j (one division, not three)
      const double delta = rsum - dist;
      const double rj = r[j];
      const double r_eff = ri * rj / rsum;
      const double m_eff = 1.0 / (im[i] + im[j]);
      const double ai = ri - 0.5 * delta, aj = rj - 0.5 * delta;
      // Velocity of j's contact point relative to i's.
      const Vec3 vrel = v[j] - v[i] - (aj * w[j] + ai * w[i]).cross(nrm);
      const double vn = vrel.dot(nrm);  // < 0: approaching
      if constexpr (kCommit) {
        // A body hitting a sleeper, or leaving one it held up, wakes it.
        if (zz && (zz[i] | zz[j]) && std::abs(vn) > wake_speed) zz[i] = zz[j] = 0, ++wake_ups_;
      }
      const HertzNormal nf = law.normal(r_eff, m_eff, delta, vn);
      const double cn = nf.cn;
      const double fn = nf.fn;  // on j along +n
      const Vec3 vt = vrel - vn * nrm;
      const double st = law.tangentialStiffness(law.sqrtRDelta(r_eff, delta));
      const double ct = law.tangentialDamping(cn);
      Vec3 ht = active[e] ? HertzMindlin::rotateHistory(hist[e].spring_m, nrm) : Vec3::Zero();
      if constexpr (kCommit) ht += vt * dt;
      const double ft_max = law.frictionCap_N(fn);
      [[maybe_unused]] const double fd_old_n = kBreakage && kCommit && active[e] ? hist[e].damping_force_N.dot(nrm) : 0.0;
      Vec3 fs, ftd;
      HertzMindlin::coulomb<SpringNorm::kStiffnessSquared>(ht, vt, st, ct, ft_max, fs, ftd);
      const Vec3 ft = fs + ftd;
      const Vec3 fd = (-cn * vn) * nrm + ftd;  // damping force on j
      if constexpr (!kCommit) {
        if (!active[e]) hist[e] = PairState{};
        hist[e].damping_force_N = fd;  // these forces drive the next half kick: trapezoid start
        hist[e].spring_force_N = fs;
        active[e] = 1;
      }
      if constexpr (kCommit) {
        // Damping: trapezoid work. Friction: spring work not stored in the spring (sliding, and
        // the Mindlin stiffness change with overlap, which makes the spring non-conservative).
        const double us = HertzMindlin::springEnergy_J(st, ht);
        const PairState& old = active[e] ? hist[e] : kNoState;
        damp_J -= 0.5 * dt * (fd + old.damping_force_N).dot(vrel);
        fric_J += -0.5 * dt * (fs + old.spring_force_N).dot(vrel) - (us - old.spring_energy_J);
        hist[e].spring_m = ht;
        hist[e].damping_force_N = fd;
        hist[e].spring_force_N = fs;
        hist[e].spring_energy_J = us;
        active[e] = 1;
        if (delta > max_ov * std::min(ri, rj)) {
          max_ov = delta / std::min(ri, rj);
          ov_i = static_cast<std::int64_t>(i), ov_j = j;
        }
      }
      if constexpr (kCommit) ++awake_contacts;  // (two sleepers were skipped above)
      const Vec3 fj = fn * nrm + ft;
      f[j] += fj;
      fi -= fj;
      const Vec3 nxft = nrm.cross(ft);
      ti -= ai * nxft;
      tq[j] -= aj * nxft;
      if constexpr (kRolling) {
        if (pc.rolling_friction > 0.0) {
          const Vec3 wrel = w[i] - w[j];
          const double wn = wrel.norm();
          if (wn > 0.0) {
            // Constant resistance (Ai et al. 2011, model A), never more than stops the relative
            // rotation within one step: a larger one reverses it every step (chatter), and the
            // ledger books that as dissipation that never happened.
            const double i_eff = 1.0 / (ii[i] + ii[j]);
            const double mr = std::min(pc.rolling_friction * r_eff * std::abs(fn), i_eff * wn / dt);
            const Vec3 tr = (mr / wn) * wrel;
            ti -= tr;
            tq[j] += tr;
            rt[i] -= tr;
            rt[j] += tr;
          }
        }
      }
      if constexpr (kBreakage && kCommit) {
        if (vn < 0.0 && (brk[i] | brk[j])) {
          // F_n d(delta) over the step while the overlap grows: the elastic part exactly (from the
          // overlap before the step), the damping part by the trapezoid rule, as the ledger books it.
          // F_n(new) dt alone over-counts by ~dt / contact time (+13 % at dt_fraction 0.2 before
          // any fragment exists, when the block's own step is coarse).
          const double work = law.normalEnergy_J(r_eff, delta) - law.normalEnergy_J(r_eff, std::max(0.0, delta + vn * dt)) +
                              0.5 * (-cn * vn + fd_old_n) * (-vn) * dt;
          const double wi = work * pc.load_share_first, wj = work - wi;  // by compliance (material.hpp)
          load[i] += wi;
          load[j] += wj;
          if (wi > maxw[i]) {
            maxw[i] = wi;
            maxp[i] = xi + ai * nrm;
          }
          if (wj > maxw[j]) {
            maxw[j] = wj;
            maxp[j] = xi + ai * nrm;
          }
        }
      }
    }
    f[i] += fi;
    tq[i] += ti;
  }

  if (config_.has_ground) {
    const double zg = config_.ground_z_m;
    const PairCoefficients* gcol = pairs + config_.ground_material;  // at(mat, ground) = mat*nm + g
    PairState* gh = store_.column(cols_.ground_history).data();
    std::uint8_t* gactive = store_.column(cols_.ground_active).data();
    const std::int32_t* shp = shapes_ ? store_.shapeIndex().data() : nullptr;  // polyhedra: shape_forces.cpp
    for (std::size_t i = 0; i < n; ++i) {
      if (zz && zz[i]) continue;  // a sleeper's ground contact keeps its state
      if (shp && shp[i] >= 0) continue;
      const double delta = zg - (x[i].z() - r[i]);
      if (delta <= 0.0) {
        if constexpr (kCommit) {
          if (gactive[i]) {
            const Vec3 vc = v[i] + w[i].cross(Vec3(0.0, 0.0, -r[i]));
            damp_J -= 0.5 * dt * gh[i].damping_force_N.dot(vc);
            fric_J += -0.5 * dt * gh[i].spring_force_N.dot(vc) + gh[i].spring_energy_J;
            gactive[i] = 0;
          }
        }
        continue;
      }
      const PairCoefficients& pc = gcol[mat[i] * nm];
      const HertzMindlin law{pc};
      const double ri = r[i];
      const double a = ri - delta;    // lever arm to the contact point on the plane
      const Vec3 nrm(0.0, 0.0, 1.0);  // from the ground into the particle
      // Velocity of the particle's contact point (the ground is at rest).
      const Vec3 vc = v[i] + w[i].cross(-a * nrm);
      const double vn = vc.z();  // < 0: approaching
      const HertzNormal nf = law.normal(ri, m[i], delta, vn);
      const double cn = nf.cn;
      const double fn = nf.fn;
      const Vec3 vt(vc.x(), vc.y(), 0.0);
      const double st = law.tangentialStiffness(law.sqrtRDelta(ri, delta));
      const double ct = law.tangentialDamping(cn);
      Vec3 ht = gactive[i] ? Vec3(gh[i].spring_m.x(), gh[i].spring_m.y(), 0.0) : Vec3::Zero();
      if constexpr (kCommit) ht += vt * dt;
      const double ft_max = law.frictionCap_N(fn);
      [[maybe_unused]] const double fd_old_n = kBreakage && kCommit && gactive[i] ? gh[i].damping_force_N.z() : 0.0;
      Vec3 fs, ftd;
      HertzMindlin::coulomb<SpringNorm::kStiffnessSquared>(ht, vt, st, ct, ft_max, fs, ftd);
      const Vec3 ft = fs + ftd;
      const Vec3 fd = (-cn * vn) * nrm + ftd;  // damping force on the particle
      if constexpr (!kCommit) {
        if (!gactive[i]) gh[i] = PairState{};
        gh[i].damping_force_N = fd;
        gh[i].spring_force_N = fs;
        gactive[i] = 1;
      }
      if constexpr (kCommit) {
        const double us = HertzMindlin::springEnergy_J(st, ht);
        const PairState& old = gactive[i] ? gh[i] : kNoState;
        damp_J -= 0.5 * dt * (fd + old.damping_force_N).dot(vc);
        fric_J += -0.5 * dt * (fs + old.spring_force_N).dot(vc) - (us - old.spring_energy_J);
        gh[i].spring_m = ht;
        gh[i].damping_force_N = fd;
        gh[i].spring_force_N = fs;
        gh[i].spring_energy_J = us;
        ground_impacts += gactive[i] ? 0 : 1;
        gactive[i] = 1;
        ++awake_contacts;
        if (delta > max_ov * ri) max_ov = delta / ri, ov_i = static_cast<std::int64_t>(i), ov_j = -1;
      }
      f[i] += fn * nrm + ft;
      tq[i] += (-a * nrm).cross(ft);
      if constexpr (kRolling) {
        if (pc.rolling_friction > 0.0) {
          const double wn = w[i].norm();
          if (wn > 0.0) {
            const double mr = std::min(pc.rolling_friction * ri * std::abs(fn), wn / (ii[i] * dt));
            tq[i] -= (mr / wn) * w[i];
            rt[i] -= (mr / wn) * w[i];
          }
        }
      }
      if constexpr (kBreakage && kCommit) {
        if (vn < 0.0 && brk[i]) {
          const double work = (law.normalEnergy_J(ri, delta) - law.normalEnergy_J(ri, std::max(0.0, delta + vn * dt)) +
                               0.5 * (-cn * vn + fd_old_n) * (-vn) * dt) *
                              (ground_share ? pc.load_share_first : 1.0);
          load[i] += work;
          if (work > maxw[i]) {
            maxw[i] = work;
            maxp[i] = x[i] - a * nrm;
          }
        }
      }
    }
  }

  if constexpr (kCommit) {
    damping_J_ += damp_J;
    friction_J_ += fric_J;
    max_overlap_fraction_seen_ = std::max(max_overlap_fraction_seen_, max_ov);
    awake_contacts_ = awake_contacts;
    ground_impacts_ += ground_impacts;
    if (max_ov > overlap_limit && !overlap_exceeded_) {
      overlap_exceeded_ = true;
      overlap_pair_ = {ov_i, ov_j};
    }
  }
}

void Simulation::computeForces(bool commit) {
  const bool rolling = config_.rolling_resistance;
  const bool breakage = breakage_active_;
  if (commit) {
    if (rolling) {
      breakage ? computeForcesT<true, true, true>() : computeForcesT<true, false, true>();
    } else {
      breakage ? computeForcesT<false, true, true>() : computeForcesT<false, false, true>();
    }
  } else {
    rolling ? computeForcesT<true, false, false>() : computeForcesT<false, false, false>();
  }
  if (shapes_) computeShapeForces(commit);
}

}  // namespace rocksweep::engine
