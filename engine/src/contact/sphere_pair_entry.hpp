#pragma once
// What the sphere pair loops share (sphere_kernels.cpp, sphere_pair_pass.cpp): the arrays they
// read and write, taken from the store once per evaluation, and one neighbour-list entry's
// evaluation in the law's scalar form (HertzMindlin, contact_law.hpp). The one-pair-at-a-time loop
// is this entry for every entry in row order; the committing pass uses it for the entries it does
// not take in lanes (contacts that end, pass-through pairs, sleepers), in the same order.
#include <algorithm>
#include <cmath>
#include <cstdint>

#include <rocksweep/engine/contact/contact_setup.hpp>
#include <rocksweep/engine/contact_law.hpp>
#include <rocksweep/engine/engine_columns.hpp>
#include <rocksweep/engine/neighbor_list.hpp>
#include <rocksweep/engine/particle_store.hpp>

namespace rocksweep::engine::sphere_pairs {

inline const PairState kNoSphereState{};

// A touching sphere contact's new damping force fd and spring force fs, with its spring ht: its
// state `h` (`active`: it holds one) for the next step, pairs and the ground alike.
template <bool kCommit>
[[gnu::always_inline]] inline void advanceState(PairState& h, std::uint8_t& active, double st, const Vec3& ht, const Vec3& fd,
                                                const Vec3& fs, const Vec3& vrel, double dt, double& damp_J, double& fric_J) {
  if constexpr (!kCommit) {
    if (!active) h = PairState{};
    h.damping_force_N = fd;  // these forces drive the next half kick: trapezoid start
    h.spring_force_N = fs;
    // Where the overlap changed outside the integrator (a crushed chain's partner relaxed), the
    // spring's energy is the ledger's at the new overlap: the event booked the difference.
    h.spring_energy_J = HertzMindlin::springEnergy_J(st, h.spring_m);
  } else {
    // Damping: trapezoid work at the contact point's relative velocity vrel. Friction: spring work
    // not stored in the spring (sliding, and the Mindlin stiffness change with overlap, which
    // makes the spring non-conservative).
    const double us = HertzMindlin::springEnergy_J(st, ht);
    const PairState& old = active ? h : kNoSphereState;
    damp_J -= 0.5 * dt * (fd + old.damping_force_N).dot(vrel);
    fric_J += -0.5 * dt * (fs + old.spring_force_N).dot(vrel) - (us - old.spring_energy_J);
    h.spring_m = ht;
    h.damping_force_N = fd;
    h.spring_force_N = fs;
    h.spring_energy_J = us;
  }
  active = 1;
}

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

// What a touching pair (i, j) adds once its response is known: its force fj on j and n x F_t
// (nxft) with the lever arms ai, aj as forces and torques, then with kRolling its rolling
// resistance and with kLoading its loading work. pairEntries and the committing pass's lanes both
// end here, so these books have one definition.
template <bool kRolling, bool kLoading, bool kBreakage>
[[gnu::always_inline]] inline void applyPair(const SphereArrays<kRolling, kBreakage>& arrays, std::size_t i, std::uint32_t j,
                                             const PairCoefficients& pc, const Vec3& xi, const Vec3& nrm, const Vec3& fj,
                                             const Vec3& nxft, double ai, double aj, double r_eff, double fn, double vn,
                                             double cn, double delta, double fd_old_n, Vec3& fi, Vec3& ti) {
  const auto& [n, x, v, w, r, m, im, ii, mat, f, tq, pairs, nm, dt, zz, brk, load, maxw, maxp, rt] = arrays;
  f[j] += fj;
  fi -= fj;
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
  if constexpr (kLoading) {
    if (vn < 0.0 && (brk[i] | brk[j])) {
      // F_n d(delta) over the step while the overlap grows: the elastic part exactly (from the
      // overlap before the step), the damping part by the trapezoid rule, as the ledger books it.
      // F_n(new) dt alone over-counts by ~dt / contact time (+13 % at dt_fraction 0.2 before
      // any fragment exists, when the block's own step is coarse).
      const HertzMindlin law{pc};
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

// Entries [e_begin, e_end) of row i in order: forces and torques (j's in the store, i's added to
// fi, ti), the contact states, and with kCommit the books in sums. spherePairForcesOneByOne is this
// over every row; the committing pass calls it for single entries and for the rest of a block.
template <bool kRolling, bool kBreakage, bool kCommit>
[[gnu::always_inline]] inline void pairEntries(const SphereArrays<kRolling, kBreakage>& arrays, const std::uint32_t* part,
                                               PairState* hist, std::uint8_t* active, double wake_speed, RunningTally& sums,
                                               std::size_t i, std::uint32_t e_begin, std::uint32_t e_end, Vec3& fi, Vec3& ti) {
  const auto& [n, x, v, w, r, m, im, ii, mat, f, tq, pairs, nm, dt, zz, brk, load, maxw, maxp, rt] = arrays;
  double &damp_J = sums.damp_J, &fric_J = sums.fric_J, &max_ov = sums.max_ov, &integ_J = sums.integ_J;
  std::int64_t &ov_i = sums.ov_i, &ov_j = sums.ov_j;
  std::size_t& awake_contacts = sums.awake_contacts;
  std::uint64_t& wake_ups = sums.wake_ups;
  const Vec3 xi = x[i];
  const double ri = r[i];
  const PairCoefficients* prow = pairs + mat[i] * nm;
  for (std::uint32_t e = e_begin; e < e_end; ++e) {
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
    advanceState<kCommit>(hist[e], active[e], st, ht, fd, fs, vrel, dt, damp_J, fric_J);
    if constexpr (kCommit) {
      if (delta > max_ov * std::min(ri, rj)) {
        max_ov = delta / std::min(ri, rj);
        ov_i = static_cast<std::int64_t>(i), ov_j = j;
      }
    }
    if constexpr (kCommit) ++awake_contacts;  // (two sleepers were skipped above)
    applyPair<kRolling, kBreakage && kCommit>(arrays, i, j, pc, xi, nrm, fn * nrm + ft, nrm.cross(ft), ai, aj, r_eff, fn, vn, cn,
                                              delta, fd_old_n, fi, ti);
  }
}

}  // namespace rocksweep::engine::sphere_pairs
