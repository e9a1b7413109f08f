#pragma once
// The sphere contact law as a value type: Hertz normal force, restitution-calibrated damping,
// Mindlin tangential stiffness and the Hertz collision time (docs/MODEL.md §1, §2). The force
// kernels, the ledger, the time step and the breakage event's virtual unloading all call these,
// so the law has one definition.
#include <cmath>

#include <rocksweep/engine/material.hpp>

namespace rocksweep::engine {

// Normal force of one contact at overlap delta > 0 and normal relative velocity vn (< 0: the
// bodies approach), N. r_eff = R* (a plane: the sphere's radius), m_eff = m* (a plane: the mass).
struct HertzNormal {
  double sn = 0.0;    // tangent stiffness dF_el/d(delta) = 2 E* sqrt(R* delta), N/m
  double f_el = 0.0;  // (4/3) E* sqrt(R*) delta^1.5
  double cn = 0.0;    // damping coefficient 2 sqrt(5/6) |beta| sqrt(S_n m*), N s/m
  double fn = 0.0;    // f_el - cn vn (repulsive > 0; may be < 0 near the end: damping tension)
};

struct HertzMindlin {
  const PairCoefficients& pc;

  double sqrtRDelta(double r_eff, double delta) const { return std::sqrt(r_eff * delta); }

  HertzNormal normal(double r_eff, double m_eff, double delta, double vn) const {
    HertzNormal n;
    const double srd = sqrtRDelta(r_eff, delta);
    n.sn = 2.0 * pc.e_star_Pa * srd;
    n.f_el = (2.0 / 3.0) * n.sn * delta;
    n.cn = pc.damping_factor * std::sqrt(n.sn * m_eff);
    n.fn = n.f_el - n.cn * vn;
    return n;
  }
  // Mindlin tangential stiffness 8 G* sqrt(R* delta), N/m.
  double tangentialStiffness(double sqrt_r_delta) const { return 8.0 * pc.g_star_Pa * sqrt_r_delta; }
  // Elastic energy of the normal spring, (8/15) E* sqrt(R*) delta^2.5 = (2/5) F_el delta, J.
  double normalEnergy_J(double r_eff, double delta) const {
    return (8.0 / 15.0) * pc.e_star_Pa * sqrtRDelta(r_eff, delta) * delta * delta;
  }
};

// Duration of an elastic Hertz impact at approach speed v (Johnson 1985, eq. 11.24):
// t = 2.87 (m*^2 / (R* E*^2 v))^(1/5), s. Infinite at v = 0.
inline double hertzCollisionTime_s(double m_eff_kg, double r_eff_m, double e_star_Pa, double speed_m_s) {
  if (!(speed_m_s > 0.0)) return INFINITY;
  return 2.87 * std::pow(m_eff_kg * m_eff_kg / (r_eff_m * e_star_Pa * e_star_Pa * speed_m_s), 0.2);
}

}  // namespace rocksweep::engine
