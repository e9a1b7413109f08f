// The sphere contact kernels (docs/MODEL.md §1): Hertz-Mindlin (no slip) with tangential
// history, Coulomb cap, restitution-calibrated damping, optional rolling resistance and breakage
// loading work, for sphere pairs of the neighbour list and spheres on the ground. Compile-time
// switches keep the common path free of options a scene does not use. The law itself is
// HertzMindlin (contact_law.hpp); these loops only gather, apply and book.
#include <rocksweep/engine/contact/sphere_kernels.hpp>

#include <algorithm>
#include <cmath>

#include <rocksweep/engine/contact_law.hpp>

namespace rocksweep::engine {

namespace {
const PairState kNoSphereState{};

// What both sphere kernels read and write, taken from the store once per evaluation.
template <bool kRolling, bool kBreakage>
struct SphereArrays {
  SphereArrays(ParticleStore& store, const EngineColumns& cols, const ContactSetup& setup, const StepContext& step)
      : n(store.size()),
        x(store.position().data()),
        v(store.velocity().data()),
        w(store.angularVelocity().data()),
        r(store.radius().data()),
        m(store.mass().data()),
        im(store.invMass().data()),
        ii(store.invInertia().data()),
        mat(store.material().data()),
        f(store.force().data()),
        tq(store.torque().data()),
        pairs(setup.pairs->table.data()),
        nm(setup.pairs->n),
        dt(step.dt_s),
        zz(step.asleep),
        brk(store.breakable().data()),
        load(kBreakage ? store.column(cols.loading_work).data() : nullptr),
        maxw(kBreakage ? store.column(cols.max_contact_work).data() : nullptr),
        maxp(kBreakage ? store.column(cols.max_contact_point).data() : nullptr),
        rt(kRolling ? store.column(cols.rolling_torque).data() : nullptr) {}
  std::size_t n;
  const Vec3 *x, *v, *w;
  const double *r, *m, *im, *ii;
  const int* mat;
  Vec3 *f, *tq;
  const PairCoefficients* pairs;
  int nm;
  double dt;
  std::uint8_t* zz;  // sleeping flags, or null
  const std::uint8_t* brk;
  double *load, *maxw;
  Vec3 *maxp, *rt;
};
}  // namespace

template <bool kRolling, bool kBreakage, bool kCommit>
void startForces(ParticleStore& store, const EngineColumns& cols, const ContactSetup& setup) {
  const std::size_t n = store.size();
  const double* m = store.mass().data();
  Vec3* f = store.force().data();
  Vec3* tq = store.torque().data();
  const double g = setup.gravity_m_s2;
  if (setup.gravity.tilted()) {
    // A slope turns gravity, not the plane (gravity.hpp).
    const Vec3 g_vec = setup.gravity.vector_m_s2();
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
  // Rolling torque per particle (part of tq): the integrator books its work in the kicks that apply it.
  if constexpr (kRolling) {
    Vec3* rt = store.column(cols.rolling_torque).data();
    std::fill(rt, rt + n, Vec3::Zero());
  }
  if constexpr (kBreakage && kCommit) {
    double* load = store.column(cols.loading_work).data();
    double* maxw = store.column(cols.max_contact_work).data();
    std::fill(load, load + n, 0.0);
    std::fill(maxw, maxw + n, 0.0);
  }
}

template <bool kRolling, bool kBreakage, bool kCommit>
void spherePairForces(ParticleStore& store, NeighborList& nl, const EngineColumns& cols, const ContactSetup& setup,
                      const StepContext& step, ContactTally& t) {
  const SphereArrays<kRolling, kBreakage> arrays(store, cols, setup, step);
  const auto& [n, x, v, w, r, m, im, ii, mat, f, tq, pairs, nm, dt, zz, brk, load, maxw, maxp, rt] = arrays;
  RunningTally sums = RunningTally::from(t);
  double &damp_J = sums.damp_J, &fric_J = sums.fric_J, &max_ov = sums.max_ov, &integ_J = sums.integ_J;
  std::int64_t &ov_i = sums.ov_i, &ov_j = sums.ov_j;
  std::size_t& awake_contacts = sums.awake_contacts;
  std::uint64_t& wake_ups = sums.wake_ups;
  const std::uint32_t* off = nl.offsets().data();
  const std::uint32_t* part = nl.partners().data();
  PairState* hist = nl.history().data();
  std::uint8_t* active = nl.active().data();
  const double wake_speed = step.wake_speed_m_s;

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
        // Pass-through siblings; or a pair with a polyhedron (polyhedral_contacts.cpp).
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
            const HertzMindlin law{prow[mat[j]]};
            integ_J += law.normalSpringError_J(ri * r[j] / rsum, rsum, d, nrm, dt * (v[j] - v[i]), 0.0, 0.0);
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
        if (zz && (zz[i] | zz[j]) && std::abs(vn) > wake_speed) zz[i] = zz[j] = 0, ++wake_ups;
      }
      const HertzNormal nf = law.normal(r_eff, m_eff, delta, vn);
      const double cn = nf.cn;
      const double fn = nf.fn;  // on j along +n
      if constexpr (kCommit)
        integ_J += law.normalSpringError_J(r_eff, rsum, d, nrm, dt * (v[j] - v[i]), nf.f_el, 0.4 * nf.f_el * delta);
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
        // Where the overlap changed outside the integrator (a crushed chain's partner relaxed), the
        // spring's energy is the ledger's at the new overlap: the event booked the difference.
        hist[e].spring_energy_J = HertzMindlin::springEnergy_J(st, hist[e].spring_m);
        active[e] = 1;
      }
      if constexpr (kCommit) {
        // Damping: trapezoid work. Friction: spring work not stored in the spring (sliding, and
        // the Mindlin stiffness change with overlap, which makes the spring non-conservative).
        const double us = HertzMindlin::springEnergy_J(st, ht);
        const PairState& old = active[e] ? hist[e] : kNoSphereState;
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

  sums.writeTo(t);
}

template <bool kRolling, bool kBreakage, bool kCommit>
void sphereGroundForces(ParticleStore& store, const EngineColumns& cols, const ContactSetup& setup, const StepContext& step,
                        ContactTally& t) {
  const SphereArrays<kRolling, kBreakage> arrays(store, cols, setup, step);
  const auto& [n, x, v, w, r, m, im, ii, mat, f, tq, pairs, nm, dt, zz, brk, load, maxw, maxp, rt] = arrays;
  RunningTally sums = RunningTally::from(t);
  double &damp_J = sums.damp_J, &fric_J = sums.fric_J, &max_ov = sums.max_ov, &integ_J = sums.integ_J;
  std::int64_t &ov_i = sums.ov_i, &ov_j = sums.ov_j;
  std::size_t& awake_contacts = sums.awake_contacts;
  std::uint64_t& ground_impacts = sums.ground_impacts;
  const bool ground_share = setup.ground_compliance_split;

  const double zg = setup.ground_z_m;
  const PairCoefficients* gcol = pairs + setup.ground_material;  // at(mat, ground) = mat*nm + g
  PairState* gh = store.column(cols.ground_history).data();
  std::uint8_t* gactive = store.column(cols.ground_active).data();
  const std::int32_t* shp = store.hasPolyhedra() ? store.shapeIndex().data() : nullptr;  // polyhedra: polyhedral_contacts.cpp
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
          integ_J += HertzMindlin{gcol[mat[i] * nm]}.groundSpringError_J(r[i], delta, dt * v[i].z(), 0.0, 0.0);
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
    if constexpr (kCommit) integ_J += law.groundSpringError_J(ri, delta, dt * v[i].z(), nf.f_el, 0.4 * nf.f_el * delta);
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
      gh[i].spring_energy_J = HertzMindlin::springEnergy_J(st, gh[i].spring_m);  // as for pairs
      gactive[i] = 1;
    }
    if constexpr (kCommit) {
      const double us = HertzMindlin::springEnergy_J(st, ht);
      const PairState& old = gactive[i] ? gh[i] : kNoSphereState;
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
  sums.writeTo(t);
}

#define ROCKSWEEP_SPHERE_KERNELS(R, B, C)                                                                                  \
  template void startForces<R, B, C>(ParticleStore&, const EngineColumns&, const ContactSetup&);                           \
  template void spherePairForces<R, B, C>(ParticleStore&, NeighborList&, const EngineColumns&, const ContactSetup&,        \
                                          const StepContext&, ContactTally&);                                              \
  template void sphereGroundForces<R, B, C>(ParticleStore&, const EngineColumns&, const ContactSetup&, const StepContext&, \
                                            ContactTally&);
ROCKSWEEP_SPHERE_KERNELS(false, false, false)
ROCKSWEEP_SPHERE_KERNELS(true, false, false)
ROCKSWEEP_SPHERE_KERNELS(false, false, true)
ROCKSWEEP_SPHERE_KERNELS(true, false, true)
ROCKSWEEP_SPHERE_KERNELS(false, true, true)
ROCKSWEEP_SPHERE_KERNELS(true, true, true)
#undef ROCKSWEEP_SPHERE_KERNELS

}  // namespace rocksweep::engine
