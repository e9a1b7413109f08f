// The sphere contact kernels (docs/MODEL.md §1): Hertz-Mindlin (no slip) with tangential
// history, Coulomb cap, restitution-calibrated damping, optional rolling resistance and breakage
// loading work, for sphere pairs of the neighbour list and spheres on the ground. Compile-time
// switches keep the common path free of options a scene does not use. The law itself is
// HertzMindlin (contact_law.hpp); these loops only gather, apply and book.
#include <rocksweep/engine/contact/sphere_kernels.hpp>

#include <algorithm>
#include <cmath>

#include <rocksweep/engine/contact_law.hpp>

#include "sphere_pair_entry.hpp"

namespace rocksweep::engine {

using sphere_pairs::SphereArrays;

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
void spherePairForcesOneByOne(ParticleStore& store, NeighborList& nl, const EngineColumns& cols, const ContactSetup& setup,
                              const StepContext& step, ContactTally& t) {
  const SphereArrays<kRolling, kBreakage> arrays(store, cols, setup, step);
  RunningTally sums = RunningTally::from(t);
  const std::uint32_t* off = nl.offsets().data();
  const std::uint32_t* part = nl.partners().data();
  PairState* hist = nl.history().data();
  std::uint8_t* active = nl.active().data();
  for (std::size_t i = 0; i < arrays.n; ++i) {
    Vec3 fi = Vec3::Zero(), ti = Vec3::Zero();
    sphere_pairs::pairEntries<kRolling, kBreakage, kCommit>(arrays, part, hist, active, step.wake_speed_m_s, sums, i, off[i],
                                                            off[i + 1], fi, ti);
    arrays.f[i] += fi;
    arrays.tq[i] += ti;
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
    if constexpr (kCommit) ground_impacts += gactive[i] ? 0 : 1;
    sphere_pairs::advanceState<kCommit>(gh[i], gactive[i], st, ht, fd, fs, vc, dt, damp_J, fric_J);
    if constexpr (kCommit) {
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

#define ROCKSWEEP_SPHERE_KERNELS(R, B, C)                                                                                   \
  template void startForces<R, B, C>(ParticleStore&, const EngineColumns&, const ContactSetup&);                            \
  template void spherePairForcesOneByOne<R, B, C>(ParticleStore&, NeighborList&, const EngineColumns&, const ContactSetup&, \
                                                  const StepContext&, ContactTally&);                                       \
  template void sphereGroundForces<R, B, C>(ParticleStore&, const EngineColumns&, const ContactSetup&, const StepContext&,  \
                                            ContactTally&);
ROCKSWEEP_SPHERE_KERNELS(false, false, false)
ROCKSWEEP_SPHERE_KERNELS(true, false, false)
ROCKSWEEP_SPHERE_KERNELS(false, false, true)
ROCKSWEEP_SPHERE_KERNELS(true, false, true)
ROCKSWEEP_SPHERE_KERNELS(false, true, true)
ROCKSWEEP_SPHERE_KERNELS(true, true, true)
#undef ROCKSWEEP_SPHERE_KERNELS

}  // namespace rocksweep::engine
