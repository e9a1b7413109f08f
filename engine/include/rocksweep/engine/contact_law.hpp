#pragma once
// The contact law as a value type: Hertz normal force, restitution-calibrated damping, Mindlin
// tangential spring with its history rotation and Coulomb cap, the stored energies and the Hertz
// collision time (docs/MODEL.md §1, §2; polyhedra: docs/POLYHEDRA.md §4). The sphere and
// polyhedral kernels, the ledger, the time step and the breakage event's virtual unloading all
// call these, so the law has one definition.
//
// Some quantities come in two forms that are equal in exact arithmetic but round differently
// (a sphere's force from S_n, a polyhedron's from sqrt(R*) and the depth powers of its Hertz
// points). Each kernel keeps the form it has always used, so results stay bit-identical; merging
// them would change results in the last bit (a model-version change).
#include <algorithm>
#include <cmath>

#include <Eigen/Core>

#include <rocksweep/engine/material.hpp>

namespace rocksweep::engine {

using Vec3 = Eigen::Vector3d;

// Normal force of one contact at overlap delta > 0 and normal relative velocity vn (< 0: the
// bodies approach), N. r_eff = R* (a plane: the sphere's radius), m_eff = m* (a plane: the mass).
struct HertzNormal {
  double sn = 0.0;    // tangent stiffness dF_el/d(delta) = 2 E* sqrt(R* delta), N/m
  double f_el = 0.0;  // (4/3) E* sqrt(R*) delta^1.5
  double cn = 0.0;    // damping coefficient 2 sqrt(5/6) |beta| sqrt(S_n m*), N s/m
  double fn = 0.0;    // f_el - cn vn (repulsive > 0; may be < 0 near the end: damping tension)
};

// How coulomb() rounds |S_t h|^2 for its sliding test: S_t^2 |h|^2 (the sphere kernel) or
// |S_t h|^2 of the spring force (the polyhedral law). See the note at the top.
enum class SpringNorm { kStiffnessSquared, kForce };

struct HertzMindlin {
  const PairCoefficients& pc;

  double sqrtRDelta(double r_eff, double delta) const { return std::sqrt(r_eff * delta); }

  // Normal stiffness S_n = 2 E* sqrt(R* delta), N/m; for Hertz points, sqrt(R* delta) is
  // sqrt(R*) sum sqrt(delta_i) (every point approaches together).
  double normalStiffness(double sqrt_r_delta) const { return 2.0 * pc.e_star_Pa * sqrt_r_delta; }
  // Damping coefficient c_n = 2 sqrt(5/6) |beta| sqrt(S_n m*), N s/m.
  double normalDamping(double sn, double m_eff) const { return pc.damping_factor * std::sqrt(sn * m_eff); }
  // F_n = F_el - c_n v_n along n (repulsive > 0).
  double normalForce_N(double f_el, double cn, double vn) const { return f_el - cn * vn; }

  // A sphere's contact: F_el = (2/3) S_n delta.
  HertzNormal normal(double r_eff, double m_eff, double delta, double vn) const {
    HertzNormal n;
    const double srd = sqrtRDelta(r_eff, delta);
    n.sn = normalStiffness(srd);
    n.f_el = (2.0 / 3.0) * n.sn * delta;
    n.cn = normalDamping(n.sn, m_eff);
    n.fn = normalForce_N(n.f_el, n.cn, vn);
    return n;
  }
  // Elastic energy of a sphere's normal spring, (8/15) E* sqrt(R*) delta^2.5 = (2/5) F_el delta, J.
  double normalEnergy_J(double r_eff, double delta) const {
    return (8.0 / 15.0) * pc.e_star_Pa * sqrtRDelta(r_eff, delta) * delta * delta;
  }

  // The time integration's energy error of a sphere contact's normal spring over one step, J
  // (> 0: lost; docs/MODEL.md §10). Velocity Verlet does the trapezoid work
  // W = 1/2 (F_old n_old + F_new n_new) . s of the elastic force over the step's relative
  // displacement s; the spring's energy changes by U_new - U_old; the difference -W - dU is
  // O(dt^2) per contact and does not cancel over a damped impact. The old overlap comes from the
  // geometry (d_old = d - s), so nothing is stored per pair. d: centre to centre now (of a plane
  // contact, the normal times the centre's height), n_new = d / dist; f_el_new, u_new: 0 when the
  // contact has just ended.
  double normalSpringError_J(double r_eff, double rsum, const Vec3& d, const Vec3& nrm, const Vec3& s, double f_el_new,
                             double u_new) const {
    const Vec3 d_old = d - s;
    const double dist_old = d_old.norm();
    return springStepError_J(r_eff, rsum - dist_old, f_el_new * nrm.dot(s), d_old.dot(s) / dist_old, u_new);
  }
  // The same against a plane (normal +z): the overlap changes by -s_z exactly.
  double groundSpringError_J(double r, double delta, double s_z, double f_el_new, double u_new) const {
    return springStepError_J(r, delta + s_z, f_el_new * s_z, s_z, u_new);
  }
  // -W - dU from the new end's work f_new n_new . s, the old overlap and n_old . s: the old force
  // and energy from normal() and normalEnergy_J's formulas (F_el = (2/3) S_n delta, U = (2/5) F_el delta).
  double springStepError_J(double r_eff, double delta_old, double work_new_J, double old_normal_step_m, double u_new) const {
    double w = work_new_J, u_old = 0.0;
    if (delta_old > 0.0) {
      const double f_old = (2.0 / 3.0) * normalStiffness(sqrtRDelta(r_eff, delta_old)) * delta_old;
      w += f_old * old_normal_step_m;
      u_old = 0.4 * f_old * delta_old;
    }
    return -0.5 * w - (u_new - u_old);
  }

  // Hertz points of a polyhedral contact, from sqrt(R*) and the sums over the points:
  // F_el = (4/3) E* sqrt(R*) sum delta_i^{3/2}, U = (8/15) E* sqrt(R*) sum delta_i^{5/2},
  // S_n = 2 E* sqrt(R*) sum delta_i^{1/2} (the virtual unloading's rounding; the polyhedral law
  // passes sqrt(R*) sum delta_i^{1/2} to normalStiffness, as it shares it with the Mindlin spring).
  double pointsStiffness(double sqrt_r, double sum_depth_1_2) const { return 2.0 * pc.e_star_Pa * sqrt_r * sum_depth_1_2; }
  double pointsForce_N(double sqrt_r, double sum_depth_3_2) const { return 4.0 / 3.0 * pc.e_star_Pa * sqrt_r * sum_depth_3_2; }
  double pointsEnergy_J(double sqrt_r, double sum_depth_5_2) const { return 8.0 / 15.0 * pc.e_star_Pa * sqrt_r * sum_depth_5_2; }
  // One depth h > 0 in that form: (4/3) E* sqrt(R*) h sqrt(h) and (8/15) E* sqrt(R*) h h sqrt(h),
  // multiplied left to right.
  double depthForce_N(double sqrt_r, double h) const { return pointsForce_N(sqrt_r, h) * std::sqrt(h); }
  double depthEnergy_J(double sqrt_r, double h) const { return pointsEnergy_J(sqrt_r, h) * h * std::sqrt(h); }

  // Mindlin tangential stiffness 8 G* sqrt(R* delta), N/m.
  double tangentialStiffness(double sqrt_r_delta) const { return 8.0 * pc.g_star_Pa * sqrt_r_delta; }
  // Tangential damping c_t = c_n sqrt(S_t / S_n) = c_n sqrt(4 G* / E*) (precomputed ratio).
  double tangentialDamping(double cn) const { return cn * pc.tangential_damping_ratio; }
  // Energy of the tangential spring, 1/2 S_t |h|^2, J.
  static double springEnergy_J(double st, const Vec3& h) { return 0.5 * st * h.squaredNorm(); }

  // The stored tangential displacement turned onto the current tangent plane (normal n), keeping
  // its length: the contact frame rotates with the pair.
  static Vec3 rotateHistory(const Vec3& h, const Vec3& n) {
    const double h2 = h.squaredNorm();
    if (h2 == 0.0) return h;
    Vec3 p = h - h.dot(n) * n;
    const double p2 = p.squaredNorm();
    if (p2 > 0.0) p *= std::sqrt(h2 / p2);
    return p;
  }

  // Coulomb cap of the tangential force: spring -S_t h plus damping -c_t v_t, at most ft_max
  // (frictionCap_N). Sliding (the spring alone exceeds the cap)
  // shortens the spring to the cap and drops the damping; otherwise a total above the cap is
  // scaled down (the damping alone must not exceed friction either).
  template <SpringNorm kNorm>
  static void coulomb(Vec3& ht, const Vec3& vt, double st, double ct, double ft_max, Vec3& fs, Vec3& ftd) {
    fs = -st * ht;
    const double fs2 = kNorm == SpringNorm::kStiffnessSquared ? st * st * ht.squaredNorm() : fs.squaredNorm();
    if (fs2 > ft_max * ft_max) {
      ht *= ft_max / std::sqrt(fs2);
      fs = -st * ht;
      ftd.setZero();
      return;
    }
    ftd = -ct * vt;
    const double f2 = (fs + ftd).squaredNorm();
    if (f2 > ft_max * ft_max) {
      const double scale = ft_max / std::sqrt(f2);
      fs *= scale;
      ftd *= scale;
    }
  }
  // The cap mu max(F_n, 0): no friction under damping tension.
  double frictionCap_N(double fn) const { return pc.friction * std::max(fn, 0.0); }
};

// Duration of an elastic Hertz impact at approach speed v (Johnson 1985, eq. 11.24):
// t = 2.87 (m*^2 / (R* E*^2 v))^(1/5), s. Infinite at v = 0.
inline double hertzCollisionTime_s(double m_eff_kg, double r_eff_m, double e_star_Pa, double speed_m_s) {
  if (!(speed_m_s > 0.0)) return INFINITY;
  return 2.87 * std::pow(m_eff_kg * m_eff_kg / (r_eff_m * e_star_Pa * e_star_Pa * speed_m_s), 0.2);
}

}  // namespace rocksweep::engine
